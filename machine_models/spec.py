"""Machine descriptions: YAML files in this folder, validated into a typed, immutable `Machine`.

A machine file names its nodes, CPU, network (topology rule, per-link bandwidth in MB/s = 1e6 B/s,
per-message start-up latency, per-board switch delay) and one price in seconds for every
operation of the work-count vocabulary (core/workcounts.py). A file may `extends:` another;
the child's mappings are merged into the parent's. Overrides (config `machine: {name, overrides}`
or the CLI's --bandwidth / --latency) go through the same validation as the files.
"""
from __future__ import annotations

import copy
import hashlib
import math
import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import MappingProxyType
from typing import Any, Mapping

from sortfirst.core.errors import InputError
from sortfirst.core.limits import MAX_NODES
from sortfirst.machine_models.linkgraph import Link  # noqa: F401 (part of a Network)
from sortfirst.core.workcounts import KERNEL_BOX, KERNEL_CALL, KERNELS, PRIMITIVE_BYTES, VOCABULARY

MACHINE_DIR = Path(__file__).resolve().parent
DEFAULT_MACHINE = "parsytec-cc"  # the paper's machine: what every command and the API take when none is named
TOPOLOGIES = ("cc-boards", "fat-tree", "crossbar", "mesh", "torus", "hypercube", "dragonfly", "graph")
NETWORK_KEYS = ("topology", "board_ports", "nodes_per_board", "bandwidth_MBps", "latency_s", "switch_delay_s")
# topology fields beside NETWORK_KEYS (docs/machines.md); board keys only where boards are wired
TOPOLOGY_KEYS = ("dims", "spare_partner", "dragonfly", "links", "switches", "graph_file")
BOARD_TOPOLOGIES = ("cc-boards", "fat-tree")
# global-sum algorithms the simulator implements (sortfirst.simulator.collectives); the first is the default
GLOBAL_SUM_ALGORITHMS = ("reduce-scatter-allgather", "recursive-doubling")
DEFAULT_GLOBAL_SUM = GLOBAL_SUM_ALGORITHMS[0]
# order of the reduce-scatter's halving rounds (the all-gather runs them in reverse): near-first
# halves from partner distance 1 (MPICH's Rabenseifner code), so the largest messages go to the
# nearest partners; far-first halves from distance P/2 (docs/model.md, Collectives)
GLOBAL_SUM_ORDERS = ("near-first", "far-first")
DEFAULT_GLOBAL_SUM_ORDER = GLOBAL_SUM_ORDERS[0]
COLLECTIVE_KEYS = ("global_sum", "global_sum_order")
PARTITIONER_ALPHAS = ("alpha_T", "alpha_S", "alpha_P")
# measured collective curves (`collective_curves:`, the host model): seconds against bytes per rank
CURVE_KINDS = ("allreduce", "alltoallv")
# flat override names -> where they live in the file
FLAT_OVERRIDES = {"bandwidth_MBps": "network", "latency_s": "network", "switch_delay_s": "network",
                  "topology": "network", "spare_partner": "network", "nodes": None, "cpu_scale": None,
                  "primitive_bytes": "program", "global_sum": "collectives", "global_sum_order": "collectives"}

# Physical ranges of a link: 1 kB/s (a serial line) to 1 PB/s (beyond any interconnect), and
# start-up latencies up to one second: the span the stress tests show finite and monotone
# (tests/stress/test_stress_machine.py); far outside it the simulated times over- or underflow float64.
BANDWIDTH_RANGE_MBPS = (1e-3, 1e9)
LATENCY_RANGE_S = (0.0, 1.0)
# A price per operation up to one second (the slowest priced operation of the 133 MHz PowerPC is
# ~75 us) and cpu_scale within 1e-6 .. 1e6: with the largest work counts (~1e9 operations a phase)
# every simulated time stays far inside float64, so no field can make a result inf or NaN.
COST_RANGE_S = (0.0, 1.0)
CPU_SCALE_RANGE = (1e-6, 1e6)
# A measured collective curve (`collective_curves:`): sizes are whole bytes per rank up to 1e12
# (netbench's --bytes bound), times up to 1000 s a call (1e12 bytes at 1 GB/s), ranks 2..MAX_NODES.
# Whole bytes keep every segment's slope at most 1000 s per byte, so the extrapolation beyond the
# last point stays finite for any message the budget admits.
CURVE_BYTES_MAX = 1e12
CURVE_SECONDS_MAX = 1e3
# `calibrate --host` measures ~10 sizes at a few rank counts; pricing a collective scans its rank
# counts and the chosen curve's points, so each is bounded (a 16 MB file held a million points).
MAX_CURVE_POINTS = 1000
MAX_CURVE_RANKS = 1000


@dataclass(frozen=True)
class Network:
    topology: str
    board_ports: int | None
    nodes_per_board: int | None
    bandwidth_MBps: float   # per link and direction
    latency_s: float        # start-up per message, on the sender's CPU
    switch_delay_s: float   # header delay per board traversed
    dims: tuple[int, ...] | None = None            # mesh / torus extents (x fastest)
    spare_partner: int = 2                         # cc-boards: XOR partner of the first spare cable
    dragonfly: tuple[int, int, int] | None = None  # routers per group, nodes per router, global links per router
    switches: tuple[tuple[str, float | None], ...] = ()  # graph: (name, header delay s; None: switch_delay_s)
    links: tuple[Link, ...] = ()                   # graph: every cable

    @property
    def bandwidth_Bps(self) -> float:
        return self.bandwidth_MBps * 1e6


@dataclass(frozen=True)
class Machine:
    name: str
    description: str
    nodes: int
    cpu: Mapping[str, Any]
    network: Network
    cpu_scale: float
    costs: Mapping[str, float]          # seconds per operation, cpu_scale NOT applied
    assumptions: tuple[str, ...] = ()
    source: str = ""
    global_sum: str = DEFAULT_GLOBAL_SUM   # collectives.global_sum: the algorithm of every global sum
    global_sum_order: str = DEFAULT_GLOBAL_SUM_ORDER  # collectives.global_sum_order: its rounds' order
    # Eq. 1 weights the weighted partitioner uses (None: the render prices); an estimate, not a price
    partitioner_alphas: Mapping[str, float] | None = None
    # bytes of one migrating primitive record (`program: {primitive_bytes: N}`; docs/calibration.md)
    primitive_bytes: int = PRIMITIVE_BYTES
    # provenance of the costs written by `sortfirst calibrate` (date, host CPU, spread per cost)
    calibration: Mapping[str, Any] = field(default_factory=dict, compare=False)
    raw: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)
    # (path, SHA-256) of every file the machine was read from (file_digests)
    files: tuple[tuple[str, str | None], ...] = field(default=(), repr=False, compare=False)
    # `kernels:` {kernel: {op, "call" or "box": seconds}}: a machine that prices kernels (the host model)
    # prices what each kernel did (Compute.kernel_counts) at the kernel's own prices
    kernels: Mapping[str, Mapping[str, float]] = field(default_factory=dict)
    # `collective_curves:` {allreduce | alltoallv: {ranks: ((bytes per rank, seconds), ...)}}
    curves: Mapping[str, Mapping[int, tuple]] = field(default_factory=dict)

    @property
    def prices_kernels(self) -> bool:
        return bool(self.kernels)

    def kernel_cost(self, kernel: str, op: str) -> float:
        """Seconds for one `op` done by `kernel` (its own price, else the op's one price)."""
        own = self.kernels.get(kernel, {})
        return own[op] * self.cpu_scale if op in own else self.cost(op)

    def kernel_call(self, kernel: str) -> float:
        """The kernel's fixed cost per call (0 where none is priced)."""
        return float(self.kernels.get(kernel, {}).get(KERNEL_CALL, 0.0)) * self.cpu_scale

    def kernel_box(self, kernel: str) -> float:
        """The kernel's cost per bounding box it reads (0 where none is priced)."""
        return float(self.kernels.get(kernel, {}).get(KERNEL_BOX, 0.0)) * self.cpu_scale

    def collective_seconds(self, kind: str, nbytes: float, ranks: int) -> float | None:
        """The measured curve of collective `kind` at `ranks` ranks (the nearest measured rank count),
        linear between measured sizes and along the last segment beyond; None without a curve."""
        by_p = self.curves.get(kind)
        if not by_p:
            return None
        p = min(by_p, key=lambda q: (abs(q - ranks), -q))
        pts = by_p[p]
        x = [a for a, _ in pts]
        y = [b for _, b in pts]
        if nbytes <= x[0] or len(x) == 1:
            return float(y[0])
        for i in range(1, len(x)):
            if nbytes <= x[i] or i == len(x) - 1:
                slope = (y[i] - y[i - 1]) / (x[i] - x[i - 1])
                return float(max(y[i - 1] + slope * (nbytes - x[i - 1]), 0.0))
        return float(y[-1])

    def cost(self, op: str) -> float:
        """Seconds for one `op` on this machine (cpu_scale applied); an unpriced name is an error."""
        try:
            return self.costs[op] * self.cpu_scale
        except KeyError:
            raise KeyError(f"machine {self.name!r} has no price for operation {op!r}") from None

    def to_dict(self) -> dict:
        net = {k: getattr(self.network, k) for k in NETWORK_KEYS}
        n = self.network
        if n.topology in ("mesh", "torus"):
            net["dims"] = list(n.dims)
        if n.topology == "cc-boards":
            net["spare_partner"] = n.spare_partner
        if n.topology == "dragonfly":
            net["dragonfly"] = dict(zip(("routers_per_group", "nodes_per_router", "global_links_per_router"),
                                        n.dragonfly))
        if n.topology == "graph":
            net["switches"] = {k: {"delay_s": d} for k, d in n.switches}
            net["links"] = [{"a": x.a, "b": x.b, "bandwidth_MBps": x.bandwidth_MBps, "latency_s": x.latency_s}
                            for x in n.links]
        out = {"name": self.name, "description": self.description, "nodes": self.nodes,
               "cpu": dict(self.cpu), "network": net,
               "cpu_scale": self.cpu_scale, "costs": dict(self.costs),
               "collectives": {"global_sum": self.global_sum, "global_sum_order": self.global_sum_order},
               **({"partitioner_alphas": dict(self.partitioner_alphas)} if self.partitioner_alphas else {}),
               "program": {"primitive_bytes": self.primitive_bytes},
               "assumptions": list(self.assumptions), "source": self.source}
        if self.kernels:
            out["kernels"] = {k: dict(v) for k, v in self.kernels.items()}
        if self.curves:
            out["collective_curves"] = {k: {p: [list(x) for x in pts] for p, pts in v.items()}
                                        for k, v in self.curves.items()}
        return out


def known_machines() -> list[str]:
    return sorted(p.stem for p in MACHINE_DIR.glob("*.yaml"))


# Parsed machine files, keyed by resolved path and the SHA-256 of the bytes (an edited file is
# parsed again; YAML parsing costs ~25 ms a file, and a sweep loads a machine per row). Callers get
# deep copies: _resolve pops `extends` and merges into what it reads.
_PARSED: dict[tuple[str, str], dict] = {}
# Validated machines, keyed by (reference, base, overrides); each entry holds the (path, SHA-256)
# of every file it was built from and is used only while all of them are unchanged.
_MACHINES: dict[tuple, tuple[tuple[tuple[str, str], ...], Machine]] = {}
_STATS = {"machine_hits": 0, "machine_misses": 0}


MAX_EXTENDS = 32        # `extends:` levels (the bundled files use 1; a deep chain is a mistake)
MAX_CACHED = 256        # entries of each per-process cache (a sweep of machine variants is bounded)
# The largest file hashed here: a machine file is at most limits.MAX_YAML_BYTES and a GraphML or
# GML link graph at most linkgraph.MAX_GRAPH_BYTES; a larger file is not hashed (nor cached) and
# its parse refuses it.
MAX_DIGEST_BYTES = 256_000_000


def _digest(path: str) -> str | None:
    """SHA-256 of a regular file's bytes, None when unreadable, not regular or too large."""
    import stat
    try:
        with open(path, "rb", opener=lambda p, flags: os.open(p, flags | os.O_NONBLOCK)) as f:
            st = os.fstat(f.fileno())
            if not stat.S_ISREG(st.st_mode) or st.st_size > MAX_DIGEST_BYTES:
                return None
            h = hashlib.sha256()
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
            return h.hexdigest()
    except OSError:
        return None


def file_digests(m: "Machine") -> dict[str, str | None]:
    """path -> SHA-256 of every file a machine was built from (machine files along `extends:`, and
    a link graph's graph_file): a row keyed by these is recomputed when any of them changes."""
    return dict(m.files)


def _read_yaml(path: Path, files: list | None = None) -> dict:
    from sortfirst.core import safe_yaml
    key = str(Path(path).resolve())
    digest = _digest(key)
    if digest is not None and (key, digest) in _PARSED:
        data = copy.deepcopy(_PARSED[(key, digest)])
    else:
        data = safe_yaml.load_file(path, "machine file", "not valid YAML")
        if not isinstance(data, dict):
            raise InputError(f"machine file {str(path)!r}: expected a mapping at the top level")
        if digest is not None:
            if len(_PARSED) >= MAX_CACHED:
                _PARSED.clear()
            _PARSED[(key, digest)] = copy.deepcopy(data)
    if files is not None:
        files.append((key, digest))
    return data


def clear_cache() -> None:
    """Forget every parsed file and machine (the caches are per process)."""
    _PARSED.clear()
    _MACHINES.clear()


def _merge(base: dict, child: Mapping) -> dict:
    out = dict(base)
    for k, v in child.items():
        if k == "assumptions":
            out[k] = list(base.get(k, [])) + list(v or [])
        elif isinstance(v, Mapping) and isinstance(base.get(k), Mapping):
            out[k] = _merge(dict(base[k]), v)
        else:
            out[k] = v
    return out


def _resolve(ref: str, seen: tuple = (), base: Path | None = None,
             files: list | None = None) -> tuple[dict, str]:
    """Raw merged mapping for a machine name (a file in this folder) or a path to a YAML file
    (relative paths against `base`: the config's folder, or for `extends:` the extending file's)."""
    path = Path(ref).expanduser()
    if ref.endswith((".yaml", ".yml")) or path.parent != Path("."):
        if base is not None and not path.is_absolute():
            path = base / path
        if not path.is_file():
            if path.exists():
                raise InputError(f"machine file {ref!r} is not a regular file")
            raise InputError(f"machine file {ref!r} does not exist" + (f" (in {base})" if base else ""))
    else:
        path = MACHINE_DIR / f"{ref}.yaml"
        if not path.is_file():
            raise InputError(f"unknown machine {ref!r} (known: {', '.join(known_machines())})")
    key = str(path.resolve())
    if key in seen:
        raise InputError(f"machine {ref!r}: 'extends' forms a cycle")
    if len(seen) >= MAX_EXTENDS:
        raise InputError(f"machine {ref!r}: 'extends' chain deeper than {MAX_EXTENDS} files")
    data = _read_yaml(path, files)
    parent = data.pop("extends", None)
    net = data.get("network")
    if isinstance(net, Mapping) and isinstance(net.get("graph_file"), str):
        g = Path(net["graph_file"]).expanduser()  # a graph file is relative to its machine file
        data["network"] = dict(net, graph_file=str(g if g.is_absolute() else path.resolve().parent / g))
    if parent is not None:
        pb, _ = _resolve(str(parent), seen + (key,), path.resolve().parent, files)
        if isinstance(data.get("network"), Mapping) and "topology" in data["network"]:
            pb = _for_topology(pb, data["network"]["topology"])
        data = _merge(pb, data)
    return data, str(path)


_ONLY = {"board_ports": BOARD_TOPOLOGIES, "nodes_per_board": BOARD_TOPOLOGIES, "dims": ("mesh", "torus"),
         "spare_partner": ("cc-boards",), "dragonfly": ("dragonfly",), "links": ("graph",),
         "switches": ("graph",), "graph_file": ("graph",)}


def _for_topology(data: dict, topology) -> dict:
    """`data` without the network keys that belong to other topologies (a child or an override that
    changes the topology does not inherit the parent's wiring parameters)."""
    net = data.get("network")
    if not isinstance(net, Mapping):
        return data
    return dict(data, network={k: v for k, v in net.items() if k not in _ONLY or topology in _ONLY[k]})


def _number(value, where: str, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        try:
            value = float(value)
        except (TypeError, ValueError):
            raise InputError(f"{where} = {value!r}: not a number") from None
    v = float(value)
    if not math.isfinite(v):
        raise InputError(f"{where} = {value!r}: must be finite")
    if positive and v <= 0:
        raise InputError(f"{where} = {value!r}: must be > 0")
    if not positive and v < 0:
        raise InputError(f"{where} = {value!r}: must be >= 0")
    return v


def _physical(v: float, where: str, lo: float, hi: float) -> float:
    if not lo <= v <= hi:
        raise InputError(f"{where} = {v!r}: outside the physical range {lo:g} .. {hi:g}")
    return v


def _int(value, where: str, lo: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < lo:
        raise InputError(f"{where} = {value!r}: must be an integer >= {lo}")
    return value


def _apply_overrides(data: dict, overrides: Mapping | None) -> dict:
    if not overrides:
        return data
    if not isinstance(overrides, Mapping):
        raise InputError(f"machine overrides: expected a mapping, got {overrides!r}")
    nested: dict = {}
    for k, v in overrides.items():
        if isinstance(k, str) and "." in k:  # a dotted key, as in the YAML: network.bandwidth_MBps
            section, _, key = k.partition(".")
            if section not in ("network", "costs", "cpu", "collectives", "program") or not key or "." in key:
                raise InputError(f"machine override {k!r}: unknown parameter")
            nested.setdefault(section, {})[key] = v
        elif k in FLAT_OVERRIDES and FLAT_OVERRIDES[k] is not None:
            nested.setdefault(FLAT_OVERRIDES[k], {})[k] = v
        elif k in ("network", "costs", "cpu", "collectives", "program") and isinstance(v, Mapping):
            nested.setdefault(k, {}).update(v)
        elif k in FLAT_OVERRIDES or k in ("description",):
            nested[k] = v
        elif k in VOCABULARY:
            nested.setdefault("costs", {})[k] = v
        else:
            raise InputError(f"machine override {k!r}: unknown parameter")
    topo = nested.get("network", {}).get("topology")
    if topo is not None:
        data = _for_topology(data, topo)
    return _merge(data, nested)


class _Errors:
    """Collects every problem of a machine description: all are reported at once, '; '-separated."""

    def __init__(self):
        self.items: list[str] = []

    def add(self, msg: str) -> None:
        self.items.append(msg)

    def number(self, value, where: str, positive: bool = False, default: float = 1.0) -> float:
        try:
            return _number(value, where, positive=positive)
        except InputError as e:
            self.add(str(e))
            return default

    def integer(self, value, where: str, lo: int = 1) -> int | None:
        try:
            return _int(value, where, lo)
        except InputError as e:
            self.add(str(e))
            return None


def validate(data: Mapping, source: str = "") -> Machine:
    """Check every field (units, ranges, a price for every vocabulary name) and build a Machine.
    Every error is collected; the one InputError names them all, each with its field."""
    name = str(data.get("name", Path(source).stem))
    err = _Errors()
    known = {"name", "description", "nodes", "cpu", "network", "cpu_scale", "costs", "assumptions", "collectives",
             "program", "calibration", "partitioner_alphas", "kernels", "collective_curves"}
    for k in sorted(set(data) - known):
        err.add(f"unknown field {k!r}")
    nodes = err.integer(data.get("nodes"), "nodes")
    if nodes is not None and nodes > MAX_NODES:
        err.add(f"nodes = {nodes}: at most {MAX_NODES} (the simulator keeps per-node and per-pair state)")
        nodes = None
    network = _network(data.get("network"), nodes, err)
    costs_in = data.get("costs")
    costs: dict[str, float] = {}
    if not isinstance(costs_in, Mapping):
        err.add("missing 'costs' mapping")
    else:
        for k in sorted(set(costs_in) - set(VOCABULARY)):
            err.add(f"costs.{k} is not a work-count operation")
        for op in VOCABULARY:
            if op not in costs_in:
                err.add(f"costs.{op} is missing (every operation needs a price)")
            else:
                costs[op] = err.number(costs_in[op], f"costs.{op}")
                if not COST_RANGE_S[0] <= costs[op] <= COST_RANGE_S[1]:
                    err.add(f"costs.{op} = {costs[op]!r}: outside the physical range "
                            f"{COST_RANGE_S[0]:g} .. {COST_RANGE_S[1]:g} s per operation")
    cpu_scale = err.number(data.get("cpu_scale", 1.0), "cpu_scale", positive=True)
    if not CPU_SCALE_RANGE[0] <= cpu_scale <= CPU_SCALE_RANGE[1]:
        err.add(f"cpu_scale = {cpu_scale!r}: outside {CPU_SCALE_RANGE[0]:g} .. {CPU_SCALE_RANGE[1]:g}")
    kernels = _kernels(data.get("kernels"), err)
    curves = _curves(data.get("collective_curves"), err)
    try:
        global_sum, gs_order = _collectives(name, data.get("collectives"))
    except InputError as e:  # listed with the other errors of the file
        err.add(str(e).removeprefix(f"machine {name!r}: "))
        global_sum, gs_order = DEFAULT_GLOBAL_SUM, DEFAULT_GLOBAL_SUM_ORDER
    alphas = _partitioner_alphas(data.get("partitioner_alphas"), err)
    if err.items:
        raise InputError(f"machine {name!r}: " + "; ".join(err.items))
    assumptions = tuple(str(a) for a in (data.get("assumptions") or ()))
    program = data.get("program") or {}
    if not isinstance(program, Mapping):
        raise InputError(f"machine {name!r}: program must be a mapping (e.g. {{primitive_bytes: 16}})")
    bad = sorted(set(program) - {"primitive_bytes"})
    if bad:
        raise InputError(f"machine {name!r}: unknown program field {bad[0]!r}")
    pb = program.get("primitive_bytes", 16)
    if isinstance(pb, bool) or not isinstance(pb, int) or pb <= 0:
        raise InputError(f"machine {name!r}: program.primitive_bytes = {pb!r}: must be an integer > 0 (bytes per record)")
    calib = data.get("calibration") or {}
    if not isinstance(calib, Mapping):
        raise InputError(f"machine {name!r}: calibration must be a mapping")
    return Machine(name=name, description=str(data.get("description", "")), nodes=nodes,
                   cpu=MappingProxyType(dict(data.get("cpu") or {})), network=network,
                   cpu_scale=cpu_scale, costs=MappingProxyType(costs), assumptions=assumptions,
                   source=source, raw=MappingProxyType(dict(data)), global_sum=global_sum, primitive_bytes=pb,
                   global_sum_order=gs_order, partitioner_alphas=alphas,
                   calibration=MappingProxyType(dict(calib)), kernels=MappingProxyType(kernels),
                   curves=MappingProxyType(curves))


def _optional_mapping(raw, err: _Errors, what: str) -> Mapping:
    """An optional mapping field: {} when absent; {} and an error when it is not a mapping."""
    if raw is None:
        return {}
    if not isinstance(raw, Mapping):
        err.add(what)
        return {}
    return raw


def _kernels(raw, err: _Errors) -> dict:
    """`kernels:` {kernel of KERNELS: {vocabulary op, "call" or "box": seconds >= 0}}."""
    out = {}
    for k, prices in _optional_mapping(raw, err, "kernels must be a mapping {kernel: {op: seconds}}").items():
        if k not in KERNELS:
            err.add(f"{_shown_key(f'kernels.{k}')} is not a kernel (known: {', '.join(KERNELS)})")
            continue
        if not isinstance(prices, Mapping):
            err.add(f"kernels.{k} must be a mapping {{op: seconds}}")
            continue
        out[k] = {}
        for op, v in prices.items():
            if op not in (KERNEL_CALL, KERNEL_BOX) and op not in VOCABULARY:
                err.add(f"{_shown_key(f'kernels.{k}.{op}')} is not a work-count operation, {KERNEL_CALL!r} "
                        f"or {KERNEL_BOX!r}")
            else:
                out[k][op] = err.number(v, f"kernels.{k}.{op}")
                if not COST_RANGE_S[0] <= out[k][op] <= COST_RANGE_S[1]:
                    err.add(f"kernels.{k}.{op} = {out[k][op]!r}: outside the physical range "
                            f"{COST_RANGE_S[0]:g} .. {COST_RANGE_S[1]:g} s per operation or call")
        out[k] = MappingProxyType(out[k])
    return out


def _curves(raw, err: _Errors) -> dict:
    """`collective_curves:` {allreduce | alltoallv: {ranks >= 2: [[bytes, seconds], ...] ascending}}."""
    out = {}
    raw = _optional_mapping(raw, err, "collective_curves must be a mapping "
                                      "{allreduce|alltoallv: {ranks: [[bytes, seconds], ...]}}")
    for kind, by_p in raw.items():
        if kind not in CURVE_KINDS or not isinstance(by_p, Mapping):
            err.add(f"{_shown_key(f'collective_curves.{kind}')}: one of {', '.join(CURVE_KINDS)}, each {{ranks: points}}")
            continue
        out[kind] = {}
        if len(by_p) > MAX_CURVE_RANKS:
            err.add(f"collective_curves.{kind}: {len(by_p):,} rank counts, more than {MAX_CURVE_RANKS:,}")
            continue
        for p, pts in by_p.items():
            where = f"collective_curves.{kind}.{p}"
            try:
                if isinstance(p, bool) or isinstance(p, float):
                    raise TypeError
                ranks = int(p)
                if len(pts) > MAX_CURVE_POINTS:
                    err.add(f"{_shown_key(where)}: {len(pts):,} points, more than {MAX_CURVE_POINTS:,}")
                    continue
                arr = [(float(a), float(b)) for a, b in pts]
            except (TypeError, ValueError, OverflowError):
                err.add(f"{_shown_key(where)}: ranks an integer, points [[bytes, seconds], ...]")
                continue
            if not 2 <= ranks <= MAX_NODES or not arr \
                    or any(not (0 <= a <= CURVE_BYTES_MAX and a.is_integer() and 0 <= b <= CURVE_SECONDS_MAX)
                           for a, b in arr) \
                    or any(arr[i][0] >= arr[i + 1][0] for i in range(len(arr) - 1)):
                err.add(f"{_shown_key(where)}: ranks in 2..{MAX_NODES} and points [[bytes, seconds], ...] of "
                        f"whole bytes in 0..{CURVE_BYTES_MAX:g} ascending, seconds in 0..{CURVE_SECONDS_MAX:g}")
                continue
            out[kind][ranks] = tuple(arr)
    return out


def _shown_key(text: str, most: int = 80) -> str:
    """A field path that holds a user's key, cut to a readable length."""
    return text if len(text) <= most else text[:most - 3] + "..."


def _partitioner_alphas(raw, err: _Errors) -> Mapping[str, float] | None:
    """`partitioner_alphas: {alpha_T, alpha_S, alpha_P}` (alpha_T > 0, the others >= 0), or None."""
    if raw is None:
        return None
    if not isinstance(raw, Mapping) or set(raw) != set(PARTITIONER_ALPHAS):
        err.add(f"partitioner_alphas = {raw!r}: a mapping of exactly {', '.join(PARTITIONER_ALPHAS)}")
        return None
    out = {k: err.number(raw[k], f"partitioner_alphas.{k}", positive=k == "alpha_T") for k in PARTITIONER_ALPHAS}
    return MappingProxyType(out)


def _collectives(name: str, coll) -> tuple[str, str]:
    """The `collectives:` mapping: {global_sum: one of GLOBAL_SUM_ALGORITHMS, global_sum_order: one
    of GLOBAL_SUM_ORDERS} (all keys optional)."""
    if coll is None:
        return DEFAULT_GLOBAL_SUM, DEFAULT_GLOBAL_SUM_ORDER
    if not isinstance(coll, Mapping):
        raise InputError(f"machine {name!r}: collectives = {coll!r}: expected a mapping (e.g. {{global_sum: recursive-doubling}})")
    bad = sorted(set(coll) - set(COLLECTIVE_KEYS))
    if bad:
        raise InputError(f"machine {name!r}: unknown collectives field {bad[0]!r} (known: {', '.join(COLLECTIVE_KEYS)})")
    gs = coll.get("global_sum", DEFAULT_GLOBAL_SUM)
    if gs not in GLOBAL_SUM_ALGORITHMS:
        raise InputError(f"machine {name!r}: collectives.global_sum = {gs!r} (one of: {', '.join(GLOBAL_SUM_ALGORITHMS)})")
    order = coll.get("global_sum_order", DEFAULT_GLOBAL_SUM_ORDER)
    if order not in GLOBAL_SUM_ORDERS:
        raise InputError(f"machine {name!r}: collectives.global_sum_order = {order!r} (one of: {', '.join(GLOBAL_SUM_ORDERS)})")
    return gs, order


def _network(net, nodes: int | None, err: _Errors) -> Network | None:
    """The network section; topology rules in machine_models/topology.py and docs/machines.md."""
    from sortfirst.machine_models import linkgraph
    if not isinstance(net, Mapping):
        err.add("missing 'network' mapping")
        return None
    for k in sorted(set(net) - set(NETWORK_KEYS) - set(TOPOLOGY_KEYS)):
        err.add(f"unknown network field {k!r}")
    n_err = len(err.items)
    topo = net.get("topology")
    if topo not in TOPOLOGIES:
        err.add(f"network.topology = {topo!r} (one of: {', '.join(TOPOLOGIES)})")
        return None
    for k in ("bandwidth_MBps", "latency_s", "switch_delay_s"):
        if k not in net:
            err.add(f"network.{k} is missing")
    bw = err.number(net.get("bandwidth_MBps", 1.0), "bandwidth_MBps", positive=True)
    lat = err.number(net.get("latency_s", 0.0), "latency_s", default=0.0)
    for v, k, (lo, hi) in ((bw, "bandwidth_MBps", BANDWIDTH_RANGE_MBPS), (lat, "latency_s", LATENCY_RANGE_S)):
        if not lo <= v <= hi:
            err.add(f"{k} = {v!r}: outside the physical range {lo:g} .. {hi:g}")
    sw = err.number(net.get("switch_delay_s", 0.0), "switch_delay_s", default=0.0)
    if not LATENCY_RANGE_S[0] <= sw <= LATENCY_RANGE_S[1]:
        err.add(f"switch_delay_s = {sw!r}: outside the physical range {LATENCY_RANGE_S[0]:g} .. {LATENCY_RANGE_S[1]:g}")
    board_ports = nodes_per_board = None
    if topo in BOARD_TOPOLOGIES:
        for k in ("board_ports", "nodes_per_board"):
            if k not in net:
                err.add(f"network.{k} is missing ({topo} wires boards)")
        board_ports = err.integer(net.get("board_ports", 2), "network.board_ports", 2)
        nodes_per_board = err.integer(net.get("nodes_per_board", 1), "network.nodes_per_board")
    else:
        for k in ("board_ports", "nodes_per_board"):
            if k in net:
                err.add(f"network.{k}: not a field of topology {topo} (only of {', '.join(BOARD_TOPOLOGIES)})")
    for k, only in _ONLY.items():
        if k in net and topo not in only and k not in ("board_ports", "nodes_per_board"):
            err.add(f"network.{k}: not a field of topology {topo}")
    extra: dict = {}
    if topo in ("mesh", "torus"):
        d = net.get("dims")
        if not isinstance(d, list) or len(d) not in (2, 3) or any(isinstance(x, bool) or not isinstance(x, int)
                                                                 or x < 1 for x in d):
            err.add(f"network.dims = {d!r}: a list of 2 or 3 integers >= 1 ({topo} extents, x fastest)")
        else:
            extra["dims"] = tuple(d)
            if nodes is not None and math.prod(d) != nodes:
                err.add(f"network.dims = {d}: product {math.prod(d)} must equal nodes = {nodes}")
    elif topo == "cc-boards":
        sp = net.get("spare_partner", 2)
        if sp not in (1, 2, 3) or isinstance(sp, bool):
            err.add(f"network.spare_partner = {sp!r}: the spare cable goes to board b XOR 1, 2 or 3")
        else:
            extra["spare_partner"] = sp
    elif topo == "dragonfly":
        d = net.get("dragonfly")
        keys = ("routers_per_group", "nodes_per_router", "global_links_per_router")
        if not isinstance(d, Mapping) or set(d) != set(keys):
            err.add(f"network.dragonfly: a mapping of exactly {', '.join(keys)}")
        else:
            vals = [err.integer(d[k], f"network.dragonfly.{k}") for k in keys]
            if None not in vals:
                extra["dragonfly"] = tuple(vals)
    elif topo == "graph":
        if ("links" in net) == ("graph_file" in net):
            err.add("network: topology graph needs exactly one of links (with switches) or graph_file")
        elif nodes is not None:
            parsed = linkgraph.parse(net, nodes, bw, sw, err.add)
            if parsed is not None:
                extra["switches"], extra["links"] = parsed
    if len(err.items) > n_err or nodes is None or any(v is None for v in (board_ports, nodes_per_board)
                                                       if topo in BOARD_TOPOLOGIES):
        return None
    network = Network(topology=topo, board_ports=board_ports, nodes_per_board=nodes_per_board,
                      bandwidth_MBps=bw, latency_s=lat, switch_delay_s=sw, **extra)
    _check_topology(nodes, network, err)
    if len(err.items) == n_err:
        from sortfirst.core import limits
        try:
            limits.require(f"network {topo} of {nodes} nodes ({cable_count(nodes, network):,} cables)",
                           cable_count(nodes, network) * limits.BYTES_PER_CABLE)
        except InputError as e:
            err.add(str(e))
    return network


def cable_count(nodes: int, net: Network) -> int:
    """Cables the wiring rules of machine_models/topology.py build, in closed form: the network is
    priced from this before any graph is built."""
    t = net.topology
    if t == "crossbar":
        return nodes
    if t == "cc-boards":
        return nodes + 6 + 2 * max(net.board_ports - net.nodes_per_board - 3, 0)
    if t == "fat-tree":
        h = net.board_ports // 2
        leaves = nodes // h
        pods = -(-leaves // h)
        return nodes + leaves * h + (pods * h * h if pods > 1 else 0)
    if t in ("mesh", "torus"):  # per extent e: e - 1 links per line, e with the wrap-around (e > 2)
        return nodes + sum(nodes if t == "torus" and e > 2 else nodes // e * (e - 1) for e in net.dims)
    if t == "hypercube":
        return nodes + nodes * max(nodes.bit_length() - 1, 0) // 2
    if t == "dragonfly":
        a, p, h = net.dragonfly
        groups = nodes // (a * p)
        return nodes + groups * a * (a - 1) // 2 + groups * (groups - 1) // 2
    return len(net.links)


def _check_topology(nodes: int, net: Network, err: _Errors) -> None:
    if net.topology == "cc-boards":
        if net.nodes_per_board * 4 != nodes or net.board_ports < net.nodes_per_board + 3:
            err.add("network: cc-boards wiring needs 4 boards (nodes = 4 x nodes_per_board) and "
                    ">= nodes_per_board + 3 ports")
    elif net.topology == "fat-tree":
        k = net.board_ports
        if k % 2 or net.nodes_per_board != k // 2:
            err.add("network: fat-tree needs even board_ports and nodes_per_board = board_ports/2")
        elif nodes % (k // 2) or nodes > k ** 3 // 4:
            err.add(f"network: fat-tree of {k}-port boards holds a multiple of {k // 2} "
                    f"nodes up to {k ** 3 // 4}, not {nodes}")
    elif net.topology == "hypercube":
        if nodes & (nodes - 1):
            err.add(f"nodes = {nodes}: a hypercube needs a power of two")
    elif net.topology == "dragonfly":
        a, p, h = net.dragonfly
        if nodes % (a * p):
            err.add(f"nodes = {nodes}: a dragonfly holds whole groups of routers_per_group x nodes_per_router "
                    f"= {a * p} nodes")
        elif nodes // (a * p) > a * h + 1:
            err.add(f"network.dragonfly: {nodes // (a * p)} groups need more global links than "
                    f"routers_per_group x global_links_per_router + 1 = {a * h + 1} groups allow")


def _canonical(x):
    """A hashable, type-exact form of an override value (1, 1.0 and True stay distinct)."""
    if isinstance(x, Mapping):
        return ("map", tuple(sorted(((str(k), _canonical(v)) for k, v in x.items()), key=repr)))
    if isinstance(x, (list, tuple)):
        return ("seq", tuple(_canonical(v) for v in x))
    return (type(x).__name__, repr(x))


def _private(m: Machine) -> Machine:
    """A copy whose mutable insides (raw, cpu, calibration) belong to the caller alone."""
    return replace(m, cpu=MappingProxyType(copy.deepcopy(dict(m.cpu))),
                   raw=MappingProxyType(copy.deepcopy(dict(m.raw))),
                   calibration=MappingProxyType(copy.deepcopy(dict(m.calibration))))


def cache_stats() -> dict[str, int]:
    """Hits and misses of load_machine's cache in this process."""
    return dict(_STATS)


def load_machine(ref: str, overrides: Mapping | None = None, base: str | Path | None = None) -> Machine:
    """The machine `ref` (a name from this folder or a YAML path, relative to `base` when given)
    with `overrides` applied, validated. Cached per process while its files are unchanged; every
    call returns its own copy."""
    # the working folder too: a relative path (or graph_file override) resolves against it
    key = (str(ref), str(Path(base).resolve()) if base is not None else None, os.getcwd(),
           _canonical(overrides) if overrides else None)
    hit = _MACHINES.get(key)
    if hit is not None and all(_digest(p) == d for p, d in hit[0]):
        _STATS["machine_hits"] += 1
        return _private(hit[1])
    _STATS["machine_misses"] += 1
    files: list = []
    data, source = _resolve(str(ref), base=Path(base) if base is not None else None, files=files)
    m = validate(_apply_overrides(data, overrides), source)
    graph = m.network.topology == "graph" and (m.raw.get("network") or {}).get("graph_file")
    if graph:
        files.append((str(Path(graph).resolve()), _digest(str(Path(graph).resolve()))))
    m = replace(m, files=tuple(files))
    if all(d is not None for _, d in files):
        if len(_MACHINES) >= MAX_CACHED:
            _MACHINES.clear()
        _MACHINES[key] = (tuple(files), _private(m))
    return _private(m)


def with_overrides(m: Machine, overrides: Mapping) -> Machine:
    """The machine `m` with `overrides` applied (the keys of load_machine), validated again."""
    return validate(_apply_overrides(copy.deepcopy(dict(m.raw)), overrides), m.source)


def machine_from_config(cfg) -> Machine:
    """A config's `machine:` entry: a name/path string or {name: ..., overrides: {...}}."""
    if isinstance(cfg, str):
        return load_machine(cfg)
    if isinstance(cfg, Mapping):
        bad = sorted(set(cfg) - {"name", "overrides"})
        if bad:
            raise InputError(f"machine: unknown key {bad[0]!r} (expected name, overrides)")
        if "name" not in cfg:
            raise InputError("machine: 'name' is missing")
        return load_machine(cfg["name"], cfg.get("overrides"))
    raise InputError(f"machine: expected a name or a mapping, got {cfg!r}")

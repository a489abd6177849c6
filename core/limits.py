"""Resource bounds: every size a user can ask for is priced in bytes before anything is allocated.

The budget is SORTFIRST_MEMORY_LIMIT (bytes; `4e9`, `8G`, `512M` accepted), else the smaller of
4 GB and 80% of the host's physical memory: fixed for a host, so that whether an input is refused
does not depend on what else the host is running. Every stage prices its request here from
headers and counts before it allocates, and the refusal says how much it would need.
The per-item byte counts are upper estimates read off the arrays the pipeline allocates (named
beside each constant); an estimate only has to be right within a small factor to keep a request
from taking the host down.
"""
from __future__ import annotations

import os

from sortfirst.core.errors import InputError

DEFAULT_BUDGET = 4_000_000_000
RAM_FRACTION = 0.8
# Bytes per screen pixel: the owner map (int32), the per-pixel work arrays of the workload
# context (a few int64/float64 planes: bb-count prefix sums, span/pixel weights) and the renderer's
# RGBA float64 image (32 B) when a frame is rendered.
BYTES_PER_PIXEL = 96
# Bytes per grid point: xyz + scalar (32 B float64), projected screen coordinates (24 B).
BYTES_PER_POINT = 56
# Triangles per grid cell: 5 tetrahedra per hexahedron, 4 faces each, shared faces counted once
# (about 10 per cell plus the boundary, 11 as an upper bound).
TRIANGLES_PER_CELL = 11
# Bytes per triangle: vertex ids int64 (24), unclipped and clipped boxes (32 + 16), interior flag,
# source index (8), the culling masks and the box-coordinate temporaries (~40).
BYTES_PER_TRIANGLE = 128
# Bytes per processor of a decomposition: loads, region tables, per-node simulator state, and the
# P x P message matrix of the redistribution phase (8 B per pair, counted separately below).
BYTES_PER_PROCESSOR = 4096
MAX_P = 65536          # processors of one decomposition
MAX_NODES = 65536      # nodes of a machine description
MAX_WORKERS = 64       # local worker processes of `sortfirst run`
# Memory of one local worker process of `run` (or one MPI rank of `measure`) before its scenes:
# the interpreter with numpy, numba's compiled kernels (and mpi4py): ~175 MB each measured
# (24 ranks of a small scene reached 4.2 GB).
WORKER_BYTES = 200_000_000
MAX_SEED = 2**31 - 1   # METIS (GPD) takes the seed as a C int; every other generator accepts it
MAX_RUNS = 20_000      # runs of one sweep without --force (the full reproduction has 3,600)
# timings of one measurement (calibrate --repeat / --unit-repeats, measure --repeat: every rank keeps
# each timed frame's phase times until it reports); the defaults are 3 and 15
MAX_REPEAT = 1_000
# YAML inputs (config, machine, transfer function, a KEY=VALUE override): the largest bundled
# file is a few kB and a 65,536-node link graph written out in YAML is ~5 MB; PyYAML's node graph
# costs about 50 bytes per byte of text (a 66 MB file parses to ~3 GB), priced against the budget.
MAX_YAML_BYTES = 16_000_000
YAML_BYTES_PER_BYTE = 50
# Bytes per cable of a network: the networkx MultiGraph edge with its attribute dict, two
# directed channels with their id, bandwidth, delay and adjacency entries, and the vertices'
# share (tracemalloc of topology.Topology: 2.0 kB on a 1024-node crossbar, 1.6 kB on a hypercube).
BYTES_PER_CABLE = 2000
# Bytes per ordered processor pair whose route is computed and kept (the cached route tuple, its
# next-hop candidates and distances), and per route printed by `machine --routes` (a dict of
# lists); together 1.0-1.5 kB measured by tracemalloc on 128 nodes of a crossbar and a hypercube.
BYTES_PER_ROUTE = 250
BYTES_PER_PRINTED_ROUTE = 1300
# Bytes per message of a simulated pattern (an all-to-all has P (P - 1)): the program's records,
# the max-plus engine's per-channel events and the message's route (peak 1.6-2.8 kB per message
# measured by tracemalloc for an all-to-all of 128 nodes on a hypercube and a crossbar).
BYTES_PER_MESSAGE = 2000
# Bytes per message written to a Chrome trace (--trace-out): its events (a span and two flow
# arrows, each a dict) and their JSON text, built whole before the file is written (ru_maxrss
# of `netbench -P 256 --pattern alltoall` with and without a trace: 325 MB more for 65,280 messages).
BYTES_PER_TRACED_MESSAGE = 5000

def default_budget() -> int:
    """The smaller of DEFAULT_BUDGET and RAM_FRACTION of the host's physical memory."""
    try:
        ram = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):  # not a POSIX host: the fixed default
        return DEFAULT_BUDGET
    return int(min(DEFAULT_BUDGET, RAM_FRACTION * ram)) if ram > 0 else DEFAULT_BUDGET


def budget() -> int:
    """The memory budget in bytes (SORTFIRST_MEMORY_LIMIT, else the default_budget())."""
    raw = os.environ.get("SORTFIRST_MEMORY_LIMIT", "").strip()
    if not raw:
        return default_budget()
    scale = {"K": 1e3, "M": 1e6, "G": 1e9, "T": 1e12}.get(raw[-1].upper(), 1.0)
    try:
        value = float(raw[:-1] if scale != 1.0 else raw) * scale
    except ValueError:
        raise InputError(f"SORTFIRST_MEMORY_LIMIT={raw!r}: not a number of bytes (e.g. 8e9 or 8G)") from None
    if not value > 0:
        raise InputError(f"SORTFIRST_MEMORY_LIMIT={raw!r}: must be > 0")
    return int(min(value, 1e18))


def human(nbytes: float) -> str:
    for unit, size in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if nbytes >= size:
            return f"{nbytes / size:.1f} {unit}"
    return f"{int(nbytes)} B"


def require(what: str, nbytes: float) -> None:
    """Refuse `what` (exit 2) when its estimated memory exceeds the budget."""
    limit = budget()
    if not nbytes <= limit:  # NaN or inf from an overflowing estimate is refused too
        raise InputError(f"{what} would need about {human(nbytes)} of memory, above the limit of "
                         f"{human(limit)} (SORTFIRST_MEMORY_LIMIT raises it)")


def screen_bytes(width: int, height: int) -> int:
    return int(width) * int(height) * BYTES_PER_PIXEL


def grid_bytes(dims: tuple[int, int, int]) -> int:
    i, j, k = (int(d) for d in dims)
    cells = max(i - 1, 0) * max(j - 1, 0) * max(k - 1, 0)
    return i * j * k * BYTES_PER_POINT + cells * TRIANGLES_PER_CELL * BYTES_PER_TRIANGLE


def processors_bytes(P: int) -> int:
    return int(P) * BYTES_PER_PROCESSOR + int(P) * int(P) * 8


def frame_bytes(P: int) -> int:
    """A simulated frame of P processors: the decomposition's state, and up to P (P - 1)
    redistribution messages, each routed through the network model."""
    return processors_bytes(P) + pairs_bytes(P, BYTES_PER_MESSAGE + BYTES_PER_ROUTE)


def check_processors(P: int, where: str = "-P") -> None:
    if P > MAX_P:
        raise InputError(f"{where} {P}: at most {MAX_P} processors")
    require(f"{where} {P}", processors_bytes(P))


def yaml_text_bytes(size: int, what: str) -> None:
    """A YAML text of `size` bytes: at most MAX_YAML_BYTES, and its parse priced in the budget."""
    if size > MAX_YAML_BYTES:
        raise InputError(f"{what}: {human(size)} of YAML, more than the {human(MAX_YAML_BYTES)} a "
                         f"description may have (refused before parsing)")
    require(what, size * YAML_BYTES_PER_BYTE)


def pairs_bytes(P: int, per_pair: int) -> int:
    """Bytes of work kept for every ordered pair of P processors."""
    return int(P) * max(int(P) - 1, 0) * int(per_pair)

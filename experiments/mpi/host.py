"""The `host` machine model: the computer this runs on, as the simulator sees it.

Nodes = MPI ranks (one per core); network = one crossbar (every rank its own link: MPI on one host
goes through shared memory) with the start-up latency and the bandwidth measured by MPI ping-pong
(netbench.py); costs = every operation of the work-count vocabulary measured with the project's own
kernels on this host, unscaled (`host_operation_costs`), the render's then fitted to the ranks'
regions of MPI frames; kernels = every kernel a phase of the MPI frame runs, timed inside the MPI
frame on calibration scenes, with its own price per op and its fixed cost per call (kernels.py);
collective_curves = the frame's Allreduce and
Alltoallv measured against size at P = 2 and 4 ranks (netbench.py). The file records the CPU it was
measured on and a digest of the kernels' source (`kernels_digest`): `sortfirst measure` refuses a
file from another CPU or from other kernels.
"""
from __future__ import annotations

import datetime as _dt
import json
import os
import platform
import tempfile
from pathlib import Path

import numpy as np

from sortfirst.core.errors import InputError
from sortfirst.core.workcounts import KERNEL_BOX, KERNEL_CALL, VOCABULARY

from .frame import RECORD_WORDS


def cpu_description() -> dict:
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {"model": model, "cores": os.cpu_count() or 1}


# the code the host prices describe: the kernels, the frame that runs them, their timing and the fit
KERNEL_SOURCES = ("algorithms", "experiments/mpi/frame.py", "experiments/mpi/orb1d.py", "experiments/mpi/spy.py",
                  "experiments/mpi/kernels.py")


def kernels_digest() -> str:
    """sha256 over the source of every priced kernel (the package's algorithms and the MPI frame)."""
    import hashlib
    root = Path(__file__).resolve().parents[2]
    h = hashlib.sha256()
    for rel in KERNEL_SOURCES:
        p = root / rel
        for f in sorted(p.rglob("*.py")) if p.is_dir() else [p]:
            h.update(str(f.relative_to(root)).encode())
            h.update(f.read_bytes())
    return h.hexdigest()


def host_machine_path() -> Path:
    """Where `sortfirst calibrate --host` writes the host machine by default (the project cache)."""
    from sortfirst.core.jit_cache import cache_root
    return cache_root() / "host.yaml"


def check_host_file(m) -> None:
    """A machine made by `calibrate --host` (it records when: cpu.calibrated) must describe this CPU
    and the kernels of this code; otherwise its prices are another machine's (InputError)."""
    cpu = dict(m.cpu)
    if "calibrated" not in cpu:
        return
    out = f" --out {m.source}" if m.source and m.source != str(host_machine_path()) else ""
    fix = f"run `sortfirst calibrate --host{out}`"
    here = cpu_description()["model"]
    if cpu.get("model") != here:
        raise InputError(f"machine file {m.source!r} was calibrated on CPU {cpu.get('model')!r}, this host is "
                         f"{here!r}: {fix}")
    if cpu.get("kernels_sha256") != kernels_digest():
        raise InputError(f"machine file {m.source!r} (calibrated {cpu.get('calibrated')}) is older than the kernels "
                         f"it prices (their code changed since): {fix}")


# ---- network -------------------------------------------------------------------------------------
def fit_network(bench: dict) -> dict:
    """Latency = median one-way time of messages <= 64 B; bandwidth = the largest message's size
    over its time less that start-up (each a median of repeats: a timing's noise moves it in
    proportion, where the slope between two sizes divides by a difference that noise can bring to
    zero); all-to-all: per-rank injection bandwidth."""
    pp = np.array(bench["pingpong"], dtype=np.float64)
    lat = float(np.median(pp[pp[:, 0] <= 64, 1]))
    n_max, t_max = pp[-1]
    bw = n_max / (t_max - lat if t_max > 2 * lat else t_max) / 1e6
    a2a = np.array(bench["alltoall"], dtype=np.float64)
    P = int(bench["P"])
    a2a_bw = float((P - 1) * a2a[-1, 0] / a2a[-1, 1] / 1e6)
    return {"latency_s": lat, "bandwidth_MBps": float(bw), "alltoall_MBps_per_rank": a2a_bw,
            "pingpong": bench["pingpong"], "alltoall": bench["alltoall"], "mpi_library": bench["mpi_library"],
            "curves": {kind: {P: pts} for kind, pts in bench.get("curves", {}).items()}}


def _netbench(P: int, repeat: int, mpiexec: str | None, timeout: float) -> dict:
    from . import launch
    with tempfile.TemporaryDirectory(prefix="sortfirst-netbench-") as tmp:
        out = Path(tmp) / "net.json"
        launch.run("sortfirst.experiments.mpi.netbench", [str(out), str(repeat)], P, mpiexec=mpiexec,
                   timeout=timeout, status_dir=tmp)
        return json.loads(out.read_text())


def measure_network(P: int = 2, repeat: int = 20, mpiexec: str | None = None, timeout: float = 300,
                    curve_ranks: tuple[int, ...] = ()) -> dict:
    """Ping-pong and all-to-all at P ranks, and the collective curves at P and every `curve_ranks`."""
    net = fit_network(_netbench(P, repeat, mpiexec, timeout))
    for q in curve_ranks:
        if q != P:
            for kind, pts in _netbench(q, max(3, repeat // 2), mpiexec, timeout)["curves"].items():
                net["curves"].setdefault(kind, {})[q] = pts
    return net


# ---- operation costs -----------------------------------------------------------------------------
def host_operation_costs(scene, regions: int = 24, repeat: int = 3, seed: int = 0) -> dict[str, tuple[float, str]]:
    """Seconds per operation of every vocabulary name on this host (one thread, best of `repeat`,
    kernels compiled first), each with how it was measured: op -> (seconds, source)."""
    from sortfirst.experiments.calibration import regression_samples
    from sortfirst.experiments.calibration.nnls import nnls
    import numba
    numba.set_num_threads(1)
    sc = scene
    out: dict[str, tuple[float, str]] = {}

    from sortfirst.algorithms.render.renderer import resolve_for
    from sortfirst.algorithms.render.transfer_function import default_path, load
    # the transfer function the MPI frame renders with (frame.py): its cost per pixel is not a constant's
    X, t = regression_samples(sc, regions, repeat, seed, transfer=resolve_for(sc, load(default_path(sc.dataset))))
    A = np.column_stack([np.ones(len(t)), X])
    w = 1.0 / np.maximum(t, 1e-9)
    coef = nnls(A * w[:, None], t * w)
    forced = coef[1] <= 0
    if forced:  # N_T collinear with N_S on a small scene: the best fit with alpha_T kept in it
        coef = nnls(A * w[:, None], t * w, keep=1)
        if coef[1] <= 0:
            raise InputError(f"calibrate --host: no fit of the region times of {sc.dataset} view {sc.view} "
                             "with alpha_T > 0; time more regions")
    for op, c in zip(("render_triangle", "render_span", "render_pixel"), coef[1:]):
        out[op] = (float(c), f"NNLS of t = c0 + aT N_T + aS N_S + aP N_P over {len(t)} regions of "
                             f"{sc.dataset} view {sc.view} (calibrate.regression_samples, 1 thread), unscaled"
                             + (" (alpha_T kept in the fit)" if forced else ""))

    # every other operation: the same micro-benchmarks of the project's kernels as the CC
    # calibration (experiments/calibration/__init__.py), unscaled; the record is the one this program sends
    from sortfirst.experiments.calibration import host_unit_costs

    for op, u in host_unit_costs(repeats=max(3, repeat), seed=seed, record_bytes=4 * RECORD_WORDS).items():
        out[op] = (u.seconds, f"{u.kernel} (experiments/calibration/__init__.py; median {u.median:.3g} s, "
                              f"IQR {u.q1:.3g}..{u.q3:.3g} s over {u.repeats} timings), unscaled")
    missing = set(VOCABULARY) - set(out)
    if missing:
        raise RuntimeError(f"host_operation_costs: no measurement for {sorted(missing)}")
    return out


# ---- the machine file ------------------------------------------------------------------------------
def host_machine(net: dict, costs: dict[str, tuple[float, str]], nodes: int | None = None,
                 name: str = "host", kernels: dict | None = None, kernel_fit: dict | None = None) -> dict:
    """The machine YAML mapping (machine_models format)."""
    cpu = cpu_description()
    nodes = int(nodes or cpu["cores"])
    today = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    return {
        "name": name,
        "description": f"this host: {cpu['model']}, {cpu['cores']} cores, {net['mpi_library']}; "
                       f"calibrated {today} by sortfirst calibrate --host",
        "nodes": max(nodes, 2),
        "cpu": {"model": cpu["model"], "cores": cpu["cores"], "mpi_library": net["mpi_library"],
                "calibrated": today, "python": platform.python_version(), "kernels_sha256": kernels_digest()},
        "network": {"topology": "crossbar",
                    "bandwidth_MBps": round(float(net["bandwidth_MBps"]), 3),
                    "latency_s": float(f"{net['latency_s']:.4g}"), "switch_delay_s": 0.0},
        "cpu_scale": 1.0,
        "costs": {op: float(f"{costs[op][0]:.5g}") for op in VOCABULARY},
        "program": {"primitive_bytes": 4 * RECORD_WORDS},
        **({"kernels": {k: {c: float(f"{v:.5g}") for c, v in pr.items()} for k, pr in kernels.items()}}
           if kernels else {}),
        **({"collective_curves": {kind: {int(P): [[int(b), float(f"{t:.5g}")] for b, t in pts]
                                         for P, pts in sorted(by_p.items())}
                                  for kind, by_p in net["curves"].items()}} if net.get("curves") else {}),
        "assumptions": [
            f"latency_s: median one-way MPI ping-pong time of messages <= 64 B between 2 ranks ({net['mpi_library']})",
            "bandwidth_MBps: the largest MPI ping-pong message (4 MB) over its one-way time less the start-up latency",
            f"all-to-all measured {net['alltoall_MBps_per_rank']:.1f} MB/s injected per rank (4 MB per pair); "
            "not used by the model, which shares no link on a crossbar",
            "topology crossbar: ranks of one host talk through shared memory; memory-bandwidth contention "
            "between ranks is not modelled",
            "nodes: one rank per core; more ranks (oversubscribed) are predicted as if each had its own core",
            f"program.primitive_bytes: {4 * RECORD_WORDS}, the record the MPI frame migrates (experiments/mpi/frame.py)",
            "kernels: every kernel a phase of the MPI frame runs, timed inside the MPI frame on the calibration "
            "views (experiments/mpi/kernels.py), t = call + box x boxes + sum price_op x count_op by NNLS per kernel; they price "
            "the counts the kernels did (Compute.kernel_counts)",
            "collective_curves: MPI Allreduce (float64) and the frame's Alltoall + Alltoallv of 52-byte records, "
            "slowest rank between barriers, median, against bytes per rank at each measured P "
            "(experiments/mpi/netbench.py); T_GS and T_R's migration are priced from them",
        ] + [f"{op}: {src}" for op, (_, src) in costs.items()]
          + [f"kernels.{k}: {f['samples']} timings, median relative residual {f['median_rel_residual']:.2f}"
             for k, f in (kernel_fit or {}).items()],
    }


def write_machine(path: Path, doc: dict) -> None:
    import yaml

    from sortfirst.core.files import atomic_write
    from sortfirst.machine_models.spec import validate
    validate(doc, str(path))  # the loader's own checks before anything is written
    path.parent.mkdir(parents=True, exist_ok=True)
    text = "# Machine model of this host, measured by `sortfirst calibrate --host`.\n" + yaml.safe_dump(doc, sort_keys=False)
    atomic_write(path, lambda tmp: Path(tmp).write_text(text))


# ---- `sortfirst calibrate --host` --------------------------------------------------------------------
def calibrate_host(args, out_path: Path | None = None) -> dict:
    """`sortfirst calibrate --host`: the machine file of this host."""
    from sortfirst.algorithms.scene.build import build_scene
    from . import launch
    if args.host_ranks < 2:
        raise InputError(f"--host-ranks {args.host_ranks}: the network benchmark needs >= 2 ranks")
    if args.regions < 4 or args.repeat < 1:
        raise InputError("--regions must be >= 4 and --repeat >= 1")
    path = out_path or host_machine_path()
    # the ranks only exchange messages: up to MAX_OVERSUBSCRIBE per core (a 1-core host runs 2)
    launch.check_ranks(args.host_ranks, oversubscribe=True, mpiexec=args.mpiexec)
    launch.launcher(args.host_ranks, args.mpiexec)  # no MPI -> exit 2 before any work
    from sortfirst.algorithms.catalog import TABLE1
    from sortfirst.machine_models.spec import validate
    from .kernels import CALIBRATION_VIEWS, calibration_ranks, host_kernel_prices
    from sortfirst.algorithms.scene.views import parse_view
    views = [str(v) for v in (args.host_views or CALIBRATION_VIEWS)]
    for v in views:
        parse_view(v)  # a view that is not one: exit 2 naming it, before any work
    if len(set(views)) < len(views):
        raise InputError(f"--host-views {' '.join(views)}: a view is given twice")
    from sortfirst.algorithms.scene.views import check_screen
    W, H = args.host_width, args.host_height
    check_screen(W, H)  # a screen that cannot be one: exit 2, before any work
    ranks = calibration_ranks(launch.host_cores() if not args.mpiexec else 4)
    for P in ranks:  # the calibration frames (oversubscribed only on a 1-core host), before any work
        launch.check_ranks(P, oversubscribe=True, mpiexec=args.mpiexec)
    scene = build_scene(args.host_dataset, views[0], W, H, args.data_dir)
    net = measure_network(args.host_ranks, mpiexec=args.mpiexec, curve_ranks=(2, 4))
    costs = host_operation_costs(scene, args.regions, args.repeat, args.seed)
    if costs["render_triangle"][0] <= 0:
        raise InputError("calibrate --host: the render fit gave alpha_T = 0; try more --regions or --repeat")
    # the model so far (micro-benchmarked ops, the region regression's render, measured curves):
    # what prices the calibration frames' communication and gives their weighted model its alphas
    base = validate(host_machine(net, costs), "host")
    kernels, fit, render, bb = host_kernel_prices(args.host_dataset, views, list(TABLE1), base, ranks,
                                              repeat=args.repeat, data_dir=args.data_dir,
                                              mpiexec=args.mpiexec, size=(W, H))
    if render["render_triangle"] > 0:  # the render as the frame runs it replaces the regression's
        where = (f"{render['samples']} rank regions of the MPI frames of {args.host_dataset} views "
                 f"{', '.join(views)} (P = {', '.join(map(str, ranks))}, every algorithm, both models; "
                 f"{W} x {H}; CPU seconds, median of {args.repeat} frames), NNLS of t = c0 + aT N_T + aS N_S + aP N_P "
                 f"on relative residuals (c0 = {render['c0']:.3g} s not priced; median residual "
                 f"{render['median_rel_residual']:.2f}), unscaled")
        costs = {**costs, **{op: (render[op], where) for op in ("render_triangle", "render_span", "render_pixel")}}
    else:  # regions too small to separate the terms (a tiny scene): the region regression stays, and says so
        costs = {**costs, **{op: (costs[op][0], costs[op][1] + f"; the {render['samples']} rank regions of the "
                                  "calibration frames gave no fit with aT > 0")
                             for op in ("render_triangle", "render_span", "render_pixel")}}
    if bb["bbox_create"]:  # T_BB as the frame runs it replaces the micro-benchmark's price
        costs = {**costs, "bbox_create": (bb["bbox_create"], (
            f"NNLS on relative residuals of every rank's T_BB in the same MPI frames ({bb['samples']} samples, "
            f"t = call + bbox_create x triangles of the share + box x boxes kept after culling: kernels.bbox, "
            f"median residual {bb['median_rel_residual']:.2f}), unscaled"))}
        kernels = {**kernels, "bbox": {KERNEL_CALL: bb["call"], "bbox_create": bb["bbox_create"],
                                       **({KERNEL_BOX: bb["box"]} if bb["box"] > 0 else {})}}
        fit = {**fit, "bbox": {"samples": bb["samples"], "call_s": bb["call"], "box_s": bb["box"],
                               "median_rel_residual": bb["median_rel_residual"]}}
    doc = host_machine(net, costs, kernels=kernels, kernel_fit=fit)
    write_machine(path, doc)
    return {"written": str(path), "machine": doc["name"], "description": doc["description"],
            "nodes": doc["nodes"], "network": doc["network"], "costs": doc["costs"],
            "kernels": doc.get("kernels", {}), "kernel_fit": fit, "render_fit": render, "bbox_fit": bb,
            "collective_curves": doc.get("collective_curves", {}),
            "alltoall_MBps_per_rank": net["alltoall_MBps_per_rank"]}

"""What T_BB's time depends on: the MPI frame's box kernel timed in one process, per rank share.

For every dataset, view and rank of P = 2 and 4 (block shares of the full triangle list) the
kernel the frame's T_BB runs (scene.build.scene_from_arrays on the share, then the scene rows of
its kept boxes) is timed, CPU seconds, the fastest of --repeat rounds that each time every share once
(time_rounds): the host's fast speed level for every share alike, not its spread
(benchmarks/validation/host_speed.py measures that). Two models are fitted on the
calibration views of the host dataset at P = 2 (as `calibrate --host` fits them) and checked on
views 0 and 3 of every dataset at P = 2 and 4:

- per share: t = a N (N triangles of the share: the paper's T_BB, the model before the kept boxes);
- per share and kept box: t = call + a N + b K (K boxes kept after culling: kernels.bbox).

    .venv/bin/python benchmarks/validation/t_bb_model.py [--datasets bluntfin lox-post] [--repeat 7]

writes benchmarks/results/t_bb_model.json (then `benchmarks/generators/report.py --stamp t_bb_model`).
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks" / "generators"))
from report import write_result  # noqa: E402  (the result file's format, one definition)
MODELS = {"per share": (1,), "per share and kept box": (0, 1, 2)}  # columns of [1, N, K]


def _args(argv):
    from sortfirst.experiments.mpi.kernels import CALIBRATION_VIEWS
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--datasets", nargs="+", default=["bluntfin", "lox-post"])
    p.add_argument("--host-dataset", default="bluntfin", help="the dataset whose calibration views fit the models")
    p.add_argument("--calibration-views", nargs="+", default=list(CALIBRATION_VIEWS))
    p.add_argument("--views", nargs="+", default=["0", "3"], help="the views the fits are checked on")
    p.add_argument("--P", nargs="+", type=int, default=[2, 4])
    p.add_argument("--size", type=int, default=512)
    p.add_argument("--repeat", type=int, default=15, help="rounds (each times every share once)")
    p.add_argument("--json-out", default=str(ROOT / "benchmarks" / "results" / "t_bb_model.json"))
    p.add_argument("--smoke", action="store_true", help="a tiny synthetic grid, output to a temporary file")
    a = p.parse_args(argv)
    if a.smoke:
        import tempfile
        grid = "synthetic:dims=10x10x10,seed=0"
        a.datasets, a.host_dataset, a.size, a.repeat = [grid], grid, 64, 2
        a.json_out = str(Path(tempfile.mkdtemp(prefix="t-bb-")) / "t_bb_model.json")
    return a


def shares(dataset: str, views: list[str], Ps: list[int], size: int) -> list[tuple[list, object]]:
    """[([dataset, view, P, rank, N, K], the frame's T_BB kernel on that share)] per rank share."""
    from sortfirst.algorithms.scene import datasets
    from sortfirst.algorithms.scene.build import scene_from_arrays, triangles_cached
    from sortfirst.algorithms.scene.views import parse_view, project
    from sortfirst.experiments.mpi.frame import home_of_full
    ds = datasets.load(dataset, None)
    tris, interior = triangles_cached(ds)
    out = []
    for view in views:
        label, az, el = parse_view(view)
        screen = project(ds.xyz, az, el, size, size)
        sc = scene_from_arrays(ds.name, label, screen, ds.scalar, tris, interior, size, size, ds.real)
        for P in Ps:
            home = home_of_full(sc.triangles_total, P, "block", 0)
            for r in range(P):
                own = np.flatnonzero(home == r)

                def boxes(own=own, label=label, screen=screen, sc=sc):  # Rank._create_boxes of the MPI frame
                    local = scene_from_arrays(ds.name, label, screen, ds.scalar, tris[own], interior[own],
                                              size, size, ds.real)
                    return np.searchsorted(sc.source, own[local.source])
                out.append(([dataset, view, P, r, int(own.size), len(boxes())], boxes))
    return out


def time_rounds(cases: list[tuple[list, object]], rounds: int) -> list[list]:
    """Every case's row with its CPU seconds, the fastest of `rounds` rounds that each time every
    case once: each case is sampled across the whole run, so the host's slow stretches (seconds
    long, host_speed.py) fall on all cases alike and the minimum is the same speed level for all."""
    best = np.full(len(cases), np.inf)
    for _ in range(rounds):
        for i, (_, kernel) in enumerate(cases):
            c = time.process_time()
            kernel()
            best[i] = min(best[i], time.process_time() - c)
    return [row + [float(t)] for (row, _), t in zip(cases, best)]


def fit(rows: list[list], cols: tuple[int, ...]) -> np.ndarray:
    """NNLS on relative residuals of t over the columns `cols` of [1, N, K] (kernels.fit_bbox's form)."""
    from sortfirst.experiments.calibration.nnls import nnls
    A = np.array([[1.0, r[4], r[5]] for r in rows])[:, cols]
    t = np.array([r[6] for r in rows])
    w = 1.0 / np.maximum(t, 1e-12)
    return nnls(A * w[:, None], t * w)


def errors(rows: list[list], cols: tuple[int, ...], coef: np.ndarray) -> np.ndarray:
    A = np.array([[1.0, r[4], r[5]] for r in rows])[:, cols]
    t = np.array([r[6] for r in rows])
    return (A @ coef - t) / t


def main(argv=None) -> int:
    a = _args(argv)
    load_start = os.getloadavg()
    checked = [c for ds in a.datasets for c in shares(ds, a.views, a.P, a.size)]
    calib = shares(a.host_dataset, a.calibration_views, [2], a.size)
    timed = time_rounds(checked + calib, a.repeat)
    checked, calib = timed[:len(checked)], timed[len(checked):]
    out_rows, notes = [], []
    for name, cols in MODELS.items():
        coef = fit(calib, cols)
        e_cal, e = errors(calib, cols, coef), errors(checked, cols, coef)
        prices = ", ".join(f"{lbl} {v:.3g}" for lbl, v in zip(("call s", "a s/triangle", "b s/kept box"), [
            coef[list(cols).index(i)] if i in cols else 0.0 for i in range(3)]))
        notes.append(f"{name}: {prices}; on the calibration shares median |error| {100 * np.median(np.abs(e_cal)):.1f}%; "
                     f"on the checked views median |error| {100 * np.median(np.abs(e)):.1f}%, signed median "
                     f"{100 * np.median(e):+.1f}%, largest {100 * np.abs(e).max():.1f}%")
        for r, err in zip(checked, e):
            out_rows.append([name, *r, float(err)])
    notes.insert(0, f"fitted on {a.host_dataset} views {', '.join(a.calibration_views)} at P = 2; checked on "
                    f"{', '.join(a.datasets)} views {', '.join(a.views)} at P = {', '.join(map(str, a.P))}; "
                    f"{a.size} x {a.size}; CPU seconds, fastest of {a.repeat} rounds that each time every share once")
    write_result(a.json_out, "benchmarks/validation/t_bb_model.py", argv or sys.argv[1:],
                 "T_BB's time against the triangles of a share and the boxes it keeps",
                 ["model", "dataset", "view", "P", "rank", "triangles", "kept", "seconds", "error"], out_rows, notes,
                 load_start)
    print("\n".join(notes))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

"""How well T_render's linear model fits the renderer itself, at one speed level of the host.

The host model prices a region's render as t = a_T N_T + a_S N_S + a_P N_P (Eq. 1's terms, fitted
by `calibrate --host` to the ranks' regions of MPI frames on the calibration views). This checks
the model without MPI and without the host's two speeds: every region of the P = 2 decompositions
of --algorithms, on the calibration views of the host dataset and on views 0 and 3 of every
dataset, is rendered from its classified triangles on one thread, CPU seconds, the fastest of
--repeat interleaved rounds (t_bb_model.time_rounds); the model is fitted on the calibration
regions as `calibrate --host` fits it (kernels.fit_render) and its error on the others reported.

    .venv/bin/python benchmarks/validation/render_model.py [--datasets bluntfin lox-post] [--repeat 5]

writes benchmarks/results/render_model.json (then `benchmarks/generators/report.py --stamp render_model`).
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(ROOT / "benchmarks" / "generators"))
from report import write_result  # noqa: E402  (the result file's format, one definition)
from t_bb_model import time_rounds  # noqa: E402  (the interleaved best-of timing, one definition)


def _args(argv):
    from sortfirst.experiments.mpi.kernels import CALIBRATION_VIEWS
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--datasets", nargs="+", default=["bluntfin", "lox-post"])
    p.add_argument("--host-dataset", default="bluntfin", help="the dataset whose calibration views fit the model")
    p.add_argument("--calibration-views", nargs="+", default=list(CALIBRATION_VIEWS))
    p.add_argument("--views", nargs="+", default=["0", "3"], help="the views the fit is checked on")
    p.add_argument("--algorithms", nargs="+", default=["HHD", "OHD", "ORB-I", "OJD-E"])
    p.add_argument("--size", type=int, default=512)
    p.add_argument("--repeat", type=int, default=5, help="rounds (each renders every region once)")
    p.add_argument("--json-out", default=str(ROOT / "benchmarks" / "results" / "render_model.json"))
    p.add_argument("--smoke", action="store_true", help="a tiny synthetic grid, output to a temporary file")
    a = p.parse_args(argv)
    if a.smoke:
        import tempfile
        grid = "synthetic:dims=10x10x10,seed=0"
        a.datasets, a.host_dataset, a.size, a.repeat, a.algorithms = [grid], grid, 64, 2, ["HHD"]
        a.json_out = str(Path(tempfile.mkdtemp(prefix="render-model-")) / "render_model.json")
    return a


def regions(dataset: str, views: list[str], algorithms: list[str], size: int) -> list[tuple[list, object]]:
    """[([dataset, view, algorithm, region, N_T, N_S, N_P], that region's render)] for every region
    of every algorithm's P = 2 decomposition (count model), as a rank of the MPI frame renders it."""
    from sortfirst.algorithms.decompose.registry import decompose, default_mesh, get
    from sortfirst.algorithms.render import regions as rr
    from sortfirst.algorithms.render.renderer import region_triangles, render, resolve_for
    from sortfirst.algorithms.render.transfer_function import default_path, load
    from sortfirst.algorithms.scene.build import build_scene
    from sortfirst.algorithms.workload.context import WorkloadContext
    out = []
    for view in views:
        sc = build_scene(dataset, view, size, size, None)
        tf = resolve_for(sc, load(default_path(sc.dataset)))
        ctx = WorkloadContext.from_scene(sc)
        for alg in algorithms:
            n = default_mesh(size, size) if get(alg).uses_mesh else None
            d = decompose(alg, ctx, 2, n)
            for k, tris in enumerate(region_triangles(d.indptr, d.indices, 2)):
                mask = rr.mask(d.owner == k)

                def draw(tris=tris, mask=mask, sc=sc, tf=tf):
                    return render(sc, tf, region=mask, triangles=tris, threads=1, checked=True)
                r = draw()
                if r.N_T:
                    out.append(([dataset, view, alg, k, int(r.N_T), int(r.N_S), int(r.N_P)], draw))
    return out


def main(argv=None) -> int:
    from sortfirst.experiments.calibration import one_thread
    from sortfirst.experiments.mpi.kernels import fit_render
    a = _args(argv)
    load_start = os.getloadavg()
    with one_thread():
        checked = [c for ds in a.datasets for c in regions(ds, a.views, a.algorithms, a.size)]
        calib = regions(a.host_dataset, a.calibration_views, a.algorithms, a.size)
        timed = time_rounds(checked + calib, a.repeat)
    checked, calib = timed[:len(checked)], timed[len(checked):]
    f = fit_render([(r[7], tuple(float(x) for x in r[4:7])) for r in calib])
    coef = np.array([f["render_triangle"] or 0.0, f["render_span"] or 0.0, f["render_pixel"] or 0.0])

    def err(rows):
        X = np.array([r[4:7] for r in rows], dtype=np.float64)
        t = np.array([r[7] for r in rows])
        return (f["c0"] + X @ coef - t) / t  # the fit as it was made (c0 is not priced by the model)
    e, e_cal = err(checked), err(calib)
    rows = [[*r, float(x)] for r, x in zip(checked, e)]
    by = {}
    for r in rows:
        by.setdefault((r[0], r[1]), []).append(r[8])
    notes = [f"fitted on {a.host_dataset} views {', '.join(a.calibration_views)} ({len(calib)} regions); checked "
             f"on {', '.join(a.datasets)} views {', '.join(a.views)} ({len(checked)} regions); regions of the P = 2 "
             f"decompositions of {', '.join(a.algorithms)} (count model), {a.size} x {a.size}; one thread, CPU "
             f"seconds, fastest of {a.repeat} interleaved rounds",
             f"fit: c0 {f['c0']:.3g} s, a_T {coef[0]:.3g}, a_S {coef[1]:.3g}, a_P {coef[2]:.3g} s; on its own regions "
             f"median |error| {100 * np.median(np.abs(e_cal)):.1f}%",
             f"on the checked regions: median |error| {100 * np.median(np.abs(e)):.1f}%, signed median "
             f"{100 * np.median(e):+.1f}%, largest {100 * np.abs(e).max():.1f}%"]
    notes += [f"{ds} view {v}: signed median {100 * np.median(x):+.1f}% over {len(x)} regions" for (ds, v), x in by.items()]
    write_result(a.json_out, "benchmarks/validation/render_model.py", argv or sys.argv[1:],
                 "T_render's linear model against the renderer, at one speed level of the host",
                 ["dataset", "view", "algorithm", "region", "N_T", "N_S", "N_P", "seconds", "error"], rows, notes,
                 load_start)
    print("\n".join(notes))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

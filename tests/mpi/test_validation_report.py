"""The MPI validation's report (benchmarks/validation/validate_mpi.py), without running MPI: the
results file read back gives the rows it was written from, and the P = 2 goals are the medians
of |error| against wall time and against the ranks' CPU time, each computed here by hand."""
from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def vm():
    spec = importlib.util.spec_from_file_location("validate_mpi", ROOT / "benchmarks" / "validation" / "validate_mpi.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _rows(vm, rng, n=6):
    rows = []
    for k in range(n):
        meas = {ph: float(rng.uniform(0.01, 1.0)) for ph in vm.PHASES}
        cpu = {ph: meas[ph] * float(rng.uniform(0.3, 1.0)) for ph in vm.PHASES}
        pred = {ph: meas[ph] * float(rng.uniform(0.5, 1.5)) for ph in vm.PHASES}
        meas["T_gather"] = cpu["T_gather"] = 0.0  # a phase not measured: no error
        err = lambda m: {ph: (pred[ph] - m[ph]) / m[ph] if m[ph] > 0 else None for ph in vm.PHASES}  # noqa: E731
        rows.append({"dataset": "d", "view": "0", "workload": "count", "P": 2, "algorithm": "AB"[k % 2],
                     "oversubscribed": False, "image_equal": True, "counts_equal": True, "measured": meas,
                     "predicted": pred, "error": err(meas), "measured_cpu": cpu, "error_cpu": err(cpu),
                     "load_average": {"start": [1.0, 1.0, 1.0], "end": [2.0, 2.0, 2.0]}})
    return rows


def _results_file(vm, rows) -> dict:
    cols = ["dataset", "view", "workload", "P", "algorithm", "oversubscribed", "image_equal", "counts_equal"] + \
        [f"{k}_{ph}" for k in ("measured", "predicted", "error", "measured_cpu") for ph in vm.PHASES]
    table = [[r[c] for c in cols[:8]] + [r[k][ph] for k in ("measured", "predicted", "error", "measured_cpu")
                                         for ph in vm.PHASES] for r in rows]
    return json.loads(json.dumps({"columns": cols, "rows": table}))


def test_results_file_reads_back_to_its_rows(vm):
    rows = _rows(vm, np.random.default_rng(0))
    back = vm.rows_from_json(_results_file(vm, rows))
    for a, b in zip(rows, back):
        for k in ("measured", "predicted", "error", "measured_cpu"):
            assert a[k] == b[k]
        assert b["error_cpu"]["T_gather"] is None
        assert b["error_cpu"] == pytest.approx({ph: v for ph, v in a["error_cpu"].items()})


@pytest.mark.parametrize("cpu", [False, True])
def test_goals_are_the_medians_of_wall_or_cpu_error(vm, cpu):
    rows = _rows(vm, np.random.default_rng(1))
    key = "error_cpu" if cpu else "error"
    got = {w: (m, g, ok) for w, m, g, ok in vm.target_rows(rows, cpu=cpu)}
    for ph, goal in vm.TARGETS.items():
        med = float(np.median([abs(r[key][ph]) for r in rows]))
        assert got[ph] == (pytest.approx(med), goal, med <= goal)
    for a in "AB":
        med = float(np.median([abs(r[key]["total"]) for r in rows if r["algorithm"] == a]))
        assert got[f"{a} total"][0] == pytest.approx(med)
    text = vm.tables(rows)
    assert "median error (wall)" in text and "median error (CPU)" in text


def test_repeatability_pairs_the_p1_renders_of_the_count_and_weighted_runs(vm):
    """The host's spread is |count - weighted| / the smaller of each (dataset, view)'s P = 1 render,
    computed here by hand; a view with only one of the two runs, and P = 2 rows, give no pair."""
    def row(ds, view, wl, P, t):
        return {"dataset": ds, "view": view, "workload": wl, "P": P, "measured": {"T_render": t}}
    rows = [row("a", "0", "count", 1, 0.30), row("a", "0", "weighted", 1, 0.20), row("a", "3", "count", 1, 0.5),
            row("b", "0", "weighted", 1, 0.40), row("b", "0", "count", 1, 0.44), row("b", "0", "count", 2, 9.0)]
    got = vm.repeatability(rows)
    assert [(d, v) for d, v, *_ in got] == [("a", "0"), ("b", "0")]
    assert [q for *_, q in got] == pytest.approx([0.10 / 0.20, 0.04 / 0.40])
    assert "median 30.0%, largest 50.0%" in "\n".join(vm.repeatability_section(rows))
    assert vm.repeatability_section(rows[2:4]) == []


def test_frame_spread_is_the_render_cpu_range_of_one_measurements_frames(vm):
    """(max - min) / min of the slowest rank's T_render CPU seconds over the timed frames, by hand;
    oversubscribed rows and rows of one frame stay out of the section's numbers."""
    def row(ts, over=False):
        return {"P": 2, "oversubscribed": over, "frames_cpu": {"T_render": ts}}
    assert vm.frame_spread(row([0.2, 0.3, 0.25])) == pytest.approx(0.5)
    assert vm.frame_spread(row([0.2])) is None and vm.frame_spread({}) is None
    rows = [dict(r, spread_render_cpu=vm.frame_spread(r))
            for r in (row([0.10, 0.105]), row([0.2, 0.3]), row([0.1, 0.19]), row([1.0, 9.0], over=True), row([0.4]))]
    text = "\n".join(vm.repeatability_section(rows))
    assert "median 50.0%, 90th percentile 82.0%, largest 90.0%; 2 of 3 measurements spread more than 10%" in text
    assert "Minutes apart" not in text  # no P = 1 pair among these rows

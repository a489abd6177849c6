"""The paper regression suite (marker `paper`): Tables 2-4 (Table 1 in test_registry.py) and every
Section 9 claim of sortfirst.experiments.analysis.claims, each judged on the range the paper measured it on.

A claim that does not reproduce on our data is listed in DOES_NOT_REPRODUCE (claim id -> the
measured reason) and runs as xfail(strict=True): if it starts to hold, the suite says so, and a
claim that stops holding fails. The list is data in one place so that a model change (costs, the
global sum, phase accounting) is followed by re-running the suite and editing this dict only.

Stated reductions, to keep `make test` fast (the full reproduction is `sortfirst run reproduce`):
- metrics (Figs. 7, 9): bluntfin and lox-post, views 0 and 3, P in {4, 16, 64}, mesh 512, no
  simulation (LI and r do not depend on it);
- mesh (Fig. 8): bluntfin view 0, P = 16, meshes {128, 256, 512};
- times (Figs. 10, 11): bluntfin views 0 and 3, P in {2, 4, 8, 16}, mesh 512 (Fig. 11: view 0,
  meshes {128, 256, 512}), ordered-channel simulation (max-plus) on parsytec-cc;
- speedups (Figs. 12-14): bluntfin views 0 and 3, P = 16, count and weighted models.
The pinned sequential-time predictions of lox-post and delta-wing are regression snapshots, not
paper checks: tests/experiments/test_snapshots.py.
"""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from sortfirst.algorithms.decompose.registry import NAMES, decompose
from sortfirst.algorithms.workload.context import WorkloadContext
from sortfirst.experiments.analysis import claims
from helpers.data import real_data_available, skip_without_data

pytestmark = pytest.mark.paper

# claim id -> why it does not reproduce here (the measurement, from this suite's reduced sweep).
# Re-measure after any model change: `pytest -m paper tests/experiments/test_paper_regression.py -rA -s`
# prints every verdict (VERDICT lines). Measured 2026-12-24 on parsytec-cc with the derived prices
# (machine_models/derivations/cc_costs.yaml, docs/calibration.md), the near-first global sum and the
# partitioner's estimated alphas, the claims read as the paper writes them (experiments/analysis/claims.py). Entries
# marked (sim) hang on simulated times, so the machine's prices, the global-sum algorithm and the
# phase accounting can move them.
DOES_NOT_REPRODUCE: dict[str, str] = {
    # replication, load imbalance and the mesh (no simulation)
    "r-exact-order": "holds at 1/2 measured P (not P=16); P=16: ORB-1D 16.9, RD 16.1, HJD 17.7, OJD-E 17.1; simulated P=64 (not judged): holds at 0/1",
    "r-gpd-best-iah": "holds at 1/2 measured P (not P=4); P=4: best IAH ORB-I (4.6%), GPD 7.5%; simulated P=64 (not judged): holds at 1/1",
    "mesh-ojdi-orbi-finest": "best at mesh 512 in OJD-I 1/1, ORB-I 0/1 instances",
    "mesh-others-peak-coarser": "best below mesh 512 in GPD 0/1, HCD 0/1, ORBMM-M 1/1, ORBMM-Q 1/1 instances",
    "li-top3-order": "holds at 1/2 measured P (not P=16); P=16: OJD-E 22.1, ORB-1D 27.9, HJD 25.8; simulated P=64 (not judged): holds at 0/1",
    "li-1d-poor": "holds at 0/2 measured P (not P=4, 16); P=16: HHD 59.7%, OHD 52.8%, worst 2D but HCD 57.9%; simulated P=64 (not judged): holds at 1/1",
    "li-iah-between": "holds at 1/2 measured P (not P=4); P=4: OJD-E 6.7% < IAH but HCD 6.6..9.6% < 1D 11.1%; simulated P=64 (not judged): holds at 1/1",
    "li-orbmm-beat-orbi": "holds at 0/2 measured P (not P=4, 16); P=16: Q, M, ORB-I 38.8/33.6/33.4; simulated P=64 (not judged): holds at 0/1",
    "li-orbmm-best-iah-small-P": "holds at 0/1 measured P (not P=4); P=4: ORBMM Q/M 7.8/6.6% vs best other IAH 6.9%",
    "li-orbmm-m-vs-q": "P=4: M 6.6% vs Q 7.8%; P=64: M 108.7% vs Q 116.0%",
    "li-gpd-best-iah": "P=64: best IAH ORB-I (101.9%), GPD 122.5%",
    "li-hcd-worst-2d": "holds at 1/2 measured P (not P=16); P=16: worst other 2D RD (57.9%), HCD 52.7%; simulated P=64 (not judged): holds at 0/1",
    # times and speedups (sim)
    "t-dec-falls-P": "(sim) falling in P for 8/12 algorithms (not: GPD, OJD-E, ORBMM-M, RD)",
    "t-bb-dominates-P4": "(sim) P=4: T_BB is the largest phase for 3/12 algorithms (not: GPD T_S, HCD T_R, OJD-E T_GS, OJD-I T_WL, ORB-1D T_S, ORB-I T_WL, ORBMM-M T_S, ORBMM-Q T_R, RD T_GS)",
    "t-gs-grows-P": "(sim) T_GS rising in P, by less than 3x from P=2 to 16, for 11/12 algorithms (growth 2.40..5.14x) (not: HJD)",
    "t-gs-exact-4x-iah": "(sim) holds at 0/4 measured P (not P=2, 4, 8, 16); P=16: exact-model T_GS / IAH T_GS: OJD-I 4.01, ORB-I 4.01, ORBMM-Q 4.01, ORBMM-M 4.01, HCD 4.01, GPD 1.34 (4 +- 10.1%)",
    "t-s-grows-P": "(sim) T_S rising in P for 11/12 algorithms (not: ORB-1D)",
    "t-r-falls-P": "(sim) T_R falling in P for 9/12 algorithms (not: HHD, OHD, ORB-1D)",
    "t-r-inverse-smaller": "(sim) holds at 1/4 measured P (not P=2, 8, 16); P=16: slowest inverse-mapping HHD 38.5 ms vs fastest other ORB-I 35.2 ms",
    "speedup-total-10.7": "(sim) best P=16 speedup (weighted) 12.19 (HHD) vs paper 10.7: +14.0% (tolerance +-10.1%)",
}

# Table 1 (the registry's taxonomy) is checked in tests/decompose/test_registry.py::test_table1_taxonomy (marker paper).


def _uniform(N: int) -> WorkloadContext:
    """One 1x1 box on every pixel of an N x N screen: the uniform workload of Table 2."""
    y, x = np.mgrid[0:N, 0:N]
    b = np.stack([x.ravel(), y.ravel(), x.ravel(), y.ravel()], 1).astype(np.int32)
    return WorkloadContext(b, N, N)


@pytest.mark.parametrize("P", [4, 16])
def test_table2_uniform(P):
    N = 64
    ctx = _uniform(N)
    s = int(round(P ** 0.5))
    for name in ("HHD", "OHD"):
        d = decompose(name, ctx, P).summary()
        assert (d["total_perimeter"], d["junction_weight"]) == ((P - 1) * N, 0)
    d = decompose("RD", ctx, P, mesh=N).summary()
    assert (d["total_perimeter"], d["junction_weight"]) == (2 * (s - 1) * N, 3 * (s - 1) ** 2)
    for name in ("OJD-E", "HJD"):  # uniform: stripes cut alike, so junctions may align (<= 4(s-1)^2)
        d = decompose(name, ctx, P, mesh=N).summary()
        assert d["total_perimeter"] == 2 * (s - 1) * N
        assert 3 * (s - 1) ** 2 <= d["junction_weight"] <= 4 * (s - 1) ** 2
    d = decompose("ORB-1D", ctx, P).summary()
    assert d["total_perimeter"] <= 2 * (s - 1) * N


def test_table3_operation_counts():
    """Instrumented counts against Table 3's formulas, from the boxes alone."""
    rng = np.random.default_rng(3)
    W = H = 96
    x0 = rng.integers(0, W, 3000)
    y0 = rng.integers(0, H, 3000)
    b = np.stack([x0, y0, np.minimum(W - 1, x0 + rng.integers(0, 9, 3000)),
                  np.minimum(H - 1, y0 + rng.integers(0, 9, 3000))], 1).astype(np.int32)
    ctx = WorkloadContext(b, W, H)
    n = 32
    cb = ctx.mesh(n).cell_boxes(b).astype(np.int64)
    h, w = cb[:, 3] - cb[:, 1] + 1, cb[:, 2] - cb[:, 0] + 1

    def fill_inc(name, mesh=None):
        d = decompose(name, ctx, 16, mesh=mesh)
        return sum(s.counts["array_inc"].sum() for s in d.work.steps
                   if getattr(s, "phase", "") == "T_WL" and "array_inc" in getattr(s, "counts", {}))

    assert fill_inc("OHD") == 2 * len(b)                          # 2 B/P t_inc per processor
    assert fill_inc("RD", n) == int((2 + h + w).sum())            # (2 + h_b + w_b) B/P t_inc
    assert fill_inc("OJD-I", n) == int((h * w).sum())             # a_b B/P t_inc
    d = decompose("RD", ctx, 16, mesh=n)
    lookups = sum(s.counts["table_lookup"].sum() for s in d.work.steps
                  if getattr(s, "phase", "") == "T_R" and "table_lookup" in getattr(s, "counts", {}))
    assert lookups == 4 * len(b)                                  # 4 B/P t_lup
    d = decompose("OHD", ctx, 16)
    lookups = sum(s.counts["table_lookup"].sum() for s in d.work.steps
                  if getattr(s, "phase", "") == "T_R" and "table_lookup" in getattr(s, "counts", {}))
    assert lookups == 2 * len(b)                                  # 2 B/P t_lup


def test_calibration_anchor():
    """bluntfin's simulated sequential time, mean over the six views, is the paper's 59.6 s (the one
    fitted number)."""
    if not real_data_available("bluntfin"):
        skip_without_data("bluntfin")
    from sortfirst.algorithms.render.counts import frame_counts
    from sortfirst.algorithms.scene.build import build_scene
    from sortfirst.machine_models.spec import load_machine
    from sortfirst.simulator.frame import sequential_seconds
    m = load_machine("parsytec-cc")
    seq = np.mean([sequential_seconds(frame_counts(build_scene("bluntfin", v)).true[0], m) for v in range(6)])
    assert seq == pytest.approx(59.6, rel=0.005)


# --- the reduced sweeps ---------------------------------------------------------------------------
def _sweep(datasets, views, runs_of, network):
    """Rows of `sortfirst run` for every (dataset, view) and the runs runs_of() lists."""
    from sortfirst.experiments.runs.pipeline import Settings, evaluate_group
    rows = []
    s = Settings(network=network)
    for ds in datasets:
        for v in views:
            runs = [{"dataset": ds, "view": str(v), "machine": "auto", "overrides": {}, **r} for r in runs_of()]
            rows += [row for _, row in evaluate_group(s, runs)]
    return pd.DataFrame(rows)


def _runs(algorithms, Ps, meshes, workloads):
    return lambda: [{"algorithm": a, "P": P, "mesh": m, "workload": wl}
                    for a in algorithms for P in Ps for m in meshes for wl in workloads]


def _need(*names):
    for n in names:
        if not real_data_available(n):
            skip_without_data(n)


@pytest.fixture(scope="module")
def metrics_table():
    _need("bluntfin", "lox-post")
    return _sweep(["bluntfin", "lox-post"], [0, 3], _runs(NAMES, [4, 16, 64], [512], ["count"]), "none")


@pytest.fixture(scope="module")
def mesh_table():
    _need("bluntfin")
    two_d = [a for a in NAMES if a in claims.TWO_D_ARRAYS]
    return _sweep(["bluntfin"], [0], _runs(two_d, [16], [128, 256, 512], ["count"]), "max-plus")


@pytest.fixture(scope="module")
def times_table():
    _need("bluntfin")
    return _sweep(["bluntfin"], [0, 3], _runs(NAMES, [2, 4, 8, 16], [512], ["count"]), "max-plus")


@pytest.fixture(scope="module")
def speedup_table():
    _need("bluntfin")
    return _sweep(["bluntfin"], [0, 3], _runs(NAMES, [16], [512], ["count", "weighted"]), "max-plus")


TABLE_OF_FIGURE = {"Fig. 7": "metrics_table", "Fig. 9": "metrics_table", "Fig. 8": "mesh_table",
                   "Fig. 10": "times_table", "Table 3": "times_table", "Fig. 11": "mesh_table", "Figs. 12-13": "speedup_table",
                   "Figs. 13-14": "speedup_table", "Fig. 14": "speedup_table"}


def _claim_params():
    out = []
    for c in claims.CLAIMS:
        cid, fig = c.id, c.figure
        marks = [pytest.mark.xfail(strict=True, reason=DOES_NOT_REPRODUCE[cid])] if cid in DOES_NOT_REPRODUCE else []
        out.append(pytest.param(cid, fig, id=cid, marks=marks))
    return out


def test_xfail_list_names_only_known_claims():
    assert set(DOES_NOT_REPRODUCE) <= set(claims.CLAIM_IDS)
    assert set(TABLE_OF_FIGURE) == {c.figure for c in claims.CLAIMS}


_VERDICTS: dict[str, dict] = {}  # table fixture -> every claim's verdict: claims.judge once per table


@pytest.mark.parametrize("cid, fig", _claim_params())
def test_section9_claim(request, cid, fig):
    table = TABLE_OF_FIGURE[fig]
    if table not in _VERDICTS:
        _VERDICTS[table] = {x.id: x for x in claims.judge(request.getfixturevalue(table))}
    v = _VERDICTS[table][cid]
    print(f"VERDICT {cid} ({fig}, P {v.P_range[0]}..{v.P_range[1]}, tie {v.tie}"
          f"{', the tie decides' if v.tie_decided else ''}): {v.status}: {v.measured}")
    assert v.status != "not measured", f"{cid}: the reduced sweep cannot judge this claim {v.measured}"
    assert v.status == "agrees", f"{cid}: {v.measured}"

"""The sweep's caches (scene, workload context, decomposition, region counts) across machine,
bandwidth and latency variants: cached rows equal rows computed in a fresh Group, and the hit/miss
counters equal the closed-form number of distinct cache keys."""
from __future__ import annotations

import itertools

import pytest
import yaml

from sortfirst.experiments.runs import pipeline
from sortfirst.experiments.configs.config import parse
from sortfirst.experiments.runner import cache_plan, run_config
from sortfirst.machine_models.spec import load_machine

SPEC = "synthetic:dims=7x6x6,seed=3"
W = H = 48
ALGS = ("OHD", "ORB-I")
PS = (2, 4)
WORKLOADS = ("count", "weighted")
BW = (2.0, 200.0)
LAT = (5e-5, 2e-4)
PB = (16, 32)
TIMING = {"decomposition_seconds", "wall_seconds", "sim_wall_seconds"}


def _render_costs() -> tuple[float, float]:
    r = load_machine("parsytec-cc").costs["render_triangle"]
    return (r, 2 * r)  # on a machine without partitioner_alphas the second changes the weighted alphas


def _machine_without_estimate(tmp_path) -> str:
    """The CC's file without its `partitioner_alphas`: the weighted model then takes its Eq. 1
    weights from the render costs (render_span / render_triangle), so each render-cost set is a model."""
    raw = dict(load_machine("parsytec-cc").raw)
    del raw["partitioner_alphas"]
    raw["name"] = "cc-no-estimate"
    path = tmp_path / "cc-no-estimate.yaml"
    path.write_text(yaml.safe_dump(raw))
    return str(path)


def _config(tmp_path, backend: str = "serial", machine: str = "auto"):
    data = {"name": "cache", "datasets": [SPEC], "views": [0], "screen": {"width": W, "height": H},
            "algorithms": list(ALGS), "P": list(PS), "mesh": [16], "workload": list(WORKLOADS),
            "machine": {"name": machine, "overrides": {"bandwidth_MBps": list(BW), "latency_s": list(LAT),
                                                      "render_triangle": list(_render_costs()),
                                                      "primitive_bytes": list(PB)}},
            "backend": {"kind": backend, "workers": 2}, "outputs": {"report": True}}
    path = tmp_path / "cache.yaml"
    path.write_text(yaml.safe_dump(data))
    return parse(path)


def _closed_form(estimate: bool = True) -> dict:
    """Distinct keys of one (dataset, view): the count model is one context whatever the machine;
    the weighted model one context when the machine carries its `partitioner_alphas` estimate (the
    CC: its weights are not the prices the simulator charges), else one per render-cost set; a
    decomposition per (algorithm, P, model, primitive record). Every other variant (bandwidth,
    latency) is a hit."""
    variants = len(BW) * len(LAT) * len(_render_costs()) * len(PB)
    rows = len(ALGS) * len(PS) * len(WORKLOADS) * variants
    models = 1 + (1 if estimate else len(_render_costs()))
    decs = len(ALGS) * len(PS) * models * len(PB)
    miss = {"scene": 1, "context": models, "decomposition": decs, "counts": decs}
    return {k: {"hits": rows - m, "misses": m} for k, m in miss.items()}


def _hm(summary: dict) -> dict:
    return {k: {"hits": v["hits"], "misses": v["misses"]} for k, v in summary.items()}


@pytest.mark.parametrize("estimate", [True, False], ids=["cc-estimate", "render-costs"])
def test_counters_equal_the_closed_form_and_the_dry_plan(tmp_path, estimate):
    cfg = _config(tmp_path, machine="auto" if estimate else _machine_without_estimate(tmp_path))
    res = run_config(cfg, tmp_path / "out", progress=False)
    want = _closed_form(estimate)
    assert _hm(res["cache"]) == want
    assert _hm(cache_plan(cfg)["cache"]) == want
    prov = yaml.safe_load((tmp_path / "out" / "provenance.yaml").read_text())
    assert _hm(prov["run"]["cache"]) == want
    report = (tmp_path / "out" / "report.md").read_text()
    assert "hit rate" not in report  # the counters are provenance, not results


def test_worker_processes_counters_are_summed(tmp_path):
    cfg = _config(tmp_path, "processes")
    res = run_config(cfg, tmp_path / "out", progress=False)
    plan = cache_plan(cfg)  # the plan follows the backend's chunks (a Group per chunk)
    assert _hm(res["cache"]) == _hm(plan["cache"])
    # chunks hold whole (algorithm, P, mesh, workload) units with all their machine variants:
    # each chunk builds the scene once, and the decompositions are computed exactly as often as serially
    assert res["cache"]["scene"]["misses"] == plan["chunks"] > 1
    for k in ("decomposition", "counts"):
        assert _hm(res["cache"])[k] == _closed_form()[k]


def test_cached_rows_equal_rows_of_a_fresh_group():
    settings = pipeline.Settings(width=W, height=H)
    runs = [{"dataset": SPEC, "view": "0", "algorithm": a, "P": P, "mesh": 16, "workload": wl, "machine": "auto",
             "overrides": {"bandwidth_MBps": bw, "latency_s": lat, "render_triangle": rt, "primitive_bytes": pb}}
            for a, P, wl, bw, lat, rt, pb in itertools.product(ALGS, PS, WORKLOADS, BW, LAT, _render_costs(), PB)]
    cached = [row for _, row in pipeline.evaluate_group(settings, runs)]
    fresh = [pipeline.evaluate_group(settings, [r])[0][1] for r in runs]
    for a, b in zip(cached, fresh):
        assert {k: v for k, v in a.items() if k not in TIMING} == {k: v for k, v in b.items() if k not in TIMING}
    # the variants are not frozen by the cache: every bandwidth x latency pair gives its own frame
    rt = _render_costs()[0]
    totals = {(r["bandwidth_MBps"], r["latency_s"]): r["total"] for r in cached
              if (r["algorithm"], r["P"], r["workload"], r["primitive_bytes"], r["render_triangle"])
              == ("OHD", 4, "count", 16, rt)}
    assert len(set(totals.values())) == len(BW) * len(LAT)


def test_group_counts_from_the_span_table_equal_the_triangle_pass():
    """The Group counts every decomposition from the scene's span table; each equals the pass
    over the triangles (region_work), for every Table 1 algorithm, P and both workload models."""
    import numpy as np

    from sortfirst.algorithms.catalog import TABLE1
    from sortfirst.algorithms.render.counts import region_work

    g = pipeline.Group(pipeline.Settings(W, H), SPEC, "0")
    m = load_machine("parsytec-cc")
    n = 0
    for wl in WORKLOADS:
        ctx = g.context(wl, m)
        for a, P in itertools.product(TABLE1, (1, 3, 8)):
            d = g.decomposition(a, P, 16, ctx)
            want = region_work(g.scene, d.owner, d.indptr, d.indices, d.P).true
            assert np.array_equal(g.region_counts(d), want), (a, P, wl)
            n += 1
    assert g._spans is not None and n == 2 * 3 * len(TABLE1)


def test_group_counts_of_decompositions_made_outside_the_group_are_their_own():
    """A camera path's frame makes decompositions the Group does not keep (a kept one
    reclassified, a feedback re-cut) and drops them after their row: a later decomposition that
    CPython gives a freed one's address gets its own counts, never the freed one's."""
    import gc

    import numpy as np

    from sortfirst.algorithms.decompose.feedback import reclassify
    from sortfirst.algorithms.render.counts import region_work

    g = pipeline.Group(pipeline.Settings(W, H), SPEC, "0")
    ctx = g.context("count", load_machine("parsytec-cc"))
    kept = [g.decomposition(a, P, 16, ctx) for a in ("OHD", "HCD") for P in (3, 4, 6)]
    gc.collect()
    gc.freeze()  # every object made before the loop: not rescanned by each collection below
    try:
        for i in range(24):
            d = reclassify(kept[i % len(kept)], ctx)
            want = region_work(g.scene, d.owner, d.indptr, d.indices, d.P).true
            assert np.array_equal(g.region_counts(d), want), i
            del d
            gc.collect()  # the decomposition is freed now, and its address free for the next one
    finally:
        gc.unfreeze()


def test_a_group_drops_each_decomposition_after_its_last_run():
    """Machine variants of one decomposition come back later in the run list: each is computed
    once, kept while a later run needs it and dropped after its last use; rows equal those of a
    Group that keeps everything."""
    runs = [{"dataset": SPEC, "view": "0", "algorithm": a, "P": P, "mesh": 16, "workload": "count",
             "machine": "auto", "overrides": {"bandwidth_MBps": bw}}
            for bw in BW for a in ALGS for P in PS]  # every decomposition used twice, far apart
    g = pipeline.Group(pipeline.Settings(W, H), SPEC, "0")
    keys = [g.decomposition_key_of(r) for r in runs]
    held, rows = [], []
    for i, (_, row) in enumerate(pipeline.evaluate_runs(g, runs)):
        held.append(len(g._dec))
        rows.append(row)
        still_needed = set(keys[:i + 1]) & set(keys[i + 1:])
        assert set(g._dec) == still_needed and len(g._counts) == len(still_needed)
    assert held[len(runs) // 2 - 1] == len(ALGS) * len(PS) and held[-1] == 0
    assert g.stats.counts["decomposition_misses"] == len(ALGS) * len(PS)  # none recomputed
    keep = pipeline.Group(pipeline.Settings(W, H), SPEC, "0")
    for r, row in zip(runs, rows):
        want = pipeline.evaluate(keep, r)
        assert {k: v for k, v in row.items() if k not in TIMING} == {k: v for k, v in want.items() if k not in TIMING}

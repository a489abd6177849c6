"""Registry: the twelve Table 1 algorithms with their taxonomy; bad input raises InputError."""
import numpy as np
import pytest

from sortfirst.algorithms.workload.context import WorkloadContext
from sortfirst.core.errors import InputError
from sortfirst.algorithms.decompose.registry import ALGORITHMS, NAMES, decompose, get
from sortfirst.algorithms.decompose.stripes import grid_shape

TABLE1 = {  # name: (taxonomy, classification)
    "HHD": ("1D-1D-exact", "inverse-mapping"), "OHD": ("1D-1D-exact", "inverse-mapping"),
    "HJD": ("2D-1D-exact", "inverse-mapping"), "ORB-1D": ("2D-1D-exact", "rectangle-intersection"),
    "OJD-I": ("2D-2D-IAH", "inverse-mapping"), "ORB-I": ("2D-2D-IAH", "rectangle-intersection"),
    "ORBMM-Q": ("2D-2D-IAH", "mesh"), "ORBMM-M": ("2D-2D-IAH", "mesh"), "HCD": ("2D-2D-IAH", "mesh"),
    "GPD": ("2D-2D-IAH", "mesh"), "OJD-E": ("2D-2D-exact", "inverse-mapping"),
    "RD": ("2D-2D-exact", "inverse-mapping"),
}


@pytest.mark.paper
def test_table1_taxonomy():
    assert set(NAMES) == set(TABLE1) and len(NAMES) == 12
    for name, (tax, cls) in TABLE1.items():
        a = get(name)
        assert (a.taxonomy, a.classification) == (tax, cls)
        assert a.uses_mesh == (a.arrays == "2D")


def test_grid_shape():
    assert grid_shape(16) == (4, 4) and grid_shape(8) == (2, 4) and grid_shape(12) == (3, 4)
    assert grid_shape(7) == (1, 7) and grid_shape(1) == (1, 1)


@pytest.mark.parametrize("name", ["HHD", "OHD", "HJD", "OJD-I", "OJD-E", "RD"])
def test_bad_input(name):
    ctx = WorkloadContext(np.array([[0, 0, 3, 3]]), 16, 8)
    for P in (0, -1):
        with pytest.raises(InputError):
            decompose(name, ctx, P)
    if get(name).uses_mesh:
        for n in (0, 9):
            with pytest.raises(InputError):
                decompose(name, ctx, 4, mesh=n)
    with pytest.raises(InputError):
        decompose(name, ctx, 6, grid=(4, 4)) if name not in ("HHD", "OHD") else get("NOPE")


@pytest.mark.parametrize("name", ["HHD", "OHD", "HJD", "OJD-I", "OJD-E", "RD"])
def test_more_processors_than_lines(name):
    """P beyond the rows/columns a scheme can split is not an error: extra regions are empty."""
    boxes = np.array([[0, 0, 2, 1], [1, 1, 3, 3], [2, 0, 3, 2]])
    ctx = WorkloadContext(boxes, 4, 4)
    d = decompose(name, ctx, 25, mesh=4)
    assert d.loads.shape == (25,) and (d.loads == 0).sum() > 0
    assert set(np.unique(d.owner)) <= set(range(25))
    assert d.summary()["B"] == 3


def test_summary_keys():
    ctx = WorkloadContext(np.array([[0, 0, 3, 3], [4, 4, 7, 7]]), 8, 8)
    s = decompose("OJD-E", ctx, 4, mesh=8).summary()
    assert set(s) == {"algorithm", "P", "mesh", "B", "B_prime", "B_max", "B_avg", "r", "epsilon", "LI",
                      "loads", "total_perimeter", "junction_weight", "grid", "seconds"}
    assert s["grid"] == [2, 2]
    with pytest.raises(InputError):
        get("XYZ")


def test_a_built_in_extra_is_not_a_table1_algorithm(monkeypatch):
    """The catalog marks Table 1's rows: a 13th built-in row joins the usable algorithms and
    BUILTIN, not TABLE1 (the paper's claim classes and this file's taxonomy test stay the twelve)."""
    from sortfirst.algorithms import catalog
    extra = catalog.Algorithm("EXTRA", "an extra", "2D", "2D", "exact", "inverse-mapping",
                              catalog.ALGORITHMS["RD"].target)
    rows = {**catalog.ALGORITHMS, "EXTRA": extra}
    assert not extra.paper and tuple(n for n, a in rows.items() if a.table1) == catalog.TABLE1
    assert "EXTRA" not in catalog.of_class(decomposition="2D", arrays="2D", model="exact")


@pytest.mark.parametrize("distribution,seed", [("block", 0), ("random", 3)])
def test_held_is_the_initial_share_and_the_frame_prices_its_kept_boxes(distribution, seed):
    """d.held[k]: the boxes whose triangle processor k holds initially, counted here box by box
    from the rule (k = position * P // T, position in the full list or in its seeded permutation);
    the frame program carries it as T_BB's kept boxes, for a random start too."""
    from sortfirst.algorithms.scene.build import build_scene
    from sortfirst.experiments.runs.frames import frame_program
    sc = build_scene("synthetic:dims=8x8x8,seed=1", 0, 48, 48)
    ctx = WorkloadContext.from_scene(sc)
    P, T = 3, sc.triangles_total
    perm = np.random.default_rng(seed).permutation(T) if distribution == "random" else np.arange(T)
    want = [0] * P
    for src in sc.source.tolist():
        want[int(perm[src]) * P // T] += 1
    d = decompose("HHD", ctx, P, seed=seed, distribution=distribution)
    assert d.held.tolist() == want and sum(want) == sc.B
    fp = frame_program(sc, d, np.zeros((P, 3)), np.zeros(3))
    assert fp.bbox_kept.tolist() == want

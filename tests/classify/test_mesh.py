import numpy as np
from hypothesis import given, settings, strategies as st

from sortfirst.algorithms.classify.mesh import classify_cells, classify_mesh
from sortfirst.algorithms.partition.coarse_mesh import CoarseMesh
from helpers.boxes import random_boxes
from helpers.brute import brute_classify, csr_lists


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.sampled_from([1, 3, 8, 16]), P=st.integers(1, 9))
def test_mesh_classification_matches_pixel_owner_map(seed, n, P):
    rng = np.random.default_rng(seed)
    W, H = 48, 40
    mesh = CoarseMesh(W, H, n)
    cell_owner = rng.integers(0, P, size=(n, n))
    boxes = random_boxes(rng, 60, W, H, size=20, clustered=True)
    indptr, indices, cells = classify_mesh(boxes, mesh, cell_owner, P)
    owner = mesh.expand_cells(cell_owner)
    assert csr_lists(indptr, indices) == brute_classify(boxes, owner)
    cb = mesh.cell_boxes(boxes).astype(np.int64)
    assert np.array_equal(cells, (cb[:, 2] - cb[:, 0] + 1) * (cb[:, 3] - cb[:, 1] + 1))


def test_single_cell_boxes_and_empty_input():
    cell_owner = np.array([[0, 1], [2, 3]])
    ip, ix, cells = classify_cells(np.array([[1, 0, 1, 0], [0, 0, 1, 1]]), cell_owner, 4)
    assert csr_lists(ip, ix) == [[1], [0, 1, 2, 3]]
    assert cells.tolist() == [1, 4]
    ip, ix, cells = classify_cells(np.zeros((0, 4), np.int64), cell_owner, 4)
    assert ip.tolist() == [0] and ix.size == 0


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.sampled_from([2, 7, 16, 33]), P=st.integers(1, 12))
def test_region_shaped_owner_maps_match_brute_force(seed, n, P):
    # owners in runs along each row (jagged regions): the scan skips whole runs of one owner
    rng = np.random.default_rng(seed)
    W = H = 64
    mesh = CoarseMesh(W, H, n)
    band = np.sort(rng.integers(0, n + 1, size=(n, max(P - 1, 0))), axis=1)
    cell_owner = (np.arange(n)[None, :, None] >= band[:, None, :]).sum(axis=2)  # (n, n) in 0..P-1
    cell_owner = np.where(rng.random((n, 1)) < 0.3, cell_owner[:, ::-1], cell_owner)
    boxes = random_boxes(rng, 80, W, H, size=40, clustered=False)
    indptr, indices, _ = classify_mesh(boxes, mesh, cell_owner, P)
    assert csr_lists(indptr, indices) == brute_classify(boxes, mesh.expand_cells(cell_owner))

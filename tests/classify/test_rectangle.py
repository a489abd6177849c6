import numpy as np
from hypothesis import given, settings, strategies as st

from sortfirst.algorithms.classify.rectangle import (OrbTreeBuilder, classify_rect_flat, classify_rect_tree,
                                      tree_leaf_rects)
from helpers.boxes import random_boxes
from helpers.brute import brute_classify, csr_lists


def random_tree(rng, W, H, P):
    """A random bisection tree over a W x H screen with P leaves labelled in DFS order."""
    tb = OrbTreeBuilder()
    root = tb.new_node()
    stack = [(root, 0, 0, W - 1, H - 1, 0, P)]
    while stack:
        v, x0, y0, x1, y1, p0, g = stack.pop()
        can_x, can_y = x1 > x0, y1 > y0
        if g == 1 or not (can_x or can_y):
            tb.set_leaf(v, p0)
            continue
        axis = 0 if (can_x and (not can_y or rng.random() < 0.5)) else 1
        lo, hi = (x0, x1) if axis == 0 else (y0, y1)
        s = int(rng.integers(lo, hi))
        gl = (g + 1) // 2
        a, b = tb.new_node(), tb.new_node()
        tb.set_split(v, axis, s, a, b)
        if axis == 0:
            stack += [(b, s + 1, y0, x1, y1, p0 + gl, g - gl), (a, x0, y0, s, y1, p0, gl)]
        else:
            stack += [(b, x0, s + 1, x1, y1, p0 + gl, g - gl), (a, x0, y0, x1, s, p0, gl)]
    return tb.finish()


def paint(rects, W, H):
    owner = np.full((H, W), -1)
    for p, (x0, y0, x1, y1) in enumerate(rects):
        if x1 >= x0 and y1 >= y0:
            owner[y0:y1 + 1, x0:x1 + 1] = p
    return owner


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), P=st.integers(1, 20))
def test_tree_and_flat_classification_match_brute_force(seed, P):
    rng = np.random.default_rng(seed)
    W, H = 50, 37
    tree = random_tree(rng, W, H, P)
    rects = tree_leaf_rects(tree, W, H, P)
    owner = paint(rects, W, H)
    assert (owner >= 0).all()  # the leaves tile the screen
    boxes = random_boxes(rng, 80, W, H, size=24, clustered=True)
    truth = brute_classify(boxes, owner)
    ip, ix, tests = classify_rect_tree(boxes, tree)
    assert csr_lists(ip, ix) == truth
    ip2, ix2, tests2 = classify_rect_flat(boxes, rects)
    assert csr_lists(ip2, ix2) == truth
    # O(R_b log P): each visited internal node costs 2 tests, at most R_b paths of depth <= P - 1
    Rb = np.diff(ip)
    depth = max(1, P - 1)
    assert (tests <= 2 * Rb * depth).all()
    assert np.all(tests2 == P)


def test_tree_tests_count_on_a_balanced_tree():
    # 4 quadrants of an 8x8 screen: a box inside one quadrant costs 2 + 2 tests
    tb = OrbTreeBuilder()
    r, a, b = tb.new_node(), tb.new_node(), tb.new_node()
    tb.set_split(r, 0, 3, a, b)
    a0, a1, b0, b1 = (tb.new_node() for _ in range(4))
    tb.set_split(a, 1, 3, a0, a1)
    tb.set_split(b, 1, 3, b0, b1)
    for p, v in enumerate([a0, a1, b0, b1]):
        tb.set_leaf(v, p)
    tree = tb.finish()
    boxes = np.array([[0, 0, 1, 1], [3, 3, 4, 4], [0, 2, 1, 5]])
    ip, ix, tests = classify_rect_tree(boxes, tree)
    assert csr_lists(ip, ix) == [[0], [0, 1, 2, 3], [0, 1]]
    assert tests.tolist() == [4, 6, 4]

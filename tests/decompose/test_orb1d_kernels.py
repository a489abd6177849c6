"""ORB-1D's level kernel equals the numpy passes it replaces: the same exchange counts, the same
copies held afterwards (kept ones first, in order, then the received ones) and the same
incremental tally update as re-tallying the new holdings."""
import numpy as np
from hypothesis import given, settings, strategies as st

from sortfirst.algorithms.decompose.orb1d_parallel import _compact, _level, _tally
from helpers import numpy_forms as old
from helpers.boxes import random_boxes


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 10_000), P=st.integers(1, 17), N=st.integers(0, 300))
def test_level_kernel_equals_numpy(seed, P, N):
    rng = np.random.default_rng(seed)
    W, H = 33, 27
    bx = random_boxes(rng, 120, W, H, size=12, clustered=True).astype(np.int64)
    hold_b = rng.integers(0, len(bx), N)
    hold_p = rng.integers(0, P, N)
    axis_p = rng.integers(-1, 2, P)
    cut_p = np.where(axis_p == 0, rng.integers(0, W - 1, P), rng.integers(0, H - 1, P))
    is_low = rng.random(P) < 0.5
    partner = rng.integers(0, P, P)
    A = _tally(P, W, H, hold_p, bx[hold_b], +1)
    exchanged, dropped, received, held = (np.zeros((P, P), np.int64), np.zeros(P, np.int64),
                                          np.zeros(P, np.int64), np.zeros(P, np.int64))
    flag = np.empty(N, np.uint8)
    n_keep, n_send = _level(bx, hold_b, hold_p, axis_p, cut_p, is_low, partner, A, True, W, H,
                            exchanged, dropped, received, held, flag)
    ex, dr, rc, hd, keep, send = old.orb_level(bx, hold_b, hold_p, axis_p, cut_p, is_low, partner, P)
    for a, b in ((exchanged, ex), (dropped, dr), (received, rc), (held, hd)):
        assert a.dtype == b.dtype and np.array_equal(a, b)
    assert (n_keep, n_send) == (int(keep.sum()), int(send.sum()))
    new_b, new_p = np.empty(n_keep + n_send, np.int64), np.empty(n_keep + n_send, np.int64)
    _compact(hold_b, hold_p, flag, partner, n_keep, new_b, new_p)
    assert np.array_equal(new_b, np.concatenate([hold_b[keep], hold_b[send]]))
    assert np.array_equal(new_p, np.concatenate([hold_p[keep], partner[hold_p[send]]]))
    assert np.array_equal(A, _tally(P, W, H, new_p, bx[new_b], +1))


def test_home_outside_P_is_rejected():
    import pytest
    from sortfirst.algorithms.decompose.orb1d_parallel import orb1d_parallel
    bx = np.array([[0, 0, 3, 3], [2, 2, 5, 5]], np.int32)
    with pytest.raises(ValueError, match="0..P-1"):
        orb1d_parallel(bx, np.array([0, 4]), 8, 8, 4)

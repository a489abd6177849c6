"""prefetch_row is a pure hint: kernels that call it compute what they compute without it, for 1-D,
2-D C-contiguous and strided arrays; it is emitted as a prefetch instruction (on x86_64), and
rejects what it cannot address."""
from __future__ import annotations

import platform

import numba as nb
import numpy as np
import pytest
from numba.core.errors import TypingError

from sortfirst.algorithms.render.prefetch import prefetch_row


@nb.njit
def _gather_sum(a, idx, ahead):
    # sums the elements a[idx[k]] (1-D) or rows a[idx[k], :] (2-D), hinting the one `ahead` places on
    s = 0.0
    for k in range(idx.shape[0]):
        prefetch_row(a, idx[min(k + ahead, idx.shape[0] - 1)])
        s += np.sum(a[idx[k]])
    return s


@nb.njit
def _gather_sum_plain(a, idx):
    s = 0.0
    for k in range(idx.shape[0]):
        s += np.sum(a[idx[k]])
    return s


@pytest.mark.parametrize("kind", ["1d", "2d", "2d-strided", "int32-rows"])
def test_prefetch_changes_no_value(kind):
    rng = np.random.default_rng(7)
    base = rng.standard_normal((257, 12))
    a = {"1d": base[:, 0].copy(), "2d": base, "2d-strided": base[::2, ::3],
         "int32-rows": (base * 100).astype(np.int32)}[kind]
    idx = rng.integers(0, a.shape[0], 1000)
    for ahead in (0, 1, 16, 5000):
        got = _gather_sum(a, idx, ahead)
        assert got == _gather_sum_plain(a, idx)
    # and the plain sum is the sum of the gathered terms
    terms = a[idx] if a.ndim == 1 else a[idx].sum(axis=1)
    assert _gather_sum_plain(a, idx) == pytest.approx(float(np.sum(terms)), rel=1e-12, abs=1e-9)


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="x86 instruction names")
def test_prefetch_is_emitted():
    a = np.zeros((8, 12))
    idx = np.arange(8)
    _gather_sum(a, idx, 2)
    asm = "\n".join(_gather_sum.inspect_asm(sig) for sig in _gather_sum.signatures)
    assert "prefetch" in asm


def test_prefetch_rejects_what_it_cannot_address():
    @nb.njit
    def bad_index(a):
        prefetch_row(a, 1.5)

    @nb.njit
    def bad_array(a):
        prefetch_row(a, 0)

    with pytest.raises(TypingError):
        bad_index(np.zeros(4))
    with pytest.raises(TypingError):
        bad_array(np.zeros((2, 2, 2)))

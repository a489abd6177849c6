"""Rendered images are pinned bit for bit: SHA-256 of the float64 RGBA buffer and the true counts
(N_T, N_S, N_P) of a set of renders, as computed by the renderer before its kernel was optimised.

The kernel may be restructured for speed (data layout, list maintenance, threading), but every
sample must keep doing the same floating-point operations in the same order, so these digests must
not move. Cases cover full frames, a rectangle, a mask region rendered from a triangle subset,
linear and inverse-distance interpolation, early termination, and 1 and 2 threads (which must
agree with each other and with the digest). A change of libm or of the CPU's floating point would
also move them: the digests are of this project's x86_64 Linux build.
"""
from __future__ import annotations

import hashlib

import numba as nb
import numpy as np
import pytest

from helpers.data import requires_bluntfin

from sortfirst.algorithms.render import transfer_function as tfm
from sortfirst.algorithms.render.renderer import render
from sortfirst.algorithms.scene.build import build_scene

SYN = "synthetic:dims=9x7x6,seed=3,warp=0.2"
W, H = 72, 60
VIEWS = ("0", "2", "33.3,21.7")


def _mask(w: int, h: int) -> np.ndarray:
    """A disc with a slot cut out: several runs on some rows, none on others."""
    yy, xx = np.mgrid[0:h, 0:w]
    m = (xx - 0.55 * w) ** 2 + (yy - 0.45 * h) ** 2 < (0.38 * min(w, h)) ** 2
    m[:, int(0.5 * w):int(0.5 * w) + 3] = False
    m[int(0.2 * h):int(0.25 * h), :] = False
    return m


_KW = {
    "full": {},
    "rect": {"region": (0.125, 0.3, 0.7, 0.55)},
    "mask-subset": {"region": "mask", "triangles": "every-third-dropped"},
    "idw": {"interpolation": "inverse-distance", "zscale": 0.75},
    "ert": {"early_termination": 0.4},
    "rect-idw-ert": {"region": (0.04, 0.2, 0.9, 0.5), "interpolation": "inverse-distance",
                     "early_termination": 0.8},
}


def _render(spec: str, view: str, w: int, h: int, case: str, threads: int):
    sc = build_scene(spec, view, w, h)
    tf = tfm.load(tfm.default_path(spec))
    kw = dict(_KW[case])
    if kw.get("region") == "mask":
        kw["region"] = _mask(w, h)
    elif "region" in kw:  # a rectangle given as fractions of the screen
        x0, y0, x1, y1 = kw["region"]
        kw["region"] = (int(x0 * w), int(y0 * h), int(x1 * w), int(y1 * h))
    if kw.get("triangles") == "every-third-dropped":
        kw["triangles"] = np.flatnonzero(np.arange(sc.B) % 3 != 1)
    r = render(sc, tf, threads=threads, **kw)
    digest = hashlib.sha256(np.ascontiguousarray(r.image, dtype=np.float64).tobytes()).hexdigest()
    return digest, (r.N_T, r.N_S, r.N_P)


# (view, case) -> (sha256 of the (H, W, 4) float64 image, (N_T, N_S, N_P))
EXPECTED = {
    ('0', 'full'): ('6d2b72f21dc6a54f178b08af5c7b9498a992f908f483bf921bdb262ef11305c5',
        (1536, 6935, 19200)),
    ('0', 'rect'): ('e819db617324fe633ee6b0befb884ea3120abd1f7724086ac2abc2c2998de26c',
        (1536, 3200, 8960)),
    ('0', 'mask-subset'): ('0622954942f9b5c8e498094ff6a3c216320491e41fe4cfcb371229ddab2e1be1',
        (1024, 4144, 10783)),
    ('0', 'idw'): ('b8c03021e4f992210bf2b300f67bf7cfd6385a4f4b41acd80c2c9ef5d0143ade',
        (1536, 6935, 19200)),
    ('0', 'ert'): ('253577134efbd455bf693f7bc20964213e85994196360dd229955b0e55bf477c',
        (1536, 6935, 19200)),
    ('0', 'rect-idw-ert'): ('87013cc17986ceec8ae2361ff816d2d66ef86f36274186b672936b24868f640a',
        (1536, 3649, 10240)),
    ('2', 'full'): ('7c603b47c892e08bc724a9804d733610fc7d761437a81008b2df6c0c3d6b7093',
        (1608, 7126, 19836)),
    ('2', 'rect'): ('7cf70286ccd1790f534e9bf42fd9ff311f7511a72a7f246d630e4c231e645b99',
        (1608, 3916, 10745)),
    ('2', 'mask-subset'): ('0f25ebc14c6b70e3a56d7cd6df47223792a9917d0363fb5a9242b5a0b8ac883f',
        (1072, 4353, 11348)),
    ('2', 'idw'): ('0ad98878f4388e55cf25c1d9c392bc63427596a13ce6441a85e8ccb18c07add4',
        (1608, 7126, 19836)),
    ('2', 'ert'): ('c1a647d18fc387e2d70f739af59f61a2603d5df8712c5d6423da8aebcd9f5764',
        (1608, 7126, 19836)),
    ('2', 'rect-idw-ert'): ('753b537e1679d5119c2258e8bcc58661c34cf90d827e00b6cc14ea4638ea6589',
        (1608, 3851, 10658)),
    ('33.3,21.7', 'full'): ('be107ad6719d234f0055408fbe24cb098591598ac7866a5e3834eb9b4806b813',
        (2628, 9749, 22398)),
    ('33.3,21.7', 'rect'): ('07f7f0652af80af7eb8270a380c40b49fccfaf48442946907f3e1c4c9d30f32f',
        (2628, 4836, 10901)),
    ('33.3,21.7', 'mask-subset'): ('0121a5a87f73692be9ba1eda979a84834d387969994eddd211ad52351b1e1158',
        (1752, 5556, 12043)),
    ('33.3,21.7', 'idw'): ('1563018db08a29d867020baea8a7ade697cb1dcf5a454e9ba12c206621dd904e',
        (2628, 9749, 22398)),
    ('33.3,21.7', 'ert'): ('ef89a7d2047cecd15684c80dec59e77a9eea7f0d40f8353cc9fa68d0db51dc6c',
        (2628, 9749, 22398)),
    ('33.3,21.7', 'rect-idw-ert'): ('1d7e3de7e78bbddc2a5494c58e8e9d71c7e87a8217478817886e73a6a3cee212',
        (2628, 5148, 11796)),
}

BLUNTFIN = {
    'full': ('311ea68659fdb3613fbcd88075c380f7ad39e2712401327ad9782ce8517074a3',
        (83613, 222780, 595584)),
    'rect': ('e5ccd9e9e032ff50fc85f4b0a8f3d7ee3bbf8311943f2f6c5d6fa2d5000dd997',
        (83613, 143914, 290084)),
    'mask-subset': ('ee750490e5d55c25e9f954e042c438d08451b62c3623210b4682f0bdd16ed6ec',
        (55742, 139955, 348963)),
}


def _threads():
    return sorted({1, min(2, nb.config.NUMBA_NUM_THREADS)})


@pytest.mark.parametrize("threads", _threads())
@pytest.mark.parametrize("view,case", sorted(EXPECTED))
def test_synthetic_images_unchanged(view, case, threads):
    assert _render(SYN, view, W, H, case, threads) == EXPECTED[(view, case)]


@requires_bluntfin
@pytest.mark.parametrize("threads", _threads())
@pytest.mark.parametrize("case", sorted(BLUNTFIN))
def test_bluntfin_image_unchanged(case, threads):
    assert _render("bluntfin", "0", 160, 160, case, threads) == BLUNTFIN[case]


def test_every_case_is_pinned():
    """The tables cover every view and case (a case added without a digest would test nothing)."""
    assert set(EXPECTED) == {(v, c) for v in VIEWS for c in _KW}
    assert set(BLUNTFIN) == {"full", "rect", "mask-subset"}

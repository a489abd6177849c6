"""Build a Scene: dataset -> triangles (cached) -> view projection -> bounding boxes -> culling.

Bounding box (docs/cli.md, screen conventions): inclusive pixel indices of the pixels whose centers the triangle's
screen extent can touch under the half-open coverage rule of algorithms/scene/raster.py:
xmin = ceil(min x - 0.5), xmax = ceil(max x - 0.5) - 1 (likewise y), clipped to the screen.
Culled and counted: triangles wholly off the screen rectangle [0, W] x [0, H], and triangles on it
that cover no pixel center (rasterized to check, by the same rule the renderer uses).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from sortfirst.algorithms.scene import datasets
from sortfirst.core.files import atomic_write
from sortfirst.algorithms.scene import raster, tetrahedra, unstructured
from sortfirst.algorithms.scene.types import Scene
from sortfirst.algorithms.scene.views import check_screen, check_zoom, parse_view, project

CACHE_VERSION = "tri-v2"  # v2: each entry stores a digest of its key and contents


def cache_dir() -> Path:
    """Where the triangle cache lives: the one cache folder (core.jit_cache.cache_root)."""
    from sortfirst.core.jit_cache import cache_root
    return cache_root()


def triangles_cached(ds: datasets.Dataset) -> tuple[np.ndarray, np.ndarray]:
    """The view-independent triangles of a dataset, from the on-disk cache keyed by its content.

    A mesh is split and checked (inverted cells, overlaps, hanging nodes) when its triangles are
    built; a file that fails never reaches the cache. Sets ds.tetrahedra."""
    key = ds.key if ds.mesh is None else f"{ds.key}:{unstructured.SPLIT_VERSION}"
    path = cache_dir() / f"{CACHE_VERSION}-{_digest(key)}.npz"
    hit = _load_entry(path, key)
    if hit is not None:
        tris, interior, tets = hit
        if ds.mesh is not None:
            ds.tetrahedra = tets
        return tris, interior
    if ds.mesh is not None:
        tris, interior, ds.tetrahedra, _ = unstructured.triangulate(ds.xyz, ds.mesh.blocks, ds.name,
                                                                   ds.mesh.cell_ids or None)
    else:
        tris, interior = tetrahedra.triangles(ds.dims)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        small = tris.astype(np.int32 if tris.max() < 2**31 else np.int64)
        tets = np.int64(ds.tetrahedra if ds.tetrahedra is not None else -1)

        def w(tmp: str) -> None:
            with open(tmp, "wb") as f:
                np.savez(f, triangles=small, interior=interior, tetrahedra=tets)
            _seal(tmp, key)
        atomic_write(path, w)
    except OSError:
        pass  # a read-only cache only costs time
    return tris, interior


_MEMBERS = ("triangles.npy", "interior.npy", "tetrahedra.npy")


def _entry_digest(key: str, crcs: dict[str, int]) -> str:
    """SHA-256 of a cache entry's key and the CRC-32 of each array member: the zip format checks
    every member's bytes against its CRC as it is read, so this binds the contents to the key at
    no cost beyond the read (a foreign, damaged or swapped member is a mismatch)."""
    import hashlib
    return hashlib.sha256((key + "".join(f":{m}={crcs.get(m)}" for m in _MEMBERS)).encode()).hexdigest()


def _seal(tmp: str, key: str) -> None:
    """Add the entry's digest (a text member) to the npz just written at `tmp`."""
    import zipfile
    with zipfile.ZipFile(tmp, "a") as z:
        z.writestr("digest", _entry_digest(key, {i.filename: i.CRC for i in z.infolist()}))


def _load_entry(path: Path, key: str):
    """(triangles int64, interior, tetrahedra) of a cache entry whose stored digest matches its
    members and key, else None: a truncated, damaged or foreign entry is a miss, rebuilt."""
    import zipfile
    if not path.is_file():
        return None
    try:
        with zipfile.ZipFile(path) as z:
            crcs = {i.filename: i.CRC for i in z.infolist()}
            if z.read("digest").decode() != _entry_digest(key, crcs):
                return None
        with np.load(path, allow_pickle=False) as z:  # each member's CRC is checked as it is read
            tris, interior, tets = z["triangles"], z["interior"], int(z["tetrahedra"])
        ok = tris.ndim == 2 and tris.shape[1] == 3 and interior.shape == (len(tris),)
    except Exception:  # zipfile, numpy and OS errors alike: any unreadable entry is a miss
        return None
    return (tris.astype(np.int64), interior, tets) if ok else None


def _digest(key: str) -> str:
    import hashlib
    return hashlib.sha256(key.encode()).hexdigest()[:24]


def bounding_boxes(screen: np.ndarray, triangles: np.ndarray, width: int, height: int):
    """Unclipped inclusive boxes (T, 4) int64 and the mask of triangles overlapping the screen."""
    if screen.dtype == np.float64 and screen.ndim == 2 and len(triangles) and triangles.ndim == 2 \
            and triangles.shape[1] == 3 and triangles.dtype.kind in "iu":
        # one pass in a kernel (raster.box_corners), the same values as the numpy form below, which
        # gathers 3 coordinates per triangle into temporaries first (5x slower on 2M triangles)
        tris = np.ascontiguousarray(triangles, dtype=np.int64)
        if tris.min() < -len(screen) or tris.max() >= len(screen):
            raise IndexError(f"triangle vertex index out of range for {len(screen)} vertices")
        boxes = np.empty((len(tris), 4), dtype=np.int64)
        on_screen = np.empty(len(tris), dtype=np.bool_)
        raster.box_corners(np.ascontiguousarray(screen[:, 0]), np.ascontiguousarray(screen[:, 1]), tris,
                           float(width), float(height), boxes, on_screen)
        return boxes, on_screen
    x = screen[:, 0][triangles]
    y = screen[:, 1][triangles]
    xlo, xhi = x.min(1), x.max(1)
    ylo, yhi = y.min(1), y.max(1)
    boxes = np.empty((len(triangles), 4), dtype=np.int64)
    boxes[:, 0] = np.ceil(xlo - 0.5)
    boxes[:, 1] = np.ceil(ylo - 0.5)
    boxes[:, 2] = np.ceil(xhi - 0.5) - 1
    boxes[:, 3] = np.ceil(yhi - 0.5) - 1
    on_screen = (xhi > 0) & (xlo < width) & (yhi > 0) & (ylo < height)
    return boxes, on_screen


def clip_boxes(boxes: np.ndarray, width: int, height: int) -> np.ndarray:
    out = boxes.copy()
    np.clip(out[:, 0], 0, width - 1, out=out[:, 0])
    np.clip(out[:, 2], 0, width - 1, out=out[:, 2])
    np.clip(out[:, 1], 0, height - 1, out=out[:, 1])
    np.clip(out[:, 3], 0, height - 1, out=out[:, 3])
    return out


def scene_from_arrays(name: str, view: str, xyz_screen: np.ndarray, scalar: np.ndarray,
                      triangles: np.ndarray, interior: np.ndarray, width: int, height: int,
                      real: bool = False) -> Scene:
    """Cull and box already-projected triangles (also the entry point for hand-made test scenes)."""
    boxes, on_screen = bounding_boxes(xyz_screen, triangles, width, height)
    nonempty = on_screen & (boxes[:, 0] <= boxes[:, 2]) & (boxes[:, 1] <= boxes[:, 3]) \
        & (boxes[:, 2] >= 0) & (boxes[:, 0] <= width - 1) & (boxes[:, 3] >= 0) & (boxes[:, 1] <= height - 1)
    cand = np.flatnonzero(nonempty)
    clipped = clip_boxes(boxes[cand], width, height).astype(np.int32)
    covers = raster.covered_pixel_counts(xyz_screen, triangles[cand], clipped, any_only=True) > 0
    keep = cand[covers]
    return Scene(
        dataset=name, view=view, width=width, height=height,
        vertices=xyz_screen, scalar=np.asarray(scalar, dtype=np.float64),
        triangles=np.ascontiguousarray(triangles[keep], dtype=np.int64),
        interior=np.ascontiguousarray(interior[keep]),
        bboxes=np.ascontiguousarray(clipped[covers]),
        source=keep.astype(np.int64),
        triangles_total=int(len(triangles)),
        culled_offscreen=int((~on_screen).sum()),
        culled_nopixel=int(on_screen.sum() - len(keep)),
        real=real,
    )


def build_scene(spec: str, view="0", width: int = 512, height: int = 512,
                data_dir: str | Path | None = None, zoom: float = 1.0) -> Scene:
    """The on-screen triangles of dataset `spec` seen from `view` on a width x height screen;
    `zoom` scales the default bounding-sphere fit (algorithms/scene/views.py)."""
    check_screen(width, height)
    check_zoom(zoom)
    label, az, el = parse_view(view)
    ds = datasets.load(spec, data_dir)
    tris, interior = triangles_cached(ds)
    screen = project(ds.xyz, az, el, width, height, zoom)
    return scene_from_arrays(ds.name, label, screen, ds.scalar, tris, interior, width, height, ds.real)

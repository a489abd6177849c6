"""Datasets by spec: the real NASA grids (found on disk, sha256-checked) and synthetic ones.

Specs (docs/cli.md, docs/datasets.md): `bluntfin`, `lox-post` (real PLOT3D files), `delta-wing` (a
synthetic stand-in on the paper's 56x54x70 grid; the real file is not public),
`synthetic:dims=IxJxK,seed=S[,warp=W]`, `plot3d:xyz=PATH,q=PATH[,key=value...]` (a PLOT3D pair of
any flavour, one block or all) and `mesh:PATH[,key=value...]` (any volume mesh meshio reads).
Parameters are comma-separated `key=value` parts: a path with a comma is refused, never misparsed.

IBLANK: the paper's Table 4 counts include every cell, so blanked points (4,332 in postxyz.bin) are
kept as ordinary points and rendered like the others; the blanking only flags overlap with other
blocks of the original multi-block set, which this single-block file does not carry.
"""
from __future__ import annotations

import hashlib
import os
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sortfirst.core import limits
from sortfirst.algorithms.scene import meshfile, plot3d
from sortfirst.core.errors import InputError

# file -> (bytes, sha256), from ../shared/datasets/README.md
CHECKSUMS = {
    "bluntfinxyz.bin": (491532, "b0748b066152c7001d2979245e729da32b44eb6f171b0c49cf6ed0eb84fe0e6a"),
    "bluntfinq.bin": (819712, "1fa8642d08f6bbbda6a7bc95571a06ec26afa8abac556a7330bfc74b60899397"),
    "postxyz.bin": (1755916, "578733b095c9a4776ad35c11c0e0f95a563bd7e9da0922045620c09991992da6"),
    "postq.bin": (2194908, "25ac2ed16d9df263541f3daa1ddda097210f31ca73b192cbac9d5182c042adfb"),
}
# bluntfinq.bin ends in 484 zero bytes after its solution: known, and covered by its checksum
KNOWN_TAIL = {"bluntfinq.bin": 484}
REAL = {
    "bluntfin": ("bluntfinxyz.bin", "bluntfinq.bin", "density"),
    "lox-post": ("postxyz.bin", "postq.bin", "velocity magnitude"),
}
DELTA_WING_DIMS = (56, 54, 70)
MAX_SYNTHETIC_POINTS = 20_000_000  # ~100 M triangles: beyond this memory, not patience, runs out
PROJECT_ROOT = Path(__file__).resolve().parents[2]


@dataclass
class Dataset:
    name: str                   # the spec as given
    dims: tuple[int, int, int] | None  # None for unstructured meshes (mesh: specs)
    xyz: np.ndarray             # (N, 3) float64
    scalar: np.ndarray          # (N,) float64
    scalar_name: str
    real: bool
    key: str                    # content hash (files) or canonical spec: keys the on-disk cache
    mesh: meshfile.VolumeMesh | None = None  # the cells of an unstructured mesh
    tetrahedra: int | None = None  # after the split (a mesh's is known once its triangles are built)

    def __post_init__(self):
        if self.mesh is None and self.tetrahedra is None:
            self.tetrahedra = 5 * self.cells

    @property
    def cells(self) -> int:
        """Input cells: hexahedra of a structured grid, the file's volume cells of a mesh."""
        if self.mesh is not None:
            return self.mesh.cells
        I, J, K = self.dims
        return (I - 1) * (J - 1) * (K - 1)


def data_dir(explicit: str | Path | None = None) -> Path | None:
    """--data-dir, else $SORTFIRST_DATA, else ../shared/datasets/vtk-data beside the project."""
    if explicit:
        return Path(explicit)
    if os.environ.get("SORTFIRST_DATA"):
        return Path(os.environ["SORTFIRST_DATA"])
    default = PROJECT_ROOT.parent / "shared" / "datasets" / "vtk-data"
    return default if default.is_dir() else None


def sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def verify(path: Path) -> str:
    """Size and sha256 against the published sums; returns the digest."""
    size, digest = CHECKSUMS[path.name]
    if not path.is_file():
        raise InputError(f"data file not found: {path} (use --data-dir, $SORTFIRST_DATA or `sortfirst fetch-data`)")
    if path.stat().st_size != size:
        raise InputError(f"{path}: {path.stat().st_size} bytes, expected {size} (corrupt or wrong file)")
    got = sha256(path)
    if got != digest:
        raise InputError(f"{path}: sha256 {got[:12]}... does not match the published {digest[:12]}...")
    return got


def real_available(name: str, directory: str | Path | None = None) -> bool:
    d = data_dir(directory)
    return d is not None and all((d / f).is_file() for f in REAL[name][:2])


def _load_real(name: str, directory) -> Dataset:
    d = data_dir(directory)
    if d is None:
        raise InputError(f"dataset {name!r} needs its data files: give --data-dir or set $SORTFIRST_DATA")
    xyz_file, q_file, scalar_name = REAL[name]
    digests = [verify(d / xyz_file), verify(d / q_file)]
    g = plot3d.read_xyz(d / xyz_file)
    q = plot3d.read_q(d / q_file, g.dims, tail=KNOWN_TAIL.get(q_file, 0))
    rho = q.q[0]
    if name == "bluntfin":
        scalar = rho
    else:  # lox-post: density is constant 1.0 (incompressible), so velocity magnitude
        scalar = np.linalg.norm(q.q[1:4], axis=0) / rho
    return Dataset(name, g.dims, g.xyz, np.ascontiguousarray(scalar), scalar_name, True,
                   hashlib.sha256("".join(digests).encode()).hexdigest())


_SYN = re.compile(r"^synthetic:(.*)$")


def parse_synthetic(spec: str) -> tuple[tuple[int, int, int], int, float]:
    body = _SYN.match(spec).group(1)
    params: dict[str, str] = {}
    for part in filter(None, body.split(",")):
        if "=" not in part:
            raise InputError(f"synthetic parameter {part!r} is not key=value (in {spec!r})")
        k, v = part.split("=", 1)
        if k in params:
            raise InputError(f"synthetic parameter {k!r} given twice")
        params[k.strip()] = v.strip()
    unknown = set(params) - {"dims", "seed", "warp"}
    if unknown:
        raise InputError(f"unknown synthetic parameter(s) {sorted(unknown)} (allowed: dims, seed, warp)")
    if "dims" not in params:
        raise InputError(f"synthetic spec {spec!r} needs dims=IxJxK")
    m = re.fullmatch(r"(-?\d+)x(-?\d+)x(-?\d+)", params["dims"])
    if not m:
        raise InputError(f"synthetic dims {params['dims']!r} must be IxJxK with integers")
    dims = tuple(int(x) for x in m.groups())
    if min(dims) < 2:
        raise InputError(f"synthetic dims {params['dims']!r}: each must be >= 2 (one cell needs 2 points)")
    if dims[0] * dims[1] * dims[2] > MAX_SYNTHETIC_POINTS:
        raise InputError(f"synthetic dims {params['dims']!r}: {dims[0]*dims[1]*dims[2]:,} points exceed "
                         f"the limit of {MAX_SYNTHETIC_POINTS:,} (too large for memory)")
    limits.require(f"synthetic dims {params['dims']!r}", limits.grid_bytes(dims))
    try:
        seed = int(params.get("seed", "0"))
    except ValueError:
        raise InputError(f"synthetic seed {params['seed']!r} is not an integer") from None
    if seed < 0:
        raise InputError(f"synthetic seed {seed} must be >= 0")
    try:
        warp = float(params.get("warp", "0.5"))
    except ValueError:
        raise InputError(f"synthetic warp {params['warp']!r} is not a number") from None
    if not (0.0 <= warp <= 1.0):
        raise InputError(f"synthetic warp {warp} must be in [0, 1] (larger folds cells inside out)")
    return dims, seed, warp


def _lattice(dims):
    I, J, K = dims
    k, j, i = np.meshgrid(np.arange(K), np.arange(J), np.arange(I), indexing="ij")
    return np.stack([i.ravel() / (I - 1), j.ravel() / (J - 1), k.ravel() / (K - 1)], axis=1)


def synthetic(dims, seed: int, warp: float) -> tuple[np.ndarray, np.ndarray]:
    """A randomly warped curvilinear grid on [0,1]^3 scaled by dims, and a smooth scalar field.

    The warp is a sum of smooth sine modes whose gradient is bounded by warp * 0.5 < 1 in the
    lattice's own units, so the map stays one-to-one: no cell is folded inside out.
    """
    rng = np.random.default_rng(seed)
    u = _lattice(dims)
    scale = np.asarray(dims, dtype=np.float64) - 1
    disp = np.zeros_like(u)
    n_modes = 6
    for _ in range(n_modes):
        kvec = rng.uniform(-2.0, 2.0, 3) * np.pi
        phase = rng.uniform(0, 2 * np.pi)
        direction = rng.normal(size=3)
        direction /= np.linalg.norm(direction)
        # |grad| of one mode in cell units: |k| * amp * max(scale)/... bounded via normalisation below
        disp += np.sin(u @ kvec + phase)[:, None] * direction / np.linalg.norm(kvec)
    # In lattice units (cells), the gradient of sum_m sin(k.u)/|k| is at most n_modes / min cell size.
    xyz = u * scale + disp * (0.5 * warp / n_modes) * scale.min()
    centers = rng.uniform(0.2, 0.8, (4, 3))
    widths = rng.uniform(0.15, 0.35, 4)
    scalar = sum(np.exp(-((u - c) ** 2).sum(1) / (w * w)) for c, w in zip(centers, widths))
    return xyz, scalar


def delta_wing() -> tuple[np.ndarray, np.ndarray]:
    """Synthetic stand-in for the NASA delta wing on its 56x54x70 grid (the real file is not public).

    A body-fitted H-type grid around a thin delta wing (apex at the origin, chord 1, leading-edge
    sweep ~ 65 degrees): i runs along the chord (with a wake), j across the span, fanned with the
    local semispan so grid lines follow the leading edges, k normal to the wing with geometric
    clustering toward its surface. The scalar is a vortex-like field: two leading-edge vortices
    above the wing whose cores grow and lift downstream.
    """
    I, J, K = DELTA_WING_DIMS
    s = np.linspace(0, 1, I)
    x = -0.3 + 1.8 * s                                # chord 0..1 with upstream and wake
    t = np.linspace(-1, 1, J)
    eta = np.sign(t) * np.abs(t) ** 1.3               # cluster toward the symmetry plane
    w = np.linspace(-1, 1, K)
    zeta = np.sign(w) * np.abs(w) ** 2.0              # cluster toward the wing plane
    X, Y, Z = np.meshgrid(x, eta, zeta, indexing="ij")
    semispan = 0.15 + 0.47 * np.clip(X, 0, 1)         # tan(25 deg) ~ 0.47 opening of the wing
    Yw = Y * (semispan + 0.5)
    on_wing = (X >= 0) & (X <= 1) & (np.abs(Yw) <= 0.47 * np.clip(X, 0, 1))
    thickness = 0.02 * np.where(on_wing, np.sin(np.pi * np.clip(X, 0, 1)), 0.0)
    Zw = Z * 0.8 + np.sign(Z) * thickness * (1 - np.abs(Z))
    xyz = np.stack([X, Yw, Zw], axis=-1).transpose(2, 1, 0, 3).reshape(-1, 3)  # i fastest
    px, py, pz = xyz[:, 0], xyz[:, 1], xyz[:, 2]
    chord = np.clip(px, 0, 1.5)
    core_y = 0.47 * chord * 0.7
    core_z = 0.06 + 0.08 * chord
    rc = 0.03 + 0.05 * chord
    scalar = np.zeros(len(px))
    for side in (-1, 1):
        r2 = (py - side * core_y) ** 2 + (pz - core_z) ** 2
        scalar += np.exp(-r2 / (rc * rc)) * np.clip(px + 0.3, 0, None)
    scalar += 0.2 * np.exp(-(pz / 0.05) ** 2) * (np.abs(py) <= 0.47 * np.clip(px, 0, 1))
    return np.ascontiguousarray(xyz), scalar


SCALARS = ("density", "velocity-magnitude", "momentum-x", "momentum-y", "momentum-z", "energy", "mach")
GAMMA = 1.4  # ratio of specific heats of air: PLOT3D Q files are non-dimensional ideal-gas states


PLOT3D_KEYS = ("xyz", "q", "scalar", "name", "block", "precision", "records", "byteorder", "iblank")
MESH_KEYS = ("scalar", "name", "orient", "drop")
_CHOICES = {"precision": {"single": 4, "double": 8}, "records": {"yes": True, "no": False},
            "byteorder": {"big": ">", "little": "<"}, "iblank": {"yes": True, "no": False},
            "orient": {"fix": "fix"}, "drop": {"degenerate": "degenerate"}}
MAX_LABEL = 64


def _key_values(kind: str, spec: str, parts: list[str], allowed: tuple[str, ...]) -> dict[str, str]:
    """`k=v` parts -> {k: v}, in order. A part that is not `known-key=value` is refused: a file path
    with a comma cannot be told from a parameter, so paths must not contain commas (`=` is fine:
    a value runs from the first `=` to the next comma)."""
    out: dict[str, str] = {}
    for part in parts:
        k, sep, v = part.partition("=")
        k, v = k.strip(), v.strip()
        if not sep or k not in allowed:
            what = f"unknown {kind} parameter {k!r}" if sep else f"{kind} parameter {part.strip()!r} is not key=value"
            raise InputError(f"{what} in {spec!r} (allowed: {', '.join(allowed)}; file paths must not "
                             f"contain ',')")
        if k in out:
            raise InputError(f"{kind} parameter {k!r} given twice in {spec!r}")
        if not v:
            raise InputError(f"{kind} parameter {k}= needs a value (in {spec!r})")
        if k in _CHOICES and v not in _CHOICES[k]:
            raise InputError(f"{kind} parameter {k}={v!r}: one of {', '.join(_CHOICES[k])}")
        out[k] = v
    if "name" in out:
        _check_label(out["name"], spec)
    return out


def _check_label(name: str, spec: str) -> None:
    if len(name) > MAX_LABEL or not name.isprintable() or "/" in name:
        raise InputError(f"name={name!r} in {spec!r}: a short label (at most {MAX_LABEL} printable "
                         f"characters, no '/')")


def parse_plot3d(spec: str) -> dict[str, str]:
    """`plot3d:xyz=PATH,q=PATH[,k=v...]` -> {k: v} with scalar defaulted to density."""
    p = _key_values("plot3d", spec, [x for x in spec[len("plot3d:"):].split(",") if x.strip()], PLOT3D_KEYS)
    for k in ("xyz", "q"):
        if not p.get(k):
            raise InputError(f"plot3d spec {spec!r} needs {k}=PATH")
    p.setdefault("scalar", "density")
    if p["scalar"] not in SCALARS:
        raise InputError(f"plot3d scalar {p['scalar']!r} unknown (one of: {', '.join(SCALARS)})")
    if "block" in p and p["block"] != "all" and not re.fullmatch(r"[1-9]\d{0,5}", p["block"]):
        raise InputError(f"plot3d block={p['block']!r}: a block number 1, 2, ... or 'all'")
    return p


def plot3d_force(p: dict[str, str]) -> plot3d.Force:
    return plot3d.Force(order=_CHOICES["byteorder"].get(p.get("byteorder", "")),
                        precision=_CHOICES["precision"].get(p.get("precision", "")),
                        records=_CHOICES["records"].get(p.get("records", "")),
                        iblank=_CHOICES["iblank"].get(p.get("iblank", "")))


def parse_mesh(spec: str) -> dict[str, str]:
    """`mesh:PATH[,k=v...]` -> {path, k: v}: the path is everything before the first comma."""
    path, *rest = spec[len("mesh:"):].split(",")
    path = path.strip()
    if not path:
        raise InputError(f"mesh spec {spec!r} needs a file: mesh:PATH[,scalar=NAME]")
    out = _key_values("mesh", spec, [x for x in rest if x.strip()], MESH_KEYS)
    out["path"] = path
    return out


def input_files(spec: str) -> list[Path]:
    """The files a `plot3d:` or `mesh:` spec reads ([] for the others), as given."""
    spec = spec.strip()
    if spec.startswith("plot3d:"):
        p = parse_plot3d(spec)
        return [Path(p["xyz"]).expanduser(), Path(p["q"]).expanduser()]
    if spec.startswith("mesh:"):
        return [Path(parse_mesh(spec)["path"]).expanduser()]
    return []


def label(spec: str) -> str:
    """The short name of a dataset in tables and plots: a user grid's `name=`, else its file's stem
    (never its folder); the spec itself for the built-in datasets."""
    spec = spec.strip()
    if not spec.startswith(("plot3d:", "mesh:")):
        return spec
    p = parse_plot3d(spec) if spec.startswith("plot3d:") else parse_mesh(spec)
    if "name" in p:
        return p["name"]
    return Path(p["xyz"] if "xyz" in p else p["path"]).stem


def resolve_spec(spec: str, base: str | Path | None) -> str:
    """The spec with its relative file paths made absolute against `base` (a config file's folder)."""
    spec = spec.strip()
    if base is None or not spec.startswith(("plot3d:", "mesh:")):
        return spec

    def fix(path: str) -> str:
        p = Path(path).expanduser()
        return str(p if p.is_absolute() else (Path(base) / p).resolve())

    kind = "plot3d" if spec.startswith("plot3d:") else "mesh"
    given = [x for x in spec[len(kind) + 1:].split(",") if x.strip()]
    if kind == "plot3d":
        p = _key_values(kind, spec, given, PLOT3D_KEYS)
        return "plot3d:" + ",".join(f"{k}={fix(v) if k in ('xyz', 'q') else v}" for k, v in p.items())
    p = parse_mesh(spec)
    return f"mesh:{fix(p.pop('path'))}" + "".join(f",{k}={v}" for k, v in p.items())


def check_spec(spec: str) -> None:
    """Syntax and file existence of a spec (cheap: what a config checks before any run)."""
    spec = spec.strip()
    if spec.startswith("synthetic:"):
        parse_synthetic(spec)
    elif spec.startswith("plot3d:"):
        p = parse_plot3d(spec)
        for k in ("xyz", "q"):
            _existing(Path(p[k]).expanduser(), spec, f"plot3d {k}")
    elif spec.startswith("mesh:"):
        _existing(Path(parse_mesh(spec)["path"]).expanduser(), spec, "mesh")
    elif spec not in REAL and spec != "delta-wing":
        raise InputError(f"unknown dataset {spec!r}")


def plot3d_scalar(q: np.ndarray, name: str, where: str) -> np.ndarray:
    """A named field from the 5 conserved variables (density, momentum x/y/z, total energy)."""
    rho = q[0]
    if name == "density":
        return rho
    if name.startswith("momentum-"):
        return q[1 + "xyz".index(name[-1])]
    if name == "energy":
        return q[4]
    if (rho <= 0).any():
        raise InputError(f"{where}: {name} needs density > 0 ({int((rho <= 0).sum())} point(s) are not)")
    vel2 = (q[1:4] ** 2).sum(0) / (rho * rho)
    if name == "velocity-magnitude":
        return np.sqrt(vel2)
    pressure = (GAMMA - 1.0) * (q[4] - 0.5 * rho * vel2)
    if (pressure <= 0).any():
        raise InputError(f"{where}: mach needs pressure > 0 ({int((pressure <= 0).sum())} point(s) are not)")
    return np.sqrt(vel2 / (GAMMA * pressure / rho))


def _existing(path: Path, spec: str, what: str) -> Path:
    if path.is_file():
        return path
    body = spec.split(":", 1)[1]
    if "," in body and Path(body.split("=", 1)[-1] if what != "mesh" else body).expanduser().is_file():
        raise InputError(f"{what} file not found: {path} (a file path must not contain ','; rename "
                         f"the file or link it under a name without one)")
    if path.is_dir():
        raise InputError(f"{what} file {path} is a folder, not a file")
    if path.exists():  # a device, a pipe, a socket: no size to price, nothing to read twice
        raise InputError(f"{what} file {path} is not a regular file")
    raise InputError(f"{what} file not found: {path}")


# HEX corner k of cell (i, j, k) in VTK order -> the lattice offset (a, b, c)
_HEX_OFFS = ((0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1))


def block_hexahedra(dims: tuple[int, int, int], base: int = 0) -> np.ndarray:
    """(C, 8) VTK-ordered corner ids of a structured block with point ids base + i + I (j + J k)."""
    I, J, K = dims
    k, j, i = np.meshgrid(np.arange(K - 1), np.arange(J - 1), np.arange(I - 1), indexing="ij")
    origin = (i + I * (j + J * k)).ravel().astype(np.int64)
    offs = np.array([a + I * (b + J * c) for a, b, c in _HEX_OFFS], dtype=np.int64)
    return base + origin[:, None] + offs


def _load_plot3d(spec: str) -> Dataset:
    p = parse_plot3d(spec)
    xyz_path = _existing(Path(p["xyz"]).expanduser(), spec, "plot3d xyz")
    q_path = _existing(Path(p["q"]).expanduser(), spec, "plot3d q")
    force = plot3d_force(p)
    gh = plot3d.inspect(xyz_path, "xyz", force)
    qh = plot3d.inspect(q_path, "q", force)
    if qh.blocks != gh.blocks:
        raise InputError(f"{q_path}: {qh.blocks} Q block(s), the grid {xyz_path} has {gh.blocks}")
    which = p.get("block")
    if which is None and gh.blocks > 1:
        which = "all"
    if which == "all":
        blocks = list(range(gh.blocks))
    else:
        b = int(which or 1) - 1
        if b >= gh.blocks:
            raise InputError(f"plot3d block={which}: {xyz_path} has {gh.blocks} block(s)")
        blocks = [b]
    dims = [plot3d.check_block(gh, b) for b in blocks]
    limits.require(f"{label(spec)}: PLOT3D grid {', '.join('x'.join(map(str, d)) for d in dims)}",
                   sum(limits.grid_bytes(d) for d in dims))
    grids = [plot3d.read_grid(gh, b) for b in blocks]
    big = max(float(np.abs(g.xyz).max()) for g in grids)
    if big > meshfile.MAX_COORDINATE:
        raise InputError(f"{xyz_path}: coordinates up to {big:.3g}: the grid's extent is not representable "
                         f"(squared distances overflow beyond {meshfile.MAX_COORDINATE:g}; rescale the grid)")
    sols = [plot3d.read_solution(qh, b, g.dims) for b, g in zip(blocks, grids)]
    with np.errstate(over="ignore", invalid="ignore"):
        scalar = np.ascontiguousarray(np.concatenate([plot3d_scalar(q.q, p["scalar"], spec) for q in sols]),
                                      dtype=np.float64)
    if not np.isfinite(scalar).all():
        raise InputError(f"{q_path}: scalar {p['scalar']!r} is not finite at {int((~np.isfinite(scalar)).sum())} "
                         f"point(s) (solution values too large)")
    if scalar.min() == scalar.max():
        warnings.warn(f"{spec}: scalar {p['scalar']!r} is constant ({scalar[0]:g})", stacklevel=3)
    files = f"{sha256(xyz_path)}:{sha256(q_path)}:{gh.layout}:{qh.layout}"
    if which != "all":
        key = hashlib.sha256(f"plot3d:{files}:{p['scalar']}:{blocks[0]}".encode()).hexdigest()
        return Dataset(spec, grids[0].dims, grids[0].xyz, scalar, p["scalar"], True, key)
    # every block: one mesh of hexahedra (each block takes the structured parity split)
    base = np.cumsum([0] + [len(g.xyz) for g in grids])
    hexes = np.concatenate([block_hexahedra(g.dims, int(o)) for g, o in zip(grids, base)])
    xyz = np.ascontiguousarray(np.concatenate([g.xyz for g in grids]))
    m = meshfile.VolumeMesh(xyz, [("hexahedron", hexes)], scalar, p["scalar"])
    return Dataset(spec, None, xyz, scalar, p["scalar"], True, f"mesh:plot3d:{files}:all", m)


def _load_mesh(spec: str) -> Dataset:
    p = parse_mesh(spec)
    path = _existing(Path(p["path"]).expanduser(), spec, "mesh")
    m = meshfile.read(path, p.get("scalar"), f"mesh {str(path)!r}", orient=p.get("orient"), drop=p.get("drop"))
    # the key of the triangles: the file's contents and what changes the cells (not the scalar)
    key = f"mesh:{sha256(path)}" + "".join(f":{k}={p[k]}" for k in ("orient", "drop") if k in p)
    return Dataset(spec, None, m.points, m.scalar, m.scalar_name, True, key, m)


def load(spec: str, directory: str | Path | None = None) -> Dataset:
    spec = spec.strip()
    if spec.startswith("plot3d:"):
        return _load_plot3d(spec)
    if spec.startswith("mesh:"):
        return _load_mesh(spec)
    if spec in REAL:
        return _load_real(spec, directory)
    if spec == "delta-wing":
        xyz, scalar = delta_wing()
        return Dataset(spec, DELTA_WING_DIMS, xyz, scalar, "vortex field (synthetic)", False, "delta-wing:v1")
    if _SYN.match(spec):
        dims, seed, warp = parse_synthetic(spec)
        xyz, scalar = synthetic(dims, seed, warp)
        return Dataset(spec, dims, xyz, scalar, "gaussian bumps (synthetic)", False,
                       f"synthetic:{dims}:{seed}:{warp}:v1")
    raise InputError(f"unknown dataset {spec!r} (known: bluntfin, lox-post, delta-wing, "
                     f"synthetic:dims=IxJxK,seed=S[,warp=W], plot3d:xyz=PATH,q=PATH[,key=value...], "
                     f"mesh:PATH[,key=value...]; docs/datasets.md)")


def dims_of(spec: str, directory=None) -> tuple[int, int, int] | None:
    """Dims without loading the whole file (for `stats` of a real grid the header suffices)."""
    spec = spec.strip()
    if spec in REAL or spec.startswith(("plot3d:", "mesh:")):
        return load(spec, directory).dims
    if spec == "delta-wing":
        return DELTA_WING_DIMS
    if _SYN.match(spec):
        return parse_synthetic(spec)[0]
    raise InputError(f"unknown dataset {spec!r}")


def list_datasets(directory=None) -> list[dict]:
    out = []
    for name, (xyz, q, scal) in REAL.items():
        out.append({"name": name, "real": True, "scalar": scal, "files": [xyz, q],
                    "available": real_available(name, directory)})
    out.append({"name": "delta-wing", "real": False, "scalar": "vortex field (synthetic)",
                "dims": list(DELTA_WING_DIMS), "available": True})
    out.append({"name": "synthetic:dims=IxJxK,seed=S[,warp=W]", "real": False,
                "scalar": "gaussian bumps (synthetic)", "available": True})
    out.append({"name": "plot3d:xyz=PATH,q=PATH[,scalar=NAME][,name=LABEL][,block=K|all]", "real": True,
                "scalar": "density (or scalar=" + "|".join(SCALARS[1:]) + ")", "available": True})
    out.append({"name": "mesh:PATH[,scalar=NAME][,name=LABEL][,orient=fix][,drop=degenerate]", "real": True,
                "scalar": "first one-component point array that is not an id array (or scalar=NAME, "
                "NAME:mag, NAME:K)", "available": True})
    return out

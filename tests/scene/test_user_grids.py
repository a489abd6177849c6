"""Users' own grids: `mesh:` (meshio volume meshes, conforming split) and `plot3d:` specs.

Oracles: a brute-force face count (a Python dict over every tetrahedron face), the structured
path's triangles, closed-form volumes and box surfaces, and hand-made non-conforming meshes.
"""
from __future__ import annotations

import itertools
import os

import meshio
import numpy as np
import pytest

from helpers import plot3d_files
from helpers.user_meshes import HEX_OFFS, brute_faces, lattice_hexes, lattice_points, mixed_box, write
from sortfirst.core.errors import InputError
from sortfirst.algorithms.scene import datasets, plot3d, tetrahedra, unstructured
from sortfirst.algorithms.scene.build import build_scene, triangles_cached

POST = (datasets.data_dir() or datasets.PROJECT_ROOT) / "post.vtk"
needs_post = pytest.mark.skipif(not POST.is_file() and not os.environ.get("SORTFIRST_REQUIRE_DATA"),
                                reason="post.vtk not found (../shared/datasets/vtk-data)")


def tet_volumes(points, tets):
    p = points[tets]
    d = p[:, 1:] - p[:, :1]
    return np.einsum("ij,ij->i", np.cross(d[:, 0], d[:, 1]), d[:, 2]) / 6


def on_box_surface(points, tris, lo, hi):
    """Every triangle lies in one face plane of the box [lo, hi]."""
    p = points[tris]  # (F, 3, 3)
    flat = [(np.all(p[:, :, a] == lo[a], 1) | np.all(p[:, :, a] == hi[a], 1)) for a in range(3)]
    return np.logical_or.reduce(flat)


# --- post.vtk, a real unstructured tetrahedral grid ---------------------------------------------

@needs_post
def test_post_vtk_counts_against_brute_force(cli):
    code, out, _ = cli("stats", f"mesh:{POST}")
    assert code == 0
    m = meshio.read(str(POST))
    tets = m.cells_dict["tetra"]
    faces = brute_faces(tets)
    assert out["dims"] is None
    assert out["cells"] == len(tets) == out["tetrahedra"]
    assert out["vertices"] == len(m.points)
    assert out["triangles"] == len(faces)
    assert out["exterior_triangles"] == sum(1 for v in faces.values() if v == 1)
    assert out["scalar"] == "Pressure"


@needs_post
@pytest.mark.parametrize("argv", [
    ["scene", "--view", "3"],
    ["decompose", "--algorithm", "OJD-E", "-P", "8", "--width", "96", "--height", "96"],
    ["render", "--algorithm", "HHD", "-P", "4", "--width", "64", "--height", "64"],
    ["simulate", "--algorithm", "HJD", "-P", "16", "--width", "96", "--height", "96"],
])
def test_post_vtk_every_command(cli, argv):
    code, out, err = cli(argv[0], f"mesh:{POST}", *argv[1:])
    assert code == 0, err


@needs_post
def test_post_vtk_run_with_relative_path(tmp_path, cli):
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "post.vtk").write_bytes(POST.read_bytes())
    cfg = tmp_path / "c.yaml"
    cfg.write_text("datasets: ['mesh:data/post.vtk']\nalgorithms: [HHD]\nP: [2]\nmesh: [32]\n"
                   "screen: {width: 64, height: 64}\noutputs: {plots: [], report: false}\n")
    cwd = os.getcwd()
    os.chdir("/")
    try:
        code, out, err = cli("run", str(cfg), "--out", str(tmp_path / "out"), as_json=False)
    finally:
        os.chdir(cwd)
    assert code == 0, err
    import pandas as pd
    t = pd.read_csv(tmp_path / "out" / "table.csv")
    assert len(t) == 1 and t["dataset"][0] == f"mesh:{tmp_path / 'data' / 'post.vtk'}"


def test_config_resolves_relative_paths(tmp_path):
    from sortfirst.experiments.configs.config import ConfigError, parse
    (tmp_path / "sub").mkdir()
    write(tmp_path / "sub" / "m.vtu", lattice_points((2, 2, 2)), [("hexahedron", lattice_hexes((2, 2, 2)))],
          {"s": np.arange(8.0)})
    cfg = tmp_path / "c.yaml"
    cfg.write_text("datasets: ['mesh:sub/m.vtu,scalar=s', 'plot3d:xyz=g.bin,q=q.bin']\n")
    with pytest.raises(ConfigError, match=r"datasets\[1\].*plot3d xyz file not found"):
        parse(cfg)
    cfg.write_text("datasets: ['mesh:sub/m.vtu,scalar=s']\n")
    assert parse(cfg).datasets == [f"mesh:{tmp_path / 'sub' / 'm.vtu'},scalar=s"]


# --- the structured / unstructured equivalence -----------------------------------------------------

@pytest.mark.parametrize("dims", [(2, 2, 2), (4, 3, 5), (6, 5, 4)])
def test_hex_vtu_equals_structured_path(tmp_path, dims):
    xyz, scalar = datasets.synthetic(dims, 3, 0.4)
    spec = write(tmp_path / "g.vtu", xyz, [("hexahedron", lattice_hexes(dims))], {"f": scalar})
    ds = datasets.load(spec)
    tris, interior = triangles_cached(ds)
    ref_t, ref_i = tetrahedra.triangles(dims)
    assert ds.tetrahedra == tetrahedra.counts(dims)["tetrahedra"] == 5 * ds.cells
    got = {tuple(t): i for t, i in zip(np.sort(tris, 1).tolist(), interior.tolist())}
    ref = {tuple(t): i for t, i in zip(np.sort(ref_t, 1).tolist(), ref_i.tolist())}
    assert got == ref
    # and tetrahedron for tetrahedron
    s = unstructured.split([("hexahedron", lattice_hexes(dims))], len(xyz))
    assert s.method == "parity-5"
    assert {tuple(sorted(t)) for t in s.tets.tolist()} == \
        {tuple(sorted(t)) for t in tetrahedra.tetrahedra(dims).tolist()}


def test_structured_scene_equals_mesh_scene(tmp_path):
    dims = (5, 4, 6)
    xyz, scalar = datasets.synthetic(dims, 1, 0.5)
    plot3d_files.write_xyz(tmp_path / "g.bin", [dims], [xyz])
    q = np.vstack([scalar[None], np.zeros((3, len(scalar))), 2 + scalar[None]])
    plot3d_files.write_q(tmp_path / "q.bin", [dims], [q])
    p3 = build_scene(f"plot3d:xyz={tmp_path / 'g.bin'},q={tmp_path / 'q.bin'}", "3", 64, 64)
    g = plot3d.read_xyz(tmp_path / "g.bin")  # the float32 coordinates the PLOT3D path sees
    m = build_scene(write(tmp_path / "g.vtu", g.xyz, [("hexahedron", lattice_hexes(dims))]), "3", 64, 64)
    assert p3.triangles_total == m.triangles_total and p3.B == m.B
    assert set(map(tuple, np.sort(p3.triangles, 1).tolist())) == set(map(tuple, np.sort(m.triangles, 1).tolist()))


# --- the conforming split of mixed cells ----------------------------------------------------------

@pytest.mark.parametrize("seed", [0, 1, 2])
def test_mixed_cells_split_conformingly(tmp_path, seed):
    pts, cells = mixed_box(3, seed)
    s = unstructured.split(cells, len(pts))
    assert s.method == "cone"
    assert len(s.tets) == 6 * len(cells[0][1]) + 3 * len(cells[1][1]) + 2 * len(cells[2][1])
    vol = tet_volumes(pts, s.tets)
    assert (vol > 0).all() and np.isclose(vol.sum(), 27.0)
    faces = brute_faces(s.tets)
    assert max(faces.values()) == 2
    boundary = np.array([f for f, c in faces.items() if c == 1])
    # conforming: the only faces of one tetrahedron are the 2 x 6 x 9 halves of the box's squares
    assert len(boundary) == 2 * 6 * 9 and on_box_surface(pts, boundary, [0] * 3, [3] * 3).all()
    ds = datasets.load(write(tmp_path / "m.vtu", pts, cells))
    tris, interior = triangles_cached(ds)
    assert ds.tetrahedra == len(s.tets) and ds.cells == sum(len(c) for _, c in cells)
    assert {tuple(t): bool(i) for t, i in zip(tris.tolist(), interior.tolist())} == \
        {f: c == 2 for f, c in faces.items()}


def test_quad_faces_cut_through_smallest_vertex():
    pts, cells = mixed_box(2, seed=5)
    s = unstructured.split(cells, len(pts))
    edges = {tuple(sorted(e)) for t in s.tets.tolist() for e in itertools.combinations(t, 2)}
    for kind, conn in cells:
        for f in (f for f in unstructured.FACES[kind] if len(f) == 4):
            for q in conn[:, list(f)].tolist():
                m = int(np.argmin(q))
                assert tuple(sorted((q[m], q[(m + 2) % 4]))) in edges
                assert tuple(sorted((q[(m + 1) % 4], q[(m + 3) % 4]))) not in edges


# --- bad meshes: one line, exit 2 -------------------------------------------------------------------

def _tet_pair():
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1.0]])
    return pts, np.array([[0, 1, 2, 3], [1, 2, 3, 4]])


def _hanging():
    """A 2x2x2 cube beside four unit cubes on its x = 2 face: 2 coarse triangles carry hanging nodes."""
    pts = {}

    def pid(p):
        return pts.setdefault(tuple(p), len(pts))
    big = [pid(np.array(o) * 2) for o in HEX_OFFS]
    small = [[pid(np.array(o) + (2, j, k)) for o in HEX_OFFS] for j in (0, 1) for k in (0, 1)]
    return np.array(list(pts), dtype=float), [("hexahedron", np.array([big] + small))]


def test_hanging_nodes_counted():
    # the coarse cube's 2 triangles on x = 2, and on each of its faces y = 0, y = 2, z = 0, z = 2 the
    # one triangle along the edge at x = 2, which carries the fine side's mid-edge node
    pts, cells = _hanging()
    with pytest.raises(InputError, match=r"not conforming: 6 unmatched face"):
        unstructured.triangulate(pts, cells, "m")


def test_differently_cut_face_counted():
    # a cube as 6 tetrahedra beside a cube whose shared face x = 1 is cut along the other diagonal
    pts = lattice_points((3, 2, 2))
    left = unstructured._cone("hexahedron", lattice_hexes((3, 2, 2))[:1])
    right = lattice_hexes((3, 2, 2))[1]
    fx = [right[0], right[3], right[7], right[4]]  # its x = 1 face; the left cube cut it at the min id
    m = int(np.argmin(fx))
    other = (fx[(m + 1) % 4], fx[(m + 3) % 4])    # cone the right cube from an end of the other diagonal
    apex = other[0]
    tets = [list(left[i]) for i in range(len(left))]
    for f in unstructured.FACES["hexahedron"]:
        q = [right[i] for i in f]
        if apex in q:
            continue
        if sorted(q) == sorted(fx):
            k = q.index(other[1])
            q = q[k:] + q[:k]
        else:
            k = int(np.argmin(q))
            q = q[k:] + q[:k]
        tets += [[apex, q[0], q[1], q[2]], [apex, q[0], q[2], q[3]]]
    tets = np.array(tets)
    tris, counts = unstructured.faces(tets, len(pts))
    assert (counts == 1).sum() == 2 * 10 + 4  # the 10 outer squares and the 4 halves of x = 1
    assert unstructured.unmatched_faces(pts, tris[counts == 1]) == 4


def test_conforming_meshes_have_no_unmatched_faces():
    pts, cells = mixed_box(3, seed=4)
    tris, counts = unstructured.faces(unstructured.split(cells, len(pts)).tets, len(pts))
    assert unstructured.unmatched_faces(pts, tris[counts == 1]) == 0


def _bad_files(tmp_path):
    pts, tets = _tet_pair()
    out = {}
    p = tmp_path / "text.vtk"
    p.write_text("this is not a mesh\n")
    out["not a mesh"] = (f"mesh:{p}", "meshio cannot read")
    p = tmp_path / "thing.xyzzy"
    p.write_bytes(b"\0" * 64)
    out["unknown format"] = (f"mesh:{p}", "meshio cannot read")
    out["surface only"] = (write(tmp_path / "s.vtu", pts, [("triangle", np.array([[0, 1, 2]]))]),
                           "no volume cells")
    nan = pts.copy()
    nan[4, 1] = np.nan
    out["nan"] = (write(tmp_path / "n.vtu", nan, [("tetra", tets)]), "NaN")
    out["inverted"] = (write(tmp_path / "i.vtu", pts, [("tetra", np.array([[0, 1, 2, 3], [1, 2, 3, 4],
                                                                           [0, 2, 1, 3]]))]),
                       "cell 2 (tetra) is inverted")
    flat = np.vstack([pts, [[0.5, 0.5, 0]]])
    out["degenerate"] = (write(tmp_path / "d.vtu", flat, [("tetra", np.array([[0, 1, 2, 3], [0, 1, 2, 5]]))]),
                         "cell 1 (tetra) is degenerate")
    out["unknown scalar"] = (write(tmp_path / "u.vtu", pts, [("tetra", tets)], {"p": np.arange(5.0)}) + ",scalar=q",
                             "unknown scalar 'q'")
    hp, hc = _hanging()
    out["hanging"] = (write(tmp_path / "h.vtu", hp, hc), "6 unmatched face")
    out["missing"] = (f"mesh:{tmp_path / 'nope.vtu'}", "file not found")
    out["folder"] = (f"mesh:{tmp_path}", "is a folder, not a file")
    out["device"] = ("mesh:/dev/zero", "/dev/zero is not a regular file")  # endless: never read
    out["bad param"] = (f"mesh:{tmp_path / 'u.vtu'},colour=red", "unknown mesh parameter")
    return out


@pytest.mark.parametrize("case", ["not a mesh", "unknown format", "surface only", "nan", "inverted",
                                  "degenerate", "unknown scalar", "hanging", "missing", "folder", "device",
                                  "bad param"])
def test_bad_mesh_files_exit_2(tmp_path, cli, case):
    spec, msg = _bad_files(tmp_path)[case]
    code, out, err = cli("stats", spec)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and msg in err and "Traceback" not in err


def test_mirrored_convention_accepted(tmp_path, cli):
    pts, tets = _tet_pair()
    code, out, _ = cli("stats", write(tmp_path / "m.vtu", pts, [("tetra", tets[:, [0, 2, 1, 3]])]))
    assert code == 0 and out["triangles"] == 7 and out["exterior_triangles"] == 6


def test_scalar_default_and_named(tmp_path):
    pts, tets = _tet_pair()
    spec = write(tmp_path / "s.vtu", pts, [("tetra", tets)],
                 {"vec": np.ones((5, 3)), "a": np.arange(5.0), "b": -np.arange(5.0)})
    assert datasets.load(spec).scalar_name == "a"
    ds = datasets.load(spec + ",scalar=b")
    assert ds.scalar_name == "b" and ds.scalar.tolist() == [0, -1, -2, -3, -4]
    with pytest.raises(InputError, match="3,"):
        datasets.load(spec + ",scalar=vec")


def test_cache_keyed_by_contents(tmp_path):
    pts, tets = _tet_pair()
    a = datasets.load(write(tmp_path / "a.vtu", pts, [("tetra", tets)]))
    (tmp_path / "b.vtu").write_bytes((tmp_path / "a.vtu").read_bytes())
    b = datasets.load(f"mesh:{tmp_path / 'b.vtu'}")
    c = datasets.load(write(tmp_path / "a.vtu", pts * 2, [("tetra", tets)]))
    assert a.key == b.key != c.key
    triangles_cached(a)
    warm = datasets.load(f"mesh:{tmp_path / 'b.vtu'}")
    t, _ = triangles_cached(warm)
    assert warm.tetrahedra == 2 and len(t) == 7


def test_memory_estimate_refuses_huge_mesh(tmp_path, monkeypatch):
    pts, tets = _tet_pair()
    spec = write(tmp_path / "a.vtu", pts, [("tetra", tets)])
    monkeypatch.setenv("SORTFIRST_MEMORY_LIMIT", "2000")  # the budget, not the machine's memory
    with pytest.raises(InputError, match="would need about .* above the limit of 2.0 kB"):
        datasets.load(spec)


# --- plot3d: -----------------------------------------------------------------------------------------

def _plot3d_pair(tmp_path, q, dims=(2, 2, 2), order="<"):
    plot3d_files.write_xyz(tmp_path / "g.bin", [dims], [lattice_points(dims)], order=order)
    plot3d_files.write_q(tmp_path / "q.bin", [dims], [q], order=order)
    return f"plot3d:xyz={tmp_path / 'g.bin'},q={tmp_path / 'q.bin'}"


@pytest.mark.parametrize("order", ["<", ">"])
def test_plot3d_scalars(tmp_path, order):
    rho, u, v, w = 2.0, 0.5, -0.25, 1.0
    p = 1.0
    e = p / 0.4 + 0.5 * rho * (u * u + v * v + w * w)
    q = np.tile(np.array([[rho], [rho * u], [rho * v], [rho * w], [e]]), (1, 8)) * np.linspace(1, 1.5, 8)
    spec = _plot3d_pair(tmp_path, q, order=order)
    f32 = q.astype(np.float32).astype(np.float64)
    vel = np.sqrt((f32[1:4] ** 2).sum(0)) / f32[0]
    pres = 0.4 * (f32[4] - 0.5 * f32[0] * vel ** 2)
    want = {"density": f32[0], "momentum-x": f32[1], "momentum-y": f32[2], "momentum-z": f32[3],
            "energy": f32[4], "velocity-magnitude": vel, "mach": vel / np.sqrt(1.4 * pres / f32[0])}
    for name, ref in want.items():
        ds = datasets.load(f"{spec},scalar={name}")
        np.testing.assert_allclose(ds.scalar, ref, rtol=1e-12)
    assert datasets.load(spec).scalar_name == "density"
    np.testing.assert_allclose(datasets.load(f"{spec},scalar=mach").scalar[0], np.sqrt(
        (u * u + v * v + w * w) / (1.4 * p / rho)), rtol=1e-6)


def test_plot3d_stats_and_constant_warning(tmp_path, cli):
    q = np.ones((5, 24))
    spec = _plot3d_pair(tmp_path, q, dims=(2, 3, 4))
    code, out, err = cli("stats", spec)
    assert code == 0 and out["dims"] == [2, 3, 4] and out["cells"] == 6 and out["tetrahedra"] == 30
    assert out["triangles"] == tetrahedra.counts((2, 3, 4))["triangles"]
    assert err.strip().startswith("sortfirst: warning:") and "constant" in err and err.count("\n") == 1


@pytest.mark.parametrize("suffix,msg", [(",scalar=pressure", "unknown"), (",colour=1", "unknown plot3d parameter"),
                                         (",scalar=mach", "pressure > 0")])
def test_plot3d_bad_input(tmp_path, cli, suffix, msg):
    q = np.ones((5, 8))
    q[4] = 0.0  # zero energy: no positive pressure
    code, _, err = cli("stats", _plot3d_pair(tmp_path, q) + suffix)
    assert code == 2 and msg in err and err.count("\n") == 1


def test_config_refuses_a_bad_mesh_before_any_run(tmp_path):
    from sortfirst.experiments.configs.config import ConfigError, parse
    hp, hc = _hanging()
    write(tmp_path / "h.vtu", hp, hc)
    cfg = tmp_path / "c.yaml"
    cfg.write_text("datasets: ['synthetic:dims=4x4x4,seed=0', 'mesh:h.vtu']\n")
    with pytest.raises(ConfigError, match=r"c.yaml:1: datasets\[1\]: .*6 unmatched face"):
        parse(cfg)


def test_colouring_of_separate_parts_and_odd_rings():
    # two disjoint lattices: each part gets colour 0 on its own smallest id, the parity split on both
    a = lattice_hexes((3, 3, 2))
    pts = np.vstack([lattice_points((3, 3, 2)), lattice_points((3, 3, 2)) + (10, 0, 0)])
    b = a + 18
    s = unstructured.split([("hexahedron", np.vstack([a, b]))], len(pts))
    assert s.method == "parity-5" and len(s.tets) == 5 * 8
    c = unstructured.bipartite_colouring(len(pts), np.vstack([a, b]))
    assert c[0] == 0 and c[18] == 0
    # three hexahedra around a triangular hole: the inner ring is an odd cycle -> the vertex-order split
    ang = np.deg2rad([90, 210, 330])
    ring = [np.column_stack([r * np.cos(ang), r * np.sin(ang), np.full(3, z)]) for z in (0, 1) for r in (1, 2)]
    pts = np.vstack(ring)  # ids: inner z0 0-2, outer z0 3-5, inner z1 6-8, outer z1 9-11
    hexes = []
    for i in range(3):
        j = (i + 1) % 3
        h = [i, j, 3 + j, 3 + i, 6 + i, 6 + j, 9 + j, 9 + i]
        if tet_volumes(pts, unstructured._cone("hexahedron", np.array([h]))).min() < 0:
            h = [i, 3 + i, 3 + j, j, 6 + i, 9 + i, 9 + j, 6 + j]
        hexes.append(h)
    hexes = np.array(hexes)
    assert unstructured.bipartite_colouring(len(pts), hexes) is None
    tris, interior, ntet, method = unstructured.triangulate(pts, [("hexahedron", hexes)], "ring")
    assert method == "cone" and ntet == 18
    faces = brute_faces(unstructured.split([("hexahedron", hexes)], len(pts)).tets)
    assert len(tris) == len(faces) and int(interior.sum()) == sum(v == 2 for v in faces.values())
    # the boundary: 3 outer, 3 inner, 3 bottom and 3 top quads, 2 triangles each
    assert int((~interior).sum()) == 2 * 12


def test_plot3d_with_iblank_and_trailing_bytes(tmp_path, cli):
    dims = (3, 2, 2)
    plot3d_files.write_xyz(tmp_path / "g.bin", [dims], [lattice_points(dims)], iblank_list=[np.ones(12)])
    plot3d_files.write_q(tmp_path / "q.bin", [dims], [np.arange(60.0).reshape(5, 12) + 1])
    spec = f"plot3d:xyz={tmp_path / 'g.bin'},q={tmp_path / 'q.bin'},scalar=energy"
    ds = datasets.load(spec)
    assert ds.dims == dims and ds.scalar.tolist() == list(np.arange(48.0, 60.0) + 1)
    with open(tmp_path / "q.bin", "ab") as f:
        f.write(b"\0" * 8)
    code, out, err = cli("stats", spec)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "q.bin" in err and "8 trailing bytes" in err

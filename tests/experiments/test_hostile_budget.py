"""Hostile inputs, continued: every size a user can ask for is priced against one memory budget
before it is allocated, every input file a row reads is in its key, and nothing is left behind.

Each case is the reproduction of a failure seen before, generated here (bombs, sparse files,
FIFOs). The cases that would exhaust the host if they regressed run in a child process whose
address space is capped (tests/helpers/capped.py), with a budget far below the cap: a regression
fails the test instead of taking the machine down."""
import json
import math
import os
import re
import stat
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from helpers.capped import assert_refused, run_many_capped, run_measured
from helpers.hostile import BASE  # the tiny config of the hostile-input family
from sortfirst.core import limits
from sortfirst.core.errors import InputError
from sortfirst.machine_models.spec import load_machine

TINY = "synthetic:dims=6x6x6,seed=0"


def write(folder: Path, name: str, text: str) -> Path:
    p = folder / name
    p.write_text(textwrap.dedent(text))
    return p


def refused(cli, *argv, match):
    code, out, err = cli(*argv)
    assert_refused(code, err, match)
    return err.strip()


def graph_machine(folder: Path, name: str, nodes: int, links: str, switches: str = "[s]") -> Path:
    return write(folder, name, f"extends: {load_machine('ideal').source}\nnodes: {nodes}\n"
                               f"network:\n  topology: graph\n  switches: {switches}\n  links: {links}\n")


# ---- one budget, priced before allocating: the machine's network and the P^2 work -----------
def test_networks_and_pair_work_are_priced_before_they_are_built(tmp_path):
    """In one capped child: a link with count 1e8 (a 166-byte file), a dragonfly of 4096 routers
    per group, `machine --routes` on 4096 nodes, an all-to-all on 4096 and a frame on 16384."""
    ideal = load_machine("ideal").source
    count = graph_machine(tmp_path, "count.yaml", 2, "[{a: n0, b: s, count: 100000000}, [n1, s]]")
    assert count.stat().st_size < 400
    fly = write(tmp_path, "fly.yaml", f"extends: {ideal}\nnodes: 65536\nnetwork:\n  topology: dragonfly\n"
                                      "  dragonfly: {routers_per_group: 4096, nodes_per_router: 1, "
                                      "global_links_per_router: 1}\n")
    big = write(tmp_path, "big.yaml", f"extends: {ideal}\nnodes: 16384\n")
    wide = write(tmp_path, "wide.yaml", f"extends: {ideal}\nnodes: 4096\n")
    cases = [["machine", str(count)], ["machine", str(fly)], ["machine", str(wide), "--routes"],
             ["netbench", "--machine", str(wide), "-P", "4096", "--pattern", "alltoall", "--bytes", "8"],
             ["simulate", TINY, "--algorithm", "OHD", "-P", "16384", "--machine", str(big),
              "--width", "16", "--height", "16"]]
    got = run_many_capped(cases, budget="2.5G")
    for (code, err), match in zip(got, ["100,000,001 cables would need about", "dragonfly of 65536 nodes",
                                        "--routes of 4096 nodes", "-P 4096 --pattern alltoall",
                                        "-P 16384: the simulated frame"]):
        assert_refused(code, err, match)
        assert "above the limit of 2.5 GB" in err


def test_a_trace_is_priced_with_the_messages_it_holds(tmp_path):
    """--trace-out keeps every message's events until the file is written (~5 kB a message, not
    priced before): an all-to-all of 1024 and a frame of 600 fit a 2.5 GB budget untraced, not traced."""
    assert limits.pairs_bytes(1024, limits.BYTES_PER_MESSAGE + limits.BYTES_PER_ROUTE) < 2.5e9
    assert limits.frame_bytes(600) < 2.5e9
    trace = str(tmp_path / "t.json")
    got = run_many_capped([["netbench", "--machine", "ideal", "-P", "1024", "--pattern", "alltoall", "--bytes", "8",
                            "--trace-out", trace],
                           ["simulate", TINY, "--algorithm", "OHD", "-P", "600", "--machine", "ideal", "--width", "16",
                            "--height", "16", "--trace-out", trace]], budget="2.5G")
    assert_refused(*got[0], "-P 1024 --pattern alltoall (1,047,552 messages, traced) would need about")
    assert_refused(*got[1], "-P 600: the simulated frame (359,400 processor pairs, traced) would need about")
    assert not Path(trace).exists()


def test_the_estimators_match_what_the_wiring_builds():
    """cable_count is the closed form of topology.py's rules: equal on every bundled machine and a
    few generated topologies (small, built for real)."""
    from sortfirst.machine_models.spec import cable_count, known_machines
    from sortfirst.machine_models.topology import Topology
    machines = [load_machine(n) for n in known_machines() if n != "host"]
    machines += [load_machine("ideal", {"network": {"topology": t, **extra}, "nodes": n}) for t, n, extra in [
        ("torus", 12, {"dims": [4, 3]}), ("mesh", 8, {"dims": [2, 2, 2]}), ("hypercube", 16, {}),
        ("dragonfly", 24, {"dragonfly": {"routers_per_group": 3, "nodes_per_router": 2,
                                         "global_links_per_router": 1}}),
        ("fat-tree", 16, {"board_ports": 4, "nodes_per_board": 2})]]
    for m in machines:
        assert cable_count(m.nodes, m.network) == Topology(m).graph.number_of_edges(), m.name


def test_two_islands_of_ten_thousand_are_reported_not_paired(tmp_path):
    """20,000 processors on two unconnected switches: the islands are named at once (building
    every unconnected pair took 10^8 tuples), in a capped child whose resident memory grows by
    the YAML and the link list only."""
    n = 20_000
    links = "[" + ", ".join(f"[n{i}, {'a' if i < n // 2 else 'b'}]" for i in range(n)) + "]"
    m = graph_machine(tmp_path, "islands.yaml", n, links, "[a, b]")
    ((code, err, grown),) = run_measured([(["machine", str(m)], "4G")], warm=[["machine", "ideal"]])
    assert_refused(code, err, "between the 2 islands the processors form")
    assert "{n0, n1, n2, ...} (10000 processors); {n10000, n10001, n10002, ...} (10000 processors)" in err
    assert grown < 400e6, grown  # no pair table


def test_processors_that_share_no_switch_are_found_by_groups():
    from sortfirst.machine_models.linkgraph import _unreached_pairs
    # n0 on component 0; n1 on 0 and 1; n2 on 1: n0 and n2 share none (the only missing pair)
    assert _unreached_pairs(3, [{0}, {0, 1}, {1}], set(), 3) == [(0, 2)]
    assert _unreached_pairs(3, [{0}, {0, 1}, {1}], {("n0", "n2")}, 3) == []


# ---- measure -P: the host's cores and the budget ------------------------------------------
def test_measure_ranks_are_bounded_by_the_cores_and_oversubscribe(cli, monkeypatch):
    from sortfirst.experiments.mpi import launch
    monkeypatch.setattr(launch, "host_cores", lambda: 2)
    refused(cli, "measure", TINY, "--algorithm", "OHD", "-P", "20000", "--machine", "parsytec-cc",
            match="-P 20000: this host has 2 cores, so at most 2 ranks (--oversubscribe allows up to 4 per core: 8)")
    refused(cli, "measure", TINY, "--algorithm", "OHD", "-P", "9", "--oversubscribe", "--machine", "parsytec-cc",
            match="-P 9: this host has 2 cores, so at most 8 ranks")
    launch.check_ranks(8, oversubscribe=True)
    launch.check_ranks(500, mpiexec="srun -n {P}")  # a cluster's launcher places the ranks itself
    monkeypatch.setenv("SORTFIRST_MEMORY_LIMIT", "1G")
    with pytest.raises(InputError, match="-P 8: 8 MPI ranks would need about 1.6 GB"):
        launch.check_ranks(8, oversubscribe=True)


def test_a_launch_failure_names_P_and_at_most_a_few_ranks(tmp_path):
    from sortfirst.experiments.mpi.launch import MAX_LISTED_RANKS, _diagnose
    for k in range(100):
        (tmp_path / f"rank{k}").write_text(f"{1000 + k} {'T_S' if k % 2 else 'T_WL'}")
    text = _diagnose(tmp_path, 100)
    assert text.count("rank") <= MAX_LISTED_RANKS + 1 and len(text) < 200, text
    log = " ".join(f"PID {1000 + k}" for k in range(50))
    text = _diagnose(tmp_path, 100, log)
    assert text.count("failed in phase") == MAX_LISTED_RANKS and text.endswith("and 46 more"), text


@pytest.mark.parametrize("argv, match", [
    (["calibrate", "--regions", "1000000000"], "--regions 1000000000: at most 10,000"),
    (["calibrate", "--repeat", "1000000000"], "--repeat 1000000000: at most 1,000"),
    (["calibrate", "--unit-repeats", "1000000000"], "--unit-repeats 1000000000: at most 1,000"),
    (["measure", TINY, "--algorithm", "OHD", "-P", "1", "--repeat", "1000000000"],
     "--repeat 1000000000: must be in 1..1,000"),
    (["calibrate", "--seed", "-1"], "--seed -1: must be an integer in 0..2147483647"),
    (["decompose", TINY, "--algorithm", "RD", "-P", "2", "--width", "16", "--height", "16",
      "--restarts", "1000000000"], "--restarts 1000000000: must be in 0..1000"),
    # a timeout of inf or 1e300 overflowed the launcher's wait after the ranks had started
    (["measure", TINY, "--algorithm", "OHD", "-P", "1", "--timeout", "inf"], "--timeout inf: must be in (0, 604800]"),
    (["measure", TINY, "--algorithm", "OHD", "-P", "1", "--timeout", "1e300"], "--timeout 1e+300: must be in"),
    (["fetch-data", "--dest", "DEST", "--timeout", "inf"], "--timeout inf: must be in (0, 3600] seconds per request"),
])
def test_work_counts_are_bounded_before_the_first_timing(tmp_path, cli, monkeypatch, argv, match):
    """1e9 calibration regions ran at 18 a second (an ETA of 14,000 hours), 1e9 RD restarts hung:
    each count is refused before any timing or decomposition starts."""
    from sortfirst.algorithms.decompose import rectilinear
    from sortfirst.experiments import calibration

    def no_work(*a, **k):
        raise AssertionError("work started before the counts were checked")
    monkeypatch.setattr(calibration, "host_unit_costs", no_work)
    monkeypatch.setattr(rectilinear, "rectilinear", no_work, raising=False)
    from sortfirst.experiments.mpi import launch
    monkeypatch.setattr(launch, "run", no_work)
    refused(cli, *[a.replace("DEST", str(tmp_path / "d")) for a in argv], match=match)
    assert not (tmp_path / "d").exists()


@pytest.mark.parametrize("extra", [[], ["--dry-run"]])
def test_local_workers_are_priced_before_they_start(tmp_path, cli, monkeypatch, extra):
    """64 worker processes are 64 interpreters with their own scenes (~13 GB): priced as `measure`
    prices its ranks, before any is spawned, and the dry run says so too."""
    import concurrent.futures

    def no_pool(*a, **k):
        raise AssertionError("workers started before they were priced")
    monkeypatch.setattr(concurrent.futures, "ProcessPoolExecutor", no_pool)
    cfg = write(tmp_path, "c.yaml", BASE)
    refused(cli, "run", str(cfg), "--backend", "processes", "--workers", "64", "--out", str(tmp_path / "o"), *extra,
            match="--workers 64: 64 local worker processes would need about 12.8 GB of memory")
    monkeypatch.setenv("SORTFIRST_MEMORY_LIMIT", "300M")
    refused(cli, "run", str(cfg), "--backend", "processes", "--workers", "2", "--out", str(tmp_path / "o"), *extra,
            match="--workers 2: 2 local worker processes would need about 400.0 MB")
    assert not (tmp_path / "o").exists()


# ---- count before expanding -----------------------------------------------------------------
def test_override_lists_and_value_bombs_are_counted_before_expansion(tmp_path):
    """In one capped child: 10^7 machine variants from four override lists, a 9^8 alias bomb
    given as a KEY=VALUE, and 10^7 runs with and without --force."""
    lists = {k: list(range(1, 57)) for k in ("bbox_create", "array_inc", "psum_add", "probe")}
    cfg = write(tmp_path, "variants.yaml", BASE.replace("outputs:", "machine: {name: parsytec-cc, overrides: "
                                                         + json.dumps(lists) + "}\noutputs:"))
    bomb = ("description=[&a [x,x,x,x,x,x,x,x,x], &b [*a,*a,*a,*a,*a,*a,*a,*a,*a], "
            "&c [*b,*b,*b,*b,*b,*b,*b,*b,*b], &d [*c,*c,*c,*c,*c,*c,*c,*c,*c], &e [*d,*d,*d,*d,*d,*d,*d,*d,*d], "
            "&f [*e,*e,*e,*e,*e,*e,*e,*e,*e], &g [*f,*f,*f,*f,*f,*f,*f,*f,*f], [*g,*g,*g,*g,*g,*g,*g,*g,*g]]")
    sweep = write(tmp_path, "sweep.yaml", BASE.replace("P: [2]", f"P: {list(range(1, 1025))}").replace(
        "mesh: [8]", f"mesh: {list(range(1, 33))}").replace("algorithms: [OHD]", "algorithms: [OHD, HJD, RD]")
        .replace("views: [0]", "views: [0, 1, 2, 3, 4, 5]").replace(
        'datasets: ["synthetic:dims=6x6x6,seed=3"]', "datasets: [" + ", ".join(
            f'"synthetic:dims=6x6x6,seed={s}"' for s in range(17)) + "]")
        .replace("outputs: {report: false}", "outputs: {report: false, plots: [li_vs_P]}"))
    base = write(tmp_path, "base.yaml", BASE)
    out = str(tmp_path / "o")
    got = run_many_capped([["run", str(cfg), "--out", out], ["run", str(base), bomb, "--out", out],
                           ["run", str(sweep), "--out", out], ["run", str(sweep), "--out", out, "--force"]],
                          budget="1G")
    assert_refused(*got[0], "machine variants, more than 20,000")
    assert_refused(*got[1], "expands to more than 1,000,000 nodes")
    assert_refused(*got[2], "give --force")
    assert_refused(*got[3], "would need about")
    assert not Path(out).exists()


def test_every_yaml_input_has_a_size_limit_and_fifos_do_not_hang(tmp_path, cli):
    sparse = tmp_path / "tf.yaml"
    with open(sparse, "wb") as f:  # 66 MB of nothing: refused from its size, never read
        f.truncate(66_000_000)
    for argv, what in ((["render", TINY, "--width", "16", "--height", "16", "--transfer", str(sparse)],
                        "transfer file"), (["machine", str(sparse)], "machine file"),
                       (["run", str(sparse), "--out", str(tmp_path / "o")], "config")):
        err = refused(cli, *argv, match="of YAML, more than the 16.0 MB")
        assert what in err
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    refused(cli, "machine", str(fifo), match="not a regular file")
    refused(cli, "run", str(fifo), "--out", str(tmp_path / "o"), match="is not a file")
    refused(cli, "render", TINY, "--width", "16", "--height", "16", "--transfer", str(fifo), match="not a regular file")
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("views, match", [
    ("{path: orbit, frames: 1000000000}", "views.frames: must be an integer in 2..3600"),
    ("{path: orbit, frames: 4, zoom: 1.0e+300}", "views.zoom: must be in 0.0001..10000"),
    ("{path: zoom, frames: 4, from: 1.0e-300}", "views.from: must be in 0.0001..10000"),
    # interpolated from 1e300 to 1e-300, its last frame's zoom rounded to 0: it failed after a row
    ("{path: keys, frames: 3, keys: [[0, 0, 1.0e+300], [90, 0, 1.0e-300]]}", "views.keys[0]: elevation must"),
    # 10,000 keys (39 times the bound of 256, 70 kB of YAML) prove what 100,000 did: refused when read,
    # never echoed; the YAML parse is linear in the keys (100,000 took 18 s a run)
    ("{path: keys, frames: 4, keys: [" + ", ".join(["[0, 0]"] * 10_000) + "]}",
     "views.keys: 10,000 key views, more than 256"),
])
def test_camera_paths_are_bounded_before_the_first_frame(tmp_path, cli, views, match):
    """A camera path's frames, zooms and key views are bounded when the config is read: nothing
    is written, the message is one short line."""
    cfg = write(tmp_path, "c.yaml", BASE.replace("views: [0]", f"views: {views}"))
    err = refused(cli, "run", str(cfg), "--out", str(tmp_path / "o"), match=match)
    assert len(err) < 400 and not (tmp_path / "o").exists()
    refused(cli, "run", str(cfg), "--out", str(tmp_path / "o"), "--dry-run", match=match)


def test_a_path_at_its_bounds_is_counted_before_it_is_expanded(tmp_path):
    from sortfirst.algorithms.scene.camera_path import MAX_KEYS
    from sortfirst.experiments.configs.config import parse
    keys = ", ".join(f"[{i}, 0, {1e-4 if i % 2 else 1e4}]" for i in range(MAX_KEYS))
    cfg = write(tmp_path, "c.yaml", BASE.replace("views: [0]", f"views: {{path: keys, frames: 3600, keys: [{keys}]}}")
                .replace("P: [2]", "P: [2, 4, 8]"))
    c = parse(cfg)
    assert c.count_runs() == 3 * 3600
    assert len(c.views[0]) < 20_000  # the label every row of the path carries


# ---- no stale row when an input file changes -------------------------------------------------
def test_editing_a_machines_graph_file_recomputes_its_rows(tmp_path, cli):
    from sortfirst.machine_models.linkgraph import to_graphml
    from sortfirst.machine_models.topology import Topology
    g1, g2 = tmp_path / "g.graphml", tmp_path / "g2.graphml"
    to_graphml(Topology(load_machine("parsytec-cc")), g1)
    to_graphml(Topology(load_machine("parsytec-cc", {"bandwidth_MBps": 2.0})), g2)
    m = write(tmp_path, "m.yaml", f"extends: {load_machine('parsytec-cc').source}\nname: g\n"
                                  f"network: {{topology: graph, graph_file: g.graphml}}\n")
    cfg = write(tmp_path, "c.yaml", BASE.replace("P: [2]", "P: [4]") + f"machine: {m}\n")
    out = str(tmp_path / "o")
    code, first, _ = cli("run", str(cfg), "--out", out)
    assert code == 0 and first["computed"] == 1
    g1.write_bytes(g2.read_bytes())  # same path, same machine file: other cables
    code, again, _ = cli("run", str(cfg), "--out", out, "--resume")
    assert code == 0 and again["computed"] == 1, again
    code, same, _ = cli("run", str(cfg), "--out", out, "--resume")
    assert code == 0 and same["computed"] == 0


def test_triangle_cache_entries_are_verified_and_any_damage_is_a_miss(tmp_path, monkeypatch):
    from sortfirst.algorithms.scene import build, datasets
    monkeypatch.setenv("SORTFIRST_CACHE", str(tmp_path / "cache"))
    truth, truth_int = build.triangles_cached(datasets.load(TINY))
    (entry,) = (tmp_path / "cache").glob("*.npz")
    data = entry.read_bytes()
    entry.write_bytes(data[: len(data) // 2])  # truncated by a full disk or a kill
    tris, interior = build.triangles_cached(datasets.load(TINY))
    assert np.array_equal(tris, truth) and np.array_equal(interior, truth_int)
    import zipfile
    with zipfile.ZipFile(entry) as z:  # rebuilt, sealed by its digest
        digest = z.read("digest")
    with np.load(entry) as z:
        stored = {k: z[k] for k in ("triangles", "interior", "tetrahedra")}
    half = len(truth) // 2  # a valid npz holding half the triangles, under the full entry's digest
    with open(entry, "wb") as f:
        np.savez(f, **{**stored, "triangles": stored["triangles"][:half], "interior": stored["interior"][:half]})
    with zipfile.ZipFile(entry, "a") as z:
        z.writestr("digest", digest)
    tris, _ = build.triangles_cached(datasets.load(TINY))
    assert np.array_equal(tris, truth)
    entry.write_bytes(b"PK\x03\x04 not a zip at all")
    assert np.array_equal(build.triangles_cached(datasets.load(TINY))[0], truth)


# ---- nothing left behind, nothing replaced ---------------------------------------------------
def test_outputs_that_are_devices_or_fifos_are_refused(tmp_path, cli):
    from sortfirst.core.files import atomic_bytes
    fifo = tmp_path / "owner.npy"
    os.mkfifo(fifo)
    refused(cli, "decompose", TINY, "--algorithm", "OHD", "-P", "2", "--width", "16", "--height", "16",
            "--owner-out", str(fifo), match="is a FIFO: refused")
    refused(cli, "machine", "ideal", "--dot", "/dev/null", match="'/dev/null' is a device: refused")
    with pytest.raises(InputError, match="is a device"):
        atomic_bytes("/dev/null", b"x")
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode) and stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_a_fifo_lock_is_refused_and_bench_fidelity_honours_the_lock(tmp_path, cli):
    from sortfirst.experiments.runs.folder_lock import FolderLock
    cfg = write(tmp_path, "c.yaml", BASE)
    out = tmp_path / "o"
    out.mkdir()
    os.mkfifo(out / ".lock")
    refused(cli, "run", str(cfg), "--out", str(out), match=".lock' is not a regular file")
    (out / ".lock").unlink()
    with FolderLock(out):
        refused(cli, "bench-fidelity", str(cfg), "--out", str(out), match="is in use by another")
    assert sorted(p.name for p in out.iterdir()) == [".lock"]


@pytest.mark.parametrize("command", ["run", "bench-fidelity"])
def test_the_lock_is_held_until_the_last_file_is_written(tmp_path, cli, command):
    """The lock file is emptied as the lock is released, so its modification time is the release:
    no file of the folder (table, rows, provenance, plots, report) is written after it."""
    cfg = write(tmp_path, "c.yaml", BASE.replace("P: [2]", "P: [2, 4]").replace(
        "outputs: {report: false}", "outputs: {report: true, plots: [li_vs_P]}"))
    out = tmp_path / "o"
    code, _, err = cli(command, str(cfg), "--out", str(out))
    assert code == 0, err
    released = (out / ".lock").stat().st_mtime_ns
    assert (out / ".lock").read_bytes() == b""
    written = {p.relative_to(out).as_posix(): p.stat().st_mtime_ns for p in out.rglob("*")
               if p.is_file() and p.name != ".lock"}
    assert any(n.endswith(".png") or n.endswith(".svg") for n in written), sorted(written)
    late = {n: t - released for n, t in written.items() if t > released}
    assert not late, late


def test_names_up_to_the_file_system_limit_can_be_written(tmp_path):
    from sortfirst.core.files import atomic_bytes
    for name in ("x" * 255, "é" * 127 + "x"):  # 255 bytes: NAME_MAX
        atomic_bytes(tmp_path / name, b"ok")
        assert (tmp_path / name).read_bytes() == b"ok"
    assert not list(tmp_path.glob(".*.part"))


LONG = "m" * 300  # beyond NAME_MAX (255 bytes)


@pytest.mark.parametrize("argv", [
    ["machine", LONG], ["stats", f"mesh:{LONG}.vtu"], ["stats", f"plot3d:xyz={LONG},q={LONG}"], ["run", LONG],
    ["simulate", TINY, "--algorithm", "OHD", "-P", "2", "--machine", f"{LONG}.yaml"],
    ["run", "quickstart", "--out", f"OUT/{LONG}"],
    ["decompose", TINY, "--algorithm", "OHD", "-P", "2", "--owner-out", f"OUT/{LONG}.npy"],
], ids=["machine", "mesh", "plot3d", "config", "machine-file", "out", "owner-out"])
def test_names_beyond_the_file_system_limit_are_input_errors(tmp_path, cli, argv):
    """Every surface that tests or opens a path a user gave: a name longer than the file system
    allows was an internal error (OSError ENAMETOOLONG, exit 1); now exit 2, one short line."""
    argv = [a.replace("OUT", str(tmp_path)) for a in argv]
    err = refused(cli, *argv, match="a file name longer than the file system allows")
    assert len(err) < 600 and "(" in err
    assert list(tmp_path.iterdir()) == []


def test_an_echoed_name_is_cut_to_a_readable_length(cli):
    """A 100,000-character FB(A) name was printed whole in its error; a word of the line keeps its
    head and tail and says how much was left out."""
    err = refused(cli, "decompose", TINY, "--algorithm", "FB(" + "x" * 100_000 + ")", "-P", "2",
                  match="unknown subdivision algorithm 'xxx")
    assert len(err) < 800 and "characters)" in err and "(one of: HHD" in err


@pytest.mark.skipif(not Path(sys.executable).with_name("mpiexec").exists(), reason="no MPI installed")
def test_measure_killed_with_minus_9_leaves_no_process_or_folder(tmp_path):
    """kill -9 of `sortfirst measure` while its ranks run: the watchdog ends the launcher, the
    proxies and the ranks and removes the temporary folders."""
    tag = f"reliab-{os.getpid()}-{time.time_ns()}"
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    env = dict(os.environ, TMPDIR=str(tmp), SORTFIRST_TEST_TAG=tag, NUMBA_NUM_THREADS="1")
    p = subprocess.Popen([sys.executable, "-m", "sortfirst.experiments.cli", "measure", TINY, "--algorithm",
                          "OHD", "-P", "2", "--oversubscribe", "--machine", "parsytec-cc", "--width", "64",
                          "--height", "64", "--repeat", "1000", "--timeout", "600"], env=env,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def tagged() -> list[int]:
        found = []
        for d in Path("/proc").iterdir():
            try:
                if d.name.isdigit() and int(d.name) != p.pid and \
                        f"SORTFIRST_TEST_TAG={tag}".encode() in (d / "environ").read_bytes():
                    found.append(int(d.name))
            except OSError:
                pass
        return found

    deadline = time.time() + 240
    while time.time() < deadline and not any(
            "sortfirst.experiments.mpi.frame" in (Path(f"/proc/{q}/cmdline").read_bytes().decode(errors="replace")
                                                  if Path(f"/proc/{q}/cmdline").exists() else "")
            for q in tagged()):
        assert p.poll() is None, "measure ended before its ranks started"
        time.sleep(0.5)
    time.sleep(2)
    p.kill()
    p.wait()
    deadline = time.time() + 30
    while time.time() < deadline and (tagged() or list(tmp.iterdir())):
        time.sleep(0.5)
    assert tagged() == [] and list(tmp.iterdir()) == []


# ---- non-finite never reaches a result -------------------------------------------------------
@pytest.mark.parametrize("override, match", [
    ({"bbox_create": 1e300}, "costs.bbox_create = 1e+300: outside the physical range"),
    ({"cpu_scale": 1e300}, "cpu_scale = 1e+300: outside"),
    ({"switch_delay_s": 1e300}, "switch_delay_s = 1e+300: outside the physical range"),
    ({"network": {"topology": "graph", "switches": {"s": {"delay_s": 1e300}},
                  "links": [["n0", "s"], ["n1", "s"]]}, "nodes": 2}, "switches.s.delay_s = 1e+300: outside"),
    ({"network": {"topology": "graph", "switches": ["s"], "links": [{"a": "n0", "b": "s", "latency_s": 1e300},
                                                                     ["n1", "s"]]}, "nodes": 2}, "latency_s = 1e+300"),
    ({"network": {"topology": "graph", "switches": ["s"], "links": [{"a": "n0", "b": "s", "bandwidth_MBps": 1e300},
                                                                     ["n1", "s"]]}, "nodes": 2}, "bandwidth_MBps = 1e+300"),
])
def test_fields_that_would_overflow_a_time_are_refused(override, match):
    with pytest.raises(InputError, match=match.replace("+", r"\+").replace(".", r"\.")):
        load_machine("parsytec-cc", override)


def _host_model(**fields):
    """The ideal machine with a host model's `kernels:` / `collective_curves:` fields."""
    from sortfirst.machine_models.spec import validate
    d = load_machine("ideal").to_dict()
    d.pop("source")
    d["network"] = {k: v for k, v in d["network"].items() if v is not None}
    return validate({**d, "nodes": 4, **fields}, "test")


@pytest.mark.parametrize("fields, match", [
    ({"kernels": {"classify:mesh": {"call": 1e300}}}, "kernels.classify:mesh.call = 1e+300: outside the physical"),
    ({"kernels": {"fill:rows": {"table_lookup": float("nan")}}}, "kernels.fill:rows.table_lookup = nan: must be finite"),
    ({"collective_curves": {"allreduce": {2: [[8, 1e300]]}}}, "collective_curves.allreduce.2: ranks in 2..65536"),
    ({"collective_curves": {"allreduce": {2: [[8, float("inf")]]}}}, "collective_curves.allreduce.2: ranks in"),
    ({"collective_curves": {"allreduce": {2: [[0, 0.0], [1e-300, 1.0]]}}}, "of whole bytes"),  # slope 1e300
    ({"collective_curves": {"alltoallv": {2: [[1e300, 1.0]]}}}, "of whole bytes in 0..1e+12"),
    ({"collective_curves": {"alltoallv": {10**23: [[8, 1.0]]}}}, "alltoallv.100000000000000000000000: ranks in"),
    ({"collective_curves": {"alltoallv": {"x" * 10**5: [[8, 1.0]]}}}, "collective_curves.alltoallv.xxx"),
    ({"collective_curves": {"allreduce": {2: [[b, 1e-5] for b in range(10**5)]}}}, "100,000 points, more than 1,000"),
    ({"collective_curves": {"allreduce": {p: [[8, 1e-5]] for p in range(2, 3000)}}}, "2,998 rank counts, more than"),
])
def test_host_model_prices_that_would_overflow_a_time_are_refused(fields, match):
    """A kernel price is a price per operation or call like `costs:`; a curve's sizes are whole
    bytes and its times bounded, so interpolating or extrapolating it stays finite."""
    with pytest.raises(InputError, match=re.escape(match)) as e:
        _host_model(**fields)
    assert len(str(e.value)) < 400


def test_a_host_model_with_bounded_curves_gives_finite_json(tmp_path, cli):
    """Before the bounds, a curve of 1e300 s reached `simulate --json` as inf: a traceback."""
    ideal = load_machine("ideal").source
    bad = write(tmp_path, "bad.yaml", f"extends: {ideal}\nnodes: 4\n"
                                      "collective_curves: {allreduce: {2: [[8, 1.0e+300], [16, 1.0e+300]]}}\n")
    argv = ["simulate", TINY, "--algorithm", "OHD", "-P", "2", "--width", "16", "--height", "16"]
    refused(cli, *argv, "--machine", str(bad), match="collective_curves.allreduce.2: ranks in 2..65536")
    good = write(tmp_path, "good.yaml", f"extends: {ideal}\nnodes: 4\n"
                                        "collective_curves: {allreduce: {2: [[0, 1.0e-5], [1, 1000.0]]}}\n"
                                        "kernels: {'fill:rows': {call: 1.0}}\n")
    code, res, err = cli(*argv, "--machine", str(good))  # the steepest slope the bounds allow
    assert code == 0, err
    assert all(math.isfinite(v) for v in res["phases"].values()) and math.isfinite(res["total"])


def test_a_non_finite_result_is_one_line_never_a_traceback(cli, monkeypatch):
    """The last guard: a value that is not finite in a command's result is an internal error of
    one line (exit 1), not a ValueError traceback from the JSON encoder."""
    from sortfirst.experiments import cli as climod
    real = climod._build_parser

    def parser():
        p = real()
        for action in p._subparsers._group_actions:
            action.choices["stats"].set_defaults(_run=lambda args: {"value": float("inf")})
        return p
    monkeypatch.setattr(climod, "_build_parser", parser)
    code, out, err = cli("stats", TINY)
    assert code == 1 and out == "" and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert "not finite" in err


def test_message_sizes_that_overflow_the_byte_counts_are_refused(cli):
    refused(cli, "netbench", "-P", "2", "--pattern", "pingpong", "--bytes", str(10**20),
            match="--bytes 100000000000000000000: must be in 1..1e+12")


def test_seed_is_bounded_at_validation(tmp_path, cli):
    from sortfirst.experiments.configs.config import parse
    with pytest.raises(InputError, match="seed: must be <= 2147483647"):
        parse(write(tmp_path, "c.yaml", BASE + "seed: 12345678901234567890123\n"))
    refused(cli, "decompose", TINY, "--algorithm", "GPD", "-P", "2", "--width", "16", "--height", "16",
            "--seed", str(2**31), match="--seed 2147483648: must be an integer in 0..2147483647")


def test_extends_chains_are_bounded(tmp_path, cli):
    prev = load_machine("ideal").source
    for i in range(1500):
        p = tmp_path / f"m{i}.yaml"
        p.write_text(f"extends: {prev}\n")
        prev = str(p)
    refused(cli, "machine", prev, match="'extends' chain deeper than 32 files")


# ---- errors that name the input ---------------------------------------------------------------
def test_an_unknown_dataset_in_a_measured_table_names_its_row_briefly(tmp_path, cli):
    t = tmp_path / "m.csv"
    t.write_text("dataset,view,algorithm,P,T_S\n" + f'"{TINY}",0,OHD,2,0.1\n' + "x" * 5000 + ",0,OHD,2,0.1\n")
    err = refused(cli, "calibrate", "--measured", str(t), match="row 3: column dataset: unknown dataset 'xxx")
    assert len(err) < 300, err


def test_a_measured_table_is_sized_before_it_is_read(tmp_path, cli):
    """A sparse 5 GB table was read by pandas until a MemoryError (2.6 GB resident, 40 s); a FIFO
    was "not found"; a bad view failed without its row."""
    sparse = tmp_path / "sparse.csv"
    with open(sparse, "wb") as f:
        f.write(b"dataset,view,algorithm,P,T_S\n")
        f.truncate(5_000_000_000)
    small = tmp_path / "m.csv"
    small.write_text("dataset,view,algorithm,P,T_S\n" + f'"{TINY}",0,OHD,2,0.1\n' * 2000)
    fifo = tmp_path / "fifo.csv"
    os.mkfifo(fifo)
    got = run_many_capped([["calibrate", "--measured", str(sparse)], ["calibrate", "--measured", str(small)]],
                          budget="500K")
    assert_refused(*got[0], "5.0 GB, more than the 64.0 MB a measured table may have")
    from sortfirst.experiments.calibration.measured import TABLE_BYTES_PER_BYTE
    need = limits.human(small.stat().st_size * TABLE_BYTES_PER_BYTE)
    assert_refused(*got[1], f"m.csv' would need about {need} of memory, above the limit of 500.0 kB")
    refused(cli, "calibrate", "--measured", str(fifo), match="fifo.csv': not a regular file")
    bad = tmp_path / "v.csv"
    bad.write_text("dataset,view,algorithm,P,T_S\n" + f'"{TINY}",0,OHD,2,0.1\n' + f'"{TINY}",zz,OHD,2,0.1\n')
    refused(cli, "calibrate", "--measured", str(bad), match="row 3: column view: unknown view 'zz'")


def test_calibrate_measured_holds_one_group_at_a_time(tmp_path, cli, monkeypatch):
    import weakref

    from sortfirst.experiments.runs import pipeline
    alive, most = weakref.WeakSet(), [0]
    real = pipeline.Group.__init__

    def counted(self, *a, **k):
        real(self, *a, **k)
        alive.add(self)
        most[0] = max(most[0], len(alive))
    monkeypatch.setattr(pipeline.Group, "__init__", counted)
    t = tmp_path / "m.csv"
    rows = [f'"synthetic:dims=6x6x6,seed={s}",0,OHD,2,{0.1 + s / 100}' for s in range(4)]
    t.write_text("dataset,view,algorithm,P,T_S\n" + "\n".join(rows + rows[:1]) + "\n")
    code, res, err = cli("calibrate", "--measured", str(t), "--machine", "parsytec-cc")
    assert code == 0, err
    assert most[0] == 1 and res["runs"] == 5
    assert [c["row"] for c in res["cells_detail"]] == [2, 3, 4, 5, 6]  # the table's order


def test_the_default_budget_is_the_smaller_of_4_GB_and_80_percent_of_ram(monkeypatch):
    monkeypatch.delenv("SORTFIRST_MEMORY_LIMIT", raising=False)
    ram = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    assert limits.budget() == int(min(4e9, 0.8 * ram))
    monkeypatch.setattr(os, "sysconf", lambda name: 1_000_000 if name == "SC_PHYS_PAGES" else 1000)
    assert limits.budget() == int(0.8e9)


# ---- the property: every entry point refuses what exceeds the budget before allocating --------
def _log_size(x: float, lo: float, hi: float) -> int:
    """A size log-uniform in lo..hi for x in 0..1."""
    return int(round(lo * (hi / lo) ** x))


def _plot3d_pair(folder: Path, n: int) -> str:
    """A sparse PLOT3D pair whose header declares an n^3 grid (no data on disk)."""
    dims = np.array([n, n, n], dtype=">i4").tobytes()
    for name, size in (("g.bin", 12 + 12 * n ** 3), ("q.bin", 12 + 16 + 20 * n ** 3)):
        with open(folder / name, "wb") as f:
            f.write(dims)
            f.truncate(size)
    return f"plot3d:xyz={folder / 'g.bin'},q={folder / 'q.bin'}"


def _sparse_table(folder: Path, size: int) -> str:
    p = folder / "t.csv"
    with open(p, "wb") as f:
        f.write(b"dataset,view,algorithm,P,T_S\n")
        f.truncate(size)
    return str(p)


def _counted_link(folder: Path, cables: int) -> str:
    return str(graph_machine(folder, "count.yaml", 2, f"[{{a: n0, b: s, count: {cables}}}, [n1, s]]"))


def _sparse_mesh(folder: Path, size: int) -> str:
    p = folder / "m.vtu"
    with open(p, "wb") as f:
        f.write(b'<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="0.1">\n<UnstructuredGrid>\n'
                b'<Piece NumberOfPoints="4" NumberOfCells="1">\n')
        f.truncate(size)
    return f"mesh:{p}"


def _quick(folder: Path, side: int, *extra: str) -> list[str]:
    return [f"screen.width={side}", f"screen.height={side}", "--out", str(folder / "never-made"), *extra]


# Every entry point that takes a size, with the range of sizes drawn (each request's estimate is
# 0.2 to 30 GB, 10 to 30,000 times the largest budget drawn): the commands without one (datasets,
# configs, fetch-data, whose downloads stop at the expected size) are not in it.
SIZED = {
    "stats grid": lambda d, x: ["stats", f"synthetic:dims={(n := _log_size(x, 60, 270))}x{n}x{n},seed=0"],
    "stats mesh file": lambda d, x: ["stats", _sparse_mesh(d, _log_size(x, 2e7, 3e9))],
    "stats plot3d header": lambda d, x: ["stats", _plot3d_pair(d, _log_size(x, 60, 400))],
    "scene": lambda d, x: ["scene", TINY, "--width", str(s := _log_size(x, 1500, 16384)), "--height", str(s)],
    "render": lambda d, x: ["render", TINY, "--width", str(s := _log_size(x, 1500, 16384)), "--height", str(s)],
    "decompose -P": lambda d, x: ["decompose", TINY, "--algorithm", "OHD", "-P", str(_log_size(x, 5000, 60000)),
                                  "--width", "16", "--height", "16"],
    "simulate -P": lambda d, x: ["simulate", TINY, "--algorithm", "OHD", "-P", str(_log_size(x, 300, 1024)),
                                 "--machine", "ideal", "--width", "16", "--height", "16"],
    "netbench -P": lambda d, x: ["netbench", "--machine", "ideal", "-P", str(_log_size(x, 300, 1024)),
                                 "--pattern", "alltoall", "--bytes", "8"],
    "machine --routes": lambda d, x: ["machine", "ideal", "--routes", "-P", str(_log_size(x, 400, 1024))],
    "machine cables": lambda d, x: ["machine", _counted_link(d, _log_size(x, 10 ** 5, 10 ** 7))],
    "run": lambda d, x: ["run", "quickstart", *_quick(d, _log_size(x, 1500, 16384))],
    "run --dry-run": lambda d, x: ["run", "quickstart", *_quick(d, _log_size(x, 1500, 16384), "--dry-run")],
    "bench-fidelity": lambda d, x: ["bench-fidelity", "quickstart", *_quick(d, _log_size(x, 1500, 16384))],
    "measure": lambda d, x: ["measure", TINY, "--algorithm", "OHD", "-P", "1", "--machine", "parsytec-cc",
                             "--width", str(s := _log_size(x, 1500, 16384)), "--height", str(s)],
    "calibrate --measured": lambda d, x: ["calibrate", "--measured", _sparse_table(d, _log_size(x, 2e6, 6e7))],
}
# The warm child: each entry point once on a small accepted input (imports, compiled kernels and
# caches in place), so that what a case adds beyond it is its own allocation.
WARM = [["stats", TINY], ["scene", TINY, "--width", "16", "--height", "16"],
        ["render", TINY, "--width", "16", "--height", "16"],
        ["decompose", TINY, "--algorithm", "OHD", "-P", "2", "--width", "16", "--height", "16"],
        ["simulate", TINY, "--algorithm", "OHD", "-P", "2", "--machine", "ideal", "--width", "16", "--height", "16"],
        ["netbench", "--machine", "ideal", "-P", "4", "--pattern", "alltoall", "--bytes", "8"],
        ["machine", "ideal", "--routes", "-P", "4"]]
CHILD_OVERHEAD = 64e6  # bytes of resident memory a refusal may add: argument parsing, a machine, a YAML config


@settings(max_examples=5, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                 HealthCheck.too_slow])
@given(draw=st.fixed_dictionaries({k: st.tuples(st.floats(0, 1), st.integers(1, 20)) for k in sorted(SIZED)}))
def test_every_entry_point_refuses_above_the_budget_in_a_capped_child(tmp_path_factory, draw):
    """With SORTFIRST_MEMORY_LIMIT a few MB, every sized request (0.2-30 GB estimated) is refused
    with exit 2 and its estimate, and the child's peak resident memory (ru_maxrss) grows by no
    more than a fixed overhead over the warm child; the address-space cap turns an allocation of
    the request into a MemoryError instead of harming the machine."""
    folder = tmp_path_factory.mktemp("sized")
    names = sorted(SIZED)
    cases = []
    for k in names:
        sub = folder / k.replace(" ", "_").replace("-", "")
        sub.mkdir()
        cases.append((SIZED[k](sub, draw[k][0]), f"{draw[k][1]}M"))
    got = run_measured(cases, warm=WARM)
    for k, (argv, budget), (code, err, grown) in zip(names, cases, got):
        assert_refused(code, err, "would need about")
        assert f"above the limit of {limits.human(int(budget[:-1]) * 1e6)}" in err, (k, err)
        assert grown < CHILD_OVERHEAD, (k, argv, grown)
    assert not any(p.name == "never-made" for p in folder.rglob("*"))

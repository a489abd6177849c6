"""The sort-first frame run for real on 2 MPI ranks, checked against independent computations in
this process: the sequential image, the simulator's per-rank counts of the same decomposition,
the host machine file, the `measure` command's JSON, and the failure cases."""
from __future__ import annotations

import json
import os
import time
import uuid
from pathlib import Path

import numpy as np
import pytest

from sortfirst.algorithms.catalog import TABLE1 as ALGORITHMS

pytest.importorskip("mpi4py", reason="the mpi extra is installed by make test")

DATASET = "synthetic:dims=8x8x8,seed=3"
W = H = 40
MESH = 16


@pytest.fixture(scope="module")
def host_file(tmp_path_factory):
    """A host machine made by `sortfirst calibrate --host` on a tiny scene."""
    from sortfirst.experiments.cli import main
    path = tmp_path_factory.mktemp("host") / "host.yaml"
    code = main(["calibrate", "--host", "--host-dataset", "synthetic:dims=24x24x24,seed=1", "--host-views", "1", "2",
                 "--host-width", "256", "--host-height", "256", "--regions", "16", "--repeat", "1",
                 "--out", str(path), "--json"])
    assert code == 0
    return path


@pytest.fixture(scope="module")
def frames(host_file, tmp_path_factory):
    """All twelve algorithms on 2 ranks in one MPI run (weighted model: the arrays with most terms)."""
    from sortfirst.experiments.mpi.measure import Request, measure_all
    img = tmp_path_factory.mktemp("img") / "frame"
    req = Request(DATASET, "1", P=2, mesh=MESH, workload="weighted", repeat=1, width=W, height=H,
                  machine=str(host_file), timeout=300)
    return {r["algorithm"]: r for r in measure_all(req, list(ALGORITHMS), image_out=str(img))}, img, host_file


def _truth(algorithm: str, host_file):
    from sortfirst.algorithms.scene.build import build_scene
    from sortfirst.algorithms.decompose.registry import decompose, get
    from sortfirst.algorithms.render.counts import region_work
    from sortfirst.algorithms.workload.context import WorkloadContext
    from sortfirst.experiments.runs.pipeline import workload_model
    from sortfirst.machine_models.spec import load_machine
    sc = build_scene(DATASET, "1", W, H)
    m = load_machine(str(host_file))
    ctx = WorkloadContext(sc.bboxes, W, H, workload_model("weighted", m), source=sc.source, total=sc.triangles_total)
    d = decompose(algorithm, ctx, 2, MESH if get(algorithm).uses_mesh else None)
    return sc, ctx, d, region_work(sc, d.owner, d.indptr, d.indices, 2).true


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_mpi_image_equals_sequential(frames, algorithm):
    from sortfirst.algorithms.render.renderer import render
    from sortfirst.algorithms.render.transfer_function import default_path, load
    from sortfirst.algorithms.scene.build import build_scene
    rows, img, _ = frames
    sc = build_scene(DATASET, "1", W, H)
    seq = render(sc, load(default_path(sc.dataset)), threads=1).image
    got = np.load(f"{img}.{algorithm}.npy")
    assert seq[..., 3].max() > 0  # something was rendered
    assert np.array_equal(got, seq)
    assert rows[algorithm]["image_equal"]


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_mpi_counts_equal_simulator(frames, algorithm):
    """Boxes created, primitives sent and received, N_T/N_S/N_P of every rank = what the simulator
    is given for the same decomposition (computed here, independently of the MPI run)."""
    from sortfirst.algorithms.classify.inverse import migration
    from sortfirst.core.workcounts import Exchange
    from sortfirst.experiments.runs.pipeline import block_counts
    rows, _, host_file = frames
    r = rows[algorithm]
    sc, ctx, d, counts = _truth(algorithm, host_file)
    assert r["decomposition_equal"]
    ranks = r["ranks"]
    assert [c["bbox_created"] for c in ranks] == block_counts(sc.triangles_total, 2).tolist()
    home = ctx.home_for(2)
    assert [c["boxes"] for c in ranks] == np.bincount(home, minlength=2).tolist()
    # the boxes each rank keeps after culling its share: what the frame program prices T_BB's boxes on
    assert [c["boxes"] for c in ranks] == d.held.tolist()
    # the primitives migrate once, in T_R (ORB-1D's level exchanges before it carry box copies, T_S)
    ex = [s for s in d.work.steps if isinstance(s, Exchange) and s.phase == "T_R"]
    mig = migration(home, d.indptr, d.indices, 2)
    assert len(ex) == 1 and np.array_equal(ex[0].items, mig)
    sent = mig
    assert sum(mig[:, 0]) == d.loads[0] and sum(mig[:, 1]) == d.loads[1]
    for k, c in enumerate(ranks):
        assert c["sent"] == sent[k].tolist()
        assert c["received"] == sent[:, k].tolist()
        assert [c["N_T"], c["N_S"], c["N_P"]] == counts[k].tolist()
        assert c.get("arrays_match", algorithm == "ORB-1D")


def test_host_machine_file_is_valid(host_file):
    import yaml

    from sortfirst.core.workcounts import VOCABULARY
    from sortfirst.machine_models.spec import load_machine
    m = load_machine(str(host_file))
    assert m.nodes >= 2 and m.network.topology == "crossbar"
    assert 0 < m.network.latency_s < 0.01 and m.network.bandwidth_MBps > 1
    assert set(m.costs) == set(VOCABULARY) and m.costs["render_triangle"] > 0
    doc = yaml.safe_load(host_file.read_text())
    assert doc["cpu"]["calibrated"][:4].isdigit() and "MPICH" in doc["cpu"]["mpi_library"]
    assert doc["cpu"]["cores"] == os.cpu_count()
    # the kernels a phase runs, priced per kernel, and the collectives the frame runs, measured
    from sortfirst.core.workcounts import KERNELS
    assert m.kernels and set(m.kernels) <= set(KERNELS) and "classify:mesh" in m.kernels
    assert all(p >= 0 for prices in m.kernels.values() for p in prices.values())
    assert set(m.curves) == {"allreduce", "alltoallv"} and set(m.curves["allreduce"]) == {2, 4}


def test_host_collectives_cost_their_measured_curve_at_every_measured_point(host_file):
    """The calibrated host file's Allreduce / Alltoallv curves (netbench, P = 2 and 4): the host
    model's price of a collective at a measured size and P is the measured time there, and a global
    sum and a migration of the simulator cost it."""
    import yaml

    from sortfirst.core.workcounts import WorkLog
    from sortfirst.machine_models.spec import load_machine
    from sortfirst.simulator.frame import FrameProgram, simulate_frame
    m = load_machine(str(host_file))
    doc = yaml.safe_load(host_file.read_text())["collective_curves"]
    assert {int(P) for P in doc["allreduce"]} == {int(P) for P in doc["alltoallv"]} == {2, 4}
    for name, by_P in doc.items():
        for P, points in by_P.items():
            assert len(points) >= 2
            for nbytes, seconds in points:
                assert m.collective_seconds(name, nbytes, int(P)) == pytest.approx(seconds, rel=1e-12), (name, P, nbytes)
    for P in (2, 4):
        for nbytes, seconds in doc["allreduce"][P]:
            if nbytes % 4 == 0:
                w = WorkLog(P)
                w.global_sum("T_GS", nbytes // 4)
                fp = FrameProgram(w, np.zeros(P, np.int64), np.zeros((P, 3)), np.zeros(3))
                mP = load_machine(str(host_file), {"nodes": P}) if P > m.nodes else m  # oversubscribed
                assert simulate_frame(fp, mP).phases["T_GS"] == pytest.approx(seconds, rel=1e-12)


@pytest.mark.parametrize("field,value,needle", [("model", "Another CPU 9000", "calibrated on CPU 'Another CPU 9000'"),
                                                ("kernels_sha256", "0" * 64, "older than the kernels")])
def test_measure_refuses_a_host_file_of_another_cpu_or_older_kernels(cli, host_file, tmp_path, field, value, needle):
    import yaml
    doc = yaml.safe_load(host_file.read_text())
    doc["cpu"][field] = value
    bad = tmp_path / "host.yaml"
    bad.write_text(yaml.safe_dump(doc, sort_keys=False))
    code, out, err = cli("measure", DATASET, "--algorithm", "HHD", "-P", "2", "--width", str(W),
                         "--height", str(H), "--machine", str(bad))
    assert code == 2 and needle in err and "sortfirst calibrate --host" in err, err
    assert len(err.strip().splitlines()) == 1


def test_measure_json_keys_and_table(cli, host_file, tmp_path):
    table = tmp_path / "t.csv"
    code, out, err = cli("measure", DATASET, "--view", "0", "--algorithm", "OHD", "-P", "2",
                         "--width", str(W), "--height", str(H), "--repeat", "2",
                         "--machine", str(host_file), "--out", str(table))
    assert code == 0, err
    for k in ("measured", "predicted", "error", "P", "algorithm", "image_equal"):
        assert k in out
    assert out["P"] == 2 and out["algorithm"] == "OHD" and out["image_equal"] is True
    phases = {"T_BB", "T_WL", "T_GS", "T_S", "T_R", "T_render", "T_gather", "total"}
    assert set(out["measured"]) == set(out["predicted"]) == set(out["error"]) == phases
    assert all(v >= 0 for v in out["measured"].values()) and out["measured"]["T_render"] > 0
    m, p = out["measured"]["T_render"], out["predicted"]["T_render"]
    assert out["error"]["T_render"] == pytest.approx((p - m) / m)
    assert out["measured"]["total"] >= max(v for k, v in out["measured"].items() if k != "total")
    # the ranks' CPU seconds per phase beside the wall seconds, set against the same prediction
    assert set(out["measured_cpu"]) == set(out["error_cpu"]) == phases
    assert all(v >= 0 for v in out["measured_cpu"].values()) and out["measured_cpu"]["T_render"] > 0
    for ph in phases:
        c = out["measured_cpu"][ph]
        want = None if c <= 0 else (out["predicted"][ph] - c) / c
        assert out["error_cpu"][ph] == (None if want is None else pytest.approx(want)), ph
        e = out["measured"][ph]
        assert out["error"][ph] == (None if e <= 0 else pytest.approx((out["predicted"][ph] - e) / e)), ph
    # every timed frame's phases (the slowest rank's), whose medians are the measured values
    for frames, med in ((out["frames"], out["measured"]), (out["frames_cpu"], out["measured_cpu"])):
        assert set(frames) == phases and all(len(v) == 2 for v in frames.values())
        assert {ph: float(np.median(v)) for ph, v in frames.items()} == med
        assert frames["total"] == pytest.approx([sum(frames[ph][i] for ph in phases - {"total"}) for i in range(2)])
    load = out["load_average"]
    assert set(load) == {"start", "end"} and all(len(v) == 3 and min(v) >= 0 for v in load.values())
    lines = table.read_text().splitlines()
    assert lines[0] == "phase,measured_s,predicted_s,error" and len(lines) == 1 + len(phases)


def test_measure_p1_is_render_only(cli, host_file):
    code, out, err = cli("measure", DATASET, "--algorithm", "HHD", "-P", "1", "--width", str(W),
                         "--height", str(H), "--repeat", "1", "--machine", str(host_file))
    assert code == 0, err
    assert out["image_equal"] and out["measured"]["T_BB"] == 0 and out["predicted"]["T_BB"] == 0
    assert out["measured"]["T_render"] > 0


def test_no_mpi_exits_2_with_install_command(cli, monkeypatch, host_file):
    from sortfirst.experiments.mpi import launch
    monkeypatch.setattr(launch, "mpi4py_installed", lambda: False)
    code, out, err = cli("measure", DATASET, "--algorithm", "HHD", "-P", "2", "--machine", str(host_file))
    assert code == 2 and "pip install" in err and "sortfirst[mpi]" in err and len(err.strip().splitlines()) == 1
    monkeypatch.setattr(launch, "mpi4py_installed", lambda: True)
    monkeypatch.setattr(launch, "find_mpiexec", lambda: None)
    code, out, err = cli("calibrate", "--host", "--host-dataset", DATASET)
    assert code == 2 and "pip install" in err


def _processes_with(marker: str) -> list[int]:
    found = []
    for p in Path("/proc").iterdir():
        if p.name.isdigit():
            try:
                if marker.encode() in (p / "environ").read_bytes():
                    found.append(int(p.name))
            except OSError:
                pass
    return found


@pytest.mark.parametrize("mode,phase", [("die", "T_S"), ("hang", "T_R")])
def test_failed_rank_is_named_and_nothing_left(cli, host_file, monkeypatch, mode, phase):
    marker = f"sortfirst-test-{uuid.uuid4().hex}"
    monkeypatch.setenv("SORTFIRST_TEST_MARK", marker)
    monkeypatch.setenv("SORTFIRST_MPI_FAIL", f"1:{phase}:{mode}")
    # the hang waits out the whole timeout: 12 s, several times the few seconds the ranks take to reach T_R
    code, out, err = cli("measure", DATASET, "--algorithm", "OJD-E", "-P", "2", "--width", str(W),
                         "--height", str(H), "--repeat", "1", "--machine", str(host_file),
                         "--timeout", "60" if mode == "die" else "12")
    assert code == 1
    assert f"rank 1 failed in phase {phase}" in err, err
    if mode == "hang":
        assert "timed out" in err  # the watchdog, not the test's patience, ended the stuck rank
    assert _processes_with(marker) == [], "stray MPI processes left behind"


def test_bad_mpiexec_is_bad_input(cli, host_file):
    code, out, err = cli("measure", DATASET, "--algorithm", "HHD", "-P", "2", "--machine", str(host_file),
                         "--mpiexec", "no-such-launcher-xyz")
    assert code == 2 and "no-such-launcher-xyz" in err


def test_netbench_fit_recovers_latency_and_bandwidth():
    """The fit on an exact affine ping-pong t = L + n / B gives L and B back."""
    from sortfirst.experiments.mpi.host import fit_network
    from sortfirst.experiments.mpi.netbench import ALLTOALL_BYTES, PINGPONG_BYTES
    L, B = 3e-6, 5e9
    bench = {"P": 2, "pingpong": [[n, L + n / B] for n in PINGPONG_BYTES],
             "alltoall": [[n, n / B] for n in ALLTOALL_BYTES], "mpi_library": "x"}
    f = fit_network(bench)
    # the start-up is the small messages' median time, which carries their 8 bytes: B within 8 / 4 MB
    assert f["bandwidth_MBps"] == pytest.approx(B / 1e6, rel=1e-5)
    assert f["latency_s"] == pytest.approx(np.median([L + n / B for n in PINGPONG_BYTES if n <= 64]))
    assert f["alltoall_MBps_per_rank"] == pytest.approx(B / 1e6)
    json.dumps(f)
    # noise that makes the two largest messages take the same time (a zero slope between them)
    # leaves the bandwidth near the truth, not at 1e12 MB/s
    noisy = dict(bench, pingpong=[[n, t] for n, t in bench["pingpong"][:-2]]
                 + [[PINGPONG_BYTES[-2], L + PINGPONG_BYTES[-1] / B], [PINGPONG_BYTES[-1], L + PINGPONG_BYTES[-1] / B]])
    assert fit_network(noisy)["bandwidth_MBps"] == pytest.approx(B / 1e6, rel=1e-5)


def test_consecutive_phases_of_the_prediction():
    """Two nodes: node 1 renders 3 s longer, so the render phase ends when node 1 finishes it and the
    gather phase is only what comes after (not node 0's wait). The prediction uses the simulator's
    one consecutive-phase function."""
    from sortfirst.experiments.mpi.predict import PHASES
    from sortfirst.simulator.pricing import consecutive_phases
    ends = np.array([[1.0, 3.0, 6.5], [2.0, 6.0, 6.2]])
    ph = consecutive_phases(["T_BB", "T_render", "T_gather"], ends, list(PHASES))
    assert ph["T_BB"] == 2.0 and ph["T_render"] == 4.0 and ph["T_gather"] == 0.5 and ph["T_S"] == 0.0
    assert sum(ph.values()) == 6.5


def test_terminated_measure_leaves_no_ranks(host_file, tmp_path):
    """SIGTERM to `sortfirst measure` while its ranks run (one stuck) ends them all."""
    import signal
    import subprocess
    import sys
    marker = f"sortfirst-test-{uuid.uuid4().hex}"
    env = dict(os.environ, SORTFIRST_TEST_MARK=marker, SORTFIRST_MPI_FAIL="0:T_S:hang")
    exe = str(Path(sys.executable).parent / "sortfirst")
    proc = subprocess.Popen([exe, "measure", DATASET, "--algorithm", "HHD", "-P", "2", "--width", str(W),
                             "--height", str(H), "--repeat", "1", "--machine", str(host_file), "--json"],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.time() + 60
    while time.time() < deadline and len(_processes_with(marker)) < 3:  # measure + launcher + ranks
        time.sleep(0.2)
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    proc.wait(timeout=30)
    assert proc.returncode != 0
    gone = time.time() + 30  # the ranks' own exit after the launcher's signal: waited for, not timed
    while _processes_with(marker) and time.time() < gone:
        time.sleep(0.2)
    assert _processes_with(marker) == [], "stray MPI processes left behind"


def test_render_fit_keeping_alpha_t():
    """Exact data t = 2 N_T + 3 N_S: recovered with N_T's column kept; data that want a negative
    alpha_T get it (the column is free), so the host fit refuses them instead of inventing one."""
    from sortfirst.experiments.calibration.nnls import nnls
    rng = np.random.default_rng(0)
    X = rng.uniform(1, 100, size=(12, 2))
    A = np.column_stack([np.ones(12), X])
    x = nnls(A, 2 * X[:, 0] + 3 * X[:, 1], keep=1)
    assert x == pytest.approx([0, 2, 3], abs=1e-9)
    x = nnls(A, 3 * X[:, 1] - 0.5 * X[:, 0] + 400, keep=1)
    assert x == pytest.approx([400, -0.5, 3], rel=1e-9)


def test_render_fit_recovers_exact_render_costs():
    """Exact region times t = c0 + a_T N_T + a_S N_S + a_P N_P: the render fit of the calibration
    frames returns those coefficients and zero residuals."""
    from sortfirst.experiments.mpi.kernels import fit_render
    rng = np.random.default_rng(1)
    X = rng.uniform([1e3, 1e4, 1e5], [1e5, 1e6, 1e7], size=(40, 3))
    truth = (2e-4, 3e-7, 4e-8, 1.5e-8)
    t = truth[0] + X @ np.array(truth[1:])
    fit = fit_render([(float(s), tuple(x)) for s, x in zip(t, X)])
    got = (fit["c0"], fit["render_triangle"], fit["render_span"], fit["render_pixel"])
    assert got == pytest.approx(truth, rel=1e-6)
    assert fit["samples"] == 40 and fit["max_rel_residual"] < 1e-9


def test_bbox_fit_recovers_exact_prices_per_triangle_and_per_kept_box():
    from sortfirst.experiments.mpi.kernels import fit_bbox
    n = np.array([1e3, 5e4, 2e5, 7e5, 7e5, 3e5])
    kept = np.array([0.0, 4e4, 1e4, 6e5, 1e5, 3e5])
    fit = fit_bbox([(float(2e-4 + 2.5e-8 * a + 1.9e-7 * b), float(a), float(b)) for a, b in zip(n, kept)])
    assert (fit["call"], fit["bbox_create"], fit["box"]) == pytest.approx((2e-4, 2.5e-8, 1.9e-7), rel=1e-9)
    assert fit["samples"] == 6 and fit["median_rel_residual"] < 1e-9
    assert fit_bbox([])["bbox_create"] is None
    # samples that give no positive price per triangle (the larger share took less time): none
    assert fit_bbox([(2e-3, 1e3, 0.0), (1e-3, 2e3, 0.0)])["bbox_create"] is None


def test_host_render_costs_and_kernels_come_from_the_mpi_frames(host_file):
    """calibrate --host prices the render from the ranks' regions of the calibration frames and
    fits every kernel that a frame of a Table 1 algorithm (ORB-1D apart) runs."""
    import yaml

    from sortfirst.algorithms.catalog import TABLE1
    doc = yaml.safe_load(host_file.read_text())
    src = {a.split(":", 1)[0]: a for a in doc["assumptions"]}
    for op in ("render_triangle", "render_span", "render_pixel"):
        # fitted to the frames' regions (the fixture's --host-views), or, where the tiny scene's regions
        # cannot separate a_T (timing noise decides), the region regression with that said
        # (the fit itself: test_render_fit_recovers_exact_render_costs)
        assert ("rank regions of the MPI frames" in src[op] and "views 1, 2 (" in src[op]) \
            or "rank regions of the calibration frames gave no fit with aT > 0" in src[op], src[op]
    assert "every rank's T_BB in the same MPI frames" in src["bbox_create"]
    assert doc["kernels"]["bbox"]["bbox_create"] == pytest.approx(doc["costs"]["bbox_create"])
    named = {f"subdivide:{a}" for a in TABLE1 if a != "ORB-1D"} | {"fill:rows", "fill:iah", "classify:1d", "classify:mesh"}
    assert named <= set(doc["kernels"]), named - set(doc["kernels"])


def test_frame_samples_take_the_measured_migration_off_t_r(host_file):
    """frame_samples on a hand-made frame result: one sample per rank and decomposition phase with
    that rank's median CPU seconds (T_R minus the migration at the host's measured curve), the
    work log's counts of that rank, and a render sample per rank that renders; ORB-1D's frame gives
    render samples only."""
    from sortfirst.algorithms.scene.build import build_scene
    from sortfirst.core.workcounts import Compute, Exchange
    from sortfirst.experiments.mpi import predict
    from sortfirst.experiments.mpi.kernels import PHASES, frame_samples
    from sortfirst.machine_models.spec import load_machine
    from sortfirst.simulator.pricing import exchange_bytes, measured_exchange
    m = load_machine(str(host_file))
    sc = build_scene(DATASET, "1", W, H)
    P = 2
    cpu = [{"T_BB": 0.004 + r, "T_WL": 0.01 * (r + 1), "T_S": 0.02, "T_R": 0.05 + r, "T_render": 0.3 + r}
           for r in range(P)]
    ranks = [{"times": [{"cpu": dict(c)} for _ in range(3)], "counts": {"bbox_created": 100 + r, "boxes": 60 - r}}
             for r, c in enumerate(cpu)]
    results = [{"algorithm": "OHD", "ranks": ranks}, {"algorithm": "ORB-1D", "ranks": ranks}]
    samples, renders, bbs = frame_samples(sc, results, P, "count", m)
    assert bbs == [(cpu[r]["T_BB"], float(r + 100), float(60 - r)) for r in range(P)] * 2
    d, counts, _ = predict.prepare(sc, "OHD", P, None, "count", m)
    ex = [s for s in d.work.steps if isinstance(s, Exchange) and s.phase == "T_R"]
    assert ex and all(s.item_bytes == m.primitive_bytes for s in ex)  # the frame's 52-byte record
    comm = sum(measured_exchange(exchange_bytes(s, 0, P), m) for s in ex)
    from sortfirst.algorithms.workload.context import WorkloadContext
    held = np.bincount(WorkloadContext.from_scene(sc).home_for(P, "block", 0), minlength=P)  # each rank's boxes
    fills = [s for s in d.work.steps if isinstance(s, Compute) and s.phase in ("T_WL", "T_R")]
    assert fills and all(np.array_equal(s.boxes, held) for s in fills)  # the fill and the classification read them
    assert len(samples) == P * len(PHASES)
    for k, (ph, t, steps) in enumerate(samples):
        r = k // len(PHASES)
        assert t == pytest.approx(max(cpu[r][ph] - (comm if ph == "T_R" else 0.0), 0.0), abs=1e-15)
        want = [(s.kernel, {op: float(v[r]) for op, v in s.kernel_counts().items()},
                 float(held[r]) if s.boxes is not None else 0.0)
                for s in d.work.steps if isinstance(s, Compute) and s.phase == ph]
        assert steps == want
    # a frame that decomposed otherwise (its owner map's digest) is refused, not paired with this log
    with pytest.raises(RuntimeError, match="OHD's MPI frame decomposed differently"):
        frame_samples(sc, [dict(results[0], owner_sha256="0" * 64)], P, "count", m)
    _, counts_orb, _ = predict.prepare(sc, "ORB-1D", P, None, "count", m)
    assert renders == [(cpu[r]["T_render"], tuple(float(c) for c in cn[r]))
                       for cn in (counts, counts_orb) for r in range(P) if cn[r][0] > 0]


@pytest.mark.parametrize("views,needle", [(["9"], "unknown view 9"), (["1", "1"], "--host-views 1 1: a view is given twice")])
def test_calibrate_host_refuses_bad_views_before_any_work(cli, tmp_path, views, needle):
    out = tmp_path / "host.yaml"
    code, _, err = cli("calibrate", "--host", "--host-views", *views, "--out", str(out), as_json=False)
    assert code == 2 and needle in err and len(err.strip().splitlines()) == 1, err
    assert not out.exists()  # refused before any measurement


def test_kernel_fit_recovers_call_box_and_op_prices():
    """Exact phase times t = call + box x boxes + scale x (ops at the machine's prices) for one kernel,
    and a second kernel in the same phase: fit_kernels returns both kernels' three numbers."""
    from types import SimpleNamespace

    from sortfirst.experiments.mpi.kernels import fit_kernels
    price = {"array_inc": 2e-9, "psum_add": 1e-9, "table_lookup": 3e-9}
    machine = SimpleNamespace(cost=price.__getitem__)
    rng = np.random.default_rng(2)
    samples = []
    for _ in range(12):
        boxes, inc = float(rng.integers(1_000, 200_000)), float(rng.integers(10_000, 10_000_000))
        fill = {"array_inc": inc, "psum_add": 524_288.0}
        t_fill = 3e-3 + 1.5e-8 * boxes + 0.4 * (inc * 2e-9 + 524_288 * 1e-9)
        samples.append(("T_WL", t_fill, [("fill:iah", fill, boxes)]))
        look = float(rng.integers(1_000, 100_000))
        t_cls = 1e-3 + 2.0 * look * 3e-9
        samples.append(("T_R", t_cls, [("classify:1d", {"table_lookup": look}, 0.0)]))
        samples.append(("T_S", t_fill + t_cls, [("fill:iah", fill, boxes), ("classify:1d", {"table_lookup": look}, 0.0)]))
    prices, fit = fit_kernels(samples, machine)
    assert fit["fill:iah"]["call_s"] == pytest.approx(3e-3, rel=1e-6)
    assert fit["fill:iah"]["box_s"] == pytest.approx(1.5e-8, rel=1e-6)
    assert prices["fill:iah"]["array_inc"] == pytest.approx(0.4 * 2e-9, rel=1e-6)
    assert prices["classify:1d"]["table_lookup"] == pytest.approx(2.0 * 3e-9, rel=1e-6)
    assert "box" not in prices["classify:1d"] and fit["classify:1d"]["max_rel_residual"] < 1e-6


def test_calibrate_host_refuses_a_bad_screen_before_any_work(cli, tmp_path):
    out = tmp_path / "host.yaml"
    code, _, err = cli("calibrate", "--host", "--host-width", "0", "--out", str(out), as_json=False)
    assert code == 2 and "screen width 0" in err and len(err.strip().splitlines()) == 1, err
    assert not out.exists()

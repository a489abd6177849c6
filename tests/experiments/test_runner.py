"""`sortfirst run`: sweeps, reuse, determinism, crash safety with --resume, and the backends
(serial, local processes, a real Dask LocalCluster on 127.0.0.1) giving identical tables."""
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pandas as pd
import pytest

from sortfirst.experiments.configs.config import parse
from sortfirst.experiments.runner import run_config

CONFIG = """\
name: t
datasets: ["synthetic:dims=8x8x8,seed=5"]
views: [0, 3]
screen: {width: 64, height: 64}
algorithms: [OHD, HJD, OJD-E, GPD]
P: [2, 4]
mesh: [16]
workload: [count, weighted]
machine:
  name: auto
  overrides: {bandwidth_MBps: [5, 50]}
outputs: {plots: [li_vs_P, times_vs_P], report: true}
"""


# the backends compute the rows; the table's plots and report are the parent's, whatever the backend
# (test_sweep_table_and_report checks them on the serial run): the backend runs make neither
TABLE_ONLY = CONFIG.replace("outputs: {plots: [li_vs_P, times_vs_P], report: true}", "outputs: {plots: [], report: false}")
assert TABLE_ONLY != CONFIG


def _cfg(tmp_path, text=CONFIG, name="c.yaml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return parse(p)


def _det(df: pd.DataFrame) -> pd.DataFrame:
    """The deterministic columns (everything but measured wall times)."""
    return df[[c for c in df.columns if not c.endswith("seconds")]].reset_index(drop=True)


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    """CONFIG run once by the serial backend: its folder and result, shared by the tests that read
    it (none writes into the folder)."""
    tmp = tmp_path_factory.mktemp("serial")
    res = run_config(_cfg(tmp), tmp / "out", progress=False)
    return tmp / "out", res


def test_sweep_table_and_report(serial):
    out, res = serial
    df = pd.read_parquet(out / "table.parquet")
    assert len(df) == res["runs"] == 2 * 4 * 2 * 2 * 2
    csv = pd.read_csv(out / "table.csv")
    assert len(csv) == len(df)
    # bandwidth variants reuse one decomposition: identical metrics, and more bandwidth never slower
    for _, g in df.groupby(["view", "algorithm", "P", "workload"]):
        assert g["LI"].nunique() == 1 and g["B_prime"].nunique() == 1
        slow, fast = g.sort_values("bandwidth_MBps")["total"].tolist()
        assert fast <= slow
    assert (df["LI"] - (df["r"] + df["epsilon"] + df["r"] * df["epsilon"])).abs().max() < 1e-9
    report = (out / "report.md").read_text()
    assert "li_vs_P.png" in report and "Not judged: the table has no real dataset" in report
    assert (out / "times_vs_P.svg").is_file()


def test_deterministic_and_backends_agree(tmp_path, serial):
    cfg = _cfg(tmp_path, TABLE_ONLY)
    run_config(cfg, tmp_path / "b", progress=False, backend="processes", workers=2)
    a = _det(pd.read_parquet(serial[0] / "table.parquet"))
    b = _det(pd.read_parquet(tmp_path / "b" / "table.parquet"))
    pd.testing.assert_frame_equal(a, b)


def test_dask_local_cluster_matches_serial(tmp_path, serial):
    import distributed  # a declared dependency (dask[distributed]): no skip
    cfg = _cfg(tmp_path, TABLE_ONLY)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        run_config(cfg, tmp_path / "dask", progress=False, scheduler=cluster.scheduler_address)
    a = _det(pd.read_parquet(serial[0] / "table.parquet"))
    b = _det(pd.read_parquet(tmp_path / "dask" / "table.parquet"))
    pd.testing.assert_frame_equal(a, b)


@pytest.mark.slow  # tests/test_run_kill.py kills smaller sweeps at seeded moments in `make test`
def test_kill_9_then_resume_gives_the_uninterrupted_table(tmp_path):
    bigger = CONFIG.replace('views: [0, 3]', 'views: [0, 1, 2, 3, 4, 5]').replace("P: [2, 4]", "P: [2, 4, 8]")
    cfg_path = tmp_path / "c.yaml"
    cfg_path.write_text(bigger)
    out = tmp_path / "killed"
    exe = Path(sys.executable).parent / "sortfirst"
    proc = subprocess.Popen([str(exe), "run", str(cfg_path), "--out", str(out), "--no-progress"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    rows = out / "rows"
    before = 0
    while time.time() < deadline and proc.poll() is None:
        if rows.is_dir():
            before = len([p for p in rows.iterdir() if p.suffix == ".json"])
            if before >= 20:
                break
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, "the sweep ended before it was killed"
    assert before >= 20, "the sweep was killed before 20 rows had finished"
    finished = [p for p in rows.iterdir() if p.suffix == ".json"]
    assert len(finished) >= before
    # no finished row is corrupt (each is complete JSON), and no partial table file is left as the table
    import json
    for p in finished:
        json.loads(p.read_text())
    for t in ("table.csv", "table.parquet"):
        if (out / t).exists():
            pd.read_csv(out / t) if t.endswith("csv") else pd.read_parquet(out / t)
    res = run_config(parse(cfg_path), out, resume=True, progress=False)
    assert res["skipped"] >= len(finished) - 0 and res["computed"] + res["skipped"] == res["runs"]
    run_config(parse(cfg_path), tmp_path / "clean", progress=False)
    a = _det(pd.read_parquet(out / "table.parquet"))
    b = _det(pd.read_parquet(tmp_path / "clean" / "table.parquet"))
    pd.testing.assert_frame_equal(a, b)


def test_images_are_rendered_only_when_asked_and_change_no_number(tmp_path):
    base = CONFIG.replace("outputs: {plots: [li_vs_P, times_vs_P], report: true}", "outputs: {report: false}")
    run_config(_cfg(tmp_path, base), tmp_path / "counts", progress=False)
    assert not (tmp_path / "counts" / "images").exists()
    imgs = base.replace("outputs: {report: false}", "outputs: {report: false, images: true}")
    run_config(_cfg(tmp_path, imgs, "i.yaml"), tmp_path / "images", progress=False)
    pngs = list((tmp_path / "images" / "images").glob("*.png"))
    assert len(pngs) == 2 * 4 * 2 * 2  # views x algorithms x P x workloads: one frame per decomposition
    a = _det(pd.read_parquet(tmp_path / "counts" / "table.parquet"))
    b = _det(pd.read_parquet(tmp_path / "images" / "table.parquet"))
    pd.testing.assert_frame_equal(a, b)  # the full render's counts equal the counts-only path's


def test_worker_thread_share_divides_the_cores():
    from sortfirst.experiments.runner import worker_threads
    assert [worker_threads(w, 2) for w in (1, 2, 3)] == [2, 1, 1]
    assert [worker_threads(w, 8) for w in (1, 2, 3, 8, 16)] == [8, 4, 2, 1, 1]


def test_worker_initializer_sets_numba_threads_before_numba_starts():
    """A spawned worker gets its thread share in NUMBA_NUM_THREADS (numba reads it at import), and a
    smaller value the user set is kept."""
    import multiprocessing
    import os
    from concurrent.futures import ProcessPoolExecutor
    from sortfirst.experiments.runner import _init_worker
    ctx = multiprocessing.get_context("spawn")
    for threads, own, want in ((1, None, "1"), (3, "2", "2"), (2, "5", "2")):
        old = os.environ.pop("NUMBA_NUM_THREADS", None)
        try:
            if own is not None:
                os.environ["NUMBA_NUM_THREADS"] = own
            with ProcessPoolExecutor(1, mp_context=ctx, initializer=_init_worker,
                                     initargs=(os.getpid(), threads)) as ex:
                assert ex.submit(os.getenv, "NUMBA_NUM_THREADS").result() == want
        finally:
            os.environ.pop("NUMBA_NUM_THREADS", None)
            if old is not None:
                os.environ["NUMBA_NUM_THREADS"] = old


def test_largest_chunks_go_first(tmp_path):
    """Work is handed out by decreasing rows x dataset size; a grid made in code is sized by its
    PLOT3D form (32 bytes a point), a file-based one by its files."""
    from sortfirst.experiments.runner import dataset_bytes, largest_first

    mesh = tmp_path / "m.vtk"
    mesh.write_bytes(b"x" * 40_000)
    small, big = "synthetic:dims=4x4x4,seed=0", "synthetic:dims=9x8x7,seed=1"
    assert dataset_bytes(small, None) == 32 * 64 and dataset_bytes(big, None) == 32 * 504
    assert dataset_bytes(f"mesh:{mesh}", None) == 40_000

    def chunk(spec, n, tag):
        return [(f"{tag}{i}", None, {"dataset": spec}) for i in range(n)]

    chunks = [chunk(small, 10, "a"), chunk(big, 1, "b"), chunk(f"mesh:{mesh}", 1, "c"),
              chunk(big, 3, "d"), chunk(small, 10, "e")]
    order = [c[0][0] for c in largest_first(chunks, None)]
    assert order == ["d0", "c0", "a0", "e0", "b0"]  # 48384, 40000, 20480, 20480 (ties keep order), 16128

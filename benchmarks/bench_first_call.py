"""First calls of a fresh installation: the cold compile of every numba kernel (per kernel, before
and after the compile-time work), the cost of `experiments/warm.py` on a warm cache, the first
`simulate` / `render` of a real dataset after `make run`'s warm-up, and the quick start's wall time.

    .venv/bin/python benchmarks/bench_first_call.py --before DIR

DIR: the package at the "before" commit (`mkdir -p DIR/sortfirst && git archive 4cb4449 | tar -x -C
DIR/sortfirst`), imported through PYTHONPATH by the same interpreter. Every cold measurement uses a
fresh, empty cache folder."""
from __future__ import annotations

import argparse
import datetime
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PY = sys.executable


def _env(cache: Path, before: str | None) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "PYTHONPATH")}
    env["XDG_CACHE_HOME"] = str(cache)  # the user cache dir of the after code (platformdirs)
    env["NUMBA_CACHE_DIR"] = str(cache / "sortfirst" / "numba")  # the same folder for the before code
    # the real datasets: the before copy lives outside the checkout, so name them explicitly
    env.setdefault("SORTFIRST_DATA", str(ROOT.parent / "shared" / "datasets" / "vtk-data"))
    if before:
        env["PYTHONPATH"] = before
    return env


def _json(cmd, env) -> dict:
    out = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True, cwd=tempfile.gettempdir())
    return json.loads(out.stdout.strip().splitlines()[-1])


def _wall(cmd, env) -> float:
    t = time.perf_counter()
    subprocess.run(cmd, env=env, check=True, capture_output=True, cwd=ROOT)
    return time.perf_counter() - t


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--before", required=True)
    ap.add_argument("--repeat", type=int, default=2)
    a = ap.parse_args()
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_skips import machine
    rows, notes, compile_tables = [], [], {}
    for label, before in (("before", a.before), ("after", None)):
        with tempfile.TemporaryDirectory() as d:
            env = _env(Path(d), before)
            cold = _json([PY, str(ROOT / "benchmarks" / "compile_driver.py")], env)
            warm = _json([PY, str(ROOT / "benchmarks" / "compile_driver.py")], env)
            compile_tables[label] = cold
            rows.append([label, "cold: compile every kernel (warm-up paths)", round(cold["warm_seconds"], 2),
                         round(cold["compile_seconds"], 2), cold["kernels"]])
            rows.append([label, "warm cache: the same paths", round(warm["warm_seconds"], 2),
                         round(warm["compile_seconds"], 2), warm["kernels"]])
            for what, alg in (("simulate", "OJD-I"), ("render", "OHD")):
                r = _json([PY, str(ROOT / "benchmarks" / "first_call_driver.py"), what, "bluntfin", alg, "16"], env)
                rows.append([label, f"first {what} bluntfin {alg} P=16 after warm-up: beyond loading the data "
                             f"(data {r['data_seconds']:.2f} s, imports {r['import_seconds']:.2f} s)",
                             round(r["rest_seconds"], 2), None, r["compiled"]])
        with tempfile.TemporaryDirectory() as d:  # first call with no warm-up: what a cold start costs
            env = _env(Path(d), before)
            r = _json([PY, str(ROOT / "benchmarks" / "first_call_driver.py"), "simulate", "bluntfin", "OJD-I", "16"], env)
            rows.append([label, f"first simulate bluntfin OJD-I P=16, empty cache: beyond loading the data",
                         round(r["rest_seconds"], 2), None, r["compiled"]])
    # the quick start (make run's command), warm caches, back to back, before and after
    with tempfile.TemporaryDirectory() as d:
        for label, before in (("before", a.before), ("after", None)):
            env = _env(Path(d) / label, before)
            _json([PY, str(ROOT / "benchmarks" / "compile_driver.py")], env)  # warm the kernels
            cmd = [PY, "-c", "import sys; from sortfirst.experiments.cli import main; sys.exit(main(sys.argv[1:]))",
                   "run", "experiments/configs/quickstart.yaml", "--out", str(Path(d) / f"qs_{label}"),
                   "--overwrite", "--quiet"]
            ts = [_wall(cmd, env) for _ in range(a.repeat)]
            rows.append([label, f"quick start (sortfirst run quickstart.yaml), warm, {a.repeat} runs: min "
                         f"(max {max(ts):.1f} s)", round(min(ts), 2), None, None])
    top = {k: sorted(v["exclusive"].items(), key=lambda kv: -kv[1])[:8] for k, v in compile_tables.items()}
    for k, v in top.items():
        notes.append(f"{k}: slowest kernels to compile cold (exclusive s): " +
                     ", ".join(f"{n.removeprefix('sortfirst.')} {s:.1f}" for n, s in v))
    same = compile_tables["before"]["rows"] == compile_tables["after"]["rows"]
    notes += [f"The warm-up paths' {len(compile_tables['after']['rows'])} result rows (every Table 1 algorithm, "
              f"P = 2, 4, both workload models, discrete-event and flow networks) are identical before and "
              f"after: {same}.",
              "The machine was shared with other engineers' jobs (2 cores): wall times are noisy; compile "
              "times are per kernel, exclusive of the kernels it compiles in turn.",
              "'after warm-up' is what `make run` leaves: experiments/warm.py ran on the same cache folder."]
    doc = {"title": "First calls: numba compile (cold), warm-up, first simulate/render, quick start",
           "command": f".venv/bin/python benchmarks/bench_first_call.py --before {a.before}",
           "machine": machine(), "date": datetime.date.today().isoformat(),
           "columns": ["code", "case", "wall (s)", "compile (s)", "kernels compiled"],
           "rows": rows, "notes": notes}
    (ROOT / "benchmarks" / "results" / "first_call.json").write_text(json.dumps(doc, indent=1) + "\n")
    print(json.dumps(doc, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())

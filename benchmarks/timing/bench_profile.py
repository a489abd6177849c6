"""cProfile of one sweep group of the reproduction (benchmarks/profile_group.yaml), before and
after the sweep/first-call work, back to back on warm caches; the rows are compared bit for bit.

    .venv/bin/python benchmarks/timing/bench_profile.py [--before DIR]

"before": the package at the commit before this work (benchmarks/drivers/before.py; DIR: an existing
copy), imported through PYTHONPATH by the same interpreter."""
from __future__ import annotations

import argparse
import datetime
import json
import os
import pstats
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[2]
DRIVERS = ROOT / "benchmarks" / "drivers"
CONFIG = ROOT / "benchmarks" / "profile_group.yaml"
# the call chain every row goes through (cumulative ~ the whole run): not informative
CHAIN = ("builtins.exec", "<module>", "cli.py", "commands/run.py", "run_config", "_run_locked", "iter_chunk",
         "(evaluate)")
# the parts this work changed, reported whatever their rank
PARTS = ("(load_machine)", "(decomposition)", "(region_counts)", "(classify_cells)", "(simulate)")
# how a number was computed, not the number: wall times, the engine's event count, the network's name
WALL = ("wall_seconds", "decomposition_seconds", "sim_wall_seconds", "events", "network")



def _after() -> str:
    """The commit this run measures (experiments/runs/provenance.py)."""
    from sortfirst.experiments.runs.provenance import git_commit
    return git_commit() or "not a checkout"

def _profile(label: str, before: str | None, tmp: Path, config: Path = CONFIG,
             warm: bool = True) -> tuple[float, list, Path, dict]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    # the real datasets: the before copy lives outside the checkout, so name them explicitly
    env.setdefault("SORTFIRST_DATA", str(ROOT.parent / "shared" / "datasets" / "vtk-data"))
    if before:
        env["PYTHONPATH"] = before
    prof, out = tmp / f"{label}.prof", tmp / f"out_{label}"
    code = ("import cProfile, sys; from sortfirst.experiments.cli import main; "
            f"p = cProfile.Profile(); rc = p.runcall(main, sys.argv[1:]); p.dump_stats({str(prof)!r}); "
            "sys.exit(rc)")  # a failed run must not pass for a fast one
    cmd = [sys.executable, "-c", code, "run", str(config), "--out", str(out), "--overwrite", "--quiet"]
    if warm:
        subprocess.run(cmd, env=env, check=True, capture_output=True, cwd=tempfile.gettempdir())  # warm caches
    t = time.perf_counter()
    subprocess.run(cmd, env=env, check=True, capture_output=True, cwd=tempfile.gettempdir())
    wall = time.perf_counter() - t
    top, parts = _read(prof, before)
    return wall, top, out, parts


def _read(prof: Path, before: str | None) -> tuple[list, dict]:
    st = pstats.Stats(str(prof))
    entries = []
    for (file, line, fn), (cc, nc, tt, ct, _) in st.stats.items():
        file = file.split("/site-packages/")[-1]
        for prefix in (str(ROOT) + "/", f"{before}/sortfirst/", f"{before}/"):
            file = file.removeprefix(prefix) if before or prefix.startswith(str(ROOT)) else file
        name = f"{file}:{line}({fn})"
        entries.append((ct, tt, nc, name))
    entries.sort(reverse=True)
    top = [e for e in entries if not any(c in e[3] for c in CHAIN) and not e[3].startswith("~")][:10]
    parts = {}
    for ct, _, _, name in entries:
        for p in PARTS:
            if name.endswith(p) and ("experiments/" in name or "machine_models/" in name or "classify/" in name):
                parts[p.strip("()")] = parts.get(p.strip("()"), 0.0) + ct
    return top, parts


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--before", default=None, help="the before package's folder (default: git archive of it)")
    ap.add_argument("--repeat", type=int, default=2, help="profiled runs of each code, alternating")
    ap.add_argument("--no-warmup", action="store_true", help="skip the warm-up run (caches known to be warm)")
    ap.add_argument("--before-prof", default=None, metavar="FILE",
                    help="a profile of the before code taken earlier (with --before-table and --before-wall): "
                         "only the after code is run")
    ap.add_argument("--before-table", default=None, metavar="CSV")
    ap.add_argument("--before-root", default=None, metavar="DIR",
                    help="the checkout the --before-prof profile was taken in (stripped from its file names)")
    ap.add_argument("--before-wall", type=float, default=None)
    ap.add_argument("--smoke", action="store_true", help="a tiny config, after only: only checks that the script runs")
    a = ap.parse_args()
    sys.path.insert(0, str(ROOT / "benchmarks" / "timing"))
    sys.path.insert(0, str(ROOT / "benchmarks" / "drivers"))
    from bench_skips import machine
    from before import BEFORE, before_copy
    if a.smoke:
        with tempfile.TemporaryDirectory() as d:
            cfg = Path(d) / "tiny.yaml"
            cfg.write_text("name: tiny\ndatasets: ['synthetic:dims=6x6x6,seed=0']\nviews: [0]\n"
                           "screen: {width: 48, height: 48}\nalgorithms: [OHD]\nP: [2]\nmesh: [16]\n"
                           "outputs: {report: false}\n")
            _, top, _, _ = _profile("after", None, Path(d), cfg, warm=False)  # nothing is timed: no warm-up run
            assert top
        return 0
    before_dir = before_copy(a.before) if not a.before_prof else None
    rows, walls, tables, parts = [], {}, {}, {}
    codes = (("before", before_dir), ("after", None)) if not a.before_prof else (("after", None),)
    with tempfile.TemporaryDirectory() as d:
        runs: dict = {"before": [], "after": []}
        for r in range(a.repeat):  # alternately, the first run of each after one unmeasured warm-up run
            for label, before in codes:
                runs[label].append(_profile(label, before, Path(d), warm=r == 0 and not a.no_warmup))
        for label, _ in codes:
            wall, top, out, part = min(runs[label], key=lambda x: x[0])
            walls[label] = (wall, max(x[0] for x in runs[label]))
            parts[label] = part
            tables[label] = pd.read_csv(out / "table.csv")
            rows.append([label, 0, "wall time of the profiled run (s)", None, round(wall, 2), None])
            rows += [[label, i + 1, name, nc, round(ct, 2), round(tt, 2)] for i, (ct, tt, nc, name) in enumerate(top)]
        if a.before_prof:  # the earlier profile of the before code
            top, parts["before"] = _read(Path(a.before_prof), a.before_root)
            walls["before"] = (a.before_wall, a.before_wall)
            tables["before"] = pd.read_csv(a.before_table)
            rows = ([["before", 0, "wall time of the profiled run (s)", None, a.before_wall, None]] +
                    [["before", i + 1, name, nc, round(ct, 2), round(tt, 2)] for i, (ct, tt, nc, name) in enumerate(top)]
                    + rows)
        for label in ("before", "after"):
            rows += [[label, "part", k, None, round(v, 2), None] for k, v in sorted(parts[label].items())]
    b, f = tables["before"], tables["after"]
    cols = [c for c in b.columns if c not in WALL]
    same = list(b.columns) == list(f.columns) and b[cols].equals(f[cols])
    notes = [f"Command profiled: sortfirst run benchmarks/profile_group.yaml --out DIR --overwrite --quiet "
             f"({len(b)} rows; serial), under cProfile, on warm numba, scene and triangle caches"
             f"{' (after one unmeasured warm-up run each)' if not a.no_warmup else ''}; before = commit {BEFORE}, "
             f"after = commit {_after()}.",
             f"Wall time under cProfile, the fastest of {a.repeat} run(s) each: before "
             f"{walls['before'][0]:.1f} s (slowest {walls['before'][1]:.1f} s), after {walls['after'][0]:.1f} s "
             f"(slowest {walls['after'][1]:.1f} s).",
             "Rows 'part': the cumulative seconds of the functions this work changed (machine loading, the "
             "Group's decomposition and region counts, mesh classification) and of the frame simulation.",
             *([f"The before profile ({a.before_prof}) and table ({a.before_table}) were taken earlier with the "
                f"before code on the idle machine ({a.before_wall} s; 6.6 s of it loading machine YAMLs); only the after code ran now, "
                f"so the walls are not back to back."]
               if a.before_prof else []),
             "Top 10 by cumulative time, without the per-row call chain (cli, run_config, iter_chunk, "
             "evaluate) that contains everything.",
             f"Every column except {', '.join(WALL)} is identical before and after (==): {same}.",
             "before: the SimPy engine (the network default then); after: max-plus, the default now.",
             "load average (1, 5, 15 min) at the end: " + ", ".join(f"{x:.2f}" for x in os.getloadavg())]
    doc = {"title": "Profile of one sweep group (bluntfin view 0, 168 rows), before and after",
           "command": " ".join([".venv/bin/python benchmarks/timing/bench_profile.py", *sys.argv[1:]]),
           "machine": machine(), "date": datetime.date.today().isoformat(),
           "columns": ["code", "rank", "function", "calls", "cumulative (s)", "own (s)"],
           "rows": rows, "notes": notes}
    if not same:
        print("the tables differ: profile.json not written", file=sys.stderr)
        return 1
    (ROOT / "benchmarks" / "results" / "profile.json").write_text(json.dumps(doc, indent=1) + "\n")
    print(json.dumps(doc, indent=1))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())

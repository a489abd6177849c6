"""One sweep group run with each ordered-channel evaluator: wall time, and the tables compared.

Runs `sortfirst run CONFIG fidelity.network=M` (a fresh process per run, one output folder per
model) for M = discrete-event (SimPy, the former default) and max-plus (the default), --repeat
times interleaved, and checks that the two results tables are equal (==, nan == nan) on every
column except the wall-time columns and the columns that name or count the network model's own
work (events, network). --before DIR also compares with a table made by another version.

    .venv/bin/python benchmarks/timing/group_network.py CONFIG [--repeat 1] [--before DIR] [--smoke]
"""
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

import pandas as pd

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "benchmarks" / "results" / "group_network.json"
MODELS = ("discrete-event", "max-plus")
NOT_MODELLED = ("wall_seconds", "sim_wall_seconds", "decomposition_seconds", "events", "network")
SMOKE = """name: smoke
datasets: ["synthetic:dims=6x6x6,seed=0"]
views: [0]
algorithms: [OHD, ORB-I, OJD-E]
P: [2, 4]
workload: [count]
screen: {width: 48, height: 48}
backend: {kind: serial}
outputs: {report: false, plots: []}
"""


def differences(a: pd.DataFrame, b: pd.DataFrame) -> list[str]:
    """Columns (outside NOT_MODELLED) whose values differ, rows matched by position."""
    cols = [c for c in a.columns if c not in NOT_MODELLED]
    bad = [c for c in cols if c not in b.columns]
    if len(a) != len(b):
        return [f"rows {len(a)} != {len(b)}"]
    for c in cols:
        if c in b.columns:
            x, y = a[c].reset_index(drop=True), b[c].reset_index(drop=True)
            same = (x == y) | (x.isna() & y.isna())
            if not bool(same.all()):
                bad.append(c)
    return bad


def main() -> None:
    with tempfile.TemporaryDirectory(prefix="group_network_") as tmp:
        _main(tmp)


def _main(tmp: str) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config", nargs="?")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--before", default=None, help="a results folder made by another version (compared too)")
    ap.add_argument("--work", default=None, help="folder for the output folders (default: a temporary one)")
    ap.add_argument("--out", default=str(OUT))
    ap.add_argument("--smoke", action="store_true", help="a tiny synthetic config: only checks that the script runs")
    a = ap.parse_args()
    from sortfirst.experiments.calibration import host_cpu
    from sortfirst.experiments.runs.tables import load_results
    work = Path(a.work or tmp)
    work.mkdir(parents=True, exist_ok=True)
    if a.smoke:
        a.config = str(work / "smoke.yaml")
        Path(a.config).write_text(SMOKE)
    if not a.config:
        ap.error("CONFIG is required")
    exe = str(Path(sys.executable).with_name("sortfirst"))
    walls: dict[str, list[float]] = {m: [] for m in MODELS}
    for _ in range(a.repeat):
        for model in MODELS:
            t = time.perf_counter()
            subprocess.run([exe, "run", a.config, "--out", str(work / model), "--overwrite",
                            f"fidelity.network={model}"], check=True, stdout=subprocess.DEVNULL)
            walls[model].append(time.perf_counter() - t)
    tables = {m: load_results(work / m) for m in MODELS}
    diff = differences(tables["discrete-event"], tables["max-plus"])
    rows = [[m, len(tables[m]), round(min(walls[m]), 2), round(max(walls[m]), 2),
             round(float(tables[m]["sim_wall_seconds"].sum()), 2) if "sim_wall_seconds" in tables[m] else None,
             int(tables[m]["events"].sum()) if "events" in tables[m] else None] for m in MODELS]
    notes = [f"config: {a.config}; each run a fresh `sortfirst run` process (numba kernels from the on-disk "
             "cache); wall = the whole command; sim = the sum of the rows' sim_wall_seconds.",
             "tables equal on every modelled column (all but " + ", ".join(NOT_MODELLED) + "): "
             + ("yes" if not diff else "NO, differing: " + ", ".join(diff)),
             "The machine was shared with other engineers' jobs (2 cores): wall times are noisy."]
    if a.before:
        bd = differences(load_results(a.before), tables["max-plus"])
        notes.insert(2, f"max-plus table against {a.before} (made by another version): "
                     + ("equal on every modelled column" if not bd else "differing: " + ", ".join(bd)))
    doc = {"title": "A sweep group with the SimPy engine (discrete-event) and the max-plus evaluator",
           "command": " ".join([".venv/bin/python", *sys.argv]),
           "machine": f"{host_cpu()}, {os.cpu_count()} cores",
           "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
           "columns": ["network", "rows", "wall best (s)", "wall worst (s)", "sim wall sum (s)", "events"],
           "rows": rows, "notes": notes}
    if not a.smoke:
        Path(a.out).write_text(json.dumps(doc, indent=1) + "\n")
    print(json.dumps(doc, indent=1))
    if diff:
        sys.exit(1)


if __name__ == "__main__":
    main()

"""Validation of the simulator against real MPI runs on this host: measured vs predicted per phase.

For every (dataset, view, workload model, P) one MPI run executes the frames of all algorithms
(`sortfirst.experiments.mpi.measure.measure_all`; P = 1 is the render-only frame, one per group);
predictions are the simulator's on the `host` machine (`sortfirst calibrate --host` first).
Writes benchmarks/results/mpi_validation.json (all rows) and the tables of docs/results/validation.md
(between its `<!-- tables -->` markers).

The whole validation is one command (`--calibrate` first writes the host model with
`sortfirst calibrate --host`, on the same code and machine state as the frames; its time is part
of the reported wall time):
    python benchmarks/validation/validate_mpi.py --calibrate
(defaults: bluntfin and lox-post, views 0 and 3, count and weighted models, P = 1, 2, 4, repeat 3).
The load average at the start and the end is recorded: on a shared machine the numbers are the
machine's load as much as the model's error.
"""
from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import shlex
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from sortfirst.experiments.mpi.predict import PHASES as MPI_PHASES

ROOT = Path(__file__).resolve().parents[2]
PHASES = MPI_PHASES + ("total",)
# the goals at P = 2 (median |error| over all frames): total and render 10%, the decomposition phases 25%
TARGETS = {"total": 0.10, "T_render": 0.10, "T_BB": 0.25, "T_WL": 0.25, "T_S": 0.25, "T_R": 0.25}
ALGORITHM_TOTAL_TARGET = 0.25
BEGIN, END = "<!-- tables:begin -->", "<!-- tables:end -->"


def _args(argv):
    from sortfirst.algorithms.catalog import TABLE1 as ALGORITHMS
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--datasets", nargs="+", default=["bluntfin", "lox-post"])
    p.add_argument("--views", nargs="+", default=["0", "3"])
    p.add_argument("--workloads", nargs="+", default=["count", "weighted"])
    p.add_argument("--P", nargs="+", type=int, default=[1, 2, 4])
    p.add_argument("--algorithms", nargs="+", default=list(ALGORITHMS))
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--calibrate", action="store_true",
                   help="run `sortfirst calibrate --host` first (into --machine if it is a file, else the cache)")
    p.add_argument("--width", type=int, default=512)
    p.add_argument("--height", type=int, default=512)
    p.add_argument("--machine", default="host")
    p.add_argument("--data-dir", default=None)
    p.add_argument("--json-out", default=str(ROOT / "benchmarks" / "results" / "mpi_validation.json"))
    p.add_argument("--doc", default=str(ROOT / "docs" / "results" / "validation.md"))
    p.add_argument("--note", action="append", default=[], help="extra note for the results file")
    p.add_argument("--from-json", default=None, metavar="FILE.json",
                   help="no measurement: regenerate the tables of --doc from a results file this script wrote")
    p.add_argument("--smoke", action="store_true",
                   help="one tiny frame (synthetic grid, 32x32, P=2, one algorithm) predicted on parsytec-cc, "
                        "results to a temporary folder: only checks that the script runs")
    a = p.parse_args(argv)
    if a.smoke:
        a.datasets, a.views, a.workloads = ["synthetic:dims=6x6x6,seed=0"], ["0"], ["count"]
        a.P, a.algorithms = [2], ["OHD"]
        a.repeat, a.width, a.height, a.machine = 1, 32, 32, "parsytec-cc"
        tmp = Path(tempfile.mkdtemp(prefix="validate_mpi_"))
        a.json_out, a.doc = str(tmp / "mpi_validation.json"), str(tmp / "validation.md")
    return a


def collect(a) -> list[dict]:
    from sortfirst.experiments.mpi.measure import Request, measure_all
    from sortfirst.experiments.mpi.launch import host_cores
    rows = []
    # the oversubscribed runs last: on this VM the frames after an oversubscribed run were measured
    # up to 1.7x slower than the same frames before one (a P = 1 render of lox-post 0.69 against
    # 0.40 s), which would be charged to the model of the runs with a core per rank
    cores = host_cores()
    order = [P for P in a.P if P <= cores] + [P for P in a.P if P > cores]
    for P in order:
        for ds in a.datasets:
            for view in a.views:
                for wl in a.workloads:
                    algs = a.algorithms if P > 1 else a.algorithms[:1]
                    req = Request(ds, view, P=P, workload=wl, repeat=a.repeat, width=a.width,
                                  height=a.height, data_dir=a.data_dir, machine=a.machine, timeout=3600,
                                  oversubscribe=True)  # P = 4 on a 2-core host is part of the study
                    t0 = time.perf_counter()
                    for r in measure_all(req, algs):
                        if P == 1:
                            r["algorithm"] = "-"
                        r["spread_render_cpu"] = frame_spread(r)
                        rows.append(r)
                    print(f"{ds} view {view} {wl} P={P}: {len(algs)} frames in {time.perf_counter() - t0:.1f} s",
                          file=sys.stderr, flush=True)
    return rows


def calibrate(a) -> float:
    """`sortfirst calibrate --host` (the host model the predictions use); returns its wall seconds."""
    import subprocess
    t0 = time.perf_counter()
    cmd = [sys.executable, "-m", "sortfirst.experiments.cli", "calibrate", "--host", "--json"]
    if a.machine != "host":
        cmd += ["--out", a.machine]
    if a.data_dir:
        cmd += ["--data-dir", a.data_dir]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def _pct(x) -> str:
    return "" if x is None else f"{100 * x:+.1f}%"


def distribution(errs: list[float]) -> dict:
    e = np.abs(np.array([x for x in errs if x is not None], dtype=float))
    if not e.size:
        return {}
    return {"n": int(e.size), "median": float(np.median(e)), "p90": float(np.percentile(e, 90)),
            "max": float(e.max()), "within_10": float(np.mean(e <= 0.10)), "within_15": float(np.mean(e <= 0.15))}


def target_rows(rows: list[dict], cpu: bool = False) -> list[tuple]:
    """(what, median |error|, target, met) of the P = 2 goals, and each algorithm's total;
    cpu: against the ranks' CPU time per phase instead of the wall time."""
    sel = [r for r in rows if r["P"] == 2 and not r["oversubscribed"]]
    err, meas = ("error_cpu", "measured_cpu") if cpu else ("error", "measured")
    out = []
    for ph, goal in TARGETS.items():
        d = distribution([r[err][ph] for r in sel if r[meas][ph] > 0])
        if d:
            out.append((ph, d["median"], goal, d["median"] <= goal))
    for a in dict.fromkeys(r["algorithm"] for r in sel):
        d = distribution([r[err]["total"] for r in sel if r["algorithm"] == a])
        if d:
            out.append((f"{a} total", d["median"], ALGORITHM_TOTAL_TARGET, d["median"] <= ALGORITHM_TOTAL_TARGET))
    return out


def repeatability(rows: list[dict]) -> list[tuple]:
    """The host's own spread: the P = 1 frame renders the same full screen in the count and the
    weighted run of a (dataset, view) (the workload model decides nothing there), minutes apart.
    [(dataset, view, count seconds, weighted seconds, |difference| / the smaller)], wall time."""
    one = {(r["dataset"], r["view"], r["workload"]): r["measured"]["T_render"] for r in rows if r["P"] == 1}
    out = []
    for (ds, view, wl), t in sorted(one.items()):
        other = one.get((ds, view, "weighted"))
        if wl == "count" and other is not None and min(t, other) > 0:
            out.append((ds, view, t, other, abs(t - other) / min(t, other)))
    return out


def frame_spread(r: dict) -> float | None:
    """The host's spread within one measurement: its timed frames do the same work in the same
    processes under a second apart; (max - min) / min of the slowest rank's T_render CPU seconds
    over them (CPU time: not stretched by waiting for a core). None: fewer than two frames."""
    ts = (r.get("frames_cpu") or {}).get("T_render") or []
    return (max(ts) - min(ts)) / min(ts) if len(ts) >= 2 and min(ts) > 0 else None


def repeatability_section(rows: list[dict]) -> list[str]:
    """The doc's lines on the host's repeatability (none without a spread or a pair)."""
    pairs = repeatability(rows)
    spreads = [r["spread_render_cpu"] for r in rows
               if not r.get("oversubscribed") and r.get("spread_render_cpu") is not None]
    if not pairs and not spreads:
        return []
    out = ["### The host's repeatability (identical work, seconds and minutes apart)\n"]
    if spreads:
        q = np.array(spreads)
        out.append("Frame to frame: within each measurement the timed frames do the same work in the same "
                   "processes, under a second apart. The spread of the slowest rank's T_render CPU seconds "
                   "over them, (max - min) / min, over the measurements with a core per rank: median "
                   f"{100 * float(np.median(q)):.1f}%, 90th percentile {100 * float(np.percentile(q, 90)):.1f}%, "
                   f"largest {100 * float(q.max()):.1f}%; {int((q > 0.10).sum())} of {q.size} measurements "
                   "spread more than 10%.\n")
    if not pairs:
        return out
    out.append("Minutes apart: the P = 1 frame renders the same full screen in the count and the weighted run of a "
               "dataset and view; the model predicts one time for both. How far apart the two "
               "measurements are bounds what any prediction can be checked to on this host: median "
               f"{100 * float(np.median([q[4] for q in pairs])):.1f}%, largest "
               f"{100 * max(q[4] for q in pairs):.1f}%.\n")
    out.append("| dataset | view | T_render, count run (s) | T_render, weighted run (s) | apart |")
    out.append("|---|---|---:|---:|---:|")
    out += [f"| {ds} | {v} | {a:.3f} | {b:.3f} | {100 * q:.1f}% |" for ds, v, a, b, q in pairs]
    out.append("")
    return out


def tables(rows: list[dict]) -> str:
    out = []
    Ps = sorted({r["P"] for r in rows})
    out += repeatability_section(rows)
    goals, goals_cpu = target_rows(rows), dict((w, (m, ok)) for w, m, _, ok in target_rows(rows, cpu=True))
    if goals:
        out.append("### Goals at P = 2 (median |error| over every frame)\n")
        out.append("Wall: against MPI.Wtime per phase (the goal's measure, for an idle host); CPU: the same "
                   "prediction against the ranks' CPU seconds per phase.\n")
        out.append("| phase or algorithm | goal | median error (wall) | met (wall) | median error (CPU) | met (CPU) |")
        out.append("|---|---:|---:|---|---:|---|")
        for w, m, g, ok in goals:
            mc, okc = goals_cpu.get(w, (None, None))
            out.append(f"| {w} | {100 * g:.0f}% | {100 * m:.1f}% | {'yes' if ok else 'no'} | "
                       + ("|" if mc is None else f"{100 * mc:.1f}% | {'yes' if okc else 'no'} |"))
        out.append("")
    out.append("### Error distribution of |predicted - measured| / measured (max = the worst frame)\n")
    out.append("Measured = wall time (MPI.Wtime), the goal's measure. The last column sets the same "
               "prediction against the ranks' CPU time per phase, which a loaded host does not stretch "
               "by the other jobs' share of the cores.\n")
    out.append("| P | phase | n | median | 90th pct | max | within 10% | within 15% | median vs CPU time |")
    out.append("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    for P in Ps:
        sel = [r for r in rows if r["P"] == P]
        tag = f"{P} (oversubscribed)" if any(r["oversubscribed"] for r in sel) else str(P)
        for ph in PHASES:
            d = distribution([r["error"][ph] for r in sel if r["measured"][ph] > 0])
            c = distribution([r["error_cpu"][ph] for r in sel if r["measured_cpu"][ph] > 0])
            if d:
                out.append(f"| {tag} | {ph} | {d['n']} | {100 * d['median']:.1f}% | {100 * d['p90']:.1f}% | "
                           f"{100 * d['max']:.1f}% | {100 * d['within_10']:.0f}% | {100 * d['within_15']:.0f}% | "
                           + (f"{100 * c['median']:.1f}% |" if c else " |"))
    out.append("")
    out.append("### Signed error per algorithm and phase (median over datasets, views and models)\n")
    for P in Ps:
        sel = [r for r in rows if r["P"] == P]
        algs = list(dict.fromkeys(r["algorithm"] for r in sel))
        out.append(f"P = {P}{' (oversubscribed: more ranks than cores)' if any(r['oversubscribed'] for r in sel) else ''}\n")
        out.append("| algorithm | " + " | ".join(PHASES) + " | images equal |")
        out.append("|---|" + "---:|" * len(PHASES) + "---|")
        for a in algs:
            ra = [r for r in sel if r["algorithm"] == a]
            cells = []
            for ph in PHASES:
                e = [r["error"][ph] for r in ra if r["error"][ph] is not None and r["measured"][ph] > 0]
                cells.append(_pct(float(np.median(e))) if e else "")
            out.append(f"| {a} | " + " | ".join(cells) + f" | {all(r['image_equal'] for r in ra)} |")
        out.append("")
    out.append("### Every measurement (seconds: measured / predicted)\n")
    out.append("| dataset | view | model | P | algorithm | T_WL | T_GS | T_S | T_R | T_render | total | error total | error render |")
    out.append("|---|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        m, p = r["measured"], r["predicted"]
        out.append(f"| {r['dataset']} | {r['view']} | {r['workload']} | {r['P']} | {r['algorithm']} | "
                   f"{m['T_WL']:.4f} / {p['T_WL']:.4f} | {m['T_GS']:.4f} / {p['T_GS']:.4f} | "
                   f"{m['T_S']:.4f} / {p['T_S']:.4f} | {m['T_R']:.4f} / {p['T_R']:.4f} | "
                   f"{m['T_render']:.3f} / {p['T_render']:.3f} | {m['total']:.3f} / {p['total']:.3f} | "
                   f"{_pct(r['error']['total'])} | {_pct(r['error']['T_render'])} |")
    return "\n".join(out) + "\n"


def write_doc(path: Path, text: str, header: str) -> None:
    doc = path.read_text() if path.is_file() else f"# Validation\n\n{BEGIN}\n{END}\n"
    if BEGIN not in doc or END not in doc:
        raise SystemExit(f"{path}: the markers {BEGIN} / {END} are missing")
    head, rest = doc.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    path.write_text(head + BEGIN + "\n" + header + "\n" + text + END + tail)


def rows_from_json(res: dict) -> list[dict]:
    """The rows of a results file back in the form `collect` returns (what `tables` reads)."""
    out = []
    for vals in res["rows"]:
        c = dict(zip(res["columns"], vals))
        r = {k: c[k] for k in ("dataset", "view", "workload", "P", "algorithm", "oversubscribed", "image_equal",
                               "counts_equal")}
        for kind in ("measured", "predicted", "error", "measured_cpu"):
            r[kind] = {ph: c[f"{kind}_{ph}"] for ph in PHASES}
        r["spread_render_cpu"] = c.get("spread_render_cpu")  # absent from files written before it
        r["error_cpu"] = {ph: ((r["predicted"][ph] - r["measured_cpu"][ph]) / r["measured_cpu"][ph]
                               if r["measured_cpu"][ph] > 0 else None) for ph in PHASES}
        out.append(r)
    return out


def main(argv=None) -> int:
    from sortfirst.experiments.mpi.host import cpu_description
    a = _args(argv)
    if a.from_json:
        res = json.loads(Path(a.from_json).read_text())
        rows = rows_from_json(res)
        header = (f"Generated {res['date']} by `{res['command']}` on {res['machine']}; "
                  f"{len(rows)} frames. Notes: " + "; ".join(res["notes"]) + ".\n")
        write_doc(Path(a.doc), tables(rows), header)
        return 0
    t0 = time.perf_counter()
    load_start = os.getloadavg()
    cal = calibrate(a) if a.calibrate else None
    rows = collect(a)
    wall = time.perf_counter() - t0
    cpu = cpu_description()
    command = "python benchmarks/validation/validate_mpi.py " + " ".join(shlex.quote(x) for x in (argv or sys.argv[1:]))
    date = dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds")
    cols = ["dataset", "view", "workload", "P", "algorithm", "oversubscribed", "image_equal", "counts_equal"] + \
        [f"measured_{ph}" for ph in PHASES] + [f"predicted_{ph}" for ph in PHASES] + [f"error_{ph}" for ph in PHASES] + \
        [f"measured_cpu_{ph}" for ph in PHASES] + ["spread_render_cpu", "load_start_1min", "load_end_1min"]
    table = [[r["dataset"], r["view"], r["workload"], r["P"], r["algorithm"], r["oversubscribed"], r["image_equal"],
              r["counts_equal"]] + [r["measured"][ph] for ph in PHASES] + [r["predicted"][ph] for ph in PHASES]
             + [r["error"][ph] for ph in PHASES]
             + [r["measured_cpu"][ph] for ph in PHASES] + [r["spread_render_cpu"]]
             + [r["load_average"]["start"][0], r["load_average"]["end"][0]] for r in rows]
    load = os.getloadavg()
    notes = [f"each row: one frame run for real on P MPI ranks ({rows[0]['mpi_library'] if rows else ''}), "
             f"median of {a.repeat} timed frames after one warm-up frame; prediction: the simulator on "
             f"machine {a.machine!r}", f"wall time of the whole validation: {wall:.0f} s"
             + (f" (of which `sortfirst calibrate --host`: {cal:.0f} s)" if cal is not None else ""),
             f"load average at the start (1, 5, 15 min): {load_start[0]:.1f}, {load_start[1]:.1f}, {load_start[2]:.1f}",
             f"load average at the end (1, 5, 15 min): {load[0]:.1f}, {load[1]:.1f}, {load[2]:.1f}"] + a.note
    res = {"title": "Simulator vs real MPI runs on this host, per phase", "command": command,
           "machine": f"{cpu['model']}, {cpu['cores']} cores", "date": date, "columns": cols, "rows": table,
           "notes": notes}
    Path(a.json_out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.json_out).write_text(json.dumps(res, indent=1, allow_nan=False))
    header = (f"Generated {date} by `{command}` on {cpu['model']} ({cpu['cores']} cores); "
              f"{len(rows)} frames. Notes: " + "; ".join(notes) + ".\n")
    write_doc(Path(a.doc), tables(rows), header)
    print(json.dumps({"rows": len(rows), "wall_seconds": wall, "json": a.json_out, "doc": a.doc}))
    return 0


if __name__ == "__main__":
    sys.exit(main())

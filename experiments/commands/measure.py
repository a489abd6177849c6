"""`sortfirst measure`: the frame run for real on MPI beside the simulator's prediction on `host`."""
from __future__ import annotations

from .common import add_dataset_args, add_decomp_args, check_decomp_args, output_path

HELP = ("run one sort-first frame for real on P MPI processes and compare every phase with the "
        "simulator's prediction on the host machine (`sortfirst calibrate --host`)")


def add_arguments(p) -> None:
    add_dataset_args(p)
    add_decomp_args(p)
    p.add_argument("--repeat", type=int, default=3, help="timed frames, median reported (default 3)")
    p.add_argument("--mpiexec", default=None, metavar="CMD",
                   help="launcher command (default: the installed MPI's mpiexec); {P} is replaced by P, "
                        "otherwise '-n P' is appended")
    p.add_argument("--machine", default="host", metavar="NAME|FILE.yaml",
                   help="machine to predict with (default host: made by `sortfirst calibrate --host`)")
    p.add_argument("--distribution", default="block", choices=("block", "random"),
                   help="initial distribution of the primitives over the ranks (default block)")
    p.add_argument("--timeout", type=float, default=600.0, help="seconds before the MPI run is aborted (default 600)")
    p.add_argument("--out", default=None, metavar="FILE.csv|FILE.md", help="write the phase table")
    p.add_argument("--oversubscribe", action="store_true",
                   help="allow more ranks than this host's cores, up to 4 per core (without it, -P is at "
                        "most the number of cores; a --mpiexec launcher places ranks itself)")


def write_table(path, result: dict) -> None:
    from .common import atomic_write
    rows = [(ph, result["measured"][ph], result["predicted"][ph], result["error"][ph]) for ph in result["measured"]]
    fmt = lambda e: "" if e is None else f"{e:+.4f}"  # noqa: E731
    if str(path).endswith(".md"):
        text = ("| phase | measured s | predicted s | rel. error |\n|---|---:|---:|---:|\n"
                + "".join(f"| {p} | {m:.6f} | {q:.6f} | {fmt(e)} |\n" for p, m, q, e in rows))
    else:
        text = "phase,measured_s,predicted_s,error\n" + "".join(f"{p},{m:.9g},{q:.9g},{fmt(e)}\n" for p, m, q, e in rows)
    atomic_write(path, lambda tmp: open(tmp, "w").write(text))


# the longest wait for the MPI run: a week (a timeout of 1e300 s or inf overflowed the launcher's
# wait with an OverflowError after the ranks had started)
MAX_TIMEOUT_S = 604800.0


def run(args) -> dict:
    from sortfirst.core.errors import InputError
    from sortfirst.experiments.mpi.measure import Request, measure

    check_decomp_args(args)
    from sortfirst.core.limits import MAX_REPEAT
    if not 1 <= args.repeat <= MAX_REPEAT:
        raise InputError(f"--repeat {args.repeat}: must be in 1..{MAX_REPEAT:,}")
    if not 0 < args.timeout <= MAX_TIMEOUT_S:
        raise InputError(f"--timeout {args.timeout}: must be in (0, {MAX_TIMEOUT_S:g}] seconds")
    from sortfirst.experiments.mpi.launch import check_ranks
    check_ranks(args.P, args.oversubscribe, args.mpiexec)
    out = output_path(args.out, "--out") if args.out else None
    res = measure(Request(args.dataset, str(args.view), args.algorithm, args.P, args.mesh, args.workload,
                          args.repeat, args.width, args.height, args.data_dir, args.seed, args.distribution,
                          args.machine, args.mpiexec, args.timeout, args.oversubscribe))
    if out is not None:
        write_table(out, res)
    return res

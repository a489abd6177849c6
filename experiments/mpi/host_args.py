"""The `--host` options of `sortfirst calibrate` (no heavy imports: the parser is built at start-up)."""
from __future__ import annotations


def add_host_arguments(p) -> None:
    p.add_argument("--host", action="store_true",
                   help="measure this computer instead (MPI ping-pong, the frame's Allreduce and Alltoallv "
                        "against size at P = 2 and 4, every operation cost unscaled, and every kernel a phase "
                        "runs, per kernel) and write the `host` machine (default: the project cache's host.yaml)")
    p.add_argument("--host-dataset", default="bluntfin", metavar="DATASET",
                   help="scene whose kernels are timed for the host costs (default bluntfin)")
    p.add_argument("--host-views", nargs="+", default=None, metavar="VIEW",
                   help="views of --host-dataset whose MPI frames price the kernels and the render "
                        "(default 1 2 4 5: the documented views the validation, on views 0 and 3, does not use)")
    p.add_argument("--host-width", type=int, default=512,
                   help="screen width of the calibration frames in pixels (default 512, as measure's)")
    p.add_argument("--host-height", type=int, default=512,
                   help="screen height of the calibration frames in pixels (default 512, as measure's)")
    p.add_argument("--host-ranks", type=int, default=2, help="MPI ranks of the network benchmark (default 2)")
    p.add_argument("--mpiexec", default=None, metavar="CMD", help="MPI launcher (default: the installed mpiexec)")

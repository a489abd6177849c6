"""One sort-first frame as a real MPI program: what every rank runs.

    mpiexec -n P python -m sortfirst.experiments.mpi.frame SPEC.json OUT.json

SPEC's "algorithm" may be a list: the ranks then run the frames of each in turn (one start-up).

Set-up (not timed, like loading the data): every rank reads the dataset, projects it and builds the
scene (the shared geometry a rank renders its received triangles from), and the decomposition
context. Then the frame, phase by phase, each phase between two barriers and timed with
MPI.Wtime on every rank (a phase's time is the slowest rank's: with a barrier at its start every
rank starts together, so this is the simulator's "last node finishing the previous phase to last
node finishing this one"):

T_BB      each rank creates the bounding boxes of its initial share of the full triangle list (the
          block / random distribution of WorkloadContext.home_for) and culls them;
T_WL      fills its local workload arrays (the algorithm's family: YS/YE, XS/XE, IAH, exact 2D)
          from its own boxes;
T_GS      MPI Allreduce of those arrays (checked against the arrays of all boxes);
T_S       the subdivision, by the algorithm's own code on the summed arrays (replicated on every
          rank; the time its classification of all boxes takes is subtracted, see spy.py);
T_R       classifies its own boxes by the algorithm's classification, packs one 52-byte record
          per (primitive, destination) and migrates them with MPI Alltoallv;
T_render  renders its region from the received triangles with the project's renderer (1 thread);
T_gather  sends its region's pixels to rank 0 (Gatherv), which stitches the frame.

ORB-1D runs in its distributed form instead (orb1d.py): T_WL/T_GS for the root arrays, then per
level the cut (T_S), the test of the held boxes against the two halves (T_R), the exchange with the
partner and the group's new sum (T_S); then, as for every algorithm, the primitives migrate once in
T_R (rectangle classification against the final regions). HCD's recursive
bisection is cheap next to its replicated chain build and runs replicated here.

With P = 1 the frame is T_render of the whole screen only (as the simulator's). Rank 0 finally
renders the sequential image and compares it with the stitched one bit for bit.

Failure injection for tests: SORTFIRST_MPI_FAIL="RANK:PHASE" kills that rank (SIGKILL) when it
enters PHASE; "RANK:PHASE:hang" makes it stop there forever (the launcher's timeout ends the run). Each rank writes its current phase to STATUS_DIR/rank<k> so that the launcher can
name the rank and phase of a failure (with its pid, which the MPI launcher names when it dies).
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import signal
import sys
import time
from pathlib import Path

import numpy as np

from sortfirst.core.workcounts import PHASES as FRAME_PHASES
from sortfirst.core.workcounts import RECORD_WORDS

PHASES = FRAME_PHASES + ("T_gather",)  # the MPI frame gathers the image at the end


class Status:
    """Current phase of this rank in a file, and the injected failure."""

    def __init__(self, folder: str | None, rank: int):
        self.path = Path(folder) / f"rank{rank}" if folder else None
        self.rank = rank
        fail = os.environ.get("SORTFIRST_MPI_FAIL", "")
        r, _, rest = fail.partition(":")
        ph, _, mode = rest.partition(":")
        self.fail_phase = ph if fail and r.strip().isdigit() and int(r) == rank else None
        self.fail_mode = mode or "die"

    def write(self, text: str) -> None:
        if self.path is not None:  # "<pid> <state>": the launcher reports dead pids
            self.path.write_text(f"{os.getpid()} {text}")

    def enter(self, phase: str) -> None:
        self.phase = phase
        self.write(phase)
        if phase == self.fail_phase:
            if self.fail_mode == "hang":
                while True:
                    time.sleep(1)
            os.kill(os.getpid(), signal.SIGKILL)

    def done(self, phase: str) -> None:
        self.write(f"{phase} done")


class WatchedComm:
    """The communicator, noting in the status file when the rank waits inside an MPI call (a rank
    that stops outside one is the one that failed)."""

    def __init__(self, comm, status: Status):
        self._comm, self._status = comm, status

    def __getattr__(self, name):
        attr = getattr(self._comm, name)
        if not callable(attr) or name.startswith("Get_"):
            return attr

        def call(*a, **k):
            phase = getattr(self._status, "phase", "set-up")
            self._status.write(f"{phase} waiting in {name}")
            out = attr(*a, **k)
            self._status.write(phase)
            return out
        return call


def owner_digest(owner: np.ndarray) -> str:
    """sha256 of an owner map: what rank 0 reports, set beside the simulator's decomposition."""
    return hashlib.sha256(np.ascontiguousarray(owner, np.int32).tobytes()).hexdigest()


def array_family(algorithm: str) -> tuple[str, ...]:
    """The workload arrays an algorithm fills locally and sums globally (Table 3)."""
    from sortfirst.algorithms.decompose.registry import get
    a = get(algorithm)
    if a.arrays == "1D":
        return ("rows", "cols") if algorithm == "ORB-1D" else ("rows",)
    return ("iah",) if a.model == "IAH" else ("exact",)


def build_arrays(ctx, family: tuple[str, ...], n: int | None) -> list:
    out = []
    for f in family:
        out.append({"rows": lambda: ctx.rows_1d(), "cols": lambda: ctx.cols_1d(),
                    "iah": lambda: ctx.iah(n), "exact": lambda: ctx.exact_2d(n)}[f]())
    return out


def flatten(arrays: list) -> np.ndarray:
    """Every array of the workload-array objects (not the per-box increments) as one float64 vector."""
    parts = [np.asarray(v, dtype=np.float64).ravel() for v in _array_fields(arrays)]
    return np.concatenate(parts) if parts else np.zeros(0)


def local_fill(boxes: np.ndarray, width: int, height: int, model, family: tuple[str, ...], n: int | None) -> np.ndarray:
    """T_WL of one rank: its workload arrays from its own boxes, as one vector (what it sums)."""
    from sortfirst.algorithms.workload.context import WorkloadContext
    return flatten(build_arrays(WorkloadContext(boxes, width, height, model), family, n))


def pack_records(scene, tri: np.ndarray) -> np.ndarray:
    """One 52-byte record per triangle: its 3 vertices (screen x, y, depth, scalar) and its id."""
    rec = np.empty((tri.size, RECORD_WORDS), dtype=np.float32)
    vid = scene.triangles[tri]
    for c in range(3):
        rec[:, c:12:4] = scene.vertices[vid, c]
    rec[:, 3:12:4] = scene.scalar[vid]
    rec.view(np.int32)[:, 12] = tri
    return rec


def local_migration(scene, rows: np.ndarray, indptr, dest, P: int) -> tuple[np.ndarray, np.ndarray]:
    """T_R's local part on one rank: (records grouped by destination, records per destination)
    from its classification (indptr over `rows`, destinations)."""
    tri = np.repeat(rows, np.diff(indptr))
    order = np.argsort(dest, kind="stable")
    tri, dest = tri[order], np.asarray(dest, np.int64)[order]
    return pack_records(scene, tri), np.bincount(dest, minlength=P).astype(np.int64)


def allreduce_bytes(ctx, algorithm: str, n: int | None) -> int:
    """Bytes of the vector the frame's T_GS sums for `algorithm` (float64, every array entry)."""
    return int(sum(f.size for f in _array_fields(build_arrays(ctx, array_family(algorithm), n)))) * 8


def _array_fields(arrays: list) -> list:
    return [getattr(a, f.name) for a in arrays for f in dataclasses.fields(a)
            if isinstance(getattr(a, f.name), np.ndarray) and f.name != "fill_inc"]


def home_of_full(total: int, P: int, distribution: str, seed: int) -> np.ndarray:
    """(T,) initial rank of every triangle of the full list (WorkloadContext.home_for's rule)."""
    from sortfirst.algorithms.workload.context import initial_home
    return initial_home(np.arange(total, dtype=np.int64), total, P, distribution, seed)


class Rank:
    def __init__(self, spec: dict, comm):
        from sortfirst.algorithms.render.transfer_function import default_path, load
        from sortfirst.algorithms.render.renderer import resolve_for
        from sortfirst.algorithms.scene import datasets
        from sortfirst.algorithms.scene.build import scene_from_arrays, triangles_cached
        from sortfirst.algorithms.scene.views import parse_view, project
        from sortfirst.algorithms.workload.context import WorkloadContext
        from sortfirst.algorithms.workload.model import WorkloadModel
        from .spy import ClassifierSpy

        self.rank, self.P = comm.Get_rank(), comm.Get_size()
        self.spec = spec
        self.status = Status(spec.get("status_dir"), self.rank)
        self.comm = WatchedComm(comm, self.status)
        self.status.write("set-up")
        W, H = int(spec["width"]), int(spec["height"])
        label, az, el = parse_view(str(spec["view"]))
        ds = datasets.load(spec["dataset"], spec.get("data_dir"))
        self.tris_full, self.interior_full = triangles_cached(ds)
        self.screen = project(ds.xyz, az, el, W, H)
        self.scalar, self.name, self.real, self.label = ds.scalar, ds.name, ds.real, label
        self.scene = scene_from_arrays(ds.name, label, self.screen, ds.scalar, self.tris_full,
                                       self.interior_full, W, H, ds.real)
        sc = self.scene
        self.tf = resolve_for(sc, load(default_path(sc.dataset)))
        w = spec.get("weights")
        self.model = WorkloadModel("weighted", 1.0, w["alpha_S"], w["alpha_P"]) if w else WorkloadModel()
        self.ctx = WorkloadContext.from_scene(sc, self.model)  # the scene is W x H
        home = home_of_full(sc.triangles_total, self.P, spec.get("distribution", "block"), int(spec.get("seed", 0)))
        self.own_full = np.flatnonzero(home == self.rank)  # this rank's share of the full list
        self.spy = ClassifierSpy()

    def use(self, algorithm: str) -> None:
        """Set the algorithm of the next frames; builds its arrays of all boxes (not timed), which
        the subdivision of T_S then finds, and against which T_GS's sum is checked."""
        from sortfirst.algorithms.decompose.registry import default_mesh, get
        sc = self.scene
        self.algorithm = algorithm
        self.n = (default_mesh(sc.width, sc.height) if self.spec.get("mesh") is None else int(self.spec["mesh"])) \
            if get(algorithm).uses_mesh else None
        self.family = array_family(algorithm)
        if self.P > 1:
            self.global_vec = flatten(build_arrays(self.ctx, self.family, self.n))

    # ---- helpers -------------------------------------------------------------------------------
    def _phase(self, name: str, times: dict, fn):
        from mpi4py import MPI
        self.comm.Barrier()
        self.status.phase = name
        self.status.enter(name)
        t0, c0 = MPI.Wtime(), time.process_time()
        out = fn()
        times[name] = MPI.Wtime() - t0
        self._cpu(name, c0)
        self.status.done(name)
        return out

    def _cpu(self, name: str, c0: float, minus: float = 0.0) -> None:
        """Add this process's CPU seconds since c0 to phase `name` (beside the wall time: on a
        loaded host the rank is descheduled and MPI.Wtime counts the other jobs' share too)."""
        self.cpu[name] = self.cpu.get(name, 0.0) + time.process_time() - c0 - minus

    def _create_boxes(self):
        """T_BB: boxes of this rank's triangles, culled as the scene is (same code), as scene rows."""
        from sortfirst.algorithms.scene.build import scene_from_arrays
        sc = self.scene
        local = scene_from_arrays(self.name, self.label, self.screen, self.scalar,
                                  self.tris_full[self.own_full], self.interior_full[self.own_full],
                                  sc.width, sc.height, self.real)
        rows = np.searchsorted(sc.source, self.own_full[local.source])
        return rows, local.bboxes

    # ---- the frame -----------------------------------------------------------------------------
    def frame(self) -> tuple[dict, dict, np.ndarray]:
        """One frame: (phase -> seconds on this rank, counts, this rank's region pixels)."""
        from mpi4py import MPI
        from sortfirst.algorithms.decompose.registry import decompose
        from sortfirst.algorithms.render.renderer import render
        sc, P, comm = self.scene, self.P, self.comm
        times: dict = {}
        self.cpu = {}
        counts: dict = {"bbox_created": int(self.own_full.size)}
        if P == 1:
            res = self._phase("T_render", times, lambda: render(sc, self.tf, threads=1, checked=True))
            counts.update(N_T=res.N_T, N_S=res.N_S, N_P=res.N_P, boxes=int(sc.B), sent=[int(sc.B)], received=[int(sc.B)])
            self.owner = np.zeros((sc.height, sc.width), np.int32)
            return times, counts, res.image.reshape(-1, 4)
        rows, boxes = self._phase("T_BB", times, self._create_boxes)
        counts["boxes"] = int(len(rows))

        if self.algorithm == "ORB-1D":  # its own parallel form: the levels exchange box copies
            from sortfirst.algorithms.classify.rectangle import classify_rect_flat
            from sortfirst.algorithms.decompose.common_2d import paint_rects
            from . import orb1d
            rects, held = orb1d.run(self, rows, times, counts)
            self.owner = paint_rects(rects, sc.width, sc.height)
            levels = times.pop("T_R", 0.0)  # the box tests of the levels, timed by orb1d.run

            def migrate_orb():
                # then the primitives migrate once (Table 1, Sec. 7.2): each rank classifies its own
                # boxes against the final regions and sends one record per (primitive, destination)
                indptr, dest, _ = classify_rect_flat(boxes, rects)
                return self._send_records(rows, indptr, dest)
            send_n, recv_n, mine = self._phase("T_R", times, migrate_orb)
            times["T_R"] += levels
            if not np.array_equal(mine, np.sort(held)):
                raise RuntimeError("ORB-1D: the migrated primitives differ from the boxes held after the levels")
            counts.update(sent=send_n.tolist(), received=recv_n.tolist())
            return self._render(times, counts, mine)

        vec = self._phase("T_WL", times, lambda: local_fill(boxes, sc.width, sc.height, self.model, self.family, self.n))
        summed = np.empty_like(vec)
        self._phase("T_GS", times, lambda: comm.Allreduce(vec, summed, op=MPI.SUM))
        scale = max(1.0, float(np.abs(self.global_vec).max()) if self.global_vec.size else 1.0)
        counts["arrays_match"] = bool(np.allclose(summed, self.global_vec, rtol=1e-9, atol=1e-9 * scale))

        def subdivide():
            self.spy.reset()
            t0 = time.perf_counter()
            d = decompose(self.algorithm, self.ctx, P, self.n, seed=int(self.spec.get("seed", 0)),
                          distribution=self.spec.get("distribution", "block"))
            return d, time.perf_counter() - t0 - self.spy.seconds
        comm.Barrier()
        self.status.enter("T_S")
        c0 = time.process_time()
        d, t_s = subdivide()
        times["T_S"] = t_s
        self._cpu("T_S", c0, self.spy.cpu_seconds)
        self.status.done("T_S")
        self.owner = d.owner

        def migrate():
            if self.spy.last is not None:
                indptr, dest = self.spy.replay(rows)
            else:  # an algorithm without a classification call: against its final rectangles
                from sortfirst.algorithms.classify.rectangle import classify_rect_flat
                indptr, dest, _ = classify_rect_flat(boxes, d.rects)
            return self._send_records(rows, indptr, dest)
        send_n, recv_n, mine = self._phase("T_R", times, migrate)
        counts.update(sent=send_n.tolist(), received=recv_n.tolist())
        return self._render(times, counts, mine)

    def _send_records(self, rows: np.ndarray, indptr, dest):
        """T_R's migration: a record per (own primitive, destination) by Alltoallv; returns
        (sent per rank, received per rank, the sorted scene rows this rank now holds)."""
        rec, send_n = local_migration(self.scene, rows, indptr, dest, self.P)
        got = self.alltoallv(rec, send_n)
        return send_n, self.last_recv_counts, np.sort(got)

    def _render(self, times: dict, counts: dict, mine: np.ndarray):
        from sortfirst.algorithms.render import regions as rr
        from sortfirst.algorithms.render.renderer import render
        mask = self.owner == self.rank
        res = self._phase("T_render", times, lambda: render(self.scene, self.tf, region=rr.mask(mask),
                                                            triangles=mine, threads=1, checked=True))
        counts.update(N_T=res.N_T, N_S=res.N_S, N_P=res.N_P)
        return times, counts, res.image[mask]

    def pack(self, tri: np.ndarray) -> np.ndarray:
        return pack_records(self.scene, tri)

    def alltoallv(self, rec: np.ndarray, send_n) -> np.ndarray:
        """Records grouped by destination (send_n[k] for rank k) to every rank by MPI Alltoallv;
        returns the triangle ids received (their counts per source in self.last_recv_counts)."""
        from mpi4py import MPI
        send_n = np.asarray(send_n, np.int64)
        recv_n = np.empty(self.P, dtype=np.int64)
        self.comm.Alltoall(send_n, recv_n)
        recv = np.empty((int(recv_n.sum()), RECORD_WORDS), dtype=np.float32)
        s_, r_ = send_n * RECORD_WORDS, recv_n * RECORD_WORDS
        self.comm.Alltoallv([np.ascontiguousarray(rec), (s_, np.concatenate([[0], np.cumsum(s_)[:-1]])), MPI.FLOAT],
                            [recv, (r_, np.concatenate([[0], np.cumsum(r_)[:-1]])), MPI.FLOAT])
        self.last_recv_counts = recv_n
        return recv.view(np.int32)[:, 12].astype(np.int64)

    def timed(self, name: str, times: dict, fn):
        """A piece of phase `name` between barriers, added to the phase's time (for phases that
        alternate, as ORB-1D's levels do)."""
        from mpi4py import MPI
        self.comm.Barrier()
        self.status.enter(name)
        t0, c0 = MPI.Wtime(), time.process_time()
        out = fn()
        times[name] = times.get(name, 0.0) + MPI.Wtime() - t0
        self._cpu(name, c0)
        self.status.done(name)
        return out

    def gather(self, pixels: np.ndarray, times: dict):
        """T_gather: every rank's region pixels to rank 0, stitched there."""
        from mpi4py import MPI
        sc, P = self.scene, self.P
        if P == 1:
            return pixels.reshape(sc.height, sc.width, 4)
        sizes = np.bincount(self.owner.ravel(), minlength=P)[:P] * 4
        buf = np.empty(int(sizes.sum()), np.float64) if self.rank == 0 else None

        def go():
            self.comm.Gatherv(np.ascontiguousarray(pixels, np.float64).ravel(),
                              [buf, (sizes, np.concatenate([[0], np.cumsum(sizes)[:-1]])), MPI.DOUBLE]
                              if self.rank == 0 else None, root=0)
        self._phase("T_gather", times, go)
        if self.rank != 0:
            return None
        frame = np.zeros((sc.height, sc.width, 4))
        off = 0
        for k in range(P):
            m = self.owner == k
            c = int(m.sum())
            frame[m] = buf[off * 4:(off + c) * 4].reshape(c, 4)
            off += c
        return frame


def main(argv: list[str]) -> int:
    from mpi4py import MPI
    from sortfirst.algorithms.render.renderer import render
    import numba
    numba.set_num_threads(1)
    spec = json.loads(Path(argv[0]).read_text())
    comm = MPI.COMM_WORLD
    r = Rank(spec, comm)
    repeat = int(spec.get("repeat", 1))
    algorithms = spec["algorithm"] if isinstance(spec["algorithm"], list) else [spec["algorithm"]]
    seq = render(r.scene, r.tf, threads=1, checked=True).image if r.rank == 0 else None
    results = []
    for a in algorithms:
        r.use(a)
        runs, frame = [], None
        for i in range(repeat + 1):  # the first frame warms caches and compiled kernels: not reported
            times, counts, pixels = r.frame()
            frame = r.gather(pixels, times)
            times["cpu"] = dict(r.cpu)  # CPU seconds per phase of this rank
            if i > 0:
                runs.append(times)
        r.status.write("reporting")
        every = comm.gather({"times": runs, "counts": counts}, root=0)
        if r.rank == 0:
            results.append({"P": r.P, "algorithm": a, "ranks": every,
                            "image_equal": bool(np.array_equal(frame, seq)),
                            "owner_sha256": owner_digest(r.owner)})
            if spec.get("image_out"):
                np.save(f"{spec['image_out']}.{a}.npy", frame)
    if r.rank == 0:
        out = {"results": results, "mpi_library": " ".join(MPI.Get_library_version().split()[:3])}
        tmp = Path(argv[1]).with_suffix(".tmp")
        tmp.write_text(json.dumps(out))
        os.replace(tmp, argv[1])
    r.status.write("finished")
    comm.Barrier()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

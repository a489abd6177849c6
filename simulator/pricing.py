"""What a frame is and what its work costs: the frame program (the decomposition's work log plus
each node's rendering counts), the frame result, and the pricing of counted work on a machine.
Shared by every network model (simulator/networks.py)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from sortfirst.core.workcounts import Compute, Exchange, GlobalSum, WorkLog
from sortfirst.core.workcounts import RENDER_OPS, WORD_BYTES
from sortfirst.machine_models.spec import Machine

from .networks import DEFAULT_NETWORK



@dataclass
class FrameProgram:
    work: WorkLog                     # decomposition steps for P = work.P processors
    bbox_counts: np.ndarray           # (P,) triangles whose boxes each node creates (T_BB)
    render_counts: np.ndarray         # (P, 3) N_T, N_S, N_P of each node's region
    sequential_counts: np.ndarray     # (3,) N_T, N_S, N_P of the whole scene on one node
    gather_bytes: np.ndarray | None = None  # (P,) sub-image bytes sent to node 0; None = no gather
    label: str = ""
    # (P,) boxes each node keeps after culling its share (T_BB): priced per box only by a machine that
    # prices the "bbox" kernel (the host model); the paper's T_BB is per triangle of the share
    bbox_kept: np.ndarray | None = None

    @property
    def P(self) -> int:
        return self.work.P


@dataclass
class FrameResult:
    P: int
    machine: str
    phases: dict            # phase -> seconds of the consecutive phase (they add up to total)
    total: float
    sequential: float
    render_max: float       # slowest node's T_render
    events: int
    messages: int
    bytes_sent: float
    bytes_received: float
    wall_seconds: float
    timeline: pd.DataFrame  # one row per (node, step)
    node_phases: pd.DataFrame = field(repr=False)  # (P, phases) seconds per node and phase
    node_busy: pd.DataFrame | None = field(default=None, repr=False)  # (P, phases) computation seconds
    node_wait: pd.DataFrame | None = field(default=None, repr=False)  # (P, phases) seconds blocked in receives
    network: str = DEFAULT_NETWORK
    record: tuple | None = field(default=None, repr=False)  # (program, run result, topology) if recorded

    @property
    def phase_max(self) -> dict:
        """Per phase: the longest time any one node spent in it (busy + start-ups + wait)."""
        return {ph: float(self.node_phases[ph].max()) for ph in self.node_phases.columns}

    @property
    def phase_wait(self) -> dict:
        """Per phase: the longest time any one node spent waiting for messages in it."""
        w = self.node_wait if self.node_wait is not None else self.node_phases * 0.0
        return {ph: float(w[ph].max()) for ph in w.columns}

    @property
    def speedup(self) -> float:
        return self.sequential / self.total if self.total > 0 else float("nan")

    @property
    def speedup_render(self) -> float:
        return self.sequential / self.render_max if self.render_max > 0 else float("nan")

    def to_json(self) -> dict:
        """The keys of `sortfirst simulate --json` (docs/cli.md)."""
        return {"phases": {k: float(v) for k, v in self.phases.items()}, "total": self.total,
                "sequential": self.sequential, "speedup": self.speedup,
                "speedup_render": self.speedup_render, "events": self.events,
                "wall_seconds": self.wall_seconds}


def compute_seconds(counts: dict, machine: Machine, P: int, kernel: str = "") -> np.ndarray:
    """Seconds per processor of `counts`, each op at its price (`kernel`'s own price where the
    machine prices kernels and has one)."""
    t = np.zeros(P)
    for op, v in counts.items():
        v = np.asarray(v, dtype=np.float64)
        if v.shape != (P,):
            raise ValueError(f"counts of {op!r}: shape {v.shape}, expected ({P},)")
        if (v < 0).any() or not np.isfinite(v).all():
            raise ValueError(f"counts of {op!r}: must be finite and >= 0")
        t += v * (machine.kernel_cost(kernel, op) if kernel else machine.cost(op))
    return t


def step_seconds(step: Compute, machine: Machine, P: int) -> np.ndarray:
    """Seconds per processor of a Compute step. A machine that prices kernels (the host model)
    prices what the step's kernel did (`kernel_counts`) at that kernel's prices plus its fixed
    cost per call and per box it reads; every other machine the paper's counts at one price per op."""
    if not machine.prices_kernels:
        return compute_seconds(step.counts, machine, P)
    t = compute_seconds(step.kernel_counts(), machine, P, step.kernel) + machine.kernel_call(step.kernel)
    if step.boxes is not None:  # the kernel's cost per box it reads (the paper counts none)
        t = t + np.asarray(step.boxes, dtype=np.float64) * machine.kernel_box(step.kernel)
    return t


def measured_global_sum(step: GlobalSum, machine: Machine, P: int) -> float | None:
    """Seconds of a global sum from the machine's measured Allreduce curve (None: no curve), at the
    bytes the program really sends (`actual_bytes`, else the step's 4-byte words)."""
    group = P if step.group is None else len(step.group)
    nbytes = step.actual_bytes if step.actual_bytes is not None else step.words * WORD_BYTES
    return machine.collective_seconds("allreduce", nbytes, group)


def measured_exchange(nbytes: np.ndarray, machine: Machine) -> float | None:
    """Seconds of an all-to-all from the machine's measured Alltoallv curve (None: no curve), at
    the largest bytes any rank sends or receives ((P, P) bytes, diagonal local)."""
    P = nbytes.shape[0]
    per_rank = float(max(nbytes.sum(axis=1).max(), nbytes.sum(axis=0).max())) if P else 0.0
    return machine.collective_seconds("alltoallv", per_rank, P)


def render_seconds(counts: np.ndarray, machine: Machine) -> np.ndarray:
    c = np.asarray(counts, dtype=np.float64)
    return c @ np.array([machine.cost(op) for op in RENDER_OPS])


def sequential_seconds(counts, machine: Machine) -> float:
    """Time to render the whole scene on one node: alpha_T N_T + alpha_S N_S + alpha_P N_P."""
    return float(render_seconds(np.asarray(counts).reshape(3), machine))


def exchange_bytes(s: Exchange, i: int, P: int) -> np.ndarray:
    """(P, P) bytes of an Exchange step (records x record size; the diagonal stays local)."""
    items = np.asarray(s.items, dtype=np.int64)
    if items.shape != (P, P) or (items < 0).any():
        raise ValueError(f"step {i}: exchange items must be a non-negative ({P},{P}) array")
    b = items * int(s.item_bytes)
    np.fill_diagonal(b, 0)
    return b


def consecutive_phases(step_phase: list[str], step_end: np.ndarray, phase_names: list[str]) -> dict:
    """Phase -> seconds of the paper's consecutive phases. step_end (P, S): when each node finished
    each step (nan: not in it). Step s contributes max(0, E_s - M_{s-1}), E_s = the last node's
    end of step s, M_{s-1} = the last end of any earlier step (0 before the first): the critical
    path through the steps in program order. The contributions add up to the last end (the total)."""
    out = dict.fromkeys(phase_names, 0.0)
    done = 0.0
    ends = np.where(np.isnan(step_end), -np.inf, step_end).max(axis=0) if step_end.size else []
    for ph, e in zip(step_phase, ends):
        if e > done:
            out[ph] = out.get(ph, 0.0) + float(e - done)
            done = float(e)
    return out

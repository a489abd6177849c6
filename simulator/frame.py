"""The sort-first frame program (Section 3 + local rendering), priced on a machine and simulated.

Input (`FrameProgram`): the decomposition's WorkLog (steps tagged T_WL, T_GS, T_S, T_R), the number
of triangles whose bounding boxes each node creates (its initial share: T_BB), each node's true
rendering counts N_T, N_S, N_P of its region (T_render = alpha_T N_T + alpha_S N_S + alpha_P N_P,
Eq. 1), the whole-scene counts on one node (the sequential time), and optionally the bytes of
each node's sub-image for a final gather to node 0 (off by default, as in the paper).

Per node the frame runs: T_BB, then every WorkLog step in order, then T_render, then the gather.
A step's time on a node runs from the moment the node starts it to the moment it finishes it
(computation busy + send start-ups + wait in receives); a node's phase time is the sum over its
steps (`node_phases`, with `node_busy` and `node_wait` beside it).
Reported `phases` are the paper's consecutive phases (`consecutive_phases`): in program order,
each step adds the time from the moment the last node finished everything before it to the moment
the last node finishes it (zero when it ends earlier), and a phase is the sum over its steps. So the
phases add up to `total`, and a node that waits for a slower node's computation charges that wait
to the computation's phase, not to the collective in which it waited.
With P = 1 a single node owns the whole screen: no decomposition is run, only T_render.
"""
from __future__ import annotations

import time

import numpy as np
import pandas as pd

from sortfirst.core.errors import InputError
from sortfirst.core.workcounts import PHASES, AllGather, Compute, Exchange, GlobalSum
from sortfirst.machine_models.spec import Machine
from sortfirst.machine_models.topology import Topology, topology_for

from . import collectives
from .networks import DEFAULT_NETWORK, NETWORKS, get_network
from .node_tables import node_phase_tables
from .pricing import (RENDER_OPS, WORD_BYTES, FrameProgram, FrameResult, consecutive_phases,
                      exchange_bytes, measured_exchange, measured_global_sum, render_seconds, sequential_seconds,
                      step_seconds)
from .program import Program, StepInfo
from .result import RunResult

__all__ = ["DEFAULT_NETWORK", "NETWORKS", "RENDER_OPS", "WORD_BYTES", "FrameProgram", "FrameResult",
           "build_program", "exchange_bytes", "sequential_seconds", "simulate",
           "simulate_frame", "timeline_frame"]

def _compute_step(prog: Program, phase: str, label: str, kind: str, seconds: np.ndarray) -> None:
    prog.begin(phase, label, kind)
    for k in range(prog.P):
        prog.busy(k, seconds[k])
    prog.end()


def build_program(fp: FrameProgram, machine: Machine) -> Program:
    """Translate a frame into per-node actions and messages, priced on `machine`."""
    P = fp.P
    prog = Program(P)
    if P > 1:
        boxes = Compute("T_BB", {"bbox_create": np.asarray(fp.bbox_counts)}, kernel="bbox", boxes=fp.bbox_kept)
        _compute_step(prog, "T_BB", "bounding boxes", "bbox", step_seconds(boxes, machine, P))
        add = machine.cost("sum_add")
        for i, s in enumerate(fp.work.steps):
            label = s.label or f"{type(s).__name__} {i}"
            if s.phase not in PHASES:
                raise ValueError(f"step {i}: unknown phase {s.phase!r}")
            if isinstance(s, Compute):
                _compute_step(prog, s.phase, label, "compute", step_seconds(s, machine, P))
            elif isinstance(s, GlobalSum):
                group = list(range(P)) if s.group is None else [int(g) for g in s.group]
                if any(not 0 <= g < P for g in group) or len(set(group)) != len(group):
                    raise ValueError(f"step {i}: bad global-sum group {group}")
                prog.begin(s.phase, label, "global_sum", group)
                measured = measured_global_sum(s, machine, P)
                if measured is None:
                    collectives.global_sum(prog, group, s.words * WORD_BYTES, s.words * add, machine.global_sum,
                                           machine.global_sum_order)
                else:  # the machine's measured Allreduce: every rank of the group busy for its time
                    for k in group:
                        prog.busy(k, measured)
                prog.end(group)
            elif isinstance(s, Exchange):
                b = exchange_bytes(s, i, P)
                prog.begin(s.phase, label, "exchange")
                measured = measured_exchange(b, machine)
                if measured is None:
                    collectives.exchange(prog, b)
                else:  # the machine's measured Alltoallv
                    for k in range(P):
                        prog.busy(k, measured)
                prog.end()
            elif isinstance(s, AllGather):
                prog.begin(s.phase, label, "all_gather")
                collectives.all_gather(prog, range(P), np.asarray(s.words, dtype=np.int64) * WORD_BYTES)
                prog.end()
            else:
                raise ValueError(f"step {i}: unknown step type {type(s).__name__}")
    rc = np.asarray(fp.render_counts, dtype=np.float64)
    if rc.shape != (P, 3) or (rc < 0).any() or not np.isfinite(rc).all():
        raise ValueError(f"render_counts must be a finite non-negative ({P}, 3) array")
    _compute_step(prog, "T_render", "render", "render", render_seconds(rc, machine))
    if fp.gather_bytes is not None and P > 1:
        prog.begin("T_gather", "gather sub-images", "gather")
        collectives.gather(prog, 0, np.asarray(fp.gather_bytes, dtype=np.int64))
        prog.end()
    return prog


def simulate_frame(program: FrameProgram, machine: Machine, topology: Topology | None = None,
                   model: str = "discrete-event", record: bool = False) -> FrameResult:
    """Simulate one sort-first frame of `program` on `machine` with the network model `model`
    (simulator/networks.py). record: keep what every node and channel did, for the full trace
    (simulator/trace.py; a model that cannot trace leaves `record` None)."""
    t0 = time.perf_counter()
    P = program.P
    if not 1 <= P <= machine.nodes:
        raise InputError(f"-P {P}: machine {machine.name!r} has {machine.nodes} nodes")
    net = get_network(model)
    prog = build_program(program, machine)
    topo = topology if topology is not None else topology_for(machine)
    record = record and net.can_trace
    res = net.evaluate(prog, topo, machine.network.latency_s, machine.network.switch_delay_s, record)
    timeline = timeline_frame(prog.steps, res)
    phase_names = list(PHASES) + (["T_gather"] if any(s.phase == "T_gather" for s in prog.steps) else [])
    node_phases, node_busy, node_wait = _node_tables(prog, res, P, phase_names)
    render = node_phases["T_render"].to_numpy()
    return FrameResult(
        P=P, machine=machine.name,
        phases=consecutive_phases([s.phase for s in prog.steps], res.step_end, phase_names),
        total=float(res.finish.max()), sequential=sequential_seconds(program.sequential_counts, machine),
        render_max=float(render.max()), events=res.events, messages=prog.messages,
        bytes_sent=float(res.bytes_sent.sum()), bytes_received=float(res.bytes_received.sum()),
        wall_seconds=time.perf_counter() - t0, timeline=timeline, node_phases=node_phases,
        node_busy=node_busy, node_wait=node_wait, network=model,
        record=(prog, res, topo) if record else None)


def _node_tables(prog: Program, res: RunResult, P: int, phase_names: list[str]):
    """(P, phases) step, busy and wait tables of the run, from its arrays (the timeline's rows in
    the same order)."""
    node, step = np.nonzero(~np.isnan(res.step_start))
    code = np.array([phase_names.index(s.phase) for s in prog.steps], dtype=np.int64)
    start, end = res.step_start[node, step], res.step_end[node, step]
    values = np.column_stack((end - start, res.step_busy[node, step], res.step_wait[node, step]))
    return node_phase_tables(node, code[step], values, P, phase_names)


def timeline_frame(steps: list[StepInfo], res: RunResult) -> pd.DataFrame:
    """One row per node and step it takes part in, sorted by node then step."""
    node, step = np.nonzero(~np.isnan(res.step_start))  # row-major: already sorted by (node, step)
    s, e = res.step_start[node, step], res.step_end[node, step]
    b = res.step_busy[node, step]
    text = {f: pd.array([getattr(i, f) for i in steps], dtype="str").take(step) for f in ("phase", "label", "kind")}
    return pd.DataFrame({"node": node, "step": step, **text, "start": s, "end": e, "duration": e - s,
                         "busy": b, "comm": np.maximum((e - s) - b, 0.0), "wait": res.step_wait[node, step]})


def simulate(program: FrameProgram, machine: Machine, network: str = DEFAULT_NETWORK,
             topology: Topology | None = None, record: bool = False) -> FrameResult:
    """The frame with the network model `network`, one of `NETWORKS` (simulator/networks.py)."""
    return simulate_frame(program, machine, topology, network, record)

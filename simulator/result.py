"""What a run of a Program returns (engine.py's SimPy models and maxplus.py)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class RunResult:
    step_start: np.ndarray   # (P, S) start of each step on each node (nan: node not in step)
    step_end: np.ndarray     # (P, S)
    step_busy: np.ndarray    # (P, S) seconds of computation inside the step
    step_wait: np.ndarray    # (P, S) seconds blocked in receives inside the step
    arrival: np.ndarray      # (M,) arrival time of every message
    bytes_sent: np.ndarray   # (P,)
    bytes_received: np.ndarray
    events: int
    finish: np.ndarray       # (P,) time each node ends its program
    post: np.ndarray | None = None  # (M,) when each message was posted (after its start-up)
    # with record=True: what each node did, (node, step, what, t0, t1) with what in compute | startup
    # | wait, and when each message used each channel of its route, (message, channel, t0, t1)
    activity: list | None = None
    link_use: list | None = None

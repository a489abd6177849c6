"""One entry point for every decomposition algorithm of the table (sortfirst.algorithms.catalog).

Every algorithm is a function ``fn(ctx, P, mesh, seed=0, **options) -> Decomposition``, imported on
first use.
"""
from __future__ import annotations

import time

import numpy as np

from sortfirst.algorithms.catalog import ALGORITHMS, TABLE1, Algorithm, default_mesh, get, names
from sortfirst.algorithms.workload.context import WorkloadContext
from sortfirst.algorithms.decompose.result import Decomposition
from sortfirst.core.errors import InputError

__all__ = ["ALGORITHMS", "NAMES", "Algorithm", "decompose", "default_mesh", "get", "names"]

NAMES = TABLE1  # the paper's twelve


def decompose(name: str, ctx: WorkloadContext, P: int, mesh: int | None = None, seed: int = 0,
              **options) -> Decomposition:
    """Run algorithm ``name`` for P processors; ``mesh`` n (2D-array algorithms; default
    min(512, W, H); ignored by the 1D-array ones). Bad P / mesh / name raise InputError."""
    alg = get(name)
    if not isinstance(P, (int,)) or isinstance(P, bool) or P < 1:
        raise InputError(f"P={P!r}: the number of processors must be an integer >= 1")
    n = None
    if alg.uses_mesh:
        n = default_mesh(ctx.width, ctx.height) if mesh is None else mesh
        if not isinstance(n, int) or not 1 <= n <= min(ctx.width, ctx.height):
            raise InputError(f"mesh={n!r}: must be an integer in 1..min(W, H) = {min(ctx.width, ctx.height)}")
    if "item_bytes" in options:
        ib = options["item_bytes"]
        if isinstance(ib, bool) or not isinstance(ib, (int, np.integer)) or ib <= 0:
            raise InputError(f"item_bytes={ib!r}: the migrating-primitive record size must be an integer > 0 bytes")
    t0 = time.perf_counter()
    d = alg.function()(ctx, P, n, seed=seed, **options)
    if not isinstance(d, Decomposition):
        raise TypeError(f"algorithm {name!r} returned {type(d).__name__}, not a Decomposition")
    if not d.seconds:
        d.seconds = time.perf_counter() - t0
    d.algorithm = name
    if d.held is None:  # the initial share the run started from: what T_BB keeps per processor
        d.held = np.bincount(ctx.home_for(P, options.get("distribution", "block"), seed), minlength=P)[:P]
    return d

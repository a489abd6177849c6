"""`python -m sortfirst.experiments.warm [--quickstart]`: load numba kernels into numba's on-disk
cache (core/jit_cache.py), compiling the missing ones, so that later commands do not pay the
compilation. Both forms compile in two processes at once. Without options: every kernel of the
package (`make install`, `make test`). `--quickstart`: only those the quick start uses (its
algorithms, network and region counts; `make run`); any other kernel compiles on first use, with
the compile notice.

The kernels are reached through the real code paths, on a tiny synthetic scene: every Table 1
algorithm at P = 2 and 4 with both workload models, the exact and bounding-box region counts,
the renderer (both interpolations, one and two threads), every network model. numba caches a
kernel per argument-type signature, and these paths pass the same types as full-size runs.
"""
from __future__ import annotations

import sys
import time

DATASET = "synthetic:dims=8x8x8,seed=0"
SIZE = 64
MESH = 16


class _Counter:
    """Kernels of this package numba compiles (a cache hit fires no compile event)."""

    def __init__(self):
        self.compiled: list[str] = []

    def install(self):
        from numba.core import event

        counter = self

        class _L(event.Listener):
            def on_start(self, ev):
                pass

            def on_end(self, ev):
                disp = (ev.data or {}).get("dispatcher")
                f = getattr(disp, "py_func", None)
                if f is not None and (f.__module__ or "").startswith("sortfirst."):
                    counter.compiled.append(f"{f.__module__}.{f.__qualname__}")
        self.listener = _L()
        event.register("numba:compile", self.listener)
        return self

    def remove(self):
        from numba.core import event
        event.unregister("numba:compile", self.listener)


# the renderer's region-count modes, one per network model in turn (every_model)
COUNT_MODES = ("exact", "bbox", "full")


def warm_some(algorithms: list[str], network: str | None = None, counts: str = "exact",
              decompose_only: bool = False, every_model: bool = False) -> dict:
    """Load or compile the kernels of `algorithms` at P = 2 and 4 with both workload models: the
    whole pipeline (scene, decomposition, region counts, the network) or, `decompose_only`, the
    scene and the decompositions alone (another process does the rest at the same time).
    `every_model` (with the pipeline): also the renderer (both interpolations, one and two
    threads) and one run through every network model, each with a region-count mode in turn."""
    from sortfirst.core import jit_cache
    t0 = time.perf_counter()
    counter = _Counter().install()
    try:
        if decompose_only:
            from sortfirst import build_scene, decompose
            scene = build_scene(DATASET, 0, SIZE, SIZE)
            for a in algorithms:
                for P in (2, 4):
                    for wl in ("count", "weighted"):
                        decompose(scene, a, P, MESH, workload=wl)
        else:
            from sortfirst.experiments.runs.pipeline import Settings, evaluate_group
            from sortfirst.simulator.networks import DEFAULT_NETWORK
            runs = [{"dataset": DATASET, "view": "0", "algorithm": a, "P": P, "mesh": MESH, "workload": wl,
                     "machine": "auto", "overrides": {}}
                    for a in algorithms for P in (2, 4) for wl in ("count", "weighted")]
            if every_model:
                from sortfirst.algorithms.render.renderer import warm_up
                warm_up()
            evaluate_group(Settings(SIZE, SIZE, network=network, render_counts=counts), runs)
            if every_model:
                from sortfirst.simulator.networks import NETWORKS
                for i, name in enumerate(NETWORKS):
                    evaluate_group(Settings(SIZE, SIZE, network=name, render_counts=COUNT_MODES[i % 3]), runs[:1])
    finally:
        counter.remove()
    return {"seconds": time.perf_counter() - t0, "compiled": counter.compiled,
            "cache_dir": str(jit_cache.cache_dir())}


def quickstart_needs() -> tuple[list[str], str, str]:
    """(algorithms, network, region counts) of the bundled quick-start config."""
    from sortfirst.experiments.configs.config import parse
    from sortfirst.experiments.configs.overrides import bundled_configs
    cfg = parse(bundled_configs()["quickstart"])
    return list(cfg.algorithms), cfg.fidelity["network"], cfg.fidelity["render_counts"]


# decomposition kernels first to the second process: the first also compiles the scene, region
# counts and network kernels every row needs (sets measured by benchmarks/timing/bench_make_run.py;
# with every_model, about 25 s of CPU in the first process against 18 s in the second)
PIPELINE_SHARE = 2


def warm_parallel(algorithms: list[str], network: str, counts: str, every_model: bool = False) -> dict:
    """warm_some in two processes at once: the full pipeline for the first PIPELINE_SHARE
    algorithms (and `every_model`), the decompositions alone for the others;
    {'seconds', 'compiled', 'cache_dir'}."""
    import json
    import subprocess
    t0 = time.perf_counter()
    first, second = algorithms[:PIPELINE_SHARE], algorithms[PIPELINE_SHARE:]
    cmd = [sys.executable, "-m", "sortfirst.experiments.warm", "--json", "--network", network, "--counts", counts]
    procs = [subprocess.Popen(cmd + ["--algorithms", ",".join(part)]
                              + (["--decompose-only"] if i else ["--every-model"] if every_model else []),
                              stdout=subprocess.PIPE, text=True)
             for i, part in enumerate((first, second)) if part]
    compiled: list[str] = []
    for p in procs:
        out, _ = p.communicate()
        if p.returncode != 0:
            raise RuntimeError(f"warming the numba kernels failed (exit {p.returncode})")
        compiled += json.loads(out)["compiled"]
    from sortfirst.core import jit_cache
    return {"seconds": time.perf_counter() - t0, "compiled": compiled, "cache_dir": str(jit_cache.cache_dir())}


def warm() -> dict:
    """Load or compile every kernel of the package, in two processes (warm_parallel): every
    algorithm, the renderer, every network model and region-count mode."""
    from sortfirst.algorithms.catalog import EXTRAS, TABLE1
    from sortfirst.simulator.networks import DEFAULT_NETWORK
    return warm_parallel(list(TABLE1 + EXTRAS), DEFAULT_NETWORK, "exact", every_model=True)


def main(argv: list[str] | None = None) -> int:
    import argparse
    import json
    p = argparse.ArgumentParser(prog="python -m sortfirst.experiments.warm")
    p.add_argument("--quickstart", action="store_true", help="only the quick start's kernels, two processes")
    p.add_argument("--algorithms", default=None, help="comma-separated: only these algorithms' paths")
    p.add_argument("--network", default=None, help="default: the default network model")
    p.add_argument("--counts", default="exact")
    p.add_argument("--decompose-only", action="store_true")
    p.add_argument("--every-model", action="store_true", help="also the renderer and every network model")
    p.add_argument("--json", action="store_true", help="the result as JSON on stdout")
    a = p.parse_args(argv)
    from sortfirst.experiments.runs import compile_notice
    compile_notice.install(quiet=a.json)
    if a.quickstart:
        r = warm_parallel(*quickstart_needs())
    elif a.algorithms:
        r = warm_some(a.algorithms.split(","), a.network, a.counts, a.decompose_only, a.every_model)
    else:
        r = warm()
    if a.json:
        print(json.dumps(r))
        return 0
    n = len(set(r["compiled"]))
    what = f"compiled {n} kernels" if n else "all kernels already cached"
    print(f"sortfirst: numba kernels ready ({what}; {r['seconds']:.1f} s; cache {r['cache_dir']})",
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())

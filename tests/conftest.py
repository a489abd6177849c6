"""Shared fixtures: where the real data is, a CLI runner, and a skip for tests that need the data.

With SORTFIRST_REQUIRE_DATA=1 (set by .ci/run) a test skipped because a real dataset is missing
fails instead: in CI a missing dataset must not pass silently.
"""
from __future__ import annotations

import json
import os

import pytest

from helpers.data import (DATA_SKIP_TAG, pytest_runtest_makereport, real_data_available,  # noqa: F401
                          requires_bluntfin, requires_loxpost, skip_without_data)


@pytest.fixture(autouse=True)
def _isolated_cache(tmp_path_factory, monkeypatch):
    """Every test session writes its triangle cache to a temporary folder, never the repo."""
    monkeypatch.setenv("SORTFIRST_CACHE", str(tmp_path_factory.getbasetemp() / "cache"))


@pytest.fixture
def cli(capsys):
    """Run the CLI in-process: returns (exit code, parsed JSON or stdout text, stderr)."""
    from sortfirst.experiments.cli import main

    def run(*argv: str, as_json: bool = True):
        args = list(argv) + (["--json"] if as_json else [])
        code = main(args)
        out, err = capsys.readouterr()
        if as_json and code == 0:
            return code, json.loads(out), err
        return code, out, err
    return run


# ---- hypothesis: a fixed, printed seed profile by default; a random one on demand --------------
# `make test` and CI are deterministic (derandomize: examples derived from each test's source);
# SORTFIRST_HYPOTHESIS=random draws new examples (the seed is printed on failure to reproduce it).
import os as _os

from hypothesis import settings as _hsettings

_hsettings.register_profile("ci", derandomize=True, print_blob=True)
_hsettings.register_profile("random", derandomize=False, print_blob=True)
_HYPOTHESIS_PROFILE = "random" if _os.environ.get("SORTFIRST_HYPOTHESIS") == "random" else "ci"
_hsettings.load_profile(_HYPOTHESIS_PROFILE)


# ---- the order files are dealt to the xdist workers (make test: --dist loadfile --no-loadscope-reorder) --
# A file's tests run on one worker, and xdist deals the files out in collection order: the files of
# tens of seconds go first (longest first; their times are in docs/architecture.md), so that the
# short ones fill in behind them and the workers finish together, not one running a long file
# alone at the end. The other files follow with the most tests first (xdist's own reorder).
RUN_FIRST = ("tests/mpi/test_mpi.py", "tests/test_smoke.py", "tests/experiments/test_run_kill.py",
             "tests/experiments/test_hostile_budget.py", "tests/experiments/test_runner.py",
             "tests/test_wheel.py", "tests/experiments/test_paper_regression.py",
             "tests/experiments/test_sweep_cache.py", "tests/simulator/test_maxplus.py",
             "tests/decompose/test_jagged.py", "tests/experiments/test_snapshots.py")


def pytest_collection_modifyitems(session, config, items):
    files: dict[str, list] = {}
    for item in items:
        files.setdefault(item.nodeid.split("::", 1)[0], []).append(item)
    rank = {f: i for i, f in enumerate(RUN_FIRST)}
    order = sorted(files, key=lambda f: (rank.get(f, len(rank)), -len(files[f]) if f not in rank else 0))
    items[:] = [item for f in order for item in files[f]]


def pytest_report_header(config):
    return (f"hypothesis profile: {_HYPOTHESIS_PROFILE} "
            f"(derandomize={_HYPOTHESIS_PROFILE == 'ci'}; SORTFIRST_HYPOTHESIS=random for random examples)")


def pytest_terminal_summary(terminalreporter):
    terminalreporter.write_line(pytest_report_header(None))

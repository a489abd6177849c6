"""The package at the commit before the sweep and first-call work, for back-to-back benchmarks:
`git archive` of BEFORE into DIR/sortfirst, imported through PYTHONPATH by the same interpreter."""
from __future__ import annotations

import argparse
import subprocess
import tempfile
from pathlib import Path

BEFORE = "4cb4449"
ROOT = Path(__file__).resolve().parents[2]


def before_copy(path: str | None = None, commit: str = BEFORE) -> str:
    """DIR holding sortfirst/ at `commit` (default BEFORE; made in a temporary folder when `path`
    is None)."""
    d = Path(path) if path else Path(tempfile.mkdtemp(prefix="sortfirst-before-"))
    pkg = d / "sortfirst"
    if not (pkg / "__init__.py").is_file():
        pkg.mkdir(parents=True, exist_ok=True)
        archive = subprocess.run(["git", "archive", commit], cwd=ROOT, check=True, capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(pkg)], input=archive, check=True)
    return str(d)


def before_after_args(repeat: int, smoke_help: str) -> argparse.Namespace:
    """The options of every before/after script: --before DIR (default: a git archive of BEFORE),
    --repeat N and --smoke (tiny, after only)."""
    ap = argparse.ArgumentParser()
    ap.add_argument("--before", default=None, help="the before package's folder (default: git archive of it)")
    ap.add_argument("--repeat", type=int, default=repeat)
    ap.add_argument("--smoke", action="store_true", help=smoke_help)
    return ap.parse_args()

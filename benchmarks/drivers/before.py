"""The package at the commit before the sweep and first-call work, for back-to-back benchmarks:
`git archive` of BEFORE into DIR/sortfirst, imported through PYTHONPATH by the same interpreter."""
from __future__ import annotations

import subprocess
import tempfile
from pathlib import Path

BEFORE = "4cb4449"
ROOT = Path(__file__).resolve().parents[2]


def before_copy(path: str | None = None) -> str:
    """DIR holding sortfirst/ at BEFORE (made in a temporary folder when `path` is None)."""
    d = Path(path) if path else Path(tempfile.mkdtemp(prefix="sortfirst-before-"))
    pkg = d / "sortfirst"
    if not (pkg / "__init__.py").is_file():
        pkg.mkdir(parents=True, exist_ok=True)
        archive = subprocess.run(["git", "archive", BEFORE], cwd=ROOT, check=True, capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(pkg)], input=archive, check=True)
    return str(d)

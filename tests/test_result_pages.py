"""Generated result pages say what made them and never where: commit, date and load of every result,
stale when the package's code is not the code that made it, no absolute path of any machine."""
from __future__ import annotations

import re
import runpy
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REPORT = runpy.run_path(str(ROOT / "benchmarks" / "generators" / "report.py"))


def test_clean_drops_absolute_paths_and_keeps_fractions_and_units():
    clean = REPORT["clean"]
    text = (f"python {ROOT}/benchmarks/x.py --before /work/perf/group_before --work /tmp/a/b.json "
            "(P-1)/P n^2 at 20 MB/s, see https://example.org/a/b")
    assert clean(text) == ("python benchmarks/x.py --before group_before --work b.json "
                           "(P-1)/P n^2 at 20 MB/s, see https://example.org/a/b")


def test_a_result_made_by_other_code_is_marked_stale():
    line = REPORT["provenance_line"]
    doc = {"commit": "abc1234", "load_average": "0.50 0.40 0.30", "code_digest": "1" * 16}
    assert "Stale" not in line(doc, "1" * 16) and "abc1234" in line(doc, "1" * 16) and "0.50" in line(doc, "1" * 16)
    assert "**Stale**" in line(doc, "2" * 16)
    assert "not recorded" in line({}, "2" * 16)


def test_a_written_result_has_every_key_and_its_command_and_reads_back(tmp_path):
    path = tmp_path / "sub" / "r.json"
    doc = REPORT["write_result"](path, "benchmarks/validation/x.py", ["--frames", "3", "a b"], "T", ["c", "d"],
                                 [[1, 2.5]], ["n"], (0.5, 0.25, 0.125))
    back = REPORT["load"](path)
    assert back == doc and set(REPORT["KEYS"]) <= set(back)
    assert back["command"] == "python benchmarks/validation/x.py --frames 3 'a b'"
    assert back["notes"][0] == "n" and back["notes"][1].startswith("load average (1, 5, 15 min) at the start 0.5, 0.2, 0.1")
    assert back["rows"] == [[1, 2.5]] and back["date"].endswith("+00:00")


def test_the_code_digest_follows_the_code(tmp_path):
    from sortfirst.experiments.runs.provenance import CODE_FOLDERS, code_digest
    for f in CODE_FOLDERS:
        (tmp_path / f).mkdir()
    (tmp_path / "core" / "a.py").write_text("x = 1\n")
    before = code_digest(tmp_path)
    (tmp_path / "core" / "notes.txt").write_text("not code")
    assert code_digest(tmp_path) == before
    (tmp_path / "core" / "a.py").write_text("x = 2\n")
    assert code_digest(tmp_path) != before


def test_no_committed_result_names_a_path_of_this_machine():
    pattern = re.compile(r"(?<![\w.~/:)\]])/(?:work|tmp|home|root|Users)/[\w.+@-]+")
    found = [str(p.relative_to(ROOT)) for folder in ("docs", "benchmarks/results")
             for p in sorted((ROOT / folder).rglob("*")) if p.suffix in (".md", ".json")
             and pattern.search(p.read_text())]
    assert found == []

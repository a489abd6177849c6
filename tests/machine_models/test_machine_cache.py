"""load_machine's per-process cache: an edited file is read again, callers never share mutable
state, and a cached machine equals a freshly validated one."""
from __future__ import annotations

import pytest

from sortfirst.machine_models import spec


def _fresh(ref, overrides=None):
    data, source = spec._resolve(ref)
    return spec.validate(spec._apply_overrides(data, overrides), source)


@pytest.mark.parametrize("ref", ["parsytec-cc", "parsytec-cc-64", "ideal"])
@pytest.mark.parametrize("overrides", [None, {"bandwidth_MBps": 5.0}, {"latency_s": 0.001, "primitive_bytes": 32}])
def test_cached_equals_fresh(ref, overrides):
    a = spec.load_machine(ref, overrides)
    b = spec.load_machine(ref, overrides)
    f = _fresh(ref, overrides)
    for m in (a, b):
        assert m == f and dict(m.raw) == dict(f.raw) and dict(m.calibration) == dict(f.calibration)


def test_callers_cannot_mutate_the_cached_machine():
    a = spec.load_machine("parsytec-cc")
    with pytest.raises(TypeError):
        a.costs["render_triangle"] = 1.0  # read-only mapping
    a.raw["network"]["bandwidth_MBps"] = -1  # nested: the caller's own copy
    a.raw["assumptions"].append("mutated")
    b = spec.load_machine("parsytec-cc")
    assert b.raw["network"]["bandwidth_MBps"] != -1 and "mutated" not in b.raw["assumptions"]
    assert b.raw is not a.raw


def test_an_edited_file_is_read_again(tmp_path):
    base = tmp_path / "m.yaml"
    child = tmp_path / "c.yaml"
    base.write_text("extends: parsytec-cc\nname: m\nnetwork: {bandwidth_MBps: 7}\n")
    child.write_text("extends: m.yaml\nname: c\n")
    hits = spec.cache_stats()["machine_hits"]
    assert spec.load_machine(str(child)).network.bandwidth_MBps == 7.0
    assert spec.load_machine(str(child)).network.bandwidth_MBps == 7.0
    assert spec.cache_stats()["machine_hits"] == hits + 1
    base.write_text("extends: parsytec-cc\nname: m\nnetwork: {bandwidth_MBps: 9}\n")  # the parent changes
    assert spec.load_machine(str(child)).network.bandwidth_MBps == 9.0
    assert spec.load_machine(str(child), {"bandwidth_MBps": 3}).network.bandwidth_MBps == 3.0


def test_a_bad_file_is_not_cached(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("extends: parsytec-cc\nname: bad\nnodes: 0\n")
    with pytest.raises(spec.InputError):
        spec.load_machine(str(p))
    p.write_text("extends: parsytec-cc\nname: bad\n")
    assert spec.load_machine(str(p)).name == "bad"

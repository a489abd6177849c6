"""The host model's pricing: the measured collective curves and the per-kernel prices.

A machine with `collective_curves:` prices a global sum and an all-to-all at the measured time of
the Allreduce / Alltoallv at that size and rank count (exactly, at the measured points); a machine
with `kernels:` prices a Compute step at its kernel's call cost plus the kernel's counts at the
kernel's prices, and a machine without either (the CC) prices the paper's counts as before."""
import numpy as np
import pytest

from sortfirst.core.workcounts import WorkLog
from sortfirst.machine_models.spec import load_machine, validate
from sortfirst.simulator.frame import FrameProgram, simulate_frame
from sortfirst.simulator.pricing import compute_seconds, step_seconds

ALLREDUCE = {2: [[8, 1e-5], [1024, 2e-5], [1048576, 3e-3]], 4: [[8, 3e-5], [1048576, 9e-3]]}
ALLTOALLV = {2: [[52, 2e-5], [52000, 1e-4], [5200000, 8e-3]]}


def _machine(**extra):
    d = load_machine("ideal").to_dict()
    d.pop("source")
    d["network"] = {k: v for k, v in d["network"].items() if v is not None}
    d["nodes"] = 4
    d.update(extra)
    return validate(d, "test")


def _frame(work, P):
    return FrameProgram(work, np.zeros(P, np.int64), np.zeros((P, 3)), np.zeros(3))


@pytest.mark.parametrize("P", [2, 4])
def test_global_sum_costs_the_measured_allreduce_at_every_measured_point(P):
    m = _machine(collective_curves={"allreduce": ALLREDUCE})
    for nbytes, seconds in ALLREDUCE[P]:
        w = WorkLog(P)
        w.global_sum("T_GS", nbytes // 4)
        assert simulate_frame(_frame(w, P), m).phases["T_GS"] == pytest.approx(seconds, rel=1e-12)


def test_global_sum_uses_the_bytes_the_program_sends_and_interpolates():
    m = _machine(collective_curves={"allreduce": ALLREDUCE})
    w = WorkLog(2)
    w.global_sum("T_GS", 1)
    w.steps[-1].actual_bytes = 1024
    assert simulate_frame(_frame(w, 2), m).phases["T_GS"] == pytest.approx(2e-5)
    assert m.collective_seconds("allreduce", (1024 + 1048576) / 2, 2) == pytest.approx((2e-5 + 3e-3) / 2)
    assert m.collective_seconds("allreduce", 2 * 1048576, 2) == pytest.approx(3e-3 + (3e-3 - 2e-5) * 1048576 / (1048576 - 1024))
    assert m.collective_seconds("allreduce", 0, 2) == pytest.approx(1e-5)
    assert m.collective_seconds("alltoallv", 10, 2) is None


def test_exchange_costs_the_measured_alltoallv_at_every_measured_point():
    m = _machine(collective_curves={"alltoallv": ALLTOALLV}, program={"primitive_bytes": 52})
    for nbytes, seconds in ALLTOALLV[2]:
        w = WorkLog(2)
        items = np.array([[0, nbytes // 52], [nbytes // 52, 5]])
        w.exchange("T_R", items, 52)
        assert simulate_frame(_frame(w, 2), m).phases["T_R"] == pytest.approx(seconds, rel=1e-12)


def test_kernel_prices_apply_to_the_kernel_counts_only_on_a_kernel_machine():
    w = WorkLog(2)
    w.compute("T_R", "classify", kernel="classify:mesh", actual={"table_lookup": [3, 4]},
              table_lookup=[30, 40], buffer_copy=[5, 6])
    step = w.steps[0]
    cc = load_machine("parsytec-cc")
    # the CC prices the paper's counts, exactly as before kernels existed
    assert np.array_equal(step_seconds(step, cc, 2), compute_seconds(step.counts, cc, 2))
    host = _machine(kernels={"classify:mesh": {"call": 1e-3, "table_lookup": 2e-6}})
    want = 1e-3 + np.array([3, 4]) * 2e-6 + np.array([5, 6]) * host.cost("buffer_copy")
    assert step_seconds(step, host, 2) == pytest.approx(want, rel=1e-12)


def test_t_bb_is_per_triangle_of_the_share_and_on_a_kernel_machine_per_box_kept():
    """T_BB per node: the CC (no kernels) and a host file without the "bbox" kernel price
    bbox_create x triangles of the share; a machine pricing "bbox" adds its call and its price per
    box kept after culling (closed form)."""
    share, kept = np.array([500, 400]), np.array([300, 0])
    fp = FrameProgram(WorkLog(2), share, np.zeros((2, 3)), np.zeros(3), bbox_kept=kept)
    for m in (load_machine("parsytec-cc"), _machine(kernels={"fill:rows": {"call": 1.0}})):
        got = simulate_frame(fp, m).node_phases["T_BB"].to_numpy()
        assert np.array_equal(got, share * m.cost("bbox_create"))
    host = _machine(kernels={"bbox": {"call": 2e-4, "bbox_create": 3e-8, "box": 2e-7}})
    got = simulate_frame(fp, host).node_phases["T_BB"].to_numpy()
    assert got == pytest.approx(2e-4 + share * 3e-8 + kept * 2e-7, rel=1e-12)


def test_bad_kernel_or_curve_fields_are_named():
    from sortfirst.core.errors import InputError
    with pytest.raises(InputError, match="kernels.fill:nothing"):
        _machine(kernels={"fill:nothing": {"call": 1.0}})
    with pytest.raises(InputError, match="kernels.fill:iah.jump"):
        _machine(kernels={"fill:iah": {"jump": 1.0}})
    with pytest.raises(InputError, match="collective_curves.allreduce.2"):
        _machine(collective_curves={"allreduce": {2: [[10, 1.0], [5, 2.0]]}})

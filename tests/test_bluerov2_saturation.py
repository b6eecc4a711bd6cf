"""The one rule of a thruster at its limit (saturated_share), on every path that needs it.

The shares are counted by hand from force arrays made for the purpose: each thruster
against its own box (forward and reverse apart, as the T200's 5.25 and 4.1 kgf), a failed
thruster never counted, a force exactly on its limit counted and one just inside not.
The allocation's own outputs are checked against the wrench that needs them (the
pseudo-inverse splits a pure heave force equally over the four vertical thrusters,
tests/test_bluerov2.py). The audit (batch engine) and vehicle_bounds (python-control's
path) read the same rule from the same run's commands.
"""

import numpy as np
import pytest

import rovctl
from rovctl.analysis import vehicle_bounds
from rovctl.blocks.vehicles import (
    COORDINATES,
    SATURATION_RTOL,
    T200_FORWARD_N,
    T200_REVERSE_N,
    ThrusterAllocation,
    saturated_share,
    vehicle_controller,
    vehicle_loop,
)
from rovctl.studies import vehicle_audit


def test_each_thruster_against_its_own_asymmetric_box():
    f_min, f_max = [-4.0, -3.0], [6.0, 5.0]
    forces = [
        # T1 at its forward limit, at its reverse limit, 4 N forward (= its reverse
        # limit's size, not a limit forward), just inside; T2 at both its limits
        [6.0, -4.0, 4.0, 5.9, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 5.0, -3.0, -2.9],
    ]
    assert saturated_share(forces, f_min, f_max) == pytest.approx(4 / 7, rel=1e-15)
    # the same forces against one symmetric box count other samples: the rule is per end
    assert saturated_share(forces, -4.0, 4.0) == pytest.approx(5 / 7, rel=1e-15)


def test_exactly_at_the_limit_counts_and_just_below_does_not():
    assert SATURATION_RTOL == 1e-9
    tol = SATURATION_RTOL * 10.0  # 1e-8 N of a 10 N limit
    f = [[10.0, 10.0 - 0.1 * tol, 10.0 - 10.0 * tol, -10.0, -10.0 + 10.0 * tol, 11.0]]
    # at the limit, within the tolerance, beyond the limit (the rule counts "at or over")
    assert saturated_share(f, -10.0, 10.0) == pytest.approx(4 / 6, rel=1e-15)
    assert saturated_share([[10.0 - 10.0 * tol]], -10.0, 10.0) == 0.0


def test_a_failed_thruster_never_counts():
    failed = [False, False, True]
    idle = [[1.0, 2.0], [0.0, 0.0], [0.0, 0.0]]
    # its box (0, 0) is not read: its command 0 is not "at the limit 0"
    assert saturated_share(idle, [-5, -5, 0], [5, 5, 0], failed=failed) == 0.0
    with pytest.raises(ValueError, match=r"f_min must be < f_max.*thruster 3"):
        saturated_share(idle, [-5, -5, 0], [5, 5, 0])
    # a failed thruster's force on a limit is not counted; unmasked it is
    forces = [[1.0, 2.0], [0.0, 0.0], [0.0, 5.0]]
    assert saturated_share(forces, -5.0, 5.0, failed=failed) == 0.0
    assert saturated_share(forces, -5.0, 5.0) == 0.5


def test_a_batch_gives_one_share_per_run():
    # (2 thrusters, 3 runs, 4 samples), box (-1, 1)
    f = np.zeros((2, 3, 4))
    f[0, 0, :] = 1.0  # run 0: T1 at its limit throughout
    f[1, 1, 2] = -1.0  # run 1: T2 at its reverse limit in one sample
    np.testing.assert_array_equal(saturated_share(f, -1.0, 1.0), [1.0, 0.25, 0.0])
    assert isinstance(saturated_share(f[:, 0], -1.0, 1.0), float)


def test_the_allocation_applies_its_own_limits_and_failures():
    # pure heave up, -180 N: 45 N per vertical thruster by the pseudo-inverse; within
    # the T200's 51.5 N forward, over its 40.2 N reverse
    t200 = ThrusterAllocation(f_min=-T200_REVERSE_N, f_max=T200_FORWARD_N)
    up = t200([0.0, 0.0, -180.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(up[4:], 45.0, rtol=1e-9)
    # 180 N down asks -45 N of each, beyond the reverse limit: the box binds
    down = t200([0.0, 0.0, 180.0, 0.0, 0.0, 0.0])
    assert np.all(down[4:] == -T200_REVERSE_N)
    cmds = np.stack([up, down, up], axis=1)
    assert t200.saturated_share(cmds) == pytest.approx(1 / 3, rel=1e-15)
    assert saturated_share(cmds, -T200_REVERSE_N, T200_REVERSE_N) == 1.0  # symmetric: wrong
    one_out = ThrusterAllocation(failed=[False] * 4 + [True] + [False] * 3)
    f = np.zeros((8, 2))
    f[4, 0] = T200_REVERSE_N  # the failed T5's entry is not read
    assert one_out.saturated_share(f) == 0.0


@pytest.mark.parametrize(
    ("forces", "kwargs", "match"),
    [
        (
            np.zeros((3, 4)),
            {"f_min": [-1.0, -1.0], "f_max": 1.0},
            "f_min must be a number or have 3",
        ),
        (
            np.zeros((3, 4)),
            {"f_min": -1.0, "f_max": [1.0] * 4},
            "f_max must be a number or have 3",
        ),
        (np.zeros((3, 4)), {"f_min": -1.0, "f_max": 1.0, "failed": [True]}, "failed must be"),
        (np.zeros(4), {"f_min": -1.0, "f_max": 1.0}, "forces must have shape"),
        ([[0.0, np.nan]], {"f_min": -1.0, "f_max": 1.0}, "forces must be finite"),
        (np.zeros((1, 4)), {"f_min": 1.0, "f_max": 1.0}, "f_min must be < f_max"),
        (np.zeros((1, 4)), {"f_min": 2.0, "f_max": -1.0}, "f_min must be < f_max"),
    ],
)
def test_bad_input_is_refused_by_name(forces, kwargs, match):
    with pytest.raises(ValueError, match=match):
        saturated_share(forces, **kwargs)


def test_vehicle_bounds_with_the_allocation_gives_the_audits_share():
    # one run 0.4 m deep, the T200's asymmetric box and T1 failed: the audit (batch
    # engine) and vehicle_bounds on python-control's run of the same loop, draws and
    # step read the same commands by the same rule; the symmetric f_max shortcut at the
    # reverse limit also counts the forward forces between 40.2 and 51.5 N
    alloc = ThrusterAllocation(
        f_min=-T200_REVERSE_N, f_max=T200_FORWARD_N, failed=[True] + [False] * 7
    )
    pose = {f"vehicle_{c}": (0.0, 0.0) for c in COORDINATES} | {"vehicle_z": (0.4, 0.4)}
    opts = {"t_final": 0.3, "dt": 1e-2}
    audit = vehicle_audit("ftsmc", 1, 3, ranges=pose, allocation=alloc, decimate=1, **opts)
    run = audit.runs[0]
    ctrl = vehicle_controller("ftsmc", warn=False)
    x0 = {k: v for k, v in run["drawn"].items() if "." not in k}
    params = {k: v for k, v in run["drawn"].items() if "." in k}
    res = rovctl.simulate(vehicle_loop(ctrl, allocation=alloc), x0=x0, params=params, **opts)
    report = vehicle_bounds(res, ctrl.design, ctrl.params, allocation=alloc)
    share = run["dofs"]["surge"]["saturated"]
    assert 0.0 < share < 1.0
    for r in report:
        assert r.saturated == share
        assert not any(b.applicable for b in r.bounds.values())
    symmetric = vehicle_bounds(res, ctrl.design, ctrl.params, f_max=T200_REVERSE_N)
    assert symmetric[0].saturated > share
    with pytest.raises(ValueError, match="not both"):
        vehicle_bounds(res, ctrl.design, ctrl.params, allocation=alloc, f_max=40.0)
    with pytest.raises(TypeError, match="ThrusterAllocation"):
        vehicle_bounds(res, ctrl.design, ctrl.params, allocation="T200")
    four = ThrusterAllocation(np.eye(6)[:, :4] + np.eye(6)[:, 2:6])
    with pytest.raises(ValueError, match="allocation has 4 thrusters, the response 8"):
        vehicle_bounds(res, ctrl.design, ctrl.params, allocation=four)

"""The thrust allocation's bounded step (rovctl.core.box_qp), checked by exact arithmetic.

The reference is independent of the solver and of SciPy: for the active set of a
solution, the free forces are solved in rational arithmetic (``fractions.Fraction``, the
floats of B, tau and the box taken exactly) and the Karush-Kuhn-Tucker conditions are
checked exactly (the gradient's sign at each bound, the free forces inside the box): a
point that passes is the unique optimum of the strictly convex problem. SciPy's BVLS is
compared too: it gives the same wrench, and the same forces wherever it is itself at the
exact optimum (it can leave a null vector of B tens of newtons off, module text of
rovctl.core.box_qp).
"""

import itertools
from fractions import Fraction

import numpy as np
import pytest
from scipy.optimize import lsq_linear

from rovctl.blocks.vehicles import (
    ALLOCATION_REGULARISATION,
    T200_REVERSE_N,
    ThrusterAllocation,
    thrust_allocator,
    thruster_lag,
)
from rovctl.core.backend import ARRAY, SCALAR
from rovctl.core.box_qp import BoxLeastSquares

MU = ALLOCATION_REGULARISATION
L = T200_REVERSE_N
# healthy; a horizontal or a vertical failed (each leaves one exact null vector); two
# failed: a horizontal and a vertical (none left), two horizontals
LAYOUTS = [[], [0], [4], [1, 5], [0, 1]]


def _exact_optimum(b, tau, f, lo, hi):
    """Return (the exact optimum for f's active set as floats, whether it is certified)."""
    p, n = b.shape
    B = [[Fraction(float(v)) for v in row] for row in b]
    t = [Fraction(float(v)) for v in tau]
    mu2 = Fraction(MU) ** 2
    x = [None] * n
    for i in range(n):
        if f[i] <= lo[i]:
            x[i] = Fraction(float(lo[i]))
        elif f[i] >= hi[i]:
            x[i] = Fraction(float(hi[i]))
    free = [i for i in range(n) if x[i] is None]
    r = [t[a] - sum(B[a][j] * x[j] for j in range(n) if x[j] is not None) for a in range(p)]
    k = len(free)
    rows = [
        [sum(B[a][i] * B[a][j] for a in range(p)) + (mu2 if i == j else 0) for j in free]
        + [sum(B[a][i] * r[a] for a in range(p))]
        for i in free
    ]
    for c in range(k):  # Gauss-Jordan, exact
        rows[c] = [v / rows[c][c] for v in rows[c]]
        for i in range(k):
            if i != c and rows[i][c]:
                q = rows[i][c]
                rows[i] = [a - q * e for a, e in zip(rows[i], rows[c], strict=True)]
    for i, j in enumerate(free):
        x[j] = rows[i][k]
    res = [sum(B[a][j] * x[j] for j in range(n)) - t[a] for a in range(p)]
    grad = [sum(B[a][i] * res[a] for a in range(p)) + mu2 * x[i] for i in range(n)]
    ok = all(
        grad[i] >= 0
        if f[i] <= lo[i]
        else grad[i] <= 0
        if f[i] >= hi[i]
        else Fraction(float(lo[i])) <= x[i] <= Fraction(float(hi[i]))
        for i in range(n)
    )
    return np.array([float(v) for v in x]), ok


def _wrenches(rng, alloc, k):
    """k wrenches: half the box can give (f* inside), half up to four times beyond it."""
    f_star = rng.uniform(-1.0, 1.0, size=(8, k // 2)) * L
    f_star[alloc.failed] = 0.0
    far = rng.normal(size=(6, k - k // 2)) * np.array([100, 100, 150, 15, 15, 20])[:, None]
    return np.hstack([alloc.matrix @ f_star, far * rng.uniform(0.05, 4.0, k - k // 2)])


@pytest.mark.parametrize("failed", LAYOUTS)
def test_bounded_forces_are_the_exact_optimum(failed):
    mask = [i in failed for i in range(8)]
    alloc = ThrusterAllocation(failed=mask)
    h = ~alloc.failed
    b = alloc.matrix[:, h]
    lo, hi = alloc.f_min[h], alloc.f_max[h]
    rng = np.random.default_rng(100 + len(failed) + sum(failed))
    tau = _wrenches(rng, alloc, 160)
    f = alloc(tau)
    np.testing.assert_array_equal(f[alloc.failed], 0.0)
    assert np.all(f >= alloc.f_min[:, None]) and np.all(f <= alloc.f_max[:, None])
    sat = np.any(
        (alloc.pinv @ tau < alloc.f_min[:, None]) | (alloc.pinv @ tau > alloc.f_max[:, None]),
        axis=0,
    )
    assert 40 <= sat.sum() <= 150  # both cases are exercised
    worst_exact, agree = 0.0, 0
    a = np.vstack([b, MU * np.eye(b.shape[1])])
    for j in np.flatnonzero(sat):
        exact, certified = _exact_optimum(b, tau[:, j], f[h, j], lo, hi)
        assert certified, f"column {j}: the active set is not optimal (exact KKT)"
        worst_exact = max(worst_exact, np.max(np.abs(f[h, j] - exact)))
        ref = lsq_linear(
            a, np.r_[tau[:, j], np.zeros(b.shape[1])], bounds=(lo, hi), method="bvls"
        ).x
        # the same wrench as SciPy's BVLS (rounding of a 40 N box times |B| ~ 1)
        np.testing.assert_allclose(b @ f[h, j], b @ ref, rtol=0, atol=1e-9 * L)
        if np.max(np.abs(ref - exact)) <= 1e-9:
            assert np.max(np.abs(f[h, j] - ref)) <= 1e-9  # where BVLS is exact: equal forces
            agree += 1
    assert worst_exact <= 1e-9
    assert agree >= 0.75 * sat.sum()


def test_unsaturated_wrenches_keep_the_pseudo_inverse():
    # steps 2 and 4 of the rule: f = B_h^+ tau itself, not the regularised optimum (which
    # differs by mu^2 / sigma^2 ~ 1e-12 relative)
    for failed in ([False] * 8, [True] + [False] * 7):
        alloc = ThrusterAllocation(failed=failed)
        rng = np.random.default_rng(3)
        f_star = rng.uniform(-0.3, 0.3, size=(8, 50)) * L
        tau = alloc.matrix @ f_star
        f0 = alloc.pinv @ tau
        assert np.all(np.abs(f0) < L)
        np.testing.assert_allclose(alloc(tau), f0, rtol=1e-15, atol=1e-13)


def test_one_run_and_a_batch_give_the_same_forces():
    # the block on python-control's path (floats) and on the batch engine (arrays)
    block = thrust_allocator(ThrusterAllocation(failed=[False, True] + [False] * 6))
    rng = np.random.default_rng(5)
    tau = rng.normal(size=(6, 12)) * 120.0
    batch = np.array(block.kernel_output(0.0, [], list(tau), {}, ARRAY))
    for j in range(tau.shape[1]):
        one = block.kernel_output(0.0, [], [float(v) for v in tau[:, j]], {}, SCALAR)
        assert all(isinstance(v, float) for v in one)
        np.testing.assert_allclose(one, batch[:, j], rtol=1e-15, atol=1e-13)


def test_iterations_needed_and_the_unconverged_case():
    # the fixed count, 3n = 24, against what wrenches need: every layout with at most two
    # failed thrusters (37), random asymmetric boxes, wrenches from 0.05 to 100 times a
    # typical controller's: 12 iterations certify every saturated one (the most needed,
    # measured over 17,069 such wrenches, was 10)
    rng = np.random.default_rng(8)
    layouts = [()] + [(i,) for i in range(8)] + list(itertools.combinations(range(8), 2))
    count = 0
    for failed in layouts:
        lo, hi = -rng.uniform(20, 45, 8), rng.uniform(30, 55, 8)
        alloc = ThrusterAllocation(f_min=lo, f_max=hi, failed=[i in failed for i in range(8)])
        assert alloc.solver.iterations == 3 * (8 - len(failed))
        h = ~alloc.failed
        size = np.exp(rng.uniform(np.log(0.05), np.log(100.0), 60))
        tau = rng.normal(size=(6, 60)) * np.array([[100, 100, 150, 15, 15, 20]]).T * size
        f0 = alloc.pinv[h] @ tau
        sat = np.any((f0 < lo[h, None]) | (f0 > hi[h, None]), axis=0)
        qp = BoxLeastSquares(alloc.matrix[:, h], MU, lo[h], hi[h], iterations=12)
        _, ok = qp.solve(tau[:, sat], np.clip(f0[:, sat], lo[h, None], hi[h, None]), ARRAY)
        assert ok.all(), failed
        count += sat.sum()
    assert count > 1500
    # too few iterations: not certified, and the allocation says so instead of a force
    alloc = ThrusterAllocation()
    tau = _wrenches(rng, alloc, 200)
    b = alloc.matrix
    start = np.clip(alloc.pinv @ tau, -L, L)
    short = BoxLeastSquares(b, MU, -L * np.ones(8), L * np.ones(8), iterations=1)
    _, ok1 = short.solve(tau, start, ARRAY)
    assert 0 < (~ok1).sum()
    alloc.solver = short
    j = int(np.flatnonzero(~ok1)[0])
    with pytest.raises(RuntimeError, match="did not reach its optimum within 1 iterations"):
        alloc(tau[:, j])
    assert np.isnan(alloc.forces(list(tau[:, j : j + 1]), ARRAY)).any()


def test_box_least_squares_by_hand():
    # A = I: the problem separates, f_i = clip(t_i / (1 + mu^2), l_i, u_i)
    mu = 0.5
    qp = BoxLeastSquares(np.eye(3), mu, [-1.0, -1.0, 0.0], [1.0, 2.0, 1.0])
    t = np.array([[3.0, 0.4], [-5.0, 1.0], [0.5, -2.0]])
    f, ok = qp.solve(t, np.zeros((3, 2)), ARRAY)
    np.testing.assert_allclose(
        f, np.clip(t / 1.25, [[-1.0], [-1.0], [0.0]], [[1.0], [2.0], [1.0]])
    )
    assert ok.all()
    # one column, two variables: min (f1 + f2 - 4)^2 + mu^2 (f1^2 + f2^2), f <= 1.5:
    # f1 = f2 = 4 / (2 + mu^2) = 1.7778 > 1.5, so both sit at 1.5
    qp = BoxLeastSquares([[1.0, 1.0]], mu, [-2.0, -2.0], [1.5, 1.5])
    f, ok = qp.solve(np.array([[4.0]]), np.zeros((2, 1)), ARRAY)
    np.testing.assert_allclose(f.ravel(), [1.5, 1.5])
    # f1 <= 1: f1 = 1, f2 = (4 - 1) / (1 + mu^2) = 2.4, inside its box
    qp = BoxLeastSquares([[1.0, 1.0]], mu, [-2.0, -2.0], [1.0, 5.0])
    f, ok = qp.solve(np.array([[4.0]]), np.zeros((2, 1)), ARRAY)
    # KKT by hand: f1's gradient 2 (f1 + f2 - 4) + 2 mu^2 f1 = -0.7 <= 0 at its upper bound
    np.testing.assert_allclose(f.ravel(), [1.0, 3.0 / 1.25])
    assert ok.all()


@pytest.mark.parametrize(
    "args,match",
    [
        ((np.ones((2, 13)), 1.0, -np.ones(13), np.ones(13)), "at most 12 variables"),
        ((np.eye(2), 0.0, [-1, -1], [1, 1]), "mu must be > 0"),
        ((np.eye(2), 1.0, [-1, -1, -1], [1, 1]), "lower and upper must have 2 entries"),
        ((np.eye(2), 1.0, [-1, 1], [1, 1]), "lower must be < upper; entry 1"),
    ],
)
def test_bad_box_least_squares_input_is_refused(args, match):
    with pytest.raises(ValueError, match=match):
        BoxLeastSquares(*args)


def test_thruster_lag_clips_each_thruster_to_its_own_box():
    # an asymmetric allocation box (the T200's 5.25 kgf forward, 4.1 kgf reverse on
    # thruster 1, a smaller box on thruster 2): the lag's target is each thruster's clip
    lag = thruster_lag(0.1, n=2, f_min=[-40.2, -10.0], f_max=[51.5, 20.0])
    assert lag.params["f1_max"] == 51.5 and lag.params["f2_min"] == -10.0
    np.testing.assert_allclose(lag.dynamics(0.0, [0.0, 0.0], [60.0, 60.0]), [515.0, 200.0])
    np.testing.assert_allclose(lag.dynamics(0.0, [0.0, 0.0], [-60.0, -60.0]), [-402.0, -100.0])
    with pytest.raises(ValueError, match=r"f2_min < 0 < f2_max.*f2_min = 1.0"):
        lag.validate({"f2_min": 1.0})
    with pytest.raises(ValueError, match="f_max must be a number or have 2 entries"):
        thruster_lag(n=2, f_max=[1.0, 2.0, 3.0])

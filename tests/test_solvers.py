"""Tests of rovctl.engine.solvers: fixed-step Runge-Kutta solvers ode1 ... ode5."""

import math
import warnings

import control
import numpy as np
import pytest
from scipy.integrate import RK45, OdeSolver, solve_ivp

from rovctl.engine.grid import fixed_grid
from rovctl.engine.solvers import (
    ODE1,
    ODE2,
    ODE3,
    ODE4,
    ODE5,
    SOLVERS,
    FixedStepSolver,
    get_solver,
)

ALL = [ODE1, ODE2, ODE3, ODE4, ODE5]
ORDER = {ODE1: 1, ODE2: 2, ODE3: 3, ODE4: 4, ODE5: 5}
STAGES = {ODE1: 1, ODE2: 2, ODE3: 3, ODE4: 4, ODE5: 6}

# Stability polynomials R(z) (one step of y' = lambda*y from y = 1, z = lambda*h).
# DP5 (6 stages) has the z^6 coefficient b^T A^5 1 = 1/600 (exp would have 1/720).
TAYLOR = [1, 1, 1 / 2, 1 / 6, 1 / 24, 1 / 120]
STABILITY = {
    ODE1: TAYLOR[:2],
    ODE2: TAYLOR[:3],
    ODE3: TAYLOR[:4],
    ODE4: TAYLOR[:5],
    ODE5: [*TAYLOR, 1 / 600],
}


def forced_decay(t, y):
    """y' = -y + sin t."""
    return -y + np.sin(t)


def forced_decay_exact(t, y0=1.0):
    return 0.5 * (np.sin(t) - np.cos(t)) + (y0 + 0.5) * np.exp(-t)


def oscillator(t, y):
    """y'' = -y as [y, y']."""
    return np.array([y[1], -y[0]])


def simulate(method, fun, t0, t1, y0, h, **kwargs):
    grid = fixed_grid(t0, t1, h)
    sol = solve_ivp(fun, (t0, t1), y0, method=method, t_eval=grid, dt=h, **kwargs)
    return grid, sol


# ---------------------------------------------------------------- tableaus


@pytest.mark.parametrize("method", ALL)
def test_tableau_attributes(method):
    assert SOLVERS[method.__name__.lower()] is method
    assert method.order == ORDER[method]
    assert method.n_stages == STAGES[method] == len(method.B)
    assert method.C[0] == 0.0
    np.testing.assert_allclose(method.B.sum(), 1.0, rtol=1e-15)
    np.testing.assert_allclose(method.A.sum(axis=1), method.C, rtol=0, atol=1e-15)
    assert "ode" + str(method.order) in method.__doc__


# ---------------------------------------------------------------- one step


@pytest.mark.parametrize("method", ALL)
@pytest.mark.parametrize(("lam", "h"), [(-2.0, 0.1), (1.5, 0.2), (-0.7, 1.0)])
def test_one_step_matches_stability_polynomial(method, lam, h):
    solver = method(lambda t, y: lam * y, 0.0, [1.0], 10.0, dt=h)
    assert solver.step() is None
    z = lam * h
    expected = sum(c * z**k for k, c in enumerate(STABILITY[method]))
    assert solver.t == h
    assert solver.y[0] == pytest.approx(expected, rel=1e-14, abs=0)
    assert solver.nfev == method.n_stages + 1


# ---------------------------------------------------------------- convergence


# name: (fun, t0, t1, y0, exact solution, coarsest step). Errors are the maximum over
# the whole grid; the coarsest steps are chosen in the asymptotic range of all methods.
PROBLEMS = {
    "oscillator": (oscillator, 0.0, 2.0, [1.0, 0.0], lambda t: [np.cos(t), -np.sin(t)], 0.2),
    # Nonlinear: logistic y' = y (1 - y), y(0) = 0.1 -> y = 1 / (1 + 9 e^-t).
    "logistic": (
        lambda t, y: y * (1.0 - y),
        0.0,
        4.0,
        [0.1],
        lambda t: [1.0 / (1.0 + 9.0 * np.exp(-t))],
        0.2,
    ),
    # Non-autonomous (exercises the stage times C).
    "forced_decay": (forced_decay, 0.0, 2.0, [1.0], lambda t: [forced_decay_exact(t)], 0.1),
    "exp_sin": (lambda t, y: y * np.cos(t), 0.0, 2.0, [1.0], lambda t: [np.exp(np.sin(t))], 0.1),
}


@pytest.mark.parametrize("method", ALL)
@pytest.mark.parametrize("problem", PROBLEMS)
def test_convergence_order(method, problem):
    fun, t0, t1, y0, exact, h0 = PROBLEMS[problem]
    errors = []
    for h in [h0 / 2**k for k in range(4)]:
        grid, sol = simulate(method, fun, t0, t1, y0, h)
        assert sol.status == 0
        errors.append(np.max(np.abs(sol.y - np.array(exact(grid)))))
    observed = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(observed - method.order) < 0.25), observed


# ---------------------------------------------------------------- solve_ivp


@pytest.mark.parametrize("method", ALL)
def test_solve_ivp_returns_exact_grid_and_state(method):
    grid, sol = simulate(method, oscillator, 0.0, 1.0, [1.0, 0.0], 0.01)
    assert np.array_equal(sol.t, grid)
    assert sol.t[-1] == 1.0
    n_steps = 100
    np.testing.assert_array_equal(grid[:-1], np.arange(n_steps) * 0.01)
    assert sol.nfev == method.n_stages * n_steps + 1
    assert sol.njev == 0 and sol.nlu == 0

    solver = method(oscillator, 0.0, [1.0, 0.0], 1.0, dt=0.01)
    states = [solver.y]
    while solver.status == "running":
        solver.step()
        assert solver.t == grid[len(states)]
        states.append(solver.y)
    assert np.array_equal(sol.y, np.column_stack(states))
    assert np.array_equal(sol.y[:, -1], solver.y)


@pytest.mark.parametrize("method", ALL)
def test_dense_output_exact_at_step_ends(method):
    solver = method(oscillator, 0.0, [1.0, 0.0], 1.0, dt=0.3)
    solver.step()
    solver.step()
    y_old, y_new = solver.dense_output().y_old, solver.y
    dense = solver.dense_output()
    assert np.array_equal(dense(solver.t_old), y_old)
    assert np.array_equal(dense(solver.t), y_new)
    vals = dense(np.array([solver.t, solver.t_old, 0.5 * (solver.t + solver.t_old), solver.t]))
    assert vals.shape == (2, 4)
    assert np.array_equal(vals[:, 0], y_new)
    assert np.array_equal(vals[:, 1], y_old)
    assert np.array_equal(vals[:, 3], y_new)
    assert np.array_equal(dense(np.array([solver.t_old])), y_old[:, None])
    # solve_ivp with dense_output=True agrees at the grid points.
    grid, sol = simulate(method, oscillator, 0.0, 1.0, [1.0, 0.0], 0.3, dense_output=True)
    assert np.array_equal(sol.sol(grid), sol.y)


# Interior (midpoint) error of one step from the exact state: linear interpolation
# is O(h^2); cubic Hermite O(h^4) plus the O(h^(p+1)) local error of the step.
DENSE_ORDER = {ODE1: 2, ODE2: 3, ODE3: 4, ODE4: 4, ODE5: 4}


@pytest.mark.parametrize("method", ALL)
def test_dense_output_interior_error_order(method):
    t0 = 0.3
    errors = []
    for h in [0.2 / 2**k for k in range(4)]:
        solver = method(oscillator, t0, [np.cos(t0), -np.sin(t0)], 1.0, dt=h)
        solver.step()
        mid = t0 + 0.5 * h
        errors.append(np.max(np.abs(solver.dense_output()(mid) - [np.cos(mid), -np.sin(mid)])))
    observed = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(observed - DENSE_ORDER[method]) < 0.25), observed


# ---------------------------------------------------------------- time grids


def test_fixed_grid_whole_steps():
    grid = fixed_grid(0.0, 0.3, 0.1)  # 0.3 / 0.1 = 2.9999999999999996
    assert grid.shape == (4,)
    assert grid[-1] == 0.3
    np.testing.assert_array_equal(grid[:-1], [0.0, 0.1, 0.2])
    assert np.array_equal(fixed_grid(2.0, 2.0, 0.1), [2.0])
    np.testing.assert_array_equal(fixed_grid(0.0, 1.0, 1.0 + 1e-13), [0.0, 1.0])


def test_fixed_grid_short_last_step_and_negative_direction():
    np.testing.assert_array_equal(fixed_grid(0.0, 1.0, 0.3), [0.0, 0.3, 0.6, 3 * 0.3, 1.0])
    # t0 + direction * n * step, then exactly t_bound.
    expected = [1.0, 1.0 - 0.3, 1.0 - 2 * 0.3, 1.0 - 3 * 0.3, 0.0]
    np.testing.assert_array_equal(fixed_grid(1.0, 0.0, 0.3), expected)
    np.testing.assert_array_equal(fixed_grid(1.0, -1.0, 0.5), [1.0, 0.5, 0.0, -0.5, -1.0])


@pytest.mark.parametrize("method", ALL)
def test_t0_equals_t_bound(method):
    sol = solve_ivp(forced_decay, (1.0, 1.0), [2.0], method=method, dt=0.1)
    assert sol.status == 0
    assert np.array_equal(sol.t, [1.0, 1.0])
    assert np.array_equal(sol.y, [[2.0, 2.0]])
    assert sol.nfev == 1
    # With t_eval, scipy itself (any method) returns no points for an empty span.
    sol = solve_ivp(forced_decay, (1.0, 1.0), [2.0], method=method, t_eval=[1.0], dt=0.1)
    ref = solve_ivp(forced_decay, (1.0, 1.0), [2.0], method="RK45", t_eval=[1.0])
    assert sol.status == ref.status == 0
    assert np.array_equal(sol.t, ref.t)
    solver = method(forced_decay, 1.0, [2.0], 1.0, dt=0.1)
    solver.step()
    assert solver.status == "finished"
    assert np.array_equal(solver.dense_output()(1.0), [2.0])


@pytest.mark.parametrize("method", [ODE1, ODE4, ODE5])
def test_short_last_step_lands_on_t_bound(method):
    grid, sol = simulate(method, forced_decay, 0.0, 1.0, [1.0], 0.3)
    assert np.array_equal(sol.t, grid) and sol.t[-1] == 1.0
    solver = method(forced_decay, 0.0, [1.0], 1.0, dt=0.3)
    while solver.status == "running":
        solver.step()
    assert solver.t == 1.0
    assert solver.step_size == pytest.approx(0.1, rel=1e-12)
    assert np.array_equal(solver.y, sol.y[:, -1])
    # Same accuracy class as with a uniform grid: error ~ h^p.
    tol = 2.0 * 0.3**method.order
    assert abs(sol.y[0, -1] - forced_decay_exact(1.0)) < tol


@pytest.mark.parametrize("method", ALL)
def test_negative_direction(method):
    t0, t1, h = 1.0, -1.0, 0.01
    y0 = forced_decay_exact(t0)
    grid, sol = simulate(method, forced_decay, t0, t1, [y0], h)
    assert sol.status == 0
    assert np.array_equal(sol.t, grid)
    assert grid[-1] == -1.0 and np.all(np.diff(grid) < 0)
    exact = 0.5 * (np.sin(grid) - np.cos(grid)) + (y0 - 0.5 * (np.sin(t0) - np.cos(t0))) * np.exp(
        t0 - grid
    )
    assert np.max(np.abs(sol.y[0] - exact)) < 5.0 * h**method.order


# ---------------------------------------------------------------- bad input


@pytest.mark.parametrize("step", [None, 0.0, -1e-3, math.nan, math.inf, 2.0])
def test_bad_step(step):
    with pytest.raises(ValueError, match="dt"):
        ODE4(forced_decay, 0.0, [1.0], 1.0, dt=step)
    with pytest.raises(ValueError, match="dt"):
        solve_ivp(forced_decay, (0.0, 1.0), [1.0], method=ODE4, dt=step)
    if step is not None:
        with pytest.raises(ValueError, match="dt"):
            fixed_grid(0.0, 1.0, step)


@pytest.mark.parametrize("step", ["abc", "1e-3", True, 1j])
def test_step_that_is_not_a_number_is_a_type_error(step):
    with pytest.raises(TypeError, match="dt must be a real number"):
        ODE4(forced_decay, 0.0, [1.0], 1.0, dt=step)
    with pytest.raises(TypeError, match="dt must be a real number"):
        fixed_grid(0.0, 1.0, step)


def test_deprecated_step_keyword_still_works():
    with pytest.warns(DeprecationWarning, match="'step' is deprecated; use 'dt'"):
        sol = solve_ivp(forced_decay, (0.0, 1.0), [1.0], method=ODE4, step=0.25)
    ref = solve_ivp(forced_decay, (0.0, 1.0), [1.0], method=ODE4, dt=0.25)
    np.testing.assert_array_equal(sol.y, ref.y)
    with pytest.warns(DeprecationWarning):
        np.testing.assert_array_equal(fixed_grid(0.0, 1.0, step=0.25), fixed_grid(0.0, 1.0, 0.25))
    with pytest.raises(TypeError, match="give the step once"):
        fixed_grid(0.0, 1.0, 0.25, step=0.25)


def test_step_missing():
    with pytest.raises(ValueError, match="dt is required"):
        solve_ivp(forced_decay, (0.0, 1.0), [1.0], method=ODE4)


def test_step_larger_than_horizon_names_range():
    with pytest.raises(ValueError, match=r"dt.*\(0, \|t_bound - t0\|\]"):
        fixed_grid(0.0, -1.0, 1.5)


@pytest.mark.parametrize(("t0", "t1", "h"), [(0.0, 1.0, 0.25), (0.0, 1.0, 0.3), (2.0, -1.0, 0.7)])
def test_lazy_grid_equals_the_array(t0, t1, h):
    from rovctl.engine.grid import FixedGrid

    g = FixedGrid(t0, t1, h)
    arr = fixed_grid(t0, t1, h)
    assert len(g) == arr.size
    assert [g.time(k) for k in range(len(g))] == arr.tolist()
    # a horizon of 1e5 s at 1 ms is 1e8 + 1 points, known without building them
    big = FixedGrid(0.0, 1e5, 1e-3)
    assert len(big) == 100_000_001 and big.time(len(big) - 1) == 1e5


def test_rk_step_is_the_solver_step():
    # One ODE4 step through the solver equals rk_step on the same tableau, bit for bit,
    # and is the stability polynomial of y' = lam y to rounding.
    from rovctl.engine.solvers import rk_step

    lam, h = -1.3, 0.2
    solver = ODE4(lambda t, y: lam * y, 0.0, [1.0, 2.0], 1.0, dt=h)
    solver.step()

    def f(t, y, k):
        k[...] = lam * y

    y = np.array([1.0, 2.0])
    K = np.empty((4, 2))
    K[0] = lam * y
    out = rk_step(f, 0.0, h, y, K, ODE4.tableau, np.empty(2), np.empty(2), np.empty(2))
    np.testing.assert_array_equal(out, solver.y)
    z = lam * h
    np.testing.assert_allclose(out, y * sum(c * z**k for k, c in enumerate(STABILITY[ODE4])))


def test_complex_y0_rejected():
    with pytest.raises(ValueError, match="real"):
        ODE4(lambda t, y: y, 0.0, [1.0 + 1.0j], 1.0, dt=0.1)


def test_extraneous_kwargs_warn():
    with pytest.warns(UserWarning, match="`rtol`, `max_step`"):
        solve_ivp(forced_decay, (0.0, 1.0), [1.0], method=ODE4, dt=0.1, rtol=1e-3, max_step=1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        solve_ivp(forced_decay, (0.0, 1.0), [1.0], method=ODE4, dt=0.1)


def test_base_class_without_tableau():
    with pytest.raises(TypeError):
        FixedStepSolver(forced_decay, 0.0, [1.0], 1.0, dt=0.1)
    with pytest.raises(TypeError, match="inconsistent Butcher tableau"):

        class Bad(FixedStepSolver):
            order = 1
            n_stages = 1
            A = np.array([[1.0]])  # not strictly lower triangular: implicit
            B = np.array([1.0])
            C = np.array([0.0])


def test_get_solver():
    for name, cls in [("ode1", ODE1), ("ODE4", ODE4), ("Ode5", ODE5)]:
        assert get_solver(name) is cls
    assert get_solver(ODE3) is ODE3
    assert get_solver(RK45) is RK45
    for bad in ["ode6", "RK45", 4, ODE4(forced_decay, 0.0, [1.0], 1.0, dt=0.1), float]:
        with pytest.raises(ValueError, match="solver must be one of 'ode1'"):
            get_solver(bad)
    assert issubclass(get_solver("ode2"), OdeSolver)


@pytest.mark.parametrize("method", ALL)
def test_blow_up_reports_time_and_state(method):
    # y' = y^2, y(0) = 1 -> y = 1 / (1 - t) blows up at t = 1.
    with np.errstate(over="ignore", invalid="ignore"):
        grid, sol = simulate(method, lambda t, y: y * y, 0.0, 3.0, [1.0], 0.05)
    assert sol.status == -1
    assert not sol.success
    assert "t =" in sol.message and "y = [" in sol.message
    assert np.array_equal(sol.t, grid[: sol.t.size])
    assert 0.9 < sol.t[-1] < 3.0
    assert np.all(np.isfinite(sol.y))


# ---------------------------------------------------------------- python-control


def test_input_output_response_closed_loop():
    kp, kd, r = 4.0, 2.0, 1.0  # p'' + 2 p' + 4 p = 4 r: wn = 2, zeta = 1/2

    plant = control.nlsys(
        lambda t, x, u, params: np.array([x[1], u[0]]),
        lambda t, x, u, params: x,
        inputs="u",
        outputs=["p", "v"],
        states=["p", "v"],
        name="plant",
    )
    controller = control.nlsys(
        None,
        lambda t, x, u, params: np.array([kp * (u[0] - u[1]) - kd * u[2]]),
        inputs=["r", "p", "v"],
        outputs="u",
        name="controller",
    )
    loop = control.interconnect([plant, controller], inputs="r", outputs=["p", "v"], name="loop")
    wd = math.sqrt(3.0)  # damped frequency, rad/s
    errors = []
    for h in [1e-2, 1e-3]:
        T = fixed_grid(0.0, 2.0, h)
        resp = control.input_output_response(
            loop,
            T,
            r * np.ones_like(T),
            [0.0, 0.0],
            solve_ivp_method=ODE4,
            solve_ivp_kwargs={"dt": h},
        )
        assert np.array_equal(resp.time, T)
        p = r * (1.0 - np.exp(-T) * (np.cos(wd * T) + np.sin(wd * T) / wd))
        v = r * (4.0 / wd) * np.exp(-T) * np.sin(wd * T)
        errors.append(
            max(np.max(np.abs(resp.outputs[0] - p)), np.max(np.abs(resp.outputs[1] - v)))
        )
    # RK4 accuracy: ~h^4 (about 1e-9 at h = 1e-2) and a 10x smaller step gains ~1e4.
    assert errors[0] < 1e-8
    assert errors[1] < 1e-11
    assert errors[0] / errors[1] > 2e3

r"""Bounded, regularised least squares written once against a backend namespace ``m``.

:class:`BoxLeastSquares` solves

.. math::

    \min_{l \le f \le u}\ \tfrac12\|Af - t\|^2 + \tfrac12\mu^2\|f\|^2,

a strictly convex quadratic programme (Hessian :math:`H = A^TA + \mu^2 I`) over a box,
for many right-hand sides :math:`t` at once (the columns of an array: one per run of a
batch), with NumPy arrays on the batch engine and :mod:`jax.numpy` inside the compiled
program: the same kernel, with no Python branch on a value, so that every engine runs
one algorithm (:func:`rovctl.blocks.thrust_allocator` is its user).

The method is the primal active-set method for convex QP (Nocedal & Wright 2006,
*Numerical Optimization*, 2nd ed., Algorithm 16.3) specialised to bounds, as in the
bounded-variable least squares of Stark & Parker (1995, *Computational Statistics* 10,
129-141), which :func:`scipy.optimize.lsq_linear` (``method='bvls'``) implements. One
iteration, for every column at once:

1. The working set :math:`W` is the variables held at a bound. The minimiser of the
   objective with :math:`W` held is :math:`x_F = P_F\,(t - A_W f_W)` on the free set
   :math:`F`, with :math:`P_F = (A_F^TA_F + \mu^2 I)^{-1}A_F^T` read from a table made
   when the solver is made (one entry per free set, :math:`2^n` of them, by the singular
   value decomposition: :math:`P_F = V\,\mathrm{diag}(\sigma/(\sigma^2+\mu^2))\,U^T`).
2. If :math:`x` is inside the box, it is the new point; then the multiplier of each held
   variable is its gradient component :math:`\nabla_i = (A^T(Ax - t) + \mu^2x)_i`
   (:math:`\ge 0` at a lower bound, :math:`\le 0` at an upper one); the held variable
   whose sign is most wrong (beyond :math:`10^{-12}` of the problem's scale) is released.
3. Otherwise the point moves towards :math:`x` until the first free variable meets its
   bound (the ratio test), and that variable joins :math:`W`.

The start is a feasible point given by the caller (the allocation gives the clipped
pseudo-inverse) with the variables at a bound in :math:`W`. The objective decreases
strictly from one subspace minimiser to the next, so no working set comes back and the
method stops after finitely many iterations (Nocedal & Wright, Section 16.5); between
two subspace minimisers at most :math:`n` variables join :math:`W`. No bound polynomial
in :math:`n` is known for active-set methods in general, so the number of iterations is
fixed (``iterations``, default :math:`3n`, see :data:`DEFAULT_ITERATIONS_PER_VARIABLE`)
and the result is checked: after the iterations one more iteration is made at the point,
which must keep it (the subspace minimiser with the held variables held lies inside the
box and within :data:`KKT_RTOL` of the largest limit of the point) and release nothing
(every held variable's multiplier has the right sign to :data:`RELEASE_RTOL` of its
scale): the Karush-Kuhn-Tucker conditions of the box problem; where they fail,
:meth:`BoxLeastSquares.solve` says so in its second result, and its users return NaN
there, never a force that is not the optimum (a simulation then stops with
:class:`rovctl.core.SimulationError`). ``tests/test_allocation.py`` counts the
iterations used over random problems.

Accuracy. The table makes the subspace solution a product of a fixed matrix and a
vector, the same numbers on every engine. Forming :math:`H` instead would square the
condition number of :math:`[A;\ \mu I]`: with :math:`\mu = 10^{-6}` and a free set whose
columns are dependent (the BlueROV2 Heavy's thrusters have two exact null vectors), the
normal equations missed the exact optimum by up to :math:`10^{-3}` N on random wrenches
beyond the box. A singular value of :math:`A_F` at or below the numerical rank tolerance
of :func:`numpy.linalg.matrix_rank` is taken as the exact zero it rounds (its direction
gets no force, the exact minimiser for a zero singular value). The multiplier of a held
variable :math:`i` is computed as :math:`\nabla_i = -w_i^Tr + \mu^2(f_i - c_i^Tx_F)`,
where :math:`a_i = A_Fc_i + w_i` splits its column into the range of :math:`A_F` and the
rest (tabulated too): for a column in that range (:math:`w_i = 0`, as for a thruster
of a null vector) the sign is decided by the :math:`\mu^2` term alone, which the
gradient :math:`A^T(Ax - t)` would bury under the rounding of a large residual. So the
point reached is the regularised optimum, not only a least-squares point in the box:
:func:`scipy.optimize.lsq_linear`'s BVLS stops at such points, a null vector of
:math:`A` up to tens of newtons from the optimum for the Heavy (``tests/test_allocation.py``
checks against exact rational arithmetic).
"""

from __future__ import annotations

import math

import numpy as np

from . import validation as V

__all__ = [
    "DEFAULT_ITERATIONS_PER_VARIABLE",
    "KKT_RTOL",
    "MAX_VARIABLES",
    "RELEASE_RTOL",
    "BoxLeastSquares",
]

MAX_VARIABLES = 12
"""Most variables of a :class:`BoxLeastSquares`: its table has :math:`2^n` entries."""

DEFAULT_ITERATIONS_PER_VARIABLE = 3
"""Iterations per variable by default: :math:`3n` (24 for eight thrusters)."""

RELEASE_RTOL = 1e-12
"""A held variable is released when its multiplier has the wrong sign by this much of the scale."""

KKT_RTOL = 1e-9
"""Tolerance of the final optimality check: one more iteration moves the point by at most
this much of the largest force limit (N)."""


class BoxLeastSquares:
    r"""Solver of :math:`\min_{l\le f\le u} \|Af - t\|^2 + \mu^2\|f\|^2` for many `t`.

    The factory validates and precomputes what depends on :math:`A`, :math:`\mu` and the
    box only (the table of subspace solutions, module text); :meth:`solve` is the kernel.

    Parameters
    ----------
    matrix : array_like, shape (p, n)
        :math:`A`, finite; ``1 <= n <=`` :data:`MAX_VARIABLES`.
    mu : float
        Regularisation :math:`\mu > 0`, same units as :math:`A`.
    lower, upper : array_like, shape (n,)
        The box, ``lower < upper`` entrywise, finite.
    iterations : int, optional
        Active-set iterations, >= 1; default :data:`DEFAULT_ITERATIONS_PER_VARIABLE`
        times ``n``.

    Raises
    ------
    ValueError
        For a matrix that is not 2-D and finite or has more than :data:`MAX_VARIABLES`
        columns, ``mu <= 0``, a box of the wrong length or with ``lower >= upper``, or
        ``iterations < 1``.

    Examples
    --------
    >>> import numpy as np
    >>> from rovctl.core.backend import ARRAY
    >>> qp = BoxLeastSquares(np.eye(2), 1e-6, [-1.0, -1.0], [1.0, 1.0])
    >>> f, ok = qp.solve(np.array([[3.0], [0.5]]), np.zeros((2, 1)), ARRAY)
    >>> f.round(6).ravel().tolist(), bool(ok[0])
    ([1.0, 0.5], True)
    """

    def __init__(self, matrix, mu: float, lower, upper, iterations: int | None = None) -> None:
        a = V.number_array("matrix", matrix, ndim=2)
        n = a.shape[1]
        if n > MAX_VARIABLES:
            raise ValueError(
                f"matrix has {n} columns; BoxLeastSquares takes at most {MAX_VARIABLES} "
                f"variables (its table has 2^n entries)"
            )
        self.mu = V.positive("mu", mu)
        lo = V.number_array("lower", lower, ndim=1)
        hi = V.number_array("upper", upper, ndim=1)
        if lo.shape != (n,) or hi.shape != (n,):
            raise ValueError(f"lower and upper must have {n} entries, got {lo.shape}, {hi.shape}")
        if np.any(lo >= hi):
            i = int(np.flatnonzero(lo >= hi)[0])
            raise ValueError(f"lower must be < upper; entry {i}: {lo[i]!r} >= {hi[i]!r}")
        k = DEFAULT_ITERATIONS_PER_VARIABLE * n if iterations is None else iterations
        self.iterations = V.integer("iterations", k, minimum=1)
        self.matrix, self.lower, self.upper = a, lo[:, None], hi[:, None]
        self._weights = (2 ** np.arange(n))[:, None]
        self._P, self._C, self._W = self._subspace_tables(a, self.mu)
        self._bound = float(np.max(np.maximum(np.abs(lo), np.abs(hi))))
        # the rounding of a multiplier: a few units of the last place of A's terms
        self._tiny = 64 * np.finfo(float).eps * float(np.max(np.abs(a)))

    @staticmethod
    def _subspace_tables(a: np.ndarray, mu: float) -> tuple:
        """Return the tables of every free set ``c`` (bit i set: variable i free).

        ``P[:, :, c]`` maps :math:`r` to the free variables' subspace minimiser (zero rows
        for the held ones); ``C[:, :, c]`` and ``W[:, :, c]`` split each column
        :math:`a_i = A_Fc_i + w_i` into its part in the range of :math:`A_F` and the rest
        (row ``i`` of each), for the multipliers (:meth:`solve`).
        """
        p, n = a.shape
        size = 2**n
        P, C, W = np.zeros((n, p, size)), np.zeros((n, n, size)), np.zeros((n, p, size))
        eps = np.finfo(float).eps
        norm = float(np.linalg.norm(a, 2))
        for c in range(size):
            free = [i for i in range(n) if c >> i & 1]
            if free:
                u, s, vt = np.linalg.svd(a[:, free], full_matrices=False)
                keep = s > s.max() * max(p, len(free)) * eps  # matrix_rank's tolerance
                u, s, vt = u[:, keep], s[keep], vt[keep]
                P[free, :, c] = (vt.T * (s / (s * s + mu * mu))) @ u.T
                coef = (vt.T / s) @ (u.T @ a)  # c_i = A_F^+ a_i, every column
            else:
                coef = np.zeros((0, n))
            rest = a - a[:, free] @ coef
            rest[:, np.linalg.norm(rest, axis=0) <= 64 * eps * norm] = 0.0  # in the range
            C[:, free, c] = coef.T  # row i: c_i
            W[:, :, c] = rest.T
        return P, C, W

    def _iterate(self, t, f, held, scale, m):
        """One active-set iteration (module text); return ``(f, held, x, inside, release)``."""
        lo, hi = self.lower, self.upper
        free = ~held
        r = t - self.matrix @ m.where(free, 0.0, f)
        code = (free * self._weights).sum(axis=0)
        x = m.where(free, (m.take(self._P, code, axis=2) * r[None]).sum(axis=1), f)
        above, below = free & (x > hi), free & (x < lo)
        out = above | below
        inside = ~out.any(axis=0)
        d = x - f
        ratio = m.where(out, m.where(above, hi - f, lo - f) / m.where(out, d, 1.0), math.inf)
        alpha = m.clip(ratio.min(axis=0), 0.0, 1.0)
        meets = out & (ratio <= alpha)
        moved = m.where(meets, m.where(above, hi, lo), f + alpha * d)
        # the gradient of the held variables at x, a_i = A_F c_i + w_i:
        # grad_i = -w_i^T r + mu^2 (f_i - c_i^T x_F), exact where w_i = 0
        cx = (m.take(self._C, code, axis=2) * m.where(free, x, 0.0)[None]).sum(axis=1)
        wr = (m.take(self._W, code, axis=2) * r[None]).sum(axis=1)
        mu2 = self.mu * self.mu
        grad = mu2 * (x - cx) - wr
        size = abs(wr) + mu2 * (abs(x) + abs(cx)) + scale
        wrong = m.where(held, m.where(x <= lo, -grad, grad), 0.0)
        worst = (wrong / size).max(axis=0)
        release = held & (wrong / size >= worst) & (worst > RELEASE_RTOL)
        f = m.where(inside, x, moved)
        held = m.where(inside, held & ~release, held | meets)
        return f, held, x, inside, release

    def solve(self, t, f, m):
        r"""Return the minimiser for each column of `t`, and where it is certified.

        The kernel (module text): written against the backend namespace ``m``
        (:mod:`rovctl.core.backend`; ``m.where``, ``m.clip``, ``m.take`` and operators),
        with a fixed number of iterations and no Python branch on a value (on the host,
        NumPy arrays, the loop stops once every column is at its optimum: a fixed point
        of the iteration, so the result is the same).

        Parameters
        ----------
        t : array, shape (p, k)
            Right-hand sides, one per column (NumPy or JAX array).
        f : array, shape (n, k)
            A point in the box for each column: the start.
        m : namespace
            The backend (:data:`rovctl.core.backend.ARRAY` or the compiled one).

        Returns
        -------
        f : array, shape (n, k)
            The last iterate, in the box.
        ok : array of bool, shape (k,)
            True where `f` is certified optimal: one more iteration keeps it (it is the
            minimiser with its held variables held, inside the box) and releases
            nothing (every held variable's multiplier has the right sign to
            :data:`RELEASE_RTOL` of its size); False where the iterations did not
            suffice or `t` is not finite.
        """
        held = (f <= self.lower) | (f >= self.upper)
        scale = self._tiny * (abs(t).sum(axis=0) + self._bound)
        host = isinstance(f, np.ndarray)
        for _ in range(self.iterations):
            f, held, _, inside, release = self._iterate(t, f, held, scale, m)
            if host and (inside & ~release.any(axis=0)).all():
                # every column at its optimum, a fixed point of the iteration: one more
                # gives the same f, so the check below would hold wherever f is finite
                # (a non-finite t passes the comparisons above, never that check)
                return f, np.isfinite(f).all(axis=0)
        _, _, x, inside, release = self._iterate(t, f, held, scale, m)
        still = (abs(x - f) <= KKT_RTOL * self._bound).all(axis=0)
        return f, inside & still & ~release.any(axis=0)

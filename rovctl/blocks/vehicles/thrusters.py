r"""The BlueROV2 Heavy's eight T200 thrusters: geometry, limits, lag and allocation.

Geometry (body axes FRD, origin CO; von Benzon et al. 2022, J. Mar. Sci. Eng. 10(12)
1898, Section 2, as implemented in ViktorNfa/bluerov2_dynamics ``fossen/BlueROV2.py``):
four horizontal thrusters T1-T4 at the corners, their axes at :math:`\pm 45^\circ`, and four
vertical ones T5-T8; numbering T1 front right, T2 front left, T3 rear right, T4 rear left
(the same order for T5-T8). That implementation corrects one angle of the paper (the
direction of T3, "paper has the wrong angle"); with the correction the allocation matrix
equals the thruster configuration matrix of Wu 2018 (as in OsloMet-OceanLab/BlueROV2
``BlueRov_m_script.m``) to its printed digits, except the signs of the T6 and T7 columns:
Wu counts a vertical thruster's positive force along the spin of its propeller (two are
counter-rotating), here every positive force points along the direction listed below
(up for the vertical ones), and a propeller's handedness is the ESC's business.

A force :math:`f_i` of thruster :math:`i` along its unit direction :math:`e_i` at
:math:`r_i` gives the wrench :math:`f_i\,[e_i;\ r_i \times e_i]`: the columns of the
allocation matrix :math:`B` (6 x 8), :math:`\tau = Bf` (Fossen 2021, Section 11.2.1).

Limits: Blue Robotics' T200 at 16 V gives at most 5.25 kgf forward and 4.1 kgf reverse
(the T200 product page's technical details, as quoted in several public BlueROV2
models; later revisions of the page list 5.1 kgf forward). The default box is the
symmetric :math:`\pm 4.1` kgf = :math:`\pm 40.2` N, the force every thruster can give in
both directions, whichever way its nose points.

Lag: a first-order lag :math:`\tau_t\dot f = \mathrm{sat}(f_c) - f`, with
:math:`\tau_t` the average residence time :math:`T_{ar} = -G'(0)/G(0)` of the third-order
thruster model :math:`G(s) = (6136s + 108700)/(s^3 + 89s^2 + 9258s + 108700)` that
ViktorNfa/bluerov2_dynamics gives for von Benzon et al.'s thruster dynamics:
:math:`T_{ar} = (9258 - 6136)/108700 = 0.0287` s (first-order lags of the same
:math:`T_{ar}` have the same mean delay).

Allocation :math:`\tau \mapsto f` (:class:`ThrusterAllocation`): the rule is in its
docstring; it handles saturation and failed thrusters.

Saturation (:func:`saturated_share`, :meth:`ThrusterAllocation.saturated_share`): the one
rule of "a thruster at its limit" that the study, the audit and
:func:`rovctl.analysis.vehicle_bounds` all use, per thruster and per end of its box.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

import numpy as np

from ...core import validation as V
from ...core.backend import ARRAY, SCALAR
from ...core.box_qp import BoxLeastSquares
from ..block import Block, signal_names
from .fossen import DOF_NAMES, cross

__all__ = [
    "ALLOCATION_REGULARISATION",
    "HEAVY_THRUSTER_DIRECTIONS",
    "HEAVY_THRUSTER_POSITIONS",
    "SATURATION_RTOL",
    "T200_FORWARD_N",
    "T200_LAG_S",
    "T200_REVERSE_N",
    "ThrusterAllocation",
    "allocate",
    "allocation_matrix",
    "saturated_share",
    "thrust_allocator",
    "thruster_lag",
]

_KGF = 9.80665  # N per kgf (standard gravity)

T200_FORWARD_N = 5.25 * _KGF
"""Largest forward thrust of a T200 at 16 V, N (5.25 kgf; Blue Robotics)."""

T200_REVERSE_N = 4.1 * _KGF
"""Largest reverse thrust of a T200 at 16 V, N (4.1 kgf; Blue Robotics): the default limit."""

T200_LAG_S = (9258.0 - 6136.0) / 108700.0
"""Thruster time constant, s: the average residence time of the thruster model (module text)."""

_S2 = 2.0**-0.5


HEAVY_THRUSTER_POSITIONS = (
    (0.156, 0.111, 0.085),
    (0.156, -0.111, 0.085),
    (-0.156, 0.111, 0.085),
    (-0.156, -0.111, 0.085),
    (0.120, 0.218, 0.0),
    (0.120, -0.218, 0.0),
    (-0.120, 0.218, 0.0),
    (-0.120, -0.218, 0.0),
)
"""Thruster positions :math:`r_i` (rows T1-T8), m, body axes (module text)."""

HEAVY_THRUSTER_DIRECTIONS = (
    (_S2, -_S2, 0.0),
    (_S2, _S2, 0.0),
    (-_S2, -_S2, 0.0),
    (-_S2, _S2, 0.0),
    (0.0, 0.0, -1.0),
    (0.0, 0.0, -1.0),
    (0.0, 0.0, -1.0),
    (0.0, 0.0, -1.0),
)
"""Unit directions :math:`e_i` of positive thrust (rows T1-T8), body axes (module text)."""

ALLOCATION_REGULARISATION = 1e-6
r"""The weight :math:`\mu` of :math:`\mu^2\|f\|^2` in the saturated allocation, N/N."""


SATURATION_RTOL = 1e-9
r"""Relative tolerance of "at its limit": :math:`f_i \ge f_{max,i} - 10^{-9}|f_{max,i}|`.

The allocation clips its commands to the box (rule 4 of :class:`ThrusterAllocation`), so a
saturated command equals its limit but for the rounding of the solver and of a sampled
or compiled path; :math:`10^{-9}` of the limit (40 nN for the T200) absorbs that rounding
and nothing a thruster could deliver."""

_UNIT = np.eye(6)  # the wrench rows stacked exactly: sum of unit columns times signals


def _geometry(positions, directions) -> tuple[np.ndarray, np.ndarray]:
    pos = HEAVY_THRUSTER_POSITIONS if positions is None else positions
    dirs = HEAVY_THRUSTER_DIRECTIONS if directions is None else directions
    pos = V.number_array("positions", pos, ndim=2)
    dirs = V.number_array("directions", dirs, ndim=2)
    if pos.shape[1] != 3 or dirs.shape != pos.shape:
        raise ValueError(
            "positions and directions must both have shape (n_thrusters, 3), got "
            f"{pos.shape} and {dirs.shape}"
        )
    norms = np.linalg.norm(dirs, axis=1)
    if np.any(np.abs(norms - 1.0) > 1e-9):
        i = int(np.argmax(np.abs(norms - 1.0)))
        raise ValueError(f"directions must be unit vectors; row {i} has norm {norms[i]:.12g}")
    return pos, dirs


def allocation_matrix(
    positions: Sequence[Sequence[float]] | None = None,
    directions: Sequence[Sequence[float]] | None = None,
) -> np.ndarray:
    r"""Return the allocation matrix :math:`B`, :math:`\tau = Bf`, of a thruster layout.

    Column :math:`i` is :math:`[e_i;\ r_i \times e_i]`: the wrench (force N, moment N m,
    body axes about CO) of a unit force of thruster :math:`i` (Fossen 2021, Section 11.2.1).

    Parameters
    ----------
    positions : array_like, shape (n, 3), optional
        Thruster positions, m; default :data:`HEAVY_THRUSTER_POSITIONS`.
    directions : array_like, shape (n, 3), optional
        Unit directions of positive thrust; default :data:`HEAVY_THRUSTER_DIRECTIONS`.

    Returns
    -------
    numpy.ndarray, shape (6, n)

    Raises
    ------
    ValueError
        If the shapes differ or are not (n, 3), or a direction is not a unit vector.

    Examples
    --------
    >>> allocation_matrix()[:, 0].round(4)  # T1: forward-left, yaws to port
    array([ 0.7071, -0.7071,  0.    ,  0.0601,  0.0601, -0.1888])
    """
    pos, dirs = _geometry(positions, directions)
    cols = [list(e) + cross(list(r), list(e)) for r, e in zip(pos, dirs, strict=True)]
    return np.array(cols, dtype=float).T


def _check_box(lo_name: str, lo, hi_name: str, hi) -> tuple[float, float]:
    """Check the one rule of a thruster's limits, ``f_min < 0 < f_max`` (both ways)."""
    lo, hi = V.finite(lo_name, lo), V.finite(hi_name, hi)
    if not lo < 0.0 < hi:
        raise ValueError(
            f"thruster limits must satisfy {lo_name} < 0 < {hi_name} (a thruster pushes "
            f"both ways), got {lo_name} = {lo!r}, {hi_name} = {hi!r}"
        )
    return lo, hi


def _box(f_min, f_max, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Return n thrusters' limits (a number: the same for all), each by :func:`_check_box`."""
    lo, hi = _limits("f_min", f_min, n), _limits("f_max", f_max, n)
    for i in range(n):
        _check_box(f"f_min[{i}]", lo[i], f"f_max[{i}]", hi[i])
    return lo, hi


def _limits(name: str, value, n: int) -> np.ndarray:
    arr = V.number_array(name, value)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f"{name} must be a number or have {n} entries, got shape {arr.shape}")
    return arr


def _mask(failed, n: int) -> np.ndarray:
    mask = np.zeros(n, dtype=bool) if failed is None else np.asarray(failed)
    if mask.dtype != bool or mask.shape != (n,):
        raise ValueError(
            f"failed must be a sequence of {n} bools (True = failed thruster), got {failed!r}"
        )
    return mask.copy()


def saturated_share(
    forces: Sequence[Sequence[float]] | np.ndarray,
    f_min: float | Sequence[float],
    f_max: float | Sequence[float],
    *,
    failed: Sequence[bool] | None = None,
) -> float | np.ndarray:
    r"""Return the share of samples at which a thruster is at its limit: the one rule.

    A sample is *saturated* when at least one healthy thruster :math:`i` is at either end
    of its own box, :math:`f_i \ge f_{max,i} - \epsilon|f_{max,i}|` or :math:`f_i \le
    f_{min,i} + \epsilon|f_{min,i}|` (:math:`\epsilon` = :data:`SATURATION_RTOL`): each
    thruster against its own limits, forward and reverse apart (the T200 pushes 5.25 kgf
    forward and 4.1 kgf in reverse, :data:`T200_FORWARD_N`, :data:`T200_REVERSE_N`). The
    forces to give are the commands, the allocation's outputs ``f1_c ...``: they sit on the
    limit when the box binds, where the lag's forces only approach it.

    A failed thruster never counts: it gives no force (rule 1 of
    :class:`ThrusterAllocation`, command 0), so it is not at a limit it could push
    against; what its loss costs is in the allocation's ``lost_dofs`` and in the healthy
    thrusters' saturation. Its limits are not read (a box of (0, 0) is allowed
    for it). A healthy thruster whose box ends at 0 (one that pushes one way only) is at
    that end whenever its force is 0: it cannot give more that way.

    Parameters
    ----------
    forces : array_like, shape (n, ..., N)
        Forces, N: thrusters on the first axis, samples on the last (e.g. ``(n, N)`` for
        one run, ``(n, runs, N)`` for a batch); finite.
    f_min, f_max : float or array_like of n floats
        Each thruster's limits, N; ``f_min < f_max`` for every healthy thruster.
    failed : sequence of n bools, optional
        ``True`` for a failed thruster (left out).

    Returns
    -------
    float or numpy.ndarray
        The share in [0, 1]: a float for ``(n, N)`` forces, else an array of shape
        ``forces.shape[1:-1]``.

    Raises
    ------
    ValueError
        For forces that are not finite or have fewer than 2 dimensions, limits or a mask
        whose length is not ``forces.shape[0]``, or ``f_min >= f_max`` on a healthy
        thruster.

    Examples
    --------
    Two thrusters with the T200's asymmetric box, three samples: the second thruster
    sits at its reverse limit in sample 2, nothing in samples 1 and 3 is at a limit
    (50 N forward is below 51.5 N; -40 N is just inside -40.2 N):

    >>> f = [[50.0, 10.0, 0.0], [0.0, -T200_REVERSE_N, -40.0]]
    >>> saturated_share(f, -T200_REVERSE_N, T200_FORWARD_N)
    0.3333333333333333
    """
    arr = V.number_array("forces", forces)
    if arr.ndim < 2:
        raise ValueError(
            f"forces must have shape (n_thrusters, ..., n_samples), got shape {arr.shape}"
        )
    n = arr.shape[0]
    lo, hi = _limits("f_min", f_min, n), _limits("f_max", f_max, n)
    healthy = ~_mask(failed, n)
    bad = np.flatnonzero(healthy & (lo >= hi))
    if bad.size:
        i = int(bad[0])
        raise ValueError(
            f"f_min must be < f_max for every healthy thruster; thruster {i + 1} has "
            f"f_min = {lo[i]!r} >= f_max = {hi[i]!r}"
        )
    pad = (slice(None),) + (None,) * (arr.ndim - 1)
    top = (hi - SATURATION_RTOL * np.abs(hi))[pad]
    bottom = (lo + SATURATION_RTOL * np.abs(lo))[pad]
    at_limit = ((arr >= top) | (arr <= bottom))[healthy]
    share = np.mean(np.any(at_limit, axis=0), axis=-1)
    return float(share) if share.ndim == 0 else share


class ThrusterAllocation:
    r"""Allocation :math:`\tau \mapsto f` for a thruster layout, its limits and failures.

    The rule, in order:

    1. A failed thruster gives no force: its column is left out and its force is 0.
    2. :math:`f = B_h^+\tau`, the Moore-Penrose pseudo-inverse of the healthy columns
       (Fossen 2021, Section 11.2.2, unit weights): the smallest force that gives
       :math:`\tau` when :math:`B_h` spans the six DOFs, the best least-squares fit when
       it does not.
    3. If a force leaves its box :math:`[f_{min,i}, f_{max,i}]`: :math:`f =
       \arg\min_{f_{min} \le f \le f_{max}} \|B_hf - \tau\|^2 + \mu^2\|f\|^2`, with
       :math:`\mu` = :data:`ALLOCATION_REGULARISATION`: box-constrained least squares,
       made unique by the small penalty on force. For a :math:`\tau` the box can give
       (:math:`\tau = B_hf^*` with :math:`f^*` in the box), comparing the optimum with
       :math:`f^*` bounds the error: :math:`\|B_hf - \tau\| \le \mu\|f^*\|`. Otherwise it
       is the closest wrench the box allows.
    4. The result is clipped to the box (removes the solver's rounding).

    Step 3 is :class:`rovctl.core.box_qp.BoxLeastSquares`: a primal active-set method for
    the box-constrained, strictly convex QP (Nocedal & Wright 2006, Algorithm 16.3; the
    bounded-variable least squares of Stark & Parker 1995), started at the clipped
    pseudo-inverse, with :math:`3n` iterations (24 for the Heavy) and its optimality
    checked after them; its subspace solutions are tabulated when first needed
    (:attr:`solver`), one per set of free thrusters. The whole rule is one kernel, :meth:`forces`,
    written against the backend namespace ``m``: the same algorithm on one run, on a
    batch (NumPy) and in the compiled engine (JAX). Over 17,069 random wrenches beyond
    the box (up to 100 times), healthy and with every one or two failed thrusters, random
    asymmetric boxes, the method needed at most 10 iterations (``tests/test_allocation.py``
    checks that 12 suffice for a sample); a wrench where the
    optimality check fails after the iterations gets NaN forces, so that a simulation
    stops with :class:`rovctl.core.SimulationError`, and a call raises
    ``RuntimeError``. The forces are the exact optimum to about :math:`10^{-12}` N
    (checked in rational arithmetic); :func:`scipy.optimize.lsq_linear`'s BVLS, used
    before, can leave a null vector of :math:`B_h` (a combination of thrusters that
    gives no wrench) up to tens of newtons from the optimum when the box cannot give the
    wrench: the wrench it gives is the same to :math:`10^{-9}`, the share between the
    thrusters is not.

    Parameters
    ----------
    matrix : array_like, shape (6, n), optional
        Allocation matrix; default :func:`allocation_matrix` of the Heavy.
    f_min, f_max : float or array_like of n floats
        Force limits, N; ``f_min < 0 < f_max``. Default :math:`\mp`
        :data:`T200_REVERSE_N`.
    failed : sequence of n bools, optional
        ``True`` for a failed thruster.

    Attributes
    ----------
    matrix : numpy.ndarray, shape (6, n)
    f_min, f_max : numpy.ndarray, shape (n,)
    failed : numpy.ndarray of bool, shape (n,)
    pinv : numpy.ndarray, shape (n, 6)
        :math:`B_h^+`, zero rows for failed thrusters.
    rank : int
        Rank of :math:`B_h`: 6 when the healthy thrusters span every DOF.
    lost_dofs : tuple of str
        The DOFs (``'surge'`` ... ``'yaw'``) whose pure unit wrench the healthy
        thrusters cannot give (empty when ``rank == 6``). Losing one wrench direction
        can cost several DOFs: a pure surge force, for instance, needs the vertical
        thrusters to cancel the pitch moment of the horizontal ones.

    Raises
    ------
    ValueError
        For a matrix that is not (6, n) and finite or has more than 12 healthy columns
        (:data:`rovctl.core.box_qp.MAX_VARIABLES`), limits with ``f_min >= 0`` or
        ``f_max <= 0``, or a mask of the wrong length.

    Examples
    --------
    >>> import numpy as np
    >>> alloc = ThrusterAllocation(failed=[True] + [False] * 7)
    >>> f = alloc([10.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    >>> f[0], bool(np.allclose(alloc.matrix @ f, [10, 0, 0, 0, 0, 0])), alloc.lost_dofs
    (np.float64(0.0), True, ())
    """

    def __init__(
        self,
        matrix: Sequence[Sequence[float]] | None = None,
        *,
        f_min: float | Sequence[float] = -T200_REVERSE_N,
        f_max: float | Sequence[float] = T200_REVERSE_N,
        failed: Sequence[bool] | None = None,
    ) -> None:
        b = allocation_matrix() if matrix is None else V.number_array("matrix", matrix, ndim=2)
        if b.shape[0] != 6:
            raise ValueError(f"matrix must have 6 rows (X, Y, Z, K, M, N), got {b.shape}")
        n = b.shape[1]
        lo, hi = _box(f_min, f_max, n)
        mask = _mask(failed, n)
        self.matrix, self.f_min, self.f_max, self.failed = b, lo, hi, mask
        healthy = ~mask
        self._bh = b[:, healthy]
        self.pinv = np.zeros((n, 6))
        if healthy.any():
            self.pinv[healthy] = np.linalg.pinv(self._bh)
        self.rank = int(np.linalg.matrix_rank(self._bh)) if healthy.any() else 0
        reach = b @ self.pinv  # projector onto the range of B_h
        self.lost_dofs = tuple(d for i, d in enumerate(DOF_NAMES) if abs(reach[i, i] - 1.0) > 1e-9)
        self._healthy = np.flatnonzero(healthy)
        self._pinv_h = self.pinv[healthy]
        self._box = (lo[healthy][:, None], hi[healthy][:, None])

    @functools.cached_property
    def solver(self) -> BoxLeastSquares | None:
        """Step 3 for the healthy thrusters (None when every thruster has failed).

        Made when first needed (its tables take tens of ms): the first saturated wrench
        on the host, or the first trace of :meth:`forces`.
        """
        if not self._healthy.size:
            return None
        h = self._healthy
        return BoxLeastSquares(self._bh, ALLOCATION_REGULARISATION, self.f_min[h], self.f_max[h])

    def __call__(self, tau: Sequence[float] | np.ndarray) -> np.ndarray:
        r"""Return the thruster forces for a wrench (or for each column of several).

        Parameters
        ----------
        tau : array_like, shape (6,) or (6, k)
            Wrench :math:`(X, Y, Z, K, M, N)`, N and N m, body axes.

        Returns
        -------
        numpy.ndarray, shape (n,) or (n, k)
            N, within the limits; 0 for failed thrusters.
        """
        t = V.number_array("tau", tau)
        if t.shape[0] != 6 or t.ndim > 2:
            raise ValueError(f"tau must have shape (6,) or (6, k), got {t.shape}")
        cols = t.reshape(6, -1)
        rows = self.forces(list(cols), ARRAY)
        f = np.vstack([np.broadcast_to(r, (cols.shape[1],)) for r in rows])
        bad = np.flatnonzero(np.isnan(f).any(axis=0))
        if bad.size:
            raise RuntimeError(
                f"the allocation did not reach its optimum within "
                f"{self.solver.iterations} iterations for tau = {cols[:, bad[0]].tolist()} "
                f"(column {bad[0]}); please report this wrench"
            )
        return f.reshape((-1, *t.shape[1:]))

    def forces(self, tau: Sequence, m) -> list:
        r"""Return the rule's forces for a wrench given as six signals: the kernel.

        Written once against the backend namespace ``m`` (:mod:`rovctl.core.backend`):
        NumPy arrays over runs (:data:`~rovctl.core.backend.ARRAY`), or :mod:`jax.numpy`
        in the compiled engine; the signals of one run (floats) go through
        :data:`~rovctl.core.backend.ARRAY` as arrays of one entry. No Python branch on a
        value: the pseudo-inverse (step 2) and the bounded solution (step 3, a fixed
        number of iterations) are both computed and the one the rule asks for is kept.
        On the host (NumPy arrays) step 3 is skipped when no run needs it, and
        :meth:`~rovctl.core.box_qp.BoxLeastSquares.solve` stops once every run is at its
        optimum: the same numbers, sooner.

        Parameters
        ----------
        tau : sequence of 6 signals
            :math:`X, Y, Z, K, M, N`, N and N m: floats or arrays of one shape (runs).
        m : namespace
            The backend.

        Returns
        -------
        list of n signals
            The forces, N, in the box; exactly 0 for a failed thruster; NaN where step 3
            did not reach its certified optimum (:class:`ThrusterAllocation`).
        """
        t = sum(_UNIT[:, j : j + 1] * tau[j] for j in range(6))  # (6, runs), exact
        zero = 0.0 * t[0]
        if not self._healthy.size:  # every thruster failed
            return [zero] * self.matrix.shape[1]
        lo, hi = self._box
        f0 = self._pinv_h @ t
        unsaturated = ((f0 >= lo) & (f0 <= hi)).all(axis=0)
        if isinstance(f0, np.ndarray) and unsaturated.all():
            f = m.clip(f0, lo, hi)  # the host skips step 3 where no run needs it
        else:
            fb, ok = self.solver.solve(t, m.clip(f0, lo, hi), m)
            f = m.clip(m.where(unsaturated, f0, m.where(ok, fb, math.nan)), lo, hi)
        out = [zero] * self.matrix.shape[1]
        for k, i in enumerate(self._healthy):
            out[i] = f[k]
        return out

    def saturated_share(
        self, forces: Sequence[Sequence[float]] | np.ndarray
    ) -> float | np.ndarray:
        r"""Return the share of samples with a thruster at its limit (:func:`saturated_share`).

        With this allocation's limits and failed thrusters (a failed thruster never
        counts).

        Parameters
        ----------
        forces : array_like, shape (n, ..., N)
            The commands (the allocation's outputs), N: thrusters first, samples last.

        Returns
        -------
        float or numpy.ndarray
            A float for ``(n, N)``, else shape ``forces.shape[1:-1]``.
        """
        return saturated_share(forces, self.f_min, self.f_max, failed=self.failed)


def allocate(
    tau: Sequence[float] | np.ndarray,
    *,
    matrix: Sequence[Sequence[float]] | None = None,
    f_min: float | Sequence[float] = -T200_REVERSE_N,
    f_max: float | Sequence[float] = T200_REVERSE_N,
    failed: Sequence[bool] | None = None,
) -> np.ndarray:
    r"""Return thruster forces :math:`f` with :math:`Bf = \tau` where the limits allow.

    The rule of :class:`ThrusterAllocation` (pseudo-inverse; box-constrained least
    squares when a force would leave its limits; zero force and reallocation for failed
    thrusters). To allocate many wrenches, make the :class:`ThrusterAllocation` once.

    Parameters
    ----------
    tau : array_like, shape (6,) or (6, k)
        Wrench :math:`(X, Y, Z, K, M, N)`, N and N m, body axes.
    matrix : array_like, shape (6, n), optional
        Allocation matrix; default the Heavy's (:func:`allocation_matrix`).
    f_min, f_max : float or array_like of n floats
        Limits, N, ``f_min < 0 < f_max``; default :math:`\mp` :data:`T200_REVERSE_N`.
    failed : sequence of n bools, optional
        ``True`` for a failed thruster.

    Returns
    -------
    numpy.ndarray, shape (n,) or (n, k)
        N.

    Examples
    --------
    >>> f = allocate([0.0, 0.0, -20.0, 0.0, 0.0, 0.0])  # 20 N up: 5 N per vertical thruster
    >>> (f.round(12) + 0.0).tolist()
    [0.0, 0.0, 0.0, 0.0, 5.0, 5.0, 5.0, 5.0]
    """
    return ThrusterAllocation(matrix, f_min=f_min, f_max=f_max, failed=failed)(tau)


def _indexed(pattern: str, n: int) -> list[str]:
    return [pattern.format(i=i + 1) for i in range(n)]


def _lag_limits(n: int) -> tuple[list[str], list[str]]:
    """Return the lag's parameter names of each thruster's limits, ``f1_min ...``."""
    return _indexed("f{i}_min", n), _indexed("f{i}_max", n)


def _lag_validator(n: int):
    lows, highs = _lag_limits(n)

    def validate(p) -> None:
        V.positive("tau_thr", p["tau_thr"])
        for lo, hi in zip(lows, highs, strict=True):
            _check_box(lo, p[lo], hi, p[hi])

    return validate


def thruster_lag(
    tau: float = T200_LAG_S,
    *,
    n: int = 8,
    f_min: float | Sequence[float] = -T200_REVERSE_N,
    f_max: float | Sequence[float] = T200_REVERSE_N,
    name: str = "thrusters",
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
) -> Block:
    r"""Return n thrusters with force limits and a first-order lag.

    :math:`\tau_t\dot f_i = \mathrm{sat}_i(f_{c,i}) - f_i`, per thruster.

    Each thruster's force follows its command :math:`f_{c,i}` clipped to its own box
    :math:`[f_{min,i}, f_{max,i}]` with time constant :math:`\tau_t`; forces start at 0.

    Parameters
    ----------
    tau : float, default :data:`T200_LAG_S`
        Time constant :math:`\tau_t`, s; > 0. Parameter ``tau_thr``.
    n : int, default 8
        Number of thrusters, >= 1.
    f_min, f_max : float or sequence of n floats
        Each thruster's limits, N, ``f_min < 0 < f_max`` (one number: the same for all);
        default :math:`\mp` :data:`T200_REVERSE_N` (the attributes ``f_min`` and ``f_max``
        of a :class:`ThrusterAllocation` give an allocation's). Parameters ``f1_min``
        ... ``fn_min``, ``f1_max`` ... ``fn_max``.
    name : str, default 'thrusters'
        System name.
    inputs : list of n str, optional
        Commands, default ``['f1_c', ..., 'fn_c']``, N.
    outputs : list of n str, optional
        Forces (the states), default ``['f1', ..., 'fn']``, N.

    Returns
    -------
    Block
        Continuous time, n states.

    Raises
    ------
    ValueError
        If ``tau`` is not > 0, a limit is not finite, ``f_min`` is not < 0 or ``f_max``
        not > 0, the limits do not have n entries, or ``n < 1``.

    Examples
    --------
    >>> lag = thruster_lag(0.1, n=2, f_max=[10.0, 20.0], f_min=-10.0)
    >>> lag.dynamics(0.0, [0.0, 1.0], [50.0, 1.0]).tolist()  # clipped to 10 N; at rest
    [100.0, 0.0]
    """
    n = V.integer("n", n, minimum=1)
    inputs = signal_names("inputs", inputs, _indexed("f{i}_c", n))
    outputs = signal_names("outputs", outputs, _indexed("f{i}", n))
    lo, hi = _box(f_min, f_max, n)
    lows, highs = _lag_limits(n)
    params = {"tau_thr": tau}
    params |= {k: float(v) for k, v in zip(lows, lo, strict=True)}
    params |= {k: float(v) for k, v in zip(highs, hi, strict=True)}
    validator = _lag_validator(n)
    validator(params)

    def dynamics(t, x, u, p, m):
        tc = p["tau_thr"]
        return [(m.clip(u[i], p[lows[i]], p[highs[i]]) - x[i]) / tc for i in range(n)]

    return Block(
        dynamics,
        None,  # the outputs are the states
        params=params,
        inputs=inputs,
        outputs=outputs,
        states=list(outputs),
        name=name,
        validator=validator,
    )


def thrust_allocator(
    allocation: ThrusterAllocation | None = None,
    *,
    name: str = "allocator",
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
) -> Block:
    r"""Return the allocation :math:`\tau \mapsto f` (:class:`ThrusterAllocation`) as a block.

    Static: its outputs are the thruster-force commands for the wrench at its inputs, by
    the rule of :class:`ThrusterAllocation` (in a batch, each run's wrench on its own).

    Parameters
    ----------
    allocation : ThrusterAllocation, optional
        Layout, limits and failed thrusters; default the healthy Heavy with the T200's
        limits.
    name : str, default 'allocator'
        System name.
    inputs : list of 6 str, optional
        The wrench, default ``['tau_X', 'tau_Y', 'tau_Z', 'tau_K', 'tau_M', 'tau_N']``.
    outputs : list of n str, optional
        Force commands, default ``['f1_c', ..., 'fn_c']``, N.

    Returns
    -------
    Block
        Static, no parameters (the allocation is fixed when the block is made).

    Examples
    --------
    >>> alloc = thrust_allocator()
    >>> [round(float(v), 9) for v in alloc.output(0.0, [], [0, 0, -20.0, 0, 0, 0])][4:]
    [5.0, 5.0, 5.0, 5.0]
    """
    alloc = ThrusterAllocation() if allocation is None else allocation
    if not isinstance(alloc, ThrusterAllocation):
        raise TypeError(f"allocation must be a ThrusterAllocation, got {alloc!r}")
    n = alloc.matrix.shape[1]
    inputs = signal_names("inputs", inputs, [f"tau_{w}" for w in "XYZKMN"])
    outputs = signal_names("outputs", outputs, _indexed("f{i}_c", n))

    def output(t, x, u, p, m):
        if m is SCALAR:  # one run: the same kernel on arrays of one entry
            return [float(v[0]) for v in alloc.forces(list(u), ARRAY)]
        return alloc.forces(list(u), m)

    return Block(
        None,
        output,
        params={},
        inputs=inputs,
        outputs=outputs,
        states=[],
        name=name,
    )

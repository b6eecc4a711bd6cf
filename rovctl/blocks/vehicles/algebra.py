r"""Arithmetic on lists of signals that keeps exact zeros exact: the vehicle's matrices.

A signal is a float, a per-run NumPy array or a traced value of the compiled engine. The
vehicle's matrices have structural zeros (a CG at the body origin leaves
:math:`M` block-diagonal); kept as the float 0.0 they cost no array operation in a batch,
and the products of :func:`rovctl.blocks.vehicles.fossen.matvec` skip them. Arithmetic
only, no :func:`numpy.linalg`: one formula for every backend.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["inverse3", "is_zero", "mass_inverse_entries", "product", "total"]

Signal = float | np.ndarray


def is_zero(v) -> bool:
    """Return True for an exact Python zero: a term known to vanish, left out of sums.

    Parameters
    ----------
    v : float, numpy.ndarray or traced value
        A signal.

    Returns
    -------
    bool
        True only for the float 0.0 (an array is never "known" to be zero).
    """
    return v.__class__ is float and v == 0.0


def product(a, b):
    """Return ``a * b``, or 0.0 when either is an exact Python zero (a structural zero).

    Parameters
    ----------
    a, b : float, numpy.ndarray or traced value
        Factors.

    Returns
    -------
    signal
    """
    return 0.0 if is_zero(a) or is_zero(b) else a * b


def total(terms) -> Signal:
    """Return the sum of `terms` without its exact zeros (0.0 when nothing is left).

    Parameters
    ----------
    terms : iterable of signals
        Summands.

    Returns
    -------
    signal
    """
    acc = None
    for v in terms:
        if not is_zero(v):
            acc = v if acc is None else acc + v
    return 0.0 if acc is None else acc


def inverse3(a: Sequence[Sequence]) -> list[list]:
    """Return the inverse of a 3 x 3 matrix by its adjugate and determinant.

    Parameters
    ----------
    a : list of 3 lists of 3 signals
        An invertible matrix.

    Returns
    -------
    list of 3 lists of 3 signals
    """
    cof = [
        [
            total(
                [
                    product(a[(j + 1) % 3][(i + 1) % 3], a[(j + 2) % 3][(i + 2) % 3]),
                    -product(a[(j + 1) % 3][(i + 2) % 3], a[(j + 2) % 3][(i + 1) % 3]),
                ]
            )
            for j in range(3)
        ]
        for i in range(3)
    ]  # cof[i][j] = adj(a)[i][j], the (j, i) cofactor
    det = total([product(a[0][k], cof[k][0]) for k in range(3)])
    inv_det = 1.0 / det
    return [[product(cof[i][j], inv_det) for j in range(3)] for i in range(3)]


def mass_inverse_entries(rows: Sequence[Sequence]) -> list[list]:
    r"""Return the rows of :math:`M^{-1}` for the vehicle's :math:`M` (``mass_entries``).

    :math:`M = [[A, M_{12}], [M_{21}, M_{22}]]` with :math:`A = mI_3 + \mathrm{diag}(M_{a,u},
    M_{a,v}, M_{a,w})` diagonal, inverted by blocks through the Schur complement
    :math:`\Sigma = M_{22} - M_{21}A^{-1}M_{12}` (positive definite with :math:`M`):

    .. math::

       M^{-1} = \begin{bmatrix} A^{-1} + XΣ^{-1}Y & -XΣ^{-1} \\ -Σ^{-1}Y & Σ^{-1}
       \end{bmatrix}, \quad X = A^{-1}M_{12}, \quad Y = M_{21}A^{-1},

    :math:`\Sigma^{-1}` by its adjugate. Arithmetic only, so it is one formula for floats,
    per-run arrays and the compiled engine's traced values; an exact zero (a CG at the
    origin) stays the float 0.0, so the products with :math:`M^{-1}` skip it
    (``matvec``).

    Parameters
    ----------
    rows : list of 6 lists of 6 signals
        :math:`M` (``mass_entries``), whose upper-left block is diagonal.

    Returns
    -------
    list of 6 lists of 6 signals
        :math:`M^{-1}`, 1/kg, 1/(kg m), 1/(kg m^2).
    """
    ai = [1.0 / rows[i][i] for i in range(3)]
    m12 = [r[3:6] for r in rows[0:3]]
    m21 = [r[0:3] for r in rows[3:6]]
    x = [[product(ai[i], m12[i][j]) for j in range(3)] for i in range(3)]
    y = [[product(m21[i][j], ai[j]) for j in range(3)] for i in range(3)]
    schur = [
        [
            total([rows[3 + i][3 + j]] + [-product(m21[i][k], x[k][j]) for k in range(3)])
            for j in range(3)
        ]
        for i in range(3)
    ]
    s_inv = inverse3(schur)
    xs = [
        [total([product(x[i][k], s_inv[k][j]) for k in range(3)]) for j in range(3)]
        for i in range(3)
    ]
    sy = [
        [total([product(s_inv[i][k], y[k][j]) for k in range(3)]) for j in range(3)]
        for i in range(3)
    ]
    out = [[0.0] * 6 for _ in range(6)]
    for i in range(3):
        for j in range(3):
            xsy = total([product(xs[i][k], y[k][j]) for k in range(3)])
            out[i][j] = total([ai[i] if i == j else 0.0, xsy])
            out[i][3 + j] = product(-1.0, xs[i][j])
            out[3 + i][j] = product(-1.0, sy[i][j])
            out[3 + i][3 + j] = s_inv[i][j]
    return out

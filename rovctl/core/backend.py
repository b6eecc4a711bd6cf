"""Elementary functions shared by every block: sgn, sig^a and the two array backends.

Every equation in rovctl is written once, against a small namespace ``m`` that provides
``sin``, ``cos`` and ``sign``. Two namespaces exist:

* :data:`SCALAR` works on Python floats with :mod:`math` (the fast path used inside
  :func:`control.input_output_response`, where each block sees one state vector), and
* :data:`ARRAY` works on NumPy arrays (used when the same block functions are
  evaluated for a whole batch of runs at once: a signal is then an array over the batch).

Arithmetic operators, ``abs`` and ``**`` are shared by both, so an equation written
with ``m.sin``, ``m.cos``, ``m.sign`` and operators is valid for both.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np


def _sign_scalar(v: float) -> int:
    # Definition 3.1: sgn(0) = 0. int(): a NumPy scalar's comparisons give numpy.bool_,
    # which does not subtract.
    return int(v > 0.0) - int(v < 0.0)


SCALAR = SimpleNamespace(name="scalar", sin=math.sin, cos=math.cos, sign=_sign_scalar)
"""Backend for one run: Python floats and :mod:`math`."""

ARRAY = SimpleNamespace(name="array", sin=np.sin, cos=np.cos, sign=np.sign)
"""Backend for a batch of runs: NumPy arrays, one entry per run."""


def backend_for(x: np.ndarray) -> SimpleNamespace:
    """Return the backend that fits a block's state or input array.

    A one-dimensional array is the vector of one run (python-control's convention);
    a two-dimensional array ``(n_signals, n_runs)`` is a batch.
    """
    return SCALAR if np.ndim(x) <= 1 else ARRAY


def unpack(x: np.ndarray, m: SimpleNamespace):
    """Split a state or input array into its signals for backend ``m``."""
    return x.tolist() if m is SCALAR else list(x)


def sigpow(v, a, m):
    """Return ``sig^a(v) = |v|^a sgn(v)`` (Definition 3.1) with backend ``m``.

    The one definition of the odd power used by every equation; :func:`sig` is its
    public, array form.
    """
    return abs(v) ** a * m.sign(v)


class MemoArray:
    """The array backend :data:`ARRAY`, remembering ``sin``/``cos`` results.

    Within one right-hand-side evaluation of a batch, several blocks take ``sin`` of the
    same signal object (the plant, the disturbance and the controller all read the pitch
    angle); the result is computed once. The values are those of ``ARRAY.sin`` /
    ``ARRAY.cos`` bit for bit: only repeated calls on the identical object are served
    from the memo, which holds a reference to that object so its ``id`` cannot be reused,
    and is cleared before every evaluation.
    """

    name = "array"
    sign = staticmethod(np.sign)

    def __init__(self) -> None:
        self._sin: dict = {}
        self._cos: dict = {}

    def clear(self) -> None:
        """Forget every remembered result (call before each evaluation)."""
        self._sin.clear()
        self._cos.clear()

    def sin(self, x):
        """Return ``np.sin(x)``, computed once per signal object."""
        return _memo(self._sin, np.sin, x)

    def cos(self, x):
        """Return ``np.cos(x)``, computed once per signal object."""
        return _memo(self._cos, np.cos, x)


def _memo(table: dict, fn, x):
    """Return ``fn(x)`` from ``table`` (keyed by the identity of ``x``) or compute it."""
    hit = table.get(id(x))
    if hit is not None and hit[0] is x:
        return hit[1]
    r = fn(x)
    table[id(x)] = (x, r)
    return r


def sgn(x):
    """Return the sign function of Definition 3.1 (equation 3.1), with ``sgn(0) = 0``.

    Parameters
    ----------
    x : float or array_like
        Argument, any shape.

    Returns
    -------
    numpy.ndarray or float
        -1, 0 or 1 elementwise, same shape as `x`.

    Examples
    --------
    >>> import rovctl
    >>> rovctl.core.sgn([-2.0, 0.0, 3.0])
    array([-1.,  0.,  1.])
    """
    return np.sign(np.asarray(x, dtype=float))


def sig(x, a: float):
    """Return ``sig^a(x) = |x|^a sgn(x)`` (Definition 3.1), elementwise.

    The thesis writes fractional powers of signed errors (``e_1^{9/7}``, ``s^beta``);
    they are read as this odd extension, which keeps them real and sign-preserving.

    Parameters
    ----------
    x : float or array_like
        Argument, any shape.
    a : float
        Exponent, ``a >= 0``.

    Returns
    -------
    numpy.ndarray or float
        ``|x|^a sgn(x)``, same shape as `x`.

    Examples
    --------
    >>> import rovctl
    >>> rovctl.core.sig([-4.0, 0.0, 9.0], 0.5)
    array([-2.,  0.,  3.])
    """
    return sigpow(np.asarray(x, dtype=float), a, ARRAY)

"""Checks shared by every factory and entry point: clear errors, theorem-condition warnings.

The rules, used everywhere:

* a value that is not a real number (a string, ``None``, a bool, a complex number) is a
  :class:`TypeError` naming the argument;
* a real number outside the allowed range (non-finite, negative where it must be
  positive, ...) is a :class:`ValueError` naming the argument and the range;
* a value that is allowed but outside a theorem's hypotheses warns with
  :class:`TheoremConditionWarning`;
* a simulated state that becomes non-finite is a :class:`SimulationError` naming the time
  and the state; any other exception raised inside a user's function propagates as itself.
"""

from __future__ import annotations

import math
import numbers
import warnings
from collections.abc import Mapping, Sequence

import numpy as np


class SimulationError(RuntimeError):
    """A simulated state or signal became non-finite; the message names the time.

    Attributes
    ----------
    time : float or None
        Time of the first non-finite value, s (None when unknown).
    """

    def __init__(self, message: str, time: float | None = None) -> None:
        super().__init__(message)
        self.time = time


class FeedthroughError(RuntimeError):
    """A system's output changed with an input that its feedthrough map says it does not read.

    rovctl evaluates a loop's signals in one ordered pass, using which inputs each output
    reads directly (declared by rovctl's blocks, probed for other systems). If a probed
    map misses a dependence, the evaluation would use a stale signal; rovctl checks this
    along the run and raises this error instead, naming the system, output and time.
    """


class UnknownNameError(ValueError):
    """A key names no state, signal or parameter of the system.

    Attributes
    ----------
    name : str
        The key.
    """

    def __init__(self, message: str, name: str) -> None:
        super().__init__(message)
        self.name = name


class TheoremConditionWarning(UserWarning):
    """A value lies outside a theorem's hypotheses but is still simulable.

    The thesis's own simulation uses values its theorems exclude (for example
    ``alpha_{2i-1} = 0.6`` where Theorem 1 asks ``alpha_{2i-1} > 1``). rovctl warns with
    the condition's wording and runs anyway; what the run shows is then measured, not
    promised by the theorem.
    """


class PerRunFallbackWarning(RuntimeWarning):
    """A system's functions do not broadcast over a batch axis; it is evaluated run by run.

    :func:`rovctl.simulate_batch` evaluates every system of a loop for all runs at once,
    with states of shape ``(nstates, n_runs)``. A user's system written with ``math``
    functions or Python ``if`` on values cannot; it is then called once per run, which
    gives the same numbers, more slowly.
    """


class BackendFallbackWarning(RuntimeWarning):
    """``backend='auto'`` runs the NumPy engine: the loop cannot be compiled; says why.

    The compiled engine (:mod:`rovctl.engine.compiled`) runs a loop whose blocks are all
    rovctl blocks with kernels written against the namespace ``m``, when JAX is
    installed. Otherwise ``'auto'`` runs the NumPy engine, which gives the same numbers
    more slowly, and warns once per call naming what could not be compiled.
    """


# Python-float arithmetic raises instead of returning inf/nan: OverflowError for ``**``
# overflow, ValueError ("math domain error") for math.sin(inf). Both mean the state left
# the finite range -- but a ValueError with finite arguments is a bug, and propagates.
NONFINITE_ERRORS = (OverflowError, ValueError)


def all_finite(*vectors) -> bool:
    """Return True when every entry of every vector (lists or arrays of numbers) is finite."""
    for v in vectors:
        if not np.all(np.isfinite(np.asarray(v, dtype=float))):
            return False
    return True


def nonfinite_error(exc: BaseException, t, x, u) -> SimulationError | None:
    """Return the :class:`SimulationError` for ``exc`` raised at ``(t, x, u)``, or None.

    ``exc`` is a :data:`NONFINITE_ERRORS` instance from an evaluation of a block's
    equations. It means a non-finite state when it is an overflow, or when the state or
    input handed to the equations is itself non-finite; otherwise (a ``ValueError`` at a
    finite point) it is an ordinary error and None is returned, so the caller re-raises it.
    """
    try:
        finite = all_finite(x, u)
    except (TypeError, ValueError):
        finite = False
    if isinstance(exc, OverflowError) or not finite:
        return overflow(t, x)
    return None


def overflow(t, x) -> SimulationError:
    """Return the error for a non-finite evaluation of a block at time ``t``."""
    vals = ", ".join(f"{float(v):.10g}" for v in np.ravel(np.asarray(x, dtype=float)))
    return SimulationError(
        f"non-finite state at t = {float(t):.6g} s (overflow): x = [{vals}]", time=float(t)
    )


def number(name: str, value) -> float:
    """Return ``value`` as a float; ``TypeError`` naming ``name`` if it is not a real number.

    Real numbers are Python and NumPy integers and floats (and 0-d numeric arrays);
    strings, ``None``, bools and complex numbers are not.
    """
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        value = value.item()
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__} {value!r}")
    return float(value)


def finite(name: str, value) -> float:
    """Return ``value`` as a float; ``TypeError`` if not a number, ``ValueError`` if not finite."""
    v = number(name, value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be a finite real number, got {value!r}")
    return v


def range_pair(name: str, spec, *, strict: bool = False) -> tuple[float, float]:
    """Return a range ``(low, high)`` as floats: a pair of finite numbers, low <= high.

    The one rule of every range rovctl takes (the audits' draws, a sweep's random
    entries, the tuning's search ranges).

    Parameters
    ----------
    name : str
        How the message names the range, e.g. ``"ranges['plant_theta']"``.
    spec : sequence of 2 numbers
        The range.
    strict : bool, default False
        Require low < high (a search range of positive width).

    Returns
    -------
    tuple of 2 floats

    Raises
    ------
    ValueError
        For a `spec` that is not a pair, a non-finite bound, or low > high (low >= high
        with `strict`).
    TypeError
        For a bound that is not a number.

    Examples
    --------
    >>> range_pair("ranges['a']", (0, 2))
    (0.0, 2.0)
    """
    try:
        if isinstance(spec, (str, bytes)):
            raise TypeError
        lo, hi = spec
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair (low, high), got {spec!r}") from None
    lo = finite(f"{name} low", lo)
    hi = finite(f"{name} high", hi)
    if (lo >= hi) if strict else (lo > hi):
        rel = ">=" if strict else ">"
        raise ValueError(
            f"{name}: low = {lo:g} {rel} high = {hi:g}; give a range (low, high) with low "
            f"{'<' if strict else '<='} high"
        )
    return lo, hi


def positive(name: str, value, *, strict: bool = True) -> float:
    """Check ``value > 0`` (``>= 0`` with ``strict=False``)."""
    v = finite(name, value)
    if (v <= 0.0) if strict else (v < 0.0):
        rng = "> 0" if strict else ">= 0"
        raise ValueError(f"{name} must be {rng}, got {value!r}")
    return v


def nonnegative(name: str, value) -> float:
    """Check ``value >= 0``."""
    return positive(name, value, strict=False)


def is_number(v) -> bool:
    """Return True for a real number (int, float or NumPy number; not a bool)."""
    return isinstance(v, (int, float, np.number)) and not isinstance(v, (bool, np.bool_))


def same_value(a, b) -> bool:
    """Return True when two numbers or arrays are equal, NaN equal to NaN."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return bool(np.array_equal(a, b, equal_nan=True))
    return a == b or (a != a and b != b)


def same_param(a, b) -> bool:
    """Return True when two parameter values are equal (callables only when identical)."""
    if a is b:
        return True
    if callable(a) or callable(b):
        return False
    try:
        return bool(np.all(a == b))
    except (TypeError, ValueError):
        return False


def renamed(where: str, new: str, value, old: str, old_value, *, why: str = ""):
    """Return a keyword given by its current name or by its deprecated one (with a warning).

    Parameters
    ----------
    where : str
        The function, for messages.
    new, old : str
        Current and deprecated keyword names.
    value, old_value : object
        Their values (None when not given).
    why : str, optional
        Said in the deprecation message.

    Returns
    -------
    object
        The value given.

    Raises
    ------
    TypeError
        When both names are given.
    """
    if old_value is None:
        return value
    if value is not None:
        raise TypeError(f"{where}: give {new} only ({old} is its deprecated alias)")
    warnings.warn(
        f"{where}({old}=...) is deprecated; use {new}={why}",
        DeprecationWarning,
        stacklevel=user_stacklevel(),
    )
    return old_value


def given_name(new: str, value, old: str, old_value) -> str:
    """Return the name a keyword was given by: its deprecated one if only that was used.

    Messages about a value name what the user wrote (``n_runs``, not ``n_samples``).

    Parameters
    ----------
    new, old : str
        Current and deprecated keyword names.
    value, old_value : object
        Their values (None when not given).

    Returns
    -------
    str
        `old` when only `old_value` was given, else `new`.

    Examples
    --------
    >>> given_name("k2", None, "alpha2", 4.0), given_name("k2", 4.0, "alpha2", None)
    ('alpha2', 'k2')
    """
    return old if old_value is not None and value is None else new


def deprecated_attributes(module: str, names: Mapping[str, tuple[str, object]]):
    """Return a module ``__getattr__`` answering former attribute names with a warning.

    Parameters
    ----------
    module : str
        The module's ``__name__``.
    names : mapping
        ``{former name: (current name, value)}``.

    Returns
    -------
    callable
        To assign to the module's ``__getattr__``.
    """

    def __getattr__(name: str):
        if name in names:
            new, value = names[name]
            warnings.warn(
                f"{module.rsplit('.', 1)[-1]}.{name} is deprecated; use {new}",
                DeprecationWarning,
                stacklevel=2,
            )
            return value
        raise AttributeError(f"module {module!r} has no attribute {name!r}")

    return __getattr__


def guard_nonfinite(fn):
    """Wrap python-control's ``fn(t, x, u, params)``: an overflow is a SimulationError.

    A :data:`NONFINITE_ERRORS` exception becomes a :class:`SimulationError` naming the
    time when it means a non-finite state (see :func:`nonfinite_error`); any other
    exception propagates as itself.
    """

    def guarded(t, x, u, params):
        try:
            return fn(t, x, u, params)
        except NONFINITE_ERRORS as exc:
            err = nonfinite_error(exc, t, x, u)
            if err is None:
                raise
            raise err from None

    return guarded


def nonzero(name: str, value) -> float:
    """Check ``value != 0``."""
    v = finite(name, value)
    if v == 0.0:
        raise ValueError(f"{name} must be nonzero (the control gain divides by it), got 0")
    return v


def open_interval(name: str, value, lo: float, hi: float) -> float:
    """Check ``lo < value < hi``."""
    v = finite(name, value)
    if not lo < v < hi:
        raise ValueError(f"{name} must lie in the open interval ({lo:g}, {hi:g}), got {value!r}")
    return v


def integer(name: str, value, *, minimum: int | None = None) -> int:
    """Return ``value`` as an int: ``TypeError`` unless an integer, ``ValueError`` if too small."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__} {value!r}")
    v = int(value)
    if minimum is not None and v < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return v


def number_array(name: str, value, *, ndim: int | None = None) -> np.ndarray:
    """Return ``value`` as a float array; ``TypeError`` unless every entry is a real number.

    Empty arrays and non-finite entries are ``ValueError``; with ``ndim`` the array must
    have that many dimensions (a 0-d value is returned as shape ``()``).
    """
    if np.ndim(value) == 0 and not (isinstance(value, np.ndarray) and value.dtype.kind in "iuf"):
        return np.asarray(number(name, value))
    arr = np.asarray(value)
    if arr.dtype == object:
        for v in arr.reshape(-1):
            number(f"{name} entries", v)
        arr = arr.astype(float)
    if arr.dtype.kind not in "iuf":
        raise TypeError(
            f"{name} must hold real numbers, got an array of {arr.dtype} ({value!r:.60})"
        )
    arr = arr.astype(float)
    if arr.size == 0:
        raise ValueError(f"{name} is empty; give at least one value")
    if ndim is not None and arr.ndim != ndim:
        raise ValueError(f"{name} must be {ndim}-dimensional, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = np.flatnonzero(~np.isfinite(arr.reshape(-1)))[0]
        raise ValueError(f"{name} must be finite, got {arr.reshape(-1)[bad]!r} at entry {bad}")
    return arr


def user_stacklevel() -> int:
    """Return the ``stacklevel`` that points a warning at the first caller outside rovctl.

    Warnings raised deep inside rovctl (a parameter resolved for a batch run, a block
    validated on python-control's own path) are attributed to the user's line.
    """
    import sys

    frame = sys._getframe(1)
    level = 1
    while frame is not None:
        name = frame.f_globals.get("__name__", "")
        if not (name == "rovctl" or name.startswith("rovctl.")):
            return level
        frame = frame.f_back
        level += 1
    return level


def theorem(condition: bool, message: str, stacklevel: int = 3) -> None:
    """Warn with :class:`TheoremConditionWarning` when ``condition`` is false."""
    if not condition:
        warnings.warn(message, TheoremConditionWarning, stacklevel=stacklevel)


def known_keys(name: str, params: Mapping, allowed) -> None:
    """Raise if ``params`` has keys outside ``allowed``."""
    unknown = sorted(set(params) - set(allowed))
    if unknown:
        raise ValueError(f"{name}: unknown parameter(s) {unknown}; allowed: {sorted(allowed)}")


def one_of(name: str, value, allowed: Sequence[str]) -> str:
    """Return ``value`` if it is one of ``allowed`` (strings); ``ValueError`` otherwise."""
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"{name} must be one of {list(allowed)}, got {value!r}")
    return value

"""Elementary functions shared by every block: sgn, sig^a and the backends they run on.

Every equation in rovctl is written once, against a small namespace ``m`` that provides
``sin``, ``cos``, ``sign``, ``where(cond, a, b)``, ``clip(v, lo, hi)``, ``round(v)``
(halves to even), ``power(x, a)`` (``x ** a`` for ``x >= 0``), ``take(table, index,
axis)`` (entries of a constant table at integer indices, :func:`numpy.take`) and
``number(v)`` (a value as the backend's number). Three namespaces exist:

* :data:`SCALAR` works on Python floats with :mod:`math` (the fast path used inside
  :func:`control.input_output_response`, where each block sees one state vector),
* :data:`ARRAY` works on NumPy arrays (used when the same block functions are
  evaluated for a whole batch of runs at once: a signal is then an array over the batch),
* :func:`jax_namespace` works on JAX arrays inside a compiled program
  (:mod:`rovctl.engine.compiled`); JAX is an optional extra, imported on first use.

Arithmetic operators, ``abs`` and ``**`` are shared by all, so an equation written
with ``m.sin``, ``m.cos``, ``m.sign``, ``m.where`` and operators (never Python ``if`` on a
value, nor ``float()``) is valid for all. ``m.time`` is the namespace for functions of
time alone: ``t`` is one number for every run, so both NumPy backends evaluate them with
:data:`SCALAR` (the same floats on every path), and the compiled one with itself. A
block's host-side sequence (seeded noise, :class:`SampledSequence`) is read with
``m.time.sequence(seq, t)``: :data:`SCALAR` computes it, the compiled engine reads a table
of it computed before the run. A discrete block reads its own sample time ``Ts`` as
``m.time.period(Ts)``: every namespace returns ``Ts`` itself, except the compiled engine's
inside a sampled loop's program, where the sample time is an input of the program (one
program for the loop at every sample time, :mod:`rovctl.engine.compiled_sampled`).
"""

from __future__ import annotations

import importlib.util
import math
import operator
import os
from collections.abc import Mapping
from types import SimpleNamespace

import numpy as np

from .vector_math import vector_functions

JAX_EXTRA = "pip install 'rovctl[jax]'"
"""How to install the optional compiled backend (named by the error when it is missing)."""


def _sign_scalar(v: float) -> int:
    # Definition 3.1: sgn(0) = 0. int(): a NumPy scalar's comparisons give numpy.bool_,
    # which does not subtract.
    return int(v > 0.0) - int(v < 0.0)


def _where_scalar(cond, a, b):
    """Return ``a`` where ``cond`` holds, else ``b`` (both are evaluated, as in NumPy)."""
    return a if cond else b


def _clip_scalar(v, lo, hi):
    """Return ``v`` clipped to ``[lo, hi]`` (NaN stays NaN)."""
    return min(max(v, lo), hi)


def _round_scalar(v) -> float:
    """Return ``v`` rounded to the nearest integer, halves to even (NaN stays NaN)."""
    return float(np.round(v))


SCALAR = SimpleNamespace(
    name="scalar",
    sin=math.sin,
    cos=math.cos,
    sign=_sign_scalar,
    where=_where_scalar,
    clip=_clip_scalar,
    round=_round_scalar,
    power=operator.pow,
    take=lambda a, i, axis: np.take(a, int(i), axis=axis),
    number=float,
)
"""Backend for one run: Python floats and :mod:`math`."""
SCALAR.time = SCALAR


def _period(Ts):
    """Return a discrete block's sample time ``Ts`` (``m.time.period`` off a sampled program)."""
    return Ts


SCALAR.period = _period


class SampledSequence:
    r"""A sequence :math:`w_k` of a discrete-time block, read at the sample of time ``t``.

    The one rule by which a block's host-side sequence (the seeded noise of
    :func:`rovctl.blocks.sensor_noise`) is read: sample :math:`k = \max(0,
    \mathrm{round}(t / T_s))` (halves to even), so the values are a function of the sample
    index only. A kernel reads it with ``m.time.sequence(seq, t)``; :data:`SCALAR` (every
    NumPy path) calls `value`, the compiled engine (:mod:`rovctl.engine.compiled`) reads
    the same values from :meth:`table`, computed before the run and passed in as an input
    of the program (no second random number generator).

    Parameters
    ----------
    Ts : float
        Sample time, s; > 0.
    value : callable ``value(k) -> float``
        The sequence at sample ``k >= 0`` (deterministic in ``k``).
    """

    def __init__(self, Ts: float, value) -> None:
        self.Ts = float(Ts)
        self.value = value

    def index(self, t, m):
        """Return the sample of time ``t`` (s) for backend ``m``, as a float of the backend."""
        return m.clip(m.round(t / m.time.period(self.Ts)), 0.0, math.inf)

    def at(self, t) -> float:
        """Return the sequence at the sample of time ``t``, s."""
        return float(self.value(int(self.index(float(t), SCALAR))))

    def table(self, t_last: float) -> np.ndarray:
        """Return the values at samples 0 to ``index(t_last)``, shape (k + 1,)."""
        k = int(self.index(float(t_last), SCALAR))
        return np.array([float(self.value(j)) for j in range(k + 1)], dtype=float)


SCALAR.sequence = lambda seq, t: seq.at(t)

_ARRAY_FUNCTIONS = ("sin", "cos", "sign", "where", "clip", "round", "take")
"""The functions of a namespace ``m`` taken by name from an array module (NumPy, JAX)."""


def _of_module(name: str, module, **extra) -> SimpleNamespace:
    """Return a namespace whose functions (sin, cos, ...) are those of an array module."""
    return SimpleNamespace(name=name, **{f: getattr(module, f) for f in _ARRAY_FUNCTIONS}, **extra)


ARRAY = _of_module("array", np, power=np.power, number=float, time=SCALAR)
"""Backend for a batch of runs: NumPy arrays, one entry per run."""


COMPILE_CACHE_ENV = "ROVCTL_COMPILE_CACHE"
"""Environment variable of the command line's compilation cache: a directory, or ``off``."""


def compile_cache_environment(environ: Mapping[str, str]) -> dict[str, str]:
    """Return the JAX variables that give the command line a persistent compilation cache.

    ``rovctl`` (the command line, a process of its own) keeps the compiled programs in
    JAX's persistent compilation cache, so that a second ``rovctl reproduce`` skips their
    compilation: the directory ``$ROVCTL_COMPILE_CACHE``, by default
    ``$XDG_CACHE_HOME/rovctl/jax`` (``~/.cache/rovctl/jax``); ``ROVCTL_COMPILE_CACHE=off``
    turns it off. A ``JAX_COMPILATION_CACHE_DIR`` already set is the user's own choice
    and is left as it is. The library never sets it: JAX's configuration belongs to the
    program that imports rovctl.

    Parameters
    ----------
    environ : mapping of str to str
        The process's environment (``os.environ``).

    Returns
    -------
    dict of str to str
        The variables to set before JAX is imported (empty: none), for
        ``JAX_COMPILATION_CACHE_DIR`` and ``JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS``
        (0: every program is kept; rovctl's compile in about a second each).

    Examples
    --------
    >>> compile_cache_environment({"ROVCTL_COMPILE_CACHE": "off"})
    {}
    >>> compile_cache_environment({"ROVCTL_COMPILE_CACHE": "/tmp/c"})["JAX_COMPILATION_CACHE_DIR"]
    '/tmp/c'
    """
    if "JAX_COMPILATION_CACHE_DIR" in environ:
        return {}
    where = environ.get(COMPILE_CACHE_ENV, "")
    if where.strip().lower() == "off":
        return {}
    if not where:
        home = environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        where = os.path.join(home, "rovctl", "jax")
    return {
        "JAX_COMPILATION_CACHE_DIR": where,
        "JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS": "0",
    }


def load_jax() -> tuple:
    """Return the modules ``(jax, jax.numpy)``, importing them on first use.

    JAX is an optional extra of rovctl (the compiled engine, :mod:`rovctl.engine.compiled`);
    this is the one place that imports it.

    Returns
    -------
    tuple of module
        ``(jax, jax.numpy)``.

    Raises
    ------
    ImportError
        When JAX is not installed, naming the extra to install (:data:`JAX_EXTRA`).
    """
    try:
        import jax
        import jax.numpy as jnp
    except ImportError as exc:
        raise ImportError(
            f"backend='jax' needs JAX, an optional extra of rovctl: {JAX_EXTRA}"
        ) from exc
    return jax, jnp


def jax_available() -> bool:
    """Return whether JAX can be imported (without importing it).

    Returns
    -------
    bool
        True when the optional extra is installed.
    """
    try:
        return importlib.util.find_spec("jax") is not None
    except (ImportError, ValueError):  # a broken or blocked installation
        return False


def jax_namespace() -> SimpleNamespace:
    """Return the compiled backend: the namespace ``m`` over :mod:`jax.numpy`.

    The same functions as :data:`SCALAR` and :data:`ARRAY` (``sin``, ``cos``, ``sign``,
    ``where``, ``clip``, ``round``, ``take``, ``power``, ``number``; ``time`` is itself,
    with ``period``), for equations traced into a compiled program. Values are float64
    inside the compiled engine's x64 scope. ``sin``, ``cos`` and the logarithm inside
    ``power`` are those of :mod:`rovctl.core.vector_math` for arrays (polynomials XLA
    vectorises, within 1 ulp of the C library's), :mod:`jax.numpy`'s for numbers.

    Returns
    -------
    types.SimpleNamespace
        The namespace (built once).

    Raises
    ------
    ImportError
        When JAX is not installed (:func:`load_jax`).
    """
    global _JAX
    if _JAX is None:
        jax, jnp = load_jax()
        vf = vector_functions(jnp, jax.lax)
        ns = _of_module(
            "jax",
            jnp,
            power=_jax_power(jnp, vf.log),
            number=lambda v: jnp.asarray(v, dtype=jnp.float64),
        )
        ns.sin, ns.cos = vf.sin, vf.cos
        ns.time = ns
        ns.period = _period
        _JAX = ns
    return _JAX


_JAX: SimpleNamespace | None = None


def _jax_power(jnp, log):
    r"""Return the compiled backend's ``power(x, a)`` for :math:`x \ge 0`: :math:`e^{a\ln x}`.

    XLA evaluates a float64 ``x ** a`` with a traced exponent by the C library's ``pow``,
    one element at a time; :math:`\exp(a \ln x)` runs on XLA's vectorised ``exp`` and
    `log`, the vectorisable logarithm of :mod:`rovctl.core.vector_math` (XLA's own calls
    the C library per element). The two differ by a few units in the last place of
    :math:`a\ln x` (relative :math:`\sim 10^{-15}`). For the contract :math:`x \ge 0`,
    :math:`a \ge 0` (the designs' exponents; :func:`sig` asks the same) it gives what
    ``pow`` gives: 1 for :math:`a = 0` (whatever `x`), 0 for :math:`x = 0 < a`, inf for
    :math:`x = \infty`, NaN for a NaN `x`; outside it, inf at 0 for a negative exponent,
    as ``pow``, and NaN for a negative `x` (``pow`` is real there only for an integer
    exponent).
    """

    def power(x, a):
        # log(0) = -inf, and exp(a * -inf) = 0 for a > 0: only a = 0 needs its own value
        return jnp.where(a == 0, 1.0, jnp.exp(a * log(x)))

    return power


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
    return m.power(abs(v), a) * m.sign(v)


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
    where = staticmethod(np.where)
    clip = staticmethod(np.clip)
    round = staticmethod(np.round)
    power = staticmethod(np.power)
    take = staticmethod(np.take)
    number = staticmethod(float)
    time = SCALAR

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

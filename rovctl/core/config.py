"""rovctl's configurable defaults: :data:`defaults`, :func:`set_defaults`, :func:`reset_defaults`.

Modelled on python-control's ``control.config.defaults`` / ``control.set_defaults``: one
dict of the values an argument left at ``None`` takes. It holds one entry today:

``'backend'``
    The engine of the batch engine (:func:`rovctl.simulate_batch`), sweeps, audits,
    tunings and the studies of ``rovctl reproduce``: ``'numpy'``, ``'jax'`` (compiled,
    :mod:`rovctl.engine.compiled`) or ``'auto'`` (compiled when JAX is installed and the
    loop compiles, else NumPy with one :class:`~rovctl.core.BackendFallbackWarning`).
    Default ``'auto'``, or the environment variable ``ROVCTL_BACKEND`` when it is set
    (read when rovctl is imported and again by :func:`reset_defaults`). The environment
    variable is checked when a default is first used, and a bad value is refused then,
    naming it. :func:`rovctl.simulate` is not affected: its own default stays the
    python-control path (``backend='numpy'``).

A value given to :func:`set_defaults` is checked at once and wins over the environment.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator

__all__ = [
    "BACKENDS",
    "BACKEND_ENV",
    "check_backend",
    "default_backend",
    "defaults",
    "reset_defaults",
    "resolve_backend",
    "set_defaults",
    "using_defaults",
]

BACKENDS = ("numpy", "jax", "auto")
"""The engines: NumPy, compiled (JAX, :mod:`rovctl.engine.compiled`), or compiled if it can be."""

BACKEND_ENV = "ROVCTL_BACKEND"
"""The environment variable that sets the default backend (one of :data:`BACKENDS`)."""

_BUILTIN = {"backend": "auto"}


def _initial() -> tuple[dict, dict]:
    """Return the defaults and, for each, where it came from (for error messages)."""
    values, source = dict(_BUILTIN), {}
    env = os.environ.get(BACKEND_ENV)
    if env is not None and env.strip():
        values["backend"] = env.strip()
        source["backend"] = f"the environment variable {BACKEND_ENV}"
    return values, source


defaults, _SOURCE = _initial()
"""dict: the current defaults, by name (see the module's description)."""


def check_backend(backend: str, what: str = "backend") -> str:
    """Check a ``backend`` value.

    Parameters
    ----------
    backend : str
        One of :data:`BACKENDS`.
    what : str, default 'backend'
        How to name the value in the message.

    Returns
    -------
    str
        The backend.

    Raises
    ------
    ValueError
        For any other value, naming the allowed ones.
    """
    if not isinstance(backend, str) or backend not in BACKENDS:
        raise ValueError(f"{what} must be one of {list(BACKENDS)}, got {backend!r}")
    return backend


def default_backend() -> str:
    """Return the configured default backend (``defaults['backend']``), checked.

    Returns
    -------
    str
        One of :data:`BACKENDS`.

    Raises
    ------
    ValueError
        When the value (from ``ROVCTL_BACKEND``, or put into :data:`defaults` by hand) is
        not one of :data:`BACKENDS`; the message names where it came from.
    """
    what = _SOURCE.get("backend", "rovctl.config.defaults['backend']")
    return check_backend(defaults["backend"], what)


def resolve_backend(backend: str | None) -> str:
    """Return `backend`, or the configured default for None; checked.

    Parameters
    ----------
    backend : str or None
        One of :data:`BACKENDS`, or None for :func:`default_backend`.

    Returns
    -------
    str
        One of :data:`BACKENDS`.

    Raises
    ------
    ValueError
        For a value that is not one of :data:`BACKENDS`.
    """
    return default_backend() if backend is None else check_backend(backend)


def set_defaults(*, backend: str | None = None) -> None:
    """Set rovctl's defaults (python-control's ``control.set_defaults``, for rovctl).

    Parameters
    ----------
    backend : {'numpy', 'jax', 'auto'}, optional
        The default engine of the batch engine, sweeps, audits, tunings and
        ``rovctl reproduce``; None leaves it as it is.

    Returns
    -------
    None

    Raises
    ------
    ValueError
        For a backend that is not one of :data:`BACKENDS`.

    Examples
    --------
    >>> import rovctl
    >>> rovctl.set_defaults(backend="numpy")
    >>> rovctl.config.defaults["backend"]
    'numpy'
    >>> rovctl.config.reset_defaults()
    """
    if backend is not None:
        defaults["backend"] = check_backend(backend)
        _SOURCE.pop("backend", None)


def reset_defaults() -> None:
    """Restore the defaults: the built-in ones, or ``ROVCTL_BACKEND`` when it is set.

    Returns
    -------
    None
    """
    values, source = _initial()
    defaults.clear()
    defaults.update(values)
    _SOURCE.clear()
    _SOURCE.update(source)


@contextlib.contextmanager
def using_defaults(*, backend: str | None = None) -> Iterator[None]:
    """Set defaults inside a ``with`` block and restore the previous ones after it.

    Parameters
    ----------
    backend : {'numpy', 'jax', 'auto'}, optional
        As in :func:`set_defaults`.

    Returns
    -------
    contextlib.AbstractContextManager
        Entered, it yields None; the previous defaults are back on exit.
    """
    saved, source = dict(defaults), dict(_SOURCE)
    try:
        set_defaults(backend=backend)
        yield
    finally:
        defaults.clear()
        defaults.update(saved)
        _SOURCE.clear()
        _SOURCE.update(source)

"""The command line's shared option parsing: values, ranges, journals, errors.

Every subcommand reads ``NAME=VALUE``, ``NAME=LOW:HIGH``, ``--out``/``--resume`` and
``--quiet`` through these helpers, so that each option means and fails the same way
everywhere (a :class:`ValueError` here is one line on stderr and exit code 2,
:func:`rovctl.cli.main`).
"""

from __future__ import annotations

import argparse
import os
import re
from collections.abc import Sequence


class UsageError(Exception):
    """A command line argparse refused: one line on stderr, exit code 2."""


class Parser(argparse.ArgumentParser):
    """The command line's parser: an error is a :class:`UsageError`, not a usage dump."""

    def error(self, message):
        """Raise :class:`UsageError` with argparse's message (one line, exit code 2)."""
        raise UsageError(message)


# Options that take a value which may be a negative number ("--x0 -1,2").
_VALUE_OPTIONS = tuple(
    "--x0 --param --gain --vary --range --t-final --dt --tol --seed --runs".split()
)
_NEGATIVE = re.compile(r"^-(\d|\.\d|inf|nan)", re.IGNORECASE)


def join_negative_values(argv: Sequence[str]) -> list[str]:
    """Write ``--opt -1,2`` as ``--opt=-1,2`` so that argparse takes it as a value.

    Parameters
    ----------
    argv : sequence of str
        The command line's arguments.

    Returns
    -------
    list of str
        The arguments, a negative value of a value option joined to it.
    """
    out: list[str] = []
    args = list(argv)
    i = 0
    while i < len(args):
        a = args[i]
        if a in _VALUE_OPTIONS and i + 1 < len(args) and _NEGATIVE.match(args[i + 1]):
            out.append(f"{a}={args[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def plots_dir(path: str | None) -> str | None:
    """Check (and create) a ``--plots`` directory before any computation.

    Parameters
    ----------
    path : str or None
        The directory (None: no figures).

    Returns
    -------
    str or None
        `path`.

    Raises
    ------
    ValueError
        For a file, a directory that cannot be created, or one not writable.
    """
    if path is None:
        return None
    if os.path.exists(path) and not os.path.isdir(path):
        raise ValueError(f"--plots {path!r} is a file, not a directory")
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"--plots {path!r} cannot be created: {exc.strerror}") from None
    if not os.access(path, os.W_OK):
        raise ValueError(f"--plots {path!r} is not writable")
    return path


def progress_flag(args) -> bool | None:
    """Return the library's `progress` for the parsed options.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    bool or None
        False with ``--quiet``, else None (a bar when stderr is a terminal).
    """
    return False if getattr(args, "quiet", False) else None


def parse_param(text: str, option: str = "--param") -> tuple[str, float]:
    """Return ``(name, value)`` of a ``NAME=VALUE`` option.

    Parameters
    ----------
    text : str
        The option's value, ``NAME=VALUE`` (VALUE a number or a fraction ``P/Q``).
    option : str, default '--param'
        The option, as the errors name it.

    Returns
    -------
    tuple of (str, float)

    Raises
    ------
    ValueError
        For a text of another form, or a value that is not a number.
    """
    name, sep, value = text.partition("=")
    if not sep or not name:
        raise ValueError(f"{option} must look like NAME=VALUE, got {text!r}")
    try:
        return name.strip(), number(value)
    except (ValueError, ZeroDivisionError):
        raise ValueError(
            f"{option} {name}: value must be a number or a fraction P/Q, got {value!r}"
        ) from None


def number(text: str) -> float:
    """Read a number, or a fraction ``P/Q`` of two (an exponent such as ``1/3``).

    Parameters
    ----------
    text : str
        The number.

    Returns
    -------
    float

    Raises
    ------
    ValueError, ZeroDivisionError
        For a text that is not a number, or ``Q = 0``.
    """
    num, sep, den = text.partition("/")
    return float(num) / float(den) if sep else float(text)


def parse_floats(text: str, name: str) -> list[float]:
    """Return the comma-separated numbers of an option.

    Parameters
    ----------
    text : str
        ``v1,v2,...``.
    name : str
        The option, as the errors name it.

    Returns
    -------
    list of float

    Raises
    ------
    ValueError
        For an entry that is not a number.
    """
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise ValueError(f"{name} must be comma-separated numbers, got {text!r}") from None


def parse_vary(text: str):
    """Read ``--vary``: ``NAME=LOW:HIGH`` (uniform draw) or ``NAME=v1,v2,...`` (grid).

    Parameters
    ----------
    text : str
        The option's value.

    Returns
    -------
    tuple
        ``(name, (low, high))`` or ``(name, [v1, v2, ...])``.

    Raises
    ------
    ValueError
        For a text of another form.
    """
    name, sep, value = text.partition("=")
    name = name.strip()
    if not sep or not name or not value:
        raise ValueError(f"--vary must look like NAME=LOW:HIGH or NAME=v1,v2,..., got {text!r}")
    if ":" in value:
        parts = value.split(":")
        if len(parts) != 2:
            raise ValueError(f"--vary {name}: a range is LOW:HIGH, got {value!r}")
        return name, low_high(parts, value, f"--vary {name}")
    return name, parse_floats(value, f"--vary {name}")


def low_high(parts: list[str], value: str, what: str) -> tuple[float, float]:
    """Return ``(LOW, HIGH)`` of a ``LOW:HIGH`` value.

    Parameters
    ----------
    parts : list of 2 str
        The value split at ``:``.
    value : str
        The value, for the message.
    what : str
        The option, as the errors name it.

    Returns
    -------
    tuple of 2 floats

    Raises
    ------
    ValueError
        For a bound that is not a number.
    """
    try:
        lo, hi = (float(v) for v in parts)
    except ValueError:
        raise ValueError(f"{what}: LOW and HIGH must be numbers, got {value!r}") from None
    return lo, hi


def parse_range(text: str, option: str = "--range") -> tuple[str, tuple[float, float]]:
    """Return ``(name, (low, high))`` of a ``NAME=LOW:HIGH`` option.

    Parameters
    ----------
    text : str
        The option's value.
    option : str, default '--range'
        The option, as the errors name it (``--vary`` for the tuning's ranges).

    Returns
    -------
    tuple

    Raises
    ------
    ValueError
        For a text of another form.
    """
    name, sep, value = text.partition("=")
    parts = value.split(":")
    if not sep or not name.strip() or len(parts) != 2:
        raise ValueError(f"{option} must look like NAME=LOW:HIGH, got {text!r}")
    return name.strip(), low_high(parts, value, f"{option} {name.strip()}")


def add_journal(p, chunk: str) -> None:
    """Add ``--out FILE`` and ``--resume`` (a long job's journal) to a subcommand.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    chunk : str
        What the journal appends (``'chunk'``, ``'generation'``), for the help.
    """
    p.add_argument("--out", metavar="FILE", help=f"append each finished {chunk} to FILE")
    p.add_argument("--resume", action="store_true", help="continue the journal FILE of --out")


def add_audit_draws(p, names: str, example: str) -> None:
    """Add an audit's ``--runs``, ``--seed``, ``--range`` and ``--param``.

    :func:`audit_ranges` reads them.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The subcommand's parser.
    names : str
        What NAME can be, for the help.
    example : str
        An example of ``--param``, for the help.
    """
    p.add_argument("--runs", type=int, required=True, help="number of runs N (>= 1)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument(
        "--range",
        action="append",
        metavar="NAME=LOW:HIGH",
        help="uniform draw replacing the default draw of the same name (the other defaults "
        f"stay), repeatable (NAME: {names})",
    )
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help=f"fixed value for every run, repeatable (e.g. {example}); the default draws stay",
    )


def audit_ranges(args) -> dict[str, tuple[float, float]]:
    """Return an audit's draws: ``--range``, and ``--param`` as draws of one value.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    dict of str to (float, float)

    Raises
    ------
    ValueError
        For a name given both as ``--range`` and ``--param``, or a malformed option.
    """
    ranges = dict(parse_range(r) for r in args.range) if args.range else {}
    for name, value in (parse_param(t) for t in args.param):
        if name in ranges:
            raise ValueError(f"--param {name}: also given as --range; give one of them")
        ranges[name] = (value, value)  # a fixed override: a draw of one value
    return ranges


def given_backend(args) -> dict:
    """Return the keyword of ``--backend`` for a library call.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    dict
        ``{'backend': ...}`` when ``--backend`` is given, else ``{}`` (the function's own
        default).
    """
    return {} if args.backend is None else {"backend": args.backend}

"""Per-run tables and their exports, one format for every result of many runs.

:class:`RunTable` is the base of :class:`rovctl.BatchResult`, :class:`rovctl.SweepResult`
and the audit's per-run table: columns of one value per run, exported the same way by
every result: ``as_dict()`` (strict-JSON-ready data), ``to_json(path=None)`` (its text,
written to `path` when given) and ``to_csv(path=None)``.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import warnings
from collections.abc import Mapping
from typing import ClassVar

import numpy as np

__all__ = ["AliasDict", "Exportable", "MetricTable", "RunTable", "jsonable"]


def jsonable(value):
    """Return ``value`` as strict-JSON data: non-finite numbers become ``None``.

    Parameters
    ----------
    value : object
        Nested dicts, lists, tuples, NumPy arrays and scalars, numbers, strings.

    Returns
    -------
    object
        The same structure with plain Python types.

    Examples
    --------
    >>> from rovctl.core.records import jsonable
    >>> jsonable({"a": float("inf"), "b": (1, 2.5)})
    {'a': None, 'b': [1, 2.5]}
    """
    if hasattr(value, "as_dict") and not isinstance(value, dict):
        return jsonable(value.as_dict())
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    return str(value)


def _cell(v) -> str:
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return repr(float(v))


def _write(text: str, path) -> str:
    if path is not None:
        with open(os.fspath(path), "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
    return text


class AliasDict(dict):
    """A dict that still answers to deprecated key names (old -> new), with a warning.

    Parameters
    ----------
    data : mapping, optional
        The items.
    aliases : mapping of str to str, optional
        Deprecated key -> current key; default the class's ``ALIASES``.
    """

    ALIASES: ClassVar[dict[str, str]] = {}

    def __init__(self, data=(), aliases: Mapping[str, str] | None = None) -> None:
        super().__init__(data)
        self.aliases = dict(self.ALIASES if aliases is None else aliases)

    def __missing__(self, key):
        """Answer a deprecated key with a warning; else raise KeyError."""
        new = self.aliases.get(key)
        if new is not None and new in self:
            warnings.warn(
                f"key {key!r} is deprecated; use {new!r}", DeprecationWarning, stacklevel=2
            )
            return self[new]
        raise KeyError(key)


class MetricTable(AliasDict):
    """A dict of per-run metrics that still answers to the deprecated metric names.

    ``switches_per_second`` was the name of what is a count of direction reversals per
    second; it is now ``reversals_per_second``, and reading the old key warns.
    """

    ALIASES: ClassVar[dict[str, str]] = {"switches_per_second": "reversals_per_second"}


class Exportable:
    """Exports of a result: :meth:`as_dict` (strict-JSON data) and :meth:`to_json`."""

    def as_dict(self) -> dict:  # pragma: no cover - every subclass defines it
        """Return the result as strict-JSON data."""
        raise NotImplementedError

    def to_json(self, path: str | os.PathLike | None = None) -> str:
        """Return (and with `path`, write) :meth:`as_dict` as JSON text.

        Parameters
        ----------
        path : str or path-like, optional
            File to write.

        Returns
        -------
        str
            Strict JSON (no NaN or Infinity tokens).
        """
        return _write(json.dumps(self.as_dict()), path)


class RunTable(Exportable):
    """Per-run table of a result of many runs.

    Subclasses hold ``metrics`` (dict of arrays of shape (n_runs,)), ``finite`` and
    ``nonfinite_time``, and may add input columns (``_input_columns()``) and settings
    (``_meta()``).
    """

    metrics: dict
    finite: np.ndarray
    nonfinite_time: np.ndarray

    @property
    def n_runs(self) -> int:
        """Number of runs."""
        return int(np.size(self.finite))

    @property
    def nonfinite_runs(self) -> np.ndarray:
        """Indices of the runs that went non-finite (excluded from the metrics)."""
        return np.flatnonzero(~np.asarray(self.finite, dtype=bool))

    def _input_columns(self) -> dict[str, np.ndarray]:
        return {}

    def _meta(self) -> dict:
        return {}

    def columns(self) -> dict[str, np.ndarray]:
        """Return the per-run table as ``{column: array (n_runs,)}``.

        Returns
        -------
        dict
            ``run`` (index), the run's drawn inputs (sweeps), every metric, ``finite``
            and ``nonfinite_time``.
        """
        cols = {"run": np.arange(self.n_runs)}
        cols.update(self._input_columns())
        cols.update(self.metrics)
        cols["finite"] = self.finite
        cols["nonfinite_time"] = self.nonfinite_time
        return cols

    def table(self, orient: str = "columns"):
        """Return the per-run table.

        Parameters
        ----------
        orient : {'columns', 'records'}, default 'columns'
            ``'columns'``: a dict of arrays (see :meth:`columns`); ``'records'``: a list
            of one dict per run with strict-JSON values (NaN and infinities as ``None``:
            the ``finite`` column tells a non-finite run from a signal that did not
            settle).

        Returns
        -------
        dict or list of dict
            The table.
        """
        cols = self.columns()
        if orient == "columns":
            return cols
        if orient == "records":
            names = list(cols)
            return [{c: jsonable(cols[c][i]) for c in names} for i in range(self.n_runs)]
        raise ValueError(f"orient must be 'columns' or 'records', got {orient!r}")

    def as_dict(self) -> dict:
        """Return ``{**settings, 'n_runs': n, 'runs': [one record per run]}`` (strict JSON).

        Returns
        -------
        dict
            JSON-ready data.
        """
        return jsonable({**self._meta(), "n_runs": self.n_runs, "runs": self.table("records")})

    def to_csv(self, path: str | os.PathLike | None = None) -> str:
        """Return (and with `path`, write) the table as CSV, one row per run.

        Parameters
        ----------
        path : str or path-like, optional
            File to write.

        Returns
        -------
        str
            CSV with a header row; ``nan``/``inf`` written as such.
        """
        cols = self.columns()
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        names = list(cols)
        w.writerow(names)
        for i in range(self.n_runs):
            w.writerow([_cell(cols[c][i]) for c in names])
        return _write(buf.getvalue(), path)

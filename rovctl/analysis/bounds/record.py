r"""The bound record: a settling-time bound with the hypotheses it was checked against.

Every bound function of rovctl (:mod:`rovctl.analysis.bounds.lemmas`,
:mod:`rovctl.analysis.bounds.controllers`,
:mod:`rovctl.analysis.bounds.observers`) returns a :class:`BoundRecord`:

============== ==========================================================================
field          meaning
============== ==========================================================================
name           which bound (e.g. ``"Theorem 1 reaching time T_s"``)
equation       where it is printed or derived (e.g. ``"eq. 3.13 via Lemma 3.1"``)
formula        the formula evaluated, in words
value          the bound in s when ``applicable``, else ``None``
applicable     every checked hypothesis holds (and the formula could be evaluated)
conditions     tuple of :class:`Condition`: each hypothesis, checked or assumed
inputs         the numbers the formula used
evaluates_to   what the formula gives with the inputs even when it does not apply
               (``None`` when it cannot be evaluated) -- never a guarantee
note           a remark (may be empty)
============== ==========================================================================

A :class:`Condition` is data: its ``status`` (``'pass'``, ``'fail'``, ``'assumed'`` for a
hypothesis that cannot be checked from the inputs, ``'note'``), its wording, and where it
is a comparison the quantity's ``name``, its ``value``, the ``relation`` and the
``limit``. ``record.failed`` lists the failed ones; ``record.as_dict()`` is the
strict-JSON form used by the command line and the audits.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from ...core.records import jsonable
from ...core.validation import TheoremConditionWarning

__all__ = ["STATUSES", "BoundRecord", "Checks", "Condition", "safe_value"]

STATUSES = ("pass", "fail", "assumed", "note")
"""The possible values of ``Condition.status``."""


@dataclass(frozen=True)
class Condition:
    """One hypothesis of a bound, checked or assumed.

    Attributes
    ----------
    status : {'pass', 'fail', 'assumed', 'note'}
        Outcome; ``'assumed'``: not checkable from the inputs (e.g. that a Lyapunov
        inequality holds along trajectories); ``'note'``: a remark.
    text : str
        The hypothesis in words, with its numbers.
    name : str or None
        The quantity compared (e.g. ``'rho1'``), when the condition is a comparison.
    value : float or None
        Its value.
    relation : str or None
        ``'>'``, ``'>='``, ``'<'``, ``'<='``, ``'=='`` or ``'in'``.
    limit : float, tuple of float, or None
        What it is compared with (a pair for ``'in'``: an open interval).
    """

    status: str
    text: str
    name: str | None = None
    value: float | None = None
    relation: str | None = None
    limit: float | tuple[float, float] | None = None

    def as_dict(self) -> dict:
        """Return the condition as strict-JSON data."""
        return jsonable(
            {
                "status": self.status,
                "text": self.text,
                "name": self.name,
                "value": self.value,
                "relation": self.relation,
                "limit": self.limit,
            }
        )


class Checks:
    """Collects the conditions of a bound and whether all checked ones passed."""

    def __init__(self) -> None:
        self.items: list[Condition] = []

    def check(
        self,
        ok: bool,
        text: str,
        *,
        name: str | None = None,
        value=None,
        relation: str | None = None,
        limit=None,
    ) -> bool:
        """Record a checked hypothesis; return whether it holds."""
        self.items.append(
            Condition("pass" if ok else "fail", text, name, jsonable(value), relation, limit)
        )
        return bool(ok)

    def compare(self, name: str, value: float, relation: str, limit, text: str | None = None):
        """Check ``value <relation> limit`` (``'in'``: inside the open interval ``limit``)."""
        ops = {
            ">": lambda a, b: a > b,
            ">=": lambda a, b: a >= b,
            "<": lambda a, b: a < b,
            "<=": lambda a, b: a <= b,
            "==": lambda a, b: abs(a - b) <= 1e-12,
        }
        if relation == "in":
            ok = value is not None and limit[0] < value < limit[1]
            shown = f"{limit[0]:g} < {name} < {limit[1]:g}"
        else:
            ok = value is not None and ops[relation](value, limit)
            shown = f"{name} {relation} {limit:g}"
        if text is None:
            text = f"{shown} ({name} = {value:g})" if value is not None else shown
        return self.check(ok, text, name=name, value=value, relation=relation, limit=limit)

    def assume(self, text: str) -> None:
        """Record a hypothesis that cannot be checked from the inputs."""
        self.items.append(Condition("assumed", text))

    def note(self, text: str) -> None:
        """Record a remark."""
        self.items.append(Condition("note", text))

    @property
    def failed(self) -> list[Condition]:
        """The checked conditions that failed."""
        return [c for c in self.items if c.status == "fail"]

    @property
    def ok(self) -> bool:
        """True when no checked condition failed."""
        return not self.failed


@dataclass(frozen=True, eq=True)
class BoundRecord(Mapping):
    """A settling-time bound and its hypotheses (see :mod:`rovctl.analysis.bounds.record`).

    Attributes
    ----------
    name, equation, formula : str
        What the bound is, where it comes from, what is evaluated.
    value : float or None
        The bound, s, when applicable.
    applicable : bool
        Every checked hypothesis holds.
    conditions : tuple of Condition
        The hypotheses.
    inputs : dict
        The numbers the formula used.
    evaluates_to : float or None
        The formula's value with the inputs, applicable or not.
    note : str
        A remark.
    extra : dict
        Further records that belong to this one (e.g. ``'substitute'``).
    """

    name: str
    equation: str
    formula: str
    value: float | None
    applicable: bool
    conditions: tuple[Condition, ...]
    inputs: dict
    evaluates_to: float | None
    note: str = ""
    extra: dict = field(default_factory=dict)

    @classmethod
    def build(
        cls,
        name: str,
        equation: str,
        formula: str,
        checks: Checks,
        evaluates_to: float | None,
        inputs: Mapping,
        *,
        note: str = "",
        warn: bool = True,
        stacklevel: int = 3,
    ) -> BoundRecord:
        """Make a record; warn (:class:`~rovctl.TheoremConditionWarning`) if it does not apply.

        Parameters
        ----------
        name, equation, formula : str
            As the attributes.
        checks : Checks
            The conditions.
        evaluates_to : float or None
            The formula's value.
        inputs : mapping
            The numbers used.
        note : str, optional
            A remark.
        warn : bool, default True
            Emit the warning when a checked condition fails.
        stacklevel : int, default 3
            Of the warning.

        Returns
        -------
        BoundRecord
            The record.
        """
        applicable = checks.ok and evaluates_to is not None
        if warn and not checks.ok:
            warnings.warn(
                f"{name} ({equation}) does not apply: " + "; ".join(c.text for c in checks.failed),
                TheoremConditionWarning,
                stacklevel=stacklevel,
            )
        ev = None if evaluates_to is None else float(evaluates_to)
        return cls(
            name=name,
            equation=equation,
            formula=formula,
            value=ev if applicable else None,
            applicable=bool(applicable),
            conditions=tuple(checks.items),
            inputs={
                k: (float(v) if isinstance(v, (int, float)) else v) for k, v in inputs.items()
            },
            evaluates_to=ev,
            note=note,
        )

    @property
    def failed(self) -> list[Condition]:
        """The checked conditions that failed."""
        return [c for c in self.conditions if c.status == "fail"]

    def shown(self) -> float | None:
        """Return the value to show: the bound if applicable, else what the formula gives."""
        return self.value if self.applicable else self.evaluates_to

    def with_failure(self, text: str, **comparison) -> BoundRecord:
        """Return a copy with one more failed condition (a hypothesis measured on a run)."""
        cond = Condition("fail", text, **comparison)
        return BoundRecord(
            self.name,
            self.equation,
            self.formula,
            None,
            False,
            (*self.conditions, cond),
            dict(self.inputs),
            self.evaluates_to,
            self.note,
            dict(self.extra),
        )

    def as_dict(self) -> dict:
        """Return the record as strict-JSON data (conditions as dicts)."""
        out = {
            "name": self.name,
            "equation": self.equation,
            "formula": self.formula,
            "value": jsonable(self.value),
            "applicable": self.applicable,
            "conditions": [c.as_dict() for c in self.conditions],
            "inputs": jsonable(self.inputs),
            "evaluates_to": jsonable(self.evaluates_to),
            "note": self.note,
        }
        for k, v in self.extra.items():
            out[k] = v.as_dict() if isinstance(v, BoundRecord) else v
        return out

    # Deprecated dict interface (records were dicts): rec["value"], rec.get("value"),
    # "value" in rec, dict(rec), with the former values ("pass: ..." condition strings).
    _KEYS: ClassVar[tuple[str, ...]] = (
        "name",
        "equation",
        "formula",
        "value",
        "applicable",
        "conditions",
        "inputs",
        "evaluates_to",
        "note",
    )

    def __getitem__(self, key):
        """Return a field by name: deprecated dict-style access (records were dicts)."""
        if not isinstance(key, str) or (key not in self._KEYS and key not in self.extra):
            raise KeyError(key)
        warnings.warn(
            f"bound records are BoundRecord objects: use record.{key}, not record[{key!r}]",
            DeprecationWarning,
            stacklevel=2,
        )
        if key in self.extra:
            return self.extra[key]
        if key == "conditions":
            return [f"{c.status}: {c.text}" for c in self.conditions]
        return getattr(self, key)

    def __iter__(self):
        """Iterate over the former dict keys (deprecated dict interface)."""
        return iter((*self._KEYS, *self.extra))

    def __len__(self) -> int:
        """Return the number of former dict keys (deprecated dict interface)."""
        return len(self._KEYS) + len(self.extra)


def safe_value(fun) -> float | None:
    """Evaluate a formula; return None when it is not a finite real number.

    Parameters
    ----------
    fun : callable
        ``fun() -> number``.

    Returns
    -------
    float or None
        The value.
    """
    try:
        with np.errstate(all="ignore"):
            v = fun()
        if isinstance(v, complex):
            return None
        v = float(v)
    except (TypeError, ValueError, ZeroDivisionError, OverflowError):
        return None
    return v if math.isfinite(v) else None

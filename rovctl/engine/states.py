"""Initial states of a loop: one parser for one run and for batches, any python-control loop.

:func:`parse_initial_states` reads what ``x0=`` may be (None, an array, a dict by state
label, with per-run values in batches) against a loop's state labels and default
initial state; :func:`stack_states` lays it out for ``n`` runs. The loop plan
(:meth:`rovctl.engine.plan.LoopPlan.initial_states`) uses them for every engine,
continuous-time and sampled loops alike.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from enum import Enum

import numpy as np

from ..core import validation as V

__all__ = ["PerRunStates", "StatesBy", "parse_initial_states", "stack_states"]


class StatesBy(str, Enum):
    """How a :class:`PerRunStates` gives its states (a :class:`str`, its value)."""

    LABEL = "dict"
    """A dict state label -> value or array of per-run values; other states default."""
    ROWS = "rows"
    """An array of shape ``(n_runs, nstates)``, one row per run."""


@dataclass(frozen=True)
class PerRunStates:
    """Initial states with per-run values, laid out by :func:`stack_states`."""

    by: StatesBy
    """How `data` gives them."""
    data: dict | np.ndarray
    """The values."""


def parse_initial_states(
    labels: list[str], default: np.ndarray, x0, *, batch: bool = False
) -> tuple[np.ndarray | PerRunStates, dict[str, int]]:
    """Parse an initial-state argument.

    Parameters
    ----------
    labels : list of str
        The system's state labels.
    default : numpy.ndarray, shape (nstates,)
        Its default initial state.
    x0 : None, array_like or dict
        None: every state at its default (a block's own, else 0). An array of shape
        ``(nstates,)`` (or, in batch runs, ``(n_runs, nstates)``). A dict
        ``{state label: value}`` (in batch runs a value may be an array of shape
        ``(n_runs,)``); other states keep their defaults.
    batch : bool, default False
        Allow per-run values.

    Returns
    -------
    tuple
        ``(X0, lengths)``: ``X0`` of shape ``(nstates,)``, or with per-run values a
        :class:`PerRunStates` resolved by :func:`stack_states`; ``lengths`` maps
        argument names to their run counts.

    Raises
    ------
    TypeError, ValueError
        For unknown labels, values that are not numbers, empty or misshapen arrays.
    """
    lengths: dict[str, int] = {}
    if x0 is None:
        return np.array(default, dtype=float), lengths
    if isinstance(x0, Mapping):
        parsed = {}
        for key, value in x0.items():
            if key not in labels:
                raise ValueError(f"x0: unknown state {key!r}; states are {labels}")
            name = f"x0[{key!r}]"
            if V.is_number(value):
                parsed[key] = V.finite(name, value)
                continue
            arr = V.number_array(name, value)
            if arr.ndim == 0:
                parsed[key] = float(arr)
            elif arr.ndim != 1:
                raise ValueError(f"{name} must be a number or shape (n_runs,), got {arr.shape}")
            elif not batch:
                if arr.size != 1:
                    raise ValueError(
                        f"{name} has {arr.size} values; a single run starts from one "
                        "state (rovctl.simulate_batch runs one per value)"
                    )
                parsed[key] = float(arr[0])
            else:
                parsed[key] = arr
                lengths[name] = arr.size
        return PerRunStates(StatesBy.LABEL, parsed), lengths
    ns = len(labels)
    if ns == 0 and np.size(x0) == 0:
        return np.zeros(0), lengths  # a system without states
    arr = V.number_array("x0", x0)
    if arr.ndim == 1 and arr.size == ns:
        return arr.copy(), lengths
    if batch and arr.ndim == 2 and arr.shape[1] == ns:
        if arr.shape[0] > 1:
            lengths["x0"] = arr.shape[0]
        return PerRunStates(StatesBy.ROWS, arr), lengths
    if batch:
        raise ValueError(
            f"x0 must have shape (n_runs, {ns}) (states {labels}) or ({ns},), got shape "
            f"{arr.shape}"
        )
    raise ValueError(f"x0 must have {ns} entries (states {labels}), got {arr.size}")


def stack_states(parsed, labels: list[str], default: np.ndarray, n: int) -> np.ndarray:
    """Return the initial states of ``n`` runs, shape ``(nstates, n)``.

    Parameters
    ----------
    parsed : numpy.ndarray or PerRunStates
        From :func:`parse_initial_states`.
    labels : list of str
        The system's state labels.
    default : numpy.ndarray, shape (nstates,)
        Its default initial state (the states a dict does not name).
    n : int
        Number of runs.

    Returns
    -------
    numpy.ndarray, shape (nstates, n)
    """
    X0 = np.empty((len(labels), n))
    if isinstance(parsed, np.ndarray):
        X0[...] = parsed[:, None]
        return X0
    X0[...] = np.asarray(default, dtype=float)[:, None]
    if parsed.by is StatesBy.ROWS:
        X0[...] = parsed.data.T
    else:
        for key, v in parsed.data.items():
            X0[labels.index(key)] = v
    return X0

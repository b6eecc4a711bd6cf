"""rovctl's type for a continuous system sampled at ``Ts``: what :func:`rovctl.discretize` returns.

A :class:`Discretized` is a :class:`control.NonlinearIOSystem` (discrete time, ``dt = Ts``)
that keeps beside it what rovctl's engines need of it: the continuous system's default
initial state and the :class:`~rovctl.engine.sampled.Sampling` that advances it over one
sample (the same steps on python-control's path and in the batch engine). The loop plan
and the batch evaluation recognise it by its type.
"""

from __future__ import annotations

import warnings

import control as ct
import numpy as np

__all__ = ["Discretized"]


class Discretized(ct.NonlinearIOSystem):
    """A continuous system sampled at ``Ts``, with rovctl's data kept beside it.

    Parameters
    ----------
    updfcn, outfcn : callable
        The sampled update and output, as :class:`control.NonlinearIOSystem` takes them.
    initial_state : array_like, shape (nstates,)
        The continuous system's default initial state (a rovctl block's ``x0``), which
        :func:`rovctl.simulate` starts from.
    sampling : rovctl.engine.sampled.Sampling
        How the system advances over one sample.
    **kwargs
        Signal names, ``params``, ``dt`` and ``name``, for
        :class:`control.NonlinearIOSystem`.

    Attributes
    ----------
    initial_state : numpy.ndarray
        As given.
    sampling : rovctl.engine.sampled.Sampling
        As given.
    """

    def __init__(self, updfcn, outfcn, *, initial_state, sampling, **kwargs) -> None:
        super().__init__(updfcn, outfcn, **kwargs)
        self.initial_state = np.array(initial_state, dtype=float).reshape(-1)
        if self.initial_state.size != self.nstates:
            raise ValueError(
                f"initial_state must have {self.nstates} values, got {self.initial_state.size}"
            )
        self.sampling = sampling

    @property
    def x0_default(self) -> np.ndarray:
        """Deprecated name of ``initial_state`` (rovctl 0.1)."""
        warnings.warn(
            "Discretized.x0_default is deprecated; use initial_state",
            DeprecationWarning,
            stacklevel=2,
        )
        return self.initial_state

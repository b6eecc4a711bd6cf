"""Streaming metrics of a batch: criteria accumulated while the runs step.

:class:`Recorder` accumulates the performance criteria of :mod:`rovctl.analysis.metrics` (eqs.
5.3-5.5, ISE, the chattering index, final values, settling times) sample by sample, with
the same rules (:func:`rovctl.core.measures.trapezoid_weight`, ...), and optionally keeps time
series. It reads the grid point by point (:class:`rovctl.engine.grid.FixedGrid`), so a
metrics-only batch needs memory independent of its horizon.
"""

from __future__ import annotations

import numpy as np

from ..core.backend import ARRAY
from ..core.measures import (
    DEFAULT_CUTOFF_HZ,
    error_integrands,
    hf_power_fraction,
    increment_measures,
    outside_band,
    running_peak,
    settle_from_last_outside,
)
from ..core.records import MetricTable
from .grid import FixedGrid
from .replay import RATE_STEP

__all__ = ["Recorder"]


class Recorder:
    """Accumulates metrics (and optionally time series) while a batch steps.

    Parameters
    ----------
    plan : rovctl.engine.plan.LoopPlan
        The loop's plan (for the signal getters).
    grid : rovctl.engine.grid.FixedGrid
        The time grid.
    n : int
        Number of runs.
    keep : list of str or None
        Signals to keep as time series (None: metrics only).
    decimate : int
        Keep every `decimate`-th sample of the series.
    errors : sequence of str
        Signals treated as errors (IAE, ITAE, ISE, final value).
    control : str or None
        Signal treated as the control input (ISV, chattering index, peak ``|u|``).
    settling : dict of str to float
        Settling bands per signal.
    rates : sequence of str, optional
        Signals whose rate along the state motion (:mod:`rovctl.engine.replay`) is kept
        after the `keep` series (requires `keep`).
    at_settle : dict of str to list of str, optional
        ``{settling signal: signals}``: the signals' values at the settling sample of
        that signal (the first grid point of its final stay in the band), read on the
        full grid while stepping; metrics ``<signal>_at_settle_<s>``.
    series : bool, default True
        Allocate the kept series here (False: another engine computes them and hands
        them over with ``restore``).
    """

    def __init__(
        self,
        plan,
        grid: FixedGrid,
        n,
        *,
        keep,
        decimate,
        errors,
        control,
        settling,
        rates=(),
        at_settle=None,
        series=True,
    ):
        self.grid = grid
        self.n = n
        npts = grid.n_points
        self.npts = npts
        self.span = float(grid.t_bound - grid.t0)
        self.active = None  # None: all runs alive; else global indices of live runs
        self.finite = np.ones(n, dtype=bool)
        self.nonfinite_time = np.full(n, np.nan)

        get = plan.getter
        self.errors = list(errors)
        self.err_get = [get(e) for e in self.errors]
        self.control = control
        self.u_get = None if control is None else get(control)
        self.names = []
        for e in self.errors:
            self.names += [f"IAE_{e}", f"ITAE_{e}", f"ISE_{e}"]
        if control is not None:
            self.names.append("ISV")
        nint = len(self.names)
        self.F = np.zeros((nint, n))
        self.tmp = np.zeros((nint, n))
        self.acc = np.zeros((nint, n))
        self.final = np.full((len(self.errors), n), np.nan)
        self.settle = [(s, get(s), float(tol)) for s, tol in settling.items()]
        self.last_out = np.full((len(self.settle), n), -1, dtype=np.int64)
        at_settle = at_settle or {}
        self.cap = [[(y, get(y)) for y in at_settle.get(s, ())] for s, _, _ in self.settle]
        self.cap_val = [np.full((len(c), n), np.nan) for c in self.cap]
        if control is not None:
            self.u_prev = np.zeros(n)
            self.tv = np.zeros(n)
            self.rev = np.zeros(n)
            self.last_sign = np.zeros(n)
            self.peak = np.zeros(n)
        # time series
        self.keep = keep
        self.decimate = decimate
        self.rate_get = [get(y) for y in rates]
        if keep is not None:
            self.out_get = [get(y) for y in keep]
            nt = (npts - 1) // decimate + 1
            width = len(keep) + len(self.rate_get)
            self.series = np.full((nt, width, n), np.nan) if series else None
            self.slab = np.zeros((width, n))

    @classmethod
    def of(
        cls, plan, settings, n: int, *, rates=(), at_settle=None, series: bool = True
    ) -> Recorder:
        """Return the recorder of a batch run with checked settings.

        Parameters
        ----------
        plan : rovctl.engine.plan.LoopPlan
            The loop's plan.
        settings : rovctl.engine.batch.Settings
            The run's checked settings (grid, kept signals, errors, control, settling).
        n : int
            Number of runs.
        rates, at_settle, series
            As for the class.

        Returns
        -------
        Recorder
            The recorder.
        """
        return cls(
            plan,
            settings.grid,
            n,
            keep=settings.keep,
            decimate=settings.decimate,
            errors=settings.errors,
            control=settings.control,
            settling=settings.settling,
            rates=rates,
            at_settle=at_settle,
            series=series,
        )

    def wants_series(self, k: int) -> bool:
        """Return whether sample ``k`` is kept in the time series."""
        return self.keep is not None and k % self.decimate == 0

    def fill(self, k: int, Y, E, moved=None) -> float:
        """Compute sample ``k``'s integrands (and output slab); return a finiteness sum.

        ``moved()`` returns the signals at the state moved along its derivative
        (:func:`rovctl.engine.replay.rate_point`), for the rates; called only when the
        sample is kept and rates are asked for.
        """
        F = self.F
        r = 0
        t = self.grid.time(k)
        for g in self.err_get:
            for j, v in enumerate(error_integrands(g(Y, E), t)):
                F[r + j] = v
            r += 3
        if self.u_get is not None:
            u = self.u_get(Y, E)
            np.multiply(u, u, out=F[r])
        check = float(F.sum()) if F.size else 0.0
        if self.wants_series(k):
            for j, g in enumerate(self.out_get):
                self.slab[j] = g(Y, E)
            if self.rate_get:
                Yp = moved()
                j0 = len(self.out_get)
                for j, g in enumerate(self.rate_get):
                    self.slab[j0 + j] = (g(Yp, E) - g(Y, E)) / RATE_STEP
            check += float(self.slab.sum())
        return check

    def bad_runs(self) -> np.ndarray:
        """Return the live runs whose integrands or kept signals are non-finite."""
        bad = ~np.isfinite(self.F).all(axis=0)
        if self.keep is not None:
            bad |= ~np.isfinite(self.slab).all(axis=0)
        return bad

    def accumulate(self, k: int, Y, E) -> None:
        """Add sample ``k`` (after :meth:`fill`) to the running criteria."""
        np.multiply(self.F, self.grid.weight(k), out=self.tmp)
        np.add(self.acc, self.tmp, out=self.acc)
        if self.u_get is not None:
            u = self.u_get(Y, E)
            if k > 0:
                dv, rv, self.last_sign = increment_measures(u - self.u_prev, self.last_sign, ARRAY)
                self.tv += dv
                self.rev += rv
            np.copyto(self.u_prev, u)
            self.peak = running_peak(self.peak, u, ARRAY)
        for j, (_, g, tol) in enumerate(self.settle):
            np.copyto(self.last_out[j], k, where=outside_band(g(Y, E), tol))
            if self.cap[j]:
                # inside now and outside at k - 1 (or never outside): k is the settling
                # sample unless the signal leaves the band again (then overwritten)
                hit = self.last_out[j] == k - 1
                for c, (_, gc) in enumerate(self.cap[j]):
                    np.copyto(self.cap_val[j][c], gc(Y, E), where=hit)
        if k == self.npts - 1:
            for j, g in enumerate(self.err_get):
                self.final[j] = g(Y, E)
        if self.keep is not None and k % self.decimate == 0:
            row = self.series[k // self.decimate]
            if self.active is None:
                row[...] = self.slab
            else:
                row[:, self.active] = self.slab

    def kill(self, good: np.ndarray, t: float) -> None:
        """Drop the runs where ``good`` is False (live-run indexing), at time ``t``."""
        ids = np.arange(self.n) if self.active is None else self.active
        dead = ids[~good]
        self.finite[dead] = False
        self.nonfinite_time[dead] = t
        self.active = ids[good]
        # Per-run accumulators are kept for live runs only; dead runs' metrics are NaN.
        for name in ("F", "tmp", "acc", "final", "last_out"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[:, good]))
        self.cap_val = [np.ascontiguousarray(v[:, good]) for v in self.cap_val]
        if self.u_get is not None:
            for name in ("u_prev", "tv", "rev", "last_sign", "peak"):
                setattr(self, name, getattr(self, name)[good].copy())
        if self.keep is not None:
            self.slab = np.ascontiguousarray(self.slab[:, good])

    def restore(
        self, *, live, nonfinite_time, acc, final, last_out, chattering, series, cap_val=()
    ):
        """Take over the state another engine accumulated (the compiled engine).

        Parameters
        ----------
        live : numpy.ndarray of bool, shape (n,)
            The runs that stayed finite.
        nonfinite_time : numpy.ndarray, shape (n,)
            Time of each run's first non-finite value, s; NaN for the live runs.
        acc, final, last_out : numpy.ndarray, shape (rows, n)
            The integrals, final errors and last samples outside the settling bands, of
            every run (the dead runs' entries are dropped here).
        chattering : tuple of numpy.ndarray or None
            ``(tv, rev, peak)``, each of shape (n,), with a control signal.
        series : numpy.ndarray or None
            The kept series, shape (n_time, n_kept, n), NaN from each dead run's first
            non-finite sample on.
        cap_val : sequence of numpy.ndarray, optional
            Per settling signal, the values at its settling sample, shape (n_caps, n)
            (``at_settle``).
        """
        self.finite = np.asarray(live, dtype=bool).copy()
        self.nonfinite_time = np.asarray(nonfinite_time, dtype=float).copy()
        self.active = None if self.finite.all() else np.flatnonzero(self.finite)
        good = self.finite
        self.acc, self.final = acc[:, good], final[:, good]
        self.last_out = last_out[:, good]
        if self.u_get is not None:
            self.tv, self.rev, self.peak = (v[good] for v in chattering)
        self.series = series
        if len(cap_val):
            self.cap_val = [np.asarray(v)[:, good] for v in cap_val]

    def result(self, time) -> tuple:
        """Return ``(outputs (n_runs, n_kept, n_time) or None, MetricTable)``."""
        n = self.n
        ids = np.arange(n) if self.active is None else self.active
        metrics = MetricTable()

        def column(values):
            col = np.full(n, np.nan)
            col[ids] = values
            return col

        for r, name in enumerate(self.names):
            metrics[name] = column(self.acc[r])
        if self.u_get is not None:
            metrics["total_variation_rate"] = column(self.tv / self.span)
            metrics["reversals_per_second"] = column(self.rev / self.span)
            metrics["peak_u"] = column(self.peak)
            if (
                self.keep is not None
                and self.decimate == 1
                and self.control in self.keep
                and time is not None
                and len(time) > 2
                and np.allclose(np.diff(time), time[1] - time[0], rtol=1e-6, atol=0.0)
                and DEFAULT_CUTOFF_HZ < 0.5 / (time[1] - time[0])
            ):  # the spectral index needs a uniform grid (a shortened last step is not)
                j = self.keep.index(self.control)
                col = np.full(n, np.nan)
                for i in ids:
                    col[i] = hf_power_fraction(
                        self.series[:, j, i], time[1] - time[0], DEFAULT_CUTOFF_HZ
                    )
                metrics["hf_power_fraction"] = col
        for j, e in enumerate(self.errors):
            metrics[f"final_{e}"] = column(self.final[j])
        for j, (s, _, _) in enumerate(self.settle):
            metrics[f"settle_{s}"] = column(settle_from_last_outside(self.grid, self.last_out[j]))
            settled = self.last_out[j] + 1 < self.npts
            for c, (y, _) in enumerate(self.cap[j]):
                metrics[f"{y}_at_settle_{s}"] = column(
                    np.where(settled, self.cap_val[j][c], np.nan)
                )
        outputs = None
        if self.keep is not None:
            # Stored as (n_time, n_outputs, n_runs) for contiguous writes; a view is returned.
            outputs = np.moveaxis(self.series, (0, 1, 2), (2, 1, 0))
        return outputs, metrics

r"""The cost of a job before it runs: an estimate, shown with the progress bar, and a limit.

A batch job (:func:`rovctl.simulate_batch`, :func:`rovctl.sweep`, :func:`rovctl.audit`,
:func:`rovctl.tune`) costs about

.. math:: T \approx \tau(n) \, (n_\text{points} - 1) \, r,

with :math:`\tau(n)` the wall time of one step of a batch of :math:`n` runs (its solver
stages, each one evaluation of the loop, and the recorder), :math:`n_\text{points}` the
grid points of the horizon and :math:`r` the rounds: how many such batches one worker
runs one after the other. :math:`\tau(n)` is not modelled but measured (it is far from
proportional to :math:`n`: a step costs a fixed ~0.4 ms of Python below a hundred runs):
:class:`CostGuard` times the steps from the second on, in laps of :data:`PILOT_STEPS`
steps until at least :data:`PILOT_SECONDS` have passed (or the run ends), of the job's
own first batch (simulate_batch, audit: the first steps of the real run, nothing is
computed twice) or of a pilot: the job's first batch run in the calling process and
stopped once timed (:class:`PilotDone`; sweep, tune: their batches run on an executor).
A pilot draws no random numbers and changes no result; it is skipped when the job is
obviously short (:func:`obviously_short`) and no progress bar is shown.

The estimate is shown as the postfix of the progress bar (``estimate 4.2 min``) and
checked against a limit: :data:`MAX_ESTIMATED_SECONDS` by default, ``max_seconds=`` of
each entry point (``math.inf``: no limit), ``--max-seconds S`` on the command line. A job
estimated above it is refused with a :class:`ValueError` naming ``t_final``, ``dt``,
``n_runs``, the estimate, the limit and how to go on. :func:`rovctl.simulate` steps one
run through python-control; its estimate is the number of steps times
:data:`SIMULATE_STEP_SECONDS` (no pilot). On the compiled engine
(:mod:`rovctl.engine.compiled`) the same guard estimates the compile time plus the step
time of a short compiled pilot (:func:`rovctl.engine.compiled.check_cost`), skipped
when the job is obviously short. All of it assumes one core per worker: on a
machine shared with other work the job takes longer.
"""

from __future__ import annotations

import math
from time import perf_counter

from ..core import validation as V
from .grid import FixedGrid

__all__ = [
    "COMPILED_PILOT_RUN_STEPS",
    "COMPILE_SECONDS_MAX",
    "MAX_ESTIMATED_SECONDS",
    "PILOT_SECONDS",
    "PILOT_STEPS",
    "SHORT_RUN_STEP_SECONDS",
    "SHORT_STEP_SECONDS",
    "SIMULATE_STEP_SECONDS",
    "CostGuard",
    "PilotDone",
    "check_estimate",
    "check_max_seconds",
    "format_seconds",
    "job_guard",
    "obviously_short",
    "simulate_estimate",
]

MAX_ESTIMATED_SECONDS = 3600.0
"""Default limit of a job's estimated wall time, s (one hour).

Four times the longest documented job, the thesis-case tuning run serially (14 min, see
the docs' tuning page), so that no documented use is refused on a loaded machine, while
a mistaken horizon or batch (``t_final=1e7``: days) is refused before it starts.
"""

PILOT_STEPS = 20
"""Steps of a lap of the timing (after one untimed step: the first evaluation warms up)."""

PILOT_SECONDS = 0.025
"""Least wall time timed for an estimate, s: whole laps of :data:`PILOT_STEPS` steps are
added until it has passed (on a busy machine a shorter window sees too few of the other
work's time slices). With the set-up of a pilot's batch, a pilot takes 30-50 ms."""

SHORT_STEP_SECONDS = 5e-3
"""Pessimistic cost of one step of a batch, s (ten times the thesis loop's, about 0.5 ms)."""

SHORT_RUN_STEP_SECONDS = 1e-5
"""Pessimistic cost of one step of one run in a batch, s (the thesis loop: about 0.5 µs)."""

COMPILE_SECONDS_MAX = 30.0
"""Pessimistic compile time of a loop on the compiled engine, s: a job shorter than its
limit by this much at the pessimistic step costs (:func:`obviously_short`) runs without a
pilot. The thesis loop compiles in about 1-2 s, the 6-DOF vehicle loop in a few more
(``benchmarks/bench_compiled.py``)."""

COMPILED_PILOT_RUN_STEPS = 200_000
"""Run-steps (runs x steps) of the compiled engine's pilot (50 to 2000 steps): about 0.1 s
for the thesis loop (0.4-0.5 µs per step of one run), long enough that the ~0.1 ms
dispatch of a call adds little to the step time it measures
(:func:`rovctl.engine.compiled.check_cost`)."""

SIMULATE_STEP_SECONDS = {"one-pass": 5e-4, "python-control": 2.5e-3, "sampled": 1.5e-3}
"""Cost of one step of :func:`rovctl.simulate`, s, by path: its one-pass evaluation,
python-control's own (``fused=False`` or an algebraic loop), a discrete-time loop (per
sample; a sample of a loop with continuous substeps costs more). Measured on the thesis
loop, ``benchmarks/bench_cost.py``."""


def check_max_seconds(max_seconds) -> float:
    """Return the limit of a job's estimated wall time, s.

    Parameters
    ----------
    max_seconds : float or None
        The limit asked for, s: > 0, ``math.inf`` for none, None for
        :data:`MAX_ESTIMATED_SECONDS`.

    Returns
    -------
    float
        The limit, s (possibly ``inf``).

    Raises
    ------
    TypeError
        If it is not a number.
    ValueError
        If it is NaN or not > 0 (the message names ``max_seconds`` and the command
        line's ``--max-seconds``).
    """
    if max_seconds is None:
        return MAX_ESTIMATED_SECONDS
    v = V.number("max_seconds", max_seconds)
    if not v > 0.0:
        raise ValueError(
            f"max_seconds (--max-seconds on the command line) must be > 0 s, or math.inf "
            f"(inf) for no limit; default {MAX_ESTIMATED_SECONDS:g} s; got {max_seconds!r}"
        )
    return v


def format_seconds(seconds: float) -> str:
    """Return a duration for people: ``'42 s'``, ``'4.2 min'``, ``'3.1 h'``, ``'12 days'``.

    Parameters
    ----------
    seconds : float
        The duration, s.

    Returns
    -------
    str
        Three significant digits in the largest unit that keeps the number at least 2.
    """
    for unit, size in (("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if seconds >= 2 * size:
            return f"{seconds / size:.3g} {unit}"
    return f"{seconds:.3g} s"


def check_estimate(
    seconds: float,
    limit: float,
    *,
    where: str,
    n_runs: int | None,
    t_final: float,
    dt: float,
    basis: str,
) -> None:
    """Refuse a job whose estimated wall time exceeds the limit.

    Parameters
    ----------
    seconds : float
        The estimate, s.
    limit : float
        The limit, s (:func:`check_max_seconds`).
    where : str
        The entry point, for the message (``'sweep'``).
    n_runs : int or None
        Runs of the whole job; None for the one run of :func:`rovctl.simulate`.
    t_final, dt : float
        Horizon and step of each run, s.
    basis : str
        What the estimate rests on, for the message.

    Raises
    ------
    ValueError
        When ``seconds > limit``: naming ``t_final``, ``dt``, ``n_runs`` (of a batch),
        the estimate, the limit, and ``max_seconds=math.inf`` / ``--max-seconds inf``
        to go on.
    """
    if seconds <= limit:
        return
    if n_runs is None:
        runs, each, fewer = "a run", "", "shorten t_final or raise dt"
    else:
        runs, each = f"n_runs = {n_runs} run{'s' if n_runs != 1 else ''}", " each"
        fewer = "shorten t_final, raise dt or run fewer runs"
    est = format_seconds(seconds)
    est += "" if est.endswith(" s") else f" = {seconds:.3g} s"
    raise ValueError(
        f"{where}: {runs} with t_final = {t_final:g} s at dt = {dt:g} s "
        f"({t_final / dt:.3g} steps{each}) would take about {est} "
        f"({basis}), more than the limit max_seconds = {limit:g} s; {fewer}, or pass "
        "max_seconds=math.inf (command line: --max-seconds inf) to go on"
    )


def simulate_estimate(n_steps: int, path: str) -> float:
    """Return the estimated wall time of one :func:`rovctl.simulate` run, s.

    Parameters
    ----------
    n_steps : int
        Steps (or samples) of the run.
    path : {'one-pass', 'python-control', 'sampled'}
        How it is evaluated (:data:`SIMULATE_STEP_SECONDS`).

    Returns
    -------
    float
        ``n_steps * SIMULATE_STEP_SECONDS[path]``.
    """
    return n_steps * SIMULATE_STEP_SECONDS[path]


def obviously_short(limit: float, n_points: int, n_runs: int, rounds: float) -> bool:
    """Tell whether a job stays under the limit even at pessimistic costs (no pilot then).

    Parameters
    ----------
    limit : float
        The limit, s.
    n_points : int
        Grid points of each run.
    n_runs : int
        Runs of the whole job.
    rounds : float
        Batches one worker runs one after the other.

    Returns
    -------
    bool
        ``n_points * (rounds * SHORT_STEP_SECONDS + n_runs * SHORT_RUN_STEP_SECONDS)
        <= limit``.
    """
    return n_points * (rounds * SHORT_STEP_SECONDS + n_runs * SHORT_RUN_STEP_SECONDS) <= limit


class PilotDone(Exception):
    """End of a pilot's run: its :class:`CostGuard` has timed it, and the job passed.

    The pilot's results are not wanted; the caller catches this.
    """


_NEVER = -1  # a step index no run reaches


class CostGuard:
    """Estimate a job's wall time from steps of one of its batches; refuse it past a limit.

    The batch engine calls :meth:`watch` before stepping and :meth:`lap` at the steps it
    returns; the guard times laps of :data:`PILOT_STEPS` steps for at least
    :data:`PILOT_SECONDS`, extrapolates to the whole job (``seconds``), shows the
    estimate on the progress bar and raises past the limit.

    Parameters
    ----------
    limit : float
        The limit, s (:func:`check_max_seconds`); ``inf`` only measures.
    where : str
        The entry point, for the message.
    n_runs : int, optional
        Runs of the whole job; default the timed batch's.
    rounds : float, default 1
        Batches of the timed size one worker runs one after the other.
    t_final, dt : float, optional
        Horizon and step of the whole job, s; default the timed batch's.
    bar : tqdm.tqdm, optional
        The job's progress bar; default the timed batch's.
    pilot : bool, default False
        The timed batch is a pilot: raise :class:`PilotDone` once timed.

    Attributes
    ----------
    step_seconds : float or None
        Measured wall time of one step of the timed batch, s.
    seconds : float or None
        The estimate of the whole job, s.
    """

    def __init__(
        self,
        limit: float,
        where: str,
        *,
        n_runs: int | None = None,
        rounds: float = 1.0,
        t_final: float | None = None,
        dt: float | None = None,
        bar=None,
        pilot: bool = False,
    ) -> None:
        self.limit, self.where, self.n_runs, self.rounds = limit, where, n_runs, rounds
        self.t_final, self.dt, self.bar, self.pilot = t_final, dt, bar, pilot
        self.n_points = None if t_final is None else FixedGrid(0.0, t_final, dt).n_points
        self.batch = self.step_seconds = self.seconds = None
        self._t0, self._run_points = 0.0, 0

    def watch(self, n_points: int, n_runs: int, t_final: float, dt: float, bar) -> bool:
        """Take the timed batch's settings; tell whether to time it (:meth:`lap` at step 1).

        Parameters
        ----------
        n_points : int
            Grid points of the timed batch.
        n_runs : int
            Its runs.
        t_final, dt : float
            Its horizon and step, s.
        bar : tqdm.tqdm or None
            Its progress bar.

        Returns
        -------
        bool
            False when the batch is too short to time, or there is nothing to check (no
            limit) nor to show (no bar).
        """
        if self.n_points is None:
            self.n_points, self.t_final, self.dt = n_points, t_final, dt
        self.n_runs = n_runs if self.n_runs is None else self.n_runs
        self.batch, self.bar = n_runs, self.bar if self.bar is not None else bar
        self._run_points = n_points
        return n_points >= PILOT_STEPS + 2 and not (math.isinf(self.limit) and self.bar is None)

    def lap(self, k: int) -> int:
        """Time step `k` (1: start the clock); once timed long enough, estimate and check.

        Parameters
        ----------
        k : int
            The step just taken: 1, then ``1 + PILOT_STEPS``, ``1 + 2 PILOT_STEPS``, ...

        Returns
        -------
        int
            The next step to call it at (-1: none).

        Raises
        ------
        ValueError
            When the estimate exceeds the limit (:func:`check_estimate`); the progress
            bar is closed first.
        PilotDone
            For a pilot, once timed and within the limit.
        """
        now = perf_counter()
        if k == 1:
            self._t0 = now
            return 1 + PILOT_STEPS
        if now - self._t0 < PILOT_SECONDS and k + PILOT_STEPS < self._run_points:
            return k + PILOT_STEPS  # one more lap
        self.conclude((now - self._t0) / (k - 1), k - 1)
        return _NEVER

    def conclude(self, step_seconds: float, steps: int, *, extra=0.0, basis: str = "") -> None:
        """Estimate the job from a measured step time, show it and check it against the limit.

        Parameters
        ----------
        step_seconds : float
            Wall time of one step of the timed batch, s.
        steps : int
            Steps it was measured on.
        extra : float, default 0
            Seconds added once to the estimate (the compiled engine's compile time).
        basis : str, default ''
            Said before the measured step time in the message (how `extra` was found).

        Raises
        ------
        ValueError
            When the estimate exceeds the limit (:func:`check_estimate`); the progress
            bar is closed first.
        PilotDone
            For a pilot, once estimated within the limit.
        """
        self.step_seconds = step_seconds
        self.seconds = extra + step_seconds * (self.n_points - 1) * self.rounds
        if self.bar is not None:
            self.bar.set_postfix_str(f"estimate {format_seconds(self.seconds)}", refresh=False)
            if self.seconds > self.limit:  # refused: no bar left under the message
                self.bar.close()
        rounds = f", {self.rounds:g} such batches in turn" if self.rounds != 1 else ""
        lead = f"{basis} " if basis else ""
        check_estimate(
            self.seconds,
            self.limit,
            where=self.where,
            n_runs=self.n_runs,
            t_final=self.t_final,
            dt=self.dt,
            basis=f"{lead}{1e3 * self.step_seconds:.3g} ms per step of a batch of {self.batch} "
            f"run{'s' if self.batch != 1 else ''}, measured on {steps} steps{rounds}",
        )
        if self.pilot:
            raise PilotDone


def job_guard(
    limit: float, where: str, *, t_final: float, dt: float, n_runs: int, rounds: float, bar
) -> CostGuard | None:
    """Return the guard of a job that runs its batches elsewhere, or None if not needed.

    Parameters
    ----------
    limit : float
        The limit, s.
    where : str
        The entry point.
    t_final, dt : float
        Horizon and step of each run, s.
    n_runs : int
        Runs of the whole job.
    rounds : float
        Batches one worker runs one after the other.
    bar : tqdm.tqdm or None
        The job's progress bar.

    Returns
    -------
    CostGuard or None
        None (no pilot) when no bar is shown and the job is :func:`obviously_short` or
        too short to time; otherwise a guard to run a pilot with (its run raises
        :class:`PilotDone` once timed).
    """
    n_points = FixedGrid(0.0, t_final, dt).n_points
    if n_points < PILOT_STEPS + 2:
        return None
    if bar is None and obviously_short(limit, n_points, n_runs, rounds):
        return None
    kw = {"n_runs": n_runs, "rounds": rounds, "t_final": t_final, "dt": dt, "bar": bar}
    return CostGuard(limit, where, pilot=True, **kw)

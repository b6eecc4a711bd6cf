"""The result of a robust tuning, :class:`TuneResult`: gains, criteria, history, text.

What :func:`rovctl.tune` returns (:mod:`rovctl.studies.tuning.search`): the best gains and
their criteria over the tuning and the validation scenarios beside the design's own gains,
the optimiser's history, and its export (JSON, CSV) and text report.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ...core.records import Exportable, jsonable

__all__ = ["TuneResult"]


@dataclass
class TuneResult(Exportable):
    """Result of :func:`tune`.

    Attributes
    ----------
    design : str
        Tuned design or loop name.
    gains : dict of str to float
        The best gains found (feasible) or, for an infeasible problem, the least
        violating ones.
    bounds : dict of str to (float, float)
        The search range of each gain.
    objective : str
        The minimised criterion (canonical name, e.g. ``'itae_e1'``).
    constraints : list of str
        The constraints (``'isv<=400'``).
    quantile : float or None
        The quantile of the scenarios taken (None: the worst case).
    tuning : dict
        The best gains on the tuning scenarios: ``objective``, ``constraints`` (value
        of each constrained criterion), ``violation`` (sum of the relative violations),
        ``feasible``, ``n_scenarios``, ``seed``.
    validation : dict
        The same on a fresh set of scenarios drawn with ``validation_seed``; a gap to
        ``tuning`` shows overfitting to the tuning draws.
    baseline : dict or None
        The loop's own gains (for a thesis design: the thesis's, eq. 5.1): ``gains``,
        ``tuning`` and ``validation`` as above; None when a tuned parameter has no
        numeric default.
    history : list of dict
        Per generation (0: the initial population): ``generation``, ``evaluated``
        (members simulated), ``feasible`` (feasible members among them),
        ``best_objective`` (best feasible so far, None before the first),
        ``best_violation`` (smallest violation so far), ``elapsed_s``.
    feasible : bool
        The gains meet every constraint on the tuning scenarios.
    success : bool
        Feasible with a finite objective; never True for an infeasible problem.
    message : str
        What happened, in words that agree with `feasible` and `success`: feasible and
        whether the search converged or stopped at its generation limit, or why the
        result is infeasible or not finite.
    n_runs : int
        Closed-loop runs simulated: the populations, the baseline gains on the tuning
        scenarios (SciPy's scaling of the initial population moves a seeded member by a
        rounding step, so the baseline is simulated at its exact gains), and the
        validation; a member met again comes from the cache and is not simulated again.
    elapsed_s : float
        Wall time, s.
    meta : dict
        The settings: horizon, step, solver, band, ranges of the scenarios, seeds,
        population size, generations, executor parts; ``pool_restarts`` and
        ``retried_parts``: process pools replaced after a lost worker and the parts of
        batches run again on them; ``resumed_members``: members read back from the
        journal `out` instead of simulated (0 without ``resume``).
    """

    design: str
    gains: dict
    bounds: dict
    objective: str
    constraints: list
    quantile: float | None
    tuning: dict
    validation: dict
    baseline: dict | None
    history: list
    feasible: bool
    success: bool
    message: str
    n_runs: int
    elapsed_s: float
    meta: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        """Return the result as strict-JSON data (non-finite numbers become None)."""
        return jsonable(
            {
                "design": self.design,
                "gains": self.gains,
                "bounds": self.bounds,
                "objective": self.objective,
                "constraints": self.constraints,
                "quantile": self.quantile,
                "tuning": self.tuning,
                "validation": self.validation,
                "baseline": self.baseline,
                "history": self.history,
                "feasible": self.feasible,
                "success": self.success,
                "message": self.message,
                "n_runs": self.n_runs,
                "elapsed_s": self.elapsed_s,
                "meta": self.meta,
            }
        )

    def format_text(self) -> str:
        """Return a plain-text report: gains and criteria, tuned beside the baseline.

        Returns
        -------
        str
            The report.
        """
        q = "worst case" if self.quantile is None else f"quantile {self.quantile:g}"
        lines = [
            f"tune {self.design}: minimise {self.objective} ({q} over the scenarios)"
            + (f" subject to {', '.join(self.constraints)}" if self.constraints else ""),
            "result: "
            + (
                self.message
                if self.feasible
                else self.message.replace("infeasible", "INFEASIBLE", 1)
            ),
            "",
        ]
        base = self.baseline
        head = f"{'gain':<22}{'range':>22}{'tuned':>12}"
        lines.append(head + (f"{'baseline':>12}" if base else ""))
        for k, v in self.gains.items():
            lo, hi = self.bounds[k]
            row = f"{k:<22}{f'[{lo:g}, {hi:g}]':>22}{v:>12.5g}"
            if base:
                row += f"{base['gains'][k]:>12.5g}"
            lines.append(row)
        lines.append("")
        cols = [("tuned, tuning", self.tuning), ("tuned, validation", self.validation)]
        if base:
            cols += [
                ("baseline, tuning", base["tuning"]),
                ("baseline, valid.", base["validation"]),
            ]
        lines.append(f"{'criterion':<22}" + "".join(f"{c:>19}" for c, _ in cols))
        rows = [self.objective, *self.constraints]
        for r in rows:
            line = f"{r:<22}"
            for _, d in cols:
                v = d["objective"] if r == self.objective else d["constraints"][r]
                line += f"{v:>19.6g}"
            lines.append(line)
        line = f"{'feasible':<22}" + "".join(f"{d['feasible']!s:>19}" for _, d in cols)
        lines.append(line)
        n_t, n_v = self.tuning["n_scenarios"], self.validation["n_scenarios"]
        lines += [
            "",
            f"{len(self.history) - 1} generations, {self.n_runs} runs, {self.elapsed_s:.1f} s; "
            f"{n_t} tuning scenarios (seed {self.tuning['seed']}), {n_v} validation "
            f"scenarios (seed {self.validation['seed']})",
        ]
        return "\n".join(lines)

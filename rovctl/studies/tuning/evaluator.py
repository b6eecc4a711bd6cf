r"""Criteria over scenarios: what :func:`rovctl.tune` evaluates, and how.

The parts of a tuning that are not the search: the criteria an objective or a constraint
may name (:data:`METRICS`, :data:`BOUND_KEYS`) and their parsing
(:func:`parse_constraint`), the scenario draws (:func:`mismatch_ranges`), the checks of
the tuned and drawn names against the loop, and the evaluation of a population of gain
vectors on a set of scenarios as one batch of :func:`rovctl.simulate_batch` (split into
parts on an executor), each criterion taken over the scenarios as the worst case or a
quantile.
"""

from __future__ import annotations

import math
import os
import re
import warnings
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass, field

import control as ct
import numpy as np

from ...analysis.bounds.controllers import controller_bounds
from ...blocks.block import Block
from ...blocks.cases import design_loop
from ...blocks.controllers.catalog import design_key
from ...blocks.controllers.ntsmc import CONTROLLERS, ControllerDesign
from ...blocks.plants import rov_pitch_plant
from ...core import validation as V
from ...engine.batch import AUTO, check_settings, run_batch
from ...engine.compiled import engine_for
from ...engine.cost import PilotDone
from ...engine.inputs import ExternalInputs
from ...engine.pools import PoolRunner
from ..registry import CATALOG, CONTROLLER_RANGES

__all__ = [
    "BOUND_KEYS",
    "FINITE_VIOLATION_MAX",
    "METRICS",
    "NONFINITE_VIOLATION",
    "PENALTY",
    "Constraint",
    "Context",
    "Evaluator",
    "Metric",
    "bound_setup",
    "check_param",
    "check_spec",
    "check_vary",
    "default_value",
    "draw",
    "loop_of",
    "mismatch_ranges",
    "parse_constraint",
    "report",
    "setup",
]

METRICS = {
    "iae": "integral of |e| (eq. 5.3); e = e1, or iae_<signal> (iae_e2)",
    "itae": "integral of t |e| (eq. 5.4); e = e1, or itae_<signal>",
    "ise": "integral of e^2; e = e1, or ise_<signal>",
    "isv": "integral of u^2 (eq. 5.5)",
    "tv": "total variation of u over the horizon, sum |u(t_k+1) - u(t_k)|",
    "settle": "settling time of |e1| into the band tol, s (inf if not settled); settle_<signal>",
    "peak_u": "largest |u| on the grid",
}
"""Criteria an objective or a constraint may name (case-insensitive), with their meaning."""

BOUND_KEYS = ("T", "T_s", "T_r")
"""Settling-time bounds a constraint may name (:func:`rovctl.controller_bounds`): total,
reaching and sliding phase, s. A bound that does not apply to a run counts as violated."""

PENALTY = 1e30
"""Energy handed to the optimiser for an objective that is infinite or NaN (a run that did
not settle or went non-finite): ``PENALTY x (1 + share of such scenarios)``, so that
fewer failing scenarios rank better; the reported values stay ``inf``."""

NONFINITE_VIOLATION = 1e6
"""Relative violation of a constraint whose value (worst case or quantile) is infinite or
NaN: ``NONFINITE_VIOLATION x (1 + share of scenarios that violate it)``. A finite relative
violation counts at most :data:`FINITE_VIOLATION_MAX`, so such a member ranks below any
member whose violations are all finite (for fewer than 1000 constraints), and, among
such members, the one with fewer violating scenarios first: the search is not blind
before a first member settles in every scenario."""

FINITE_VIOLATION_MAX = 1e3
"""Largest relative violation a finite constraint value counts (a value 1000 times its
limit); see :data:`NONFINITE_VIOLATION`. The two scales stay far enough apart for a sum
of violations to keep the finite terms' ties exact."""

_ERROR_METRICS = {"iae": "IAE", "itae": "ITAE", "ise": "ISE"}
_CONTROL_METRICS = ("isv", "tv", "peak_u")
_CONSTRAINT = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_.]*)\s*(<=|>=)\s*(\S+)\s*$")


# --- criteria --------------------------------------------------------------------------


@dataclass(frozen=True)
class Metric:
    """A parsed criterion: canonical name, batch column and what it needs recorded."""

    name: str  # canonical: 'itae_e1', 'isv', 'settle_e1', 'T'
    column: str | None  # batch metric ('ITAE_e1'); None for a bound
    error: str | None = None  # error signal it needs
    settle: str | None = None  # signal whose settling it needs
    control: bool = False
    bound: str | None = None


def _known() -> str:
    return (
        "metrics are iae, itae, ise (of e1; iae_<signal> for another error), isv, tv, "
        "settle (of e1; settle_<signal>), peak_u"
    )


def _metric(text, what: str, *, bounds: bool) -> Metric:
    if not isinstance(text, str) or not text.strip():
        raise ValueError(f"{what}: a metric must be a name, got {text!r}; {_known()}")
    raw = text.strip()
    low = raw.lower()
    if bounds and low in {b.lower() for b in BOUND_KEYS}:
        key = next(b for b in BOUND_KEYS if b.lower() == low)
        return Metric(key, None, bound=key)
    if low in _CONTROL_METRICS:
        column = {"isv": "ISV", "tv": "total_variation_rate", "peak_u": "peak_u"}[low]
        return Metric(low, column, control=True)
    base, _, sig = raw.partition("_")
    base = base.lower()
    if base in _ERROR_METRICS:
        sig = sig or "e1"
        return Metric(f"{base}_{sig}", f"{_ERROR_METRICS[base]}_{sig}", error=sig)
    if base == "settle":
        sig = sig or "e1"
        return Metric(f"settle_{sig}", f"settle_{sig}", settle=sig)
    extra = f"; bounds {', '.join(BOUND_KEYS)}" if bounds else ""
    raise ValueError(f"{what}: unknown metric {raw!r}; {_known()}{extra}")


@dataclass(frozen=True)
class Constraint:
    """A parsed constraint: criterion, ``'<='`` or ``'>='``, limit."""

    metric: Metric
    op: str  # '<=' or '>='
    limit: float

    @property
    def text(self) -> str:
        """Return the canonical text, ``'isv<=400'``."""
        return f"{self.metric.name}{self.op}{self.limit:g}"


def parse_constraint(spec) -> tuple[str, str, float]:
    """Parse one constraint: ``'isv<=400'``, ``'settle>=0.5'`` or a tuple.

    Parameters
    ----------
    spec : str or tuple
        ``'METRIC<=VALUE'`` / ``'METRIC>=VALUE'`` (spaces allowed) or
        ``(metric, '<=' or '>=', value)``. ``METRIC`` is a key of :data:`METRICS` (with
        an optional signal suffix, ``iae_e2``) or a bound of :data:`BOUND_KEYS`.

    Returns
    -------
    tuple
        ``(canonical metric name, operator, limit)``.

    Raises
    ------
    ValueError
        For a malformed constraint, an unknown metric or a limit that is not a finite
        number.

    Examples
    --------
    >>> from rovctl.studies.tuning.evaluator import parse_constraint
    >>> parse_constraint("ISV <= 400")
    ('isv', '<=', 400.0)
    >>> parse_constraint(("settle", "<=", 2.5))
    ('settle_e1', '<=', 2.5)
    """
    c = _constraint(spec)
    return c.metric.name, c.op, c.limit


def _constraint(spec) -> Constraint:
    if isinstance(spec, str):
        m = _CONSTRAINT.match(spec)
        if not m:
            raise ValueError(
                f"constraint must look like METRIC<=VALUE or METRIC>=VALUE, got {spec!r}"
            )
        name, op, value = m.groups()
        try:
            limit = float(value)
        except ValueError:
            raise ValueError(f"constraint {spec!r}: the limit {value!r} is not a number") from None
    elif isinstance(spec, tuple) and len(spec) == 3:
        name, op, limit = spec
        if op not in ("<=", ">="):
            raise ValueError(f"constraint {spec!r}: the operator must be '<=' or '>='")
        limit = V.number(f"constraint {spec!r} limit", limit)
    else:
        raise ValueError(
            f"constraint must be 'METRIC<=VALUE', 'METRIC>=VALUE' or (metric, op, value), "
            f"got {spec!r}"
        )
    if not math.isfinite(limit):
        raise ValueError(f"constraint {spec!r}: the limit must be finite, got {limit!r}")
    return Constraint(_metric(name, f"constraint {spec!r}", bounds=True), op, float(limit))


def _constraints(constraints) -> list[Constraint]:
    if constraints is None:
        return []
    if isinstance(constraints, (str, tuple)):
        constraints = [constraints]
    if isinstance(constraints, Mapping):
        constraints = [(k, "<=", v) for k, v in constraints.items()]
    out = [_constraint(c) for c in constraints]
    names = [c.text for c in out]
    if len(set(names)) != len(names):
        raise ValueError(f"constraints: the same constraint is given twice in {names}")
    return out


def mismatch_ranges(
    fraction: float = 0.2,
    nominal: Mapping[str, float] | None = None,
) -> dict[str, tuple[float, float]]:
    r"""Return scenario ranges for a relative model mismatch: ``nominal x (1 -+ fraction)``.

    Parameters
    ----------
    fraction : float, default 0.2
        Relative mismatch, in [0, 1) (0.2: +-20 %).
    nominal : mapping of str to float, optional
        Parameter keys and their nominal values; default the thesis plant's
        ``{'plant.a1': 0.6, 'plant.a2': 3.0, 'plant.b': 2.0}`` (eq. 5.2), whose
        controller keeps its model (``a1_hat``, ...), so the draws are model errors.

    Returns
    -------
    dict of str to (float, float)
        ``{key: (low, high)}``, low <= high, for `ranges` of :func:`rovctl.tune`.

    Raises
    ------
    ValueError
        For a fraction outside [0, 1) or a non-finite nominal value.

    Examples
    --------
    >>> from rovctl.studies.tuning.evaluator import mismatch_ranges
    >>> mismatch_ranges(0.2)["plant.b"]
    (1.6, 2.4)
    """
    f = V.finite("fraction", fraction)
    if not 0.0 <= f < 1.0:
        raise ValueError(f"fraction must lie in [0, 1), got {fraction!r}")
    if nominal is None:  # the pitch plant's own defaults (eq. 5.2)
        nominal = {f"plant.{k}": v for k, v in rov_pitch_plant().params.items()}
    out = {}
    for k, v in nominal.items():
        v = V.finite(f"nominal[{k!r}]", v)
        lo, hi = sorted((round(v * (1.0 - f), 12), round(v * (1.0 + f), 12)))
        out[str(k)] = (lo, hi)
    return out


# --- the loop and its names ------------------------------------------------------------


def _controller_names() -> tuple[str, ...]:

    return tuple(e["name"] for e in CATALOG)


# Loops built from a design name or a factory, by spec, so that a worker process builds
# each once per tuning, not once per generation; the least recently used goes first.
_BUILT: OrderedDict = OrderedDict()
_BUILT_MAX = 8


def loop_of(spec):
    """Return the loop of a spec (a design name, a loop or a loop factory); cached by spec."""
    if isinstance(spec, ct.InputOutputSystem):
        return spec
    try:
        loop = _BUILT[spec]
    except (KeyError, TypeError):
        pass
    else:
        _BUILT.move_to_end(spec)
        return loop
    loop = design_loop(spec) if isinstance(spec, str) else spec()
    if not isinstance(loop, ct.NonlinearIOSystem):
        raise TypeError(
            f"the loop factory must return a control.NonlinearIOSystem, got {type(loop).__name__}"
        )
    try:
        _BUILT[spec] = loop
    except TypeError:
        pass
    else:
        while len(_BUILT) > _BUILT_MAX:
            _BUILT.popitem(last=False)
    return loop


def check_spec(loop_or_design):
    """Return a design name (lower case), a loop or a loop factory; refuse the rest."""
    if isinstance(loop_or_design, str):
        key = design_key(loop_or_design)
        V.one_of("loop_or_design", key, _controller_names())
        return key
    if isinstance(loop_or_design, ct.InputOutputSystem):
        return loop_or_design
    if callable(loop_or_design):
        return loop_or_design
    raise TypeError(
        "loop_or_design must be a design name, a loop (control.NonlinearIOSystem) or a "
        f"zero-argument callable returning a loop, got {type(loop_or_design).__name__}"
    )


def _parameters(plan) -> list[str]:
    """Every parameter key of the loop: ``'block.name'`` and the bare ``'name'``."""
    scoped = [f"{p.name}.{k}" for p in plan.parts for k in p.params]
    bare = sorted({k for p in plan.parts for k in p.params})
    return scoped + bare


def default_value(plan, key: str) -> float | None:
    """Return the loop's own value of a parameter key (the first block that has it)."""
    if "." in key:
        bname, pname = key.split(".", 1)
        parts = [p for p in plan.parts if p.name == bname]
    else:
        pname = key
        parts = [p for p in plan.parts if key in p.params]
    for p in parts:
        v = p.params.get(pname)
        if V.is_number(v):
            return float(v)
    return None


def check_vary(plan, vary) -> dict[str, tuple[float, float]]:
    """Return the checked search ranges ``{name: (low, high)}``, low < high."""
    if not isinstance(vary, Mapping):
        raise TypeError(f"vary must be a dict name -> (low, high), got {type(vary).__name__}")
    allowed = _parameters(plan)
    if not vary:
        raise ValueError(
            f"vary is empty: name at least one parameter to tune with its range (low, high); "
            f"parameters of {plan.system.name!r}: {allowed}"
        )
    out = {}
    for name, spec in vary.items():
        if not isinstance(name, str):
            raise TypeError(f"vary: keys must be parameter names (str), got {name!r}")
        if name in plan.state_labels:
            raise ValueError(
                f"vary: {name!r} is an initial state, not a gain; initial states are "
                "scenarios (ranges=...)"
            )
        lo, hi = V.range_pair(f"vary[{name!r}]", spec, strict=True)
        check_param(plan, name, [lo, hi], "vary")
        out[name] = (lo, hi)
    return out


def check_param(plan, name: str, values, what: str) -> None:
    """Check that ``name`` is a parameter of the loop and its validator takes ``values``."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", V.TheoremConditionWarning)
            plan.resolve_params({name: np.asarray(values, dtype=float)}, batch=True, where=what)
    except V.UnknownNameError:
        raise ValueError(
            f"{what}: {name!r} is not a parameter of {plan.system.name!r}; parameters are "
            f"{_parameters(plan)}"
        ) from None
    except (TypeError, ValueError) as exc:
        shown = ", ".join(f"{v:g}" for v in values)
        raise ValueError(f"{what}[{name!r}] = ({shown}): {exc}") from None


def _check_ranges(plan, ranges, vary) -> dict[str, tuple[float, float]]:
    if not isinstance(ranges, Mapping):
        raise TypeError(f"ranges must be a dict name -> (low, high), got {ranges!r}")
    out = {}
    for name, spec in ranges.items():
        if not isinstance(name, str):
            raise TypeError(f"ranges: keys must be state or parameter names, got {name!r}")
        if name in vary:
            raise ValueError(f"ranges: {name!r} is also tuned (vary); give it in one of them")
        lo, hi = V.range_pair(f"ranges[{name!r}]", spec)
        if name not in plan.state_labels:
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", V.TheoremConditionWarning)
                    plan.resolve_params({name: np.array([lo, hi])}, batch=True, where="ranges")
            except V.UnknownNameError:
                raise ValueError(
                    f"ranges: {name!r} is neither a state {plan.state_labels} nor a parameter "
                    f"of the loop; parameters are {_parameters(plan)}"
                ) from None
        out[name] = (lo, hi)
    return out


def draw(ranges, n: int, seed: int) -> dict[str, np.ndarray]:
    """Return `n` uniform draws of each range, from ``default_rng(seed)``, in order."""
    rng = np.random.default_rng(seed)
    return {k: rng.uniform(lo, hi, n) for k, (lo, hi) in ranges.items()}


# --- evaluating a population -----------------------------------------------------------


def _run_part(spec, x0, params, settings):
    """Run one part of a population's batch (executed in a worker); metrics only."""
    res = run_batch(
        loop_of(spec),
        settings["t_final"],
        x0=x0 or None,
        params=params or None,
        dt=settings["dt"],
        solver=settings["solver"],
        metrics_only=True,
        errors=settings["errors"],
        control=settings["control"],
        settling=settings["settling"],
        progress=False,
        validate=False,
        where="tune",
        guard=settings.get("guard"),  # a pilot's (rovctl.engine.cost), in-process only
        backend=settings["backend"],
    )
    return dict(res.metrics), res.finite


def _initial_part(spec, x0, params, settings):
    """Return ``e1(0)``, ``e2(0)``, ``s(0)`` of the controller of each run (for bounds)."""
    blk = settings["bound_block"]
    names = [f"{blk}.e1", f"{blk}.e2", f"{blk}.s"]
    res = run_batch(
        loop_of(spec),
        settings["dt"],
        x0=x0 or None,
        params=params or None,
        dt=settings["dt"],
        solver=settings["solver"],
        outputs=names,
        errors=(),
        control=None,
        progress=False,
        validate=False,
        where="tune",
        backend="numpy",  # one step: nothing to compile for
    )
    return np.stack([res.signal(n)[:, 0] for n in names])


class Evaluator:
    """Evaluate members (gain vectors) on a fixed set of scenarios, one batch per call."""

    def __init__(self, ctx, scenarios: dict[str, np.ndarray], n: int):
        self.ctx = ctx
        self.scen = scenarios
        self.n = n
        self.cache: dict[bytes, dict] = {}
        self.new = 0  # members simulated by the last call of evaluate
        self.runs = 0  # closed-loop runs simulated so far (members x scenarios)

    def _tasks(self, X):
        ctx, S = self.ctx, self.n
        P = X.shape[0]
        cuts = np.array_split(np.arange(S), min(ctx.n_parts, S))
        tasks = []
        for idx in cuts:
            m = idx.size
            x0, params = {}, dict(ctx.fixed)
            for i, name in enumerate(ctx.names):
                params[name] = np.repeat(X[:, i], m)
            for name, v in self.scen.items():
                target = x0 if name in ctx.states else params
                target[name] = np.tile(v[idx], P)
            tasks.append((idx, x0, params))
        return tasks

    def _run(self, fn, X) -> list:
        ctx = self.ctx
        tasks = self._tasks(X)
        spec = ctx.local if ctx.runner.pool is None else ctx.spec  # in-process: the loop
        results = ctx.runner.run(fn, [(spec, x0, p, ctx.settings) for _, x0, p in tasks])
        return [(task[0], r) for task, r in zip(tasks, results, strict=True)]

    def pilot(self, X, guard) -> None:
        """Time the first steps of the first part of the batch of members `X` (`guard`)."""
        _, x0, params = self._tasks(X)[0]
        try:
            _run_part(self.ctx.local, x0, params, {**self.ctx.settings, "guard": guard})
        except PilotDone:
            pass

    def values(self, X) -> dict[str, np.ndarray]:
        """Return every criterion per member and scenario, shape (P, S); NaN if non-finite."""
        ctx = self.ctx
        P, S = X.shape[0], self.n
        out = {m.name: np.full((P, S), np.nan) for m in ctx.metrics if m.bound is None}
        for idx, (metrics, finite) in self._run(_run_part, X):
            for m in ctx.metrics:
                if m.bound is not None:
                    continue
                v = np.asarray(metrics[m.column], dtype=float).reshape(P, idx.size)
                if m.name == "tv":
                    v = v * ctx.settings["t_final"]
                v = np.where(finite.reshape(P, idx.size), v, np.nan)
                out[m.name][:, idx] = v
        bounds = [m for m in ctx.metrics if m.bound is not None]
        if bounds:
            out.update(self._bounds(X, bounds))
        return out

    def _bounds(self, X, bounds) -> dict[str, np.ndarray]:

        ctx = self.ctx
        P, S = X.shape[0], self.n
        vals = {m.name: np.full((P, S), np.inf) for m in bounds}
        tuned = [(i, ctx.bound_key(name)) for i, name in enumerate(ctx.names)]
        tuned = [(i, key) for i, key in tuned if key is not None]
        drawn = [(v, ctx.bound_key(name)) for name, v in self.scen.items()]
        drawn = [(v, key) for v, key in drawn if key is not None]
        parts = self._run(_initial_part, X)
        with warnings.catch_warnings():
            # the candidate gains' theorem conditions, for every member and scenario
            warnings.simplefilter("ignore")
            for idx, E in parts:
                E = E.reshape(3, P, idx.size)
                for p in range(P):
                    for jj, j in enumerate(idx):
                        cp = dict(ctx.bound_params)
                        cp.update({key: float(X[p, i]) for i, key in tuned})
                        cp.update({key: float(v[j]) for v, key in drawn})
                        e0 = (float(E[0, p, jj]), float(E[1, p, jj]))
                        try:
                            recs = controller_bounds(
                                ctx.bound_design, cp, e0, float(E[2, p, jj]), warn=False
                            )
                        except (TypeError, ValueError):
                            continue
                        for m in bounds:
                            rec = recs[m.bound]
                            if rec.applicable and rec.value is not None:
                                vals[m.name][p, j] = float(rec.value)
        return vals

    def evaluate(self, X) -> list[dict]:
        """Return, per member, the aggregated criteria, constraint functions and energy."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        keys = [row.tobytes() for row in X]
        todo = [i for i, k in enumerate(keys) if k not in self.cache]
        self.new = len(todo)
        self.runs += len(todo) * self.n
        if todo:
            sub = X[todo]
            vals = self.values(sub)
            for r, i in enumerate(todo):
                self.cache[keys[i]] = self.ctx.summarize({k: v[r] for k, v in vals.items()})
        return [self.cache[k] for k in keys]


def _aggregate(v: np.ndarray, quantile: float | None, larger_is_worse: bool) -> float:
    """Worst case (quantile None) or the quantile of the worst side; NaN counts as worst."""
    bad = np.inf if larger_is_worse else -np.inf
    v = np.where(np.isnan(v), bad, v)
    if quantile is None:
        return float(v.max() if larger_is_worse else v.min())
    if larger_is_worse:
        return float(np.quantile(v, quantile, method="higher"))
    return float(np.quantile(v, 1.0 - quantile, method="lower"))


@dataclass
class Context:
    """Everything an evaluation needs: loop, names, criteria, settings, executor.

    ``runner`` runs the parts of each batch (in-process by default; on the tuning's
    executor, with the sweep's retry rule for lost pool workers,
    :class:`rovctl.engine.pools.PoolRunner`).
    """

    spec: object
    local: object
    names: list[str]
    states: tuple
    fixed: dict
    metrics: list[Metric]
    objective: Metric
    constraints: list[Constraint]
    quantile: float | None
    settings: dict
    runner: PoolRunner = field(default_factory=lambda: PoolRunner(None))
    n_parts: int = 1
    bound_design: str | None = None
    bound_block: str | None = None
    bound_params: dict = field(default_factory=dict)

    def bound_key(self, name: str) -> str | None:
        """Return the controller parameter a varied or drawn key sets, or None."""
        if "." in name:
            b, p = name.split(".", 1)
            return p if b == self.bound_block and p in self.bound_params else None
        return name if name in self.bound_params else None

    def summarize(self, vals: dict[str, np.ndarray]) -> dict:
        """Return one member's criteria over its scenarios, constraint values, energy."""
        q = self.quantile
        ov = np.asarray(vals[self.objective.name], dtype=float)
        obj = _aggregate(ov, q, True)
        cons, g = {}, []
        for c in self.constraints:
            worse_up = c.op == "<="
            cv = np.asarray(vals[c.metric.name], dtype=float)
            v = _aggregate(cv, q, worse_up)
            cons[c.text] = v
            scale = max(abs(c.limit), 1e-12)
            gi = (v - c.limit) / scale if worse_up else (c.limit - v) / scale
            if math.isfinite(gi):
                gi = min(gi, FINITE_VIOLATION_MAX)
            else:
                with np.errstate(invalid="ignore"):
                    bad = ~np.isfinite(cv) | ((cv > c.limit) if worse_up else (cv < c.limit))
                gi = NONFINITE_VIOLATION * (1.0 + float(bad.mean()))
            g.append(gi)
        g = np.array(g, dtype=float)
        violation = float(np.maximum(g, 0.0).sum()) if g.size else 0.0
        energy = obj
        if not math.isfinite(obj):
            energy = PENALTY * (1.0 + float((~np.isfinite(ov)).mean()))
        return {
            "objective": obj,
            "constraints": cons,
            "g": g,
            "violation": violation,
            "feasible": violation == 0.0,
            "energy": energy,
        }


def report(s: dict, n: int, seed: int) -> dict:
    """Return the public form of a member's summary on `n` scenarios drawn with `seed`."""
    return {
        "objective": s["objective"],
        "constraints": dict(s["constraints"]),
        "violation": s["violation"],
        "feasible": s["feasible"],
        "n_scenarios": n,
        "seed": seed,
    }


def bound_setup(ctx: Context, loop) -> None:
    """Find the loop's rovctl controller, whose theorem's bounds the constraints read."""
    subs = list(loop.syslist) if isinstance(loop, ct.InterconnectedSystem) else [loop]
    found = [
        s
        for s in subs
        if isinstance(s, Block)
        and isinstance(s.design, ControllerDesign)
        and s.design.key in (*CONTROLLERS, "toism")
    ]
    if len(found) != 1:
        raise ValueError(
            f"constraints on {list(BOUND_KEYS)} need a loop holding one rovctl controller "
            f"(ntsmc1 ... antsmc2, toism); {loop.name!r} holds {len(found)}"
        )
    blk = found[0]
    ctx.bound_design = blk.design.key
    ctx.bound_block = blk.name
    ctx.bound_params = {k: float(v) for k, v in blk.params.items() if V.is_number(v)}
    ctx.settings["bound_block"] = blk.name


def setup(
    spec,
    loop,
    plan,
    names,
    *,
    objective,
    constraints,
    ranges,
    params,
    quantile,
    t_final,
    dt,
    solver,
    tol,
    errors,
    control,
    n_batch,
    executor,
    parts,
    backend=None,
):
    """Check everything but the search settings; return ``(context, ranges, settings)``.

    The engine of the batches is chosen here, once (``backend``: as in
    :func:`rovctl.simulate_batch`, None for the configured default; ``'auto'`` warns
    once when the loop cannot be compiled) and kept in ``settings['backend']``.
    """
    if ranges is None:
        ranges = dict(CONTROLLER_RANGES) if isinstance(spec, str) else {}
    scen_ranges = _check_ranges(plan, ranges, names)
    fixed = dict(params or {})
    for k in fixed:
        if k in names or k in scen_ranges:
            raise ValueError(f"params: {k!r} is also tuned or drawn; give it in one place")
    if fixed:
        plan.resolve_params(fixed, where="params")
    obj = _metric(objective, "objective", bounds=False)
    cons = _constraints(constraints)
    if quantile is not None:
        quantile = V.finite("quantile", quantile)
        if not 0.0 < quantile <= 1.0:
            raise ValueError(f"quantile must lie in (0, 1] (None: worst case), got {quantile!r}")
    tol = V.positive("tol", tol)
    tf = (20.0 if isinstance(spec, str) else 10.0) if t_final is None else t_final
    step = 1e-3 if dt is None else dt

    metrics = [obj, *(c.metric for c in cons)]
    err = set()
    if errors is not None:
        err = set(plan.output_labels) & {"e1", "e2"} if errors == AUTO else set(errors)
    err |= {m.error for m in metrics if m.error}
    if isinstance(control, str) and control == AUTO:
        control = "u" if "u" in plan.output_labels else None
    if control is None and any(m.control for m in metrics):
        raise ValueError(
            f"{[m.name for m in metrics if m.control]} need a control signal: the loop has "
            "no output 'u'; name it with control='block.signal'"
        )
    settling = {m.settle: tol for m in metrics if m.settle}
    st = check_settings(
        plan, tf, step, solver, None, 1, True, sorted(err), control, settling, n_batch
    )
    settings = {
        "t_final": st.t_final,
        "dt": st.dt,
        "solver": solver,
        "errors": st.errors,
        "control": st.control,
        "settling": dict(st.settling),
        "tol": tol,
        "backend": engine_for(backend, plan, ExternalInputs(plan.input_labels, 0.0, None), "tune"),
    }
    n_parts = 1 if executor in (None, "serial") else (os.cpu_count() or 1)
    if parts is not None:
        n_parts = V.integer("parts", parts, minimum=1)
    ctx = Context(
        spec=spec,
        local=loop,
        names=names,
        states=tuple(plan.state_labels),
        fixed=fixed,
        metrics=metrics,
        objective=obj,
        constraints=cons,
        quantile=quantile,
        settings=settings,
        n_parts=n_parts,
    )
    if any(m.bound for m in metrics):
        bound_setup(ctx, loop)
    return ctx, scen_ranges, st

"""Command-line interface: ``rovctl reproduce``, ``simulate``, ``sweep``, ``audit``, ...

A thin layer over the library: it parses arguments (:mod:`rovctl.cli.options`), calls
:mod:`rovctl.studies.thesis`, :func:`rovctl.simulate`, :func:`rovctl.sweep`, the audits
(``rovctl vehicle-audit``: :mod:`rovctl.cli.vehicle`) and formats the results. Bad input
gives a one-line message on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import os
import shutil
import sys
import traceback
import warnings
from collections.abc import Sequence

from ..blocks.cases import THESIS_X0, design_loop
from ..blocks.controllers.catalog import DESIGN_NAMES, design_key
from ..core import validation as V
from ..core.backend import JAX_EXTRA, compile_cache_environment, jax_available
from ..core.config import BACKEND_ENV, BACKENDS, resolve_backend
from ..core.journal import JournalError
from ..core.records import jsonable
from ..core.validation import FeedthroughError, SimulationError
from ..engine.cost import MAX_ESTIMATED_SECONDS
from ..engine.simulation import simulate
from ..engine.sweeps import sweep
from ..studies import bluerov2, comparison, digital, observer, thesis
from ..studies.audits.compare import (
    AUDIT_DESIGNS,
    audit,
    bounds_report,
    format_bounds_report,
    format_bounds_table,
)
from ..studies.registry import CATALOG, CONTROLLER_RANGES, format_catalog
from ..studies.tuning.search import mismatch_ranges, tune
from .formats import format_observer, format_output_feedback, format_table_5_1
from .options import (
    Parser,
    UsageError,
    add_audit_draws,
    add_journal,
    audit_ranges,
    given_backend,
    join_negative_values,
    parse_floats,
    parse_param,
    parse_range,
    parse_vary,
    plots_dir,
    progress_flag,
)
from .vehicle import add_vehicle_audit

REPRODUCTIONS = ("table-5.1", "observer", "output-feedback")
STUDIES = ("baselines", "digital", "bluerov2")
"""Studies beyond the thesis ``rovctl reproduce`` runs by name only (not in 'all')."""

REPRODUCE_HELP = """\
what each choice runs (wall time on a two-core machine on the NumPy engine and
python-control's path, --backend numpy; baselines, digital and bluerov2 measured with
other work running; 'all' also with the default backend, compiled with the jax extra):
  all              table-5.1, observer and output-feedback (101 s; compiled 16-17 s,
                   8.4 s with the compiled programs cached, see ROVCTL_COMPILE_CACHE)
  table-5.1        Table 5.1: the four designs' criteria beside the printed ones, the
                   chattering index and the theorems' bounds beside measured settling (22 s)
  observer         the observer case of section 5.3, Figures 5.9-5.10 (20 s)
  output-feedback  each design through each observer beside state feedback (70 s)
  baselines        every design and the baselines continuous, sampled at 10 ms and with
                   a 20 % model error (not in all; about 4 min)
  digital          every design sampled at 1-50 ms, ideal, saturated, noisy, delayed
                   (not in all; about 11 min; compiled 30 s, 47-52 s of CPU, up to
                   165 s measured with other work running)
  bluerov2         the 6-DOF BlueROV2 Heavy: every design at 50 Hz with the T200 limits,
                   a one-sample delay and a current, five scenarios, healthy and with a
                   failed thruster (not in all; 12 min, 26 min measured with
                   other work running)"""


def _write_figures(plot: str, data, directory: str) -> str:
    """Draw `data` with :mod:`rovctl.studies.plotting`'s `plot`, save into `directory`.

    Returns the lines ``wrote PATH`` (matplotlib is imported only when figures are asked
    for).
    """
    from ..studies import plotting

    paths = plotting.save_figures(getattr(plotting, plot)(data), directory)
    return "\n".join(f"wrote {p}" for p in paths)


def _cmd_reproduce(args) -> int:

    plots_dir(args.plots)
    progress = progress_flag(args)
    which = REPRODUCTIONS if args.what == "all" else (args.what,)
    payload, texts = {}, []
    table = None
    for name in which:
        if name == "baselines":
            results = comparison.compare_designs(progress=progress, backend=args.backend)
            payload[name] = jsonable(results)  # a settling time never reached is null
            texts.append(comparison.format_comparison(results))
        if name == "digital":
            results = digital.digital_study(progress=progress, backend=args.backend)
            # the time series are for the figures only
            payload[name] = jsonable({k: v for k, v in results.items() if k != "series"})
            texts.append(digital.format_digital(results))
            if args.plots:
                texts.append(_write_figures("plot_digital", results, args.plots))
        if name == "bluerov2":
            # the study's own default (NumPy) unless --backend is given
            results = bluerov2.reproduce_bluerov2(progress=progress, **given_backend(args))
            payload[name] = jsonable({k: v for k, v in results.items() if k != "series"})
            texts.append(bluerov2.format_bluerov2(results))
            if args.plots:
                texts.append(_write_figures("plot_bluerov2", results, args.plots))
        if name == "observer":
            results = observer.reproduce_observer(progress=progress, backend=args.backend)
            payload[name] = {
                obs: {k: r[k] for k in ("x", "v", "bounds_s")} for obs, r in results.items()
            }
            texts.append(format_observer(results))
            if args.plots:
                texts.append(
                    _write_figures(
                        "plot_figures_5_9_5_10",
                        {o: r["response"] for o, r in results.items()},
                        args.plots,
                    )
                )
        if name == "output-feedback":
            results = observer.reproduce_output_feedback(
                state_feedback=table, progress=progress, backend=args.backend
            )
            payload[name] = results
            texts.append(format_output_feedback(results))
        if name == "table-5.1":
            results = table = thesis.reproduce_table_5_1(progress=progress, backend=args.backend)
            payload[name] = {
                d: {c: r["measured"][c] for c in thesis.CRITERIA} for d, r in results.items()
            }
            texts.append(format_table_5_1(results))

            reps = {
                d: bounds_report(d, response=r["response"], warn=False) for d, r in results.items()
            }
            texts.append(format_bounds_table(reps))
            if len(which) > 1:
                payload["bounds-vs-measured"] = reps
            if args.plots:
                texts.append(
                    _write_figures(
                        "plot_figures_5_1_to_5_5",
                        {d: r["response"] for d, r in results.items()},
                        args.plots,
                    )
                )
    if args.format == "json":
        out = payload[which[0]] if len(which) == 1 else payload
        print(json.dumps(out, indent=2))
    else:
        print("\n\n".join(texts))
    return 0


def _cmd_simulate(args) -> int:
    params = dict(parse_param(p) for p in args.param)
    loop = design_loop(args.design)
    x0 = {"plant_theta": THESIS_X0[0], "plant_q": THESIS_X0[1]}
    if args.x0 is not None:
        vals = parse_floats(args.x0, "--x0")
        if len(vals) != 2:
            raise ValueError(f"--x0 must give 2 values (theta, q), got {len(vals)}")
        x0 = {"plant_theta": vals[0], "plant_q": vals[1]}
    opts = {"dt": args.dt, "solver": args.solver, "max_seconds": args.max_seconds}
    resp = simulate(loop, args.t_final, x0=x0, params=params, backend=args.backend, **opts)
    cols = ["t", "theta", "q", "e1", "e2", "u", "s"]
    labels = list(resp.output_labels)
    series = [resp.time] + [resp.outputs[labels.index(c)] for c in cols[1:]]
    if args.format == "json":
        print(json.dumps({c: s.tolist() for c, s in zip(cols, series, strict=True)}))
    else:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(cols)
        for row in zip(*series, strict=True):
            w.writerow([repr(float(v)) for v in row])
        sys.stdout.write(buf.getvalue())
    return 0


def _cmd_sweep(args) -> int:

    vary = dict(parse_vary(v) for v in args.vary)
    if args.runs is not None:
        V.integer("--runs", args.runs, minimum=1)
    elif any(isinstance(v, tuple) for v in vary.values()):
        raise ValueError("--runs is required with LOW:HIGH entries of --vary (random samples)")
    result = sweep(
        args.design,
        vary=vary,
        n_samples=args.runs,
        seed=args.seed,
        t_final=args.t_final,
        dt=args.dt,
        solver=args.solver,
        chunk_size=args.chunk_size,
        executor=args.executor,
        progress=progress_flag(args),
        out=args.out,
        resume=args.resume,
        max_seconds=args.max_seconds,
        backend=args.backend,
    )
    sys.stdout.write(result.to_json() + "\n" if args.format == "json" else result.to_csv())
    return 0


def _cmd_bounds(args) -> int:
    params = dict(parse_param(p) for p in args.param)
    x0 = None
    if args.x0 is not None:
        x0 = parse_floats(args.x0, "--x0")
        if len(x0) != 2:
            raise ValueError(f"--x0 must give 2 values (theta, q), got {len(x0)}")
    opts = {"dt": args.dt, "tol": args.tol, "max_seconds": args.max_seconds}
    rep = bounds_report(args.design, x0=x0, params=params, t_final=args.t_final, **opts)
    print(json.dumps(rep, indent=2) if args.format == "json" else format_bounds_report(rep))
    return 0


def _cmd_audit(args) -> int:

    plots_dir(args.plots)
    ranges = audit_ranges(args)
    V.integer("--chunk-size", args.chunk_size, minimum=1)
    res = audit(
        args.design,
        args.runs,
        args.seed,
        ranges=ranges or None,
        t_final=args.t_final,
        dt=args.dt,
        tol=args.tol,
        chunk_size=args.chunk_size,
        progress=progress_flag(args),
        out=args.out,
        resume=args.resume,
        max_seconds=args.max_seconds,
        backend=args.backend,
    )
    texts = [json.dumps(res.as_dict()) if args.format == "json" else res.format_text()]
    if args.plots:
        wrote = _write_figures("plot_audit", res, args.plots)
        if args.format != "json":
            texts.append(wrote)
    print("\n\n".join(texts))
    return 0


def _cmd_tune(args) -> int:

    plots_dir(args.plots)
    vary = {}
    for text in args.vary:
        name, rng = parse_range(text, "--vary")
        if name in vary:
            raise ValueError(f"--vary {name}: given twice")
        vary[name] = rng
    ranges = dict(parse_range(r) for r in args.range) if args.range else None
    if args.mismatch is not None:
        if ranges is None:
            ranges = dict(CONTROLLER_RANGES)
        try:
            ranges.update(mismatch_ranges(args.mismatch))
        except ValueError as exc:
            raise ValueError(f"--mismatch: {exc}") from None
    params = dict(parse_param(p) for p in args.param)
    res = tune(
        args.design,
        vary,
        objective=args.objective,
        constraints=args.constraint,
        scenarios=args.scenarios,
        ranges=ranges,
        seed=args.seed,
        quantile=args.quantile,
        generations=args.generations,
        popsize=args.popsize,
        params=params or None,
        t_final=args.t_final,
        dt=args.dt,
        tol=args.tol,
        validation=args.validation,
        executor=args.executor,
        progress=progress_flag(args),
        out=args.out,
        resume=args.resume,
        max_seconds=args.max_seconds,
        backend=args.backend,
    )
    texts = [res.to_json() if args.format == "json" else res.format_text()]
    if args.plots:
        wrote = _write_figures("plot_tuning", res, args.plots)
        if args.format != "json":
            texts.append(wrote)
    print("\n\n".join(texts))
    return 0


def _cmd_designs(args) -> int:

    width = max(40, min(shutil.get_terminal_size((100, 24)).columns, 120) - 1)
    print(json.dumps(list(CATALOG)) if args.format == "json" else format_catalog(width=width))
    return 0


def _add_reproduce(sub) -> None:
    """Add ``rovctl reproduce`` to the subcommands."""
    r = sub.add_parser(
        "reproduce",
        help="reproduce the thesis's results",
        description="Reproduce the thesis's results, or run one of the toolkit's studies.",
        epilog=REPRODUCE_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    r.add_argument(
        "what",
        nargs="?",
        default="all",
        choices=("all", *REPRODUCTIONS, *STUDIES),
        help="what to run (default all: table-5.1, observer and output-feedback)",
    )
    r.add_argument("--format", choices=("text", "json"), default="text")
    r.add_argument("--plots", metavar="DIR", help="write the figures as PNG into DIR")
    r.add_argument("--quiet", action="store_true", help="no progress bar on stderr")
    r.set_defaults(func=_cmd_reproduce)


def _add_simulate(sub) -> None:
    """Add ``rovctl simulate`` to the subcommands."""
    s = sub.add_parser("simulate", help="simulate one design on the thesis case")
    s.add_argument("design", type=design_key, choices=DESIGN_NAMES)
    s.add_argument("--format", choices=("csv", "json"), default="csv")
    s.add_argument("--t-final", type=float, default=20.0, help="horizon, s (default 20)")
    s.add_argument("--dt", type=float, default=1e-3, help="step, s (default 1e-3)")
    s.add_argument("--solver", default="ode4", help="ode1 ... ode5 (default ode4)")
    s.add_argument("--x0", help="initial theta,q (default 5,-2)")
    s.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="parameter override, repeatable (e.g. a1=0.7 or k=2)",
    )
    s.set_defaults(func=_cmd_simulate)


def _add_sweep(sub) -> None:
    """Add ``rovctl sweep`` to the subcommands."""
    w = sub.add_parser("sweep", help="batch sweep of one design over initial states/parameters")
    w.add_argument("design", type=design_key, choices=DESIGN_NAMES)
    w.add_argument(
        "--vary",
        action="append",
        required=True,
        metavar="NAME=LOW:HIGH|NAME=v1,v2,...",
        help="uniform draw on [LOW, HIGH] or grid of values; repeatable (grids multiply); "
        "NAME is a state (plant_theta) or parameter (b, controller.k)",
    )
    w.add_argument("--runs", type=int, help="random samples (needed with LOW:HIGH entries)")
    w.add_argument(
        "--seed", type=int, default=0, help="random seed of the LOW:HIGH draws (default 0)"
    )
    w.add_argument(
        "--executor",
        choices=("process", "serial", "dask-local"),
        help="where chunks run (default: a process pool; in this process when compiled)",
    )
    w.add_argument("--chunk-size", type=int, default=250, help="runs per task (default 250)")
    w.add_argument("--t-final", type=float, default=20.0, help="horizon, s (default 20)")
    w.add_argument("--dt", type=float, default=1e-3, help="step, s (default 1e-3)")
    w.add_argument("--solver", default="ode4", help="ode1 ... ode5 (default ode4)")
    w.add_argument("--format", choices=("json", "csv"), default="json")
    w.add_argument("--quiet", action="store_true", help="no progress bar on stderr")
    add_journal(w, "chunk")
    w.set_defaults(func=_cmd_sweep)


def _add_bounds(sub) -> None:
    """Add ``rovctl bounds`` to the subcommands."""
    b = sub.add_parser("bounds", help="every settling-time bound of one run beside its measure")
    b.add_argument("design", type=design_key, choices=DESIGN_NAMES)
    b.add_argument("--x0", help="initial theta,q (default 5,-2)")
    b.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="parameter override, repeatable (e.g. a1=0.7 or k=2)",
    )
    b.add_argument("--tol", type=float, default=1e-3, help="band for e1, e2, s (default 1e-3)")
    b.add_argument("--t-final", type=float, default=20.0, help="horizon, s (default 20)")
    b.add_argument("--dt", type=float, default=1e-3, help="step, s (default 1e-3)")
    b.add_argument("--format", choices=("text", "json"), default="text")
    b.set_defaults(func=_cmd_bounds)


def _add_designs(sub) -> None:
    """Add ``rovctl designs`` to the subcommands."""
    g = sub.add_parser(
        "designs", help="every controller design: surface, reaching law, theorem, claims"
    )
    g.add_argument("--format", choices=("text", "json"), default="text")
    g.set_defaults(func=_cmd_designs)


def _add_audit(sub) -> None:
    """Add ``rovctl audit`` to the subcommands."""
    a = sub.add_parser("audit", help="bounds vs measured settling over N random runs")
    a.add_argument("design", type=design_key, choices=AUDIT_DESIGNS)
    add_audit_draws(
        a,
        "a state label such as plant_theta, observer_q_hat, or a parameter such as a1, c1, "
        "controller.k",
        "controller.k=2",
    )
    a.add_argument("--tol", type=float, help="settling band for every signal (default per design)")
    a.add_argument("--t-final", type=float, help="horizon, s (default per design)")
    a.add_argument("--dt", type=float, help="step, s (default per design)")
    a.add_argument("--format", choices=("text", "json"), default="text")
    a.add_argument("--plots", metavar="DIR", help="write the scatter and envelope PNGs into DIR")
    a.add_argument("--quiet", action="store_true", help="no progress bar on stderr")
    a.add_argument("--chunk-size", type=int, default=1000, help="runs per batch (default 1000)")
    add_journal(a, "chunk")
    a.set_defaults(func=_cmd_audit)


def _add_tune(sub) -> None:
    """Add ``rovctl tune`` to the subcommands."""
    t = sub.add_parser("tune", help="robust tuning: gains minimising a criterion over scenarios")
    t.add_argument("design", type=design_key, choices=DESIGN_NAMES)
    t.add_argument(
        "--vary",
        action="append",
        required=True,
        metavar="NAME=LOW:HIGH",
        help="a gain to tune and its search range, repeatable (e.g. controller.k=0.5:5)",
    )
    t.add_argument(
        "--objective", default="itae", help="criterion to minimise (default itae: of e1)"
    )
    t.add_argument(
        "--constraint",
        action="append",
        default=[],
        metavar="METRIC<=VALUE",
        help="constraint, repeatable (e.g. 'isv<=400', 'settle<=6', 'T_s<=2')",
    )
    t.add_argument("--scenarios", type=int, default=50, help="tuning scenarios (default 50)")
    t.add_argument("--validation", type=int, help="validation scenarios (default --scenarios)")
    t.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    t.add_argument("--quantile", type=float, help="quantile over scenarios (default: worst)")
    t.add_argument("--generations", type=int, default=30, help="generations (default 30)")
    t.add_argument("--popsize", type=int, default=15, help="population size (default 15)")
    t.add_argument(
        "--range",
        action="append",
        metavar="NAME=LOW:HIGH",
        help="scenario draw, repeatable (replaces the default initial-state draws)",
    )
    t.add_argument(
        "--mismatch",
        type=float,
        help="relative model mismatch of plant.a1, plant.a2, plant.b drawn per scenario (0.2)",
    )
    t.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="fixed parameter override, repeatable",
    )
    t.add_argument("--tol", type=float, default=1e-3, help="settling band (default 1e-3)")
    t.add_argument("--t-final", type=float, help="horizon, s (default 20)")
    t.add_argument("--dt", type=float, help="step, s (default 1e-3)")
    t.add_argument(
        "--executor",
        choices=("process", "serial", "dask-local"),
        default="process",
        help="where each generation's scenarios run (default process: a pool of one worker "
        "per core, as for sweep; the result does not depend on it)",
    )
    t.add_argument("--format", choices=("text", "json"), default="text")
    t.add_argument("--plots", metavar="DIR", help="write the convergence plot PNG into DIR")
    t.add_argument("--quiet", action="store_true", help="no progress bar on stderr")
    add_journal(t, "generation")
    t.set_defaults(func=_cmd_tune)


BACKEND_HELP = (
    "engine: numpy, jax (compiled; needs the extra: {extra}) or auto (compiled where the "
    "loop compiles); default {default}"
)


_OWN_BACKEND = {
    "simulate": "numpy: python-control's path",
    "vehicle-audit": "numpy (the audit's own: the 6-DOF program's compilation does not pay)",
}


def _add_backend(sub, commands: Sequence[str]) -> None:
    """Add ``--backend {numpy,jax,auto}`` to `commands` (simulate: python-control's path)."""
    for name in commands:
        default = _OWN_BACKEND.get(name, f"the configured one ({BACKEND_ENV}, else auto)")
        sub.choices[name].add_argument(
            "--backend",
            choices=BACKENDS,
            default="numpy" if name == "simulate" else None,
            help=BACKEND_HELP.format(extra=JAX_EXTRA, default=default),
        )


def run() -> None:
    """Run the ``rovctl`` command in a process of its own, then exit with its code.

    The console script (and ``python -m rovctl.cli``): the one caller whose environment is
    rovctl's own, so it keeps the compiled programs in JAX's persistent cache
    (:func:`rovctl.core.backend.compile_cache_environment`) before anything imports JAX.
    :func:`main`, which a user's program may call, leaves the environment as it is.
    """
    if "jax" not in sys.modules and jax_available():
        os.environ.update(compile_cache_environment(os.environ))
    sys.exit(main())


def _check_backend(args) -> None:
    """Refuse ``--backend jax`` (or ROVCTL_BACKEND=jax) without JAX: one line, exit 2."""
    if not hasattr(args, "backend"):
        return
    backend = resolve_backend(args.backend)
    if backend == "jax" and not jax_available():
        given = "--backend jax" if args.backend == "jax" else f"{BACKEND_ENV}=jax"
        raise UsageError(f"{given} needs JAX, an optional extra of rovctl: {JAX_EXTRA}")


def _add_max_seconds(sub, commands: Sequence[str]) -> None:
    """Add ``--max-seconds S``, the limit of a job's estimated wall time, to `commands`."""
    text = (
        f"refuse a job estimated to take over S s (default {MAX_ESTIMATED_SECONDS:g}; inf: none)"
    )
    for name in commands:
        sub.choices[name].add_argument("--max-seconds", type=float, metavar="S", help=text)


def build_parser() -> argparse.ArgumentParser:
    """Return the ``rovctl`` argument parser."""
    p = Parser(prog="rovctl", description="Finite-time sliding-mode control toolkit.")
    p.add_argument(
        "--debug",
        action="store_true",
        help="on an error, print the traceback too (also with ROVCTL_DEBUG=1)",
    )
    sub = p.add_subparsers(dest="command", required=True, parser_class=Parser)
    _add_reproduce(sub)
    _add_simulate(sub)
    _add_sweep(sub)
    _add_bounds(sub)
    _add_designs(sub)
    _add_audit(sub)
    add_vehicle_audit(sub)
    _add_tune(sub)
    _add_max_seconds(sub, ("simulate", "sweep", "bounds", "audit", "vehicle-audit", "tune"))
    _add_backend(sub, ("reproduce", "simulate", "sweep", "audit", "vehicle-audit", "tune"))
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``rovctl`` command line; return the exit code.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; default ``sys.argv[1:]``. The process
        environment is left as it is (the ``rovctl`` command itself, :func:`run`, sets
        JAX's persistent compilation cache).

    Returns
    -------
    int
        0 on success; 2 on bad input or a failed simulation (a :class:`ValueError`,
        :class:`TypeError`, :class:`~rovctl.SimulationError` or
        :class:`~rovctl.core.FeedthroughError` raised by rovctl's own checks: one line on
        stderr); 1 on an internal error (anything else, a bug or a failure of the machine:
        one line and a hint to report it; the traceback with ``--debug`` or
        ``ROVCTL_DEBUG=1``); 130 when interrupted.
    """
    parser = build_parser()
    argv = sys.argv[1:] if argv is None else argv
    try:
        args = parser.parse_args(join_negative_values(argv))
        _check_backend(args)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            code = args.func(args)
        seen = set()
        for w in caught:
            msg = str(w.message).splitlines()[0]
            if msg not in seen:
                seen.add(msg)
                print(f"rovctl: warning: {msg}", file=sys.stderr)
        return code
    except UsageError as exc:
        print(f"rovctl: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("rovctl: interrupted", file=sys.stderr)
        return 130
    except MemoryError:
        print("rovctl: error: out of memory; shorten --t-final or raise --dt", file=sys.stderr)
        return 2
    except Exception as exc:
        debug = "--debug" in argv or os.environ.get("ROVCTL_DEBUG", "") not in ("", "0")
        text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        if debug:
            traceback.print_exc(file=sys.stderr)
        if is_user_error(exc):
            text = exc.spelled("--out", "--resume") if isinstance(exc, JournalError) else text
            print(f"rovctl: error: {text}", file=sys.stderr)
            return 2
        print(f"rovctl: internal error: {type(exc).__name__}: {text}", file=sys.stderr)
        if not debug:
            print(
                "rovctl: this is a bug in rovctl or a failure of the machine, not of the "
                "input; run again with --debug (or ROVCTL_DEBUG=1) for the traceback and "
                "report it with the command line",
                file=sys.stderr,
            )
        return 1


USER_ERRORS = (ValueError, TypeError, SimulationError, FeedthroughError)
"""Exceptions that are the input's fault when rovctl's own code raises them."""


def is_user_error(exc: BaseException) -> bool:
    """Tell whether an exception is a user's error: rovctl's checks raised it.

    A :class:`ValueError`, :class:`TypeError`, :class:`~rovctl.SimulationError` or
    :class:`~rovctl.core.FeedthroughError` raised in rovctl's own code (the innermost frame
    of its traceback lies in the ``rovctl`` package) reports bad input; the same types
    raised inside NumPy, SciPy or python-control, and every other exception, are internal.

    Parameters
    ----------
    exc : BaseException
        A raised exception (with its traceback).

    Returns
    -------
    bool
        True for a user's error (exit code 2), False for an internal one (exit code 1).

    Examples
    --------
    >>> from rovctl.core.validation import positive
    >>> try:
    ...     positive("dt", -1.0)
    ... except ValueError as e:
    ...     is_user_error(e)
    True
    >>> try:
    ...     {}["key"]
    ... except KeyError as e:
    ...     is_user_error(e)
    False
    """
    if not isinstance(exc, USER_ERRORS):
        return False
    if isinstance(exc, (SimulationError, FeedthroughError)):
        return True
    tb = exc.__traceback__
    if tb is None:
        return True
    while tb.tb_next is not None:
        tb = tb.tb_next
    package = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    return os.path.abspath(tb.tb_frame.f_code.co_filename).startswith(package + os.sep)

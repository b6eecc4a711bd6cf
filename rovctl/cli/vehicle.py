"""``rovctl vehicle-audit``: the designs' per-DOF bounds on the 6-DOF BlueROV2 over N runs.

A thin layer over :func:`rovctl.studies.vehicle_audit`: it reads the options with the
shared helpers (:mod:`rovctl.cli.options`: ``--range``, ``--param``, the journal), builds
the :class:`~rovctl.blocks.ThrusterAllocation` that ``--thrusters`` and ``--failed`` ask
for, and prints the result's text or JSON. Every default (horizon, step, band, draws,
gains, engine) is the library's.
"""

from __future__ import annotations

import inspect
import re

from ..blocks.vehicles import VEHICLE_DESIGNS, ThrusterAllocation
from ..core import validation as V
from ..studies.vehicle_audit import vehicle_audit
from .options import (
    add_audit_draws,
    add_journal,
    audit_ranges,
    given_backend,
    parse_param,
    progress_flag,
)

_DEFAULTS = {
    k: p.default
    for k, p in inspect.signature(vehicle_audit).parameters.items()
    if p.default is not p.empty
}
_THRUSTER = re.compile(r"^[Tt]?(\d+)$")


def _parse_gain(text: str) -> tuple[str, float | list[float]]:
    """``NAME=VALUE`` (every DOF) or ``NAME=v1,...,v6`` (x, y, z, phi, theta, psi)."""
    name, _, value = text.partition("=")
    if "," not in value:
        return parse_param(text, "--gain")
    return name.strip(), [parse_param(f"{name}={v}", "--gain")[1] for v in value.split(",")]


def _allocation(failed: str | None, thrusters: bool) -> ThrusterAllocation | None:
    """Return the allocation of ``--thrusters`` / ``--failed T1,...`` (None: no thrusters)."""
    if failed is None:
        return ThrusterAllocation() if thrusters else None
    n = ThrusterAllocation().matrix.shape[1]
    mask = [False] * n
    for name in (t.strip() for t in failed.split(",")):
        m = _THRUSTER.match(name)
        if m is None or not 1 <= int(m.group(1)) <= n:
            raise ValueError(
                f"--failed: thrusters are named T1 ... T{n} (comma-separated), got {name!r}"
            )
        mask[int(m.group(1)) - 1] = True
    return ThrusterAllocation(failed=mask)


def _cmd_vehicle_audit(args) -> int:
    gains = dict(_parse_gain(g) for g in args.gain) or None
    if args.margin_gains:
        if gains:
            raise ValueError("--margin-gains and --gain exclude each other (give one)")
        gains = "margin"
    V.integer("--chunk-size", args.chunk_size, minimum=1)
    given = {"t_final": args.t_final, "dt": args.dt, "tol": args.tol, "s_tol": args.s_tol}
    res = vehicle_audit(
        args.design,
        args.runs,
        args.seed,
        ranges=audit_ranges(args) or None,
        gains=gains,
        allocation=_allocation(args.failed, args.thrusters),
        chunk_size=args.chunk_size,
        progress=progress_flag(args),
        out=args.out,
        resume=args.resume,
        max_seconds=args.max_seconds,
        **{k: v for k, v in given.items() if v is not None},
        **given_backend(args),
    )
    print(res.to_json() if args.format == "json" else res.format_text())
    return 0


def add_vehicle_audit(sub) -> None:
    """Add ``rovctl vehicle-audit`` to the subcommands."""
    a = sub.add_parser(
        "vehicle-audit",
        help="per-DOF bounds vs measured settling on the 6-DOF BlueROV2 over N runs",
    )
    a.add_argument("design", type=str.lower, choices=VEHICLE_DESIGNS)
    add_audit_draws(
        a,
        "a pose such as vehicle_x, the current vehicle.Vc_N, a model value such as "
        "controller.m_hat",
        "vehicle.Vc_N=0.1",
    )
    a.add_argument(
        "--gain",
        action="append",
        default=[],
        metavar="NAME=VALUE|NAME=v1,...,v6",
        help="the design's per-DOF gain, one value or six (x, y, z, phi, theta, psi), "
        "repeatable (e.g. k=2 or eta=0.5)",
    )
    a.add_argument(
        "--margin-gains",
        action="store_true",
        help="the gains whose disturbance margins cover the audit's draws "
        "(rovctl.studies.vehicle_gains; ntsmc1, ntsmc2, ftsmc)",
    )
    a.add_argument(
        "--thrusters",
        action="store_true",
        help="the eight T200s in the loop: allocation within their limits, thruster lag "
        "(default: the wrench acts directly)",
    )
    a.add_argument(
        "--failed",
        metavar="T1,...",
        help="failed thrusters, comma-separated (T1 ... T8; implies --thrusters)",
    )
    a.add_argument("--t-final", type=float, help=f"horizon, s (default {_DEFAULTS['t_final']:g})")
    a.add_argument("--dt", type=float, help=f"step, s (default {_DEFAULTS['dt']:g})")
    a.add_argument(
        "--tol", type=float, help=f"band of e1 and s, m or rad (default {_DEFAULTS['tol']:g})"
    )
    a.add_argument(
        "--s-tol",
        type=float,
        help="band of s for reaching alone, > 0 (default --tol; the sampled sign keeps s "
        "in a layer of about eta dt/2)",
    )
    a.add_argument("--format", choices=("text", "json"), default="text")
    a.add_argument("--quiet", action="store_true", help="no progress bar on stderr")
    a.add_argument(
        "--chunk-size",
        type=int,
        default=_DEFAULTS["chunk_size"],
        help=f"runs per batch (default {_DEFAULTS['chunk_size']})",
    )
    add_journal(a, "chunk")
    a.set_defaults(func=_cmd_vehicle_audit)

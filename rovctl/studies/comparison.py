"""Every design side by side on the thesis case: continuous, sampled, with model mismatch.

:func:`compare_designs` runs the thesis's four designs, the finite-time designs
(NTSMC1-FT, TOISM, FTSMC) and the baselines of :mod:`rovctl.blocks.controllers.baselines` on the
thesis case
(eqs. 5.1-5.2) under three conditions:

- ``continuous``: the loop of :func:`rovctl.blocks.case_loop`, 1 ms RK4;
- ``sampled``: :func:`rovctl.sampled_loop` at ``Ts`` (10 ms by default; the controller
  advanced by forward Euler once per sample). Designs that read the pitch acceleration
  (NTSMC2, ANTSMC2) are left out: a sampled controller cannot read it;
- ``mismatch``: the controller's model ``a1_hat``, ``a2_hat``, ``b_hat`` all 20 % above,
  then all 20 % below the plant's; the worse of the two runs (by IAE of e1) is reported,
  with its sign (with ``mismatch=0`` the two are the same model, run once, sign +1).

Each run gives Table 5.1's criteria (IAE and ITAE of e1 and e2, ISV), the total variation
of u per second (the chattering index) and the settling time of e1 into 1e-2 rad.
``rovctl reproduce baselines`` prints the table.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from ..analysis.metrics import chattering_index, performance, settling_time
from ..blocks.cases import THESIS_X0, case_loop
from ..blocks.controllers import baselines as B
from ..blocks.controllers.catalog import controller_factories
from ..blocks.plants import rov_pitch_plant
from ..blocks.signals import state_disturbance
from ..core import validation as V
from ..core.progress import progress_bar
from ..engine.sampled import sampled_loop
from ..engine.simulation import simulate

__all__ = ["COMPARED_DESIGNS", "compare_designs", "design_factories", "format_comparison"]

SETTLE_BAND = 1e-2
"""Band of e1 for the settling time, rad."""


def design_factories() -> dict[str, Callable]:
    """Return the factory of every compared design, by name: the controllers, the baselines.

    Returns
    -------
    dict of str to callable
        :func:`rovctl.blocks.controller_factories`, then ``pid``, ``lqr``,
        ``boundary_layer`` and ``super_twisting`` (:mod:`rovctl.blocks.controllers.baselines`);
        each
        ``factory(**kwargs) -> block``.
    """
    out = controller_factories()
    out["pid"] = B.pid_controller
    out["lqr"] = B.lqr_controller
    out["boundary_layer"] = B.boundary_layer_smc
    out["super_twisting"] = B.super_twisting_controller
    return out


COMPARED_DESIGNS = (
    "ntsmc1",
    "ntsmc2",
    "antsmc1",
    "antsmc2",
    "ntsmc1_ft",
    "toism",
    "ftsmc",
    "pid",
    "lqr",
    "boundary_layer",
    "super_twisting",
)
"""The designs :func:`compare_designs` runs, in its order."""

_MODEL = {"a1_hat": 0.6, "a2_hat": 3.0, "b_hat": 2.0}


def _metrics(resp, Ts: float) -> dict:
    labels = list(resp.output_labels)
    out = performance(resp)
    u = np.asarray(resp.outputs[labels.index("u")])
    e1 = np.asarray(resp.outputs[labels.index("e1")])
    cutoff = min(10.0, 0.4 / Ts)
    out["TV_per_s"] = float(chattering_index(resp.time, u, cutoff_hz=cutoff).total_variation_rate)
    out["settle_e1"] = float(settling_time(resp.time, e1, SETTLE_BAND))
    return out


def compare_designs(
    designs: Sequence[str] = COMPARED_DESIGNS,
    *,
    t_final: float = 20.0,
    Ts: float = 1e-2,
    mismatch: float = 0.2,
    progress: bool | None = None,
    backend: str | None = None,
) -> dict:
    """Run every design under the three conditions (see the module).

    Parameters
    ----------
    designs : sequence of str, default :data:`COMPARED_DESIGNS`
        Which designs.
    t_final : float, default 20
        Horizon, s; > 0.
    Ts : float, default 0.01
        Sample time of the ``sampled`` condition, s; a whole multiple of 1 ms.
    mismatch : float, default 0.2
        Relative model error of the ``mismatch`` condition, in [0, 1).
    progress : bool, optional
        Progress bar on stderr (default: when stderr is a terminal).
    backend : {'numpy', 'jax', 'auto'}, optional
        The engine of the runs (:func:`rovctl.simulate`'s, :func:`rovctl.simulate_batch`'s
        `backend`); default None: the configured default
        (``rovctl.config.defaults['backend']``, ``'auto'`` unless set): compiled where the
        loop compiles, else the python-control path or the NumPy batch engine.

    Returns
    -------
    dict
        ``{design: {"continuous": metrics, "sampled": metrics or None, "mismatch":
        metrics | {"sign": +1 or -1}}}``; metrics are Table 5.1's criteria,
        ``TV_per_s`` and ``settle_e1`` (s, ``inf`` when not settled).

    Raises
    ------
    ValueError
        For an unknown design, a bad horizon, ``Ts`` or ``mismatch``.
    """
    table = design_factories()
    for d in designs:
        V.one_of("design", d, tuple(table))
    t_final = V.positive("t_final", t_final)
    Ts = V.positive("Ts", Ts)
    mismatch = V.number("mismatch", mismatch)
    if not 0.0 <= mismatch < 1.0:
        raise ValueError(f"mismatch must lie in [0, 1), got {mismatch!r}")
    bar = progress_bar(progress, len(designs), "comparison", "design")
    out = {}
    try:
        for d in designs:
            make = table[d]
            ctrl = make()
            row = {
                "continuous": _metrics(simulate(case_loop(ctrl), t_final, backend=backend), 1e-3)
            }
            if "qdot" in ctrl.input_labels:
                row["sampled"] = None
            else:
                loop = sampled_loop(
                    ctrl,
                    rov_pitch_plant(0.6, 3.0, 2.0, x0=THESIS_X0),
                    Ts,
                    disturbance=state_disturbance(0.1, 0.1),
                )
                row["sampled"] = _metrics(simulate(loop, t_final, backend=backend), Ts)
            worst = None
            # with no model error both signs give the plant's own model: one run
            for sign in (1.0, -1.0) if mismatch else (1.0,):
                model = {k: v * (1.0 + sign * mismatch) for k, v in _MODEL.items()}
                m = _metrics(simulate(case_loop(make(**model)), t_final, backend=backend), 1e-3)
                bad = not math.isfinite(m["IAE_e1"])
                if worst is None or bad or m["IAE_e1"] > worst["IAE_e1"]:
                    worst = m | {"sign": sign}
            row["mismatch"] = worst
            out[d] = row
            if bar is not None:
                bar.update()
    finally:
        if bar is not None:
            bar.close()
    return out


def format_comparison(result: dict) -> str:
    """Return :func:`compare_designs`'s result as a text table.

    Parameters
    ----------
    result : dict
        As returned by :func:`compare_designs`.

    Returns
    -------
    str
        One line per design: IAE of e1, ISV, total variation of u per second and the
        settling time of e1 for each condition.
    """
    head = f"{'design':<16}"
    for cond in ("continuous", "sampled", "mismatch"):
        head += f" | {cond:^34}"
    sub = f"{'':<16}" + f" | {'IAE e1':>8}{'ISV':>9}{'TV/s':>8}{'settle':>8}" * 3
    lines = [head, sub]
    for d, row in result.items():
        line = f"{d:<16}"
        for cond in ("continuous", "sampled", "mismatch"):
            m = row[cond]
            if m is None:
                line += f" | {'(reads the acceleration)':>33}"
                continue
            settle = m["settle_e1"]
            s = f"{settle:8.2f}" if math.isfinite(settle) else f"{'never':>8}"
            line += f" | {m['IAE_e1']:8.4g}{m['ISV']:9.4g}{m['TV_per_s']:8.4g}{s}"
        lines.append(line)
    lines.append(
        f"settle: e1 into {SETTLE_BAND:g} rad; sampled: Ts as given, controller once per "
        "sample; mismatch: the controller's model +-20 %, the worse run"
    )
    return "\n".join(lines)

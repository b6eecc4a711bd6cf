r"""The thesis's simulation cases and their reproduction (section 5.2, Table 5.1).

What the thesis leaves open is decided here once (see the docs' interpretations page):
horizon 20 s, step 1e-3 s, Simulink's ode4 (classic RK4), integrator states from 0,
derivative designs reading the plant's acceleration, and the adaptive designs'
:math:`\hat h(0)` and :math:`|p(\dot x)|` as documented in :mod:`rovctl.blocks.controllers.ntsmc`.
"""

from __future__ import annotations

import csv
from importlib import resources

from ..analysis.metrics import chattering_index, performance
from ..blocks.cases import DESIGNS, THESIS_DT, THESIS_T_FINAL, thesis_loop
from ..blocks.controllers.ntsmc import CONTROLLERS
from ..core import validation as V
from ..core.progress import progress_bar
from ..core.records import AliasDict
from ..engine.parallel import in_order, workers_for
from ..engine.simulation import simulate

__all__ = [
    "TABLE_RTOL",
    "reproduce_table_5_1",
    "table_5_1",
]

TABLE_RTOL = {"NTSMC1": 1e-4, "NTSMC2": 1e-2, "ANTSMC1": 1e-2, "ANTSMC2": 1e-2}
"""Required relative agreement with Table 5.1 per design (formerly ``TOLERANCE``)."""

CRITERIA = ("IAE_e1", "IAE_e2", "ITAE_e1", "ITAE_e2", "ISV")


def table_5_1() -> dict[str, dict[str, float]]:
    """Return the thesis's Table 5.1 as ``{design: {criterion: value}}``.

    Returns
    -------
    dict
        Values as printed in the thesis (four decimals), criteria ``IAE_e1``,
        ``IAE_e2``, ``ITAE_e1``, ``ITAE_e2``, ``ISV``.

    Examples
    --------
    >>> from rovctl.studies.thesis import table_5_1
    >>> table_5_1()["NTSMC1"]["ISV"]
    386.5615
    """
    text = resources.files("rovctl").joinpath("data/table_5_1.csv").read_text()
    rows = list(csv.DictReader(text.splitlines()))
    return {d: {r["criterion"]: float(r[d]) for r in rows} for d in DESIGNS}


def reproduce_table_5_1(
    designs=DESIGNS,
    *,
    solver: str = "ode4",
    dt: float = THESIS_DT,
    progress: bool | None = None,
    backend: str | None = None,
):
    """Run the thesis case for each design and compare with Table 5.1.

    Parameters
    ----------
    designs : sequence of str, default all four
        Designs to run.
    solver : str, default 'ode4'
        Fixed-step solver name.
    dt : float, default 1e-3
        Step, s.
    progress : bool, optional
        Show a progress bar on stderr (default: when stderr is a terminal).
    backend : {'numpy', 'jax', 'auto'}, optional
        The engine of the runs (:func:`rovctl.simulate`'s, :func:`rovctl.simulate_batch`'s
        `backend`); default None: the configured default
        (``rovctl.config.defaults['backend']``, ``'auto'`` unless set): compiled where the
        loop compiles, else the python-control path or the NumPy batch engine.

    Returns
    -------
    dict
        ``{design: {'measured': {...}, 'thesis': {...}, 'rel_diff': {...},
        'max_rel_diff': float, 'rtol': float, 'within_rtol': bool,
        'chattering': {...}, 'response': TimeResponseData}}``. Relative differences
        are ``(measured - thesis) / |thesis|``.
    """
    table = table_5_1()
    out = {}
    for name in designs:
        if str(name).lower() not in CONTROLLERS:
            raise ValueError(f"design must be one of {list(DESIGNS)}, got {name!r}")
    bar = progress_bar(progress, len(designs), "Table 5.1", "run")

    loops = [thesis_loop(name.upper()) for name in designs]  # built here: warnings filters

    def run(loop):
        return simulate(loop, THESIS_T_FINAL, dt=dt, solver=solver, backend=backend)

    for name, resp in zip(designs, in_order(run, loops, workers_for(backend)), strict=True):
        key = name.upper()
        if bar is not None:
            bar.update()
        perf = performance(resp)
        measured = {c: perf[c] for c in CRITERIA}
        thesis = table[key]
        rel = {c: (measured[c] - thesis[c]) / abs(thesis[c]) for c in CRITERIA}
        worst = max(abs(v) for v in rel.values())
        u = resp.outputs[list(resp.output_labels).index("u")]
        entry = {
            "measured": measured,
            "thesis": thesis,
            "rel_diff": rel,
            "max_rel_diff": worst,
            "rtol": TABLE_RTOL[key],
            "within_rtol": worst <= TABLE_RTOL[key],
            "chattering": chattering_index(resp.time, u).as_dict(),
            "response": resp,
        }
        out[key] = AliasDict(entry, {"tolerance": "rtol", "within_tolerance": "within_rtol"})
    if bar is not None:
        bar.close()
    return out


# Deprecated module attributes (documented under their former names).
__getattr__ = V.deprecated_attributes(
    __name__, {"TOLERANCE": ("TABLE_RTOL (a relative agreement)", TABLE_RTOL)}
)

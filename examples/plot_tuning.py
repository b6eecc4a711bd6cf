"""
Robust retuning of the thesis designs under model mismatch
==========================================================

The thesis picks its gains by hand (eq. 5.1: NTSMC1 k = 1, eta1 = 0.3, alpha1 = alpha3
= 0.6, ...) for the nominal plant. Here :func:`rovctl.tune` searches each design's gains
for the smallest worst-case ITAE of e1 when the plant's a1, a2 and b are off by up to
+-20 % (the controller keeps the nominal model), under the issue's constraints: ISV no
larger than the thesis gains' own worst-case ISV on the same scenarios, **and** e1
settled into +-0.01 rad no later than the thesis gains settle on the nominal plant. For
NTSMC1 also the ISV cap alone (the thesis gains meet it, so that problem is feasible).

What it finds, in this small run (10 s horizon, 10 ms step, 8 scenarios, 3 generations
of 6 members): the issue's problem is infeasible for every design (gains that settle in
time need more control energy than the thesis's, which do not settle at all in the worst
case), and is reported as such with the least-violating gains; with the ISV cap alone
the search, which starts from the thesis gains (``include_current=True``), keeps them.
The validation set shows what it is for: the thesis gains meet the ISV cap on the 8
tuning draws by construction and exceed it on the 16 validation draws.

Each generation of the differential evolution is one batch of ``popsize x scenarios``
runs; the tuned gains and the thesis's are then compared on a fresh validation set.
The docs page :doc:`/tuning` has the runs at the thesis's 20 s horizon, 2 ms step, 40
scenarios, 20 generations of 12, for all four designs and both problems
(``ROVCTL_TUNE_FULL=1 python examples/plot_tuning.py`` runs this script at that size);
there the ISV cap alone gives NTSMC2 a 5.7 times smaller worst-case ITAE.
"""

import os
import warnings

import matplotlib.pyplot as plt

import rovctl
from rovctl.blocks import thesis_loop
from rovctl.studies.plotting import plot_tuning
from rovctl.studies.tuning import evaluate_gains, mismatch_ranges

warnings.simplefilter("ignore", rovctl.TheoremConditionWarning)

FULL = os.environ.get("ROVCTL_TUNE_FULL") == "1"
TOL = 1e-2  # settling band of e1, rad
SEED = 2026

# Gains searched per design, and the thesis's values (eq. 5.1) inside each range.
SEARCH = {
    "ntsmc1": {
        "controller.k": (0.2, 10.0),
        "controller.eta1": (0.05, 3.0),
        "controller.alpha1": (0.1, 3.0),
        "controller.alpha3": (0.1, 3.0),
    },
    "ntsmc2": {
        "controller.k": (0.2, 10.0),
        "controller.eta2": (0.05, 3.0),
        "controller.alpha1": (1.0, 30.0),
        "controller.alpha3": (1.0, 30.0),
    },
    "antsmc1": {
        "controller.r": (0.05, 5.0),
        "controller.alpha1": (0.1, 3.0),
        "controller.alpha3": (0.1, 3.0),
    },
    "antsmc2": {
        "controller.r": (0.05, 5.0),
        "controller.alpha1": (1.0, 30.0),
        "controller.alpha3": (1.0, 30.0),
    },
}

DESIGNS = list(SEARCH)
if FULL:
    RUN = dict(t_final=20.0, dt=2e-3, scenarios=40, validation=100, generations=20, popsize=12)
else:
    RUN = dict(t_final=10.0, dt=1e-2, scenarios=8, validation=16, generations=3, popsize=6)

RANGES = mismatch_ranges(0.2)  # plant.a1, plant.a2, plant.b: nominal x (0.8 ... 1.2)
common = dict(t_final=RUN["t_final"], dt=RUN["dt"], tol=TOL)

results = {}
for design in DESIGNS:
    vary = SEARCH[design]
    ctrl = next(s for s in thesis_loop(design).syslist if s.name == "controller")
    thesis = {k: ctrl.params[k.split(".", 1)[1]] for k in vary}
    # The thesis gains' settling time on the nominal plant, and their worst-case ISV on
    # the tuning scenarios: the constraint limits.
    nominal = evaluate_gains(
        design, thesis, constraints=["settle<=1e9"], ranges={}, scenarios=1, **common
    )
    on_draws = evaluate_gains(
        design,
        thesis,
        constraints=["isv<=1e9"],
        ranges=RANGES,
        scenarios=RUN["scenarios"],
        seed=SEED,
        **common,
    )
    # (raised by 1e-9 relative so that printing the limits cannot put them below the values)
    t_settle = nominal["constraints"]["settle_e1<=1e+09"] * (1 + 1e-9)
    isv_max = on_draws["constraints"]["isv<=1e+09"] * (1 + 1e-9)
    problems = {"isv+settle": [f"isv<={isv_max:.12g}", f"settle<={t_settle:.12g}"]}
    if FULL or design == "ntsmc1":  # the small run: the second problem for NTSMC1 only
        problems["isv"] = [f"isv<={isv_max:.12g}"]
    for problem, constraints in problems.items():
        res = rovctl.tune(
            design,
            vary,
            objective="itae",
            constraints=constraints,
            ranges=RANGES,
            seed=SEED,
            progress=False,
            **RUN,
            tol=TOL,
        )
        results[design, problem] = res
        print(f"[{design}, constraints {problem}] nominal thesis settling {t_settle:.4g} s")
        print(res.format_text())
        print()

# %%
# Tuned gains beside the thesis's, on the validation scenarios
# ------------------------------------------------------------
# ``res.validation`` holds the tuned gains' worst-case criteria on scenarios drawn with
# another seed; ``res.baseline`` the thesis gains' on the same tuning and validation
# draws.

# Worst case over the validation scenarios; settling of e1 into TOL (inf: not settled in
# some scenario), measured also where it is not a constraint.
check = dict(constraints=["isv<=1e9", "settle<=1e9"], ranges=RANGES, **common)
print(
    f"{'design':<9}{'constraints':<12}{'gains':<8}{'ITAE_e1':>10}{'ISV':>10}"
    f"{'settle [s]':>12}{'feasible':>10}"
)
for (design, problem), res in results.items():
    n, seed = res.validation["n_scenarios"], res.validation["seed"]
    base, tuned = evaluate_gains(
        design, [res.baseline["gains"], res.gains], scenarios=n, seed=seed, **check
    )
    for label, rep, ok in (
        ("thesis", base, res.baseline["validation"]["feasible"]),
        ("tuned", tuned, res.validation["feasible"]),
    ):
        c = rep["constraints"]
        print(
            f"{design:<9}{problem:<12}{label:<8}{rep['objective']:>10.4f}"
            f"{c['isv<=1e+09']:>10.2f}{c['settle_e1<=1e+09']:>12.3f}{ok!s:>10}"
        )

# %%
# Convergence of the search
# -------------------------

# :func:`rovctl.studies.plotting.plot_tuning` builds a plain matplotlib figure without pyplot;
# ``plt.figure(fig)`` hands it to pyplot for display. The infeasible problem: the least
# total violation falls while no member is feasible.

for fig in plot_tuning(results["ntsmc1", "isv+settle"]).values():
    plt.figure(fig)
plt.show()

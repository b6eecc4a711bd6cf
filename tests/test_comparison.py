"""The side-by-side comparison: the thesis's own numbers, the conditions, the CLI."""

import json
import math

import pytest

import rovctl
import rovctl.studies.comparison as C
from rovctl import performance
from rovctl.blocks import thesis_loop
from rovctl.cli import main


def test_continuous_ntsmc1_is_the_thesis_loop_and_no_mismatch_is_the_matched_run(quiet):
    # The continuous condition is the thesis's NTSMC1 loop (eqs. 3.3, 3.6-3.7, 5.1-5.2),
    # whose 20 s run tests/test_loops.py holds to Table 5.1 at 1e-4; here over 4 s, against
    # that loop simulated directly.
    res = C.compare_designs(("ntsmc1",), t_final=4.0, mismatch=0.0, progress=False)
    row = res["ntsmc1"]
    direct = performance(rovctl.simulate(thesis_loop("ntsmc1"), 4.0, dt=1e-3))
    for crit, value in direct.items():
        assert row["continuous"][crit] == pytest.approx(value, rel=1e-12), crit
    # with a zero model error the "mismatch" run is the matched run itself
    m = dict(row["mismatch"])
    assert m.pop("sign") == 1.0
    assert m == row["continuous"]
    # sampled at 10 ms the criteria move a little, the control's variation falls
    assert row["sampled"]["IAE_e1"] == pytest.approx(row["continuous"]["IAE_e1"], rel=0.01)
    assert row["sampled"]["TV_per_s"] < row["continuous"]["TV_per_s"]
    short = C.compare_designs(("ntsmc2",), t_final=0.5, progress=False)
    assert short["ntsmc2"]["sampled"] is None  # reads the acceleration


def test_mismatch_changes_a_model_based_design(quiet):
    res = C.compare_designs(("lqr",), t_final=3.5, progress=False)  # settles at 2.7 s
    assert res["lqr"]["mismatch"]["IAE_e1"] > res["lqr"]["continuous"]["IAE_e1"]
    assert math.isfinite(res["lqr"]["continuous"]["settle_e1"])


@pytest.mark.parametrize(
    "kwargs,needle",
    [
        (dict(designs=("pidd",)), "design"),
        (dict(mismatch=1.0), "mismatch"),
        (dict(mismatch=-0.1), "mismatch"),
        (dict(Ts=0.0), "Ts"),
        (dict(t_final=0.0), "t_final"),
    ],
)
def test_bad_input(kwargs, needle):
    with pytest.raises(ValueError, match=needle):
        C.compare_designs(**kwargs)


def test_cli_reproduce_baselines_wiring(monkeypatch, capsys):
    # the full study takes about two minutes; the wiring is checked on a small one
    real = C.compare_designs
    monkeypatch.setattr(
        C,
        "compare_designs",
        lambda progress=None, backend=None: real(
            ("pid",), t_final=0.5, progress=False, backend=backend
        ),
    )
    assert main(["reproduce", "baselines", "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data) == {"pid"} and set(data["pid"]) == {"continuous", "sampled", "mismatch"}
    assert data["pid"]["continuous"]["settle_e1"] is None  # never settles in 0.5 s
    assert main(["reproduce", "baselines"]) == 0
    assert "pid" in capsys.readouterr().out

"""Every command takes every controller design of the one list (rovctl.blocks.DESIGN_NAMES).

Each command runs on each design with short horizons (the point is the wiring, not the
numbers, which the other tests check); exit code 0 and output of the right form.
"""

import json

import pytest

from rovctl.blocks import DESIGN_NAMES, controller_factories
from rovctl.cli import build_parser, main
from rovctl.studies.registry import AUDIT_DESIGNS, CATALOG


def test_one_list_of_designs():
    assert tuple(controller_factories()) == DESIGN_NAMES
    assert [e["name"] for e in CATALOG] == list(DESIGN_NAMES)
    assert set(DESIGN_NAMES) <= set(AUDIT_DESIGNS)


def _choices(command):
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    action = next(a for a in sub.choices[command]._actions if a.dest == "design")
    return tuple(action.choices)


@pytest.mark.parametrize("command", ["simulate", "sweep", "bounds", "audit", "tune"])
def test_every_command_lists_every_design(command):
    assert set(DESIGN_NAMES) <= set(_choices(command))


@pytest.mark.parametrize("design", DESIGN_NAMES)
def test_every_command_runs_every_design(design, capsys):
    quiet = ["--quiet"]
    assert main(["simulate", design, "--t-final", "0.02", "--format", "json"]) == 0
    series = json.loads(capsys.readouterr().out)
    assert set(series) == {"t", "theta", "q", "e1", "e2", "u", "s"} and len(series["t"]) == 21

    argv = ["sweep", design, "--vary", "b_hat=1.9,2.1", "--t-final", "0.02"]
    assert main([*argv, "--executor", "serial", *quiet]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert rows["loop"] == design and [r["b_hat"] for r in rows["runs"]] == [1.9, 2.1]

    assert main(["bounds", design, "--t-final", "0.5", "--format", "json"]) == 0
    assert "bounds" in json.loads(capsys.readouterr().out)

    argv = ["audit", design, "--runs", "2", "--t-final", "0.5", "--format", "json", *quiet]
    assert main(argv) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["summary"]["n_runs"] == 2 and len(data["runs"]) == 2

    argv = ["tune", design, "--vary", "b_hat=1.8:2.2", "--scenarios", "2", "--generations", "1"]
    argv += ["--popsize", "5", "--t-final", "0.2", "--executor", "serial", "--format", "json"]
    assert main([*argv, *quiet]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["design"] == design and 1.8 <= data["gains"]["b_hat"] <= 2.2

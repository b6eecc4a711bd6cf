"""The paths of rovctl 0.1 keep working for one release, each with a DeprecationWarning."""

import importlib
import subprocess
import sys
import warnings

import pytest

import rovctl
from rovctl.deprecations import MODULES, NAMES


def _public(module):
    return [n for n in getattr(module, "__all__", dir(module)) if not n.startswith("_")]


@pytest.mark.parametrize("old", sorted(MODULES))
def test_every_former_module_path_answers_with_a_warning(old):
    # each name the new modules define is reachable under the old path, and warns there
    targets = [importlib.import_module(f"rovctl.{t}") for t in MODULES[old]]
    name = next(n for t in targets for n in _public(t))
    expected = next(getattr(t, name) for t in targets if hasattr(t, name))
    with pytest.warns(
        DeprecationWarning, match=rf"rovctl\.{old}\.{name} has moved.*import {name} from rovctl\."
    ):
        got = getattr(importlib.import_module(f"rovctl.{old}"), name)
    assert got is expected


def test_from_import_of_every_former_path_works_in_a_fresh_interpreter():
    # `from rovctl.<old> import name` as a user's script writes it, before anything else
    lines = ["import warnings", "warnings.simplefilter('always')", "n = 0"]
    for old, targets in sorted(MODULES.items()):
        name = _public(importlib.import_module(f"rovctl.{targets[0]}"))[0]
        lines += [
            "with warnings.catch_warnings(record=True) as w:",
            "    warnings.simplefilter('always')",
            f"    from rovctl.{old} import {name}",
            "n += any(issubclass(x.category, DeprecationWarning) for x in w)",
        ]
    lines.append("print(n)")
    code = "\n".join(lines)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert int(out.stdout.strip()) == len(MODULES)


@pytest.mark.parametrize("name", sorted(NAMES))
def test_former_top_level_names_warn_and_point_to_their_subpackage(name):
    sub = importlib.import_module(f"rovctl.{NAMES[name]}")
    assert name in sub.__all__
    with pytest.warns(DeprecationWarning, match=rf"use rovctl\.{NAMES[name]}\.{name}"):
        got = getattr(rovctl, name)
    assert got is getattr(sub, name)


def test_the_current_paths_do_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        from rovctl.blocks import thesis_loop  # noqa: F401
        from rovctl.engine import fixed_grid  # noqa: F401

        assert rovctl.simulate is rovctl.engine.simulate


def test_the_audits_former_module_answers_inside_the_analysis_package():
    from rovctl.studies.audits.runs import RunAnalysis

    with pytest.warns(
        DeprecationWarning, match="import RunAnalysis from rovctl.studies.audits.runs"
    ):
        from rovctl.analysis import RunAnalysis as old
    assert old is RunAnalysis


def test_an_unknown_name_is_still_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        rovctl.no_such_name  # noqa: B018
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        importlib.import_module("rovctl.plan").no_such_name  # noqa: B018


def test_sweep_audit_and_tune_are_the_functions():
    assert callable(rovctl.sweep) and rovctl.sweep.__module__ == "rovctl.engine.sweeps"
    assert callable(rovctl.audit) and rovctl.audit.__module__ == "rovctl.studies.audits.compare"
    assert callable(rovctl.tune) and rovctl.tune.__module__ == "rovctl.studies.tuning.search"

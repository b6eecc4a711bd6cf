"""The layers of the package: imports point down only, none hides inside a function.

core < blocks < engine < analysis < studies < cli; ``rovctl/__init__.py`` and
``rovctl/deprecations.py`` sit on top (they re-export). The rule is read from the source
(every ``import`` and ``from ... import`` of a rovctl module, relative or absolute), so it
fails on the first import that points up.
"""

import ast
import pathlib
import re

import pytest

import rovctl

ROOT = pathlib.Path(rovctl.__file__).parent
LAYERS = {"core": 0, "blocks": 1, "engine": 2, "analysis": 3, "studies": 4, "cli": 5}
TOP = {"rovctl", "rovctl.deprecations"}
# imported lazily on purpose: matplotlib is an optional heavy import for the CLI
LAZY_ALLOWED = {("rovctl.cli", "rovctl.studies.plotting")}


def _modules():
    for path in sorted(ROOT.rglob("*.py")):
        parts = path.relative_to(ROOT.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        yield name, path


def _imports(name, path):
    """Yield (target module, node, at module level) for every rovctl import."""
    tree = ast.parse(path.read_text())
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    top = {id(n) for n in tree.body}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.split(".")[0] != "rovctl":
                continue
            for alias in node.names:
                full = f"{mod}.{alias.name}"
                yield (full if _is_module(full) else mod), node, id(node) in top
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "rovctl":
                    yield alias.name, node, id(node) in top


def _is_module(dotted):
    rel = pathlib.Path(*dotted.split(".")[1:])
    return (ROOT / rel).with_suffix(".py").exists() or (ROOT / rel / "__init__.py").exists()


def _layer(module):
    parts = module.split(".")
    if module in TOP or len(parts) < 2:
        return 99
    return LAYERS[parts[1]]


def test_every_module_has_a_layer():
    for name, _ in _modules():
        assert name in TOP or name.split(".")[1] in LAYERS, name


def test_imports_point_down_only():
    up = []
    for name, path in _modules():
        for target, node, _ in _imports(name, path):
            if _layer(target) > _layer(name):
                up.append(f"{name}:{node.lineno} imports {target}")
    assert not up, up


def test_blocks_and_engine_import_nothing_from_analysis_or_studies():
    bad = []
    for name, path in _modules():
        if name in TOP or name.split(".")[1] not in ("blocks", "engine"):
            continue
        for target, node, _ in _imports(name, path):
            if target.split(".")[1:2] in (["analysis"], ["studies"]):
                bad.append(f"{name}:{node.lineno} imports {target}")
    assert not bad, bad


def test_no_rovctl_import_hides_inside_a_function():
    hidden = []
    for name, path in _modules():
        for target, node, at_top in _imports(name, path):
            if not at_top and (name, target) not in LAZY_ALLOWED:
                hidden.append(f"{name}:{node.lineno} imports {target}")
    assert not hidden, hidden


def test_the_check_sees_an_upward_import(tmp_path):
    # the rule itself can fail: an engine module importing a study is reported
    src = tmp_path / "x.py"
    src.write_text("from ..studies.thesis import table_5_1\n")
    found = list(_imports("rovctl.engine.x", src))
    assert [t for t, _, _ in found] == ["rovctl.studies.thesis"]
    assert _layer("rovctl.studies.thesis") > _layer("rovctl.engine.x")


def test_top_level_api_is_curated():
    assert 30 <= len(rovctl.__all__) - 1 <= 40  # less __version__
    for name in rovctl.__all__:
        assert hasattr(rovctl, name), name


@pytest.mark.parametrize(
    "sub",
    [
        "core",
        "blocks",
        "blocks.controllers",
        "blocks.vehicles",
        "engine",
        "analysis",
        "analysis.bounds",
        "studies",
        "studies.audits",
        "studies.tuning",
    ],
)
def test_subpackages_reexport_their_own_names(sub):
    import importlib

    pkg = importlib.import_module(f"rovctl.{sub}")
    assert pkg.__all__, sub
    for name in pkg.__all__:
        obj = getattr(pkg, name)
        origin = getattr(obj, "__module__", None)
        if origin is not None and origin.startswith("rovctl."):
            # the name is defined inside the subpackage, not borrowed from another room
            assert origin.startswith(f"rovctl.{sub}"), (sub, name, origin)


def test_every_module_has_an_overview_in_the_docs():
    text = (ROOT.parent / "docs" / "modules.rst").read_text()
    documented = set(re.findall(r"^\.\. automodule:: ([\w.]+)", text, re.M))
    missing = [name for name, _ in _modules() if name != "rovctl" and name not in documented]
    assert not missing, f"docs/modules.rst has no overview of {missing}"


MAX_MODULE_LINES = 800
"""Issue 18's size rule: no module over 800 lines ..."""
MAX_FUNCTION_CODE_LINES = 120
"""... and no function over 120 code lines (of its body: not blank, not a comment, not its
docstring; a function defined inside it is a function of its own)."""


def test_no_module_is_over_800_lines():
    sizes = {name: len(path.read_text().splitlines()) for name, path in _modules()}
    assert max(sizes.values()) > 100  # the count counts
    over = {name: n for name, n in sizes.items() if n > MAX_MODULE_LINES}
    assert not over, over


def _code_lines(node: ast.AST, lines: list[str]) -> int:
    """Code lines of a function's body: without its signature, docstring and nested defs."""
    own = set(range(node.lineno, node.end_lineno + 1))
    for sub in ast.walk(node):
        if sub is not node and isinstance(
            sub, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef
        ):
            own -= set(range(sub.lineno, sub.end_lineno + 1))
    first = node.body[0]
    own -= set(range(node.lineno, first.lineno))  # the signature
    if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant):
        own -= set(range(first.lineno, first.end_lineno + 1))
    return sum(1 for i in own if lines[i - 1].strip() and not lines[i - 1].strip().startswith("#"))


def test_no_function_is_over_120_code_lines():
    sizes = {}
    for name, path in _modules():
        text = path.read_text()
        lines = text.splitlines()
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                sizes[f"{name}.{node.name}"] = _code_lines(node, lines)
    assert sizes["rovctl.studies.tuning.search.tune"] > 50  # the count counts
    over = {k: n for k, n in sizes.items() if n > MAX_FUNCTION_CODE_LINES}
    assert not over, over

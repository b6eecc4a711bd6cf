"""The scripts in examples/ are gallery scripts; they are executed by the docs build.

Every ``examples/plot_*.py`` is executed, headless, by the docs build (sphinx-gallery,
``docs/conf.py``: ``abort_on_example_error=True``, so an example that raises fails the
build), which CI runs after this suite (``.ci/run``), with rovctl's default backend as a
user runs them. Running them here as well ran each one twice in CI (about 110 s of CPU
time, half the suite's budget on two cores); here they are checked for what the docs
build does not check: that each is picked up by the gallery, has a title, and compiles.
One example runs alone with ``MPLBACKEND=Agg python examples/plot_<name>.py``.
"""

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))


def _gallery_pattern() -> str:
    """Return the gallery's ``filename_pattern`` as written in docs/conf.py."""
    conf = (ROOT / "docs" / "conf.py").read_text()
    m = re.search(r'"filename_pattern":\s*r"([^"]+)"', conf)
    assert m, "docs/conf.py has no sphinx-gallery filename_pattern"
    assert re.search(r'"abort_on_example_error":\s*True', conf), "examples must fail the build"
    return m.group(1)


def test_examples_found():
    assert EXAMPLES, "no examples/*.py found"


@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.name)
def test_example_is_an_executed_gallery_script(script):
    # executed by the docs build: its path matches the gallery's pattern
    assert re.search(_gallery_pattern(), "/" + script.name), script.name
    source = script.read_text()
    tree = ast.parse(source, filename=str(script))  # compiles
    compile(tree, str(script), "exec")
    doc = ast.get_docstring(tree)
    assert doc, f"{script.name}: the gallery needs a docstring with a title"
    title, underline = doc.splitlines()[:2]
    assert title.strip() and set(underline.strip()) == {"="}, f"{script.name}: no title"
    assert len(underline.strip()) >= len(title.strip()), f"{script.name}: short underline"

"""The API page's one-line summaries survive autosummary's first-sentence rule.

autosummary (sphinx.ext.autosummary.extract_summary) cuts a docstring's first paragraph
at the first period followed by white space, unless the text so far ends in one of a few
abbreviations ("e.g.", "i.e.", "et al.") or the cut breaks inline markup. A first
sentence such as "Create the pitch model (eq. 3.3)." is therefore shown as "Create the
pitch model (eq." -- the rule is applied here to every entry of docs/api.rst.
"""

import importlib
import inspect
import pathlib
import re

import pytest

API = pathlib.Path(__file__).resolve().parents[1] / "docs" / "api.rst"
PERIODS = re.compile(r"\.(?:\s+)")  # autosummary's periods_re
KNOWN = ("et al.", "e.g.", "i.e.")  # autosummary's WELL_KNOWN_ABBREVIATIONS
CUT = re.compile(r"\b(eqs?|Eqs?|Fig|Figs|Sec|cf|vs|approx|resp|No|Thm|p)\.$")


def _entries():
    module = "rovctl"
    for line in API.read_text().splitlines():
        m = re.match(r"\.\. (?:current)?module:: ([\w.]+)", line)
        if m:
            module = m.group(1)
        m = re.match(r"^ {3}~?([\w.]+)\s*$", line)
        if m and not line.strip().startswith(":"):
            yield module, m.group(1)


def _summary(doc: str) -> str:
    para = []
    for line in inspect.cleandoc(doc).splitlines():
        if not line.strip():
            break
        para.append(line.strip())
    text = " ".join(para)
    parts = PERIODS.split(text)
    if len(parts) == 1:
        return text
    for i in range(len(parts)):
        summary = ". ".join(parts[: i + 1]).rstrip(".") + "."
        if not summary.endswith(KNOWN) and summary.count("``") % 2 == 0:
            return summary
    return text


ENTRIES = sorted(set(_entries()))


def test_the_api_page_has_entries():
    assert len(ENTRIES) > 150


@pytest.mark.parametrize("module,name", ENTRIES, ids=[f"{m}.{n}" for m, n in ENTRIES])
def test_summary_is_a_whole_sentence(module, name):
    obj = importlib.import_module(module)
    for part in name.split("."):
        obj = getattr(obj, part)
    if isinstance(obj, (int, float, str, tuple, dict, frozenset)):
        return  # data: autosummary reads its docstring from the source, not from the value
    doc = inspect.getdoc(obj)
    assert doc, f"{module}.{name} has no docstring"
    summary = _summary(doc)
    assert not CUT.search(summary), f"summary cut at an abbreviation: {summary!r}"
    assert summary.count("(") == summary.count(")"), f"summary cut inside (): {summary!r}"


def test_the_rule_itself_cuts_at_eq():
    assert _summary("Create the model (eq. 3.3).\n\nMore.") == "Create the model (eq."
    assert _summary("Create the model, e.g. a plant.") == "Create the model, e.g. a plant."

"""Every public function documents every parameter (numpydoc), cites the thesis."""

import inspect
import re

import pytest

import rovctl

PUBLIC = [getattr(rovctl, n) for n in rovctl.__all__ if callable(getattr(rovctl, n))]
FUNCTIONS = [f for f in PUBLIC if inspect.isfunction(f)]


def _documented(doc: str) -> set[str]:
    """Parameter names of a dedented numpydoc docstring's Parameters section."""
    m = re.search(
        r"\nParameters\n-+\n(.*?)(\n(Returns|Yields|Raises|Examples|Notes)\n|$)", doc, re.S
    )
    if not m:
        return set()
    names = set()
    for line in m.group(1).splitlines():
        if line and not line[0].isspace():  # "name : type" lines start at column 0
            for n in line.split(" : ")[0].split(","):
                names.add(n.strip().lstrip("*"))
    return names


@pytest.mark.parametrize("fun", FUNCTIONS, ids=lambda f: f.__name__)
def test_every_parameter_documented(fun):
    doc = inspect.getdoc(fun) or ""
    assert doc, f"{fun.__name__} has no docstring"
    params = [
        p.name
        for p in inspect.signature(fun).parameters.values()
        if p.kind is not p.VAR_POSITIONAL
    ]
    if params:
        documented = _documented("\n" + doc)
        missing = [p for p in params if p not in documented]
        assert not missing, f"{fun.__name__}: undocumented parameters {missing}"
    assert "Returns" in doc or fun.__name__ == "main"


@pytest.mark.parametrize(
    "fun",
    [
        rovctl.rov_pitch_plant,
        rovctl.ntsmc1,
        rovctl.ntsmc2,
        rovctl.antsmc1,
        rovctl.antsmc2,
        rovctl.thesis_reference,
        rovctl.state_disturbance,
        rovctl.analysis.iae,
        rovctl.analysis.itae,
        rovctl.analysis.isv,
    ],
    ids=lambda f: f.__name__,
)
def test_cites_thesis_equations(fun):
    assert re.search(r"(eqs?\.|equations?) \d\.\d+|Theorem \d", fun.__doc__), fun.__name__


def test_undocumented_parameter_is_caught():
    def f(a, b):
        """Do f.

        Parameters
        ----------
        a : float
            A.

        Returns
        -------
        float
        """

    assert _documented("\n" + inspect.getdoc(f)) == {"a"}

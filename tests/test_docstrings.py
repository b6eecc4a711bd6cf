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


def _every_docstring():
    import importlib
    import inspect
    import pathlib

    root = pathlib.Path(rovctl.__file__).parent
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        mod = importlib.import_module(name)
        yield name, mod.__doc__ or ""
        for attr, obj in vars(mod).items():
            if getattr(obj, "__module__", None) != name:
                continue
            yield f"{name}.{attr}", inspect.getdoc(obj) or ""
            for sub, member in vars(obj).items() if inspect.isclass(obj) else ():
                doc = getattr(member, "__doc__", None)
                if isinstance(doc, str):
                    yield f"{name}.{attr}.{sub}", doc


def test_no_docstring_holds_control_characters():
    # a "\b" in a non-raw docstring is a backspace byte: "\begin{pmatrix}" renders broken
    bad = [
        where
        for where, doc in _every_docstring()
        if any(ord(c) < 32 and c not in "\n\t" for c in doc)
    ]
    assert not bad, bad


def test_the_check_sees_a_backspace():
    assert any(ord(c) < 32 and c not in "\n\t" for c in "P = \begin{pmatrix}")

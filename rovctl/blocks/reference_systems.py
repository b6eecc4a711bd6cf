r"""Reference systems whose settling is known: tests of the bounds and of the audit itself.

- :func:`sig_half_system`: :math:`\dot x = -k\,\mathrm{sig}^{1/2}(x)`, whose Lemma 3.1
  bound is its exact settling time (a bound known to hold, and tight);
- :func:`super_twisting_error_system`: the super-twisting error dynamics with a bounded
  perturbation, the system :func:`rovctl.analysis.super_twisting_bound` bounds.
"""

from __future__ import annotations

from ..core import validation as V
from ..core.backend import sigpow
from .block import Block

__all__ = ["sig_half_system", "super_twisting_error_system"]


def sig_half_system(k: float = 1.0, *, name: str = "sig_half") -> Block:
    r"""Create :math:`\dot x = -k\,\mathrm{sig}^{1/2}(x)`, a system with a known settling time.

    From :math:`x_0`, :math:`\sqrt{|x|} = \sqrt{|x_0|} - kt/2`: zero at
    :math:`T = 2\sqrt{|x_0|}/k`, which is also Lemma 3.1's bound for
    :math:`V = x^2/2` (:math:`\dot V = -k 2^{3/4} V^{3/4}`).

    Parameters
    ----------
    k : float, default 1
        Gain, > 0 (parameter ``k``).
    name : str, default 'sig_half'
        System name.

    Returns
    -------
    Block
        One state and output ``x``; no inputs.
    """
    V.positive("k", k)

    def dynamics(t, x, u, p, m):
        return [-p["k"] * sigpow(x[0], 0.5, m)]

    def output(t, x, u, p, m):
        return [x[0]]

    return Block(
        dynamics,
        output,
        params={"k": float(k)},
        inputs=[],
        outputs=["x"],
        states=["x"],
        name=name,
        validator=lambda p: V.positive("k", p["k"]),
        depends={"x": ()},
    )


def super_twisting_error_system(
    k1: float = 1.5,
    k2: float = 2.0,
    f_plus: float = 0.5,
    omega: float = 3.0,
    *,
    name: str = "sta",
) -> Block:
    r"""Create the super-twisting error system with a bounded perturbation.

    .. math::

        \dot e_1 = -k_1\,\mathrm{sig}^{1/2}(e_1) + e_2, \qquad
        \dot e_2 = -k_2\,\mathrm{sgn}(e_1) + f^+\sin(\omega t + \phi)

    (the error equations of the observer of Davila, Fridman & Levant 2005;
    :func:`rovctl.analysis.super_twisting_bound` bounds its settling time). The defaults
    satisfy :math:`k_2 > f^+(1 + 2f^+/k_1^2)`.

    Parameters
    ----------
    k1, k2 : float
        Gains, > 0 (parameters ``k1``, ``k2``).
    f_plus : float, default 0.5
        Perturbation amplitude, >= 0 (parameter ``f_plus``).
    omega : float, default 3
        Perturbation frequency, rad/s (parameter ``omega``); the phase is parameter
        ``phase`` (default 0).
    name : str, default 'sta'
        System name.

    Returns
    -------
    Block
        States and outputs ``e1``, ``e2``; no inputs.
    """

    def validate(p):
        V.positive("k1", p["k1"])
        V.positive("k2", p["k2"])
        V.positive("f_plus", p["f_plus"], strict=False)
        V.finite("omega", p["omega"])
        V.finite("phase", p["phase"])

    params = {"k1": k1, "k2": k2, "f_plus": f_plus, "omega": omega, "phase": 0.0}
    validate(params)

    def dynamics(t, x, u, p, m):
        rho = p["f_plus"] * m.sin(p["omega"] * t + p["phase"])
        return [-p["k1"] * sigpow(x[0], 0.5, m) + x[1], -p["k2"] * m.sign(x[0]) + rho]

    def output(t, x, u, p, m):
        return [x[0], x[1]]

    return Block(
        dynamics,
        output,
        params={k: float(v) for k, v in params.items()},
        inputs=[],
        outputs=["e1", "e2"],
        states=["e1", "e2"],
        name=name,
        validator=validate,
        depends={"e1": (), "e2": ()},
    )

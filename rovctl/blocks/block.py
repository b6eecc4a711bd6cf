"""The python-control system class every rovctl block is built on."""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from ..core.backend import backend_for, unpack
from ..core.pycontrol import ParameterHook
from ..core.validation import guard_nonfinite, same_param, user_stacklevel

Kernel = Callable[..., list]


def signal_names(
    kind: str, given: Sequence[str] | str | None, default: Sequence[str]
) -> list[str]:
    """Signal names: the defaults, or the user's override of the same length."""
    if given is None:
        return list(default)
    names = [given] if isinstance(given, str) else list(given)
    if len(names) != len(default):
        raise ValueError(
            f"{kind} must name {len(default)} signal(s) ({', '.join(default)}), got {names!r}"
        )
    for n in names:
        if not isinstance(n, str) or not n:
            raise TypeError(f"{kind} must be non-empty strings, got {n!r}")
    return names


def _python_control_function(kernel: Kernel, stateless: bool = False):
    """Wrap a kernel as python-control's ``f(t, x, u, params)``; overflow -> SimulationError."""

    def fn(t, x, u, params):
        m = backend_for(u if stateless else x)
        return kernel(t, () if stateless else unpack(x, m), unpack(u, m), params, m)

    return guard_nonfinite(fn)


def _same(a: Mapping, b: Mapping) -> bool:
    """Equality of two parameter dicts whose values may be callables (no array truth tests)."""
    return a.keys() == b.keys() and all(same_param(v, b[k]) for k, v in a.items())


class Block(ParameterHook):
    """A :class:`control.NonlinearIOSystem` whose equations rovctl knows.

    Besides what python-control needs, a block records the equations as backend-generic
    functions ``dynamics(t, x, u, params, m)`` and ``output(t, x, u, params, m)`` (see
    :mod:`rovctl.core.backend`), its default initial state, a parameter validator, and which
    inputs each output depends on directly (its feedthrough map, used by the loop plan of
    :mod:`rovctl.engine.plan` to evaluate a loop's signals in one ordered pass; a test checks each
    map against the equations). A block may also give ``step(t, x, u, params, m) -> (dx,
    y)``, computing both at once; the one-pass and batch evaluations use it where a block's
    inputs are final at its last evaluation.

    The validator also runs on python-control's own path: ``input_output_response(loop,
    ..., params={'k': -1})`` raises the same ``ValueError`` as :func:`rovctl.simulate`
    (python-control binds each subsystem's parameters once per simulation:
    :class:`rovctl.core.pycontrol.ParameterHook`).

    ``output=None`` makes the outputs the states (no direct feedthrough); with ``step``
    given and ``dynamics = output = None`` both come from ``step``. ``state_outputs``
    (output name -> state index) names outputs that are copies of a state: where the loop
    plan needs only those before the block's inputs are known, it reads them from the
    state instead of calling the output kernel (a test checks each map against the
    equations). With ``dt`` given the block is discrete-time and ``dynamics`` is its
    update, ``x[k+1] = dynamics(t[k], x[k], u[k], ...)``, as in python-control.
    ``sequences`` lists the :class:`rovctl.core.backend.SampledSequence` objects its kernels
    read with ``m.time.sequence`` (the compiled engine tabulates them before a run).

    Users do not build a ``Block`` directly; the factories (:func:`rovctl.rov_pitch_plant`,
    :func:`rovctl.ntsmc1`, ...) do.
    """

    def __init__(
        self,
        dynamics: Kernel | None,
        output: Kernel | None,
        *,
        params: Mapping[str, object],
        inputs: Sequence[str],
        outputs: Sequence[str],
        states: Sequence[str],
        name: str,
        initial_state: Sequence[float] | None = None,
        validator: Callable[[Mapping[str, object]], None] | None = None,
        depends: Mapping[str, Sequence[str]] | None = None,
        step: Kernel | None = None,
        param_aliases: Mapping[str, str] | None = None,
        design: object | None = None,
        state_outputs: Mapping[str, int] | None = None,
        dt: float | None = None,
        sequences: Sequence[object] = (),
    ) -> None:
        if step is not None and dynamics is None and output is None:
            # Both from the one kernel: ``step(t, x, u, p, m) -> (dx, y)``.
            def dynamics(t, x, u, p, m):
                return step(t, x, u, p, m)[0]

            def output(t, x, u, p, m):
                return step(t, x, u, p, m)[1]

        elif output is None:
            # The outputs are the states (observers, differentiators): no feedthrough.
            if len(outputs) != len(states):
                raise ValueError("a block without an output function outputs its states")

            def output(t, x, u, p, m):
                return list(x)

            depends = {y: () for y in outputs}
            state_outputs = {y: i for i, y in enumerate(outputs)}
        self.kernel_dynamics = dynamics
        self.kernel_output = output
        # Optional ``step(t, x, u, p, m) -> (dx, y)``: both at once, for blocks whose
        # outputs and dynamics share intermediate signals (the controllers).
        self.kernel_step = step
        self.validator = validator
        # Deprecated parameter names still accepted in params dicts: old -> new.
        self.param_aliases = dict(param_aliases or {})
        # What the block is, for the analyses that need it (the controllers' design).
        self.design = design
        # Host-side sequences the kernels read with m.time.sequence (seeded noise).
        self.sequences = tuple(sequences)
        nstates = len(states)
        self.initial_state = (
            np.zeros(nstates) if initial_state is None else np.asarray(initial_state, float)
        )
        # depends[output] = input names that output reads directly (feedthrough).
        self.depends = {y: tuple(inputs) for y in outputs} if depends is None else dict(depends)
        # state_outputs[k] = j: output k is state j (the loop plan reads such outputs from
        # the state, without calling the kernel, before the block's inputs are known).
        names = list(outputs)
        self.state_outputs = {names.index(y): int(j) for y, j in (state_outputs or {}).items()}

        updfcn = _python_control_function(dynamics) if nstates else None
        outfcn = _python_control_function(output, stateless=not nstates)

        super().__init__(
            updfcn,
            outfcn,
            params=dict(params),
            inputs=list(inputs),
            outputs=list(outputs),
            states=list(states) if nstates else None,
            name=name,
            **({} if dt is None else {"dt": dt}),
        )
        self._checked = dict(self.params)

    def validate(self, params: Mapping[str, object] | None = None) -> None:
        """Check this block's parameters (its own, updated by ``params``).

        Parameters
        ----------
        params : mapping, optional
            Values overriding the block's own; keys that are not parameters of the block
            are ignored (python-control hands every block the whole dict).

        Raises
        ------
        TypeError
            For a value that is not a number where the block needs one.
        ValueError
            For impossible values.

        Warns
        -----
        TheoremConditionWarning
            Where a theorem's hypothesis fails.
        """
        if self.validator is not None:
            merged = dict(self.params)
            if params:
                merged.update({k: v for k, v in params.items() if k in self.params})
            self.validator(merged)

    def validate_batch(self, overrides: Mapping[str, object]) -> None:
        """Validate overrides whose values may be arrays of per-run values; warn once each.

        The validators check ranges (intervals, signs, nonzero), so each array is checked
        at its minimum, its maximum and its value of smallest magnitude, with the other
        parameters at their first value.

        Parameters
        ----------
        overrides : mapping
            Parameter name -> number or 1-D array of per-run values.
        """
        arrays = {k: v for k, v in overrides.items() if isinstance(v, np.ndarray)}
        if not arrays:
            self.validate(overrides)
            return
        first = {
            k: (float(v[0]) if isinstance(v, np.ndarray) else v) for k, v in overrides.items()
        }
        cases = [first]
        for k, v in arrays.items():
            for j in {int(np.argmin(v)), int(np.argmax(v)), int(np.argmin(np.abs(v)))}:
                cases.append({**first, k: float(v[j])})
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            for c in cases:
                self.validate(c)
        seen = set()
        for w in caught:
            key = (w.category, str(w.message))
            if key not in seen:
                seen.add(key)
                warnings.warn(str(w.message), w.category, stacklevel=5)

    def parameters_bound(self, params, current) -> None:
        """Validate the parameters python-control gives a simulation (what changed).

        python-control binds them once per simulation (and per ``dynamics()`` /
        ``output()`` call) with the merged parameters
        (:class:`rovctl.core.pycontrol.ParameterHook`).

        Parameters
        ----------
        params : mapping or None
            The parameters given.
        current : mapping
            The block's defaults updated by `params`.
        """
        for old, new in self.param_aliases.items():
            if params and old in params and old not in self.params:
                warnings.warn(
                    f"parameter {old!r} of {self.name!r} is deprecated (now {new!r}); "
                    f"python-control's own path ignores it: use {new!r}",
                    DeprecationWarning,
                    stacklevel=user_stacklevel(),
                )
        own = {k: current[k] for k in self.params if k in current}
        if not _same(own, self._checked):
            self.validate(own)
            self._checked = own

"""Closed loops assembled from rovctl blocks with :func:`control.interconnect`."""

from __future__ import annotations

from collections.abc import Sequence

import control as ct

from .differentiators import levant_differentiator
from .plants import rov_pitch_plant
from .signals import thesis_reference

__all__ = [
    "OUTPUT_FEEDBACK_L",
    "assemble_by_name",
    "connect_by_name",
    "output_feedback_loop",
    "tracking_loop",
]

OUTPUT_FEEDBACK_L = 100.0
"""Default Lipschitz constant of :func:`output_feedback_loop`'s differentiator, rad/s^3."""


def connect_by_name(blocks: Sequence[ct.NonlinearIOSystem], rename: dict | None = None):
    """Return the connection list joining every block input to the one output of the same name.

    Parameters
    ----------
    blocks : sequence of control.NonlinearIOSystem
        The blocks, with distinct names.
    rename : dict, optional
        Maps ``'block.input'`` to the signal name that feeds it when it differs.

    Returns
    -------
    tuple
        ``(connections for control.interconnect, unmatched inputs as 'block.input')``.

    Raises
    ------
    ValueError
        When two blocks output the same signal name.
    """
    rename = rename or {}
    sources: dict[str, str] = {}
    for blk in blocks:
        for y in blk.output_labels:
            if y in sources:
                raise ValueError(
                    f"signal {y!r} is an output of both {sources[y].split('.')[0]!r} "
                    f"and {blk.name!r}; rename one (outputs=...)"
                )
            sources[y] = f"{blk.name}.{y}"
    connections, unmatched = [], []
    for blk in blocks:
        for u in blk.input_labels:
            full = f"{blk.name}.{u}"
            src = sources.get(rename.get(full, u))
            if src is None:
                unmatched.append(full)
            else:
                connections.append([full, src])
    return connections, unmatched


def _derivative_output(derivative) -> tuple[ct.NonlinearIOSystem, str]:
    """Check a ``(differentiator block, output name)`` pair."""
    if len(derivative) != 2 or not isinstance(derivative[0], ct.InputOutputSystem):
        raise ValueError(
            f"derivative must be 'plant', a system, or (system, output_name), got {derivative!r}"
        )
    blk, signal = derivative
    if signal not in blk.output_labels:
        raise ValueError(
            f"derivative output {signal!r} is not an output of {blk.name!r}; "
            f"it has {list(blk.output_labels)}"
        )
    return blk, signal


def tracking_loop(
    controller: ct.NonlinearIOSystem,
    plant: ct.NonlinearIOSystem | None = None,
    reference: ct.NonlinearIOSystem | None = None,
    disturbance: ct.NonlinearIOSystem | None = None,
    *,
    derivative: str | ct.NonlinearIOSystem | tuple[ct.NonlinearIOSystem, str] = "plant",
    outputs: Sequence[str] | None = None,
    name: str = "tracking_loop",
) -> ct.InterconnectedSystem:
    """Connect controller, plant, reference and disturbance into a tracking loop.

    Blocks are joined by signal name through :func:`control.interconnect`: every input
    is fed by the output of the same name (``theta``, ``q``, ``qdot``, ``theta_d``,
    ``q_d``, ``qdot_d``, ``u``, ``d``). Inputs no block feeds become inputs of the loop
    (for instance the plant's ``d`` when no disturbance block is given, so an array or
    a user's system can drive it).

    Parameters
    ----------
    controller : control.NonlinearIOSystem
        A controller such as :func:`rovctl.ntsmc1`, or any system with the same signal
        names.
    plant : control.NonlinearIOSystem, optional
        Default :func:`rovctl.rov_pitch_plant` with the thesis's parameters. A user's own
        system works if it has input ``u`` and outputs ``theta``, ``q`` (and ``qdot`` if
        the controller reads it with ``derivative='plant'``).
    reference : control.NonlinearIOSystem, optional
        Default :func:`rovctl.thesis_reference`.
    disturbance : control.NonlinearIOSystem, optional
        A block with output ``d`` (e.g. :func:`rovctl.state_disturbance`). Default none:
        ``d`` is then an input of the loop, zero unless driven.
    derivative : 'plant', control.NonlinearIOSystem or (system, output name), default 'plant'
        Where a derivative-surface controller's ``qdot`` input comes from: the plant's
        acceleration output (``'plant'``, what the thesis reproduction uses), or a
        realisable differentiator block with input ``q`` such as
        :func:`rovctl.blocks.filtered_derivative` or :func:`rovctl.blocks.levant_differentiator`:
        its
        output ``qdot_hat`` (or its only output) feeds the controller's ``qdot`` input.
        Another output of a multi-output block is given as ``(block, name)``. Ignored
        for controllers without a ``qdot`` input.
    outputs : list of str, optional
        Loop outputs (signal names). Default: ``theta``, ``q``, ``qdot``, the reference's
        three signals, ``d``, and every controller output (``u``, ``s``, ``u_r``, ``e1``,
        ``e2`` and ``h_hat`` for adaptive designs).
    name : str, default 'tracking_loop'
        System name.

    Returns
    -------
    control.InterconnectedSystem
        The closed loop. Its states are the blocks' states, named ``block_state``
        (e.g. ``plant_theta``, ``controller_z1``).

    Raises
    ------
    ValueError
        When two blocks have the same name or output the same signal, `outputs` names a
        signal no block has, or `derivative` is neither ``'plant'``, a system nor a
        ``(system, output name)`` pair of one of its outputs (a multi-output
        differentiator without a ``qdot_hat`` output needs the pair).

    Examples
    --------
    >>> import warnings, rovctl
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore", rovctl.TheoremConditionWarning)
    ...     loop = rovctl.tracking_loop(rovctl.ntsmc1(), disturbance=rovctl.state_disturbance())
    >>> loop.state_labels
    ['plant_theta', 'plant_q', 'controller_z1', 'controller_z2']
    >>> loop.output_labels[:4]
    ['theta', 'q', 'qdot', 'theta_d']
    """
    plant = rov_pitch_plant() if plant is None else plant
    reference = thesis_reference() if reference is None else reference
    blocks = [plant, controller, reference]
    if disturbance is not None:
        blocks.append(disturbance)
    rename = {}
    if "qdot" in controller.input_labels and not (
        isinstance(derivative, str) and derivative == "plant"
    ):
        if isinstance(derivative, str):
            raise ValueError(
                f"derivative must be 'plant' or a differentiator system, got {derivative!r}"
            )
        blk, signal = _differentiator(derivative)
        blocks.append(blk)
        rename[f"{controller.name}.qdot"] = signal
    return assemble_by_name(
        blocks, rename, outputs, (plant, reference, disturbance, controller), name
    )


def _differentiator(derivative) -> tuple[ct.NonlinearIOSystem, str]:
    """Return (block, output feeding ``qdot``) from a block or a (block, name) pair."""
    if isinstance(derivative, tuple):
        return _derivative_output(derivative)
    if isinstance(derivative, ct.InputOutputSystem):
        if "qdot_hat" in derivative.output_labels:
            return derivative, "qdot_hat"
        if derivative.noutputs != 1:
            raise ValueError(
                "derivative block must have one output or an output named 'qdot_hat'; for "
                "another output of a multi-output differentiator pass (block, output_name)"
            )
        return derivative, derivative.output_labels[0]
    raise ValueError(f"derivative must be a system or (system, output_name), got {derivative!r}")


def assemble_by_name(
    blocks: Sequence[ct.InputOutputSystem],
    rename: dict | None,
    outputs: Sequence[str] | None,
    output_order: Sequence,
    name: str,
) -> ct.InterconnectedSystem:
    """Connect ``blocks`` by name (with ``rename``) and build the interconnection.

    Parameters
    ----------
    blocks : sequence of control.InputOutputSystem
        The blocks, with distinct names (all continuous, or all of one sample time).
    rename : dict or None
        As for :func:`connect_by_name`.
    outputs : list of str or None
        Loop outputs; default every output of the blocks in `output_order`.
    output_order : sequence
        Blocks whose outputs make the default list (``None`` entries skipped), first
        occurrence kept.
    name : str
        System name.

    Returns
    -------
    control.InterconnectedSystem
        The interconnection; unfed inputs become its inputs.

    Raises
    ------
    ValueError
        For repeated block names, or outputs that are not signals of the blocks.
    """
    names = [b.name for b in blocks]
    if len(set(names)) != len(names):
        raise ValueError(f"block names must differ, got {names}")
    connections, unmatched = connect_by_name(blocks, rename)
    if outputs is None:
        outputs = []
        for b in output_order:
            if b is not None:
                outputs += [y for y in b.output_labels if y not in outputs]
    available = {y for b in blocks for y in b.output_labels}
    missing = [y for y in outputs if y not in available]
    if missing:
        raise ValueError(
            f"outputs {missing} are not signals of the loop; have {sorted(available)}"
        )
    return ct.interconnect(
        blocks,
        connections=connections or False,
        inplist=unmatched,
        inputs=[u.split(".", 1)[1] for u in unmatched],
        outlist=list(outputs),
        outputs=list(outputs),
        name=name,
        check_unused=False,
    )


def output_feedback_loop(
    controller: ct.NonlinearIOSystem,
    observer: ct.NonlinearIOSystem,
    plant: ct.NonlinearIOSystem | None = None,
    reference: ct.NonlinearIOSystem | None = None,
    disturbance: ct.NonlinearIOSystem | None = None,
    *,
    velocity: str | None = None,
    derivative: ct.NonlinearIOSystem | tuple[ct.NonlinearIOSystem, str] | None = None,
    outputs: Sequence[str] | None = None,
    name: str = "output_feedback_loop",
) -> ct.InterconnectedSystem:
    """Close a tracking loop through an observer: the controller gets the estimated rate.

    The thesis's future work (section 6.2): the plant's pitch angle ``theta`` is measured,
    its rate is not. The observer (e.g. :func:`rovctl.thesis_observer` or
    :func:`rovctl.super_twisting_observer` with n = 1) reads ``theta`` and the control
    input ``u``; its velocity estimate feeds the controller's ``q`` input in place of the
    plant's rate. A derivative-surface controller's ``qdot`` input is fed by a
    differentiator of the velocity estimate: by default Levant's first-order robust
    exact differentiator (:func:`rovctl.blocks.levant_differentiator`, L =
    :data:`OUTPUT_FEEDBACK_L`), whose ``qdot_hat`` output is the acceleration estimate. All
    other signals connect by name as in :func:`tracking_loop`, with
    :func:`control.interconnect`.

    Parameters
    ----------
    controller : control.NonlinearIOSystem
        Any of the four controllers (:func:`rovctl.ntsmc1` ...), or a system with the
        same signal names.
    observer : control.NonlinearIOSystem
        An observer with inputs ``theta`` and ``u`` (any other inputs connect by name).
    plant : control.NonlinearIOSystem, optional
        Default :func:`rovctl.rov_pitch_plant`.
    reference : control.NonlinearIOSystem, optional
        Default :func:`rovctl.thesis_reference`.
    disturbance : control.NonlinearIOSystem, optional
        A block with output ``d``; default none (``d`` is then a loop input).
    velocity : str, optional
        The observer output that replaces the measured rate; default the observer's
        second output (``q_hat`` for the rovctl observers).
    derivative : control.NonlinearIOSystem or (system, output name), optional
        Differentiator for derivative-surface controllers; its (single) input is fed by
        `velocity` whatever its name, and its only output (or the named one) feeds
        ``qdot``. Default ``levant_differentiator(1, OUTPUT_FEEDBACK_L)`` with outputs
        ``q_hat_f``, ``qdot_hat`` (named after `velocity`). Ignored when the controller
        has no ``qdot`` input.
    outputs : list of str, optional
        Loop outputs; default every block output (plant, reference, disturbance,
        controller, observer, differentiator).
    name : str, default 'output_feedback_loop'
        System name.

    Returns
    -------
    control.InterconnectedSystem
        The closed loop; states are named ``block_state``.

    Raises
    ------
    ValueError
        When the observer has no velocity output (or `velocity` is not one of its
        outputs), the controller has no input ``q``, the differentiator has more than one
        input or no output to feed ``qdot``, two blocks share a name or an output signal,
        or `outputs` names a signal no block has.

    Examples
    --------
    >>> import warnings, rovctl
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore", rovctl.TheoremConditionWarning)
    ...     obs = rovctl.super_twisting_observer(*rovctl.blocks.rov_pitch_model(), 1, f_plus=20.0)
    >>> loop = rovctl.output_feedback_loop(rovctl.ntsmc2(), obs)
    >>> loop.state_labels[3:]
    ['observer_theta_hat', 'observer_q_hat', 'differentiator_z0', 'differentiator_z1']
    """
    plant = rov_pitch_plant() if plant is None else plant
    reference = thesis_reference() if reference is None else reference
    if velocity is None:
        if observer.noutputs < 2:
            raise ValueError("observer must have a velocity output; name it with velocity=")
        velocity = observer.output_labels[1]
    if velocity not in observer.output_labels:
        raise ValueError(
            f"velocity {velocity!r} is not an output of the observer; "
            f"it has {list(observer.output_labels)}"
        )
    if "q" not in controller.input_labels:
        raise ValueError("controller must have an input 'q' (the rate the observer replaces)")
    blocks = [plant, controller, reference, observer]
    if disturbance is not None:
        blocks.append(disturbance)
    rename = {f"{controller.name}.q": velocity}
    if "qdot" in controller.input_labels:
        if derivative is None:
            derivative = (
                levant_differentiator(1, OUTPUT_FEEDBACK_L, outputs=[f"{velocity}_f", "qdot_hat"]),
                "qdot_hat",
            )
        blk, signal = _differentiator(derivative)
        if blk.ninputs != 1:
            raise ValueError("derivative block must have exactly one input")
        blocks.append(blk)
        rename[f"{blk.name}.{blk.input_labels[0]}"] = velocity
        rename[f"{controller.name}.qdot"] = signal
    order = (plant, reference, disturbance, controller, observer, *blocks[4:])
    return assemble_by_name(blocks, rename, outputs, order, name)

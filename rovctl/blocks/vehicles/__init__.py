r"""Vehicles: the 6-DOF BlueROV2 Heavy and its eight thrusters, as python-control blocks.

The model (:mod:`rovctl.blocks.vehicles.fossen`)
    Fossen's 6-DOF equations, :math:`\dot\eta = J(\eta)\nu`, :math:`M\dot\nu_r +
    C(\nu_r)\nu_r + D(\nu_r)\nu_r + g(\eta) = \tau`, each term one function of floats or
    arrays over runs; the matrices for analysis (mass_matrix, coriolis_matrices,
    damping_matrix, restoring_forces, kinematics_matrix, ...).
The vehicle (:mod:`rovctl.blocks.vehicles.bluerov2`)
    bluerov2_heavy, and the parameter sets VON_BENZON_2022, WU_2018 with their sources.
The thrusters (:mod:`rovctl.blocks.vehicles.thrusters`)
    The Heavy's geometry, allocation_matrix, the T200's limits and lag (thruster_lag),
    the allocation with saturation and failed thrusters (ThrusterAllocation, allocate,
    thrust_allocator), and the one rule of a thruster at its limit (saturated_share).
Computed torque (:mod:`rovctl.blocks.vehicles.inverse_dynamics`)
    computed_torque, lumped_disturbance and the kinematics they need (J^-1, J-dot nu).
The designs on it (:mod:`rovctl.blocks.vehicles.control`)
    vehicle_controller (the thesis's four, FTSMC, LQR, PID per DOF), VEHICLE_DESIGNS,
    VehicleDesign, pid_pole_placement.
The loop (:mod:`rovctl.blocks.vehicles.loop`)
    vehicle_reference, vehicle_observer (eq. 4.6 with n = 6, or super-twisting),
    vehicle_loop.

See :doc:`/vehicles` for the model, the parameters and their sources.
"""

from .bluerov2 import (
    BLUEROV2_PARAMETERS,
    MODEL_KEYS,
    PITCH_WARNING_DEG,
    VON_BENZON_2022,
    WU_2018,
    bluerov2_heavy,
    check_vehicle_parameters,
)
from .control import (
    COORDINATES,
    VEHICLE_DESIGNS,
    VehicleDesign,
    pid_pole_placement,
    vehicle_controller,
)
from .fossen import (
    DOF_NAMES,
    coriolis_matrices,
    damping_matrix,
    kinematics_matrix,
    kinetic_energy,
    mass_matrix,
    restoring_forces,
)
from .inverse_dynamics import computed_torque, lumped_disturbance
from .loop import vehicle_loop, vehicle_observer, vehicle_reference
from .thrusters import (
    ALLOCATION_REGULARISATION,
    HEAVY_THRUSTER_DIRECTIONS,
    HEAVY_THRUSTER_POSITIONS,
    SATURATION_RTOL,
    T200_FORWARD_N,
    T200_LAG_S,
    T200_REVERSE_N,
    ThrusterAllocation,
    allocate,
    allocation_matrix,
    saturated_share,
    thrust_allocator,
    thruster_lag,
)

__all__ = [
    "ALLOCATION_REGULARISATION",
    "BLUEROV2_PARAMETERS",
    "COORDINATES",
    "DOF_NAMES",
    "HEAVY_THRUSTER_DIRECTIONS",
    "HEAVY_THRUSTER_POSITIONS",
    "MODEL_KEYS",
    "PITCH_WARNING_DEG",
    "SATURATION_RTOL",
    "T200_FORWARD_N",
    "T200_LAG_S",
    "T200_REVERSE_N",
    "VEHICLE_DESIGNS",
    "VON_BENZON_2022",
    "WU_2018",
    "ThrusterAllocation",
    "VehicleDesign",
    "allocate",
    "allocation_matrix",
    "bluerov2_heavy",
    "check_vehicle_parameters",
    "computed_torque",
    "coriolis_matrices",
    "damping_matrix",
    "kinematics_matrix",
    "kinetic_energy",
    "lumped_disturbance",
    "mass_matrix",
    "pid_pole_placement",
    "restoring_forces",
    "saturated_share",
    "thrust_allocator",
    "thruster_lag",
    "vehicle_controller",
    "vehicle_loop",
    "vehicle_observer",
    "vehicle_reference",
]

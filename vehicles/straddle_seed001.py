"""The straddle monorail car of seed 001 with single-axle bogies: 15 DOFs on the 3D tyre contact.

A car body and two single-axle bogies (:mod:`vehicles.straddle_car`), each on a six-joint
chain: seed 001's Table 1 lateral, vertical, roll, pitch and yaw of each body, plus a
longitudinal DOF each (the car body's held by the speed servo, the bogies' by their traction
links). Per bogie (:mod:`vehicles.straddle_bogie`): 2 driving tyres on the running surface
(one axle), 4 steering tyres on the side faces at the bogie's CoM height and 2 stabilizing
tyres ``L_z3`` lower. Between the car body and each bogie two hourglass springs at ``+-L_y2``
(vertical ``K_11``, ``C_11`` and lateral ``K_15``, ``C_15``, ``LinearBushingRollPitchYaw``)
and a traction link at the bogie's centre (longitudinal, with a pitch restraint: seed 001 has
no longitudinal DOF and leaves the bogie's pitch free, eq 6 ``I_y2i theta'' = 0``).

For small motion about the static equilibrium on a straight the plant's stiffness and damping
are those of seed 001 eqs 5-12 (relative displacements ``R_i1jn``..``R_i5jn``), plus the
traction link and pitch restraint; ``tests/vehicles/test_straddle_seed001.py`` builds the
paper's matrices by hand and compares them with Drake's linearization. The curve terms of
eqs 5-7 (``V^2 / R`` and ``g`` times the cant) come from the multibody dynamics of the bodies
moving along the canted alignment.

Tyre order: ``bogie1_`` then ``bogie2_`` tyres of :func:`vehicles.straddle_bogie.straddle_tyre_set`
(``drive1_left``, ``drive1_right``, ``steer1_left``, ``steer1_right``, ``steer2_left``,
``steer2_right``, ``stab1_left``, ``stab1_right``).

References
----------
.. [1] Seed 001, secs. 2.1-2.2, Tables 1-2, eqs 5-15.
"""

from __future__ import annotations

from functools import partial
from typing import Any

import numpy as np
from pydrake.multibody.tree import LinearBushingRollPitchYaw
from pydrake.systems.framework import DiagramBuilder

from vbi.track.geometry import Alignment
from vehicles.straddle_bogie import (
    StraddleBogieLayout,
)
from vehicles.straddle_car import CarBodies, StraddleCar
from vehicles.straddle_design import (
    StraddleCarDesign,
    add_designed_car,
    designed_car_modes,
)
from vehicles.straddle_seed001_params import Seed001Parameters
from vehicles.suspended_monorail_bodies import offset_frame
from vehicles.tyre_parameters import driving_tyre_fiala

#: seed 001 Table 1 order of the 15 DOFs (per body: lateral, vertical, roll, pitch, yaw)
BODIES = ("car_body", "bogie1", "bogie2")
MOTIONS = ("y", "z", "roll", "pitch", "yaw")


def bogie_layout(p: Seed001Parameters) -> StraddleBogieLayout:
    """The single-axle bogie of seed 001 (one axle at the CoM, steering tyres at ``+-L_x3``
    at the CoM height, stabilizing tyres over the axle ``L_z3`` below)."""
    return StraddleBogieLayout(
        axle_x_m=(0.0,),
        driving_half_track_m=p.driving_half_track_m,
        driving_radius_m=p.driving_radius_m,
        cg_height_m=p.bogie_cg_height_m,
        steering_x_m=(p.steering_half_wheelbase_m, -p.steering_half_wheelbase_m),
        steering_z_m=0.0,
        steering_radius_m=p.steering_radius_m,
        steering_preload_N=p.steering_preload_N,
        steering_stiffness_N_per_m=p.steering_stiffness_N_per_m,
        stabilizing_x_m=(0.0,),
        stabilizing_z_m=-p.stabilizing_below_cg_m,
        stabilizing_radius_m=p.stabilizing_radius_m,
        stabilizing_preload_N=p.stabilizing_preload_N,
        stabilizing_stiffness_N_per_m=p.stabilizing_stiffness_N_per_m,
        beam_width_m=p.beam_width_m,
    )


def add_hourglass_springs(bodies: CarBodies, p: Seed001Parameters) -> None:
    """Hourglass springs and traction links between the car body and each bogie.

    Per bogie: two ``LinearBushingRollPitchYaw`` at ``(0, +-L_y2, 0)`` of the bogie (its CoM
    height, over the axle) with the force stiffness ``[0, K_15, K_11]`` and damping
    ``[0, C_15, C_11]``, and one at its centre with ``[k_traction, 0, 0]`` and the pitch
    restraint as torque stiffness ``[0, k_pitch, 0]``.
    """
    plant, cb = bodies.plant, bodies.car_body
    lz = -p.car_body_cg_above_springs_m
    ly = p.spring_half_spacing_m
    zero = np.zeros(3)
    k_hg = np.array([0.0, p.spring_lateral_stiffness_N_per_m, p.spring_vertical_stiffness_N_per_m])
    c_hg = np.array([0.0, p.spring_lateral_damping_Ns_per_m, p.spring_vertical_damping_Ns_per_m])
    for bg, dx in zip(bodies.bogies, bodies.design_x_m, strict=True):
        tag = bg.name()
        for side, sl in (("left", 1.0), ("right", -1.0)):
            a = offset_frame(plant, f"{tag}_spring_{side}_on_body", cb, np.array([dx, sl * ly, lz]))
            c = offset_frame(plant, f"{tag}_spring_{side}", bg, np.array([0.0, sl * ly, 0.0]))
            plant.AddForceElement(LinearBushingRollPitchYaw(a, c, zero, zero, k_hg, c_hg))
        a = offset_frame(plant, f"{tag}_traction_on_body", cb, np.array([dx, 0.0, lz]))
        plant.AddForceElement(
            LinearBushingRollPitchYaw(
                a,
                bg.body_frame(),
                np.array([0.0, p.bogie_pitch_stiffness_Nm_per_rad, 0.0]),
                np.array([0.0, p.bogie_pitch_damping_Nms_per_rad, 0.0]),
                np.array([p.traction_stiffness_N_per_m, 0.0, 0.0]),
                np.array([p.traction_damping_Ns_per_m, 0.0, 0.0]),
            )
        )


def design(p: Seed001Parameters) -> StraddleCarDesign:
    """The car of ``p`` in the shared builder's terms (:mod:`vehicles.straddle_design`)."""
    return StraddleCarDesign(
        name="seed001",
        params=p,
        car_body_mass_kg=p.car_body_mass_kg,
        car_body_inertia_kg_m2=p.car_body_inertia_kg_m2,
        car_body_cg_height_m=p.car_body_cg_height_m,
        bogie_mass_kg=p.bogie_mass_kg,
        bogie_inertia_kg_m2=p.bogie_inertia_kg_m2,
        bogie_cg_height_m=p.bogie_cg_height_m,
        bogie_half_distance_m=p.bogie_half_distance_m,
        total_mass_kg=p.total_mass_kg,
        spring_vertical_stiffness_N_per_m=p.spring_vertical_stiffness_N_per_m,
        driving_stiffness_N_per_m=p.driving_radial_stiffness_N_per_m,
        driving_damping_Ns_per_m=p.driving_radial_damping_Ns_per_m,
        steering_damping_Ns_per_m=p.steering_damping_Ns_per_m,
        stabilizing_damping_Ns_per_m=p.stabilizing_damping_Ns_per_m,
        floor_offset_m=-p.floor_below_cg_m,
        layout=bogie_layout(p),
        fiala=driving_tyre_fiala(p, "Seed001Parameters (estimates)"),
        driving_tyre_static_load_N=p.driving_tyre_static_load_N,
        add_suspension=partial(add_hourglass_springs, p=p),
    )


def add_seed001_car(
    builder: DiagramBuilder,
    alignment: Alignment,
    params: Seed001Parameters | None = None,
    *,
    tyre_model: str = "linear",
    **kw: Any,
) -> StraddleCar:
    """Add the seed 001 car and its tyre contact to ``builder``.

    :func:`vehicles.straddle_design.add_designed_car` of :func:`design` (``params`` default
    ``Seed001Parameters()``), with its keywords (``speed_mps``, ``start_m``,
    ``radial_stiffness_N_per_m``, ``irregularity``, ``gravity_mps2``, ``servo_frequency_hz``,
    ``reference_height_m``, ``driving_slip``). ``tyre_model``: ``"linear"`` (seed 001 eq 13:
    constant radial stiffness, linear slip forces; radial stiffness C1-C3: 1.2e6, 2.4e6, 3.6e6
    N/m), ``"fiala"`` or ``"iwtcm"``.
    """
    p = params or Seed001Parameters()
    return add_designed_car(builder, alignment, design(p), tyre_model=tyre_model, **kw)


def dof_indices(car: StraddleCar) -> np.ndarray:
    """Velocity indices of seed 001's 15 DOFs in Table 1 order (:data:`BODIES` x
    ``MOTIONS``): the chains' joints Y, Z, roll, pitch, yaw of each body."""
    pick = (1, 2, 4, 5, 3)  # chain order X, Y, Z, yaw, roll, pitch
    chains = [car.bodies.car_body_joints, *car.bodies.bogie_joints]
    return np.array([chains[b][j].velocity_start() for b in range(3) for j in pick])


def mode_table(
    params: Seed001Parameters | None = None,
    *,
    radial_stiffness_N_per_m: float | None = None,
    gravity_mps2: float = 9.81,
    max_frequency_hz: float = 25.0,
):
    """Natural modes of the car at its static equilibrium on a straight rigid track, with its
    default ``"linear"`` tyres (:func:`vehicles.straddle_design.designed_car_modes`): one row
    per mode with its frequency [Hz], modal damping ratio and description."""
    return designed_car_modes(
        design(params or Seed001Parameters()),
        tyre_model="linear",
        radial_stiffness_N_per_m=radial_stiffness_N_per_m,
        gravity_mps2=gravity_mps2,
        max_frequency_hz=max_frequency_hz,
    )

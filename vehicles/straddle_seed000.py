"""Seed 000's straddle car with double-axle bogies (Chongqing type) on the 3D tyre contact.

A car body and two double-axle bogies (:mod:`vehicles.straddle_car`), each on a six-joint
chain (longitudinal, lateral, vertical, yaw, roll, pitch). Per bogie
(:mod:`vehicles.straddle_bogie`): four driving tyres on the running surface (two axles at
``+-s_D``, a left and a right tyre at ``+-l_D`` each; radial ``K_D``, ``C_D``, side forces of
the package's FIALA law: seed 000 eqs 15-21), four guide tyres on the side faces at ``+-s_G``,
``h_G`` above the bogie CoM, and two stabilizing tyres ``h_S`` below it over the bogie centre
(linear radial laws: eq 22's radial deformations, the ``K_G Dz + C_G Dz'`` of eq 21). Between
the car body and each bogie (seed 000 eqs 13, 24, 25):

* two air springs at ``(0, +-l_S, h_Sb)`` of the bogie (``LinearBushingRollPitchYaw``:
  vertical ``K_S``, ``C_S``; lateral ``K_Sy``, ``C_Sy``; longitudinal a shear stiffness of
  its own and ``C_Sy``);
* two lateral shock absorbers at ``(0, +-l_V, h_V)``: lateral damping ``C_V cos a`` and
  vertical ``C_V sin a`` (as eqs 13 and 24 write the inclined damper);
* a traction link at the bogie CoM (longitudinal; seed 000 leaves the longitudinal equations
  out, eq 25's text).

In the vertical plane (bounce and pitch of the three bodies) the car is the vertical model of
:mod:`vehicles.straddle_seed000_vertical` with the same parameters
(:class:`~vehicles.straddle_seed000_params.Seed000Parameters` shares them):
``tests/vehicles/test_straddle_seed000.py`` compares the two mode tables, and
``tests/vehicles/test_straddle_seed000_linear.py`` Drake's linearization with the elements of
seed 000 eqs 13-25.

Tyre order: ``bogie1_`` then ``bogie2_`` tyres of :func:`vehicles.straddle_bogie.straddle_tyre_set`
(``drive1_left``, ``drive1_right``, ``drive2_left``, ``drive2_right``, ``steer1_*``,
``steer2_*`` (the guide tyres), ``stab1_*``).

References
----------
.. [000] Y. Jiang et al., Simplified and relatively precise back-calculation method for the
   pavement excitation of the monorail, Int. J. Pavement Eng. (2019), sec. 3, eqs 13-25,
   Table 1, Figures 2-3.
"""

from __future__ import annotations

import math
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
    designed_car_at_rest,
    designed_car_modes,
)
from vehicles.straddle_seed000_params import Seed000Parameters
from vehicles.suspended_monorail_bodies import offset_frame
from vehicles.tyre_parameters import driving_tyre_fiala

BODIES = ("car_body", "bogie1", "bogie2")


def bogie_layout(p: Seed000Parameters) -> StraddleBogieLayout:
    """The double-axle bogie of seed 000 (axles at ``+-s_D``, guide tyres at ``+-s_G`` and
    ``h_G`` above the CoM, stabilizing tyres at the centre ``h_S`` below it)."""
    return StraddleBogieLayout(
        axle_x_m=(p.half_wheelbase_m, -p.half_wheelbase_m),
        driving_half_track_m=p.driving_half_track_m,
        driving_radius_m=p.driving_radius_m,
        cg_height_m=p.bogie_cg_height_m,
        steering_x_m=(p.guide_half_wheelbase_m, -p.guide_half_wheelbase_m),
        steering_z_m=p.guide_above_bogie_m,
        steering_radius_m=p.guide_radius_m,
        steering_preload_N=p.guide_preload_N,
        steering_stiffness_N_per_m=p.guide_stiffness_N_per_m,
        stabilizing_x_m=(0.0,),
        stabilizing_z_m=-p.stabilizing_below_bogie_m,
        stabilizing_radius_m=p.stabilizing_radius_m,
        stabilizing_preload_N=p.stabilizing_preload_N,
        stabilizing_stiffness_N_per_m=p.stabilizing_stiffness_N_per_m,
        beam_width_m=p.beam_width_m,
    )


def add_suspension(bodies: CarBodies, p: Seed000Parameters) -> None:
    """Air springs, lateral shock absorbers and traction links between body and bogies.

    Every element is a ``LinearBushingRollPitchYaw`` between two frames that coincide at the
    design pose (one on the car body, one on the bogie), so that its linear part is the
    relative displacement of seed 000's eqs 13, 24, 25 at that point.
    """
    plant, cb = bodies.plant, bodies.car_body
    zero = np.zeros(3)
    dz_body = p.bogie_cg_height_m - p.body_cg_height_m  # bogie CoM relative to the body CoM
    ks, ky = p.air_spring_stiffness_N_per_m, p.air_spring_lateral_stiffness_N_per_m
    kx = p.air_spring_longitudinal_stiffness_N_per_m
    cs, ch = p.air_spring_damping_Ns_per_m, p.air_spring_lateral_damping_Ns_per_m
    cv, a = p.lateral_damper_damping_Ns_per_m, p.lateral_damper_angle_rad
    elements = (
        # tag, (lateral half span, height above the bogie CoM), stiffness, damping
        ("air_spring", p.air_spring_half_span_m, p.air_spring_above_bogie_m,
         np.array([kx, ky, ks]), np.array([ch, ch, cs])),
        ("damper", p.lateral_damper_half_span_m, p.lateral_damper_above_bogie_m,
         zero, np.array([0.0, cv * math.cos(a), cv * math.sin(a)])),
    )  # fmt: skip
    for bg, dx in zip(bodies.bogies, bodies.design_x_m, strict=True):
        tag = bg.name()
        for name, ly, h, k, c in elements:
            for side, sl in (("left", 1.0), ("right", -1.0)):
                at = np.array([0.0, sl * ly, h])
                fa = offset_frame(plant, f"{tag}_{name}_{side}_on_body", cb, at + [dx, 0, dz_body])
                fc = offset_frame(plant, f"{tag}_{name}_{side}", bg, at)
                plant.AddForceElement(LinearBushingRollPitchYaw(fa, fc, zero, zero, k, c))
        fa = offset_frame(plant, f"{tag}_traction_on_body", cb, np.array([dx, 0.0, dz_body]))
        plant.AddForceElement(
            LinearBushingRollPitchYaw(
                fa,
                bg.body_frame(),
                zero,
                zero,
                np.array([p.traction_stiffness_N_per_m, 0.0, 0.0]),
                np.array([p.traction_damping_Ns_per_m, 0.0, 0.0]),
            )
        )


def design(p: Seed000Parameters) -> StraddleCarDesign:
    """The car of ``p`` in the shared builder's terms (:mod:`vehicles.straddle_design`)."""
    return StraddleCarDesign(
        name="seed000",
        params=p,
        car_body_mass_kg=p.body_mass_kg,
        car_body_inertia_kg_m2=p.body_inertia_kg_m2,
        car_body_cg_height_m=p.body_cg_height_m,
        bogie_mass_kg=p.bogie_mass_kg,
        bogie_inertia_kg_m2=p.bogie_inertia_kg_m2,
        bogie_cg_height_m=p.bogie_cg_height_m,
        bogie_half_distance_m=p.half_bogie_distance_m,
        total_mass_kg=p.total_mass_kg,
        spring_vertical_stiffness_N_per_m=p.air_spring_stiffness_N_per_m,
        driving_stiffness_N_per_m=p.tyre_stiffness_N_per_m,
        driving_damping_Ns_per_m=p.tyre_damping_Ns_per_m,
        steering_damping_Ns_per_m=p.guide_damping_Ns_per_m,
        stabilizing_damping_Ns_per_m=p.stabilizing_damping_Ns_per_m,
        floor_offset_m=p.floor_height_m - p.body_cg_height_m,
        layout=bogie_layout(p),
        fiala=driving_tyre_fiala(p, "Seed000Parameters (estimates)"),
        driving_tyre_static_load_N=p.driving_tyre_static_load_N,
        add_suspension=partial(add_suspension, p=p),
    )


def add_seed000_car(
    builder: DiagramBuilder,
    alignment: Alignment,
    params: Seed000Parameters | None = None,
    *,
    tyre_model: str = "fiala",
    **kw: Any,
) -> StraddleCar:
    """Add the seed 000 car and its tyre contact to ``builder``.

    :func:`vehicles.straddle_design.add_designed_car` of :func:`design` (``params`` default
    ``Seed000Parameters()``), with its keywords (``speed_mps``, ``start_m``,
    ``radial_stiffness_N_per_m``, ``irregularity``, ``gravity_mps2``, ``servo_frequency_hz``,
    ``reference_height_m``, ``driving_slip``). ``tyre_model``: ``"fiala"`` (constant radial
    stiffness ``K_D``, FIALA side forces as seed 000 eqs 15-21), ``"linear"`` or ``"iwtcm"``.
    """
    p = params or Seed000Parameters()
    return add_designed_car(builder, alignment, design(p), tyre_model=tyre_model, **kw)


def equilibrium_car(
    params: Seed000Parameters | None = None,
    *,
    radial_stiffness_N_per_m: float | None = None,
    gravity_mps2: float = 9.81,
    driving_slip: bool = False,
):
    """The car at rest at its static equilibrium on a straight rigid track (200 m, the car
    body at 100 m): ``(car, diagram, root_context)``
    (:func:`vehicles.straddle_design.designed_car_at_rest`)."""
    return designed_car_at_rest(
        design(params or Seed000Parameters()),
        tyre_model="fiala",
        radial_stiffness_N_per_m=radial_stiffness_N_per_m,
        gravity_mps2=gravity_mps2,
        driving_slip=driving_slip,
    )


def mode_table(
    params: Seed000Parameters | None = None,
    *,
    radial_stiffness_N_per_m: float | None = None,
    gravity_mps2: float = 9.81,
    max_frequency_hz: float = 25.0,
):
    """Natural modes of the car at its static equilibrium on a straight rigid track, with its
    default ``"fiala"`` tyres (:func:`vehicles.straddle_design.designed_car_modes`): one row
    per mode with its frequency [Hz], modal damping ratio and description."""
    return designed_car_modes(
        design(params or Seed000Parameters()),
        tyre_model="fiala",
        radial_stiffness_N_per_m=radial_stiffness_N_per_m,
        gravity_mps2=gravity_mps2,
        max_frequency_hz=max_frequency_hz,
    )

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

import numpy as np
from pydrake.multibody.tree import LinearBushingRollPitchYaw
from pydrake.systems.framework import DiagramBuilder

from vbi.contact.fiala import FialaParameters
from vbi.track.geometry import Alignment, Straight
from vehicles import modes
from vehicles.straddle_bogie import (
    StraddleBogieLayout,
    stack_tyre_sets,
    straddle_tyre_laws,
    straddle_tyre_set,
)
from vehicles.straddle_car import CarBodies, StraddleCar, add_straddle_car, car_plant
from vehicles.straddle_seed000_params import Seed000Parameters
from vehicles.suspended_monorail_bodies import offset_frame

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


def fiala_parameters(p: Seed000Parameters) -> FialaParameters:
    """FIALA parameters of the driving tyres (seed 000 eqs 15-21: ``mu``, ``K_Dy``)."""
    return FialaParameters(
        cx=p.longitudinal_slip_stiffness_N,
        cy=p.cornering_stiffness_N_per_rad,
        mu0=p.friction_static,
        mu1=p.friction_sliding,
        Rt=p.toroidal_radius_m,
        unloaded_radius=p.driving_radius_m,
        Crr=0.0,
        source="Seed000Parameters (estimates)",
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


def car_bodies(
    p: Seed000Parameters, gravity_mps2: float = 9.81, driving_stiffness_N_per_m=None
) -> CarBodies:
    """The plant (not finalized) of the car body, the two bogies and the suspension, with the
    static sags of the bodies for the Newton start."""
    sb = p.half_bogie_distance_m
    bodies = car_plant(
        car_body_mass_kg=p.body_mass_kg,
        car_body_inertia_kg_m2=p.body_inertia_kg_m2,
        car_body_height_m=p.body_cg_height_m,
        bogie_mass_kg=p.bogie_mass_kg,
        bogie_inertia_kg_m2=p.bogie_inertia_kg_m2,
        bogie_height_m=p.bogie_cg_height_m,
        bogie_x_m=(sb, -sb),
        gravity_mps2=gravity_mps2,
    )
    add_suspension(bodies, p)
    k = driving_stiffness_N_per_m or p.tyre_stiffness_N_per_m
    tyre = p.driving_tyre_static_load_N(gravity_mps2) / k
    spring = p.body_mass_kg * gravity_mps2 / (4.0 * p.air_spring_stiffness_N_per_m)
    bodies.sag_m = {"car_body": tyre + spring, **{b.name(): tyre for b in bodies.bogies}}
    return bodies


def add_seed000_car(
    builder: DiagramBuilder,
    alignment: Alignment,
    params: Seed000Parameters | None = None,
    *,
    speed_mps: float,
    start_m: float,
    tyre_model: str = "fiala",
    radial_stiffness_N_per_m: float | None = None,
    irregularity=None,
    gravity_mps2: float = 9.81,
    servo_frequency_hz: float = 1.0,
    reference_height_m: float = 0.0,
    driving_slip: bool = True,
) -> StraddleCar:
    """Add seed 000's car and its tyre contact to ``builder``.

    Parameters
    ----------
    builder : DiagramBuilder
    alignment : Alignment
        Track-beam centreline on the running surface (with cant).
    params : Seed000Parameters, optional
    speed_mps : float
        Prescribed forward speed [m/s] of the car body.
    start_m : float
        Arc length of the car body's CoM at ``t = 0`` [m].
    tyre_model : str
        ``"fiala"`` (default: constant radial stiffness ``K_D``, FIALA side forces as seed 000
        eqs 15-21), ``"linear"`` or ``"iwtcm"`` (:func:`vehicles.straddle_bogie.
        straddle_tyre_laws`).
    radial_stiffness_N_per_m : float, optional
        Driving-tyre radial stiffness [N/m] (default ``params.tyre_stiffness_N_per_m``).
    irregularity : TrackIrregularity, optional
        Running-surface (vertical, left/right) and side-face (lateral) profiles.
    gravity_mps2 : float
    servo_frequency_hz : float
        Speed servo on the car body, with the car's total mass [Hz].
    reference_height_m : float
        Height of the bridge's modal reference line above the running surface [m].
    driving_slip : bool
        ``False``: no slip forces on the driving tyres (radial only).
    """
    p = params or Seed000Parameters()
    k = radial_stiffness_N_per_m or p.tyre_stiffness_N_per_m
    bodies = car_bodies(p, gravity_mps2, k)
    layout = bogie_layout(p)
    tyres = stack_tyre_sets(
        [
            straddle_tyre_set(layout, carrier=i, prefix=f"bogie{i + 1}_", slip=driving_slip)
            for i in range(2)
        ]
    )
    laws = straddle_tyre_laws(
        tyres,
        layout,
        tyre_model=tyre_model,
        driving_stiffness_N_per_m=k,
        driving_damping_Ns_per_m=p.tyre_damping_Ns_per_m,
        steering_damping_Ns_per_m=p.guide_damping_Ns_per_m,
        stabilizing_damping_Ns_per_m=p.stabilizing_damping_Ns_per_m,
        fiala=fiala_parameters(p),
    )
    return add_straddle_car(
        builder,
        bodies,
        alignment,
        tyres,
        laws,
        mass_kg=p.total_mass_kg,
        speed_mps=speed_mps,
        start_m=start_m,
        tyre_model=tyre_model,
        irregularity=irregularity,
        gravity_mps2=gravity_mps2,
        servo_frequency_hz=servo_frequency_hz,
        reference_height_m=reference_height_m,
        floor_offset_m=p.floor_height_m - p.body_cg_height_m,
        name="seed000",
        params=p,
    )


def equilibrium_car(
    params: Seed000Parameters | None = None,
    *,
    radial_stiffness_N_per_m: float | None = None,
    gravity_mps2: float = 9.81,
    driving_slip: bool = False,
):
    """The car at rest at its static equilibrium on a straight rigid track (200 m, the car
    body at 100 m): ``(car, diagram, root_context)``."""
    al = Alignment([Straight(200.0)], start_xyz_m=(-100.0, 0.0, 0.0))
    b = DiagramBuilder()
    car = add_seed000_car(
        b,
        al,
        params,
        speed_mps=0.0,
        start_m=100.0,
        radial_stiffness_N_per_m=radial_stiffness_N_per_m,
        gravity_mps2=gravity_mps2,
        driving_slip=driving_slip,
    )
    d = b.Build()
    ctx = d.CreateDefaultContext()
    car.set_pose_on_track(ctx)
    car.static_equilibrium(d, ctx)
    return car, d, ctx


def mode_table(
    params: Seed000Parameters | None = None,
    *,
    radial_stiffness_N_per_m: float | None = None,
    gravity_mps2: float = 9.81,
    max_frequency_hz: float = 25.0,
):
    """Natural modes of the car at its static equilibrium on a straight rigid track.

    :func:`vehicles.modes.linearize` (Drake's linearization with the tyres' tangents, no slip
    forces) and :func:`vehicles.modes.vehicle_modes`: one row per mode with its frequency [Hz],
    modal damping ratio and description.
    """
    car, _, ctx = equilibrium_car(
        params, radial_stiffness_N_per_m=radial_stiffness_N_per_m, gravity_mps2=gravity_mps2
    )
    return modes.vehicle_modes(modes.linearize(car, ctx), max_frequency_hz=max_frequency_hz)

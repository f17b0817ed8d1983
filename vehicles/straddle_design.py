"""A straddle car from one parameter set: bodies, suspension, tyres, contact, rest and modes.

Each straddle vehicle (seed 000's double-axle car, seed 001's single-axle car) names its
parameters in its own paper's terms; :class:`StraddleCarDesign` is what the shared builder
needs of them, and the vehicle's module fills one (``design(params)``) with its bogie layout
(:class:`~vehicles.straddle_bogie.StraddleBogieLayout`), its FIALA parameters and the function
that adds its suspension between car body and bogies. Then

- :func:`design_bodies`: the car body and the two bogies on six-joint chains
  (:func:`vehicles.straddle_car.car_plant`) with the suspension and the static sags (tyre
  deflection under the static tyre load, plus the secondary springs' under the car body);
- :func:`add_designed_car`: the tyres of both bogies, their laws and the contact, in a
  Diagram (:func:`vehicles.straddle_car.add_straddle_car`);
- :func:`designed_car_at_rest` and :func:`designed_car_modes`: the car at its static
  equilibrium on a straight rigid track, and its natural modes there
  (:func:`vehicles.modes.linearize`, :func:`vehicles.modes.vehicle_modes`).

References
----------
.. [000] Y. Jiang et al., Int. J. Pavement Eng. (2019), sec. 3, eqs 13-25.
.. [001] Seed 001, sec. 2.1, Fig. 2, eq 13 (the static tyre loads).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import pandas as pd
from pydrake.systems.framework import Context, Diagram, DiagramBuilder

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

__all__ = [
    "StraddleCarDesign",
    "add_designed_car",
    "design_bodies",
    "designed_car_at_rest",
    "designed_car_modes",
]


@dataclass(frozen=True)
class StraddleCarDesign:
    """One straddle car's parameters in the shared builder's terms (SI units).

    Attributes
    ----------
    name : str
        Prefix of the Diagram's systems (``"seed000"``).
    params : object
        The vehicle's own parameter set (kept on the :class:`StraddleCar`).
    car_body_mass_kg, bogie_mass_kg : float
        Masses [kg].
    car_body_inertia_kg_m2, bogie_inertia_kg_m2 : sequence of float
        Principal moments ``(I_xx, I_yy, I_zz)`` about the CoM [kg m^2].
    car_body_cg_height_m, bogie_cg_height_m : float
        Design heights of the CoMs above the running surface [m].
    bogie_half_distance_m : float
        Bogies at ``+-`` this from the car body's CoM [m].
    total_mass_kg : float
        Car body and bogies [kg] (the speed servo's mass).
    spring_vertical_stiffness_N_per_m : float
        Vertical stiffness of each of the four secondary springs [N/m] (the car body's sag).
    driving_stiffness_N_per_m, driving_damping_Ns_per_m : float
        Radial stiffness [N/m] and damping [N s/m] of a driving tyre.
    steering_damping_Ns_per_m, stabilizing_damping_Ns_per_m : float
        Radial damping of the guide (steering) and stabilizing tyres [N s/m].
    floor_offset_m : float
        Height of the floor relative to the car-body CoM [m] (negative below).
    layout : StraddleBogieLayout
        Where the tyres of one bogie are.
    fiala : FialaParameters
        Side forces of the driving tyres.
    driving_tyre_static_load_N : callable
        Gravity [m/s^2] to the static load of one driving tyre [N].
    add_suspension : callable
        Adds the suspension elements between car body and bogies to :class:`CarBodies`.
    """

    name: str
    params: object
    car_body_mass_kg: float
    car_body_inertia_kg_m2: tuple[float, float, float]
    car_body_cg_height_m: float
    bogie_mass_kg: float
    bogie_inertia_kg_m2: tuple[float, float, float]
    bogie_cg_height_m: float
    bogie_half_distance_m: float
    total_mass_kg: float
    spring_vertical_stiffness_N_per_m: float
    driving_stiffness_N_per_m: float
    driving_damping_Ns_per_m: float
    steering_damping_Ns_per_m: float
    stabilizing_damping_Ns_per_m: float
    floor_offset_m: float
    layout: StraddleBogieLayout
    fiala: FialaParameters
    driving_tyre_static_load_N: Callable[[float], float]
    add_suspension: Callable[[CarBodies], None]


def design_bodies(
    d: StraddleCarDesign,
    gravity_mps2: float = 9.81,
    driving_stiffness_N_per_m: float | None = None,
) -> CarBodies:
    """The plant (not finalized) of the car body, the two bogies and the suspension, with the
    static sags for the Newton start: a bogie sinks by its tyres' deflection ``W / k`` under
    the static tyre load ``W``, the car body by that plus ``m_body g / (4 k_s)`` on its four
    secondary springs."""
    sb = d.bogie_half_distance_m
    bodies = car_plant(
        car_body_mass_kg=d.car_body_mass_kg,
        car_body_inertia_kg_m2=d.car_body_inertia_kg_m2,
        car_body_height_m=d.car_body_cg_height_m,
        bogie_mass_kg=d.bogie_mass_kg,
        bogie_inertia_kg_m2=d.bogie_inertia_kg_m2,
        bogie_height_m=d.bogie_cg_height_m,
        bogie_x_m=(sb, -sb),
        gravity_mps2=gravity_mps2,
    )
    d.add_suspension(bodies)
    k = driving_stiffness_N_per_m or d.driving_stiffness_N_per_m
    tyre = d.driving_tyre_static_load_N(gravity_mps2) / k
    spring = d.car_body_mass_kg * gravity_mps2 / (4.0 * d.spring_vertical_stiffness_N_per_m)
    bodies.sag_m = {"car_body": tyre + spring, **{b.name(): tyre for b in bodies.bogies}}
    return bodies


def add_designed_car(
    builder: DiagramBuilder,
    alignment: Alignment,
    d: StraddleCarDesign,
    *,
    speed_mps: float,
    start_m: float,
    tyre_model: str,
    radial_stiffness_N_per_m: float | None = None,
    irregularity=None,
    gravity_mps2: float = 9.81,
    servo_frequency_hz: float = 1.0,
    reference_height_m: float = 0.0,
    driving_slip: bool = True,
) -> StraddleCar:
    """Add the car of ``d`` and its tyre contact to ``builder``.

    Parameters
    ----------
    builder : DiagramBuilder
    alignment : Alignment
        Track-beam centreline on the running surface (with cant).
    d : StraddleCarDesign
    speed_mps : float
        Prescribed forward speed [m/s] of the car body.
    start_m : float
        Arc length of the car body's CoM at ``t = 0`` [m].
    tyre_model : str
        ``"linear"``, ``"fiala"`` or ``"iwtcm"`` (
        :func:`vehicles.straddle_bogie.straddle_tyre_laws`).
    radial_stiffness_N_per_m : float, optional
        Driving-tyre radial stiffness [N/m] (default ``d.driving_stiffness_N_per_m``).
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
    k = radial_stiffness_N_per_m or d.driving_stiffness_N_per_m
    bodies = design_bodies(d, gravity_mps2, k)
    tyres = stack_tyre_sets(
        [
            straddle_tyre_set(d.layout, carrier=i, prefix=f"bogie{i + 1}_", slip=driving_slip)
            for i in range(2)
        ]
    )
    laws = straddle_tyre_laws(
        tyres,
        d.layout,
        tyre_model=tyre_model,
        driving_stiffness_N_per_m=k,
        driving_damping_Ns_per_m=d.driving_damping_Ns_per_m,
        steering_damping_Ns_per_m=d.steering_damping_Ns_per_m,
        stabilizing_damping_Ns_per_m=d.stabilizing_damping_Ns_per_m,
        fiala=d.fiala,
    )
    return add_straddle_car(
        builder,
        bodies,
        alignment,
        tyres,
        laws,
        mass_kg=d.total_mass_kg,
        speed_mps=speed_mps,
        start_m=start_m,
        tyre_model=tyre_model,
        irregularity=irregularity,
        gravity_mps2=gravity_mps2,
        servo_frequency_hz=servo_frequency_hz,
        reference_height_m=reference_height_m,
        floor_offset_m=d.floor_offset_m,
        name=d.name,
        params=d.params,
    )


def designed_car_at_rest(
    d: StraddleCarDesign,
    *,
    tyre_model: str,
    radial_stiffness_N_per_m: float | None = None,
    gravity_mps2: float = 9.81,
    driving_slip: bool = False,
) -> tuple[StraddleCar, Diagram, Context]:
    """The car at rest at its static equilibrium on a straight rigid track (200 m, the car
    body at 100 m): ``(car, diagram, root_context)``."""
    al = Alignment([Straight(200.0)], start_xyz_m=(-100.0, 0.0, 0.0))
    b = DiagramBuilder()
    car = add_designed_car(
        b,
        al,
        d,
        speed_mps=0.0,
        start_m=100.0,
        tyre_model=tyre_model,
        radial_stiffness_N_per_m=radial_stiffness_N_per_m,
        gravity_mps2=gravity_mps2,
        driving_slip=driving_slip,
    )
    diagram = b.Build()
    ctx = diagram.CreateDefaultContext()
    car.set_pose_on_track(ctx)
    car.static_equilibrium(diagram, ctx)
    return car, diagram, ctx


def designed_car_modes(
    d: StraddleCarDesign,
    *,
    tyre_model: str,
    radial_stiffness_N_per_m: float | None = None,
    gravity_mps2: float = 9.81,
    max_frequency_hz: float = 25.0,
) -> pd.DataFrame:
    """Natural modes of the car at its static equilibrium on a straight rigid track.

    :func:`vehicles.modes.linearize` (Drake's linearization of the plant with the tyres'
    tangents, no slip forces) and :func:`vehicles.modes.vehicle_modes`: one row per mode with
    its frequency [Hz], modal damping ratio and description.
    """
    car, _, ctx = designed_car_at_rest(
        d,
        tyre_model=tyre_model,
        radial_stiffness_N_per_m=radial_stiffness_N_per_m,
        gravity_mps2=gravity_mps2,
    )
    return modes.vehicle_modes(modes.linearize(car, ctx), max_frequency_hz=max_frequency_hz)

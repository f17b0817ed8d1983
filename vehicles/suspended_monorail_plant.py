"""The suspended monorail train's ``MultibodyPlant`` (:mod:`vehicles.suspended_monorail`).

:func:`build_train_plant` adds, car by car, the car body on a six-joint chain from the world,
and per end the bogie (six joints from the world), the bolster on its air springs
(:mod:`vehicles.suspended_monorail_suspension`), the hanging beam on the centre pin, the
traction rod and the four-link suspension (:mod:`vehicles.suspended_monorail_four_link`);
then the couplers between the cars.

* **Bogies** hang from the world on six joints (prismatic X, Y, Z; revolute yaw, roll, pitch,
  as :mod:`vehicles.bogie3d`) and carry the tyres of
  :mod:`vehicles.suspended_monorail_tyres`.
* **Centre pin**: the hanging beam turns on the bolster about the vertical axis, one revolute
  joint (seed 003: "only one rotational freedom around the Z-axis between them"), with the
  slewing bearing's friction as a small viscous damping.

References
----------
.. [1] Seed 003, sec. 2.1 (vehicle components, 42 DOF per car in UM), sec. 5.2 (recommended
   suspension values).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import RevoluteJoint, RigidBody

from vbi.config import ScenarioError
from vehicles.suspended_monorail_bodies import diagonal_inertia, offset_frame, six_joint_chain
from vehicles.suspended_monorail_four_link import (
    HANGER_MODELS,
    add_four_link,
    hanger_pivots,
    with_lumped_masses,
)
from vehicles.suspended_monorail_layout import ENDS, CarHandles, TrainLayout
from vehicles.suspended_monorail_params import LOAD_CASES, SMSParameters
from vehicles.suspended_monorail_suspension import (
    add_bolster_on_air_springs,
    add_coupler,
    add_traction_rod,
    bolster_joint_springs,
)


def _add_car_end(
    plant: MultibodyPlant,
    p: SMSParameters,
    car: CarHandles,
    prefix: str,
    xe: float,
    xc: float,
    z_cb: float,
    air: list[tuple[float, float, float]],
    note: Callable[[RigidBody, str, float, float], None],
    hangers: str = "bodies",
) -> None:
    """Bogie, bolster, hanging beam, centre pin, traction rod and hangers of one car end.

    ``prefix`` names the end (``car{c}_{front|rear}``), ``xe`` is its design position and
    ``xc`` the car body's [m]; ``note(body, kind, x, z)`` records a body's design position.
    Appends the handles to ``car``.
    """
    z_bg, z_bl, z_hb = p.bogie_cg_height_m, p.bolster_cg_height_m, p.hanging_beam_cg_height_m
    z_pin = p.centre_pin_height_m
    bg, bg_joints = six_joint_chain(
        plant,
        f"{prefix}_bogie",
        plant.world_frame(),
        diagonal_inertia(
            p.bogie_mass_kg,
            (
                p.bogie_roll_inertia_kg_m2,
                p.bogie_pitch_inertia_kg_m2,
                p.bogie_yaw_inertia_kg_m2,
            ),
        ),
    )
    note(bg, "bogie", xe, z_bg)
    bl, bl_joints = add_bolster_on_air_springs(plant, p, prefix, bg, air)
    note(bl, "bolster", xe, z_bl)
    hb_inertia = diagonal_inertia(p.hanging_beam_mass_kg, p.hanging_beam_inertia_kg_m2)
    if hangers == "massless":  # half of each hanger at its top pivot
        tops = [top - [xe, 0.0, z_hb] for _, top, _ in hanger_pivots(p, xe)]
        hb_inertia = with_lumped_masses(hb_inertia, 0.5 * p.hanger_mass_kg, tops)
    hb = plant.AddRigidBody(f"{prefix}_hanging_beam", hb_inertia)
    pin = plant.AddJoint(
        RevoluteJoint(
            f"{prefix}_centre_pin",
            offset_frame(plant, f"{prefix}_pin_on_bolster", bl, np.array([0.0, 0.0, z_pin - z_bl])),
            offset_frame(plant, f"{prefix}_pin_on_beam", hb, np.array([0.0, 0.0, z_pin - z_hb])),
            [0.0, 0.0, 1.0],
            p.centre_pin_damping_Nms_per_rad,
        )
    )
    note(hb, "hanging_beam", xe, z_hb)
    add_traction_rod(plant, p, bg, hb)
    hanger_bodies, hanger_joints = add_four_link(
        plant, p, prefix, hb, z_hb, xe, car.car_body, xc, z_cb, hangers=hangers
    )
    for h in hanger_bodies:
        note(h, "hanger", xe, 0.5 * (p.four_link_top_height_m + p.four_link_bottom_height_m))
    car.bogies.append(bg)
    car.bogie_joints.append(bg_joints)
    car.bolsters.append(bl)
    car.bolster_joints.append(bl_joints)
    car.hanging_beams.append(hb)
    car.centre_pins.append(pin)
    car.hangers.append(hanger_bodies)
    car.hanger_joints.append(hanger_joints)


def build_train_plant(
    p: SMSParameters | None = None,
    *,
    n_cars: int = 2,
    load: str = "normal",
    gravity_mps2: float = 9.81,
    hangers: str = "bodies",
) -> tuple[MultibodyPlant, TrainLayout]:
    """Continuous-time plant of ``n_cars`` coupled SMS cars (:mod:`vehicles.suspended_monorail`).

    All joint positions are zero at the design position with unloaded tyres, except the
    floating chains (world poses, set by
    :meth:`~vehicles.suspended_monorail_initial_state.TrainInitialState.set_pose_on_track`).
    The vertical air springs are levelled: their nominal length carries the static load of the
    ``load`` case at zero joint position. ``hangers`` is one of
    :data:`~vehicles.suspended_monorail_four_link.HANGER_MODELS` (rigid bodies on pins, 40 DOF
    per car; or massless, 32 DOF per car, their mass lumped on the hanging beams and the car
    body).
    """
    p = p or SMSParameters()
    if load not in LOAD_CASES:
        raise ScenarioError(f"vehicle.load = {load!r} is not allowed: use {LOAD_CASES}")
    if int(n_cars) != n_cars or n_cars < 1:
        raise ScenarioError(f"vehicle.n_cars = {n_cars!r} must be an integer >= 1")
    if hangers not in HANGER_MODELS:
        raise ScenarioError(
            f"vehicle.parameters.hangers = {hangers!r} is not allowed: use one of {HANGER_MODELS}"
        )
    plant = MultibodyPlant(0.0)
    world = plant.world_frame()
    m_cb, z_cb, i_cb = p.car_body(load)
    air, nominal_z = bolster_joint_springs(p, load, gravity_mps2)
    cars, design_x, design_z, kinds, car_of = [], {}, {}, {}, {}

    def note(c, body, kind, x, z):
        design_x[body.name()], design_z[body.name()] = x, z
        kinds[body.name()], car_of[body.name()] = kind, c

    for c in range(n_cars):
        xc = -c * p.car_spacing_m
        tag = f"car{c + 1}"
        cb_inertia = diagonal_inertia(m_cb, i_cb)
        if hangers == "massless":  # half of each hanger at its roof pin
            roofs = [
                bot - [xc, 0.0, z_cb]
                for sx in (1.0, -1.0)
                for _, _, bot in hanger_pivots(p, xc + sx * p.bogie_half_distance_m)
            ]
            cb_inertia = with_lumped_masses(cb_inertia, 0.5 * p.hanger_mass_kg, roofs)
        cb, cb_joints = six_joint_chain(plant, f"{tag}_body", world, cb_inertia)
        note(c, cb, "car_body", xc, z_cb)
        car = CarHandles(cb, cb_joints)
        for end, sx in zip(ENDS, (1.0, -1.0), strict=True):
            xe = xc + sx * p.bogie_half_distance_m
            _add_car_end(
                plant, p, car, f"{tag}_{end}", xe, xc, z_cb, air, partial(note, c), hangers
            )
        cars.append(car)
    for c in range(n_cars - 1):
        a_body, b_body = cars[c].car_body, cars[c + 1].car_body
        xa, xb = design_x[a_body.name()], design_x[b_body.name()]
        add_coupler(plant, p, c, a_body, b_body, xa, xb, z_cb)
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, -gravity_mps2])
    plant.Finalize()
    layout = TrainLayout(cars, design_x, design_z, kinds, car_of, nominal_z, load)
    return plant, layout

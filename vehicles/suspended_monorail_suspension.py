"""Suspension force elements of the suspended monorail train (:mod:`vehicles.suspended_monorail`).

The air springs, traction rods and couplers; the four-link suspension with its rubber blocks
and anti-roll dampers is in :mod:`vehicles.suspended_monorail_four_link`.

* **Bolsters on air springs** (secondary suspension, :func:`add_bolster_on_air_springs`): a
  six-joint chain from the bogie frame at the air springs' mid-plane with joint springs and
  dampers (:func:`bolster_joint_springs`): longitudinal and lateral (2 air springs in shear,
  plus the lateral damper), vertical (2 air springs; the spring's nominal length is levelled
  for the load case, as the levelling valves do), yaw (shear of the two springs at +-b), roll
  (``2 k_z b^2``, ``2 c_z b^2``) and pitch (bellows tilting).
* **Traction rod** (:func:`add_traction_rod`): a longitudinal ``LinearSpringDamper`` from the
  bogie frame to the hanging beam on the centre pin's axis, below the air springs: traction
  passes bogie - rod - hanging beam - hangers - car body, and the bolster's soft pitch on the
  air springs does not let the bogie drift along the car.
* **Coupler** (:func:`add_coupler`): a bushing at the mid point between two car bodies.

References
----------
.. [1] Seed 003, sec. 2.1 (vehicle components), sec. 5.2 (recommended suspension values).
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    Joint,
    LinearBushingRollPitchYaw,
    LinearSpringDamper,
    PrismaticJoint,
    PrismaticSpring,
    RevoluteSpring,
    RigidBody,
)

from vehicles.suspended_monorail_bodies import diagonal_inertia, offset_frame, six_joint_chain
from vehicles.suspended_monorail_params import SMSParameters


def bolster_joint_springs(
    p: SMSParameters, load: str, gravity_mps2: float
) -> tuple[list[tuple[float, float, float]], float]:
    """Stiffness, damping and nominal position of the bolster's six air-spring joints.

    Parameters
    ----------
    p : SMSParameters
    load : str
        ``"empty"`` or ``"normal"``: the load case the vertical springs are levelled for.
    gravity_mps2 : float

    Returns
    -------
    air : list of (float, float, float)
        Per joint of :data:`~vehicles.suspended_monorail_bodies.CHAIN` (x, y, z, yaw, roll,
        pitch): stiffness [N/m or N m/rad], damping [N s/m or N m s/rad] and the spring's
        nominal position [m or rad].
    nominal_z : float
        Nominal position of the vertical joint [m]: the two springs carry the static load of
        the ``load`` case at zero joint position.
    """
    bs = p.air_spring_half_spacing_m
    kz, cz = p.air_spring_vertical_stiffness_N_per_m, p.air_spring_vertical_damping_Ns_per_m
    ky = p.air_spring_lateral_stiffness_N_per_m
    nominal_z = 2.0 * p.air_spring_load_N(load, gravity_mps2) / (2.0 * kz)
    air = [
        (2.0 * p.air_spring_longitudinal_stiffness_N_per_m, 0.0, 0.0),
        (2.0 * ky, p.secondary_lateral_damping_Ns_per_m, 0.0),
        (2.0 * kz, 2.0 * cz, nominal_z),
        (2.0 * ky * bs**2, 0.0, 0.0),
        (2.0 * kz * bs**2, 2.0 * cz * bs**2, 0.0),
        (2.0 * p.air_spring_tilt_stiffness_Nm_per_rad, 0.0, 0.0),
    ]
    return air, nominal_z


def add_bolster_on_air_springs(
    plant: MultibodyPlant,
    p: SMSParameters,
    prefix: str,
    bogie: RigidBody,
    air: list[tuple[float, float, float]],
) -> tuple[RigidBody, list[Joint]]:
    """The bolster ``{prefix}_bolster`` on its air springs above ``bogie``.

    A six-joint chain from the frame ``{prefix}_air_springs`` on the bogie (at the air springs'
    height) to the bolster's point at the same height, with the damping of ``air``
    (:func:`bolster_joint_springs`) on each joint and a joint spring of its stiffness and
    nominal position. Returns the bolster and its six joints.
    """
    z_bg, z_bl, z_as = p.bogie_cg_height_m, p.bolster_cg_height_m, p.air_spring_height_m
    seat = offset_frame(plant, f"{prefix}_air_springs", bogie, np.array([0.0, 0.0, z_as - z_bg]))
    bl, bl_joints = six_joint_chain(
        plant,
        f"{prefix}_bolster",
        seat,
        diagonal_inertia(p.bolster_mass_kg, p.bolster_inertia_kg_m2),
        child_offset=np.array([0.0, 0.0, z_as - z_bl]),
        joint_kwargs=[{"damping": d} for _, d, _ in air],
    )
    for joint, (k, _, x0) in zip(bl_joints, air, strict=True):
        spring = PrismaticSpring if isinstance(joint, PrismaticJoint) else RevoluteSpring
        plant.AddForceElement(spring(joint, x0, k))
    return bl, bl_joints


def add_traction_rod(
    plant: MultibodyPlant, p: SMSParameters, bogie: RigidBody, beam: RigidBody
) -> None:
    """Longitudinal traction rod from ``bogie`` to the hanging beam ``beam``.

    A ``LinearSpringDamper`` of free length ``p.traction_rod_length_m`` [m] at the height
    ``p.traction_height_m`` [m], ending on the centre pin's axis.
    """
    z_bg, z_hb = p.bogie_cg_height_m, p.hanging_beam_cg_height_m
    z_tr, l_tr = p.traction_height_m, p.traction_rod_length_m
    plant.AddForceElement(
        LinearSpringDamper(
            bogie,
            np.array([l_tr, 0.0, z_tr - z_bg]),
            beam,
            np.array([0.0, 0.0, z_tr - z_hb]),
            l_tr,
            p.traction_stiffness_N_per_m,
            p.traction_damping_Ns_per_m,
        )
    )


def add_coupler(
    plant: MultibodyPlant,
    p: SMSParameters,
    index: int,
    a_body: RigidBody,
    b_body: RigidBody,
    xa: float,
    xb: float,
    z_cb: float,
) -> None:
    """Coupler ``index`` (0-based) between car bodies ``a_body`` (ahead) and ``b_body``.

    A ``LinearBushingRollPitchYaw`` at the mid point between the cars (design position
    ``-(index + 0.5) p.car_spacing_m``, height ``p.coupler_height_m``) with the stiffness and
    damping of ``p.coupler_stiffness_N_per_m`` and ``p.coupler_damping_Ns_per_m``. ``xa``,
    ``xb`` are the car bodies' design positions and ``z_cb`` their CoM height [m].
    """
    c = index
    xm = -(c + 0.5) * p.car_spacing_m
    zc = p.coupler_height_m
    plant.AddForceElement(
        LinearBushingRollPitchYaw(
            offset_frame(
                plant,
                f"coupler{c + 1}_on_car{c + 1}",
                a_body,
                np.array([xm - xa, 0, zc - z_cb]),
            ),
            offset_frame(
                plant,
                f"coupler{c + 1}_on_car{c + 2}",
                b_body,
                np.array([xm - xb, 0, zc - z_cb]),
            ),
            np.zeros(3),
            np.zeros(3),
            np.asarray(p.coupler_stiffness_N_per_m, float),
            np.asarray(p.coupler_damping_Ns_per_m, float),
        )
    )

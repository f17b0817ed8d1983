"""Rigid-body building blocks of the suspended monorail plant (:mod:`vehicles.suspended_monorail`).

Spatial inertias (diagonal, and of a uniform bar between two points), fixed offset frames,
and the six-joint floating chain (prismatic X, Y, Z; revolute yaw, roll, pitch, as
:mod:`vehicles.bogie3d`) that gives a body six DOF with ``q`` and ``v`` of the same size (no
quaternions).
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    Frame,
    Joint,
    PrismaticJoint,
    RevoluteJoint,
    RigidBody,
    RotationalInertia,
    SpatialInertia,
)

#: Joint order of a six-joint chain: translations along, then rotations about, these axes.
CHAIN = ("x", "y", "z", "yaw", "roll", "pitch")
_AXES = np.eye(3)[[0, 1, 2, 2, 0, 1]]


def diagonal_inertia(mass: float, diag) -> SpatialInertia:
    """Spatial inertia about the CoM (the body origin) with principal axes along the body axes.

    Parameters
    ----------
    mass : float
        Mass [kg].
    diag : sequence of 3 float
        Moments of inertia ``Ixx, Iyy, Izz`` about the CoM [kg m^2].
    """
    ixx, iyy, izz = (float(v) for v in diag)
    return SpatialInertia.MakeFromCentralInertia(
        mass, np.zeros(3), RotationalInertia(ixx, iyy, izz)
    )


def rod_inertia(mass: float, top: np.ndarray, bottom: np.ndarray) -> SpatialInertia:
    """Uniform bar between two points (about its mid point) with a small radial core.

    Parameters
    ----------
    mass : float
        Mass [kg].
    top, bottom : numpy.ndarray
        End points [m]; only their difference matters (the body origin is the mid point).
    """
    u = (bottom - top) / np.linalg.norm(bottom - top)
    length = float(np.linalg.norm(bottom - top))
    i = mass * length**2 / 12.0 * (np.eye(3) - np.outer(u, u)) + 1e-3 * mass * np.eye(3)
    rot = RotationalInertia(i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2])
    return SpatialInertia.MakeFromCentralInertia(mass, np.zeros(3), rot)


def offset_frame(plant: MultibodyPlant, name: str, body: RigidBody, p_B: np.ndarray) -> Frame:
    """Add a frame ``name`` on ``body`` at ``p_B`` [m] (body frame, no rotation)."""
    return plant.AddFrame(FixedOffsetFrame(name, body.body_frame(), RigidTransform(p_B)))


def six_joint_chain(
    plant: MultibodyPlant,
    name: str,
    parent_frame: Frame,
    body_inertia: SpatialInertia,
    child_offset: np.ndarray | None = None,
    joint_kwargs: list[dict] | None = None,
) -> tuple[RigidBody, list[Joint]]:
    """Six joints X, Y, Z, yaw, roll, pitch from ``parent_frame`` to a new body ``name``.

    The five intermediate links are massless bodies ``{name}_link_{joint}``; the joints are
    ``{name}_{joint}`` (:data:`CHAIN`). ``child_offset`` is the chain's end point in the body
    frame (default its origin) [m]; ``joint_kwargs`` are extra keyword arguments of each joint
    (e.g. ``damping``). Returns the body and its six joints.
    """
    joint_kwargs = joint_kwargs or [{}] * 6
    prev = parent_frame
    joints = []
    for i, jname in enumerate(CHAIN):
        last = i == 5
        body = plant.AddRigidBody(
            name if last else f"{name}_link_{jname}",
            body_inertia if last else SpatialInertia.Zero(),
        )
        child = body.body_frame()
        if last and child_offset is not None:
            child = offset_frame(plant, f"{name}_chain_end", body, child_offset)
        cls = PrismaticJoint if i < 3 else RevoluteJoint
        joints.append(
            plant.AddJoint(cls(f"{name}_{jname}", prev, child, _AXES[i], **joint_kwargs[i]))
        )
        prev = body.body_frame()
    return body, joints

"""Tyre carriers of any ``MultibodyPlant`` topology: poses, velocities and ``J^T F`` from Drake.

:class:`~vbi.systems.tyre_contact.TyreTrackContact` needs, for each body that carries tyres
(a *carrier*), its origin, rotation, origin velocity and angular velocity in world components,
and a map from the wrench it computes on each carrier back to the plant's generalized forces.
:class:`~vbi.systems.tyre_contact.FloatingChainCarriers` does that in closed form for bodies
that hang from the world on their own six-joint chain. :class:`PlantCarriers` does it for
bodies anywhere in a tree (a bogie below a bolster below a car body, a wheel arm on a bogie...)
by asking the plant:

* poses ``X_WB`` from ``EvalBodyPoseInWorld`` (one position-kinematics pass per state);
* the spatial-velocity Jacobians ``J_B = [J_w; J_v]`` of the body origins with respect to the
  generalized velocities (``CalcJacobianSpatialVelocity`` with ``JacobianWrtVariable.kV``),
  stacked to ``(nb, 6, nv)``;
* the spatial velocities as one product ``J v`` of the stacked Jacobians;
* the generalized force of the wrenches ``(M_b, F_b)`` about the body origins (world
  components) as ``sum_b J_b^T [M_b; F_b]``, one matrix-vector product with the stacked
  Jacobians.

The Jacobians travel from :meth:`PlantCarriers.kinematics` to
:meth:`PlantCarriers.generalized_force` in the ``c0`` slot of the carrier interface (``c1`` is
unused), so the contact's kinematics cache computes them once per state. Drake offers no call
for several frames at once, so there is one Jacobian call per carrier body (a loop over bodies,
never over tyres). Because the Jacobian is taken with respect to ``v``, the map is right for
any joint, including those with ``qdot != v``.

References
----------
.. [1] Drake ``MultibodyPlant::CalcJacobianSpatialVelocity`` and ``EvalBodyPoseInWorld``
   (https://drake.mit.edu/doxygen_cxx/classdrake_1_1multibody_1_1_multibody_plant.html).
.. [2] R. Featherstone, *Rigid Body Dynamics Algorithms*, Springer 2008, section 2.9 (the
   generalized force of a wrench is ``J^T f``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable, Joint, RigidBody

from vbi.contact.tyre_formulas import chain_angular_velocity, chain_axes
from vbi.systems import tyre_kernels


class Carriers(Protocol):
    """What :class:`~vbi.systems.tyre_contact.TyreTrackContact` needs from its carriers."""

    n_bodies: int
    n_positions: int
    n_velocities: int

    def kinematics(self, x: np.ndarray) -> tuple[np.ndarray, ...]:
        """``(o, rot, v_o, w, c0, c1)`` of the carrier bodies from the plant state ``x``."""
        ...

    def generalized_force(self, force: np.ndarray, moment: np.ndarray, c0, c1) -> np.ndarray:
        """``J^T [M; F]`` (nv,) for forces and moments (nb, 3) about the body origins."""
        ...


class FloatingChainCarriers:
    """Carrier bodies attached to the world by prismatic X, Y, Z and revolute yaw, roll, pitch.

    Each body's pose is ``R = Rz(yaw) Rx(roll) Ry(pitch)`` at the origin ``(X, Y, Z)`` (world
    axes): six joints without quaternions, so ``q`` and ``v`` have the same size and the
    angular velocity is ``w = yaw' Z + roll' Rz x + pitch' Rz Rx y``. The generalized force of
    a force ``F`` and moment ``M`` (about the body origin, world components) is ``F`` on the
    prismatic joints and ``[M . Z, M . Rz x, M . Rz Rx y]`` on the revolute ones.

    Parameters
    ----------
    q_index, v_index : array_like of int, (nb, 6)
        Indices of ``X, Y, Z, yaw, roll, pitch`` in the plant's positions ``q`` and velocities
        ``v``.
    n_positions, n_velocities : int
        Sizes of the plant's ``q`` and ``v``.
    compiled : bool
        Use the compiled kernels of :mod:`vbi.systems.tyre_kernels` (when numba is there);
        ``False`` keeps the numpy reference code.
    """

    def __init__(
        self, q_index, v_index, n_positions: int, n_velocities: int, *, compiled: bool = True
    ) -> None:
        self.q_index = np.atleast_2d(np.asarray(q_index, dtype=int))
        self.v_index = np.atleast_2d(np.asarray(v_index, dtype=int))
        if self.q_index.shape[1] != 6 or self.q_index.shape != self.v_index.shape:
            raise ValueError("q_index and v_index must both have shape (n_bodies, 6)")
        self.n_bodies = self.q_index.shape[0]
        self.n_positions, self.n_velocities = int(n_positions), int(n_velocities)
        self._x_index = np.concatenate([self.q_index, self.v_index + self.n_positions], axis=1)
        self.compiled = bool(compiled) and tyre_kernels.AVAILABLE
        self._x_index_c = np.ascontiguousarray(self._x_index, dtype=np.int64)
        self._v_index_c = np.ascontiguousarray(self.v_index, dtype=np.int64)

    @classmethod
    def from_joints(
        cls, plant: MultibodyPlant, chains: Sequence[Sequence[Joint]], *, compiled: bool = True
    ) -> FloatingChainCarriers:
        """Carriers on the six-joint chains ``chains`` (per body its joints X, Y, Z, yaw, roll,
        pitch from the world, as :func:`vehicles.suspended_monorail_bodies.six_joint_chain`
        builds them) of a finalized ``plant``."""
        chains = [list(c) for c in chains]
        if any(len(c) != 6 for c in chains):
            raise ValueError("FloatingChainCarriers.from_joints: every chain needs six joints")
        return cls(
            [[j.position_start() for j in c] for c in chains],
            [[j.velocity_start() for j in c] for c in chains],
            plant.num_positions(),
            plant.num_velocities(),
            compiled=compiled,
        )

    def kinematics(self, x: np.ndarray) -> tuple[np.ndarray, ...]:
        """Body kinematics from the plant state ``x = [q; v]``.

        Returns
        -------
        o, rot, v_o, w, c0, c1 : ndarray
            Origins (nb, 3) [m], rotations (nb, 3, 3), origin velocities (nb, 3) [m/s],
            angular velocities (nb, 3) [rad/s] and the revolute axes ``c0 = Rz x`` and
            ``c1 = Rz Rx y`` (nb, 3), all in world components.
        """
        if self.compiled:
            return tyre_kernels.chain_kinematics(np.asarray(x, dtype=float), self._x_index_c)
        q = np.asarray(x, dtype=float)[self._x_index]  # (nb, 12): X, Y, Z, angles, rates
        r0, c1, r2, c0, _ = chain_axes(q[:, 3], q[:, 4], q[:, 5])
        w = chain_angular_velocity(c0, c1, q[:, 9], q[:, 10], q[:, 11])
        rot = np.stack([np.stack(r0, 1), np.stack(c1, 1), np.stack(r2, 1)], axis=2)
        return q[:, 0:3], rot, q[:, 6:9], np.stack(w, 1), np.stack(c0, 1), np.stack(c1, 1)

    def generalized_force(self, force: np.ndarray, moment: np.ndarray, c0, c1) -> np.ndarray:
        """``J^T [M; F]`` (nv,) for forces and moments (nb, 3) about the body origins."""
        if self.compiled:
            return tyre_kernels.chain_generalized_force(
                force, moment, c0, c1, self._v_index_c, self.n_velocities
            )
        out = np.zeros(self.n_velocities)
        vi = self.v_index
        out[vi[:, :3]] = force
        out[vi[:, 3]] = moment[:, 2]
        out[vi[:, 4]] = (moment * c0).sum(1)
        out[vi[:, 5]] = (moment * c1).sum(1)
        return out


class PlantCarriers:
    """Tyre-carrying bodies of a (finalized) ``MultibodyPlant`` of any tree topology.

    Parameters
    ----------
    plant : MultibodyPlant
        The vehicle plant, finalized. It is only read; the carriers keep a private context of
        it (the diagram's context is not touched).
    bodies : sequence of RigidBody
        The carrier bodies, in the order of ``TyreSet.carrier`` indices (and of
        ``PrescribedTravel.body``). Their body-frame origins are the points about which
        :class:`~vbi.systems.tyre_contact.TyreTrackContact` sums moments.

    Attributes
    ----------
    n_bodies, n_positions, n_velocities : int
        Number of carriers and sizes of the plant's ``q`` and ``v``.
    bodies : tuple of RigidBody
    """

    def __init__(self, plant: MultibodyPlant, bodies: Sequence[RigidBody]) -> None:
        if not plant.is_finalized():
            raise ValueError("PlantCarriers: finalize the plant first")
        self.plant = plant
        self.bodies = tuple(bodies)
        if not self.bodies:
            raise ValueError("PlantCarriers: give at least one carrier body")
        self.n_bodies = len(self.bodies)
        self.n_positions = plant.num_positions()
        self.n_velocities = plant.num_velocities()
        self._context = plant.CreateDefaultContext()
        self._frames = tuple(b.body_frame() for b in self.bodies)
        self._world = plant.world_frame()
        self._origin = np.zeros(3)
        self._jac_shape = (self.n_bodies, 6, self.n_velocities)
        self._indexed = tuple(enumerate(zip(self.bodies, self._frames, strict=True)))

    def kinematics(self, x: np.ndarray) -> tuple[np.ndarray, ...]:
        """Carrier kinematics from the plant state ``x = [q; v]``.

        Returns
        -------
        o : ndarray, (nb, 3)
            Body origins, world [m].
        rot : ndarray, (nb, 3, 3)
            Rotations ``R_WB``.
        v_o : ndarray, (nb, 3)
            Origin velocities, world [m/s].
        w : ndarray, (nb, 3)
            Angular velocities, world [rad/s].
        c0 : ndarray, (nb, 6, nv)
            Spatial-velocity Jacobians ``[J_w; J_v]`` of the body origins (world), for
            :meth:`generalized_force`.
        c1 : None
            Unused (the slot of :class:`FloatingChainCarriers`' second revolute axis).
        """
        x = np.asarray(x, dtype=float)
        nq = self.n_positions
        plant, ctx = self.plant, self._context
        plant.SetPositions(ctx, x[:nq])
        pose = np.empty((self.n_bodies, 4, 4))
        jac = np.empty(self._jac_shape)  # new arrays: the caller's cache keeps them
        kv, origin, world = JacobianWrtVariable.kV, self._origin, self._world
        eval_pose, calc_jac = plant.EvalBodyPoseInWorld, plant.CalcJacobianSpatialVelocity
        for i, (body, frame) in self._indexed:
            pose[i] = eval_pose(ctx, body).GetAsMatrix4()
            jac[i] = calc_jac(ctx, kv, frame, origin, world, world)
        vel = jac @ x[nq:]
        return pose[:, :3, 3], pose[:, :3, :3], vel[:, 3:], vel[:, :3], jac, None

    def generalized_force(self, force: np.ndarray, moment: np.ndarray, c0, c1) -> np.ndarray:
        """``sum_b J_b^T [M_b; F_b]`` (nv,) for forces and moments (nb, 3) about the origins.

        ``c0`` are the Jacobians returned by :meth:`kinematics` for the same state.
        """
        wrench = np.concatenate([moment, force], axis=1)  # (nb, 6): [M_b; F_b]
        return wrench.reshape(-1) @ c0.reshape(-1, self.n_velocities)

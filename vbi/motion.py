"""How a vehicle moves along the track, seen by the simulation: speed control for the static
solution, the initial Newton guess and the start of motion.

Static equilibrium is found at rest (speed zero), then the vehicle starts at its prescribed
speed. Each vehicle family answers these three questions through one small adapter, so
:func:`vbi.simulate.static_equilibrium` and :func:`vbi.simulate.run` serve all of them.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np


class VehicleMotion(Protocol):
    """What the simulation needs to know about a vehicle's travel."""

    def speed(self, root_context) -> float:
        """Prescribed forward speed [m/s] held in ``root_context``."""
        ...

    def set_speed(self, root_context, speed_mps: float) -> None:
        """Set the prescribed forward speed [m/s]."""
        ...

    def initial_guess(self, root_context) -> None:
        """Put the vehicle near its static position (the Newton start)."""
        ...

    def start(self, root_context) -> None:
        """After the static solution: give the vehicle its travel velocity."""
        ...


class FixedLoadsMotion:
    """Moving loads: no vehicle state, the speed is built into the source."""

    def speed(self, root_context) -> float:
        return 0.0

    def set_speed(self, root_context, speed_mps: float) -> None:
        pass

    def initial_guess(self, root_context) -> None:
        pass

    def start(self, root_context) -> None:
        pass


class LinearVehicleMotion:
    """A :class:`~vbi.systems.linear_vehicle.LinearVehicle` (or the fused
    :class:`~vbi.systems.vertical_vbi.VerticalVbi`) with its contact law.

    Parameters
    ----------
    vehicle : LinearVehicle or VerticalVbi
        The system (speed is its numeric parameter; its first ``n`` generalized positions are
        the vehicle DOFs).
    law : RadialLaw
        The contact law (for the rigid-ground initial guess).
    gravity_mps2 : float
        Gravitational acceleration [m/s^2].
    start_irregularity : array_like (nc,), optional
        Irregularity under each contact at the start [m] (for :meth:`initial_guess`).
    """

    def __init__(self, vehicle, law, gravity_mps2: float, start_irregularity=None) -> None:
        self.vehicle, self.law, self.g = vehicle, law, gravity_mps2
        self.start_irregularity = (
            None if start_irregularity is None else np.asarray(start_irregularity, dtype=float)
        )

    def speed(self, root_context) -> float:
        return self.vehicle.speed(self.vehicle.GetMyContextFromRoot(root_context))

    def set_speed(self, root_context, speed_mps: float) -> None:
        self.vehicle.set_speed(self.vehicle.GetMyMutableContextFromRoot(root_context), speed_mps)

    def initial_guess(self, root_context) -> None:
        """Static position on rigid ground: each contact replaced by its secant stiffness at an
        equal share of the weight, ``(K + T^T k T) u = -g M e + T^T k r_c`` (``e`` the vertical
        DOFs, ``r_c`` the ``start_irregularity`` under the contacts, 0 if not given). With
        ``r_c`` the guess has every wheel loaded even where the irregularity under the wheels
        differs by far more than the static deflection (a Hertz contact: 0.07 mm against
        centimetres of long-wave profile)."""
        vm = self.vehicle.model
        share = max(vm.total_mass_kg * self.g / vm.n_contacts, 1.0)
        d = self.law.static_deflection(np.full(vm.n_contacts, share))
        k = share / np.maximum(d, 1e-12)
        t = vm.contact_map
        lhs = vm.stiffness + t.T @ (k[:, None] * t)
        rhs = -self.g * vm.mass @ vm.vertical_dofs
        if self.start_irregularity is not None:
            rhs = rhs + t.T @ (k * self.start_irregularity)
        u = np.linalg.solve(lhs, rhs)
        sub = self.vehicle.GetMyMutableContextFromRoot(root_context)
        state = sub.get_mutable_continuous_state()
        q = state.get_generalized_position().CopyToVector()
        q[: vm.n_dofs] = u
        state.get_mutable_generalized_position().SetFromVector(q)
        velocities = state.get_mutable_generalized_velocity()
        v = velocities.CopyToVector()
        v[: vm.n_dofs] = 0.0
        velocities.SetFromVector(v)

    def start(self, root_context) -> None:
        pass  # the contact points move with the speed parameter; the DOFs start at rest


class MultibodyMotion:
    """A multibody vehicle with a prescribed-travel servo (:class:`vehicles.bogie3d.Bogie3D`
    or anything with ``contact.travel_values/set_travel``, ``set_pose_on_track`` and
    ``set_travel_velocity``)."""

    def __init__(self, vehicle) -> None:
        self.vehicle = vehicle

    def _cctx(self, root_context):
        return self.vehicle.contact.GetMyMutableContextFromRoot(root_context)

    def speed(self, root_context) -> float:
        return float(self.vehicle.contact.travel_values(self._cctx(root_context))[0])

    def set_speed(self, root_context, speed_mps: float) -> None:
        self.vehicle.contact.set_travel(self._cctx(root_context), speed_mps=speed_mps)

    def initial_guess(self, root_context) -> None:
        self.vehicle.set_pose_on_track(root_context)

    def start(self, root_context) -> None:
        self.vehicle.set_travel_velocity(root_context)

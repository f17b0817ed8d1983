"""``VerticalVbi``: a linear vehicle, its wheel-track contacts and a modal bridge in one system.

The same equations as the Diagram of :class:`~vbi.systems.linear_vehicle.LinearVehicle`,
:class:`~vbi.systems.wheel_track.WheelTrackContact` and
:class:`~vbi.systems.modal_bridge.ModalBridge` (vertical interface), evaluated in one Python
callback per derivative instead of a chain of port evaluations:

    M u'' + C u' + K u = -g M r + T^T F                      (vehicle)
    q_n'' + 2 zeta_n omega_n q_n' + omega_n^2 q_n = -phi_n(s)^T F / m_n     (bridge)
    d = phi(s) q + r(s) - T u,   d' = phi(s) q' + s' phi'(s) q + r'(s) s' - T u'
    F = law(d, d')                                           (contacts, lift-off)

with the deck kinematics at the moving contacts evaluated exactly as :class:`ModalBridge` does
(:class:`~vbi.systems.modal_bridge.VerticalShapes`, including the convective term
``s' dphi/ds q``). The outputs carry the names of the separate systems' ports, so logging and
results are unchanged; the separate systems stay for composition in notebooks.

State: generalized positions ``[u, q]`` then velocities ``[u', q']`` (vehicle DOFs first).
Numeric parameter 0: the forward speed [m/s], as in :class:`LinearVehicle`.

Ports (outputs only)
--------------------
vehicle
    ``contact_points`` (2 nc), ``wheel_kinematics`` (2 nc), ``displacements`` (n),
    ``accelerations`` (n), ``vehicle_sensor_displacements`` / ``_velocities`` /
    ``_accelerations`` (ns): as :class:`LinearVehicle`.
contact
    ``wheel_forces``, ``deck_forces``, ``contact_deflections``, ``contact_status``,
    ``irregularity`` (nc): as :class:`WheelTrackContact`.
bridge
    ``deck_kinematics`` (2 nc), ``modal_coordinates`` (N), ``sensor_displacements``,
    ``sensor_velocities``, ``sensor_accelerations`` (bridge sensors): as :class:`ModalBridge`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, NumericParameterIndex, ValueProducer

from bridges.modal_model import ModalModel
from vbi.contact.radial import RadialLaw, force_function
from vbi.systems.bridge_sensors import BridgeSensors
from vbi.systems.linear_vehicle import LinearVehicleModel
from vbi.systems.modal_bridge import VerticalShapes
from vbi.systems.wheel_track import VerticalProfile
from vbi.track.irregularity import TrackIrregularity


class VbiQuantities(NamedTuple):
    """Everything one evaluation of :class:`VerticalVbi` computes (one context)."""

    points: np.ndarray  #: ``s`` [m] then ``ds/dt`` [m/s] of the contacts (2 nc)
    wheel: np.ndarray  #: ``T u`` [m] then ``T u'`` [m/s] (2 nc)
    deck: np.ndarray  #: ``w`` [m] then ``dw/dt`` [m/s] at the contacts (2 nc)
    force: np.ndarray  #: contact force on the wheels [N], upward (nc)
    deflection: np.ndarray  #: ``d`` [m] (nc)
    status: np.ndarray  #: 1 in contact, 0 lifted off (nc)
    irregularity: np.ndarray  #: ``r(s)`` [m] (nc)
    vehicle_acc: np.ndarray  #: ``u''`` (n)
    modal_acc: np.ndarray  #: ``q''`` (N)
    modal: np.ndarray | None = None  #: ``q`` (N)


class VerticalVbi(LeafSystem):
    """Linear vehicle + wheel-track contact + modal bridge (vertical) as one LeafSystem.

    Parameters
    ----------
    model : LinearVehicleModel
        The vehicle.
    law : RadialLaw
        Radial law of the contacts (per-contact parameters).
    modal : ModalModel
        The bridge (vertical shapes, frequencies, modal masses, damping, sensors).
    speed_mps : float
        Forward speed [m/s] (numeric parameter 0).
    start_m : float
        Arc length of the vehicle's leading reference point at t = 0 [m].
    gravity_mps2 : float
        Gravitational acceleration [m/s^2].
    profile : VerticalProfile, optional
        Track irregularity; ``None`` for a smooth track.
    sides : array_like of int, optional
        Side (0 left, 1 right) of each contact for the irregularity lookup; default left.
    fibres_m : mapping of str to float, optional
        Strain fibre height ``z`` [m] above the neutral axis per bridge sensor (strain output);
        default the model's ``strain_fibres_m``.
    static_correction : bool, optional
        Static correction of the bridge sensor outputs; default the model's.
    """

    def __init__(
        self,
        model: LinearVehicleModel,
        law: RadialLaw,
        modal: ModalModel,
        *,
        speed_mps: float,
        start_m: float = 0.0,
        gravity_mps2: float = 9.81,
        profile: VerticalProfile | None = None,
        sides: np.ndarray | None = None,
        fibres_m: dict[str, float] | None = None,
        static_correction: bool | None = None,
    ) -> None:
        LeafSystem.__init__(self)
        self.model, self.modal_model, self.law, self.profile = model, modal, law, profile
        self.n_dofs = n = model.n_dofs
        self.n_modes = nm = modal.n_modes
        self.n_contacts = nc = model.n_contacts
        self.gravity_mps2 = float(gravity_mps2)
        self.directions = ("vertical",)
        self.sensor_names = list(modal.sensors_m)
        self.sides = np.zeros(nc, dtype=int) if sides is None else np.asarray(sides, dtype=int)
        self.start = float(start_m)
        # vehicle: the constants of LinearVehicle (same products, same order of operations)
        self._s0 = self.start - model.contact_offsets_m.astype(float)
        minv = np.linalg.inv(model.mass)
        self._minv_kc = minv @ np.hstack([model.stiffness, model.damping])
        self._minv_tt = minv @ model.contact_map.T
        self._gravity_acc = -self.gravity_mps2 * model.vertical_dofs
        self._t = model.contact_map
        self._vehicle_sensors = model.sensor_matrix
        # bridge: the constants of ModalBridge
        omega = modal.omegas
        self._inv_mass = 1.0 / modal.modal_masses_kg
        self._stiff = omega**2
        self._damp = 2.0 * modal.damping_ratios * omega
        self.shapes = VerticalShapes(modal)
        self._force = force_function(law)
        self._vertical = self._profile_lookup(profile)
        self._phi_sensor = modal.sensor_rows(self.sensor_names)

        self._track_memo: dict = {}
        self._vehicle_springs = bool(np.any(self._minv_kc))
        self._modal_damping = bool(np.any(self._damp))
        self._port_fns: dict = {}

        self.DeclareContinuousState(n + nm, n + nm, 0)
        self.speed_index = self.DeclareNumericParameter(BasicVector([float(speed_mps)]))
        speed_ticket = self.numeric_parameter_ticket(NumericParameterIndex(self.speed_index))
        self._cache = self.DeclareCacheEntry(
            "vehicle, contact and bridge quantities",
            ValueProducer(
                allocate=AbstractValue.Make(self._evaluate(0.0, np.zeros(2 * (n + nm)), 0.0)).Clone,
                calc=lambda c, v: v.set_value(self._evaluate_context(c)),
            ),
            {self.time_ticket(), self.xc_ticket(), speed_ticket},
        )
        state_only = {self.xc_ticket()}
        every = {self._cache.ticket()}
        out = self._declare_output
        # vehicle
        self.contact_points_port = self.DeclareVectorOutputPort(
            "contact_points", 2 * nc, self._calc_contact_points, {self.time_ticket(), speed_ticket}
        )
        self._port_fns["contact_points"] = (lambda q: q.points, True)
        self.wheel_kinematics_port = out("wheel_kinematics", 2 * nc, self._wheel, state_only)
        self.displacements_port = out("displacements", n, lambda x: x[..., :n], state_only)
        self.accelerations_port = out("accelerations", n, lambda q: q.vehicle_acc, every)
        s = self._vehicle_sensors
        ns = s.shape[0]
        self.vehicle_sensor_displacements_port = out(
            "vehicle_sensor_displacements", ns, lambda x: _rows(s, x[..., :n]), state_only
        )
        self.vehicle_sensor_velocities_port = out(
            "vehicle_sensor_velocities",
            ns,
            lambda x: _rows(s, x[..., n + nm : 2 * n + nm]),
            state_only,
        )
        self.vehicle_sensor_accelerations_port = out(
            "vehicle_sensor_accelerations", ns, lambda q: _rows(s, q.vehicle_acc), every
        )
        # contact
        self.wheel_forces_port = out("wheel_forces", nc, lambda q: q.force, every)
        self.deck_forces_port = out("deck_forces", nc, lambda q: -1.0 * q.force, every)
        self.contact_deflections_port = out(
            "contact_deflections", nc, lambda q: q.deflection, every
        )
        self.contact_status_port = out("contact_status", nc, lambda q: q.status, every)
        self.irregularity_port = out("irregularity", nc, lambda q: q.irregularity, every)
        # bridge
        self.deck_kinematics_port = out("deck_kinematics", 2 * nc, lambda q: q.deck, every)
        self.modal_coordinates_port = out(
            "modal_coordinates", nm, lambda x: x[..., n : n + nm], state_only
        )
        phi_s = self._phi_sensor
        ns_b = phi_s.shape[0]
        sensors = self.sensors = BridgeSensors(
            modal, fibres_m=fibres_m, static_correction=static_correction
        )
        self.strain_names = sensors.strain_names
        if sensors.static_correction:
            self.sensor_displacements_port = out(
                "sensor_displacements",
                ns_b,
                lambda q: sensors.displacements(*self._sensor_inputs(q)),
                every,
            )
        else:
            self.sensor_displacements_port = out(
                "sensor_displacements",
                ns_b,
                lambda x: _rows(phi_s, x[..., n : n + nm]),
                state_only,
            )
        nf = len(self.strain_names)
        if nf:
            for name, fn in (
                ("sensor_curvatures", lambda k: k),
                ("sensor_strains", sensors.strains),
                *([("sensor_moments", sensors.moments)] if sensors.has_moments else []),
            ):
                if sensors.static_correction:
                    port = out(
                        name,
                        nf,
                        lambda q, fn=fn: fn(sensors.curvatures(*self._sensor_inputs(q))),
                        every,
                    )
                else:
                    port = out(
                        name,
                        nf,
                        lambda x, fn=fn: fn(sensors.curvatures(x[..., n : n + nm])),
                        state_only,
                    )
                setattr(self, f"{name}_port", port)
        self.sensor_velocities_port = out(
            "sensor_velocities", ns_b, lambda x: _rows(phi_s, x[..., 2 * n + nm :]), state_only
        )
        self.sensor_accelerations_port = out(
            "sensor_accelerations", ns_b, lambda q: _rows(phi_s, q.modal_acc), every
        )

    # -- the one evaluation ------------------------------------------------------------------
    def track_at(self, t: float, v: float) -> tuple:
        """Mode shapes ``phi``, convective slopes ``conv`` (nc, N), irregularity ``r`` and its
        rate ``r'`` (nc, or 0.0 on a smooth track) at the contacts at time ``t`` and speed
        ``v``: functions of ``(t, v)`` only, memoized for the last few pairs (an implicit
        integrator's Newton iterations and finite-difference Jacobians, and the shared stage of
        consecutive Runge-Kutta steps, ask for the same times again)."""
        key = (t, v)
        hit = self._track_memo.get(key)
        if hit is not None:
            return hit
        s = self._s0 + v * t
        phi, conv = self.shapes(s, v)
        if self.profile is None:
            r = r_dot = 0.0
        else:
            r, slope = self._vertical(s)
            r_dot = slope * v
        out = (phi, conv, r, r_dot)
        if len(self._track_memo) >= 4:
            self._track_memo.pop(next(iter(self._track_memo)))
        self._track_memo[key] = out
        return out

    def _core(self, t: float, x: np.ndarray, v: float) -> tuple:
        """Contact kinematics, forces and accelerations at ``t``, ``x = [u, q, u', q']``, ``v``:
        the operations of the separate systems in their order (bit-for-bit the same)."""
        n, nm = self.n_dofs, self.n_modes
        u, q = x[:n], x[n : n + nm]
        ud, qd = x[n + nm : 2 * n + nm], x[2 * n + nm :]
        phi, conv, r, r_dot = self.track_at(t, v)
        tu, tud = self._t @ u, self._t @ ud
        w, wd = phi @ q, conv @ q + phi @ qd
        if self.profile is None:  # r = 0: the same values (up to the sign of a zero)
            d, d_dot = w - tu, wd - tud
        else:
            d, d_dot = w + r - tu, wd + r_dot - tud
        force = self._force(d, d_dot)
        # terms that are identically zero (a vehicle whose only spring is the contact, an
        # undamped bridge) are skipped: x - 0 is x
        vehicle_acc = self._gravity_acc + self._minv_tt @ force
        if self._vehicle_springs:
            vehicle_acc = vehicle_acc - self._minv_kc @ np.concatenate([u, ud])
        modal_acc = (-1.0 * force) @ phi * self._inv_mass - self._stiff * q
        if self._modal_damping:
            modal_acc = modal_acc - self._damp * qd
        return tu, tud, w, wd, r, force, d, d_dot, vehicle_acc, modal_acc

    def track_many(self, times: np.ndarray, v: float) -> tuple:
        """:meth:`track_at` for many times at once: ``phi``, ``conv`` (m, nc, N), ``r``,
        ``r'`` (m, nc)."""
        times = np.asarray(times, dtype=float)
        m, nc = times.size, self.n_contacts
        s = (self._s0 + v * times[:, None]).reshape(-1)
        phi, conv = self.shapes(s, np.full(s.size, v))
        if self.profile is None:
            r = r_dot = np.zeros((m, nc))
        else:
            r, slope = self.profile.vertical(s, np.tile(self.sides, m))
            r, r_dot = r.reshape(m, nc), (slope * v).reshape(m, nc)
        return phi.reshape(m, nc, -1), conv.reshape(m, nc, -1), r, r_dot

    def _core_many(self, times: np.ndarray, xs: np.ndarray, v: float) -> tuple:
        """:meth:`_core` for states ``xs`` (m, 2 (n + N)) at ``times`` (m,), vectorized."""
        n, nm = self.n_dofs, self.n_modes
        u, q = xs[:, :n], xs[:, n : n + nm]
        ud, qd = xs[:, n + nm : 2 * n + nm], xs[:, 2 * n + nm :]
        phi, conv, r, r_dot = self.track_many(times, v)
        tu, tud = u @ self._t.T, ud @ self._t.T
        w = np.einsum("mcn,mn->mc", phi, q)
        wd = np.einsum("mcn,mn->mc", conv, q) + np.einsum("mcn,mn->mc", phi, qd)
        d = w + r - tu
        d_dot = wd + r_dot - tud
        force = self._force(d, d_dot)
        vehicle_acc = (
            self._gravity_acc
            + force @ self._minv_tt.T
            - np.concatenate([u, ud], axis=1) @ self._minv_kc.T
        )
        modal_acc = (
            np.einsum("mc,mcn->mn", -1.0 * force, phi) * self._inv_mass
            - self._stiff * q
            - self._damp * qd
        )
        return tu, tud, w, wd, r, force, d, d_dot, vehicle_acc, modal_acc

    def _sensor_inputs(self, quantities: VbiQuantities) -> tuple[np.ndarray, ...]:
        """``q``, contact positions, upward deck forces ``-F`` and the vertical shapes at the
        contacts, from the cached quantities of one time or many (leading axis)."""
        nc = self.n_contacts
        s = quantities.points[..., :nc]
        phi = self.shapes(np.reshape(s, -1), 0.0)[0].reshape(*s.shape, self.n_modes)
        return quantities.modal, s, -1.0 * quantities.force, phi

    def _pack(self, t, v: float, core: tuple, q: np.ndarray | None = None) -> VbiQuantities:
        tu, tud, w, wd, r, force, d, d_dot, vehicle_acc, modal_acc = core
        in_contact = self.law.force(d, d_dot)[1]
        s = self._s0 + v * np.asarray(t)[..., None] if np.ndim(t) else self._s0 + v * t
        return VbiQuantities(
            np.concatenate([s, np.full(s.shape, v)], axis=-1),
            np.concatenate([tu, tud], axis=-1),
            np.concatenate([w, wd], axis=-1),
            force,
            d,
            np.asarray(in_contact, dtype=float),
            np.broadcast_to(r, force.shape).astype(float),
            vehicle_acc,
            modal_acc,
            q,
        )

    def _evaluate(self, t: float, x: np.ndarray, v: float) -> VbiQuantities:
        """All quantities at time ``t`` [s], state ``x = [u, q, u', q']`` and speed ``v``."""
        q = x[..., self.n_dofs : self.n_dofs + self.n_modes]
        return self._pack(t, v, self._core(t, x, v), q)

    def evaluate_many(self, times: np.ndarray, xs: np.ndarray, v: float) -> VbiQuantities:
        """All quantities at many ``times`` (m,) and states ``xs`` (m, 2 (n + N)) at once,
        each field with a leading axis of length m (the same equations as the ports, the
        products summed in another order: equal to rounding)."""
        times = np.asarray(times, dtype=float)
        xs = np.asarray(xs, dtype=float)
        q = xs[:, self.n_dofs : self.n_dofs + self.n_modes]
        return self._pack(times, v, self._core_many(times, xs, v), q)

    def output_values(self, times: np.ndarray, xs: np.ndarray, v: float) -> dict[str, np.ndarray]:
        """Every output port's value at many times: port name -> array (m, port size)."""
        xs = np.asarray(xs, dtype=float)
        quantities = self.evaluate_many(times, xs, v)
        return {
            name: np.asarray(fn(quantities if cached else xs), dtype=float).reshape(xs.shape[0], -1)
            for name, (fn, cached) in self._port_fns.items()
        }

    def _profile_lookup(self, profile):
        """``s -> (r, dr/ds)`` at the contacts: the profile of their side directly when all
        are on one side of a :class:`~vbi.track.irregularity.TrackIrregularity` (what its
        ``vertical`` returns then, without re-checking the sides every call)."""
        if profile is None:
            return None
        if isinstance(profile, TrackIrregularity):
            for side, rail in enumerate((profile.vertical_left, profile.vertical_right)):
                if rail is not None and np.all(self.sides == side):
                    return rail.evaluate
        sides = self.sides
        return lambda s: profile.vertical(s, sides)

    def _evaluate_context(self, context) -> VbiQuantities:
        return self._evaluate(
            context.get_time(),
            context.get_continuous_state_vector().CopyToVector(),
            self.speed(context),
        )

    def DoCalcTimeDerivatives(self, context, derivatives) -> None:
        x = context.get_continuous_state().CopyToVector()
        out = self._core(
            context.get_time(), x, context.get_numeric_parameter(self.speed_index).GetAtIndex(0)
        )
        derivatives.SetFromVector(np.concatenate([x[self.n_dofs + self.n_modes :], *out[-2:]]))

    # -- ports -------------------------------------------------------------------------------
    def _declare_output(self, name: str, size: int, fn, prerequisites):
        """An output port computing ``fn`` of the cached quantities (``prerequisites`` is the
        cache ticket) or of the state vector (state-only ports). ``fn`` also takes the
        quantities or states of many times (leading axis), for :meth:`output_values`."""
        cached = self._cache.ticket() in prerequisites
        self._port_fns[name] = (fn, cached)
        if cached:
            cache = self._cache

            def calc(context, output) -> None:
                output.SetFromVector(fn(cache.Eval(context)))

        else:

            def calc(context, output) -> None:
                output.SetFromVector(fn(context.get_continuous_state_vector().CopyToVector()))

        return self.DeclareVectorOutputPort(name, BasicVector(size), calc, prerequisites)

    def _wheel(self, x: np.ndarray) -> np.ndarray:
        n, nm = self.n_dofs, self.n_modes
        return np.concatenate(
            [_rows(self._t, x[..., :n]), _rows(self._t, x[..., n + nm : 2 * n + nm])], axis=-1
        )

    def _calc_contact_points(self, context, output) -> None:
        v = self.speed(context)
        s = self._s0 + v * context.get_time()
        output.SetFromVector(np.concatenate([s, np.full(self.n_contacts, v)]))

    # -- vehicle API (as LinearVehicle) ------------------------------------------------------
    def speed(self, context) -> float:
        """Forward speed [m/s] held in ``context``."""
        return float(context.get_numeric_parameter(self.speed_index).GetAtIndex(0))

    def set_speed(self, context, speed_mps: float) -> None:
        """Set the forward speed [m/s] in ``context``."""
        context.get_mutable_numeric_parameter(self.speed_index).SetAtIndex(0, float(speed_mps))

    def state_names(self) -> list[str]:
        """Names of the continuous state variables, in state order."""
        dofs = list(self.model.dof_names)
        modes = range(1, self.n_modes + 1)
        return (
            [f"vehicle_{k}" for k in dofs]
            + [f"bridge_q{k}" for k in modes]
            + [f"vehicle_{k}_rate" for k in dofs]
            + [f"bridge_qdot{k}" for k in modes]
        )


def _rows(matrix: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``matrix @ v`` for one vector, ``v @ matrix.T`` for a stack of them (leading axis)."""
    return matrix @ v if v.ndim == 1 else v @ matrix.T

"""``ModalBridge``: a bridge by modal superposition as a Drake LeafSystem.

State: modal coordinates ``q`` [m per unit shape] (generalized positions) and their rates
(generalized velocities). Modal equations (mass-weighted, uncoupled):

    m_n q_n'' + 2 zeta_n omega_n m_n q_n' + omega_n^2 m_n q_n = sum_i phi_n(s_i) F_i,

with ``F_i`` the vertical force on the deck [N, upward positive] at arc length ``s_i``.
The deck kinematics seen by a moving contact include the convective term:

    w(s_i)     = Phi(s_i) q
    dw/dt(s_i) = Phi(s_i) q' + s_i' Phi'(s_i) q.

Ports
-----
inputs
    ``contact_points`` (2 nc): arc lengths ``s`` [m] then speeds ``ds/dt`` [m/s].
    ``deck_forces`` (nc): vertical forces on the deck [N], upward positive.
outputs
    ``deck_kinematics`` (2 nc): ``w`` [m] then ``dw/dt`` [m/s] at the contacts (depends on the
    state and on ``contact_points`` only, so there is no algebraic loop through the contact).
    ``modal_coordinates`` (N): ``q``.
    ``sensor_displacements``, ``sensor_velocities`` (n_sensors): deck at the named sensor points
    [m, m/s] (state only). ``sensor_accelerations`` (n_sensors) [m/s^2] (depends on the forces).
    ``sensor_curvatures`` [1/m], ``sensor_strains`` [-] and, where ``EI`` is known,
    ``sensor_moments`` [N m] (n_fibres) at the sensors with a strain fibre (``fibres_m``):
    ``w''``, ``-z w''`` and ``EI w''`` (:mod:`vbi.systems.bridge_sensors`; ``w`` upward, so
    tension below the neutral axis under a sagging moment). With ``static_correction`` these
    and ``sensor_displacements`` add the mode-acceleration static correction, and then depend
    on the contact points and forces too.

Lateral and torsional motion (``directions`` with ``"lateral"`` and/or ``"torsion"``): the
modal model's lateral shapes (horizontal, to the left) and torsional shapes (rotation about the
tangent) of the reference line join the vertical ones, ``Q = Phi_v^T F_v + Phi_l^T F_l +
Phi_t^T M_t``. Extra ports (the vertical ones above are unchanged):

inputs
    ``deck_loads_3d`` (3 nc): ``F_v`` [N], ``F_l`` [N], ``M_t`` [N m] on the deck, in blocks of
    ``nc`` (e.g. :class:`~vbi.systems.tyre_contact.TyreTrackContact` ``deck_loads``). In this
    mode ``deck_forces`` and ``deck_loads_3d`` are each optional (summed when connected).
outputs
    ``deck_kinematics_3d`` (6 nc): ``[w_v, w_l, theta, w_v', w_l', theta']`` in blocks of ``nc``
    (with the convective terms; zero for a direction not in ``directions``).
    ``sensor_lateral_displacements``, ``sensor_lateral_accelerations`` (n_sensors) when
    ``"lateral"`` is in ``directions``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from bridges.modal_model import ModalModel, SineModeShapes, TabulatedModeShapes
from vbi.systems.bridge_sensors import BridgeSensors
from vbi.systems.modal_kernels import stacked_shapes


class ModalBridge(LeafSystem):
    """Modal-superposition bridge with moving contacts and named sensor points.

    Parameters
    ----------
    model : ModalModel
        Frequencies, modal masses, damping ratios and mode shapes.
    n_contacts : int
        Number of contact points the bridge is loaded through.
    directions : tuple of str
        Deck motions coupled to the contacts: ``"vertical"`` (always) and optionally
        ``"lateral"`` and ``"torsion"`` (the model must have those shapes).
    fibres_m : mapping of str to float, optional
        Strain fibre height ``z`` [m] above the neutral axis per sensor name (strain output);
        default the model's ``strain_fibres_m``.
    static_correction : bool, optional
        Static correction of the sensor displacements, curvatures, strains and moments;
        default the model's ``static_correction``.
    """

    def __init__(
        self,
        model: ModalModel,
        n_contacts: int,
        *,
        directions: tuple[str, ...] = ("vertical",),
        fibres_m: dict[str, float] | None = None,
        static_correction: bool | None = None,
    ) -> None:
        LeafSystem.__init__(self)
        if n_contacts < 1:
            raise ValueError(f"n_contacts = {n_contacts}: a bridge needs at least one contact")
        directions = tuple(directions)
        allowed = ("vertical", "lateral", "torsion")
        if "vertical" not in directions or not set(directions) <= set(allowed):
            raise ValueError(
                f"directions = {directions!r} is invalid: must contain 'vertical' and only "
                f"entries of {allowed}"
            )
        for d in directions:
            if getattr(model, d) is None:
                raise ValueError(f"directions contains {d!r} but the modal model has no {d} shapes")
        if directions != ("vertical",) and model.load_spread is not None:
            raise ValueError(
                f"directions = {directions!r}: a load spread (model.load_spread) acts on the "
                "vertical interface only"
            )
        self.directions = directions
        self.model = model
        self.n_modes = n = model.n_modes
        self.n_contacts = nc = n_contacts
        self.sensor_names = list(model.sensors_m)
        omega = model.omegas
        self._inv_mass = 1.0 / model.modal_masses_kg
        self._stiff = omega**2
        self._damp = 2.0 * model.damping_ratios * omega
        s_sens = np.array([model.sensors_m[k] for k in self.sensor_names], dtype=float)
        self._phi_sensor = model.sensor_rows(self.sensor_names)
        self._vertical_shapes = VerticalShapes(model)

        self.DeclareContinuousState(n, n, 0)
        self.contact_points_port = self.DeclareVectorInputPort("contact_points", 2 * nc)
        self.deck_forces_port = self.DeclareVectorInputPort("deck_forces", nc)
        # mode shapes and convective slopes (ds/dt dphi/ds) at the contacts: evaluated once per
        # change of the contact points
        self._shapes_cache = self.DeclareCacheEntry(
            "mode shapes at the contact points",
            ValueProducer(
                allocate=AbstractValue.Make((np.zeros((nc, n)), np.zeros((nc, n)))).Clone,
                calc=self._calc_shapes,
            ),
            {self.contact_points_port.ticket()},
        )
        state_only = {self.xc_ticket()}
        self.deck_kinematics_port = self.DeclareVectorOutputPort(
            "deck_kinematics",
            2 * nc,
            self._calc_deck_kinematics,
            {self.xc_ticket(), self.contact_points_port.ticket()},
        )
        self.modal_coordinates_port = self.DeclareVectorOutputPort(
            "modal_coordinates", n, self._calc_modal_coordinates, state_only
        )
        ns = len(self.sensor_names)
        self.sensors = BridgeSensors(model, fibres_m=fibres_m, static_correction=static_correction)
        self.strain_names = self.sensors.strain_names
        # with the static correction the sensors depend on the contact points and forces
        corrected = None if self.sensors.static_correction else state_only
        self.sensor_displacements_port = self.DeclareVectorOutputPort(
            "sensor_displacements",
            BasicVector(ns),
            self._calc_sensor_displacements,
            *([corrected] if corrected else []),
        )
        nf = len(self.strain_names)
        if nf:
            for name, fn in (
                ("sensor_curvatures", lambda k: k),
                ("sensor_strains", self.sensors.strains),
                *([("sensor_moments", self.sensors.moments)] if self.sensors.has_moments else []),
            ):
                port = self.DeclareVectorOutputPort(
                    name,
                    BasicVector(nf),
                    lambda c, o, fn=fn: o.SetFromVector(fn(self._sensor_curvatures(c))),
                    *([corrected] if corrected else []),
                )
                setattr(self, f"{name}_port", port)
        self.sensor_velocities_port = self.DeclareVectorOutputPort(
            "sensor_velocities", BasicVector(ns), self._calc_sensor_velocities, state_only
        )
        self.sensor_accelerations_port = self.DeclareVectorOutputPort(
            "sensor_accelerations", BasicVector(ns), self._calc_sensor_accelerations
        )
        self._three_d = directions != ("vertical",)
        if self._three_d:
            self._declare_3d(s_sens)

    def _declare_3d(self, s_sens: np.ndarray) -> None:
        nc, n = self.n_contacts, self.n_modes
        # rows [vertical; lateral; torsion] (zero blocks for directions not coupled)
        self._stacked = HermiteShapeTable.from_shapes(
            tuple(getattr(self.model, d) if d in self.directions else None for d in _DIRECTIONS)
        )
        self.deck_loads_3d_port = self.DeclareVectorInputPort("deck_loads_3d", 3 * nc)
        self._shapes3d_cache = self.DeclareCacheEntry(
            "vertical, lateral and torsional shapes at the contact points",
            ValueProducer(
                allocate=AbstractValue.Make((np.zeros((3 * nc, n)), np.zeros((3 * nc, n)))).Clone,
                calc=self._calc_shapes_3d,
            ),
            {self.contact_points_port.ticket()},
        )
        self.deck_kinematics_3d_port = self.DeclareVectorOutputPort(
            "deck_kinematics_3d",
            6 * nc,
            self._calc_deck_kinematics_3d,
            {self.xc_ticket(), self.contact_points_port.ticket()},
        )
        if "lateral" in self.directions:
            ns = len(self.sensor_names)
            lat = self.model.lateral
            self._phi_sensor_lat = lat.evaluate(s_sens)[0] if s_sens.size else np.zeros((0, n))
            self.sensor_lateral_displacements_port = self.DeclareVectorOutputPort(
                "sensor_lateral_displacements",
                BasicVector(ns),
                lambda c, o: o.SetFromVector(self._phi_sensor_lat @ self._state(c)[0]),
                {self.xc_ticket()},
            )
            self.sensor_lateral_accelerations_port = self.DeclareVectorOutputPort(
                "sensor_lateral_accelerations",
                BasicVector(ns),
                lambda c, o: o.SetFromVector(
                    self._phi_sensor_lat
                    @ self._modal_accelerations(c, c.get_continuous_state_vector().CopyToVector())
                ),
            )

    def _calc_shapes_3d(self, context, value) -> None:
        pts = self.contact_points_port.Eval(context)
        nc = self.n_contacts
        if self._stacked is not None:
            # one interpolation for all directions (same grid): rows [vertical; lateral; torsion]
            both = stacked_shapes(self._stacked, pts[:nc], pts[nc:], _HERMITE)
            value.set_value((both[0], both[1]))
            return
        phi_v, conv_v = self._shapes_cache.Eval(context)
        phis, convs = [phi_v], [conv_v]
        for d in ("lateral", "torsion"):
            if d in self.directions:
                phi, dphi = getattr(self.model, d).evaluate(pts[:nc])
                phis.append(phi)
                convs.append(dphi * pts[nc:, None])
            else:
                phis.append(np.zeros_like(phi_v))
                convs.append(np.zeros_like(phi_v))
        value.set_value((np.vstack(phis), np.vstack(convs)))

    def _calc_deck_kinematics_3d(self, context, output) -> None:
        phi, conv = self._shapes3d_cache.Eval(context)
        output.SetFromVector(_deck_kinematics(phi, conv, self._xc(context), self.n_modes))

    # -- helpers -----------------------------------------------------------------------------
    @staticmethod
    def _xc(context) -> np.ndarray:
        """The state ``[q; q']`` (a copy: the leaf's state is a view into the Diagram's)."""
        return context.get_continuous_state_vector().CopyToVector()

    def _state(self, context) -> tuple[np.ndarray, np.ndarray]:
        x = self._xc(context)
        return x[: self.n_modes], x[self.n_modes :]

    def _calc_shapes(self, context, value) -> None:
        pts = self.contact_points_port.Eval(context)
        nc = self.n_contacts
        value.set_value(self._vertical_shapes(pts[:nc], pts[nc:]))

    def _modal_accelerations(self, context, x: np.ndarray) -> np.ndarray:
        n = self.n_modes
        if self._three_d:
            modal_force = np.zeros(n)
            if self.deck_forces_port.HasValue(context):
                modal_force += (
                    self.deck_forces_port.Eval(context) @ self._shapes_cache.Eval(context)[0]
                )
            if self.deck_loads_3d_port.HasValue(context):
                phi3 = self._shapes3d_cache.Eval(context)[0]
                modal_force += self.deck_loads_3d_port.Eval(context) @ phi3
        else:
            phi = self._shapes_cache.Eval(context)[0]
            modal_force = self.deck_forces_port.Eval(context) @ phi
        return modal_force * self._inv_mass - self._stiff * x[:n] - self._damp * x[n:]

    def DoCalcTimeDerivatives(self, context, derivatives) -> None:
        x = self._xc(context)
        derivatives.get_mutable_vector().SetFromVector(
            np.concatenate([x[self.n_modes :], self._modal_accelerations(context, x)])
        )

    def _calc_deck_kinematics(self, context, output) -> None:
        phi, conv = self._shapes_cache.Eval(context)
        output.SetFromVector(_deck_kinematics(phi, conv, self._xc(context), self.n_modes))

    def _calc_modal_coordinates(self, context, output) -> None:
        output.SetFromVector(self._state(context)[0])

    def _calc_sensor_displacements(self, context, output) -> None:
        if not self.sensors.static_correction:
            output.SetFromVector(self._phi_sensor @ self._state(context)[0])
            return
        output.SetFromVector(self.sensors.displacements(*self._sensor_inputs(context)))

    def _sensor_curvatures(self, context) -> np.ndarray:
        if not self.sensors.static_correction:
            return self.sensors.curvatures(self._state(context)[0])
        return self.sensors.curvatures(*self._sensor_inputs(context))

    def _sensor_inputs(self, context) -> tuple[np.ndarray, ...]:
        """``q``, contact positions, upward vertical deck forces and vertical shapes at the
        contacts (what the static correction reads)."""
        nc = self.n_contacts
        force = np.zeros(nc)
        if not self._three_d or self.deck_forces_port.HasValue(context):
            force = force + self.deck_forces_port.Eval(context)
        if self._three_d and self.deck_loads_3d_port.HasValue(context):
            force = force + self.deck_loads_3d_port.Eval(context)[:nc]
        s = self.contact_points_port.Eval(context)[:nc]
        return self._state(context)[0], s, force, self._shapes_cache.Eval(context)[0]

    def _calc_sensor_velocities(self, context, output) -> None:
        output.SetFromVector(self._phi_sensor @ self._state(context)[1])

    def _calc_sensor_accelerations(self, context, output) -> None:
        output.SetFromVector(
            self._phi_sensor @ self._modal_accelerations(context, self._xc(context))
        )

    def shapes_many(self, s: np.ndarray, s_dot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Vertical shapes ``phi`` [-] and convective slopes [1/s] at contacts ``s`` [m] moving
        at ``s_dot`` [m/s], both (m, nc): two arrays (m, nc, N) (the shapes cache of many
        samples at once)."""
        m, nc = np.shape(s)
        phi, conv = self._vertical_shapes(np.reshape(s, -1), np.reshape(s_dot, -1))
        return phi.reshape(m, nc, -1), conv.reshape(m, nc, -1)

    def modal_load(self, force: np.ndarray, phi: np.ndarray) -> np.ndarray:
        """Modal accelerations of the deck forces alone, ``Phi(s)^T F / m_n`` [m/s^2 per unit
        shape] (m, N), for upward forces ``force`` [N] (m, nc) and shapes ``phi`` (m, nc, N)
        (a vertical-only bridge)."""
        return np.einsum("mc,mcn->mn", force, phi) * self._inv_mass

    def output_values(
        self, q: np.ndarray, q_dot: np.ndarray, s: np.ndarray, s_dot: np.ndarray, force: np.ndarray
    ) -> dict[str, np.ndarray]:
        """The vertical bridge's outputs for many samples at once, by output port name.

        Parameters
        ----------
        q, q_dot : ndarray (m, N)
            Modal coordinates [m per unit shape] and their rates [1/s ...].
        s, s_dot : ndarray (m, nc)
            Contact arc lengths [m] and rates [m/s] (the ``contact_points`` input).
        force : ndarray (m, nc)
            Upward vertical forces on the deck [N] (the ``deck_forces`` input).

        Returns
        -------
        dict of str to ndarray (m, size)
            Each output port's value at every sample: the same quantities the ports compute
            from a context (a test holds them equal), for a vertical-only bridge.
        """
        if self._three_d:
            raise ValueError("output_values evaluates a vertical-only bridge")
        phi, conv = self.shapes_many(s, s_dot)
        acc = self.modal_load(force, phi) - self._stiff * q - self._damp * q_dot
        sensors = self.sensors
        inputs = (q, s, force, phi) if sensors.static_correction else (q,)
        out = {
            "modal_coordinates": q,
            "deck_kinematics": np.concatenate(
                [
                    np.einsum("mcn,mn->mc", phi, q),
                    np.einsum("mcn,mn->mc", phi, q_dot) + np.einsum("mcn,mn->mc", conv, q),
                ],
                axis=1,
            ),
            "sensor_displacements": sensors.displacements(*inputs),
            "sensor_velocities": q_dot @ self._phi_sensor.T,
            "sensor_accelerations": acc @ self._phi_sensor.T,
        }
        if self.strain_names:
            curvature = sensors.curvatures(*inputs)
            out["sensor_curvatures"] = curvature
            out["sensor_strains"] = sensors.strains(curvature)
            if sensors.has_moments:
                out["sensor_moments"] = sensors.moments(curvature)
        return out

    def state_names(self) -> list[str]:
        """Names of the continuous state variables, in state order."""
        return [f"bridge_q{k + 1}" for k in range(self.n_modes)] + [
            f"bridge_qdot{k + 1}" for k in range(self.n_modes)
        ]


_DIRECTIONS = ("vertical", "lateral", "torsion")

# Cubic Hermite basis on t in [0, 1] in powers [1, t, t^2, t^3]: columns 0-3 the value weights
# of [y_i, h m_i, y_i+1, h m_i+1], columns 4-7 their t-derivatives.
_HERMITE = np.array(
    [
        [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0, -6.0, -4.0, 6.0, -2.0],
        [-3.0, -2.0, 3.0, -1.0, 6.0, 3.0, -6.0, 3.0],
        [2.0, 1.0, -2.0, 1.0, 0.0, 0.0, 0.0, 0.0],
    ]
)


class VerticalShapes:
    """Vertical mode shapes ``phi`` and convective slopes ``s' dphi/ds`` at moving contacts.

    The one evaluation :class:`ModalBridge` and the fused
    :class:`~vbi.systems.vertical_vbi.VerticalVbi` share: a :class:`HermiteShapeTable` for
    tabulated shapes, the model's own ``evaluate`` (e.g. the analytic sines of simply supported
    spans) otherwise. With a load spread (:attr:`ModalModel.load_spread`) these are the spread
    shapes :attr:`ModalModel.contact_vertical`, so generalized forces and the deck a wheel sees
    use the same spread; the sensors keep the point shapes.

    Parameters
    ----------
    model : ModalModel
        The bridge's modal model (its ``vertical`` shapes).
    """

    def __init__(self, model: ModalModel) -> None:
        # the shapes a contact acts through: spread by the rail and sleepers when the model
        # has a load spread (bridges.modal_model.ModalModel.contact_vertical)
        shapes = model.contact_vertical
        self._shapes = shapes
        self._table = HermiteShapeTable.from_shapes((shapes,))
        self._one_span = None
        if (
            isinstance(shapes, SineModeShapes)
            and np.all(shapes.span_start_m == shapes.span_start_m[0])
            and np.all(shapes.span_length_m == shapes.span_length_m[0])
        ):
            # every mode on one simply supported span: (start, length, wavenumbers)
            self._one_span = (
                float(shapes.span_start_m[0]),
                float(shapes.span_length_m[0]),
                shapes.wavenumber_per_m,
            )

    def __call__(self, s: np.ndarray, s_dot: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """``phi`` [-] and ``s_dot dphi/ds`` [1/s] at arc lengths ``s`` [m] moving at ``s_dot``
        [m/s] (one per point, or one for all), each of shape ``(len(s), n_modes)``."""
        if self._table is not None:
            both = self._table.evaluate(s, np.broadcast_to(s_dot, s.shape))
            return both[0], both[1]
        if self._one_span is not None:
            start, length, k = self._one_span
            x = s - start
            if x.min() >= 0.0 and x.max() <= length:
                # all points on the span: SineModeShapes.evaluate without its masks (all ones),
                # the same floating-point operations otherwise
                kx = k * x[:, None]
                phi, dphi = np.sin(kx), np.cos(kx)
                dphi *= k
                dphi *= s_dot[:, None] if np.ndim(s_dot) else s_dot
                return phi, dphi
        phi, dphi = self._shapes.evaluate(s)
        dphi *= s_dot[:, None] if np.ndim(s_dot) else s_dot
        return phi, dphi


def _deck_kinematics(phi: np.ndarray, conv: np.ndarray, x: np.ndarray, n: int) -> np.ndarray:
    """``[phi q; phi q' + conv q]`` for shapes ``phi`` and convective slopes ``conv`` (m, n)."""
    q = x[:n]
    out = np.concatenate([phi @ q, conv @ q])
    out[phi.shape[0] :] += phi @ x[n:]
    return out


class HermiteShapeTable:
    """Tabulated mode shapes of one or more directions on a common grid, evaluated together.

    The same cubic Hermite interpolant and end tapers as
    :meth:`bridges.modal_model.TabulatedModeShapes.evaluate`, arranged for the bridge's hot
    path: per contact one gather of the packed interval rows of all directions, the basis
    weights of the values and of the convective slopes ``ds/dt dphi/ds`` from one small
    matmul (the tapers beyond the grid ends are weights on the end rows), and one batched
    matmul for all contacts, directions and modes.

    Parameters
    ----------
    s_m : ndarray, (n_grid,)
        Grid arc lengths [m], strictly increasing.
    values, slopes : ndarray, (n_grid, n_blocks * n_modes)
        Shapes [-] and ``dphi/ds`` [1/m] of the blocks side by side.
    n_blocks : int
        Number of direction blocks.
    taper_m : float
        Length of the linear ramps to zero beyond the grid ends [m].
    """

    def __init__(
        self, s_m: np.ndarray, values: np.ndarray, slopes: np.ndarray, n_blocks: int, taper_m: float
    ) -> None:
        grid = np.asarray(s_m, dtype=float)
        self.s_m, self.taper_m, self.n_blocks = grid, float(taper_m), int(n_blocks)
        self.n_modes = values.shape[1] // self.n_blocks
        self._h = np.diff(grid)
        h = self._h[:, None]
        packed = np.stack([values[:-1], h * slopes[:-1], values[1:], h * slopes[1:]], axis=1)
        self._rows = np.ascontiguousarray(packed.reshape(grid.size - 1, -1))
        self._inner = grid[1:-1].copy()

    @classmethod
    def from_shapes(cls, shapes: Sequence[TabulatedModeShapes | None]) -> HermiteShapeTable | None:
        """Table of ``shapes`` (``None``: a zero block), or ``None`` unless all the given ones
        are :class:`TabulatedModeShapes` on one grid with one taper."""
        given = [s for s in shapes if s is not None]
        if not given or not all(isinstance(s, TabulatedModeShapes) for s in given):
            return None
        first = given[0]
        if any(
            s.s_m.shape != first.s_m.shape
            or not np.array_equal(s.s_m, first.s_m)
            or s.taper_m != first.taper_m
            or s.n_modes != first.n_modes
            for s in given
        ):
            return None
        zero = np.zeros_like(first.values)
        return cls(
            first.s_m,
            np.hstack([zero if s is None else s.values for s in shapes]),
            np.hstack([zero if s is None else s.slopes for s in shapes]),
            len(shapes),
            first.taper_m,
        )

    def evaluate(self, s: np.ndarray, s_dot: np.ndarray) -> np.ndarray:
        """Shapes and convective slopes at the contacts.

        Parameters
        ----------
        s : ndarray, (nc,)
            Arc lengths of the contacts [m].
        s_dot : ndarray, (nc,)
            Their rates [m/s].

        Returns
        -------
        ndarray, (2, n_blocks * nc, n_modes)
            ``[phi; s_dot dphi/ds]`` [-, 1/s], rows block by block (``nc`` rows per block).
        """
        grid = self.s_m
        nc = s.shape[0]
        i = self._inner.searchsorted(s, "right")  # interval, clipped to the first and last
        h = self._h[i]
        powers = np.empty((4, nc))
        powers[0] = 1.0
        t = np.divide(s - grid[i], h, out=powers[1])
        np.multiply(t, t, out=powers[2])
        np.multiply(powers[2], t, out=powers[3])
        w = powers.T @ _HERMITE
        w[:, 4:] *= (s_dot / h)[:, None]
        before, after = s < grid[0], s > grid[-1]
        off = before | after
        if off.any():
            # linear ramps to zero over taper_m beyond each end: weights of the end samples
            k = np.flatnonzero(off)
            first = before[k]
            ramp = np.maximum(
                1.0 - np.where(first, grid[0] - s[k], s[k] - grid[-1]) / self.taper_m, 0.0
            )
            rate = np.where(ramp > 0.0, s_dot[k] / self.taper_m, 0.0)
            col = np.where(first, 0, 2)
            w[k] = 0.0
            w[k, col] = ramp
            w[k, col + 4] = np.where(first, rate, -rate)
        rows = self._rows.take(i, axis=0).reshape(nc, 4, -1)
        out = np.matmul(w.reshape(nc, 2, 4), rows)  # (nc, 2, blocks * modes)
        b, n = self.n_blocks, self.n_modes
        return out.reshape(nc, 2, b, n).transpose(1, 2, 0, 3).reshape(2, b * nc, n)

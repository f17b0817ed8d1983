"""``WheelTrackContact``: vertical wheel-track (tyre-running-surface) contact for all wheels.

For contact ``i`` at arc length ``s_i`` the deflection (interpenetration, positive in
compression) and its rate are

    d_i  = w_i + r(s_i) - z_i
    d_i' = w_i' + r'(s_i) s_i' - z_i'

with ``w_i`` the deck displacement (from the bridge), ``r`` the track irregularity (elevation,
upward positive) and ``z_i`` the wheel contact-point displacement (from the vehicle). The radial
law (linear, polynomial, IWTCM, Hertz; :mod:`vbi.contact.radial`) gives the force ``F_i``
pushing the wheel up and the deck down; lift-off gives zero force and is reported.

All contacts are computed in one vectorized call per evaluation, stored in a cache entry that
every output port reads.

Ports
-----
inputs
    ``contact_points`` (2 nc): ``s`` [m] then ``ds/dt`` [m/s].
    ``wheel_kinematics`` (2 nc): wheel contact-point displacement [m] then velocity [m/s].
    ``deck_kinematics`` (2 nc): deck displacement [m] then velocity [m/s] at the contacts.
    ``irregularity_input`` (2 nc, only with ``irregularity_input=True``): an irregularity
    ``r_i`` [m] then its rate ``dr_i/dt`` [m/s] under each contact, added to the profile's
    (the linearization's input: :mod:`vbi.linearize`).
outputs
    ``wheel_forces`` (nc): force on the wheels [N], upward positive.
    ``deck_forces`` (nc): force on the deck [N], upward positive (``-wheel_forces``).
    ``contact_deflections`` (nc): ``d`` [m]. ``contact_status`` (nc): 1 in contact, 0 lifted off.
    ``irregularity`` (nc): ``r(s_i)`` [m].
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer

from vbi.contact.radial import RadialLaw


class VerticalProfile(Protocol):
    """Anything that gives the vertical irregularity at many contact points at once."""

    def vertical(self, s: np.ndarray, side: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Elevation [m] and slope [-] at arc lengths ``s`` on rail/side ``side`` (0 left)."""
        ...


class WheelTrackContact(LeafSystem):
    """Vertical contact between ``nc`` wheels and the running surface.

    Parameters
    ----------
    law : RadialLaw
        Radial law with per-contact parameters.
    n_contacts : int
        Number of contacts.
    profile : VerticalProfile, optional
        Track irregularity; ``None`` for a smooth track.
    sides : array_like of int, optional
        Side (0 left, 1 right) of each contact for the irregularity lookup; default left.
    irregularity_input : bool
        Declare the ``irregularity_input`` port (module docstring).
    """

    def __init__(
        self,
        law: RadialLaw,
        n_contacts: int,
        *,
        profile: VerticalProfile | None = None,
        sides: np.ndarray | None = None,
        irregularity_input: bool = False,
    ) -> None:
        LeafSystem.__init__(self)
        self.law = law
        self.n_contacts = nc = int(n_contacts)
        self.profile = profile
        self.sides = np.zeros(nc, dtype=int) if sides is None else np.asarray(sides, dtype=int)
        self.contact_points_port = self.DeclareVectorInputPort("contact_points", 2 * nc)
        self.wheel_kinematics_port = self.DeclareVectorInputPort("wheel_kinematics", 2 * nc)
        self.deck_kinematics_port = self.DeclareVectorInputPort("deck_kinematics", 2 * nc)
        tickets = {
            self.contact_points_port.ticket(),
            self.wheel_kinematics_port.ticket(),
            self.deck_kinematics_port.ticket(),
        }
        self.irregularity_input_port = None
        if irregularity_input:
            self.irregularity_input_port = self.DeclareVectorInputPort("irregularity_input", 2 * nc)
            tickets.add(self.irregularity_input_port.ticket())
        model = AbstractValue.Make(np.zeros((5, nc)))
        self._cache = self.DeclareCacheEntry(
            "contact forces, deflections, status, irregularity",
            ValueProducer(allocate=model.Clone, calc=self._calc_contacts),
            tickets,
        )
        prereq = {self._cache.ticket()}
        self.wheel_forces_port = self.DeclareVectorOutputPort(
            "wheel_forces", nc, self._output_row(0, 1.0), prereq
        )
        self.deck_forces_port = self.DeclareVectorOutputPort(
            "deck_forces", nc, self._output_row(0, -1.0), prereq
        )
        self.contact_deflections_port = self.DeclareVectorOutputPort(
            "contact_deflections", nc, self._output_row(1, 1.0), prereq
        )
        self.contact_status_port = self.DeclareVectorOutputPort(
            "contact_status", nc, self._output_row(2, 1.0), prereq
        )
        self.irregularity_port = self.DeclareVectorOutputPort(
            "irregularity", nc, self._output_row(3, 1.0), prereq
        )

    def evaluate(
        self,
        points: np.ndarray,
        wheel: np.ndarray,
        deck: np.ndarray,
        extra: np.ndarray | None = None,
    ) -> np.ndarray:
        """Contact quantities for stacked inputs (the same computation as the cache entry).

        ``extra`` (2 nc): the ``irregularity_input`` values, added to the profile's.
        Returns an array (5, nc): force [N], deflection [m], status, irregularity [m],
        deflection rate [m/s].
        """
        nc = self.n_contacts
        s, s_dot = points[:nc], points[nc:]
        if self.profile is None:
            r = r_dot = 0.0
        else:
            r, slope = self.profile.vertical(s, self.sides)
            r_dot = slope * s_dot
        if extra is not None:
            r, r_dot = r + extra[:nc], r_dot + extra[nc:]
        d = deck[:nc] + r - wheel[:nc]
        d_dot = deck[nc:] + r_dot - wheel[nc:]
        force, in_contact = self.law.force(d, d_dot)
        out = np.empty((5, nc))
        out[0], out[1], out[2], out[3], out[4] = force, d, in_contact, r, d_dot
        return out

    def _calc_contacts(self, context, value) -> None:
        extra = None
        if self.irregularity_input_port is not None:
            extra = self.irregularity_input_port.Eval(context)
        value.set_value(
            self.evaluate(
                self.contact_points_port.Eval(context),
                self.wheel_kinematics_port.Eval(context),
                self.deck_kinematics_port.Eval(context),
                extra,
            )
        )

    def _output_row(self, row: int, sign: float):
        cache = self._cache

        def calc(context, output) -> None:
            output.SetFromVector(sign * cache.Eval(context)[row])

        return calc

    def state_names(self) -> list[str]:
        return []

"""``TyreTrackContact``: 3D contact of rubber tyres with the running surfaces and side faces.

One LeafSystem joins a multibody vehicle (a Drake ``MultibodyPlant``) to the track or bridge:
from the plant's state it finds, for every tyre, its contact point on its surface in the canted
track frame at the tyre's own arc length ``s_i`` (:meth:`Alignment.project`, warm-started),
the deflection and its rate, the slip velocities, slip angle and camber; it evaluates the tyre
laws (a radial law of :mod:`vbi.contact.radial` for every tyre, FIALA or linear slip forces of
:mod:`vbi.contact.fiala` for driving tyres) and returns the generalized forces ``J^T F`` for the
plant's ``applied_generalized_force`` input, the loads on the deck for the bridge and every
tyre's forces for logging.

Geometry
--------
Track frame at ``s`` (DESIGN.md section 3; :mod:`vbi.track.geometry`): tangent ``t``, canted
lateral ``n_c`` (left), canted up ``u_c``. Every tyre is a rigid disc (centre ``C``, spin axis
``a``, unloaded radius ``R``) touching a plane of the beam: a *running surface* ``z_c = offset``
(driving tyres) or a *side face* ``y_c = offset`` (guide and stabilizing tyres), in the canted
frame at ``s_i``. ``normal_sign`` orients the surface normal ``N = sign E`` (``E = u_c`` or
``n_c``) from the surface towards the tyre. With ``h`` the height of ``C`` above the displaced
surface along ``N``, the deflection (disc penetration at its lowest point, as Chrono's
``DiscTerrainCollision``) and the contact point are::

    delta = R sqrt(1 - (N . a)^2) - h,        P = C - R (N - (N . a) a) / |N - (N . a) a|

and the rate is ``delta' = -N . (v_P - v_deck(P))`` plus the cant-rate and irregularity terms
(for a disc on a plane the penetration rate is the normal velocity of the body point at ``P``).
The contact frame is ``x = a x N / |a x N|`` (heading), ``y = N x x``, ``z = N``; the slip
velocities are those of the body point at ``P`` relative to the deck. Camber is
``asin(N . a)``.

Surface motion
--------------
Deck kinematics follow :class:`bridges.modal_model.ModalModel` and the bridge line sampler:
``w_v`` vertical (global up ``Z``), ``w_l`` lateral (horizontal normal ``n``, left), ``theta``
rotation about ``t``, of the bridge's reference line at height ``reference_height_m`` above the
track-frame origin. A surface point at uncanted offsets ``(y_h, z_h)`` from the reference line
moves by ``(w_l - theta z_h) n + (w_v + theta y_h) Z``. Irregularities shift a running surface
along ``u_c`` by the vertical profile and a side face along ``n_c`` by the lateral profile
(positive to the left), of the tyre's ``side`` (0 left, 1 right).

Loads on the deck per contact (the reaction of the tyre force ``f`` at ``P``): ``F_v = -f . Z``,
``F_l = -f . n`` and the torque about the reference line ``M_t = -(y_h f . Z - z_h f . n)``
(virtual work of the rigid cross-section motion above). Longitudinal forces and the aligning
moments are not passed to the deck (no longitudinal or yaw deck modes).

Prescribed travel
-----------------
:class:`PrescribedTravel` imposes ``s(t) = s0 + V t`` on one carrier body by a stiff servo along
the tangent at the body origin's own projection, ``F = -m w^2 (s - s0 - V t) - 2 zeta m w
(s' - V)``, applied at the body origin: lateral, vertical, roll, pitch and yaw stay free, and the
centripetal and gyroscopic terms come from the multibody dynamics of the body moving along the
curved path.

Ports
-----
inputs
    ``plant_state`` (nq + nv): the plant's ``state`` output ``[q; v]``.
    ``deck_kinematics`` (6 nt, optional): ``[w_v, w_l, theta, w_v', w_l', theta']`` in blocks of
    ``nt`` (the 3D output of :class:`~vbi.systems.modal_bridge.ModalBridge`); zero (rigid
    track) when not connected.
    ``wheel_spin`` (nt, optional): spin [rad/s] about ``+a`` of every tyre (used for driving
    tyres); free rolling (``kappa = 0``) when not connected.
outputs
    ``generalized_forces`` (nv): for the plant's ``applied_generalized_force`` input.
    ``contact_points`` (2 nt): ``s`` [m] then ``ds/dt`` [m/s] (plant state only: no loop
    through the bridge).
    ``deck_loads`` (3 nt): ``F_v`` [N], ``F_l`` [N], ``M_t`` [N m] on the deck.
    ``tyre_forces`` (4 nt): ``Fx, Fy, Fz, Mz`` [N, N m] on each tyre in its contact frame
    (``Fz`` the radial force, positive in compression).
    ``contact_status`` (nt): 1 in contact, 0 lifted off.
    ``contact_kinematics`` (6 nt): deflection [m], its rate [m/s], slip angle [rad],
    longitudinal slip [-], camber [rad], forward speed [m/s].

Two cache entries: the kinematics (plant state only; feeds ``contact_points``) and the forces
(kinematics, deck, spin, time, parameters; feeds every other output). Each is one vectorized
computation over all tyres.

Modules
-------
The contact is split by job; every name stays importable from here:

* :mod:`vbi.systems.tyre_set`: the description (:class:`TyreSet`, :class:`TyreLaws`,
  :class:`PrescribedTravel`, ``RUNNING`` / ``FACE``);
* :mod:`vbi.systems.carriers`: the carrier bodies' kinematics and ``J^T`` maps
  (:class:`FloatingChainCarriers`, :class:`~vbi.systems.carriers.PlantCarriers`);
* :mod:`vbi.systems.tyre_kinematics`: :class:`ContactKinematics` from the plant state;
* :mod:`vbi.systems.tyre_forces`: the laws, :class:`TyreContactResult`, ``J^T F`` and the deck
  loads;
* this module: the ``LeafSystem``, its ports and cache entries.

References
----------
.. [1] Seed 003, section 2.3, eqs 20-28 (radial IWTCM law, FIALA slip forces) and eq 29 (yaw
   moment balance of a bogie in a curve).
.. [2] Seed 001, sections 2.2 and 3.2 (driving, steering and stabilizing tyres on the running
   surface and the side faces of the beam; superelevation).
.. [3] Project Chrono, ``ChFialaTire`` and ``ChTire::DiscTerrainCollision`` (disc-plane contact).
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import (
    BasicVector,
    LeafSystem,
    NumericParameterIndex,
    ValueProducer,
)

from vbi.systems.carriers import Carriers, FloatingChainCarriers
from vbi.systems.tyre_defects import TyreOutOfRound
from vbi.systems.tyre_forces import TyreContactResult, TyreForces
from vbi.systems.tyre_kinematics import ContactKinematics, TyreKinematics
from vbi.systems.tyre_set import (
    FACE,
    RUNNING,
    SLIP_MODELS,
    Irregularity,
    PrescribedTravel,
    TyreLaws,
    TyreSet,
)
from vbi.track.geometry import Alignment

__all__ = [
    "FACE",
    "RUNNING",
    "SLIP_MODELS",
    "ContactKinematics",
    "FloatingChainCarriers",
    "Irregularity",
    "PrescribedTravel",
    "TyreContactResult",
    "TyreLaws",
    "TyreSet",
    "TyreTrackContact",
]


class TyreTrackContact(LeafSystem):
    """3D tyre-track contact of a multibody vehicle (see the module docstring).

    Parameters
    ----------
    alignment : Alignment
        Track centreline with cant.
    tyres : TyreSet
        The tyres and their surfaces.
    carriers : FloatingChainCarriers or vbi.systems.carriers.PlantCarriers
        How the plant state gives the poses and velocities of the tyre-carrying bodies (any
        :class:`vbi.systems.carriers.Carriers`: closed-form six-joint chains from the world, or
        bodies of any plant topology through Drake's poses and Jacobians).
    laws : TyreLaws
        Radial and slip laws.
    irregularity : Irregularity, optional
        Vertical and lateral profiles; ``None`` for a smooth track.
    travel : PrescribedTravel, optional
        Prescribed motion along the track of one carrier body.
    out_of_round : TyreOutOfRound, optional
        Harmonic radius deviations of out-of-round tyres (:mod:`vbi.systems.tyre_defects`).
    reference_height_m : float
        Height of the bridge's modal reference line above the track-frame origin [m] (torsion
        lever arms).
    projection_tol_m : float
        ``tol_m`` of :meth:`Alignment.project` (warm-started from the previous evaluation).
    compiled : bool
        Evaluate with the compiled kernels of :mod:`vbi.systems.tyre_kernels` where they apply
        (numba installed; the forces also need radial laws that merge into one polynomial
        law); ``False`` keeps the numpy reference code.
    """

    def __init__(
        self,
        alignment: Alignment,
        tyres: TyreSet,
        carriers: FloatingChainCarriers | Carriers,
        laws: TyreLaws,
        *,
        irregularity: Irregularity | None = None,
        travel: PrescribedTravel | None = None,
        out_of_round: TyreOutOfRound | None = None,
        reference_height_m: float = 0.0,
        projection_tol_m: float = 1e-3,
        compiled: bool = True,
    ) -> None:
        LeafSystem.__init__(self)
        self.alignment, self.tyres, self.carriers, self.laws = alignment, tyres, carriers, laws
        self.irregularity, self.travel = irregularity, travel
        self.reference_height_m = float(reference_height_m)
        self.projection_tol_m = float(projection_tol_m)
        nt, nb = tyres.n, carriers.n_bodies
        if np.any(tyres.carrier >= nb) or (travel is not None and travel.body >= nb):
            raise ValueError(f"carrier index out of range: there are {nb} carrier bodies")
        covered = np.sort(np.concatenate([np.asarray(i, int) for _, i in laws.radial]))
        if not np.array_equal(covered, np.arange(nt)):
            raise ValueError("TyreLaws.radial must cover every tyre exactly once")
        self.n_tyres = nt
        self._kinematics = TyreKinematics(
            alignment,
            tyres,
            carriers,
            travel=travel,
            reference_height_m=self.reference_height_m,
            projection_tol_m=self.projection_tol_m,
            compiled=compiled,
        )
        self._forces = TyreForces(
            tyres,
            laws,
            carriers,
            irregularity=irregularity,
            travel=travel,
            out_of_round=out_of_round,
            compiled=compiled,
        )

        nx = carriers.n_positions + carriers.n_velocities
        self.plant_state_port = self.DeclareVectorInputPort("plant_state", nx)
        self.deck_kinematics_port = self.DeclareVectorInputPort("deck_kinematics", 6 * nt)
        self.wheel_spin_port = self.DeclareVectorInputPort("wheel_spin", nt)
        v0 = 0.0 if travel is None else travel.speed_mps
        s0 = 0.0 if travel is None else travel.start_m
        self._travel_param = self.DeclareNumericParameter(BasicVector([v0, s0]))
        self._kin_cache = self.DeclareCacheEntry(
            "tyre kinematics",
            ValueProducer(allocate=AbstractValue.Make(object()).Clone, calc=self._calc_kin),
            {self.plant_state_port.ticket()},
        )
        self._force_cache = self.DeclareCacheEntry(
            "tyre forces",
            ValueProducer(allocate=AbstractValue.Make(object()).Clone, calc=self._calc_forces),
            {
                self._kin_cache.ticket(),
                self.deck_kinematics_port.ticket(),
                self.wheel_spin_port.ticket(),
                self.time_ticket(),
                self.numeric_parameter_ticket(NumericParameterIndex(self._travel_param)),
            },
        )
        kin, frc = {self._kin_cache.ticket()}, {self._force_cache.ticket()}
        nv = carriers.n_velocities
        self.generalized_forces_port = self.DeclareVectorOutputPort(
            "generalized_forces", nv, self._out(lambda r: r.generalized_forces), frc
        )
        self.contact_points_port = self.DeclareVectorOutputPort(
            "contact_points", 2 * nt, self._out_kin, kin
        )
        self.deck_loads_port = self.DeclareVectorOutputPort(
            "deck_loads", 3 * nt, self._out(lambda r: r.deck_loads.ravel()), frc
        )
        self.tyre_forces_port = self.DeclareVectorOutputPort(
            "tyre_forces",
            4 * nt,
            self._out(lambda r: np.concatenate([r.Fx, r.Fy, r.Fz, r.Mz])),
            frc,
        )
        self.contact_status_port = self.DeclareVectorOutputPort(
            "contact_status", nt, self._out(lambda r: r.in_contact.astype(float)), frc
        )
        self.contact_kinematics_port = self.DeclareVectorOutputPort(
            "contact_kinematics",
            6 * nt,
            self._out(
                lambda r: np.concatenate(
                    [
                        r.deflection,
                        r.deflection_rate,
                        r.slip_angle,
                        r.longitudinal_slip,
                        r.kinematics.camber,
                        r.kinematics.vx,
                    ]
                )
            ),
            frc,
        )

    # ------------------------------------------------------------------ parameters
    def set_travel(self, context, *, speed_mps: float | None = None, start_m: float | None = None):
        """Change the prescribed speed [m/s] and/or start arc length [m] in ``context``."""
        p = context.get_mutable_numeric_parameter(0)
        if speed_mps is not None:
            p.SetAtIndex(0, float(speed_mps))
        if start_m is not None:
            p.SetAtIndex(1, float(start_m))

    def travel_values(self, context) -> tuple[float, float]:
        """Prescribed ``(speed_mps, start_m)`` in ``context``."""
        v = context.get_numeric_parameter(0).get_value()
        return float(v[0]), float(v[1])

    # ------------------------------------------------------------------ evaluation
    def kinematics(self, x: np.ndarray, t: float = 0.0) -> ContactKinematics:
        """Contact geometry and rigid-track deflections from the plant state ``x`` at ``t`` [s]
        (:class:`~vbi.systems.tyre_kinematics.TyreKinematics`).

        ``t`` only predicts the warm start of the projection from the previous call.
        """
        return self._kinematics(x, t)

    def forces(
        self,
        kin: ContactKinematics,
        *,
        deck: np.ndarray | None = None,
        wheel_spin: np.ndarray | None = None,
        time_s: float = 0.0,
        speed_mps: float = 0.0,
        start_m: float = 0.0,
    ) -> TyreContactResult:
        """Tyre forces, generalized forces and deck loads for the kinematics ``kin``
        (:class:`~vbi.systems.tyre_forces.TyreForces`).

        Parameters
        ----------
        kin : ContactKinematics
            From :meth:`kinematics`.
        deck : array_like, (6 nt,), optional
            Deck kinematics ``[w_v, w_l, theta, w_v', w_l', theta']`` in blocks [m, rad, m/s,
            rad/s]; rigid track if ``None``.
        wheel_spin : array_like, (nt,), optional
            Spin [rad/s] of every tyre; free rolling (``kappa = 0``) if ``None``.
        time_s, speed_mps, start_m : float
            Time [s] and prescribed travel ``s = start_m + speed_mps t`` of the servo.
        """
        return self._forces(
            kin,
            deck=deck,
            wheel_spin=wheel_spin,
            time_s=time_s,
            speed_mps=speed_mps,
            start_m=start_m,
        )

    def evaluate(
        self,
        plant_state: np.ndarray,
        *,
        time_s: float = 0.0,
        deck: np.ndarray | None = None,
        wheel_spin: np.ndarray | None = None,
        speed_mps: float | None = None,
        start_m: float | None = None,
    ) -> TyreContactResult:
        """The cache computation for given inputs (for tests and post-processing).

        ``speed_mps`` and ``start_m`` default to the :class:`PrescribedTravel` values.
        """
        tr = self.travel
        v = speed_mps if speed_mps is not None else (tr.speed_mps if tr else 0.0)
        s0 = start_m if start_m is not None else (tr.start_m if tr else 0.0)
        kin = self.kinematics(plant_state, time_s)
        return self.forces(
            kin, deck=deck, wheel_spin=wheel_spin, time_s=time_s, speed_mps=v, start_m=s0
        )

    # ------------------------------------------------------------------ Drake plumbing
    def _calc_kin(self, context, value) -> None:
        value.set_value(self.kinematics(self.plant_state_port.Eval(context), context.get_time()))

    def _calc_forces(self, context, value) -> None:
        kin = self._kin_cache.Eval(context)
        deck = (
            self.deck_kinematics_port.Eval(context)
            if self.deck_kinematics_port.HasValue(context)
            else None
        )
        spin = (
            self.wheel_spin_port.Eval(context) if self.wheel_spin_port.HasValue(context) else None
        )
        v, s0 = context.get_numeric_parameter(0).get_value()
        value.set_value(
            self.forces(
                kin,
                deck=deck,
                wheel_spin=spin,
                time_s=context.get_time(),
                speed_mps=v,
                start_m=s0,
            )
        )

    def _out(self, getter):
        cache = self._force_cache

        def calc(context, output) -> None:
            output.SetFromVector(getter(cache.Eval(context)))

        return calc

    def _out_kin(self, context, output) -> None:
        kin = self._kin_cache.Eval(context)
        output.SetFromVector(np.concatenate([kin.s, kin.s_dot]))

    def state_names(self) -> list[str]:
        return []

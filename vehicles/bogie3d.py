"""A single rigid monorail bogie in 3D: Drake ``MultibodyPlant`` with 4 driving and 4 guide tyres.

The bogie is one rigid body attached to the world by six joints (prismatic X, Y, Z; revolute
yaw, roll, pitch: no quaternions, ``q`` and ``v`` have the same size). Four driving tyres run on
the running surfaces of the beam (the bottom flanges inside the box girder of a suspended
monorail), four guide tyres are pressed with a preload against the side faces (the inner faces
of the webs for ``guide_faces = "inner"``, the outer faces of a straddle beam for ``"outer"``).
:class:`~vbi.systems.tyre_contact.TyreTrackContact` computes all tyre forces.

Prescribed forward speed: ``s(t) = s0 + V t`` of the bogie's centre of mass is imposed by a stiff
servo along the track tangent (:class:`~vbi.systems.tyre_contact.PrescribedTravel`, natural
frequency ``servo_frequency_hz``, critically damped) applied at the centre of mass; lateral,
vertical, roll, pitch and yaw are free, and the driving tyres roll freely (``kappa = 0``, no
traction moment). The centripetal force in a curve is the multibody dynamics of the body moving
on the curved path, carried by the guide and driving tyres; no curve terms are added by hand.

Body frame ``B``: origin at the centre of mass, ``x`` forward, ``y`` left, ``z`` up; in the
nominal pose ``B`` is parallel to the canted track frame. Tyre order (``TYRE_NAMES``): driving
front-left, front-right, rear-left, rear-right, then the guide tyres in the same order.

References
----------
.. [1] Seed 003, sections 2.1 and 2.3 (bogie with four driving and four guide tyres; IWTCM and
   FIALA tyres), section 5 (R = 100 m at 30 km/h, eq 29), section 5.2 (0.6 m lateral distance
   of the driving tyres). Its parameter tables (Table A1) are missing from the seed copy: the
   other values are estimates, marked in each field's ``source``.
.. [2] Seed 001, section 2.2 (guide tyres as radial springs on the side faces of the beam).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    PrismaticJoint,
    RevoluteJoint,
    RotationalInertia,
    SpatialInertia,
)
from pydrake.systems.framework import DiagramBuilder

from vbi.config import ScenarioError, choice
from vbi.contact.radial import IWTCM_K1_N_PER_M, IWTCM_K2_N_PER_M2, RadialLaw
from vbi.equilibrium import solve_static_equilibrium
from vbi.systems.tyre_contact import (
    FACE,
    RUNNING,
    FloatingChainCarriers,
    PrescribedTravel,
    TyreLaws,
    TyreSet,
    TyreTrackContact,
)
from vbi.systems.tyre_defects import tyre_out_of_round
from vbi.track.geometry import Alignment
from vehicles.tyre_parameters import EST as _EST
from vehicles.tyre_parameters import TyreParameters, driving_tyre_fiala
from vehicles.tyre_parameters import param as _p

TYRE_MODELS = ("linear", "fiala", "iwtcm")
TYRE_NAMES = tuple(
    f"{kind}_{end}_{side}"
    for kind in ("drive", "guide")
    for end in ("front", "rear")
    for side in ("left", "right")
)
DRIVING = np.arange(4)
GUIDE = np.arange(4, 8)
JOINTS = ("x", "y", "z", "yaw", "roll", "pitch")


@dataclass(frozen=True)
class BogieParameters(TyreParameters):
    """Rigid bogie with four driving and four guide tyres (SI units; a source per field).

    Lengths are in the body frame (origin at the centre of mass) or above the running surface.
    """

    mass_kg: float = _p(
        9000.0,
        "mass of the rigid body",
        _EST + "bogie frame ~3.5 t plus half a normal-load car body lumped rigidly (single-bogie "
        "model; static driving-tyre load ~22 kN, cf. seed 003 sec. 5.1: outer tyre 7.8 kN min.)",
    )
    roll_inertia_kg_m2: float = _p(1600.0, "Ixx about the CoM", _EST + "box 2.5 x 1.2 x 0.8 m")
    pitch_inertia_kg_m2: float = _p(5200.0, "Iyy about the CoM", _EST + "box 2.5 x 1.2 x 0.8 m")
    yaw_inertia_kg_m2: float = _p(5800.0, "Izz about the CoM", _EST + "box 2.5 x 1.2 x 0.8 m")
    cg_height_m: float = _p(
        0.45, "CoM height above the running surface with unloaded tyres", _EST + "layout"
    )
    guide_faces: str = choice(
        "'inner': inside a box beam (suspended); 'outer': outside a straddle beam",
        ("inner", "outer"),
        "inner",
    )

    @property
    def contact_names(self) -> tuple[str, ...]:
        """The tyre names (``contact.wheel_out_of_round`` entries name one)."""
        return TYRE_NAMES

    @property
    def wheel_radius_m(self) -> float:
        """Rolling radius of the driving tyres [m] (their wheel orders)."""
        return float(self.driving_radius_m)


def tyre_set(p: BogieParameters) -> TyreSet:
    """The eight tyres of the bogie on the running surfaces (``z_c = 0``) and side faces."""
    lt, b, lg = p.driving_half_wheelbase_m, p.driving_half_track_m, p.guide_half_wheelbase_m
    fwd = np.array([1.0, 1.0, -1.0, -1.0])
    left = np.array([1.0, -1.0, 1.0, -1.0])
    zd = p.driving_radius_m - p.cg_height_m
    zg = p.guide_height_m - p.cg_height_m
    inner = p.guide_faces == "inner"
    # normal from the face to the tyre along n_c: -1 on the left inner face, +1 on the right
    nu = -left if inner else left
    w = p.guide_face_half_width_m
    reach = p.guide_radius_m - p.guide_preload_deflection_m
    yg = left * (w - reach) if inner else left * (w + reach)
    centres = np.concatenate(
        [
            np.column_stack([lt * fwd, b * left, np.full(4, zd)]),
            np.column_stack([lg * fwd, yg, np.full(4, zg)]),
        ]
    )
    axes = np.concatenate(
        [np.tile([0.0, 1.0, 0.0], (4, 1)), np.column_stack([np.zeros((4, 2)), -nu])]
    )
    return TyreSet(
        names=TYRE_NAMES,
        carrier=np.zeros(8, dtype=int),
        centre_m=centres,
        axis=axes,
        radius_m=np.r_[np.full(4, p.driving_radius_m), np.full(4, p.guide_radius_m)],
        surface=np.r_[np.full(4, RUNNING), np.full(4, FACE)],
        offset_m=np.r_[np.zeros(4), left * w],
        normal_sign=np.r_[np.ones(4), nu],
        side=np.r_[(left < 0).astype(int), (left < 0).astype(int)],
        slip=np.r_[np.ones(4, dtype=bool), np.zeros(4, dtype=bool)],
    )


def tyre_laws(
    p: BogieParameters,
    tyre_model: str = "iwtcm",
    radial_stiffness_N_per_m: float | None = None,
    radial_quadratic_N_per_m2: float | None = None,
) -> TyreLaws:
    """Radial and slip laws for ``tyre_model``.

    ``"linear"``: constant radial stiffness and linear slip forces (point-contact tyre);
    ``"fiala"``: constant radial stiffness and FIALA slip forces (classic FIALA, seed 003 sec. 4);
    ``"iwtcm"``: IWTCM radial law ``F = 2.91e8 s^2 + 2.80e6 s`` (seed 003 eqs 20-22) and FIALA
    slip forces. The guide tyres are linear with their preload in every case.
    ``radial_quadratic_N_per_m2`` adds ``k2 s^2`` to the linear and FIALA radial laws (with
    the IWTCM's ``k1`` and ``k2`` it is the IWTCM).
    """
    if tyre_model not in TYRE_MODELS:
        raise ScenarioError(
            f"contact.tyre_model = {tyre_model!r} is not allowed: use {TYRE_MODELS}"
        )
    if tyre_model == "iwtcm":
        if radial_stiffness_N_per_m is not None:
            raise ScenarioError(
                "contact.tyre_radial_stiffness_N_per_m does not apply to tyre_model = 'iwtcm' "
                "(its radial law is fixed by seed 003 eq 20)"
            )
        if radial_quadratic_N_per_m2 is not None:
            raise ScenarioError(
                "contact.tyre_quadratic_stiffness_N_per_m2 does not apply to tyre_model = "
                "'iwtcm' (its radial law is fixed by seed 003 eq 20)"
            )
        k1, k2 = IWTCM_K1_N_PER_M, IWTCM_K2_N_PER_M2
    else:
        k1 = radial_stiffness_N_per_m or p.driving_radial_stiffness_N_per_m
        k2 = float(radial_quadratic_N_per_m2 or 0.0)
    ones = np.ones(4)
    drive = RadialLaw(
        "polynomial", k1 * ones, k2 * ones, p.driving_radial_damping_Ns_per_m * ones, np.zeros(4)
    )
    guide = RadialLaw(
        "polynomial",
        p.guide_stiffness_N_per_m * ones,
        np.zeros(4),
        p.guide_damping_Ns_per_m * ones,
        np.zeros(4),
    )
    fiala = driving_tyre_fiala(
        p, "BogieParameters (estimates)", rolling_resistance_m=p.rolling_resistance_m
    )
    return TyreLaws(
        radial=((drive, DRIVING), (guide, GUIDE)),
        fiala=fiala,
        slip_model="linear" if tyre_model == "linear" else "fiala",
    )


def tyre_model_from_config(contact, default: str = "iwtcm") -> tuple[str, float | None]:
    """``(tyre_model, radial stiffness)`` from a :class:`vbi.scenario.ContactConfig`.

    Unset keys give ``default`` (the IWTCM, the tyre of seed 003) and the vehicle's stiffness.
    """
    model = getattr(contact, "tyre_model", None) or default
    return model, getattr(contact, "tyre_radial_stiffness_N_per_m", None)


@dataclass
class Bogie3D:
    """Handles on a bogie added to a DiagramBuilder by :func:`add_bogie`."""

    plant: MultibodyPlant
    contact: TyreTrackContact
    params: BogieParameters
    alignment: Alignment
    tyre_model: str
    gravity_mps2: float

    @property
    def tyre_names(self) -> tuple[str, ...]:
        return TYRE_NAMES

    def _plant_context(self, root):
        return self.plant.GetMyMutableContextFromRoot(root)

    def static_deflection_m(self) -> float:
        """Driving-tyre deflection [m] carrying a quarter of the weight (initial guess)."""
        law = self.contact.laws.radial[0][0]
        return float(law.static_deflection(self.params.mass_kg * self.gravity_mps2 / 4.0)[0])

    def set_pose_on_track(self, root_context, s_m: float | None = None) -> None:
        """Nominal pose at arc length ``s_m`` (default: the travel start), at rest.

        The body frame is parallel to the canted track frame, the centre of mass on the
        centreline at ``cg_height_m`` less the static tyre deflection above the running surface.
        """
        cctx = self.contact.GetMyContextFromRoot(root_context)
        s = self.contact.travel_values(cctx)[1] if s_m is None else float(s_m)
        pos, frame = self.alignment.position_and_frame(np.array([s]))
        z = self.params.cg_height_m - self.static_deflection_m()
        o = pos[0] + z * frame[0][:, 2]
        heading = float(self.alignment.heading(s))
        cant = float(self.alignment.cant(s))
        ctx = self._plant_context(root_context)
        self.plant.SetPositions(ctx, np.r_[o, heading, -cant, 0.0])
        self.plant.SetVelocities(ctx, np.zeros(6))

    def set_travel_velocity(self, root_context) -> None:
        """Velocities of a body moving with the track frame at the prescribed speed.

        ``v = V (1 - kappa y_h) t``, ``yaw' = V kappa`` and ``roll' = -V dphi/ds`` at the
        current projection of the centre of mass (the servo's reference speed).
        """
        cctx = self.contact.GetMyContextFromRoot(root_context)
        speed = self.contact.travel_values(cctx)[0]
        ctx = self._plant_context(root_context)
        q = self.plant.GetPositions(ctx)
        s, y, z = self.alignment.project(q[:3])
        k = float(self.alignment.curvature(s))
        phi = float(self.alignment.cant(s))
        h = 1e-3
        dphi = float(self.alignment.cant(s + h) - self.alignment.cant(s - h)) / (2 * h)
        y_h = y * np.cos(phi) + z * np.sin(phi)
        t = self.alignment.tangent(s)
        v = np.r_[speed * (1.0 - k * y_h) * t, speed * k, -speed * dphi, 0.0]
        self.plant.SetVelocities(ctx, v)

    def static_equilibrium(self, diagram, root_context, **kwargs) -> int:
        """Static equilibrium under gravity with :func:`vbi.equilibrium.solve_static_equilibrium`.

        Newton on all generalized positions of ``diagram`` (the bogie's six joints, and the
        bridge's modal coordinates if connected) with zero velocities; the prescribed speed is
        set to zero meanwhile, so the servo holds ``s = s0``. Returns the Newton iterations.
        """
        cctx = self.contact.GetMyMutableContextFromRoot(root_context)
        speed, _ = self.contact.travel_values(cctx)
        self.contact.set_travel(cctx, speed_mps=0.0)
        try:  # speed held at zero; the caller's pose is the Newton start
            return solve_static_equilibrium(
                diagram, root_context, gravity_mps2=self.gravity_mps2, **kwargs
            )
        finally:
            self.contact.set_travel(cctx, speed_mps=speed)


def build_plant(p: BogieParameters, gravity_mps2: float = 9.81) -> tuple[MultibodyPlant, list]:
    """Continuous-time plant: world -> X, Y, Z prismatic -> yaw, roll, pitch revolute -> body.

    The five intermediate links are massless; the chain's last body carries the bogie's mass
    and central inertia.
    """
    plant = MultibodyPlant(0.0)
    axes = np.eye(3)[[0, 1, 2, 2, 0, 1]]
    inertia = SpatialInertia.MakeFromCentralInertia(
        p.mass_kg,
        np.zeros(3),
        RotationalInertia(p.roll_inertia_kg_m2, p.pitch_inertia_kg_m2, p.yaw_inertia_kg_m2),
    )
    parent = plant.world_body()
    joints = []
    for i, name in enumerate(JOINTS):
        body_name = "bogie" if i == 5 else f"bogie_link_{name}"
        body = plant.AddRigidBody(body_name, inertia if i == 5 else SpatialInertia.Zero())
        cls = PrismaticJoint if i < 3 else RevoluteJoint
        joints.append(
            plant.AddJoint(cls(f"bogie_{name}", parent.body_frame(), body.body_frame(), axes[i]))
        )
        parent = body
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, -gravity_mps2])
    plant.Finalize()
    return plant, joints


def add_bogie(
    builder: DiagramBuilder,
    alignment: Alignment,
    params: BogieParameters | None = None,
    *,
    speed_mps: float,
    start_m: float,
    tyre_model: str = "iwtcm",
    radial_stiffness_N_per_m: float | None = None,
    irregularity=None,
    gravity_mps2: float = 9.81,
    servo_frequency_hz: float = 2.0,
    reference_height_m: float = 0.0,
    wheel_out_of_round: Sequence[dict] = (),
    radial_quadratic_N_per_m2: float | None = None,
) -> Bogie3D:
    """Add the bogie plant and its :class:`TyreTrackContact` to ``builder`` and connect them.

    Parameters
    ----------
    builder : DiagramBuilder
    alignment : Alignment
        Track the bogie runs on.
    params : BogieParameters, optional
    speed_mps : float
        Prescribed forward speed [m/s].
    start_m : float
        Arc length of the centre of mass at ``t = 0`` [m].
    tyre_model : str
        ``"linear"``, ``"fiala"`` or ``"iwtcm"`` (:func:`tyre_laws`).
    radial_stiffness_N_per_m : float, optional
        Driving-tyre radial stiffness of the linear and FIALA models [N/m].
    irregularity : TrackIrregularity, optional
    gravity_mps2 : float
    servo_frequency_hz : float
        Natural frequency of the prescribed-travel servo [Hz].
    reference_height_m : float
        Height of the bridge's modal reference line above the running surface [m].
    wheel_out_of_round : sequence of dict
        ``contact.wheel_out_of_round`` tables ``{wheel = <tyre name>, order, amplitude_m,
        phase_rad}`` (:mod:`vbi.systems.tyre_defects`); the phase is that at ``t = 0``, when
        a tyre is at ``start_m`` plus its design position on the bogie.
    radial_quadratic_N_per_m2 : float, optional
        Driving-tyre ``k2`` of the linear and FIALA models [N/m^2] (:func:`tyre_laws`).
    """
    p = params or BogieParameters()
    plant, joints = build_plant(p, gravity_mps2)
    tyres = tyre_set(p)
    plant = builder.AddNamedSystem("bogie_plant", plant)
    carriers = FloatingChainCarriers(
        [[j.position_start() for j in joints]],
        [[j.velocity_start() for j in joints]],
        plant.num_positions(),
        plant.num_velocities(),
    )
    travel = PrescribedTravel(
        speed_mps=speed_mps, start_m=start_m, mass_kg=p.mass_kg, frequency_hz=servo_frequency_hz
    )
    contact = builder.AddNamedSystem(
        "bogie_contact",
        TyreTrackContact(
            alignment,
            tyres,
            carriers,
            tyre_laws(p, tyre_model, radial_stiffness_N_per_m, radial_quadratic_N_per_m2),
            irregularity=irregularity,
            travel=travel,
            out_of_round=tyre_out_of_round(
                tyres, wheel_out_of_round, start_m + tyres.centre_m[:, 0]
            ),
            reference_height_m=reference_height_m,
        ),
    )
    builder.Connect(plant.get_state_output_port(), contact.plant_state_port)
    builder.Connect(
        contact.generalized_forces_port, plant.get_applied_generalized_force_input_port()
    )
    return Bogie3D(plant, contact, p, alignment, tyre_model, gravity_mps2)


def connect_bridge(builder: DiagramBuilder, bogie: Bogie3D, bridge) -> None:
    """Wire a 3D :class:`~vbi.systems.modal_bridge.ModalBridge` (one contact per tyre)."""
    c = bogie.contact
    builder.Connect(c.contact_points_port, bridge.contact_points_port)
    builder.Connect(bridge.deck_kinematics_3d_port, c.deck_kinematics_port)
    builder.Connect(c.deck_loads_port, bridge.deck_loads_3d_port)

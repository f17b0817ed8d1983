"""The rigid-body EMU trailer coach of seed 002 (Indian Railways AC/EMU/T, broad gauge).

Seed 002 (Gangadharan, Sujatha & Ramamurti 2008), sec. 2.2 and Figure 3: a car body and two
bogies, each with bounce ``z``, roll ``phi`` and pitch ``theta``, and four wheelsets with
bounce and roll: 3 + 3 + 3 + 4 x 2 = **17 DOFs** for the vertical response. Following the same
section (weak vertical-lateral coupling, Garg & Dukkipati 1984), the lateral response uses a
separate model of lateral ``y``, roll and yaw ``psi`` of the car body and the bogies (9 DOFs)
with the wheelsets as kinematic inputs.

Geometry and damping come from the paper; every other value is an estimate, marked in the
field's ``doc`` with its reason (the paper gives no masses or stiffnesses; its thesis
reference, Gangadharan 2001, is not available).

Sourced from seed 002
    * Table 1: bogie centre distance ``b2 = b5 = 14.63`` m, bogie wheelbase ``b1 = b6 = 2.896``
      m, coach length 20.726 m (so the wheel offsets 0, 2.896, 14.63, 17.526 m).
    * Sec. 2: broad gauge 1676 mm; per bogie four primary coil springs with dashpots (one per
      axle box) and a secondary stage of four coil spring sets and two vertical dampers.
    * Sec. 3: primary damping 200 N s/cm = 2.0e4 N s/m per primary suspension (axle box),
      secondary damping 600 N s/cm = 6.0e4 N s/m per secondary damper (one per bogie side).
    * Sec. 6: running speed 45 km/h.

Conventions
-----------
Axes ``x`` forward, ``y`` to the left, ``z`` up; car body centre at ``x = 0``, bogie 1 (front)
at ``x = +L``. A point ``(x, y)`` of a body moves vertically by ``z + y phi + x theta`` (roll
positive left side up, pitch nose-up positive, as :mod:`vehicles.linear_models`) and a point
``(x, h)`` (``h`` above the body's centre of mass) laterally by ``y - h phi + x psi``.
Contacts (vertical model): wheel-rail contact points of wheelset ``k`` at ``y = +-b0``, left
first; their rail is given by :attr:`CoachVerticalModel.contact_sides`.

References
----------
.. [002] K.V. Gangadharan, C. Sujatha, V. Ramamurti, Dynamic response of railroad vehicles: a
   frequency domain approach, Int. J. Heavy Vehicle Systems 15(1), 2008, pp. 65-81.
.. [GD] V.K. Garg, R.V. Dukkipati, Dynamics of Railway Vehicle Systems, Academic Press 1984
   (ch. 4-5: vertical and lateral rigid-body models of a bogie vehicle).
.. [Z] W. Zhai, Vehicle-Track Coupled Dynamics, Springer 2020, eq. 2.43 (Hertz constant).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vbi.config import non_negative, positive, value
from vbi.frequency.linear_system import RigidTrackModel
from vbi.systems.linear_vehicle import LinearVehicleModel
from vehicles.linear_effects import LinearEffectParameters
from vehicles.linear_models import hertz_constant

__all__ = [
    "CoachParameters",
    "CoachVerticalModel",
    "LATERAL_DOFS",
    "VERTICAL_DOFS",
    "coach_lateral",
    "coach_seed002_vertical",
    "wheelset_offsets_m",
]

#: seed 002 Table 1 [m]
BOGIE_CENTRE_DISTANCE_M = 14.63
BOGIE_WHEELBASE_M = 2.896
COACH_LENGTH_M = 20.726
#: seed 002 sec. 6 [m/s]
SPEED_MPS = 45.0 / 3.6

VERTICAL_DOFS = (
    "body_z",
    "body_roll",
    "body_pitch",
    "bogie1_z",
    "bogie1_roll",
    "bogie1_pitch",
    "bogie2_z",
    "bogie2_roll",
    "bogie2_pitch",
    "wheelset1_z",
    "wheelset1_roll",
    "wheelset2_z",
    "wheelset2_roll",
    "wheelset3_z",
    "wheelset3_roll",
    "wheelset4_z",
    "wheelset4_roll",
)
LATERAL_DOFS = (
    "body_y",
    "body_roll",
    "body_yaw",
    "bogie1_y",
    "bogie1_roll",
    "bogie1_yaw",
    "bogie2_y",
    "bogie2_roll",
    "bogie2_yaw",
)

_EST = "estimate: "


@dataclass(frozen=True)
class CoachParameters(LinearEffectParameters):
    """Seed 002's EMU trailer coach: geometry and dampers from the paper, the rest estimated.

    Stiffnesses and dampers are per element: ``primary_*`` per axle box (four per bogie),
    ``secondary_*`` per bogie side (two per bogie; a side's two spring sets together).
    """

    # --- geometry (seed 002 Table 1, sec. 2)
    bogie_centre_distance_m: float = positive(
        "distance between the bogie centres (seed 002 Table 1, b2)", BOGIE_CENTRE_DISTANCE_M
    )
    bogie_wheelbase_m: float = positive("bogie wheelbase (seed 002 Table 1, b1)", BOGIE_WHEELBASE_M)
    contact_half_spacing_m: float = positive(
        _EST + "half distance between the wheel-rail contact points: 1676 mm broad gauge "
        "(seed 002 sec. 2) plus about 70 mm to the tread contact",
        0.873,
    )
    primary_half_spacing_m: float = positive(
        _EST + "half lateral distance of the primary springs (axle boxes outside the wheels)",
        1.08,
    )
    secondary_half_spacing_m: float = positive(
        _EST + "half lateral distance of the secondary spring sets and dampers (bolster)", 1.0
    )
    wheel_radius_m: float = positive(
        _EST + "wheel rolling radius, 915 mm new broad-gauge coach wheel", 0.4575
    )
    body_cg_height_m: float = positive(_EST + "car body centre of mass above rail", 1.9)
    secondary_height_m: float = positive(
        _EST + "height of the secondary lateral force line (mid bolster springs) above rail",
        0.85,
    )
    bogie_cg_height_m: float = positive(_EST + "bogie centre of mass above rail", 0.65)
    # --- masses (all estimates)
    body_mass_kg: float = positive(
        _EST + "car body of an EMU trailer coach, about 22 t tare plus about 8 t of passengers "
        "(suburban service)",
        30000.0,
    )
    body_roll_inertia_kg_m2: float = positive(
        _EST + "m (W^2 + H^2) / 12 with width 3.66 m, height 2.9 m", 5.45e4
    )
    body_pitch_inertia_kg_m2: float = positive(
        _EST + "m (L^2 + H^2) / 12 with length 20.726 m, height 2.9 m", 1.095e6
    )
    body_yaw_inertia_kg_m2: float = positive(
        _EST + "m (L^2 + W^2) / 12 with length 20.726 m, width 3.66 m", 1.107e6
    )
    bogie_mass_kg: float = positive(_EST + "bogie frame with bolster, without wheelsets", 2600.0)
    bogie_roll_inertia_kg_m2: float = positive(_EST + "bogie roll inertia", 1700.0)
    bogie_pitch_inertia_kg_m2: float = positive(_EST + "bogie pitch inertia", 2000.0)
    bogie_yaw_inertia_kg_m2: float = positive(_EST + "bogie yaw inertia", 3000.0)
    wheelset_mass_kg: float = positive(_EST + "broad-gauge coach wheelset with axle boxes", 1350.0)
    wheelset_roll_inertia_kg_m2: float = positive(
        _EST + "two 915 mm wheels at +-0.84 m plus the axle", 700.0
    )
    # --- vertical suspension
    primary_stiffness_N_per_m: float = positive(
        _EST + "primary coil spring per axle box: about 40 mm static deflection", 1.1e6
    )
    primary_damping_Ns_per_m: float = non_negative(
        "primary dashpot per axle box, 200 N s/cm (seed 002 sec. 3)", 2.0e4
    )
    secondary_stiffness_N_per_m: float = positive(
        _EST + "secondary spring sets per bogie side: about 0.19 m static deflection, car "
        "body bounce near 1 Hz (seed 002 Table 2's first peak, 0.966 Hz)",
        3.8e5,
    )
    secondary_damping_Ns_per_m: float = non_negative(
        "secondary vertical damper per bogie side, 600 N s/cm (seed 002 sec. 3)", 6.0e4
    )
    # --- lateral suspension (lateral model only)
    primary_lateral_stiffness_N_per_m: float = positive(
        _EST + "primary lateral stiffness per axle box (spring shear and axle-box guide)", 2.0e6
    )
    primary_longitudinal_stiffness_N_per_m: float = positive(
        _EST + "primary longitudinal stiffness per axle box (axle-box guide)", 5.0e6
    )
    secondary_lateral_stiffness_N_per_m: float = positive(
        _EST + "secondary lateral stiffness per bogie side: swing-link pendulum, side load "
        "over a 0.4 m hanger, about 0.18 MN/m",
        2.0e5,
    )
    secondary_lateral_damping_Ns_per_m: float = non_negative(
        _EST + "equivalent viscous damping of the secondary lateral stage per side (friction; "
        "no lateral damper in seed 002)",
        1.5e4,
    )
    secondary_longitudinal_stiffness_N_per_m: float = positive(
        _EST + "secondary longitudinal stiffness per bogie side (body-bogie yaw restraint)", 2.0e5
    )
    source: str = value(
        "where the values come from",
        "seed 002 Table 1 and sec. 2-3 (geometry, gauge, dampers); the rest estimates (see "
        "each field)",
    )


@dataclass(frozen=True)
class CoachVerticalModel(LinearVehicleModel):
    """A :class:`LinearVehicleModel` with the rail of each contact (0 left, 1 right).

    The Diagram's :class:`~vbi.systems.wheel_track.WheelTrackContact` takes ``sides`` for its
    irregularity look-up; :func:`vbi.frequency.linear_system.rigid_track_model` reads them
    for the left/right coherence of the inputs.
    """

    contact_sides: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))

    def __post_init__(self) -> None:
        super().__post_init__()
        sides = np.asarray(self.contact_sides)
        if sides.shape != (self.n_contacts,) or not np.all((sides == 0) | (sides == 1)):
            raise ValueError(f"contact_sides must hold {self.n_contacts} entries of 0 or 1")


def wheelset_offsets_m(p: CoachParameters) -> np.ndarray:
    """Distance of wheelsets 1-4 behind wheelset 1 [m] (seed 002 Table 1: 0, b1, b2, b3)."""
    lb, wb = p.bogie_centre_distance_m, p.bogie_wheelbase_m
    return np.array([0.0, wb, lb, lb + wb])


def _x_positions(p: CoachParameters) -> tuple[np.ndarray, np.ndarray]:
    """Bogie centres (2,) and wheelset positions relative to their bogie (4,) along x [m]."""
    half_l, half_w = 0.5 * p.bogie_centre_distance_m, 0.5 * p.bogie_wheelbase_m
    return np.array([half_l, -half_l]), np.array([half_w, -half_w, half_w, -half_w])


def _vertical_point(n: int, base: int, x: float, y: float, with_pitch: bool = True) -> np.ndarray:
    """Vertical displacement of point ``(x, y)`` of the body whose DOFs start at ``base``:
    ``z + y phi (+ x theta)``."""
    v = np.zeros(n)
    v[base] = 1.0
    v[base + 1] = y
    if with_pitch:
        v[base + 2] = x
    return v


def _springs(n: int, pairs: list[tuple[float, np.ndarray]]) -> np.ndarray:
    """Sum of ``k b b^T`` over (coefficient, connection vector)."""
    out = np.zeros((n, n))
    for k, b in pairs:
        out += k * np.outer(b, b)
    return out


def coach_seed002_vertical(p: CoachParameters) -> CoachVerticalModel:
    """The 17-DOF vertical model of seed 002 (Figure 3) as a :class:`LinearVehicleModel`.

    DOFs ``VERTICAL_DOFS``; eight contacts (``wheelset1_left``, ``wheelset1_right``, ...)
    with the Hertz law of the wheel radius (seed 004 eq 1 / Zhai 2020 eq 2.43), offsets
    behind wheelset 1 from seed 002 Table 1.
    """

    n = len(VERTICAL_DOFS)
    bogie_x, axle_x = _x_positions(p)
    body, bogies, wheelsets = 0, (3, 6), (9, 11, 13, 15)
    bs, bp, b0 = p.secondary_half_spacing_m, p.primary_half_spacing_m, p.contact_half_spacing_m
    secondary, primary = [], []
    for i, bogie in enumerate(bogies):
        for y in (bs, -bs):
            secondary.append(
                _vertical_point(n, body, bogie_x[i], y) - _vertical_point(n, bogie, 0.0, y)
            )
    for k, ws in enumerate(wheelsets):
        bogie = bogies[k // 2]
        for y in (bp, -bp):
            top = _vertical_point(n, bogie, axle_x[k], y)
            primary.append(top - _vertical_point(n, ws, 0.0, y, with_pitch=False))
    stiffness = _springs(
        n,
        [(p.secondary_stiffness_N_per_m, b) for b in secondary]
        + [(p.primary_stiffness_N_per_m, b) for b in primary],
    )
    damping = _springs(
        n,
        [(p.secondary_damping_Ns_per_m, b) for b in secondary]
        + [(p.primary_damping_Ns_per_m, b) for b in primary],
    )
    body_m = (p.body_mass_kg, p.body_roll_inertia_kg_m2, p.body_pitch_inertia_kg_m2)
    bogie_m = (p.bogie_mass_kg, p.bogie_roll_inertia_kg_m2, p.bogie_pitch_inertia_kg_m2)
    mass = np.diag(
        [*body_m, *bogie_m, *bogie_m, *[p.wheelset_mass_kg, p.wheelset_roll_inertia_kg_m2] * 4]
    )
    contact_map = np.zeros((8, n))
    names, sides = [], []
    for k, ws in enumerate(wheelsets):
        for j, (side, y) in enumerate((("left", b0), ("right", -b0))):
            contact_map[2 * k + j] = _vertical_point(n, ws, 0.0, y, with_pitch=False)
            names.append(f"wheelset{k + 1}_{side}")
            sides.append(j)
    vertical = np.array([1.0, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 1, 0, 1, 0, 1, 0])
    return CoachVerticalModel(
        name="coach_seed002",
        mass=mass,
        damping=damping,
        stiffness=stiffness,
        dof_names=VERTICAL_DOFS,
        vertical_dofs=vertical,
        contact_map=contact_map,
        contact_offsets_m=np.repeat(wheelset_offsets_m(p), 2),
        contact_names=tuple(names),
        contact_law={"law": "hertz", "hertz_G_m_per_N23": hertz_constant(p.wheel_radius_m)},
        source=p.source,
        contact_sides=np.array(sides, dtype=int),
    )


def coach_lateral(p: CoachParameters):
    """The 9-DOF lateral model (``LATERAL_DOFS``) with the wheelsets as inputs.

    Each wheelset follows the track's alignment (rigid wheel-rail contact in the lateral
    direction, no creep: the assumption seed 002 sec. 7 states for its FE model) and acts on
    its bogie through the primary lateral springs at axle height; the secondary lateral springs
    and dampers at :attr:`CoachParameters.secondary_height_m` join bogies and car body; the
    vertical springs and dampers give the roll stiffness and damping (wheelsets held level), the
    longitudinal springs the yaw stiffness. A wheelset's lateral displacement is not a wheel
    contact of a :class:`LinearVehicleModel` (whose contacts are vertical, under gravity), so
    this model is returned directly as a
    :class:`~vbi.frequency.linear_system.RigidTrackModel`: inputs are the four wheelsets'
    lateral displacements, ``contact_stiffness`` the primary lateral stiffness per wheelset.

    Returns
    -------
    vbi.frequency.linear_system.RigidTrackModel
    """

    n = len(LATERAL_DOFS)
    bogie_x, axle_x = _x_positions(p)
    body, bogies = 0, (3, 6)
    hc, hs, hb = p.body_cg_height_m, p.secondary_height_m, p.bogie_cg_height_m
    ha = p.wheel_radius_m  # axle centre above rail
    bs, bp = p.secondary_half_spacing_m, p.primary_half_spacing_m

    def lateral(base: int, x: float, h: float) -> np.ndarray:
        v = np.zeros(n)
        v[base], v[base + 1], v[base + 2] = 1.0, -h, x
        return v

    def roll(base: int, y: float) -> np.ndarray:  # vertical motion of (0, y) by roll only
        v = np.zeros(n)
        v[base + 1] = y
        return v

    def yaw(base: int, y: float) -> np.ndarray:  # longitudinal motion of (0, y) by yaw: -y psi
        v = np.zeros(n)
        v[base + 2] = -y
        return v

    k_pairs, c_pairs = [], []
    for i, bogie in enumerate(bogies):
        sec = lateral(body, bogie_x[i], hs - hc) - lateral(bogie, 0.0, hs - hb)
        k_pairs.append((2.0 * p.secondary_lateral_stiffness_N_per_m, sec))
        c_pairs.append((2.0 * p.secondary_lateral_damping_Ns_per_m, sec))
        for y in (bs, -bs):
            vert = roll(body, y) - roll(bogie, y)
            k_pairs.append((p.secondary_stiffness_N_per_m, vert))
            c_pairs.append((p.secondary_damping_Ns_per_m, vert))
            lon = yaw(body, y) - yaw(bogie, y)
            k_pairs.append((p.secondary_longitudinal_stiffness_N_per_m, lon))
        for _ in range(2):  # two wheelsets per bogie, wheelsets held level and straight
            for y in (bp, -bp):
                k_pairs.append((p.primary_stiffness_N_per_m, roll(bogie, y)))
                c_pairs.append((p.primary_damping_Ns_per_m, roll(bogie, y)))
                k_pairs.append((p.primary_longitudinal_stiffness_N_per_m, yaw(bogie, y)))
    input_map = np.zeros((4, n))
    for k in range(4):
        input_map[k] = lateral(bogies[k // 2], axle_x[k], ha - hb)
    body_m = (p.body_mass_kg, p.body_roll_inertia_kg_m2, p.body_yaw_inertia_kg_m2)
    bogie_m = (p.bogie_mass_kg, p.bogie_roll_inertia_kg_m2, p.bogie_yaw_inertia_kg_m2)
    return RigidTrackModel(
        mass=np.diag([*body_m, *bogie_m, *bogie_m]),
        damping=_springs(n, c_pairs),
        stiffness=_springs(n, k_pairs),
        input_map=input_map,
        contact_stiffness=np.full(4, 2.0 * p.primary_lateral_stiffness_N_per_m),
        contact_damping=np.zeros(4),
        dof_names=LATERAL_DOFS,
        input_names=tuple(f"wheelset{k + 1}_y" for k in range(4)),
        input_offsets_m=wheelset_offsets_m(p),
        input_sides=np.zeros(4, dtype=int),
        source="coach_seed002 lateral model; " + p.source,
    )

"""Parameters of seed 000's double-axle-bogie straddle car (Chongqing type) in 3D (SI, sources).

Seed 000 (sec. 3, Figure 2, eqs 13-25, Table 1) names the parameters of the car but gives no
values. The vertical values (masses, pitch inertias, ``s_b``, ``s_D``, ``K_D``, ``C_D``,
``K_S``, ``C_S``, ``C_V``, ``a``) are those of the vertical model
:class:`vehicles.straddle_seed000_vertical.StraddleSeed000Parameters`: their defaults and
documentation are read from its fields (one parameter source), and
:meth:`Seed000Parameters.vertical` gives the vertical model of the same car. Every other value
(roll and yaw inertias, lateral spans and heights, the lateral stiffnesses, the guide and
stabilizing tyres, the slip parameters of the driving tyres) is an estimate, marked ``"estimate:
why"`` in its ``source``.

Layout (seed 000 Table 1 names, bogie frame: origin at its CoM, ``x`` forward, ``y`` left,
``z`` up; the design pose before the static sag):

* driving tyres (``K_D``, ``C_D``; FIALA side forces ``F_Dy``, eq 21) at ``x = +-s_D``,
  ``y = +-l_D``, on the running surface ``h_b`` above the bogie CoM;
* guide tyres (``K_G``, ``C_G``; eq 22 ``Dz_G = y_b - phi_b h_G -+ psi_b s_G``) at ``x = +-s_G``,
  ``h_G`` above the bogie CoM, on the side faces;
* stabilizing tyres (eq 22 ``Dz_S = y_b + phi_b h_S``) at ``x = 0``, ``h_S`` below the bogie CoM;
* air springs (``K_S``, ``C_S`` vertical, ``K_Sy``, ``C_Sy`` lateral) at ``x = 0``,
  ``y = +-l_S``, ``h_Sb`` above the bogie CoM; the car-body floor ``h_Sc`` above them;
* lateral shock absorbers (``C_V`` at the angle ``a``: ``C_V cos a`` lateral, ``C_V sin a``
  vertical as eqs 13-14 and 24 write them) at ``x = 0``, ``y = +-l_V``, ``h_V`` above the
  bogie CoM.

References
----------
.. [000] Y. Jiang et al., Simplified and relatively precise back-calculation method for the
   pavement excitation of the monorail, Int. J. Pavement Eng. (2019), sec. 3, eqs 13-25,
   Table 1, Figures 2-3.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from vbi.config import ScenarioError
from vbi.track.backcalc import BogieBounce
from vehicles.straddle_bogie import check_side_tyres
from vehicles.straddle_seed000_vertical import StraddleSeed000Parameters
from vehicles.tyre_parameters import EST as _EST
from vehicles.tyre_parameters import param as _p

SEED000 = "seed 000 Table 1"
_VERTICAL = {f.name: f for f in dataclasses.fields(StraddleSeed000Parameters)}
#: the fields shared with the vertical model (same names, defaults and documentation)
SHARED = (
    "body_mass_kg",
    "body_pitch_inertia_kg_m2",
    "bogie_mass_kg",
    "bogie_pitch_inertia_kg_m2",
    "half_bogie_distance_m",
    "half_wheelbase_m",
    "tyre_stiffness_N_per_m",
    "tyre_damping_Ns_per_m",
    "air_spring_stiffness_N_per_m",
    "air_spring_damping_Ns_per_m",
    "lateral_damper_damping_Ns_per_m",
    "lateral_damper_angle_rad",
)


def _shared(name: str):
    """A field with the default, documentation and limits of the vertical model's ``name``."""
    f = _VERTICAL[name]
    meta = dict(f.metadata)
    meta["source"] = "vehicles.straddle_seed000_vertical: " + meta["doc"]
    return dataclasses.field(default=f.default, metadata=meta)


def _z(default: float, doc: str, source: str):
    """A length field of any sign."""
    return dataclasses.field(default=default, metadata={"doc": doc, "source": source})


@dataclass(frozen=True)
class Seed000Parameters:
    """Seed 000's straddle car with double-axle bogies in 3D (SI units; a source per field).

    Stiffnesses and dampings are per element: per driving tyre (four per bogie), per air
    spring and shock absorber (two per bogie), per guide tyre (four per bogie) and per
    stabilizing tyre (two per bogie).
    """

    body_mass_kg: float = _shared("body_mass_kg")
    body_pitch_inertia_kg_m2: float = _shared("body_pitch_inertia_kg_m2")
    body_roll_inertia_kg_m2: float = _p(
        3.75e4, "car-body roll inertia", _EST + "m (W^2 + H^2) / 12, 3 m wide, 3 m high"
    )
    body_yaw_inertia_kg_m2: float = _p(
        4.875e5, "car-body yaw inertia", _EST + "m (L^2 + W^2) / 12, 15 m long, 3 m wide"
    )
    bogie_mass_kg: float = _shared("bogie_mass_kg")
    bogie_pitch_inertia_kg_m2: float = _shared("bogie_pitch_inertia_kg_m2")
    bogie_roll_inertia_kg_m2: float = _p(
        1700.0, "I_bX, bogie roll inertia (eq 25)", _EST + "m (W^2 + H^2) / 12, 2 m x 1 m"
    )
    bogie_yaw_inertia_kg_m2: float = _p(
        4300.0, "bogie yaw inertia", _EST + "m (L^2 + W^2) / 12, 3 m x 2 m"
    )
    half_bogie_distance_m: float = _shared("half_bogie_distance_m")
    half_wheelbase_m: float = _shared("half_wheelbase_m")
    tyre_stiffness_N_per_m: float = _shared("tyre_stiffness_N_per_m")
    tyre_damping_Ns_per_m: float = _shared("tyre_damping_Ns_per_m")
    air_spring_stiffness_N_per_m: float = _shared("air_spring_stiffness_N_per_m")
    air_spring_damping_Ns_per_m: float = _shared("air_spring_damping_Ns_per_m")
    lateral_damper_damping_Ns_per_m: float = _shared("lateral_damper_damping_Ns_per_m")
    lateral_damper_angle_rad: float = _shared("lateral_damper_angle_rad")
    driving_half_track_m: float = _p(
        0.20,
        "l_D: half the lateral span of the driving wheels (two tyres side by side per axle)",
        _EST + "twin tyres on the 0.85 m running surface",
    )
    driving_radius_m: float = _p(0.50, "unloaded driving-tyre radius", _EST + "~1 m tyres")
    bogie_cg_below_top_m: float = _p(
        0.40,
        "h_b: bogie CoM below the running surface (the frame straddles the beam)",
        _EST + "layout",
    )
    air_spring_half_span_m: float = _p(
        1.0, "l_S: half the lateral span of the air springs", _EST + "outboard on the frame"
    )
    air_spring_above_bogie_m: float = _p(
        0.80, "h_Sb: air springs above the bogie CoM", _EST + "at the frame's top, above the beam"
    )
    floor_above_air_springs_m: float = _p(
        0.10, "h_Sc: car-body floor above the air springs", _EST + "spring seat under the floor"
    )
    body_cg_above_floor_m: float = _p(
        1.0, "car-body CoM above its floor", _EST + "3 m high body, CoM ~1 m above the floor"
    )
    air_spring_lateral_stiffness_N_per_m: float = _p(
        1.5e5,
        "K_Sy: lateral stiffness of one air spring",
        _EST + "air springs ~0.15 MN/m in shear",
    )
    air_spring_longitudinal_stiffness_N_per_m: float = _p(
        1.5e5,
        "longitudinal stiffness of one air spring (not in seed 000 Table 1)",
        _EST + "as K_Sy: the bellows shear alike in both directions",
        ge=0.0,
    )
    air_spring_lateral_damping_Ns_per_m: float = _p(
        2.0e3, "C_Sy: lateral damping of one air spring", _EST + "bellows"
    )
    lateral_damper_half_span_m: float = _p(
        0.60, "l_V: half the lateral span of the shock absorbers' hinges", _EST + "layout"
    )
    lateral_damper_above_bogie_m: float = _p(
        0.60, "h_V: shock-absorber hinge above the bogie CoM", _EST + "layout"
    )
    traction_stiffness_N_per_m: float = _p(
        5.0e6,
        "longitudinal traction link car body - bogie at the bogie CoM (seed 000 leaves the "
        "longitudinal equations out)",
        _EST + "traction rod",
    )
    traction_damping_Ns_per_m: float = _p(
        2.0e4, "damping of the traction link", _EST + "traction rod"
    )
    cornering_stiffness_N_per_rad: float = _p(
        2.4e5, "K_Dy: cornering stiffness of a driving tyre (eq 21)", _EST + "~6 / rad x load"
    )
    longitudinal_slip_stiffness_N: float = _p(
        2.8e5, "FIALA cx of a driving tyre", _EST + "~7 x static load"
    )
    friction_static: float = _p(0.7, "mu, FIALA mu0 (eqs 15-21)", _EST + "rubber on concrete")
    friction_sliding: float = _p(0.6, "FIALA mu1", _EST + "rubber on concrete")
    toroidal_radius_m: float = _p(0.12, "FIALA Rt", _EST + "half the section width")
    guide_half_wheelbase_m: float = _p(
        1.25, "s_G: half the longitudinal span of the guide wheels", _EST + "ahead of the axles"
    )
    guide_above_bogie_m: float = _z(
        0.15,
        "h_G: guide-tyre centres above the bogie CoM (eq 22: Dz_G = y_b - phi_b h_G ...)",
        _EST + "upper side faces, 0.25 m below the running surface",
    )
    guide_radius_m: float = _p(0.25, "unloaded guide-tyre radius", _EST + "layout")
    guide_stiffness_N_per_m: float = _p(
        1.5e6, "K_G: guide-tyre radial stiffness", _EST + "guide tyres ~1-2 MN/m"
    )
    guide_damping_Ns_per_m: float = _p(
        3.0e3, "C_G: guide-tyre radial damping", _EST + "order of a tyre"
    )
    guide_preload_N: float = _p(
        12.0e3, "mounting preload of a guide tyre", _EST + "no lift-off in curves"
    )
    stabilizing_below_bogie_m: float = _p(
        0.70,
        "h_S: stabilizing-tyre centres below the bogie CoM (eq 22: Dz_S = y_b + phi_b h_S)",
        _EST + "lower side faces, 1.1 m below the running surface",
    )
    stabilizing_radius_m: float = _p(0.25, "unloaded stabilizing-tyre radius", _EST + "layout")
    stabilizing_stiffness_N_per_m: float = _p(
        1.5e6, "stabilizing-tyre radial stiffness (K_G in eqs 23-25)", _EST + "as the guide"
    )
    stabilizing_damping_Ns_per_m: float = _p(
        3.0e3, "stabilizing-tyre radial damping (C_G in eqs 23-25)", _EST + "order of a tyre"
    )
    stabilizing_preload_N: float = _p(
        12.0e3, "mounting preload of a stabilizing tyre", _EST + "carries the roll couples"
    )
    beam_width_m: float = _p(
        0.85, "track-beam width", _EST + "Chongqing large-type straddle beam, 850 mm"
    )
    beam_depth_m: float = _p(
        1.5, "track-beam depth (the side faces' height)", _EST + "StraddleBeamSection"
    )

    def __post_init__(self) -> None:
        h = self.bogie_cg_below_top_m
        check_side_tyres(
            self,
            {
                "guide": h - self.guide_above_bogie_m,
                "stabilizing": h + self.stabilizing_below_bogie_m,
            },
        )

    @classmethod
    def source(cls, name: str) -> str:
        """Where the value of field ``name`` comes from (``"estimate: ..."`` if estimated)."""
        return {f.name: f for f in dataclasses.fields(cls)}[name].metadata.get("source", "")

    def vertical(self) -> StraddleSeed000Parameters:
        """The vertical model's parameters of this car (the :data:`SHARED` fields)."""
        return StraddleSeed000Parameters(**{k: getattr(self, k) for k in SHARED})

    @property
    def body_inertia_kg_m2(self) -> tuple[float, float, float]:
        """Car-body roll, pitch, yaw inertias [kg m^2]."""
        return (
            self.body_roll_inertia_kg_m2,
            self.body_pitch_inertia_kg_m2,
            self.body_yaw_inertia_kg_m2,
        )

    @property
    def bogie_inertia_kg_m2(self) -> tuple[float, float, float]:
        """Bogie roll, pitch, yaw inertias [kg m^2]."""
        return (
            self.bogie_roll_inertia_kg_m2,
            self.bogie_pitch_inertia_kg_m2,
            self.bogie_yaw_inertia_kg_m2,
        )

    @property
    def bogie_cg_height_m(self) -> float:
        """Bogie CoM height above the running surface [m] (negative: below the top)."""
        return -self.bogie_cg_below_top_m

    @property
    def floor_height_m(self) -> float:
        """Car-body floor above the running surface [m]."""
        return (
            self.bogie_cg_height_m + self.air_spring_above_bogie_m + self.floor_above_air_springs_m
        )

    @property
    def body_cg_height_m(self) -> float:
        """Car-body CoM above the running surface [m]."""
        return self.floor_height_m + self.body_cg_above_floor_m

    @property
    def total_mass_kg(self) -> float:
        """Car body and two bogies [kg]."""
        return self.body_mass_kg + 2.0 * self.bogie_mass_kg

    def driving_tyre_static_load_N(self, gravity_mps2: float = 9.81) -> float:
        """Static load of one driving tyre [N]: a bogie carries half the car body and itself on
        its four driving tyres (air springs at the bogie centre, axles at ``+-s_D``)."""
        return 0.25 * (0.5 * self.body_mass_kg + self.bogie_mass_kg) * gravity_mps2

    def bogie_bounce(self) -> BogieBounce:
        """The bogies' parameters in seed 000 eq 28 (the back-calculation's bogie)."""
        return BogieBounce(
            mass_kg=self.bogie_mass_kg,
            tyre_stiffness_N_per_m=self.tyre_stiffness_N_per_m,
            tyre_damping_Ns_per_m=self.tyre_damping_Ns_per_m,
            air_spring_stiffness_N_per_m=self.air_spring_stiffness_N_per_m,
            vertical_damping_Ns_per_m=self.vertical().vertical_damping_Ns_per_m,
            half_wheelbase_m=self.half_wheelbase_m,
        )

    def front_axle_ahead_m(self, bogie: int) -> float:
        """Distance of bogie ``bogie``'s (1 front, 2 rear) front axle ahead of the car body's
        CoM [m] (``vehicle.start_m`` of the 3D car is the car body's CoM)."""
        if bogie not in (1, 2):
            raise ScenarioError(f"bogie = {bogie} is not allowed: the car has bogies 1 and 2")
        sign = 1.0 if bogie == 1 else -1.0
        return sign * self.half_bogie_distance_m + self.half_wheelbase_m

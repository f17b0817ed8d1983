"""Parameters of the seed 001 straddle monorail car with single-axle bogies (SI units, sources).

Seed 001 (Bombardier Innovia 300-like car, 15 DOFs) gives the model's structure (Table 1, Table
2, eqs 5-15), the four load cases of the car body (sec. 5.3: AW0 15 500 kg, AW2 25 020 kg,
AW3 27 820 kg), the three driving-tyre stiffnesses (sec. 5.4: C1 1.2, C2 2.4, C3 3.6 MN/m)
and the 690 mm track beam (sec. 3.2). Its parameter values (masses of the bogies, inertias,
lengths, the other stiffnesses and all dampings) are not in the paper: they are estimates,
marked ``"estimate: why"`` in each field's ``source``.

Layout chosen so that the paper's relative displacements (eqs 8-12) are exact for small motion:

* the vertical and lateral hourglass springs (``K_11``, ``K_15``) act at the bogie's centre of
  mass height, over the axle (``x = 0`` of the bogie), at ``+-L_y2``: eq 12 has no bogie-roll
  term and eq 8 no bogie-pitch term;
* the steering tyres (``K_13``) are at the bogie's centre-of-mass height, at ``+-L_x3``: eq 10
  has no roll term;
* the stabilizing tyres (``K_14``) are ``L_z3`` below the bogie's centre of mass, over the axle;
* the car body's centre of mass is ``L_z1`` above the spring plane.

Coordinates: ``x`` forward, ``y`` left, ``z`` up; heights are above the running surface (top
of the track beam) at the design pose, before the static sag.

References
----------
.. [1] Seed 001: Study on dynamic response of straddle-type monorail vehicle with single-axle
   bogie under curve condition, secs. 2-5, Tables 1-4, eqs 5-17.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from vbi.config import ScenarioError
from vehicles.straddle_bogie import check_side_tyres
from vehicles.tyre_parameters import EST as _EST
from vehicles.tyre_parameters import param as _p

#: car-body mass per load case [kg] (seed 001 sec. 5.3)
LOAD_MASS_KG = {"AW0": 15500.0, "AW2": 25020.0, "AW3": 27820.0}
#: driving-tyre radial stiffness per case [N/m] (seed 001 sec. 5.4)
DRIVING_STIFFNESS_N_PER_M = {"C1": 1.2e6, "C2": 2.4e6, "C3": 3.6e6}
SEED001 = "seed 001"


def _z(default: float, doc: str, source: str):
    """A length field of any sign."""
    return dataclasses.field(default=default, metadata={"doc": doc, "source": source})


@dataclass(frozen=True)
class Seed001Parameters:
    """The single-axle-bogie straddle car of seed 001 (SI units; a ``source`` per field).

    Stiffnesses and dampings are per spring or per tyre; the symbols are seed 001's Table 2.
    """

    load: str = dataclasses.field(
        default="AW2",
        metadata={
            "doc": "passenger load case of the car body: 'AW0', 'AW2' or 'AW3'",
            "choices": tuple(LOAD_MASS_KG),
            "source": SEED001 + " sec. 5.3: AW0 15 500, AW2 25 020, AW3 27 820 kg",
        },
    )
    car_body_length_m: float = _p(
        11.0, "car-body length for the inertias (uniform box)", _EST + "Innovia 300 car ~11-13 m"
    )
    car_body_width_m: float = _p(2.7, "car-body width for the inertias", _EST + "Innovia 300")
    car_body_height_m: float = _p(
        2.6, "car-body height for the inertias", _EST + "body box above the bogies"
    )
    bogie_mass_kg: float = _p(
        2500.0, "m_21 = m_22: bogie mass", _EST + "single-axle bogie with motor, ~2.5 t"
    )
    bogie_roll_inertia_kg_m2: float = _p(1400.0, "I_x2i", _EST + "box 2.0 x 1.6 x 1.2 m")
    bogie_pitch_inertia_kg_m2: float = _p(1100.0, "I_y2i", _EST + "box 2.0 x 1.6 x 1.2 m")
    bogie_yaw_inertia_kg_m2: float = _p(1400.0, "I_z2i", _EST + "box 2.0 x 1.6 x 1.2 m")
    bogie_half_distance_m: float = _p(
        3.8, "L_x1 = L_x2: car-body CoM to each bogie centre", _EST + "bogie centres 7.6 m apart"
    )
    car_body_cg_above_springs_m: float = _p(
        1.3, "L_z1: car-body CoM above the hourglass springs (bogie CoM)", _EST + "layout"
    )
    bogie_cg_height_m: float = _z(
        -0.15,
        "bogie CoM height above the running surface (negative: below the beam top)",
        _EST + "frame straddling the beam; at the steering-tyre height so that eq 10 is exact",
    )
    spring_half_spacing_m: float = _p(
        0.75,
        "L_y2: lateral half distance of the hourglass springs",
        _EST + "outboard on the bogie frame; car-body roll stiffness above m g L_z1",
    )
    spring_vertical_stiffness_N_per_m: float = _p(
        0.55e6,
        "K_11: vertical stiffness of one hourglass spring",
        _EST + "car-body bounce ~1.5 Hz at AW0 over the tyres",
    )
    spring_vertical_damping_Ns_per_m: float = _p(
        12.0e3, "C_11: vertical damping of one hourglass spring", _EST + "~15 % of critical"
    )
    spring_lateral_stiffness_N_per_m: float = _p(
        0.20e6, "K_15: lateral stiffness of one hourglass spring", _EST + "rubber in shear"
    )
    spring_lateral_damping_Ns_per_m: float = _p(
        8.0e3, "C_15: lateral damping of one hourglass spring", _EST + "~15 % of critical"
    )
    traction_stiffness_N_per_m: float = _p(
        5.0e6,
        "longitudinal traction link car body - bogie, at the bogie CoM (not in seed 001: "
        "it has no longitudinal DOF)",
        _EST + "traction rod",
    )
    traction_damping_Ns_per_m: float = _p(
        20.0e3, "damping of the traction link", _EST + "traction rod"
    )
    bogie_pitch_stiffness_Nm_per_rad: float = _p(
        2.0e5,
        "relative pitch restraint car body - bogie (seed 001 eq 6 has I_y2i theta'' = 0: a "
        "free pitch the static solution cannot have)",
        _EST + "traction linkage; bogie pitch ~2 Hz",
    )
    bogie_pitch_damping_Nms_per_rad: float = _p(
        3.0e3, "relative pitch damping car body - bogie", _EST + "~20 % of critical"
    )
    driving_half_track_m: float = _p(
        0.18,
        "L_y4: lateral half distance of the two driving tyres of an axle",
        _EST + "two tyres side by side on the 690 mm running surface",
    )
    driving_radius_m: float = _p(0.50, "unloaded driving-tyre radius", _EST + "Innovia 300")
    driving_radial_stiffness_N_per_m: float = _p(
        2.4e6,
        "K_12: driving-tyre radial stiffness (C1 1.2e6, C2 2.4e6, C3 3.6e6)",
        SEED001 + " sec. 5.4: case C2",
    )
    driving_radial_damping_Ns_per_m: float = _p(
        3.0e3, "C_12: driving-tyre radial damping", _EST + "~5 % of critical on a tyre"
    )
    cornering_stiffness_N_per_rad: float = _p(
        1.2e5,
        "cornering stiffness of a driving tyre (seed 001 eq 13 has no side force: the "
        "package's linear/FIALA slip adds it)",
        _EST + "~6 / rad x static load",
    )
    longitudinal_slip_stiffness_N: float = _p(
        1.4e5, "FIALA cx of a driving tyre", _EST + "~7 x static load"
    )
    friction_static: float = _p(0.7, "FIALA mu0", _EST + "rubber on concrete")
    friction_sliding: float = _p(0.6, "FIALA mu1", _EST + "rubber on concrete")
    toroidal_radius_m: float = _p(0.12, "FIALA Rt", _EST + "half the section width")
    steering_half_wheelbase_m: float = _p(
        0.80, "L_x3: half the distance of the front and rear steering tyres", _EST + "layout"
    )
    steering_radius_m: float = _p(0.25, "unloaded steering-tyre radius", _EST + "layout")
    steering_stiffness_N_per_m: float = _p(
        1.2e6, "K_13: steering-tyre radial stiffness", _EST + "guide tyres ~1-2 MN/m"
    )
    steering_damping_Ns_per_m: float = _p(
        3.0e3, "C_13: steering-tyre radial damping", _EST + "order of a tyre"
    )
    steering_preload_N: float = _p(
        10.0e3,
        "mounting preload of a steering tyre",
        _EST + "above the curve's lateral load per tyre at AW3, 0.63 m/s^2 unbalanced",
    )
    stabilizing_below_cg_m: float = _p(
        0.9, "L_z3: stabilizing tyres below the bogie CoM", _EST + "on the lower side faces"
    )
    stabilizing_radius_m: float = _p(0.25, "unloaded stabilizing-tyre radius", _EST + "layout")
    stabilizing_stiffness_N_per_m: float = _p(
        1.0e6, "K_14: stabilizing-tyre radial stiffness", _EST + "guide tyres ~1-2 MN/m"
    )
    stabilizing_damping_Ns_per_m: float = _p(
        3.0e3, "C_14: stabilizing-tyre radial damping", _EST + "order of a tyre"
    )
    stabilizing_preload_N: float = _p(
        10.0e3,
        "mounting preload of a stabilizing tyre",
        _EST + "no lift-off in the A2 curve at AW2 (they carry the roll couple)",
    )
    floor_below_cg_m: float = _p(
        0.9, "car-body floor (the accelerometers) below the car-body CoM", _EST + "layout"
    )
    beam_width_m: float = _p(0.69, "track-beam width", SEED001 + " sec. 3.2: 690 mm")
    beam_depth_m: float = _p(
        1.5,
        "track-beam depth (the side faces' height: the steering and stabilizing tyres must "
        "press on them)",
        _EST + "bridges.straddle_beam.StraddleBeamSection",
    )

    def __post_init__(self) -> None:
        if self.load not in LOAD_MASS_KG:
            raise ScenarioError(
                f"vehicle.parameters.load = {self.load!r} is not allowed: use one of "
                f"{tuple(LOAD_MASS_KG)}"
            )
        check_side_tyres(
            self,
            {
                "steering": -self.bogie_cg_height_m,
                "stabilizing": self.stabilizing_below_cg_m - self.bogie_cg_height_m,
            },
        )

    @classmethod
    def source(cls, name: str) -> str:
        """Where the value of field ``name`` comes from (``"estimate: ..."`` if estimated)."""
        return {f.name: f for f in dataclasses.fields(cls)}[name].metadata.get("source", "")

    @property
    def car_body_mass_kg(self) -> float:
        """``m_11`` of the load case [kg] (seed 001 sec. 5.3; passengers in the car body)."""
        return LOAD_MASS_KG[self.load]

    @property
    def car_body_inertia_kg_m2(self) -> tuple[float, float, float]:
        """``I_x11, I_y11, I_z11`` [kg m^2]: a uniform box of the body's dimensions and mass."""
        m, a, b, h = (
            self.car_body_mass_kg,
            self.car_body_length_m,
            self.car_body_width_m,
            self.car_body_height_m,
        )
        return m * (b * b + h * h) / 12.0, m * (a * a + h * h) / 12.0, m * (a * a + b * b) / 12.0

    @property
    def bogie_inertia_kg_m2(self) -> tuple[float, float, float]:
        """``I_x2i, I_y2i, I_z2i`` [kg m^2]."""
        return (
            self.bogie_roll_inertia_kg_m2,
            self.bogie_pitch_inertia_kg_m2,
            self.bogie_yaw_inertia_kg_m2,
        )

    @property
    def car_body_cg_height_m(self) -> float:
        """Car-body CoM height above the running surface [m]."""
        return self.bogie_cg_height_m + self.car_body_cg_above_springs_m

    @property
    def total_mass_kg(self) -> float:
        """Car body and two bogies [kg]."""
        return self.car_body_mass_kg + 2.0 * self.bogie_mass_kg

    def driving_tyre_static_load_N(self, gravity_mps2: float = 9.81) -> float:
        """Static load of one driving tyre [N]: seed 001 eq 13's weight share
        ``m_11 g (1 - L_xi / L_x) + m_2i g`` of bogie ``i`` over its two driving tyres (eq 13
        writes 1/4 over the four tyres of its general sum; a single-axle bogie has two)."""
        return 0.5 * (0.5 * self.car_body_mass_kg + self.bogie_mass_kg) * gravity_mps2

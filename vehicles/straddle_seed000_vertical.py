"""Vertical model of seed 000's straddle monorail car (double-axle bogies, Chongqing type).

Seed 000 (Jiang et al. 2019), sec. 3, Figure 2 and eqs 13-25: a car body on two bogies, each
bogie on two axles of rubber driving tyres (one left, one right per axle) running on the top
of the track beam, joined to the car body by two air springs (left and right, at the bogie's
centre along the car) and two inclined lateral shock absorbers; guide and stabilizing tyres on
the beam's sides. This module keeps the vertical plane of those equations with left = right
(seed 000 sec. 3: "road excitation for both the left and the right driving wheels are
considered the same"): **6 DOFs**, car body bounce ``z_c`` and pitch, each bogie bounce
``z_b`` and pitch ``phi_b``; the guide and stabilizing tyres carry no vertical load and are
left out (their side forces vanish with the sideslip angle on straight track, sec. 3 before
eq 27). The bogie bounce equation is seed 000 eq 28 (with the front tyres' damper term that
the paper's eq 28 drops and its eq 29 uses)::

    m_b z_b'' = 2 K_D (z_e(t) - z_b) + 2 K_D (z_e(t - 2 s_D / V) - z_b)
              + 2 C_D (z_e'(t) - z_b') + 2 C_D (z_e'(t - 2 s_D / V) - z_b')
              - 2 K_S (z_b - z_c) - 2 (C_S + C_V sin a) (z_b' - z_c')

with ``z_c`` the car-body floor above the bogie: the pitch terms of the two axles cancel
(the air springs sit at the bogie centre), so the model holds the back-calculation's equation
exactly (:mod:`vbi.track.backcalc`).

Contacts: one per axle (``bogie1_axle1`` ... ``bogie2_axle2``, front first), each the axle's
two driving tyres: stiffness ``2 K_D``, damping ``2 C_D`` (a ``[contact]``
``stiffness_N_per_m`` override is per axle). Point sensors ``floor_above_bogie1`` and
``floor_above_bogie2`` (the car-body floor over each bogie centre, where seed 000 Figure 3
puts its sensors c_1 and c2_1) are always logged, plus any of ``sensors``.

Seed 000 Table 1 names the parameters but gives no values; the values are estimates, each
marked with its reason. Conventions as :mod:`vehicles.linear_models`: ``x`` forward, vertical
displacements up, pitch nose-up positive (a point at ``x`` moves by ``z + x theta``).

References
----------
.. [000] Y. Jiang et al., Simplified and relatively precise back-calculation method for the
   pavement excitation of the monorail, Int. J. Pavement Eng. (2019), sec. 3, eqs 13-29,
   Table 1, Figures 2-3.
.. [003] Seed 003, eq 22 (radial damping of a monorail driving tyre, 12.4 kN s/m).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vbi.config import non_negative, positive, value
from vbi.systems.linear_vehicle import LinearVehicleModel
from vehicles.linear_effects import LinearEffectParameters
from vehicles.linear_models import spring_matrix

__all__ = [
    "DOFS",
    "FLOOR_SENSORS",
    "StraddleSeed000Parameters",
    "straddle_seed000_vertical",
]

DOFS = ("body_z", "body_pitch", "bogie1_z", "bogie1_pitch", "bogie2_z", "bogie2_pitch")
#: the car-body floor sensors over the bogie centres (seed 000 Figure 3: c_1, c2_1)
FLOOR_SENSORS = ("floor_above_bogie1", "floor_above_bogie2")

_EST = "estimate: "


@dataclass(frozen=True)
class StraddleSeed000Parameters(LinearEffectParameters):
    """Seed 000's car in the vertical plane; names after seed 000 Table 1 (values estimated).

    Stiffnesses and dampers are per element: ``K_D``, ``C_D`` per driving tyre (four per
    bogie), ``K_S``, ``C_S`` per air spring and ``C_V`` per lateral shock absorber (two of
    each per bogie).
    """

    body_mass_kg: float = positive(
        "m_c, car body mass (seed 000 Table 1); " + _EST + "Chongqing line 2/3 car body, "
        "about 20 t tare plus about 5 t of passengers",
        25000.0,
    )
    body_pitch_inertia_kg_m2: float = positive(
        "car body pitch inertia; " + _EST + "m (L^2 + H^2) / 12 with a 15 m long, 3 m high body",
        4.875e5,
    )
    bogie_mass_kg: float = positive(
        "m_b, bogie frame mass with its driving tyres and motors (seed 000 Table 1); "
        + _EST
        + "double-axle straddle bogie",
        4000.0,
    )
    bogie_pitch_inertia_kg_m2: float = positive(
        "bogie pitch inertia; " + _EST + "m (L^2 + H^2) / 12 with a 3 m long, 1 m high bogie",
        3300.0,
    )
    half_bogie_distance_m: float = positive(
        "s_b, half the distance between the bogie centres (seed 000 Table 1); "
        + _EST
        + "9.6 m bogie centres of a 15 m large-type straddle car",
        4.8,
    )
    half_wheelbase_m: float = positive(
        "s_D, half the distance between a bogie's two axles (seed 000 Table 1); "
        + _EST
        + "1.5 m driving-tyre wheelbase",
        0.75,
    )
    tyre_stiffness_N_per_m: float = positive(
        "K_D, radial stiffness of one driving tyre (seed 000 Table 1); "
        + _EST
        + "seed 001's C1 = 1.2 MN/m",
        1.2e6,
    )
    tyre_damping_Ns_per_m: float = non_negative(
        "C_D, radial damping of one driving tyre (seed 000 Table 1); "
        + _EST
        + "seed 003 eq 22's monorail driving tyre, 12.4 kN s/m",
        1.24e4,
    )
    air_spring_stiffness_N_per_m: float = positive(
        "K_S, vertical stiffness of one air spring (seed 000 Table 1); "
        + _EST
        + "car body bounce near 1.1 Hz",
        3.5e5,
    )
    air_spring_damping_Ns_per_m: float = non_negative(
        "C_S, vertical damping of one air spring (seed 000 Table 1); " + _EST + "orifice "
        "damping, body bounce damping ratio about 0.2 with the shock absorbers",
        1.5e4,
    )
    lateral_damper_damping_Ns_per_m: float = non_negative(
        "C_V, damping of one lateral shock absorber (seed 000 Table 1); " + _EST, 2.0e4
    )
    lateral_damper_angle_rad: float = non_negative(
        "a, inclination of the lateral shock absorbers to the horizontal; their vertical "
        "damping is C_V sin a as seed 000 eqs 13-14 write it; " + _EST + "10 degrees",
        0.1745,
        le=1.5707963267948966,
    )
    source: str = value(
        "where the values come from",
        "seed 000 sec. 3 and Table 1 (structure and names); every value an estimate (see each "
        "field): the paper gives no values",
    )

    @property
    def vertical_damping_Ns_per_m(self) -> float:
        """``C_S + C_V sin a``: vertical damping per bogie side between bogie and body [N s/m]."""
        return self.air_spring_damping_Ns_per_m + self.lateral_damper_damping_Ns_per_m * float(
            np.sin(self.lateral_damper_angle_rad)
        )


def _point(base: int, x: float) -> np.ndarray:
    """Vertical motion of the point at ``x`` of the body whose bounce DOF is ``base``."""
    v = np.zeros(len(DOFS))
    v[base], v[base + 1] = 1.0, x
    return v


def straddle_seed000_vertical(p: StraddleSeed000Parameters) -> LinearVehicleModel:
    """The 6-DOF vertical model (``DOFS``) as a :class:`LinearVehicleModel`.

    Secondary: per bogie, two air springs and two shock absorbers between the bogie centre and
    the car-body floor above it (``2 K_S``, ``2 (C_S + C_V sin a)``). Contacts: the four axles
    at ``x = +-s_b +- s_D`` (offsets 0, ``2 s_D``, ``2 s_b``, ``2 s_b + 2 s_D`` behind the
    front axle), linear law ``2 K_D``, ``2 C_D``. Sensors: :data:`FLOOR_SENSORS` and those of
    ``p.sensors``.
    """
    sb, sd = p.half_bogie_distance_m, p.half_wheelbase_m
    body, bogies = 0, (2, 4)
    bogie_x = (sb, -sb)
    secondary = [_point(body, bogie_x[i]) - _point(b, 0.0) for i, b in enumerate(bogies)]
    ks, cs = 2.0 * p.air_spring_stiffness_N_per_m, 2.0 * p.vertical_damping_Ns_per_m
    contact_map = np.array([_point(b, x) for b in bogies for x in (sd, -sd)])
    offsets = np.array([0.0, 2 * sd, 2 * sb, 2 * sb + 2 * sd])
    sensors = {name: _point(body, x) for name, x in zip(FLOOR_SENSORS, bogie_x, strict=True)}
    sensors.update(p.sensors)
    return LinearVehicleModel(
        name="straddle_seed000_vertical",
        mass=np.diag(
            [
                p.body_mass_kg,
                p.body_pitch_inertia_kg_m2,
                *[p.bogie_mass_kg, p.bogie_pitch_inertia_kg_m2] * 2,
            ]
        ),
        damping=spring_matrix(len(DOFS), [(cs, b) for b in secondary]),
        stiffness=spring_matrix(len(DOFS), [(ks, b) for b in secondary]),
        dof_names=DOFS,
        vertical_dofs=np.array([1.0, 0.0, 1.0, 0.0, 1.0, 0.0]),
        contact_map=contact_map,
        contact_offsets_m=offsets,
        contact_names=("bogie1_axle1", "bogie1_axle2", "bogie2_axle1", "bogie2_axle2"),
        contact_law={
            "law": "linear",
            "stiffness_N_per_m": 2.0 * p.tyre_stiffness_N_per_m,
            "damping_Ns_per_m": 2.0 * p.tyre_damping_Ns_per_m,
        },
        source=p.source,
        sensors=sensors,
    )

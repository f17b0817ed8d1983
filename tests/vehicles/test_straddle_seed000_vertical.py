"""Seed 000's straddle car in the vertical plane: layout, static loads, modes, eq 28."""

import math

import numpy as np
import pytest

from vbi.frequency.linear_system import (
    natural_frequencies,
    rigid_track_model,
    static_contact_forces,
)
from vbi.kinds import get_kind
from vehicles.straddle_seed000_vertical import (
    DOFS,
    StraddleSeed000Parameters,
    straddle_seed000_vertical,
)

P = StraddleSeed000Parameters()
G = 9.81


def test_layout_axles_and_floor_sensors():
    # Contacts 0, 2 s_D, 2 s_b, 2 s_b + 2 s_D behind the front axle (seed 000 Table 1 s_D, s_b);
    # the floor sensors over the bogie centres move as z_c +- s_b theta_c (seed 000 Fig. 3 c_1).
    v = straddle_seed000_vertical(P)
    sb, sd = P.half_bogie_distance_m, P.half_wheelbase_m
    np.testing.assert_allclose(v.contact_offsets_m, [0, 2 * sd, 2 * sb, 2 * sb + 2 * sd])
    np.testing.assert_allclose(v.sensors["floor_above_bogie1"], [1, sb, 0, 0, 0, 0])
    np.testing.assert_allclose(v.sensors["floor_above_bogie2"], [1, -sb, 0, 0, 0, 0])
    assert (
        v.dof_names == DOFS and v.contact_law["stiffness_N_per_m"] == 2 * P.tyre_stiffness_N_per_m
    )


def test_kind_keeps_floor_sensors_with_user_sensors():
    kind = get_kind("straddle_seed000_vertical")
    p = StraddleSeed000Parameters(sensors={"bogie1_front": [0, 0, 1, 0.75, 0, 0]})
    model = kind.prepare(p, None)
    assert set(model.sensor_names) == {"floor_above_bogie1", "floor_above_bogie2", "bogie1_front"}


def test_static_axle_loads_are_the_weight_shares():
    # Fore-aft symmetric car on two symmetric bogies: each axle carries (m_c / 2 + m_b) g / 2.
    v = straddle_seed000_vertical(P)
    share = (0.5 * P.body_mass_kg + P.bogie_mass_kg) * G / 2
    np.testing.assert_allclose(static_contact_forces(v, gravity_mps2=G), share, rtol=1e-12)


def test_a_heavier_bogie_loads_only_its_own_axles():
    # Statics of the stack: bogie 1's mass x 1.5 adds 0.25 m_b g to each of its two axles and
    # nothing elsewhere (the car body's shares do not change).
    from dataclasses import replace

    v = straddle_seed000_vertical(P)
    mass = v.mass.copy()
    mass[2, 2] *= 1.5
    f = static_contact_forces(replace(v, mass=mass), gravity_mps2=G)
    base = (0.5 * P.body_mass_kg + P.bogie_mass_kg) * G / 2
    np.testing.assert_allclose(f, base + np.array([1, 1, 0, 0]) * 0.25 * P.bogie_mass_kg * G)


def _two_dof(m1, m2, k11, k12, k22):
    """Frequencies [Hz] of [[m1, 0], [0, m2]] x'' + [[k11, k12], [k12, k22]] x = 0."""
    w2 = np.linalg.eigvals(np.linalg.solve(np.diag([m1, m2]), [[k11, k12], [k12, k22]]))
    return np.sort(np.sqrt(w2.real)) / (2 * math.pi)


def test_modes_match_the_hand_two_dof_systems():
    # By symmetry the 6 DOFs split exactly into: bounce (z_c; both bogies in phase, mass 2 m_b),
    # pitch (theta_c; bogies anti-phase z_1 = -z_2 = y: generalized mass 2 m_b, air springs at
    # lever s_b) and the two bogie pitches on their tyres (4 K_D s_D^2 / I_b). Each is a hand
    # 2-DOF (or 1-DOF) system; the model must give the same six frequencies (to round-off).
    f, _ = natural_frequencies(rigid_track_model(straddle_seed000_vertical(P)))
    ks, kd = 2 * P.air_spring_stiffness_N_per_m, 2 * P.tyre_stiffness_N_per_m  # per bogie side
    mc, jc, mb, jb = (
        P.body_mass_kg,
        P.body_pitch_inertia_kg_m2,
        P.bogie_mass_kg,
        P.bogie_pitch_inertia_kg_m2,
    )
    sb, sd = P.half_bogie_distance_m, P.half_wheelbase_m
    bounce = _two_dof(mc, 2 * mb, 2 * ks, -2 * ks, 2 * ks + 4 * kd)
    pitch = _two_dof(jc, 2 * mb, 2 * ks * sb**2, -2 * ks * sb, 2 * ks + 4 * kd)
    bogie_pitch = math.sqrt(2 * kd * sd**2 / jb) / (2 * math.pi)
    hand = np.sort([*bounce, *pitch, bogie_pitch, bogie_pitch])
    np.testing.assert_allclose(f, hand, rtol=1e-9)
    # and the car body bounce near the series-spring estimate sqrt(2 k_eq / m_c), bogie mass
    # neglected: measured 0.27 % low (the bogies' inertia), allowed 0.8 %
    k_eq = 1 / (1 / ks + 1 / (2 * kd))
    assert f[0] == pytest.approx(math.sqrt(2 * k_eq / mc) / (2 * math.pi), rel=8e-3)
    assert 0.9 < f[0] < 1.4  # ride band of a monorail car body (estimate's target)

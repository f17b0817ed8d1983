"""Seed 000's straddle car in 3D (vehicles/straddle_seed000.py): statics, modes, curving.

Sources of the asserted numbers: the static weight shares of the stack (a bogie carries half
the car body and itself on its four driving tyres: air springs at the bogie centre, axles at
``+-s_D``, seed 000 Figure 2); the vertical model of the same car
(vehicles/straddle_seed000_vertical.py, seed 000 eqs 13 and 28) for the bounce and pitch
frequencies; the quasi-static lateral balance on a canted arc, m (V^2/R cos(gamma) -
g sin(gamma)) (Newton's second law in the canted track frame, seed 001 eq 17).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from vbi.equilibrium import solve_steady_motion
from vbi.frequency.linear_system import natural_frequencies, rigid_track_model
from vbi.motion import MultibodyMotion
from vbi.track.geometry import Alignment, Arc
from vehicles import modes
from vehicles.straddle_seed000 import add_seed000_car, equilibrium_car
from vehicles.straddle_seed000_params import SHARED, Seed000Parameters
from vehicles.straddle_seed000_vertical import StraddleSeed000Parameters, straddle_seed000_vertical

G = 9.81


def test_parameters_are_the_vertical_models():
    # one parameter source: every shared field's default is the vertical model's
    p, v = Seed000Parameters(), StraddleSeed000Parameters()
    assert all(getattr(p, k) == getattr(v, k) for k in SHARED)
    assert p.vertical() == v
    q = Seed000Parameters(body_mass_kg=30000.0)
    assert q.vertical().body_mass_kg == 30000.0


def test_static_equilibrium_weight_shares_and_balanced_side_tyres():
    p = Seed000Parameters()
    car, _, ctx = equilibrium_car(p, gravity_mps2=G)
    f = car.tyre_forces(ctx)
    t = car.tyres
    # each driving tyre carries (m_c / 2 + m_b) g / 4 (the vertical model's axle share over
    # the axle's two tyres, tests/vehicles/test_straddle_seed000_vertical.py); measured 1e-10
    share = (0.5 * p.body_mass_kg + p.bogie_mass_kg) * G / 4.0
    assert t.driving.size == 8
    np.testing.assert_allclose(f[2, t.driving], share, rtol=1e-8)
    assert f[2, t.driving].sum() == pytest.approx(p.total_mass_kg * G, rel=1e-8)
    # symmetric car on a straight: left = right on every guide and stabilizing tyre, each at
    # its mounting preload (no net lateral load); measured below 1e-6 N
    np.testing.assert_allclose(f[2, t.steering], p.guide_preload_N, rtol=1e-8)
    np.testing.assert_allclose(f[2, t.stabilizing], p.stabilizing_preload_N, rtol=1e-8)
    side = t.tyres.normal_sign * f[2]
    assert abs(side[t.steering].sum()) < 1e-4 and abs(side[t.stabilizing].sum()) < 1e-4
    # and no side force on the driving tyres (zero sideslip, seed 000 sec. 3 before eq 27)
    np.testing.assert_allclose(f[1, t.driving], 0.0, atol=1e-6)


def test_bad_parameters_fail_with_the_key():
    from vbi.config import ScenarioError, from_table

    with pytest.raises(ScenarioError, match="guide_preload_N.*radius"):
        Seed000Parameters(guide_preload_N=4.0e5)  # 0.27 m deflection of a 0.25 m tyre
    with pytest.raises(ScenarioError, match="stabilizing tyres.*misses the side faces"):
        Seed000Parameters(stabilizing_below_bogie_m=1.2)  # 1.6 m down a 1.5 m deep beam
    with pytest.raises(ScenarioError, match="body_mass_kg"):
        from_table(Seed000Parameters, {"body_mass_kg": -1.0}, "vehicle.parameters")


def test_bounce_and_pitch_frequencies_are_the_vertical_models():
    # The 3D car in its vertical plane is the vertical model with the same parameters (both
    # built from Seed000Parameters), apart from two things the vertical model (seed 000 eq 13)
    # leaves out, switched off or added here:
    # * the longitudinal couplings (the air springs' shear stiffness at h_Sb and the traction
    #   links 1.9 m below the car body's CoM make the body pitch drag the bogies along):
    #   longitudinal air-spring stiffness 0 and a soft traction link (100 N/m);
    # * the pendulum term of the hanging bogie: its driving-tyre loads P act at the wheel
    #   centres h_b + r above its CoM, adding 4 P (h_b + r) to its pitch stiffness 4 K_D s_D^2.
    p = Seed000Parameters(
        air_spring_longitudinal_stiffness_N_per_m=0.0, traction_stiffness_N_per_m=100.0
    )
    car, _, ctx = equilibrium_car(p, gravity_mps2=G)
    lin = modes.linearize(car, ctx)
    table = modes.vehicle_modes(lin, max_frequency_hz=25.0)
    f_v, _ = natural_frequencies(rigid_track_model(straddle_seed000_vertical(p.vertical())))
    # vertical model: body bounce, body pitch, 2 bogie pitch, 2 bogie bounce (1.110, 1.206,
    # 4.552, 4.552, 5.917, 5.920 Hz)
    d = table.set_index("description")["frequency_hz"]
    f3 = table["frequency_hz"].to_numpy()
    body_bounce = float(d["car body bounce"])
    body_pitch = float(d["car body pitch"])
    bogie_bounce = np.sort(f3[table["description"].str.contains("bogie. bounce")])
    bogie_pitch = np.sort(f3[table["description"].str.contains("bogie. pitch")])
    # measured 2e-8 (body bounce) and 1e-7 (bogie bounces): 1e-6
    assert body_bounce == pytest.approx(f_v[0], rel=1e-6)
    np.testing.assert_allclose(bogie_bounce, f_v[4:], rtol=1e-6)
    # body pitch: measured +3.6e-4 (the air springs' preload turning with the bushing frames)
    assert body_pitch == pytest.approx(f_v[1], rel=1.2e-3)
    # bogie pitch with the pendulum term: the tyres' tangent 4 K_D s_D^2 + 4 P (h_b + r)
    # (measured 1e-6 relative) and the frequency from it (measured -8e-4: the coupling to the
    # body pitch through the preloaded air springs)
    load = p.driving_tyre_static_load_N(G)
    k_pitch = 4 * p.tyre_stiffness_N_per_m * p.half_wheelbase_m**2 + 4 * load * (
        p.bogie_cg_below_top_m + p.driving_radius_m
    )
    j = car.bodies.bogie_joints[0][5].velocity_start()
    assert lin.K_tyres[j, j] == pytest.approx(k_pitch, rel=3e-6)
    f_hand = math.sqrt(k_pitch / p.bogie_pitch_inertia_kg_m2) / (2 * math.pi)
    np.testing.assert_allclose(bogie_pitch, f_hand, rtol=2.5e-3)
    # with the default longitudinal couplings the body pitch drags the bogies (more inertia):
    # its frequency falls, the bounce frequencies stay (measured -2.1 %, 1e-8)
    table0 = modes.vehicle_modes(
        modes.linearize(*equilibrium_car(Seed000Parameters(), gravity_mps2=G)[::2]),
        max_frequency_hz=25.0,
    ).set_index("description")["frequency_hz"]
    assert float(table0["car body pitch"]) < body_pitch
    assert float(table0["car body bounce"]) == pytest.approx(body_bounce, rel=1e-6)


@pytest.fixture(scope="module")
def arc():
    return Alignment([Arc(length_m=200.0, radius_m=100.0, direction=1, cant_rad=GAMMA)])


GAMMA = math.atan(0.09)  # 9 % superelevation, as seed 001's R = 100 m case


def _side_load(car, ctx) -> float:
    """Net lateral force of the track on the car (canted frame, +left) [N]."""
    f = car.tyre_forces(ctx)
    t = car.tyres
    face = t.tyres.normal_sign * f[2]
    return float(face[t.steering].sum() + face[t.stabilizing].sum() + f[1, t.driving].sum())


def _steady_car(alignment, v):
    b = DiagramBuilder()
    car = add_seed000_car(b, alignment, Seed000Parameters(), speed_mps=v, start_m=100.0)
    d = b.Build()
    ctx = d.CreateDefaultContext()
    car.set_pose_on_track(ctx)
    car.static_equilibrium(d, ctx)
    solve_steady_motion(d, ctx, motion=MultibodyMotion(car))
    return car, ctx


def test_quasi_static_curving_side_tyres_carry_the_unbalanced_load(arc):
    v = 40.0 / 3.6  # seed 000's lowest speed, on an R = 100 m arc with 9 %
    car, ctx = _steady_car(arc, v)
    m = car.params.total_mass_kg
    # Newton in the canted frame: m (V^2/R cos(gamma) - g sin(gamma)) = 11.56 kN; measured
    # -8e-4 (the car body's CoM on the chord, inside the centreline): 2.5e-3
    required = m * (v * v / 100.0 * math.cos(GAMMA) - G * math.sin(GAMMA))
    assert _side_load(car, ctx) == pytest.approx(required, rel=2.5e-3)


def test_zero_net_lateral_load_at_the_balancing_speed(arc):
    v = math.sqrt(G * 100.0 * math.tan(GAMMA))  # seed 001 eq 17: 9.40 m/s
    car, ctx = _steady_car(arc, v)
    # measured -15 N, 5e-4 of m g sin(gamma) = 29 kN
    assert abs(_side_load(car, ctx)) < 1.5e-3 * car.params.total_mass_kg * G * math.sin(GAMMA)

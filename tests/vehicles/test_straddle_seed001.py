"""The seed 001 straddle monorail car (vehicles/straddle_seed001.py): statics and curving.

Sources of the asserted numbers: the static weight shares of seed 001 eq 13; the quasi-static
lateral balance of a body on a canted arc, m (V^2/R cos(gamma) - g sin(gamma)) (seed 001
eq 17 and Newton's second law in the canted track frame); the balancing speed of the cant,
tan(gamma) = V^2 / (g R) (seed 001 eq 17).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from vbi.equilibrium import solve_steady_motion
from vbi.motion import MultibodyMotion
from vbi.track.geometry import Alignment, Arc, Straight
from vehicles.straddle_seed001 import add_seed001_car
from vehicles.straddle_seed001_params import LOAD_MASS_KG, Seed001Parameters

G = 9.81
R = 100.0  # seed 001 Table 3 case A2 / Table 4 case B3
GAMMA = math.atan(0.09)  # 9 % superelevation


def _car(alignment, params=None, speed_mps=0.0, start_m=100.0, **kw):
    b = DiagramBuilder()
    car = add_seed001_car(b, alignment, params, speed_mps=speed_mps, start_m=start_m, **kw)
    d = b.Build()
    ctx = d.CreateDefaultContext()
    car.set_pose_on_track(ctx)
    car.static_equilibrium(d, ctx)
    return car, d, ctx


@pytest.fixture(scope="module")
def straight():
    return Alignment([Straight(200.0)], start_xyz_m=(-100.0, 0.0, 0.0))


@pytest.fixture(scope="module")
def arc():
    return Alignment([Arc(length_m=200.0, radius_m=R, direction=1, cant_rad=GAMMA)])


@pytest.mark.parametrize("load", ["AW0", "AW3"])
def test_static_equilibrium_weight_shares_and_balanced_side_tyres(straight, load):
    p = Seed001Parameters(load=load)
    car, d, ctx = _car(straight, p)
    f = car.tyre_forces(ctx)
    t = car.tyres
    # seed 001 eq 13: each driving tyre carries (m11 g (1 - Lxi/Lx) + m2i g) / 2 (two tyres per
    # single-axle bogie, Lx1 = Lx2); measured 1e-9 relative
    share = (0.5 * LOAD_MASS_KG[load] + p.bogie_mass_kg) * G / 2.0
    np.testing.assert_allclose(f[2, t.driving], share, rtol=1e-7)
    assert f[2, t.driving].sum() == pytest.approx(p.total_mass_kg * G, rel=1e-7)
    # symmetric car on a straight: left = right on every side-face tyre, at its mounting
    # preload (no net lateral load); measured 1e-9 N
    fz = f[2].reshape(2, -1)  # per bogie
    names = car.tyre_names[: fz.shape[1]]
    left = [i for i, n in enumerate(names) if n.endswith("_left") and "drive" not in n]
    right = [i for i, n in enumerate(names) if n.endswith("_right") and "drive" not in n]
    np.testing.assert_allclose(fz[:, left], fz[:, right], atol=1e-3)
    np.testing.assert_allclose(f[2, t.steering], p.steering_preload_N, rtol=1e-6)
    np.testing.assert_allclose(f[2, t.stabilizing], p.stabilizing_preload_N, rtol=1e-6)


def _side_load(car, ctx) -> dict[str, float]:
    """Net lateral force of the track on the car (canted frame, +left) by tyre role [N]."""
    f = car.tyre_forces(ctx)
    t = car.tyres
    face = t.tyres.normal_sign * f[2]  # face tyres push along +-n_c
    return {
        "steering": float(face[t.steering].sum()),
        "stabilizing": float(face[t.stabilizing].sum()),
        "driving": float(f[1, t.driving].sum()),  # side forces in the contact frame (y = n_c)
    }


@pytest.mark.parametrize("load", ["AW2", "AW3"])
def test_quasi_static_curving_side_tyres_carry_the_unbalanced_load(arc, load):
    p = Seed001Parameters(load=load)
    v = 30.0 / 3.6  # seed 001 case A2: R = 100 m, 9 %, 30 km/h
    car, d, ctx = _car(arc, p, speed_mps=v)
    solve_steady_motion(d, ctx, motion=MultibodyMotion(car))
    side = _side_load(car, ctx)
    net = sum(side.values())
    m = p.total_mass_kg
    # seed 001 eq 17 / Newton in the canted frame: m (V^2/R cos(gamma) - g sin(gamma));
    # measured 0.4 % at AW2 and AW3 (the car body's CoM rides 0.1 m inside the centreline, on
    # the chord and leaning on the cant): 1.2 % is 3x that, inside the 2 %
    required = m * (v * v / R * math.cos(GAMMA) - G * math.sin(GAMMA))
    assert net == pytest.approx(required, rel=0.012)
    # steering and stabilizing tyres share it with opposite signs: the stabilizing tyres carry
    # the roll couple of the car body's overhang on the chord (stated, not a paper value)
    assert side["steering"] * side["stabilizing"] < 0.0


@pytest.mark.xfail(
    strict=True,
    reason="issue 14 states the steering tyres alone carry m (V^2/R cos - g sin); measured at "
    "A2/AW2: steering -17.3 kN, stabilizing +11.7 kN against -5.6 kN required: the "
    "stabilizing tyres take the roll couple of the car body riding 0.07-0.1 m inside the "
    "centreline on the chord (estimated side-tyre heights and preloads), so only the sum holds",
)
def test_quasi_static_curving_steering_tyres_alone_carry_the_unbalanced_load(arc):
    p = Seed001Parameters(load="AW2")
    v = 30.0 / 3.6  # seed 001 case A2
    car, d, ctx = _car(arc, p, speed_mps=v)
    solve_steady_motion(d, ctx, motion=MultibodyMotion(car))
    side = _side_load(car, ctx)
    required = p.total_mass_kg * (v * v / R * math.cos(GAMMA) - G * math.sin(GAMMA))
    assert side["steering"] == pytest.approx(required, rel=0.02)  # the 2 %


def test_zero_net_lateral_load_at_the_balancing_speed(arc):
    p = Seed001Parameters()
    v = math.sqrt(G * R * math.tan(GAMMA))  # seed 001 eq 17: 9.40 m/s = 33.8 km/h
    car, d, ctx = _car(arc, p, speed_mps=v)
    solve_steady_motion(d, ctx, motion=MultibodyMotion(car))
    net = sum(_side_load(car, ctx).values())
    weight_component = p.total_mass_kg * G * math.sin(GAMMA)  # 26.4 kN at AW2
    # the car body's CoM 0.09 m inside the centreline leaves about -m g sin(gamma) y / R:
    # measured 22 N, 8e-4 of m g sin(gamma)
    assert abs(net) < 3e-3 * weight_component


def test_bad_parameters_fail_with_the_key_and_the_allowed_values():
    from vbi.config import ScenarioError, from_table
    from vehicles.straddle_bogie import StraddleBogieLayout
    from vehicles.straddle_seed001 import bogie_layout

    with pytest.raises(ScenarioError, match=r"vehicle\.parameters\.load.*AW1.*AW0"):
        from_table(Seed001Parameters, {"load": "AW1"}, "vehicle.parameters")
    with pytest.raises(ScenarioError, match="steering_preload_N.*radius"):
        Seed001Parameters(steering_preload_N=4.0e5)  # 0.33 m deflection of a 0.25 m tyre
    with pytest.raises(ScenarioError, match="spring_half_spacing_m"):
        from_table(Seed001Parameters, {"spring_half_spacing_m": -0.5}, "vehicle.parameters")
    with pytest.raises(ScenarioError, match="stabilizing tyres.*misses the side faces"):
        Seed001Parameters(stabilizing_below_cg_m=1.6)  # 1.75 m down a 1.5 m deep beam
    layout = bogie_layout(Seed001Parameters())
    with pytest.raises(ValueError, match="steering_z_m.*above the running surface"):
        StraddleBogieLayout(**{**layout.__dict__, "steering_z_m": 0.3})

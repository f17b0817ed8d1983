"""The sms_train summary's car-body lateral displacement and left/right driving-tyre load
imbalance (vehicles/suspended_monorail_summary.py; seed 003 sec. 5.2, Tables 5-7)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from vbi.scenario import load_scenario
from vbi.simulate import simulate
from vehicles.suspended_monorail_four_link import four_link_equivalent
from vehicles.suspended_monorail_params import SMSParameters
from vehicles.suspended_monorail_summary import (
    driving_load_imbalance,
    lateral_swing_m,
    train_summary,
)

EXAMPLES = Path(__file__).resolve().parents[2] / "vbi" / "examples"


def _car_on_arc(radius: float, half: float, heading: float, offset: float) -> pd.DataFrame:
    """Bogies of car1 on an arc (centre at the origin) at +-half [m] of arc length about the
    angle ``heading``; the car body ``offset`` [m] left of their chord's mid point."""
    angles = heading + np.array([half, -half]) / radius  # front, rear (counter-clockwise)
    pts = radius * np.column_stack((np.cos(angles), np.sin(angles)))
    mid = pts.mean(axis=0)
    chord = (pts[0] - pts[1]) / np.linalg.norm(pts[0] - pts[1])
    body = mid + offset * np.array([-chord[1], chord[0]])
    row = {}
    for name, p in (("body", body), ("front_bogie", pts[0]), ("rear_bogie", pts[1])):
        row[f"vehicle_car1_{name}_x_m"], row[f"vehicle_car1_{name}_y_m"] = p
    return pd.DataFrame([row])


def test_lateral_displacement_is_the_offset_from_the_bogie_chord():
    # exact geometry: on an R = 100 m arc the bogies' chord mid point lies the sagitta
    # R (1 - cos(4.8 / R)) = 0.115 m inside the arc; the definition measures from the chord,
    # so an offset of -0.2 m (outwards) is returned as it is, whatever the heading
    for heading in (0.0, 0.7, 2.5):
        d = _car_on_arc(100.0, 4.8, heading, -0.2)
        np.testing.assert_allclose(lateral_swing_m(d, "car1"), -0.2, atol=1e-12)
    assert train_summary(d)["car_body_max_abs_lateral_displacement_m"] == pytest.approx(0.2)
    # the car body on the arc itself (no swing, sagitta only) is the sagitta inside: +0.115
    on_arc = _car_on_arc(100.0, 4.8, 0.3, 100.0 * (1.0 - np.cos(0.048)))
    assert lateral_swing_m(on_arc, "car1")[0] == pytest.approx(0.1152, abs=1e-4)


def test_load_imbalance_of_one_bogie():
    # left 30 + 31 kN, right 20 + 19 kN: |61 - 39| / 100 = 0.22, 22 kN; a second bogie level
    f = {"front_left": 30e3, "rear_left": 31e3, "front_right": 20e3, "rear_right": 19e3}
    row = {f"tyre_car1_front_drive_{k}_Fz_N": v for k, v in f.items()}
    row |= {f"tyre_car1_rear_drive_{k}_Fz_N": 25e3 for k in f}
    row |= {"tyre_car1_front_guide_front_left_Fz_N": 9e3}  # guide tyres are not counted
    d = pd.DataFrame([row])
    diff, total = driving_load_imbalance(d)
    np.testing.assert_allclose(diff, [[22e3, 0.0]])
    np.testing.assert_allclose(total, [[100e3, 100e3]])
    s = train_summary(d)
    assert s["driving_tyre_max_load_imbalance"] == pytest.approx(0.22, rel=1e-12)
    assert s["driving_tyre_max_load_imbalance_N"] == pytest.approx(22e3, rel=1e-12)


@pytest.fixture(scope="module")
def steady_curving():
    """The two-car train in steady curving on the R = 100 m arc, no irregularity, 0.5 s, with
    the driving tyres' half track 0.2 and 0.35 m."""
    base = load_scenario(EXAMPLES / "sms_curve_r100_normal_30kmh.toml")
    out = {}
    for c in (0.2, 0.35):
        sc = base.replace(
            **{
                "vehicle.start_m": 24.5,
                "simulation.steady_start": True,
                "simulation.duration_s": 0.5,
                "irregularity.kind": "none",
                "vehicle.parameters": {"driving_half_track_m": c},
            }
        )
        out[c] = simulate(scenario=sc)
    return out


@pytest.mark.slow  # two 0.5 s runs of the two-car train (about 25 s)
def test_imbalance_is_the_roll_moment_over_the_half_track(steady_curving):
    # moment balance of a bogie about its driving tyres' contact line: (F_L - F_R) c = M, the
    # roll moment of the hanging car and the guide tyres, which does not depend on the half
    # track c. Measured (2026-12-16, mean over the run, per bogie): M = 3951, 3844, 4063,
    # 3549 N m at c = 0.2 m and 3794, 3659, 3858, 3435 at 0.35 m (3.2-4.8 % less: the
    # bogie rolls less on the wider track); the peak ratio 0.2015 and 0.1103 (x 1.827 against
    # 0.35 / 0.2 = 1.75)
    moment = {}
    for c, r in steady_curving.items():
        diff, _ = driving_load_imbalance(r.data)
        moment[c] = np.abs(diff.mean(axis=0)) * c
    print(moment)
    np.testing.assert_allclose(moment[0.35], moment[0.2], rtol=0.15)  # 3x the measured 4.8 %
    ratio = {c: r.summary["driving_tyre_max_load_imbalance"] for c, r in steady_curving.items()}
    assert ratio[0.2] / ratio[0.35] == pytest.approx(0.35 / 0.2, rel=0.13)  # 3x 4.4 %


@pytest.mark.slow  # shares the runs of the test above
def test_lateral_displacement_is_the_swing_of_the_suspension_chain(steady_curving):
    # small-angle kinematics of the chain bogie -> bolster (on the air springs, its joints at
    # their height z_as) -> hanging beam -> four-link hangers -> car body: the CoM moves
    # laterally by theta_bg (z_bg - z_cb) (bogie roll about its centre), y_bl + theta_bl
    # (z_as - z_cb) (bolster shift and roll on the air springs) and L_kin (phi - theta_bg -
    # theta_bl) (the four-link swing about its instantaneous centre, L_kin from the hanger
    # geometry: four_link_equivalent). Measured (2026-12-16, mean of the last 0.1 s, car 1,
    # c = 0.2 m): -0.21563 against -0.21596 m (0.15 %), bolster roll 88 % of it
    p = SMSParameters()
    _, z_cb, _ = p.car_body("normal")
    l_kin = four_link_equivalent(p, "normal")["L_kin_m"]
    for c, r in steady_curving.items():
        d = r.data[r.data.index > r.data.index[-1] - 0.1]
        swing = lateral_swing_m(d, "car1").mean()

        def end_mean(q: str, d=d) -> float:
            return float(np.mean([d[f"vehicle_car1_{e}_{q}"].mean() for e in ("front", "rear")]))

        t_bg, t_bl = end_mean("bogie_roll_rad"), end_mean("bolster_roll_rad")
        phi = d["vehicle_car1_body_roll_rad"].mean()
        hand = (
            t_bg * (p.bogie_cg_height_m - z_cb)
            + end_mean("bolster_y_m")
            + t_bl * (p.air_spring_height_m - z_cb)
            + l_kin * (phi - t_bg - t_bl)
        )
        print(c, swing, hand)
        assert swing == pytest.approx(hand, rel=0.005)  # 3x the measured 0.15 %
        peak = r.summary["car_body_max_abs_lateral_displacement_m"]
        assert peak == pytest.approx(abs(swing), rel=0.01)  # steady: the peak is the mean

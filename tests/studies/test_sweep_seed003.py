"""Seed 003 sec. 5.2's parameter studies of the suspended monorail train on the R = 100 m
curve (studies/seed003_*.toml, each shortened here to three of its values), with the trends
the paper states (Tables 5-7, Figure 15) asserted in its direction, and those the model does
not reproduce as strict xfails with the measured values.

Outputs: the car-body floor accelerations, the car body's roll and pitch accelerations, the
paper's car-body lateral displacement (``car_body_max_abs_lateral_displacement_m``: the peak
offset of the car-body CoM from its bogies' chord, its swing on the suspension) and left/right
driving-tyre load imbalance (``driving_tyre_max_load_imbalance``: per bogie |F_L - F_R| /
(F_L + F_R), peak over the run and the bogies; vehicles/suspended_monorail_summary.py) and
the bridge's mid-span responses.

Measured (2026-12-16, the full studies):

- driving-tyre lateral distance 0.4, 0.5, 0.6, 0.7 m: the former stand-in, the spread of all
  driving-tyre forces, 23277, 19860, 17932, 16777 N; floor lateral 0.7464 .. 0.7449 m/s^2;
  roll angle 0.0598 .. 0.0593 rad; bridge within 0.2 % (vertical displacement), 0.9 %
  (lateral), 2 % and 2.7 % (accelerations); the floor vertical acceleration rises 0.1324 ..
  0.1346 m/s^2 (the paper: falls);
- secondary vertical stiffness 0.15 .. 0.4 MN/m: floor vertical 0.1301 .. 0.1406 m/s^2, pitch
  0.0162 .. 0.0187 rad/s^2 (both fall as the stiffness falls, as the paper), roll angle
  0.0633 .. 0.0548 rad (rises as it falls, as the paper); the bridge's vertical acceleration
  0.15254 .. 0.15239 m/s^2 (flat) and its lateral 0.1712 .. 0.1626 (rises as it falls), the
  floor lateral and roll accelerations rise as it falls (the paper: all accelerations fall);
- secondary vertical damping 5 .. 30 kN s/m: floor vertical 0.132, 0.115, 0.134, 0.151,
  0.180 m/s^2 and pitch 0.0175, 0.0135, 0.0172, 0.0205, 0.0260 rad/s^2 (rising with it from
  10 kN s/m, as the paper), roll 0.03048 .. 0.02943 rad/s^2 (falls, as the paper); the floor
  lateral acceleration rises 0.7426 .. 0.7483 m/s^2 (the paper: falls).

The paper's two quantities, measured (2026-12-16, the full studies; the three-value runs
here give the same numbers at their values):

- tyre half track 0.2, 0.25, 0.3, 0.35 m: load imbalance 0.2719, 0.2080, 0.1656, 0.1366
  (29153, 22282, 17734, 14646 N: x 0.50 from 0.2 to 0.35 m against the moment balance's
  0.2 / 0.35 = 0.57), car-body lateral displacement 0.21771, 0.21750, 0.21734, 0.21724 m
  (falls, by 0.2 %: the swing is the suspension's, the tyre track only changes the bogie
  roll): both as the paper;
- secondary stiffness 0.15, 0.2, 0.25, 0.3, 0.4 MN/m: lateral displacement 0.2320, 0.2243,
  0.2173, 0.2111, 0.2003 m (rises as it falls, as the paper), load imbalance 0.131, 0.149,
  0.166, 0.180, 0.205 (no seed 003 claim);
- secondary damping 5 .. 30 kN s/m: lateral displacement 0.21732 .. 0.21752 m, imbalance
  0.1641 .. 0.1676 (no seed 003 claim).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from studies.sweep_run import run_study
from studies.sweep_spec import Parameter, load_study
from studies.sweep_store import read_series

STUDIES = Path(__file__).resolve().parents[2] / "studies"
FV = "car_body_floor_max_abs_vertical_acceleration_mps2"
FL = "car_body_floor_max_abs_lateral_acceleration_mps2"
ROLL = "car_body_max_abs_roll_acceleration_radps2"
PITCH = "car_body_max_abs_pitch_acceleration_radps2"
DISP = "car_body_max_abs_lateral_displacement_m"
IMB = "driving_tyre_max_load_imbalance"
SWING = "vehicle_car1_body_roll_rad:peak"
BRIDGE = (
    "bridge_midspan_min_displacement_m",
    "bridge_midspan_max_abs_lateral_displacement_m",
    "bridge_midspan_max_abs_acceleration_lowpass_20Hz_mps2",
    "bridge_midspan_max_abs_lateral_acceleration_lowpass_20Hz_mps2",
)
#: three values of each study (its ends and one inside)
VALUES = {
    "tyre_distance": (0.2, 0.3, 0.35),
    "secondary_stiffness": (0.15e6, 0.25e6, 0.4e6),
    "secondary_damping": (10.0e3, 20.0e3, 30.0e3),
}

pytestmark = pytest.mark.slow  # 20 runs of the two-car train (about 4 minutes on 2 cores)


@pytest.fixture(scope="module")
def tables(tmp_path_factory):
    out = {}
    for name, values in VALUES.items():
        study = load_study(STUDIES / f"seed003_{name}.toml")
        key = study.parameters[0].key
        short = dataclasses.replace(study, parameters=(Parameter(key, values=values),))
        table = run_study(
            short, tmp_path_factory.mktemp(name), backend="processes", workers=2, quiet=True
        )
        assert (table.status == "done").all()
        out[name] = table
        print(f"\n{name}:\n" + table.drop(columns=["key", "error"]).T.to_string())
    return out


def _falls(x) -> bool:
    return bool(np.all(np.diff(np.asarray(x, float)) < 0))


def _rises(x) -> bool:
    return bool(np.all(np.diff(np.asarray(x, float)) > 0))


def test_a_wider_tyre_track_lowers_the_imbalance_and_the_car_body_swing(tables):
    t = tables["tyre_distance"]
    # measured imbalance 0.272 -> 0.137 (x 0.50), displacement 0.21771 -> 0.21724 m
    assert _falls(t[IMB]) and t[IMB].iloc[-1] < 0.8 * t[IMB].iloc[0]
    assert _falls(t[FL]) and _falls(t[DISP])
    # the bridge responses change little: measured spreads 0.2, 0.9, 2.0, 2.7 %; 3x
    for q, tol in zip(BRIDGE, (0.006, 0.027, 0.06, 0.08), strict=True):
        spread = np.ptp(t[q].to_numpy()) / t[q].abs().max()
        assert spread < tol, f"{q}: {spread:.2%}"


@pytest.mark.xfail(
    strict=True,
    reason="seed 003 Table 5: the car-body accelerations fall as the tyre distance grows; "
    "measured: the floor vertical acceleration rises 0.1324 -> 0.1346 m/s^2 (and roll, pitch "
    "rise), the lateral falls",
)
def test_a_wider_tyre_track_lowers_the_car_body_vertical_acceleration(tables):
    assert _falls(tables["tyre_distance"][FV])


def test_a_softer_secondary_suspension_lowers_the_vertical_and_raises_the_swing(tables):
    t = tables["secondary_stiffness"]  # stiffness ascending: "falls as it falls" = rises here
    assert _rises(t[FV]) and _rises(t[PITCH])
    assert _falls(t[DISP])  # the car body's lateral displacement rises as the stiffness falls


@pytest.mark.xfail(
    strict=True,
    reason="seed 003 Table 6: vehicle and bridge accelerations fall as the secondary stiffness "
    "falls; measured: the floor lateral and roll accelerations and the bridge's lateral "
    "acceleration rise (0.1626 -> 0.1712 m/s^2 from 0.4 to 0.15 MN/m), its vertical is flat",
)
def test_a_softer_secondary_suspension_lowers_the_lateral_and_bridge_accelerations(tables):
    t = tables["secondary_stiffness"]
    assert _rises(t[FL]) and _rises(t[ROLL]) and _rises(t[BRIDGE[3]])


def test_secondary_damping_raises_vertical_and_pitch_lowers_roll(tables):
    t = tables["secondary_damping"]
    assert _rises(t[FV]) and _rises(t[PITCH])
    assert _falls(t[ROLL])


@pytest.mark.xfail(
    strict=True,
    reason="seed 003 Table 7: the car-body lateral acceleration falls as the secondary "
    "damping grows; measured: it rises 0.7426 -> 0.7483 m/s^2 from 5 to 30 kN s/m",
)
def test_secondary_damping_lowers_the_lateral_acceleration(tables):
    assert _falls(tables["secondary_damping"][FL])


def test_the_curve_radius_study(tmp_path):
    # studies/seed003_curve_radius.toml in full: five radii, no irregularity. Quasi-static
    # curving: the car body hangs along the apparent gravity, tilted by phi with
    # tan(phi_free) = v^2 / (g R) for a free pendulum; the rubber blocks' roll stiffness makes
    # it a fixed fraction of that, so phi R is one constant. Measured (2026-12-16) phi R =
    # 6.222, 6.210, 6.202, 6.199, 6.198 m (spread 0.4 %) against v^2 / g = 7.079 m (0.88);
    # floor lateral acceleration x R = 82.78 .. 83.06 m^2/s^2 (0.34 %); tyre-force spread
    # 10.3, 7.0, 4.0, 2.3, 1.2 kN. The floor's vertical acceleration from curving alone grows
    # as the radius falls (0.009 -> 0.093 m/s^2; with the example's irregularity 0.079 ->
    # 0.152): seed 003 states no trend for it (seed 001's "barely changes" is the straddle
    # car's).
    study = load_study(STUDIES / "seed003_curve_radius.toml")
    t = run_study(study, tmp_path / "out", backend="processes", workers=2, quiet=True)
    assert (t.status == "done").all()
    r = t["radius_m"].to_numpy()
    v = 30.0 / 3.6
    phi_r = t[SWING].to_numpy() * r
    free = np.arctan(v**2 / (9.81 * r)) * r
    print(f"phi R = {phi_r}, free pendulum {free}")
    assert np.ptp(phi_r) / phi_r.mean() < 0.012  # 3x the measured 0.4 %
    assert np.all((phi_r < free) & (phi_r > 0.8 * free))
    acc_r = t[FL].to_numpy() * r
    assert np.ptp(acc_r) / acc_r.mean() < 0.01  # 3x the measured 0.3 %
    # quasi-static: the swing and the roll moment on the bogies (so the left/right imbalance)
    # are proportional to the lateral acceleration v^2 / R. Measured (2026-12-16): car-body
    # lateral displacement x R = 22.625, 22.611, 22.601, 22.598, 22.597 m^2 (0.13 %; d / phi =
    # 3.64 m, the suspension chain's lever), imbalance x R = 12.21, 12.09, 12.02, 12.03, 12.04 m
    # (1.6 %)
    disp_r = t[DISP].to_numpy() * r
    assert np.ptp(disp_r) / disp_r.mean() < 0.004  # 3x the measured 0.13 %
    imb_r = t[IMB].to_numpy() * r
    assert np.ptp(imb_r) / imb_r.mean() < 0.05  # 3x the measured 1.6 %
    assert _falls(t[IMB])  # the left/right imbalance grows as the radius falls


def test_speed_and_payload_in_steady_curving(tmp_path):
    # studies/seed003_speed_payload.toml in full: 20, 30, 40 km/h x empty / normal on the
    # R = 100 m arc, no irregularity; steady values = means over the last 3 s (on the arc).
    # The floor's lateral acceleration is the centripetal v^2 / R; the car body's swing is a
    # fixed fraction of the free pendulum's atan(v^2 / (g R)) per load, larger when loaded
    # (more weight against the same rubber-block roll stiffness). Measured (2026-12-16):
    # a / (v^2 / R) = 0.9957 .. 1.0037 (0.43 %); phi / phi_free = 0.728, 0.728, 0.731 (empty)
    # and 0.836, 0.834, 0.837 (normal).
    study = load_study(STUDIES / "seed003_speed_payload.toml")
    out = tmp_path / "out"
    t = run_study(study, out, backend="processes", workers=2, quiet=True)
    assert (t.status == "done").all()
    rows = []
    for _, case in t.iterrows():
        s = read_series(out, case.key)
        tail = s[s.index > s.index[-1] - 3.0]
        v = case["vehicle.speed_kmh"] / 3.6
        a = abs(tail["vehicle_car1_floor_front_lateral_acceleration_mps2"].mean())
        phi = abs(tail["vehicle_car1_body_roll_rad"].mean())
        rows.append(
            (case["vehicle.parameters.load"], a / (v**2 / 100.0), phi / np.arctan(v**2 / 981.0))
        )
    print(rows)
    np.testing.assert_allclose([r[1] for r in rows], 1.0, atol=0.013)  # 3x the measured
    ratio = {load: np.array([r[2] for r in rows if r[0] == load]) for load in ("empty", "normal")}
    for load, x in ratio.items():
        assert np.ptp(x) / x.mean() < 0.015, (load, x)  # 3x the measured 0.4-0.5 %
    assert np.all(ratio["empty"] < ratio["normal"]) and np.all(ratio["normal"] < 1.0)

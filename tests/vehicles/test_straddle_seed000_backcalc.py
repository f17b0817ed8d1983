"""Seed 000's back-calculation (eqs 27-32) with the 3D car (vehicles/straddle_seed000.py).

The round trip of tests/vbi/test_backcalc.py with the multibody car instead of the vertical
model: the 3D car (FIALA driving tyres, guide and stabilizing tyres, air springs, lateral
dampers) runs at 40 km/h on straight track over a known US-level profile (a measured-profile
CSV, one for the left and right driving tyres as seed 000 sec. 3 assumes) on very stiff spans;
its logged bogie and floor accelerations are written as a record and back-calculated through
:func:`vbi.backcalc_scenario.back_calculate_record` with the bogie of the scenario's
parameters (``Seed000Parameters.bogie_bounce``). The recovered profile is compared with the
known one under the front axle after the same band-pass and resampling: one-third-octave
levels over 0.5-10 Hz and the correlation of the time histories. The issue's ceilings: 2 dB,
correlation 0.9.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest

from vbi.backcalc_scenario import back_calculate_record, bogie_from_scenario, default_columns
from vbi.scenario import load_scenario
from vbi.simulate import simulate
from vbi.track.backcalc import back_calculate
from vehicles.straddle_seed000_params import Seed000Parameters

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "vbi"))
import test_backcalc as tb  # noqa: E402  (the round trip's profile, reference and comparison)

EXAMPLE = (
    Path(__file__).resolve().parents[2] / "vbi" / "examples" / "straddle_seed000_3d_us5_40kmh.toml"
)
START_M = -15.0  # car body's CoM; the straight runs from -100 m
DURATION_S = 20.0  # 14 s of profile after the 3 s trims
COLUMNS = default_columns(1, multibody=True)


def _scenario(profile_csv: Path):
    # very stiff spans (E x 100, one mode each): the running surface is the irregularity; no
    # side-face profile (the back-calculation neglects the guide tyres, seed 000 sec. 3)
    return load_scenario(EXAMPLE).replace(
        **{
            "irregularity.kind": "measured",
            "irregularity.file": str(profile_csv),
            "irregularity.lateral_psd": "",
            "irregularity.lateral_same_left_right": None,
            "bridge.n_modes": 6,
            "bridge.youngs_modulus_Pa": 3.5e12,
            "simulation.time_step_s": 2e-3,
            "simulation.duration_s": DURATION_S,
            "vehicle.start_m": START_M,
        }
    )


def test_bogie_from_the_3d_scenario_is_the_vertical_models(tmp_path):
    # eq 28's bogie of the 3D car equals the vertical model's (one parameter source), and its
    # front axle is s_b + s_D ahead of the car body's CoM (vehicle.start_m of the 3D car)
    p = Seed000Parameters()
    scenario = load_scenario(EXAMPLE)
    vertical = load_scenario(EXAMPLE.with_name("straddle_seed000_us5_40kmh.toml"))
    bb, front = bogie_from_scenario(scenario)
    bv, _ = bogie_from_scenario(vertical)
    assert bb == bv
    assert front == pytest.approx(-15.0 + p.half_bogie_distance_m + p.half_wheelbase_m)
    _, rear = bogie_from_scenario(scenario, bogie=2)
    assert rear == pytest.approx(-15.0 - p.half_bogie_distance_m + p.half_wheelbase_m)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """One 3D run per US level (distinct seeds), simulated lazily: ``runs(psd)`` ->
    ``(scenario, profile, data, record_csv)``."""
    folder = tmp_path_factory.mktemp("backcalc3d")
    cache = {}

    def get(psd: str):
        if psd not in cache:
            path, profile = tb._profile_csv(folder, psd, int(psd[-1]))
            scenario = _scenario(path)
            data = simulate(scenario=scenario).data
            record = folder / f"record_{psd}.csv"
            data.to_csv(record, index_label="time_s")
            cache[psd] = (scenario, profile, data, record)
        return cache[psd]

    return get


@pytest.mark.slow  # a 20 s run of the 3D car each, about 12 s wall
@pytest.mark.parametrize("psd", ["us_level_4", "us_level_5", "us_level_6"])
def test_round_trip_through_the_3d_car(runs, psd, capsys):
    # Measured (20 s records, 3 s trims, eps = 0.03; levels 4 / 5 / 6): corr 0.9989 / 0.9992 /
    # 0.9990; band levels within 0.14 / 0.10 / 0.18 dB but the one-third octaves at the comb's
    # zero V / (4 s_D) = 3.7 Hz (-0.29 +0.24 / -0.17 / -0.50 dB: a wavelength of twice the
    # wheelbase pitches the bogie, eq 28 cannot see it). Allowed: 3x the worst outside the
    # notch (0.55 dB, 1 - corr 0.0034), the 2 dB in it.
    scenario, profile, data, record = runs(psd)
    res = back_calculate_record(record, scenario)
    _, front = bogie_from_scenario(scenario)
    ref = tb._reference(profile, data, res, front)
    corr, db = tb._compare(res.elevation_m, ref, res.rate_hz)
    with capsys.disabled():
        print(f"\n3D car, {psd}: corr {corr:.5f}, dB {np.round(db, 2)}")
    notch = tb._notch_band(res)
    assert np.all(np.abs(db[notch]) < 2.0)
    assert np.max(np.abs(np.delete(db, notch))) < 0.55
    assert corr > 0.9966


@pytest.mark.slow  # shares the level-5 run
def test_both_bogies_of_the_3d_car_give_the_same_profile(runs, capsys):
    # The rear bogie runs over the front one's track 2 s_b = 9.6 m later; back-calculated from
    # its own bogie and floor points it must give the same profile (seed 000 sec. 5's check
    # with two cars). 9.6 m is 86.4 samples of V / 100 Hz: the comparison interpolates one
    # profile linearly (a low-pass, about -0.4 dB at 10 Hz for 0.4 sample). Measured: corr
    # 0.99928, bands within 0.29 dB (7-10 Hz, the interpolation) but the notch's (-0.72 dB);
    # allowed 3x (0.9 dB, 1 - corr 0.0022) and 2 dB in the notch.
    scenario, _, _, record = runs("us_level_5")
    front = back_calculate_record(record, scenario, bogie=1)
    rear = back_calculate_record(record, scenario, bogie=2)
    za, zb = tb._common(rear, front)
    corr, db = tb._compare(za, zb, rear.rate_hz)
    with capsys.disabled():
        print(f"\n3D car, two bogies: {za.size} samples, corr {corr:.5f}, dB {np.round(db, 2)}")
    notch = tb._notch_band(rear)
    assert np.all(np.abs(db[notch]) < 2.0)
    assert np.max(np.abs(np.delete(db, notch))) < 0.9
    assert corr > 0.9978


@pytest.mark.slow  # shares the level-5 run
@pytest.mark.parametrize("key, factor", [("tyre_stiffness_N_per_m", 1.5), ("mass_kg", 1.3)])
def test_wrong_bogie_parameters_match_measurably_worse(runs, key, factor, capsys):
    # The 3D car's record back-calculated with a wrong bogie (the vertical model's test in
    # tests/vbi/test_backcalc.py: 5.1 and 2.7 dB there). Measured, worst band outside the
    # notch (right -> wrong): tyre stiffness x 1.5: 0.10 -> 4.97 dB (corr 0.9992 -> 0.9949);
    # bogie mass x 1.3: 0.10 -> 2.79 dB (corr 0.9992 -> 0.9985). Asserted as there: beyond
    # the 2 dB and 6x the right one's, and a lower correlation.
    scenario, profile, data, _ = runs("us_level_5")
    params, front = bogie_from_scenario(scenario)
    wrong_params = dataclasses.replace(params, **{key: factor * getattr(params, key)})
    results = []
    for bb in (params, wrong_params):
        res = back_calculate(
            time_s=data.index.to_numpy(),
            bogie_acceleration_mps2=data[COLUMNS[0]].to_numpy(),
            floor_acceleration_mps2=data[COLUMNS[1]].to_numpy(),
            bogie=bb,
            speed_mps=scenario.vehicle.speed_mps,
            front_axle_start_m=front,
        )
        corr, db = tb._compare(res.elevation_m, tb._reference(profile, data, res, front), 100.0)
        notch = tb._notch_band(res)
        results.append((corr, float(np.max(np.abs(np.delete(db, notch))))))
    (c_right, worst_right), (c_wrong, worst_wrong) = results
    with capsys.disabled():
        print(
            f"\n3D car, {key} x {factor}: worst band {worst_right:.3f} -> {worst_wrong:.3f} dB, "
            f"corr {c_right:.5f} -> {c_wrong:.5f}"
        )
    assert worst_wrong > max(2.0, 6 * worst_right)
    assert c_wrong < c_right


@pytest.mark.slow  # shares the level-5 run
def test_3d_car_moves_as_the_vertical_model_on_the_same_profile(runs, capsys):
    # The two models of the same car (one parameter source) on the same running surface: the
    # vertical model by lsim on a rigid track (tests/vbi/test_backcalc.py's route), its front
    # axle where the 3D car's is. The bogie bounce obeys eq 28 in both: measured corr 0.99972,
    # bands within 0.12 dB. The floor over the bogie carries the car body's pitch, 2.1 % lower
    # in 3D (the traction links and the air springs' shear drag the bogies along, see
    # test_straddle_seed000.py), most visible where the floor's bounce and pitch parts nearly
    # cancel (1.8-2.2 and 2.8-3.5 Hz): corr 0.9977, bands within 1.04 dB. Allowed: 3x.
    scenario, profile, data, _ = runs("us_level_5")
    p = Seed000Parameters()
    front = START_M + p.half_bogie_distance_m + p.half_wheelbase_m
    vertical = tb._scenario(Path(scenario.irregularity.file), start_m=front).replace(
        **{"simulation.duration_s": DURATION_S}
    )
    ref = tb._run_rigid(vertical, profile)
    skip = 200  # the first second: the vertical model starts from rest 5 s early, the 3D car
    # from its static equilibrium at t = 0
    for col, ref_col, max_db, min_corr in (
        (COLUMNS[0], tb.BOGIE_COL, 0.36, 0.9991),
        (COLUMNS[1], tb.FLOOR_COL, 3.1, 0.993),
    ):
        a, b = data[col].to_numpy(), ref[ref_col].to_numpy()
        n = min(a.size, b.size)
        corr, db = tb._compare(a[skip:n], b[skip:n], 200.0)
        with capsys.disabled():
            print(f"\n3D vs vertical, {col}: corr {corr:.5f}, dB {np.round(db, 2)}")
        assert np.max(np.abs(db)) < max_db
        assert corr > min_corr

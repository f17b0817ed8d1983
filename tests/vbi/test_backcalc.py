"""Seed 000's back-calculation (eqs 27-32): round trips through the simulated car, two cars,
wrong parameters, the CLI and bad records.

Each round trip simulates ``straddle_seed000_vertical`` (the 6-DOF car; the bogie bounce obeys
eq 28 exactly, its pitch is in the model but not in the back-calculation) at 40 km/h over a
known US-level profile (a measured-profile CSV) on a very stiff 25 m span, back-calculates the
front bogie's excitation from its logged bogie and floor accelerations, and compares it with
the known profile under the front axle after the same 0.5-10 Hz band-pass and resampling:
band levels (one-third octaves from 0.5 to 10 Hz, Welch) and the correlation of the time
histories. The issue's ceilings: 2 dB, correlation 0.9.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.signal import lsim

from vbi.backcalc_scenario import bogie_from_scenario
from vbi.cli import main
from vbi.config import from_table
from vbi.file_checks import check_profile_csv
from vbi.frequency.bands import welch_band_rms
from vbi.frequency.linear_system import rigid_track_model, state_space
from vbi.kinds import get_kind
from vbi.scenario import load_scenario
from vbi.simulate import simulate
from vbi.track.backcalc import (
    BackcalcResult,
    BogieBounce,
    back_calculate,
    band_pass,
    resample_eq32,
)
from vbi.track.irregularity import generate_profile
from vbi.track.profile import Profile, load_profile_csv

EXAMPLE = (
    Path(__file__).resolve().parents[2] / "vbi" / "examples" / "straddle_seed000_us5_40kmh.toml"
)
SPEED_KMH = 40.0
DURATION_S = 24.0
START_M = -300.0
BOGIE_COL = "vehicle_bogie1_z_acceleration_mps2"
FLOOR_COL = "vehicle_sensor_floor_above_bogie1_acceleration_mps2"
#: one-third octave edges (IEC 61260: 10^((k - 0.5) / 10) Hz) from 0.5 to 10 Hz; 0.71-1.12 Hz
#: and 7.08-10 Hz span two one-third octaves each, so that every band holds two or more bins of
#: the 8 s Welch estimate
_EDGES = [0.5, *(10.0 ** ((k - 0.5) / 10.0) for k in (-1, 1, 2, 3, 4, 5, 6, 7, 8, 9)), 10.0]
BANDS = list(zip(_EDGES[:-1], _EDGES[1:], strict=True))


def _profile_csv(folder: Path, psd: str, seed: int) -> tuple[Path, Profile]:
    profile = generate_profile(
        psd,
        length_m=800.0,
        spacing_m=0.05,
        wavelength_min_m=0.5,
        wavelength_max_m=50.0,
        seed=seed,
        start_m=-400.0,
    )
    path = profile.to_csv(folder / f"{psd}_{seed}.csv")
    return path, load_profile_csv(path)


def _scenario(profile_csv: Path, start_m: float = START_M, **params):
    # a very stiff span (E x 100: first mode 41 Hz, static deflection 0.02 mm) so the running
    # surface is the irregularity; RK3 at 2 ms (the bogie's 5.9 Hz bounce: w h = 0.07)
    return load_scenario(EXAMPLE).replace(
        **{
            "irregularity.kind": "measured",
            "irregularity.file": str(profile_csv),
            "bridge.spans_m": [25.0],
            "bridge.n_modes": 1,
            "bridge.youngs_modulus_Pa": 3.5e12,
            "simulation.time_step_s": 2e-3,
            "simulation.duration_s": DURATION_S,
            "vehicle.start_m": start_m,
            "vehicle.speed_kmh": SPEED_KMH,
            "vehicle.parameters": params,
        }
    )


def _run(scenario) -> pd.DataFrame:
    return simulate(scenario=scenario).data


def _run_rigid(scenario, profile: Profile, bogie: int = 1) -> pd.DataFrame:
    """The same car on a rigid track by scipy's ``lsim`` of its state space
    (:func:`vbi.frequency.linear_system.state_space`): an independent, fast route. Inputs on a
    1 kHz grid (the 0.05 m profile is 4.5 ms per sample at 40 km/h), logged at 200 Hz."""
    kind = get_kind(scenario.vehicle.kind)
    model = kind.prepare(
        from_table(kind.parameters, scenario.vehicle.parameters, "p"), scenario.vehicle
    )
    i = model.dof_names.index(f"bogie{bogie}_z")
    d = np.vstack([np.eye(model.n_dofs)[i], model.sensors[f"floor_above_bogie{bogie}"]])
    a, b, c, dd = state_space(rigid_track_model(model), outputs=d, quantity="acceleration")
    v = scenario.vehicle.speed_mps
    # from rest 5 s early (the record starts in steady motion, as a measured one would)
    t = np.arange(-5000, int(round(DURATION_S * 1000)) + 1) * 1e-3
    s = scenario.vehicle.start_m - model.contact_offsets_m[None, :] + v * t[:, None]
    z, slope = profile.evaluate(s)
    _, y, _ = lsim((a, b, c, dd), np.hstack([z, v * slope]), t - t[0])
    keep = slice(5000, None, 5)  # t >= 0 at 200 Hz
    return pd.DataFrame(
        {BOGIE_COL: y[keep, 0], FLOOR_COL: y[keep, 1]}, index=pd.Index(t[keep], name="time_s")
    )


def _backcalc(data: pd.DataFrame, scenario, bogie: BogieBounce | None = None) -> BackcalcResult:
    params, front = bogie_from_scenario(scenario)
    return back_calculate(
        time_s=data.index.to_numpy(),
        bogie_acceleration_mps2=data[BOGIE_COL].to_numpy(),
        floor_acceleration_mps2=data[FLOOR_COL].to_numpy(),
        bogie=bogie or params,
        speed_mps=scenario.vehicle.speed_mps,
        front_axle_start_m=front,
    )


def _reference(profile: Profile, data: pd.DataFrame, res: BackcalcResult, start_m: float):
    """The known profile under the front axle, band-passed and resampled like the record."""
    t = data.index.to_numpy()
    fs = (t.size - 1) / (t[-1] - t[0])
    ze = profile.elevation(start_m + res.profile.ds_m * res.rate_hz * t)  # V = ds fs
    ref = resample_eq32(band_pass(ze, fs), fs, res.rate_hz)
    times = t[0] + np.arange(ref.size) / res.rate_hz
    keep = (times >= res.time_s[0] - 1e-9) & (times <= res.time_s[-1] + 1e-9)
    return ref[keep]


def _compare(a: np.ndarray, b: np.ndarray, rate_hz: float) -> tuple[float, np.ndarray]:
    """Correlation of ``a`` with ``b`` and their band levels' ratio [dB] (Welch, 8 s)."""
    db = 20 * np.log10(
        welch_band_rms(a, rate_hz, BANDS, 8.0) / welch_band_rms(b, rate_hz, BANDS, 8.0)
    )
    return float(np.corrcoef(a, b)[0, 1]), db


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """One record per US level (distinct seeds: three different profiles), simulated lazily:
    ``runs(psd, "rigid")`` by ``lsim`` (fast), ``runs(psd, "drake")`` by ``vbi.simulate``."""
    folder = tmp_path_factory.mktemp("backcalc")
    cache = {}

    def get(psd: str, source: str = "rigid"):
        if (psd, source) not in cache:
            path, profile = _profile_csv(folder, psd, int(psd[-1]))
            scenario = _scenario(path)
            data = _run(scenario) if source == "drake" else _run_rigid(scenario, profile)
            cache[psd, source] = (scenario, profile, data, path)
        return cache[psd, source]

    return get


SOURCES = ["rigid", pytest.param("drake", marks=pytest.mark.slow)]


def _notch_band(res: BackcalcResult) -> list[int]:
    """The bands within 5 % of the comb's zero (2 s_D wavelength; 3.7 Hz at 40 km/h): the
    regularized inverse takes about eps / (2 tau) Hz there (0.11 Hz at 40, 0.19 at 70 km/h)."""
    (f,) = res.notches_hz
    return [i for i, (a, b) in enumerate(BANDS) if a < 1.05 * f and b > f / 1.05]


@pytest.mark.parametrize("source", SOURCES)
@pytest.mark.parametrize("psd", ["us_level_4", "us_level_5", "us_level_6"])
def test_round_trip_recovers_the_known_profile(runs, psd, source, capsys):
    # Measured (24 s records, 3 s trimmed at each end, eps = 0.03; rigid / Drake): correlation
    # 0.9972-0.9988 / 0.9979-0.9989; band levels within 0.15 / 0.14 dB except the one-third
    # octave of the comb's zero at V / (4 s_D) = 3.7 Hz (a profile of wavelength twice the
    # wheelbase pitches the bogie and does not bounce it: eq 28 cannot see it), 0.1-0.4 /
    # 0.2-0.6 dB low (other seeds: up to 1.6 dB). Allowed: 3x (0.45 dB, 1 - corr 0.008) and
    # the 2 dB in the notch band.
    scenario, profile, data, _ = runs(psd, source)
    res = _backcalc(data, scenario)
    ref = _reference(profile, data, res, START_M)
    corr, db = _compare(res.elevation_m, ref, res.rate_hz)
    with capsys.disabled():
        print(f"\n{psd} ({source}): corr {corr:.5f}, dB {np.round(db, 2)}")
    notch = _notch_band(res)
    assert np.all(np.abs(db[notch]) < 2.0)
    assert np.max(np.abs(np.delete(db, notch))) < 0.45
    assert corr > 0.992


@pytest.mark.parametrize("speed_kmh", [50.0, 60.0, 70.0])
def test_round_trip_at_seed000s_other_speeds(runs, speed_kmh, capsys):
    # Seed 000 Figure 7's 50, 60 and 70 km/h (rigid route, level 5): the comb's zero moves to
    # V / (4 s_D) = 4.6, 5.6, 6.5 Hz. Measured: corr >= 0.9995, bands within 0.2 dB but the
    # notch's (0.5-1.0 dB low; at 60 km/h 5.6 Hz is at a band edge: 0.5 and 0.4 dB in two).
    # Allowed as at 40 km/h.
    _, profile, _, path = runs("us_level_5", "rigid")
    scenario = _scenario(path).replace(**{"vehicle.speed_kmh": speed_kmh})
    data = _run_rigid(scenario, profile)
    res = _backcalc(data, scenario)
    np.testing.assert_allclose(res.notches_hz, speed_kmh / 3.6 / (4 * 0.75))
    corr, db = _compare(res.elevation_m, _reference(profile, data, res, START_M), res.rate_hz)
    with capsys.disabled():
        print(f"\n{speed_kmh} km/h: corr {corr:.5f}, dB {np.round(db, 2)}")
    notch = _notch_band(res)
    assert np.all(np.abs(db[notch]) < 2.0)
    assert np.max(np.abs(np.delete(db, notch))) < 0.45
    assert corr > 0.995


def _common(a: BackcalcResult, b: BackcalcResult) -> tuple[np.ndarray, np.ndarray]:
    """The two profiles on ``a``'s distances that ``b`` covers."""
    s = a.profile.distance_m
    common = (s >= b.profile.s0_m) & (s <= b.profile.end_m)
    return a.profile.elevation_m[common], b.profile.elevation(s[common])


@pytest.mark.parametrize("source", SOURCES)
def test_two_cars_of_a_train_give_the_same_profile(runs, source, capsys):
    # Seed 000 sec. 5: the head car (motor) and car No. 2 (trailer) over the same track, each
    # back-calculated with its own m_b and m_c, agree. Here car 2 is heavier (bogie 4.6 t, body
    # 28 t) and starts 16 m behind; their profiles on the common distances (18.4 s of the
    # first's 18). Measured (rigid / Drake): corr 0.9985 / 0.9985, bands within 0.02 / 0.02 dB
    # but the notch band, 0.46 / 0.48 dB; allowed 3x (1 - corr 0.005, 0.1 dB) and 2 dB there.
    scenario, profile, data, path = runs("us_level_5", source)
    second = _scenario(path, START_M - 16.0, bogie_mass_kg=4600.0, body_mass_kg=28000.0)
    data2 = _run(second) if source == "drake" else _run_rigid(second, profile)
    a, b = _backcalc(data, scenario), _backcalc(data2, second)
    za, zb = _common(a, b)
    corr, db = _compare(za, zb, a.rate_hz)
    with capsys.disabled():
        print(f"\ntwo cars ({source}): {za.size} samples, corr {corr:.5f}, dB {np.round(db, 2)}")
    notch = _notch_band(a)
    assert np.all(np.abs(db[notch]) < 2.0)
    assert np.max(np.abs(np.delete(db, notch))) < 0.1
    assert corr > 0.995


def test_both_bogies_of_a_car_give_the_same_profile(runs, capsys):
    # The rear bogie runs over the front one's track 2 s_b later: back-calculated from its own
    # bogie and floor sensors (bogie 2's front axle at vehicle.start_m - 2 s_b) it must give the
    # same profile. s_b = 4 m here, so that 2 s_b is 72 samples of V / 100 Hz (a fractional
    # offset would need interpolation, a low-pass: -0.4 dB at 10 Hz for 0.4 sample). Measured:
    # corr 0.9990, bands within 0.01 dB (notch band 0.32 dB); allowed 0.05 dB, 1 - corr 0.003
    # and 2 dB.
    _, profile, _, path = runs("us_level_5", "rigid")
    scenario = _scenario(path, half_bogie_distance_m=4.0)
    data = _run_rigid(scenario, profile)
    kind = get_kind(scenario.vehicle.kind)
    model = kind.prepare(from_table(kind.parameters, {"half_bogie_distance_m": 4.0}, "p"), None)
    rear = _run_rigid(scenario, profile, bogie=2)
    params, front = bogie_from_scenario(scenario, bogie=2)
    assert front == pytest.approx(START_M - model.contact_offsets_m[2])
    b = back_calculate(
        time_s=rear.index.to_numpy(),
        bogie_acceleration_mps2=rear[BOGIE_COL].to_numpy(),
        floor_acceleration_mps2=rear[FLOOR_COL].to_numpy(),
        bogie=params,
        speed_mps=scenario.vehicle.speed_mps,
        front_axle_start_m=front,
    )
    za, zb = _common(b, _backcalc(data, scenario))
    corr, db = _compare(za, zb, b.rate_hz)
    with capsys.disabled():
        print(f"\ntwo bogies: {za.size} samples, corr {corr:.5f}, dB {np.round(db, 2)}")
    notch = _notch_band(b)
    assert np.all(np.abs(db[notch]) < 2.0)
    assert np.max(np.abs(np.delete(db, notch))) < 0.05
    assert corr > 0.997


@pytest.mark.parametrize(
    "change", [{"tyre_stiffness_N_per_m": 1.5}, {"mass_kg": 1.3}], ids=["tyre_x1.5", "bogie_x1.3"]
)
@pytest.mark.parametrize("source", SOURCES)
def test_wrong_bogie_parameters_match_measurably_worse(runs, change, source, capsys):
    # The same record back-calculated with a wrong bogie. Measured, worst band but the notch's
    # (right -> wrong), rigid and Drake alike: tyre stiffness x 1.5: 0.14 -> 5.1 dB (corr
    # 0.9988 -> 0.9968); bogie mass x 1.3: 0.14 -> 2.7 dB (corr 0.9988 -> 0.9983): the high
    # bands, where the tyre and inertia terms of eq 28 dominate. Asserted: beyond the issue's
    # 2 dB and 6x (a third of the measured 19-36x) the right one's, and a lower correlation.
    scenario, profile, data, _ = runs("us_level_5", source)
    right = _backcalc(data, scenario)
    params, _ = bogie_from_scenario(scenario)
    wrong_params = dataclasses.replace(
        params, **{k: f * getattr(params, k) for k, f in change.items()}
    )
    wrong = _backcalc(data, scenario, wrong_params)
    ref = _reference(profile, data, right, START_M)
    c_right, db_right = _compare(right.elevation_m, ref, right.rate_hz)
    c_wrong, db_wrong = _compare(wrong.elevation_m, ref, wrong.rate_hz)
    notch = _notch_band(right)
    worst_right = np.max(np.abs(np.delete(db_right, notch)))
    worst_wrong = np.max(np.abs(np.delete(db_wrong, notch)))
    with capsys.disabled():
        print(
            f"\n{list(change)}: worst band {worst_right:.3f} -> {worst_wrong:.3f} dB, corr "
            f"{c_right:.5f} -> {c_wrong:.5f}, bands {np.round(db_wrong, 2)}"
        )
    assert worst_wrong > max(2.0, 6 * worst_right)
    assert c_wrong < c_right


def test_cli_writes_a_profile_a_scenario_loads(runs, tmp_path, capsys):
    # `vbi backcalc` on the run's logged table (a record as `vbi run` writes it) gives the
    # function's profile, and the CSV is a measured profile a scenario accepts.
    scenario, _, data, path = runs("us_level_5", "rigid")
    record = tmp_path / "record.csv"
    data.to_csv(record, index_label="time_s")
    out = tmp_path / "profile.csv"
    sets = [
        f"irregularity.file={path}",
        "bridge.spans_m=[25.0]",
        "bridge.n_modes=1",
        "bridge.youngs_modulus_Pa=3.5e12",
        f"simulation.duration_s={DURATION_S}",
        f"vehicle.start_m={START_M}",
    ]
    args = ["backcalc", str(record), "--scenario", str(EXAMPLE), "--out", str(out)]
    assert (
        main(args + sum((["--set", s] for s in sets), []) + ["--set", "irregularity.kind=measured"])
        == 0
    )
    assert "wrote" in capsys.readouterr().out
    written = load_profile_csv(out)
    expected = _backcalc(data, scenario).profile
    np.testing.assert_allclose(written.elevation_m, expected.elevation_m, rtol=0, atol=1e-12)
    assert written.s0_m == pytest.approx(expected.s0_m)
    checked = check_profile_csv("irregularity.file", out.name, out.parent)
    assert checked.n_samples == expected.n_points


@pytest.mark.slow  # a 24 s Drake run on 12 spans with 36 modes, about 20 s
def test_on_a_flexible_bridge_it_recovers_the_running_surface(tmp_path, capsys):
    # On the example's 25 m spans (first mode 4.1 Hz, in the band) the tyres run on the
    # irregularity plus the deck's deflection under them: the back-calculation recovers that
    # running surface (d + T u: the logged tyre deflection plus the axle's motion, VerticalVbi's
    # d = phi q + r - T u). Measured: running surface corr 0.9991, bands within 0.08 dB (notch
    # -1.2 dB); the irregularity alone corr 0.9981, bands up to 0.2 dB (the deck's in-band rms
    # 0.16 mm against 3.4 mm). Asserted: 3x, 2 dB at the notch, and the surface matched better.
    profile = generate_profile(
        "us_level_5", length_m=450.0, spacing_m=0.05, wavelength_min_m=0.5,
        wavelength_max_m=50.0, seed=5, start_m=-100.0,
    )  # fmt: skip
    path = profile.to_csv(tmp_path / "profile.csv")
    scenario = load_scenario(EXAMPLE).replace(
        **{
            "irregularity.kind": "measured",
            "irregularity.file": str(path),
            "bridge.spans_m": [25.0] * 12,
            "bridge.n_modes": 36,
            "simulation.duration_s": DURATION_S,
            "vehicle.start_m": -30.0,
        }
    )
    data = _run(scenario)
    res = _backcalc(data, scenario)
    t = data.index.to_numpy()
    fs = (t.size - 1) / (t[-1] - t[0])
    sd = scenario.vehicle.parameters.get("half_wheelbase_m", 0.75)
    surface = (
        data["contact_bogie1_axle1_deflection_m"]
        + data["vehicle_bogie1_z_m"]
        + sd * data["vehicle_bogie1_pitch_rad"]
    ).to_numpy()
    irregularity = data["contact_bogie1_axle1_irregularity_m"].to_numpy()
    times = t[0] + np.arange(int(round((t[-1] - t[0]) * res.rate_hz)) + 1) / res.rate_hz
    keep = (times >= res.time_s[0] - 1e-9) & (times <= res.time_s[-1] + 1e-9)
    out = {}
    for name, x in (("surface", surface), ("irregularity", irregularity)):
        ref = resample_eq32(band_pass(x, fs), fs, res.rate_hz)[keep]
        out[name] = _compare(res.elevation_m, ref, res.rate_hz)
    with capsys.disabled():
        for name, (corr, db) in out.items():
            print(f"\nflexible bridge, {name}: corr {corr:.5f}, dB {np.round(db, 2)}")
    notch = _notch_band(res)
    corr, db = out["surface"]
    assert np.all(np.abs(db[notch]) < 2.0)
    assert np.max(np.abs(np.delete(db, notch))) < 0.25
    assert corr > 0.997
    assert corr > out["irregularity"][0]


def _write(path: Path, rows: list[str]) -> Path:
    path.write_text("\n".join(rows) + "\n")
    return path


def _good_rows(n: int = 1200, rate: float = 100.0) -> list[str]:
    t = np.arange(n) / rate
    a = 0.1 * np.sin(2 * math.pi * 1.3 * t)
    return [f"time_s,{BOGIE_COL},{FLOOR_COL}"] + [
        f"{x:.6f},{y:.9g},{y:.9g}" for x, y in zip(t, a, strict=True)
    ]


def _bad_records(tmp_path: Path) -> dict[str, tuple[Path, str]]:
    rows = _good_rows()
    nan = rows.copy()
    nan[40] = nan[40].rsplit(",", 1)[0] + ",nan"
    back = rows.copy()
    back[30], back[31] = back[31], back[30]
    irregular = rows.copy()
    irregular[50] = "0.4905," + irregular[50].split(",", 1)[1]
    missing = [r.rsplit(",", 1)[0] for r in rows]
    return {
        "nan": (
            _write(tmp_path / "nan.csv", nan),
            f"nan.csv:41:25: {FLOOR_COL} = 'nan' is not a finite number",
        ),
        "non_monotonic": (
            _write(tmp_path / "back.csv", back),
            "back.csv:32:1: time_s = 0.29 s after 0.3 s on line 31",
        ),
        "too_short": (
            _write(tmp_path / "short.csv", _good_rows(600)),
            "lasts 5.99 s (600 samples); at least 10 s",
        ),
        "irregular": (_write(tmp_path / "irr.csv", irregular), "must be uniformly sampled"),
        "slow": (
            _write(tmp_path / "slow.csv", _good_rows(300, 15.0)),
            "sampled at 15 Hz; the back-calculation needs more than 20 Hz",
        ),
        "missing_column": (
            _write(tmp_path / "miss.csv", missing),
            f"miss.csv:1: no column {FLOOR_COL!r}",
        ),
        "empty": (_write(tmp_path / "empty.csv", [""]), "the file is empty"),
        "absent": (tmp_path / "nope.csv", "does not exist"),
    }


@pytest.mark.parametrize(
    "case",
    ["nan", "non_monotonic", "too_short", "irregular", "slow", "missing_column", "empty", "absent"],
)
def test_bad_records_fail_with_a_located_error(tmp_path, capsys, case):
    path, expected = _bad_records(tmp_path)[case]
    code = main(["backcalc", str(path), "--scenario", "straddle_seed000_us5_40kmh"])
    err = capsys.readouterr().err
    assert code == 1
    assert str(path) in err and expected in err, err
    assert "Traceback" not in err


def test_a_vehicle_without_bogies_is_refused(tmp_path, capsys):
    path = _write(tmp_path / "rec.csv", _good_rows())
    code = main(["backcalc", str(path), "--scenario", "sprung_mass"])
    assert code == 2
    assert "has no DOF 'bogie1_z'" in capsys.readouterr().err


def test_eq32_resampling_and_the_comb_zeros():
    # eq 32 picks z_1(round((k - 1) f_1 / f_2) + 1): 2000 Hz -> 100 Hz keeps every 20th sample
    x = np.arange(2001.0)
    np.testing.assert_array_equal(resample_eq32(x, 2000.0, 100.0), x[::20])
    # 3 Hz from 7 Hz: indices round(k 7 / 3)
    np.testing.assert_array_equal(resample_eq32(np.arange(10.0), 7.0, 3.0), [0, 2, 5, 7])
    # zeros of 1 + exp(-i w tau), tau = 2 s_D / V: (2k + 1) V / (4 s_D)
    bogie = BogieBounce(4000.0, 1.2e6, 1.24e4, 3.5e5, 1.85e4, 0.75)
    t = np.arange(0.0, 20.0, 0.01)
    res = back_calculate(
        time_s=t,
        bogie_acceleration_mps2=np.sin(t),
        floor_acceleration_mps2=np.sin(t),
        bogie=bogie,
        speed_mps=25.0,
    )
    np.testing.assert_allclose(res.notches_hz, [25.0 / 3.0])


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"floor_acceleration_mps2": np.zeros(5)}, "floor_acceleration_mps2 has shape (5,)"),
        ({"time_s": np.r_[0.0, 0.01, np.arange(2, 2000) * 0.01]}, None),
        ({"speed_mps": -1.0}, "speed_mps = -1.0: must be finite and > 0"),
        ({"band_hz": (0.0, 10.0)}, "band_hz = (0, 10) Hz must satisfy 0 < low < high"),
        ({"regularization": 1.5}, "regularization = 1.5: must be in (0, 1)"),
        ({"rate_hz": 20.0}, "must exceed twice the band's upper edge 10 Hz"),
        ({"time_s": np.arange(2000) * 0.05}, "band_hz = (0.5, 10) Hz must satisfy 0 < low"),
        ({"time_s": np.arange(2000) * 0.004}, "the record lasts 7.996 s; at least 10 s"),
    ],
    ids=["shape", "valid", "speed", "band", "eps", "rate", "nyquist", "short"],
)
def test_back_calculate_checks_its_arguments(kwargs, message):
    # the function's own checks (the CLI's record reader names file and line before these)
    t = np.arange(2000) * 0.01
    args = dict(
        time_s=t,
        bogie_acceleration_mps2=np.sin(t),
        floor_acceleration_mps2=np.sin(t),
        bogie=BogieBounce(4000.0, 1.2e6, 1.24e4, 3.5e5, 1.85e4, 0.75),
        speed_mps=11.1,
    )
    args.update(kwargs)
    if message is None:
        back_calculate(**args)
        return
    with pytest.raises(ValueError) as err:
        back_calculate(**args)
    assert message in str(err.value)

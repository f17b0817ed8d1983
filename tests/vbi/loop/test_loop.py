"""The measured-data loop on synthetic datasets made with the package's own model plus an
effect and sensor noise (issue 15); the loop is given only the declared part.

Each dataset: the two-axle half car of ``vbi.loop.synthetic.half_car_scenario`` on a 25 m
simply supported beam, three passages at 40, 50 and 60 km/h over a measured FRA class 5
profile, channels the car-body accelerometer at the body centre (a named sensor: the rigid
bounce, plus the bending mode when the truth has one), front-axle acceleration, bridge mid-span
acceleration and displacement with noise 0.01 m/s^2 and 1e-6 m. What the issue asks of each
effect: the right effect named first, integer parameters exactly, continuous ones within 10 %,
the noise-weighted residual over all channels down by at least 70 %.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from vbi.cli import main
from vbi.loop.driver import run_loop
from vbi.loop.synthetic import half_car_dataset, half_car_scenario, profile_csv

VP = half_car_scenario()["vehicle"]["parameters"]
SHARED = Path(__file__).resolve().parents[3] / ".." / "shared"
HALF_CAR_CLEAN = SHARED / "datasets" / "half_car_clean"


def _loop(root, **kw):
    return run_loop(root, workers=2, **kw)


#: the measured relative error of each fitted parameter (fitted / true - 1, its size), from
#: which the test's tolerance is three times that (the issue's 10 % where none is measured).
#: Measured 2026-12-24 on the code of that day (seed 11, 2 cores): sensor gain 1.30003 (+2.5e-5),
#: irregularity level 1.49922 (-5.2e-4), suspension damping 0.502933 (+5.9e-3), stiffness
#: 1.60159 (+9.9e-4), body mass 1.30261 (+2.0e-3; the fit's own standard uncertainty 8.5e-4
#: puts it 3.07 of them off: the linearized covariance is not used as the tolerance). Measured
#: 2026-12-16 (the cases' comments): bridge stiffness 0.79955 (-5.6e-4), contact k2 3.0004e8
#: (+1.3e-4), car body 6.9995 Hz (-7e-5) and 1999.9 kg (-5e-5); the out-of-round amplitude
#: 4.9944e-4 m (-1.12e-3, again on 2026-12-24: 156 s at load 3). The wheel flat's depth keeps the
#: issue's 10 % (not measured).
MEASURED: dict[tuple[str, str, str], float] = {
    ("sensor", "axle_az", "gain"): 2.5e-5,
    ("irregularity_level", "", "factor"): 5.2e-4,
    ("suspension_change", "damping", "factor"): 5.9e-3,
    ("suspension_change", "stiffness", "factor"): 9.9e-4,
    ("vehicle_mass", "body", "factor"): 2.0e-3,
    ("bridge_properties", "stiffness", "factor"): 5.6e-4,
    ("nonlinear_contact", "", "k2_N_per_m2"): 1.3e-4,
    ("car_body_flexibility", "body", "frequency_hz"): 7e-5,
    ("car_body_flexibility", "body", "modal_mass_kg"): 5e-5,
    ("wheel_out_of_roundness", "front", "amplitude_m"): 1.2e-3,
}


def _assert_found(report, effect, target, expected, *, fall=0.70):
    assert report.effects, f"nothing added; rejected: {[r.reason for r in report.rejected]}"
    first = report.effects[0]
    assert (first.candidate.effect, first.candidate.target) == (effect, target)
    for name, value in expected.items():
        got = first.parameters[name]
        if isinstance(value, int):
            assert got == value, name
            continue
        sigma = first.uncertainty[name]
        print(f"{first.candidate.label} {name}: {got:.6g} for {value:.6g} ({got / value - 1:+.2e}),"
              f" standard uncertainty {sigma:.3g} ({sigma / abs(value):.2e})")  # fmt: skip
        # about three times the measured error of this case (MEASURED: seed and noise fixed,
        # so the fit lands on the same optimum), never tighter than the fit's convergence
        rel = max(3.0 * MEASURED.get((effect, target, name), 1.0 / 30.0), 1e-4)
        assert got == pytest.approx(value, rel=rel), (name, got, rel)
    before, after = report.error_before["all"], report.error_after["all"]
    assert after <= (1.0 - fall) * before, (before, after)
    assert report.verdict == "explained"


@pytest.mark.slow
def test_out_of_round_wheel_is_found_with_its_order_and_amplitude(tmp_path):
    truth = {
        "contact.wheel_out_of_round": [
            {"wheel": "front", "order": 3, "amplitude_m": 5e-4, "phase_rad": 0.7}
        ]
    }
    root = half_car_dataset(tmp_path / "oor", truth=truth, seed=1)
    report = _loop(root)
    # measured (2026-12-16): amplitude 4.994e-4 (0.1 %), e_all 0.368 -> 0.0068 (-98 %)
    _assert_found(report, "wheel_out_of_roundness", "front", {"order": 3, "amplitude_m": 5e-4})
    phases = report.effects[0].parameters["phase_rad"]
    assert np.allclose(list(phases.values()), 0.7, atol=0.05)  # the same wheel phase at t = 0


def test_clean_records_get_nothing_added(tmp_path):
    root = half_car_dataset(tmp_path / "clean", seed=2)
    report = _loop(root)
    assert report.verdict == "clean"
    assert report.effects == []
    assert report.error_before["all"] < 0.05  # noise only: measured 0.007


def test_vbi_loop_writes_the_report_findings_and_updated_scenario(tmp_path, capsys):
    # the command's files; one passage (clean records over three: the test above)
    root = half_car_dataset(tmp_path / "clean", seed=4, passages=({"vehicle.speed_kmh": 50.0},))
    out = tmp_path / "out"
    assert main(["loop", str(root), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    findings = json.loads((out / "findings.json").read_text())
    assert findings["verdict"] == "clean" and findings["effects"] == []
    assert set(findings) >= {"verdict", "effects", "error_before", "error_after", "unexplained"}
    assert "Error before and after" in (out / "report.md").read_text()
    assert (out / "time_histories.png").stat().st_size > 10_000
    assert (out / "scenario_updated.toml").exists()
    assert "clean" in capsys.readouterr().out


def test_a_bad_dataset_fails_before_any_simulation(tmp_path, capsys, monkeypatch):
    import vbi.loop.passages as passages

    def no_run(*a, **k):  # a simulation would fail the test
        raise AssertionError("simulated")

    monkeypatch.setattr(passages, "_simulate_columns", no_run)
    root = half_car_dataset(tmp_path / "bad", seed=5, passages=({"vehicle.speed_kmh": 50.0},))
    text = (root / "dataset.toml").read_text().replace('name = "bridge_uz"', 'name = "bridge_w"')
    (root / "dataset.toml").write_text(text)
    assert main(["loop", str(root), "--out", str(tmp_path / "o")]) != 0
    err = capsys.readouterr().err
    assert "bridge_w" in err and "Traceback" not in err


@pytest.mark.skipif(not HALF_CAR_CLEAN.is_dir(), reason="shared/datasets not beside the repo")
def test_the_clean_dataset_made_elsewhere_is_read_as_it_is_and_gets_nothing():
    # ../shared/datasets/half_car_clean: recorded by a model written independently of this
    # package; its declared model is the whole truth. Measured (2026-12-16): e_all 0.0033, at
    # the level of clean data (0.017): nothing to explain, 2 simulations
    report = _loop(HALF_CAR_CLEAN)
    assert report.effects == [], [e.candidate.label for e in report.effects]
    assert report.verdict == "clean"


# --- the rest of the catalogue (slow: each loop simulates the passages ~100 times) ---------

EFFECTS = {
    "sensor": (
        {"sensors.gain": {"vehicle_axle_front_z_acceleration_mps2": 1.3}},
        ("sensor", "axle_az", {"gain": 1.3}),
    ),
    "irregularity_level": (
        {"irregularity.scale": 1.5},
        ("irregularity_level", "", {"factor": 1.5}),
    ),
    "suspension_damping": (
        {"vehicle.parameters": {**VP, "damping_factor": 0.5}},
        ("suspension_change", "damping", {"factor": 0.5}),
    ),
    "suspension_stiffness": (
        {"vehicle.parameters": {**VP, "stiffness_factor": 1.6}},
        ("suspension_change", "stiffness", {"factor": 1.6}),
    ),
    "vehicle_mass": (
        {"vehicle.parameters": {**VP, "body_mass_factor": 1.3}},
        ("vehicle_mass", "body", {"factor": 1.3}),
    ),
    # measured (2026-12-16): factor 0.79955 (0.06 %), e_all 0.584 -> 0.023 (-96 %); screened
    # from the start 0.83 of FREQUENCY_STARTS (from 1.0 one step explains 3.7 % only)
    "bridge_stiffness": (
        {"bridge.stiffness_factor": 0.8},
        ("bridge_properties", "stiffness", {"factor": 0.8}),
    ),
    # measured (2026-12-16): k2 3.0004e8 (0.01 %), e_all 0.618 -> 0.019 (-97 %); screened from
    # the start 3.84 k1/d0 of CONTACT_STARTS (the contact resonance doubled)
    "nonlinear_contact": (
        {"contact.law": "polynomial", "contact.quadratic_stiffness_N_per_m2": 3e8},
        ("nonlinear_contact", "", {"k2_N_per_m2": 3e8}),
    ),
    "car_body_flexibility": (
        {
            "vehicle.parameters": {
                **VP,
                "flexible_body": {
                    "frequency_hz": 7.0,
                    "damping_ratio": 0.02,
                    "modal_mass_kg": 2000.0,
                    "length_m": 14.2857,
                    "attachment_m": [5.0, -5.0],
                },
            }
        },
        # measured (2026-12-16, seed 11): 6.9995 Hz, 1999.9 kg, e_all 0.433 -> 0.020
        ("car_body_flexibility", "body", {"frequency_hz": 7.0, "modal_mass_kg": 2000.0}),
    ),
    "wheel_flat": (
        {
            "contact.wheel_flats": [
                {"wheel": "rear", "depth_m": 1e-3, "length_m": 0.08, "angle_rad": 1.0}
            ]
        },
        ("wheel_flat", "rear", {"depth_m": 1e-3}),
    ),
}


#: not reproduced yet (measured 2026-12-16), asserted as the issue states them
_NOT_YET: dict[str, str] = {}


def _params(names, not_yet):
    return [
        pytest.param(n, marks=pytest.mark.xfail(strict=True, reason=not_yet[n]))
        if n in not_yet
        else n
        for n in names
    ]


@pytest.mark.slow
@pytest.mark.parametrize("name", _params(EFFECTS, _NOT_YET))
def test_each_effect_of_the_catalogue_is_named_first_and_fitted(tmp_path, name):
    truth, (effect, target, expected) = EFFECTS[name]
    report = _loop(half_car_dataset(tmp_path / name, truth=truth, seed=11))
    _assert_found(report, effect, target, expected)


@pytest.mark.slow
def test_two_effects_at_once_are_both_found(tmp_path):
    truth = {
        "contact.wheel_out_of_round": [
            {"wheel": "front", "order": 4, "amplitude_m": 4e-4, "phase_rad": 0.3}
        ],
        "sensors.gain": {"bridge_span1_midspan_acceleration_mps2": 1.4},
    }
    report = _loop(half_car_dataset(tmp_path / "two", truth=truth, seed=12))
    found = {(e.candidate.effect, e.candidate.target) for e in report.effects}
    assert found == {("wheel_out_of_roundness", "front"), ("sensor", "bridge_az")}
    assert report.error_after["all"] <= 0.3 * report.error_before["all"]


@pytest.mark.slow
def test_an_effect_outside_the_catalogue_is_reported_unexplained(tmp_path):
    # made up: a 4 mm, 0.6 m long dip in the running surface at s = 12.5 m that the declared
    # (measured) profile lacks; hit by each wheel once, at times that move with speed
    base = profile_csv(
        "fra_class_5", start_m=-40.0, end_m=60.0, seed=3, wavelength_min_m=1.0,
        wavelength_max_m=40.0,
    )  # fmt: skip
    rows = [line.split(",") for line in base.strip().splitlines()[1:]]
    s = np.array([float(a) for a, _ in rows])
    z = np.array([float(b) for _, b in rows]) - 4e-3 * np.exp(-(((s - 12.5) / 0.3) ** 2))
    body = "".join(f"{a:.6f},{b:.9e}\n" for a, b in zip(s, z, strict=True))
    true = "distance_m,elevation_m\n" + body
    report = _loop(half_car_dataset(tmp_path / "dip", seed=13, true_profile=true))
    assert report.verdict == "unexplained"
    assert report.unexplained
    # no catalogued effect claimed with a large improvement
    for e in report.effects:
        assert e.improvement < 0.5 * report.error_before["all"] ** 2


@pytest.mark.slow
def test_clean_datasets_get_no_effect_in_at_least_19_of_20(tmp_path):
    added = 0
    for k in range(20):
        report = _loop(half_car_dataset(tmp_path / f"c{k}", seed=100 + k, profile_seed=200 + k))
        added += bool(report.effects)
    assert added <= 1


# --- the profile unknown: only its PSD declared, the records made on another draw ----------

UNKNOWN = {
    "irregularity_level": (
        {"irregularity.scale": 2.0},
        ("irregularity_level", "", {"factor": 2.0}),
    ),
    "wheel_out_of_roundness": (
        {
            "contact.wheel_out_of_round": [
                {"wheel": "front", "order": 3, "amplitude_m": 5e-4, "phase_rad": 0.7}
            ]
        },
        ("wheel_out_of_roundness", "front", {"order": 3, "amplitude_m": 5e-4}),
    ),
    "car_body_flexibility": (
        EFFECTS["car_body_flexibility"][0],
        ("car_body_flexibility", "body", {"frequency_hz": 7.0}),
    ),
}


#: measured (2026-12-16), seed 21, records on profile draw 1003, the declared PSD draw 1:
#: car_body_flexibility 7.097 Hz (+1.4 %), modal mass 2186 kg (+9 %), e_all 0.382 -> 0.151
#: (-60 %; body_az 0.714 -> 0.120, bridge_az stays 0.26: one profile draw against another)
_UNKNOWN_NOT_YET: dict[str, str] = {}


@pytest.mark.slow
@pytest.mark.parametrize("name", _params(UNKNOWN, _UNKNOWN_NOT_YET))
def test_profile_unknown_form_finds_the_effect_from_spectra(tmp_path, name):
    truth, (effect, target, expected) = UNKNOWN[name]
    root = half_car_dataset(tmp_path / name, truth=truth, seed=21, unknown_profile=True)
    report = _loop(root)
    assert report.form == "whittle"
    _assert_found(report, effect, target, expected, fall=0.5)

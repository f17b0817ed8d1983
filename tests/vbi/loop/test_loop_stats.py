"""The loop's verdict from its calibration and the Whittle profile-unknown form (issue 21).

Datasets: the synthetic half car of ``vbi.loop.synthetic`` (three passages at 40, 50 and 60
km/h, four channels, noise 0.01 m/s^2 and 1e-6 m). The independent half car the issue asks
for (``tests/vbi/loop/independent_half_car.py``, branch ``indep``) was not committed when these
were written; the same assertions are to be repeated on it.

What is asserted, from the issue:

- a residual above the calibrated clean-data level that no catalogue effect explains is
  ``unexplained`` and named (a 50 Hz mains line and an impulse train on the body channel);
- with only the profile's PSD declared, an irregularity 1.6 times the declared level is found
  within 10 %;
- the level change the report states it can claim: twice it is found, a quarter of it is not
  claimed (and clean records get nothing).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from vbi.loop.driver import run_loop
from vbi.loop.synthetic import half_car_dataset, half_car_scenario


def _loop(root, **kw):
    return run_loop(root, workers=2, **kw)


def _add_to_channel(root, channel, signal):
    """Add ``signal(t, passage index)`` to ``channel`` of every passage file of ``root``."""
    for i, path in enumerate(sorted(root.glob("pass_*.csv"))):
        frame = pd.read_csv(path, index_col=0)
        t = frame.index.to_numpy(float)
        frame[channel] = frame[channel].to_numpy(float) + signal(t, i)
        frame.to_csv(path, float_format="%.17g")


@pytest.mark.slow
def test_a_mains_line_and_an_impulse_train_are_unexplained_and_named(tmp_path):
    # outside the catalogue: 50 Hz at 0.05 m/s^2 (5 x the noise; the case, which the
    # fixed floor called clean) and 20 ms half-sine pulses of 0.5 m/s^2 every 0.45 s (not a
    # wheel's period: 0.28 s at 40 km/h, 0.19 s at 60) on the car-body channel
    root = half_car_dataset(tmp_path / "mains", seed=31)

    def extra(t, i):
        line = 0.05 * np.sin(2 * np.pi * 50.0 * t + 0.3 * i)
        phase = np.mod(t - 0.1, 0.45)
        pulses = np.where(phase < 0.02, 0.5 * np.sin(np.pi * phase / 0.02), 0.0)
        return line + pulses

    _add_to_channel(root, "body_az", extra)
    report = _loop(root)
    assert report.verdict == "unexplained", report.log
    assert report.effects == [], [e.candidate.label for e in report.effects]
    assert report.error_before["all"] > report.clean_error_before
    lines = [
        u
        for u in report.unexplained
        if u["kind"] == "speed_independent" and abs(u["frequency_hz"] - 50.0) < 0.5
    ]
    assert lines and "body_az" in lines[0]["channel"] and lines[0]["scales_with_speed"] is False
    assert any(u["kind"] == "impulsive" and u["channel"] == "body_az" for u in report.unexplained)


#: the profile unknown: only its PSD declared, the records made on another draw (seed 21)
def _unknown(tmp_path, name, scale=None, *, seed=21, profile_seed=3):
    truth = None if scale is None else {"irregularity.scale": float(scale)}
    return half_car_dataset(
        tmp_path / name, truth=truth, seed=seed, profile_seed=profile_seed, unknown_profile=True
    )


@pytest.mark.slow
def test_profile_unknown_irregularity_level_1_6_is_found_within_10_percent(tmp_path):
    report = _loop(_unknown(tmp_path, "level", 1.6))
    assert report.form == "whittle"
    assert report.effects, [r.reason for r in report.rejected]
    first = report.effects[0]
    assert first.candidate.effect == "irregularity_level"
    assert first.parameters["factor"] == pytest.approx(1.6, rel=0.10)
    assert report.verdict == "explained"


@pytest.mark.slow
def test_profile_unknown_stated_resolution_twice_found_a_quarter_not_claimed(tmp_path):
    clean = _loop(_unknown(tmp_path, "clean"))
    assert clean.verdict == "clean" and clean.effects == []
    sd_db, res_db = clean.resolution_db
    assert 0.0 < sd_db < res_db < 6.0
    # a power level change of 2 and of 1/4 of the stated resolution: the amplitude factor
    # 10^(dB / 20) on the irregularity
    twice = _loop(_unknown(tmp_path, "twice", 10.0 ** (2.0 * res_db / 20.0)))
    assert [e.candidate.effect for e in twice.effects][:1] == ["irregularity_level"], twice.log
    found_db = 20.0 * math.log10(twice.effects[0].parameters["factor"])
    assert found_db == pytest.approx(2.0 * res_db, rel=0.5)
    quarter = _loop(_unknown(tmp_path, "quarter", 10.0 ** (0.25 * res_db / 20.0)))
    assert quarter.effects == [], [e.candidate.label for e in quarter.effects]


def _bending_truth():
    vp = half_car_scenario()["vehicle"]["parameters"]
    # 9.5 Hz, 2 % (the case) on an 18 m body: not the 14.3 m the candidate starts from
    body = {
        "frequency_hz": 9.5,
        "damping_ratio": 0.02,
        "modal_mass_kg": 2000.0,
        "length_m": 18.0,
        "attachment_m": [5.0, -5.0],
    }
    return {"vehicle.parameters": {**vp, "flexible_body": body}}


@pytest.mark.slow
def test_profile_known_car_body_bending_of_another_length_is_found(tmp_path):
    # the body accelerometer above the front suspension (x = 5 m, the case)
    root = half_car_dataset(tmp_path / "bend", truth=_bending_truth(), seed=41, body_sensor_m=5.0)
    report = _loop(root)
    assert report.effects, [r.reason for r in report.rejected]
    first = report.effects[0]
    assert first.candidate.effect == "car_body_flexibility"
    assert first.parameters["frequency_hz"] == pytest.approx(9.5, rel=0.05)
    assert first.parameters["damping_ratio"] == pytest.approx(0.02, rel=0.20)
    assert report.error_after["all"] <= 0.3 * report.error_before["all"]

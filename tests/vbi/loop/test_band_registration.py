"""The compared band (vbi.loop.band: lowpass_hz, noise_record) and the time registration
(vbi.loop.registration, [dataset] time_shift_max_s) of the measured-data loop (issue 20,
items 6 and 7)."""

from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

from vbi.loop.band import LOWPASS_ORDER, lowpass, noise_levels
from vbi.loop.dataset import Channel, DatasetError, load_dataset, write_dataset
from vbi.loop.driver import run_loop
from vbi.loop.registration import model_on_times, register
from vbi.loop.synthetic import MOVING_FORCE_CHANNELS, moving_force_scenario
from vbi.loop.synthetic import shifted_moving_force_dataset as shifted_dataset

FS = 1024.0
CHANNELS = MOVING_FORCE_CHANNELS


# ------------------------------------------------------------------ the low-pass
def test_lowpass_halves_the_amplitude_at_the_cutoff_and_keeps_the_phase():
    # forward-backward Butterworth: |H|^2 of the order-4 design, 1/2 at the cutoff exactly;
    # a tone of 20 Hz through a 20 Hz cutoff: measured 0.50000 (middle of a 20 s record)
    t = np.arange(0.0, 20.0, 1.0 / FS)
    mid = slice(4096, -4096)
    for f, expected in ((20.0, 0.5), (5.0, 1.0 / (1.0 + 0.25 ** (2 * LOWPASS_ORDER)))):
        y = lowpass(np.sin(2 * np.pi * f * t), FS, 20.0)
        amp = np.sqrt(2.0 * np.mean(y[mid] ** 2))
        assert amp == pytest.approx(expected, abs=1e-4)  # measured error < 1e-5
        # zero phase: the filtered tone crosses zero where the tone does (< 1e-4 sample)
        ref = np.sin(2 * np.pi * f * t[mid])
        assert float(np.max(np.abs(y[mid] / expected - ref))) < 1e-3
    with pytest.raises(ValueError, match="Nyquist"):
        lowpass(np.zeros(100), FS, 512.0)


def test_noise_level_of_a_quiet_record_is_taken_in_the_band():
    # a quiet record of a 2 Hz line of amplitude A plus a 98 Hz generator line of amplitude
    # 10 A: through a 20 Hz low-pass the std is A / sqrt(2) (pass-band gain 1 - 4e-12 at
    # 2 Hz; 98 Hz attenuated by 1 / (1 + 4.9^8), 3e-6): measured relative error 1.3e-3
    # (the filter's transients at the record's edges, 27 samples of odd padding)
    t = np.arange(0.0, 24.0, 1.0 / FS)
    a = 1e-6
    rec = pd.DataFrame(
        {"s": a * np.sin(2 * np.pi * 2 * t) + 10 * a * np.sin(2 * np.pi * 98 * t)},
        index=pd.Index(t, name="time_s"),
    )
    level = noise_levels(rec, {"s": 20.0})["s"]
    assert level == pytest.approx(a / math.sqrt(2.0), rel=4e-3)
    assert noise_levels(rec, {"s": None})["s"] == pytest.approx(a * math.sqrt(101 / 2), rel=1e-3)


def _tiny(tmp_path, *, lowpass_hz=20.0, noise_record=True, shift=None, drop=None):
    t = np.arange(0.0, 2.0, 1.0 / FS)
    frame = pd.DataFrame({"x": np.sin(t), "y": np.cos(t)}, index=pd.Index(t))
    quiet = frame.copy() * 1e-3
    chans = [Channel("x", "mx", 0.1, lowpass_hz), Channel("y", "my", None, None)]
    root = tmp_path / "ds"
    write_dataset(
        root,
        name="tiny",
        passages=[("p.csv", {}, frame)],
        channels=chans,
        noise_record=("quiet.csv", quiet) if noise_record else None,
        time_shift_max_s=shift,
    )
    (root / "scenario.toml").write_text("")
    if drop:
        quiet.drop(columns=[drop]).rename_axis("time_s").to_csv(root / "quiet.csv")
    return root


def test_the_noise_record_wins_over_noise_rms_and_is_low_passed(tmp_path):
    ds = load_dataset(_tiny(tmp_path))
    assert ds.lowpass_hz == {"x": 20.0, "y": None}
    quiet = pd.read_csv(ds.noise_record, index_col=0)
    expected = noise_levels(quiet, ds.lowpass_hz)
    assert ds.noise_rms == pytest.approx(expected, rel=1e-12)
    assert ds.noise_rms["x"] != 0.1  # the declared noise_rms loses to the record


@pytest.mark.parametrize(
    ("kw", "words"),
    [
        ({"lowpass_hz": 512.0}, ["lowpass_hz = 512.0", "Nyquist", "512", "line"]),
        ({"lowpass_hz": 900.0}, ["lowpass_hz = 900.0", "Nyquist"]),
        ({"lowpass_hz": -3.0}, ["lowpass_hz = -3.0", "> 0"]),
        ({"drop": "y"}, ["quiet.csv:1:", "no column 'y'"]),
        ({"shift": 2.5}, ["time_shift_max_s = 2.5", "shorter than the record p.csv"]),
        ({"shift": -0.1}, ["time_shift_max_s = -0.1", ">= 0"]),
    ],
)
def test_bad_band_and_shift_keys_name_the_key(tmp_path, kw, words):
    with pytest.raises(DatasetError) as err:
        load_dataset(_tiny(tmp_path, **kw))
    for w in words:
        assert w in str(err.value), str(err.value)


def test_settings_beside_the_file_are_checked_as_if_written_in_it(tmp_path):
    # a read-only dataset without a bound or a quiet record: both given beside it (vbi loop
    # --time-shift-max, --noise-record) give the dataset the file would with them written in
    root = _tiny(tmp_path, noise_record=True)
    quiet = root / "quiet.csv"
    bare = _tiny(tmp_path / "bare", noise_record=False)
    ds = load_dataset(bare, settings={"time_shift_max_s": 0.3, "noise_record": str(quiet)})
    assert ds.shift_bound_s == 0.3
    assert ds.noise_rms == pytest.approx(load_dataset(root).noise_rms, rel=1e-12)
    assert load_dataset(bare).shift_bound_s == 0.0
    with pytest.raises(DatasetError, match=r"time_shift_max_s = 2.5 s is not shorter"):
        load_dataset(bare, settings={"time_shift_max_s": 2.5})
    with pytest.raises(DatasetError, match=r"dataset setting 'name': allowed noise_record"):
        load_dataset(bare, settings={"name": "other"})


# ------------------------------------------------------------------ registration
def test_model_on_times_shifts_and_holds_the_ends():
    tm = np.linspace(0.0, 1.0, 11)
    y = 2.0 * tm + 1.0
    out = model_on_times(np.array([-1.0, 0.25, 0.5, 2.0]), tm, y, shift_s=0.1)
    # y(t - 0.1), linear: exact; held at y(0) = 1 and y(1) = 3 outside
    assert out == pytest.approx([1.0, 1.3, 1.8, 3.0], abs=1e-14)


def test_a_pulse_train_shifted_by_a_known_amount_is_registered_to_a_thousandth_sample():
    # noise-free: the least squares refinement finds 0.137 s to 1e-3 sample (xatol)
    t = np.arange(0.0, 5.0, 1.0 / FS)

    def s(t):
        return np.exp(-(((t - 2.0) / 0.15) ** 2)) * np.sin(6 * np.pi * t) + np.exp(
            -(((t - 2.5) / 0.1) ** 2)
        )

    m = np.c_[s(t - 0.137), 3 * s(t - 0.137)]
    reg = register(t, m, t, np.c_[s(t), 3 * s(t)], max_shift_s=0.5)
    assert reg.lag_samples == 140 and not reg.at_bound
    assert reg.shift_s * FS == pytest.approx(0.137 * FS, abs=2e-3)  # measured 1e-5 sample
    bound = register(t, m, t, np.c_[s(t), 3 * s(t)], max_shift_s=0.1)
    assert bound.at_bound and bound.shift_s == pytest.approx(0.1, abs=1e-3 / FS)


def test_shifted_windows_of_a_moving_force_dataset_are_registered_within_one_sample(tmp_path):
    # the test: passages recorded with the train arriving 0.137 s later and 0.061 s
    # earlier than declared (noise 2e-5 m, 2 % of the 1 mm peaks, 30 Hz low-pass and a noise
    # record named in dataset.toml); the loop registers them first. Measured: errors
    # 0.001 and 0.04 samples at 1024 Hz; tolerance one sample (the issue's)
    shifts = (0.137, -0.061)
    root = shifted_dataset(tmp_path / "ds", shifts)
    text = (root / "dataset.toml").read_text()
    text = text.replace("noise_rms = 2e-05", "noise_rms = 2e-05\nlowpass_hz = 30.0")
    rng = np.random.default_rng(7)
    t = np.arange(0.0, 4.0, 1.0 / FS)
    quiet = pd.DataFrame({c: 2e-5 * rng.standard_normal(t.size) for c, _, _ in CHANNELS}, index=t)
    quiet.index.name = "time_s"
    quiet.to_csv(root / "quiet.csv")
    text = text.replace('scenario = "scenario.toml"', 'scenario = "scenario.toml"\n'
                        'noise_record = "quiet.csv"')  # fmt: skip
    (root / "dataset.toml").write_text(text)
    ds = load_dataset(root)
    # white noise of 2e-5 through 30 Hz of 512: std 2e-5 sqrt(B / 512), B the equivalent
    # noise bandwidth of |H|^4 (about 0.97 f_c for order 8), 4.77e-6: measured 4.69e-6 to
    # 4.89e-6 over the three channels (a 4 s record's scatter)
    assert ds.noise_rms["ua"] == pytest.approx(2e-5 * math.sqrt(0.97 * 30 / 512), rel=0.05)
    report = run_loop(ds, workers=1, max_effects=0, calibration_draws=20)
    got = [report.time_shift_s[p.name] for p in ds.passages]
    assert np.abs(np.subtract(got, shifts)) * FS == pytest.approx([0, 0], abs=1.0), got
    findings = json.loads(json.dumps(report.findings()))
    assert findings["time_shift_s"] == pytest.approx(
        dict(zip(["pass_1", "pass_2"], got, strict=True))
    )
    assert findings["time_shift_max_s"] == 0.5
    # leave-one-channel-out of the shift: each channel scored with the shift fitted on the
    # other two; every error near the noise floor
    held = findings["held_out"]["time_shift"]
    for p in ("pass_1", "pass_2"):
        for c in ("ua", "ub", "uc"):
            assert abs(held[p][c]["shift_s"] - report.time_shift_s[p]) * FS < 1.0
            assert held[p][c]["held_out"] < 0.05
    # registered, the declared model explains the records: before it, it does not
    assert report.error_before["all"] < 0.05


def test_time_stamps_printed_with_fewer_digits_than_the_step_are_uniform():
    # the Lerelva records: 1/1024 s printed to 1e-5 s, so the steps read 9.7e-4 to 9.8e-4 s
    # (1 % apart) while every stamp is within 5e-6 s (0.51 % of a step) of the uniform grid
    from vbi.loop.band import uniform_rate

    t = np.round(np.arange(24576) / 1024.0, 5)
    assert np.ptp(np.diff(t)) > 0.009 * np.median(np.diff(t))
    # (n - 1) / span: the last stamp rounded by up to 5e-6 s in 24 s; measured 1.43e-7
    assert uniform_rate(t) == pytest.approx(1024.0, rel=5e-7)
    dropped = np.delete(t, 5000)  # a dropped sample: a whole step off the grid
    assert uniform_rate(dropped) is None


def test_a_strain_gauge_gain_is_bounded_by_its_calibration(tmp_path):
    # a bonded foil gauge: gauge factor +-1 %, lead loss 1-3 %, misalignment: +-5 % by default
    # (vbi.loop.effects); a declared tolerance wins; other channels keep the wide range
    from vbi.loop.effects import WIDE_GAIN, gain_bounds

    assert gain_bounds(None, "bridge_s1_strain") == pytest.approx((0.95, 1.05))
    assert gain_bounds(None, "bridge_s1_moment_Nm") == pytest.approx((0.95, 1.05))
    assert gain_bounds(0.2, "bridge_s1_strain") == pytest.approx((0.8, 1.2))
    assert gain_bounds(None, "vehicle_body_z_acceleration_mps2") == WIDE_GAIN
    root = _tiny(tmp_path)
    text = (
        (root / "dataset.toml")
        .read_text()
        .replace('model = "mx"', 'model = "mx"\ngain_tolerance = 0.02')
    )
    (root / "dataset.toml").write_text(text)
    assert load_dataset(root).channel("x").gain_tolerance == 0.02


def test_worker_processes_are_replaced_and_results_kept(tmp_path, monkeypatch):
    # pydrake keeps Python LeafSystems alive (RobotLocomotion/drake#22515): the simulator
    # replaces its worker processes after RECYCLE_SIMULATIONS per worker; the results of the
    # fresh workers are those of the first (the same deterministic runs)
    import os

    import vbi.loop.passages as passages
    from vbi.scenario import load_scenario

    monkeypatch.setattr(passages, "RECYCLE_SIMULATIONS", 1)
    fast = moving_force_scenario()
    fast["simulation"]["integrator"] = "exponential_rk4"  # the exact route: sub-second runs
    root = shifted_dataset(tmp_path / "ds", (0.0, 0.0), speeds_kmh=(60.0, 72.0), scenario=fast)
    ds = load_dataset(root)
    sim = passages.PassageSimulator(load_scenario(ds.scenario), ds, workers=2)
    damped = (("bridge.damping_ratio", 0.03),)
    try:
        first = sim.run([passages.Job(0), passages.Job(1, damped)])
        pids = set(sim._pool.submit(os.getpid).result() for _ in range(4))
        again = sim.run([passages.Job(1), passages.Job(0, damped), passages.Job(1, damped)])
        new = set(sim._pool.submit(os.getpid).result() for _ in range(4))
    finally:
        sim.close()
    assert pids.isdisjoint(new)  # the pool was replaced before the second batch
    assert sim.simulations == 4  # passage 1 damped again from the cache
    pd.testing.assert_frame_equal(again[2], first[1])

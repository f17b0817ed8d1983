"""Effects for bridges measured in service and prediction on passages the fit did not see
(issue 20, items 8, 9 and 11): moving-force datasets with shifted windows (the package's own
model plus one effect plus noise, vbi.loop.synthetic), the loop given only the declared model.
"""

from __future__ import annotations

import json
import tomllib

import pytest

from vbi.cli import main
from vbi.loop.driver import run_loop
from vbi.loop.synthetic import STRAIN_CHANNELS, moving_force_scenario, strain_line_scenario
from vbi.loop.synthetic import shifted_moving_force_dataset as shifted_dataset

COL = "bridge_b_displacement_m"


@pytest.mark.slow
def test_a_sensor_gain_fitted_on_one_dataset_predicts_another(tmp_path, capsys):
    # the declared scenario has [sensors] gain 1.1 on channel ub; the records' sensor reads
    # 1.25 times more (1.375). Fitted on dataset A (72, 60 km/h, windows shifted +0.12 and
    # -0.05 s) the sensor effect is a factor on the declared gain; applied to dataset B (80, 66
    # km/h, shifted -0.08 and +0.09 s) with only the arrival times fitted there. Measured
    # (2026-12-23): gain 1.2502 (0.02 %); B's error declared 0.1154, updated 0.00168 (the
    # noise level: 2e-5 m on 1 mm peaks); A's registration +0.11994 / -0.05002 s
    sc = moving_force_scenario(sensors_gain={COL: 1.1})
    truth = {"sensors.gain": {COL: 1.1 * 1.25}}
    a = shifted_dataset(
        tmp_path / "A", (0.12, -0.05), speeds_kmh=(72.0, 60.0), seed=1, truth=truth, scenario=sc
    )
    b = shifted_dataset(
        tmp_path / "B", (-0.08, 0.09), speeds_kmh=(80.0, 66.0), seed=2, truth=truth, scenario=sc
    )
    out = tmp_path / "out"
    args = ["loop", str(a), "--out", str(out), "--workers", "2", "--quiet", "--predict", str(b)]
    assert main(args) == 0
    findings = json.loads((out / "findings.json").read_text())
    (effect,) = findings["effects"]
    assert (effect["effect"], effect["target"]) == ("sensor", "ub")
    assert effect["parameters"]["gain"] == pytest.approx(1.25, rel=0.01)  # measured 2e-4
    # leave one passage out: the gain fitted on the other passage alone is the same (it enters
    # linearly: the one-step leave-one-out is exact), and the passage it did not see falls from
    # the declared model's 0.2 to the noise
    loo = findings["held_out"]["effects"][0]["without_each_passage"]
    assert set(loo) == {"pass_1", "pass_2"}
    for row in loo.values():
        assert row["parameters"]["gain"] == pytest.approx(1.25, rel=0.01)
        assert row["error"]["ub"]["without"] == pytest.approx(0.2, abs=0.005)
        assert row["error"]["ub"]["with"] < 0.01
    assert "## Leave one passage out" in (out / "report.md").read_text()
    updated = tomllib.loads((out / "scenario_updated.toml").read_text())
    # the fitted factor multiplies the declared gain, never replaces it
    assert updated["sensors"]["gain"][COL] == pytest.approx(1.1 * 1.25, rel=0.01)
    pred = json.loads((out / "prediction.json").read_text())
    assert pred["time_shift_updated_s"]["pass_1"] == pytest.approx(-0.08, abs=1 / 1024)
    assert pred["time_shift_updated_s"]["pass_2"] == pytest.approx(0.09, abs=1 / 1024)
    declared, after = pred["error_declared"], pred["error_updated"]
    # ub is off by 1.25 / 1: its error |1 - 1/1.25| = 0.2 (residual module docstring)
    for p in ("pass_1", "pass_2"):
        assert declared[p]["ub"] == pytest.approx(0.2, abs=0.005)  # measured 0.1999
        assert after[p]["ub"] < 0.01  # measured 0.0024, 0.0
    assert after["all"]["all"] < 0.05 * declared["all"]["all"]  # measured 0.0146x
    assert "prediction on synthetic" in capsys.readouterr().out
    assert "| pass_1 | ub |" in (out / "prediction.md").read_text()


@pytest.mark.slow
def test_axle_loads_per_passage_are_found_and_held_out_by_channel(tmp_path):
    # the records' trains are 15 % heavier and 10 % lighter than declared (one factor per
    # passage, vehicle.loads_N), windows shifted +0.12 and -0.05 s. Measured (2026-12-23):
    # factors 1.14995 and 0.89998; e_all 0.1226 -> 0.0012; each channel scored with the
    # factor fitted on the other two: held-out errors within 4 % of the fitted-on-all ones
    # (0.0009 to 0.0022, the noise level), factors within 2e-4 of the joint fit
    loads = moving_force_scenario()["vehicle"]["loads_N"]
    per = [{"vehicle.loads_N": [f * x for x in loads]} for f in (1.15, 0.9)]
    root = shifted_dataset(
        tmp_path / "L", (0.12, -0.05), speeds_kmh=(72.0, 60.0), seed=3, per_passage=per
    )
    report = run_loop(root, workers=2)
    assert [e.candidate.label for e in report.effects] == ["axle_loads[passage]"]
    factors = report.effects[0].parameters["factor"]
    assert factors["pass_1"] == pytest.approx(1.15, rel=0.01)  # measured 4e-5
    assert factors["pass_2"] == pytest.approx(0.9, rel=0.01)  # measured 2e-5
    assert report.verdict == "explained"
    held = report.findings()["held_out"]["effects"][0]
    assert set(held["passages"]) == {"pass_1", "pass_2"}
    for p, row in held["channels"].items():
        for ch, v in row.items():
            assert v["parameters"]["factor"] == pytest.approx(factors[p], rel=1e-3), (p, ch)
            assert v["held_out"] < 0.01  # measured <= 0.0022; declared model: 0.1 to 0.15
    assert report.error_after["all"] < 0.05 * report.error_before["all"]  # measured 0.010x


@pytest.mark.slow
def test_continuity_over_the_supports_is_found_from_strain_gauges(tmp_path):
    # declared: three independent simply supported 6 m spans, gauges in the middle one; the
    # records' spans are joined across the supports (span_line, continuity fixity 0.5),
    # windows shifted +0.06 and -0.04 s. Measured (2026-12-23): e_all 0.984 before (the
    # hogging while axles are in the next spans); screening: continuity explains 1.000,
    # support fixity 0.573, per-passage axle loads 0.560, a gauge gain 0.27 at most; fitted
    # fixity 0.49967 (0.07 %), e_all 0.984 -> 0.0029, shifts +0.05999 / -0.03994 s; 34
    # simulations
    root = shifted_dataset(
        tmp_path / "C",
        (0.06, -0.04),
        speeds_kmh=(72.0, 60.0),
        seed=5,
        truth={"bridge.kind": "span_line", "bridge.continuity_fixity": [0.5]},
        scenario=strain_line_scenario(),
        channels=STRAIN_CHANNELS,
    )
    report = run_loop(root, workers=2, max_effects=1)
    first = report.effects[0]
    assert (first.candidate.effect, first.candidate.target) == ("supports", "continuity")
    assert first.parameters["fixity"] == pytest.approx(0.5, rel=0.10)  # the 10 %
    assert report.time_shift_s["pass_1"] == pytest.approx(0.06, abs=1 / 512)
    assert report.time_shift_s["pass_2"] == pytest.approx(-0.04, abs=1 / 512)
    assert report.error_after["all"] < 0.3 * report.error_before["all"]  # measured 0.003x

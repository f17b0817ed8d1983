"""Warnings of a finished run (issue 22 item 7, vbi.run_warnings): a contact lifted off for
more than LIFT_OFF_SHARE of the run, a bridge deflecting more than DEFLECTION_FRACTION of its
shortest span; and a 3D vehicle's [track] segments shorter than its run on the bridge, refused
before the run (vbi.validation)."""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from vbi.cli import main
from vbi.config import ScenarioError
from vbi.run_warnings import DEFLECTION_FRACTION, LIFT_OFF_SHARE, run_warnings
from vbi.scenario import load_scenario, scenario_from_dict
from vbi.simulate import simulate
from vbi.validation import check_runnable

EXAMPLES = Path(__file__).resolve().parents[2] / "vbi" / "examples"


def test_the_limits_lie_where_stated():
    # 200 samples: one contact off for 11 of them (5.5 %), the other for 10 (5 %: not more);
    # a sensor at 0.2 m on spans of 25 and 20 m (limit 0.01 x 20 m = 0.2 m: not more)
    n = 200
    a, b = np.ones(n), np.ones(n)
    a[:11], b[50:60] = 0.0, 0.0
    disp = np.linspace(0.0, -0.2, n)
    data = pd.DataFrame(
        {"contact_a_in_contact": a, "contact_b_in_contact": b, "bridge_s1_displacement_m": disp}
    )
    assert LIFT_OFF_SHARE == 0.05 and DEFLECTION_FRACTION == 0.01
    (lift,) = run_warnings(data, [25.0, 20.0])
    assert lift.startswith("contact_a_in_contact: the contact is lifted off for 5.5% of the run")
    assert "contacts beyond it: 1 of 2" in lift
    data["contact_a_in_contact"] = b
    data["bridge_s1_displacement_m"] = 1.01 * disp
    (bend,) = run_warnings(data, [25.0, 20.0])
    assert "bridge_s1_displacement_m: the bridge deflects by 0.202 m" in bend
    assert "shortest span (20 m: 0.2 m)" in bend
    assert run_warnings(data, [25.0, 21.0]) == []


def test_a_soft_bridge_finishes_with_a_deflection_warning():
    # The moving force of 56.4 kN over the 25 m beam with its stiffness divided by 1000
    # (EI = 4.87e7 N m^2): the static midspan deflection of 5 modes, sum over n = 1, 3, 5 of
    # 2 P L^3 / (EI pi^4 n^4) = 0.377 m (PL^3 / 48 EI = 0.3774 m: Fryba 1999 eq 1.13), is
    # 1.5 % of the span. At 1 m/s the speed parameter alpha = V / (2 f_1 L) = 0.155 (f_1 =
    # 0.129 Hz): the dynamic peak exceeds the static one by O(alpha) (Fryba 1999 ch. 1);
    # measured 17.2 % (3.7 % at alpha = 0.039).
    sc = load_scenario(EXAMPLES / "moving_force.toml").replace(
        **{
            "bridge.n_modes": 5,
            "bridge.stiffness_factor": 1e-3,
            "vehicle.speed_kmh": 3.6,
            "simulation.time_step_s": 5e-2,
            "simulation.output_rate_hz": 20.0,
        }
    )
    result = simulate(scenario=sc)
    col = "bridge_span1_midspan_displacement_m"
    peak = float(result.data[col].abs().max())
    p, span, ei = 56407.5, 25.0, 3.5e7 * 1.3901
    static = sum(2 * p * span**3 / (ei * np.pi**4 * k**4) for k in (1, 3, 5))
    assert static == pytest.approx(0.3771, rel=1e-4)
    assert 1.0 < peak / static < 1.0 + 3 * 0.172
    (warning,) = result.warnings
    assert warning.startswith(f"{col}: the bridge deflects by {peak:.4g} m, more than 0.01")


def test_vbi_run_prints_a_lift_off_warning_and_summary_json_records_it(tmp_path, capfd):
    # the sprung mass on 30 times the US level-5 profile: the wheel leaves the track for most
    # of the run; the share is that of the logged in-contact column
    out = tmp_path / "o"
    code = main(
        ["run", "sprung_mass", "--out", str(out), "--quiet"]
        + ["--set", "bridge.n_modes=10", "--set", "irregularity.kind=psd"]
        + ["--set", "irregularity.psd=us_level_5", "--set", "irregularity.scale=30"]
    )
    err = capfd.readouterr().err
    assert code == 0
    data = pd.read_csv(out / "timeseries.csv")
    share = 1.0 - data["contact_wheel_in_contact"].mean()
    assert share > LIFT_OFF_SHARE
    lines = [ln for ln in err.splitlines() if ln.startswith("vbi: warning: ")]
    assert len(lines) == 1
    assert f"contact_wheel_in_contact: the contact is lifted off for {share:.1%}" in lines[0]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["warnings"] == [lines[0].removeprefix("vbi: warning: ")]
    assert summary["summary"]["contact_lift_off_fraction"] == pytest.approx(share, rel=1e-12)


def _bogie_3d(track_m: float, **extra):
    return scenario_from_dict(
        {
            "bridge": {"spans_m": [25.0], "n_modes": 4},
            "vehicle": {"kind": "bogie_3d", "speed_kmh": 30.0, "start_m": 5.0},
            "track": {"segments": [{"type": "straight", "length_m": track_m}]},
            **extra,
        }
    )


def test_a_3d_vehicle_needs_segments_over_its_run_on_the_bridge():
    with pytest.raises(ScenarioError, match=r"track.segments: the alignment is 1 m long .* to "
                       r"s = 25 m \(the bridge ends at 25 m\)"):  # fmt: skip
        check_runnable(_bogie_3d(1.0))
    check_runnable(_bogie_3d(25.0))
    # a run that ends before the bridge end needs the track as far as the vehicle's front
    short = _bogie_3d(10.0, simulation={"duration_s": 0.3})
    plan = check_runnable(_bogie_3d(30.0, simulation={"duration_s": 0.3}))
    assert plan.duration_s == 0.3
    with pytest.raises(ScenarioError, match=r"the vehicle's front reaches s = "):
        check_runnable(short)

"""Whole runs: lift-off (no tension), divergence errors, saved results."""

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from vbi.config import ScenarioError
from vbi.diagram import build_coupled_model
from vbi.scenario import load_scenario, scenario_from_dict
from vbi.simulate import SimulationDiverged, _integrate, simulate
from vbi.validation import check_runnable

EXAMPLES = Path(__file__).resolve().parents[2] / "vbi" / "examples"


def _bump_scenario(tmp_path: Path, no_tension: bool):
    # a 30 mm, 1 m long raised-cosine bump on the approach: a stiff quarter car at 100 km/h
    # leaves the surface behind it
    s = np.arange(-10.0, 40.0, 0.01)
    z = np.where((s > -5.0) & (s < -4.0), 0.015 * (1 - np.cos(2 * np.pi * (s + 5.0))), 0.0)
    pd.DataFrame({"distance_m": s, "elevation_m": z}).to_csv(tmp_path / "bump.csv", index=False)
    return scenario_from_dict(
        {
            "simulation": {
                "integrator": "runge_kutta3",
                "time_step_s": 1e-4,
                "output_rate_hz": 2000,
                "duration_s": 0.5,
            },
            "bridge": {"spans_m": [25.0], "n_modes": 5},
            "vehicle": {"kind": "quarter_car", "speed_kmh": 100.0, "start_m": -6.0},
            "contact": {"no_tension": no_tension},
            "irregularity": {"kind": "measured", "file": "bump.csv"},
        },
        base_dir=tmp_path,
    )


def test_lift_off_gives_zero_force_and_no_tension(tmp_path):
    result = simulate(scenario=_bump_scenario(tmp_path, no_tension=True))
    force = result.data["contact_wheel_force_N"].to_numpy()
    status = result.data["contact_wheel_in_contact"].to_numpy()
    assert (status == 0).sum() > 5  # the wheel does leave the surface
    assert np.all(force[status == 0] == 0.0)  # no force while airborne
    assert force.min() >= 0.0  # never pulls
    assert result.summary["contact_lift_off_fraction"] > 0
    # during free flight the wheel's only vertical loads are gravity and the suspension:
    # m_w a_w = -m_w g + k_s (z_b - z_w) + c_s (z_b' - z_w')   (quarter-car equations)
    air = np.flatnonzero(status == 0)[2:-2]
    d = result.data
    ks, cs, mw = 4.0e5, 1.0e4, 500.0
    dz = d["vehicle_body_z_m"] - d["vehicle_wheel_z_m"]
    dzd = np.gradient(dz.to_numpy(), d.index.to_numpy())
    a_expected = -9.81 + (ks * dz.to_numpy() + cs * dzd) / mw
    a = d["vehicle_wheel_z_acceleration_mps2"].to_numpy()
    # (dz' by central differences of the logged samples: measured 1.9e-5 of the peak,
    # 2026-12-16; 3x)
    np.testing.assert_allclose(a[air], a_expected[air], rtol=0, atol=6e-5 * np.abs(a[air]).max())
    # the same run with a bilateral law pulls the wheel down instead
    tension = simulate(scenario=_bump_scenario(tmp_path, no_tension=False))
    assert tension.data["contact_wheel_force_N"].min() < 0.0


def test_divergence_names_time_and_quantity():
    sc = load_scenario(EXAMPLES / "sprung_mass.toml").replace(
        **{"simulation.integrator": "explicit_euler", "simulation.time_step_s": 1e-3}
    )
    # refused by the validation pass (explicit Euler grows every undamped mode; the 100-mode
    # beam's highest at 1 ms by far more than tenfold); the monitor is run on the built model
    with pytest.raises(ScenarioError, match="explicit_euler"):
        check_runnable(sc)
    with pytest.raises(SimulationDiverged) as info:
        _integrate(build_coupled_model(sc), None)
    err = info.value
    assert 0.0 < err.time_s < 1.0
    assert err.quantity.startswith("bridge_q")
    assert "diverged at t =" in str(err) and err.quantity in str(err)


@pytest.mark.parametrize("fmt", ["csv", "parquet"])
def test_results_save_and_reload(tmp_path, fmt):
    sc = load_scenario(EXAMPLES / "moving_force.toml").replace(**{"bridge.n_modes": 5})
    result = simulate(scenario=sc)
    files = result.save(tmp_path, fmt=fmt)
    back = (
        pd.read_csv(files["timeseries"], index_col="time_s")
        if fmt == "csv"
        else (pd.read_parquet(files["timeseries"]))
    )
    np.testing.assert_allclose(back.to_numpy(), result.data.to_numpy(), rtol=1e-8)
    summary = json.loads(files["summary"].read_text())
    assert summary["summary"]["bridge_midspan_min_displacement_m"] == pytest.approx(
        result.data["bridge_span1_midspan_displacement_m"].min()
    )
    assert summary["run"]["integrator"] == "radau3"

"""Seed 001's trends on the rigid rubber-tyred bogie, from the rigid-bogie study files under
studies/ (issue 12 part 4; the straddle car's runs of studies/seed001_*.toml are in
tests/vehicles/test_straddle_seed001_trends.py).

- Curve radius (studies/seed001_radius_bogie.toml, shortened to 50, 100, 170 m and 3.5 s): the
  lateral acceleration grows as the radius falls, at the centripetal acceleration of steady
  curving v^2 / R on the arc (the bogie follows the track: its world-frame lateral
  acceleration is v^2 / R times the cosine of the heading turned since the arc began), while
  the vertical barely changes (seed 001 sec. 5: "the lateral acceleration increases as the
  radius decreases, the vertical acceleration is hardly affected").
- Driving-tyre stiffness (studies/seed001_tyre_stiffness_bogie.toml, 1.2, 2.4, 3.6 MN/m): the
  accelerations grow with the stiffness (seed 001 sec. 5).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from studies.sweep_run import run_study
from studies.sweep_spec import Parameter, load_study

STUDIES = Path(__file__).resolve().parents[2] / "studies"
V_MPS = 30.0 / 3.6
Y = "vehicle_bogie_y_acceleration_mps2:peak"
Z = "vehicle_bogie_z_acceleration_mps2:peak"
ZRMS = "vehicle_bogie_z_acceleration_mps2:rms"


def test_lateral_acceleration_is_v2_over_r_and_the_vertical_unchanged(tmp_path):
    study = load_study(STUDIES / "seed001_radius_bogie.toml")
    radii = (50.0, 100.0, 170.0)
    short = dataclasses.replace(
        study,
        parameters=(Parameter("radius_m", values=radii),),
        scenario=study.scenario.replace(**{"simulation.duration_s": 3.5}),
    )
    table = run_study(short, tmp_path / "out", quiet=True)
    assert (table.status == "done").all()
    ratio = table[Y].to_numpy() / (V_MPS**2 / np.array(radii))
    print(f"peak lateral acceleration / (v^2 / R): {ratio}")
    # measured (2026-12-16) 1.009, 1.016, 1.017 (the 6 s study: 1.017 at 300 and 600 m too);
    # 3x the largest deviation
    np.testing.assert_allclose(ratio, 1.0, atol=0.05)
    assert np.all(np.diff(table[Y].to_numpy()) < 0)  # falls as the radius grows
    for q in (Z, ZRMS):  # measured spread 0 (peak) and 7e-5 (rms): no irregularity
        spread = np.ptp(table[q].to_numpy()) / table[q].mean()
        assert spread < 1e-3, f"{q} varies by {spread:.2%} over the radii"


@pytest.mark.slow  # three bogie runs of 3 s with irregularity (about 20 s)
def test_accelerations_grow_with_the_driving_tyre_stiffness(tmp_path):
    study = load_study(STUDIES / "seed001_tyre_stiffness_bogie.toml")
    table = run_study(study, tmp_path / "out", quiet=True)
    assert (table.status == "done").all()
    assert list(table["contact.tyre_radial_stiffness_N_per_m"]) == [1.2e6, 2.4e6, 3.6e6]
    # measured (2026-12-16): vertical rms 0.238, 0.486, 0.553; lateral rms 0.178, 0.271, 0.508
    # m/s^2; roll rms 0.41, 0.94, 2.13 rad/s^2
    for q in (ZRMS, "vehicle_bogie_y_acceleration_mps2:rms",
              "vehicle_bogie_roll_acceleration_rad_per_s2:rms"):  # fmt: skip
        x = table[q].to_numpy()
        assert np.all(np.diff(x) > 0.1 * x[:-1]), f"{q}: {x}"

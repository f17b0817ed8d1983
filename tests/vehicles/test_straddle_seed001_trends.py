"""Seed 001 sec. 5's trends of the car-body floor accelerations, run through the sweep engine
from the study files studies/seed001_{radius,cant,load,tyre_stiffness}.toml (slow: nine 12 s
runs of the straddle car).

Each study is the bundled example ``straddle_seed001_a2`` (AW2, C2, R = 100 m, 9 %, 30 km/h,
ISO 8608 grade A) with one parameter swept; here each run is shortened from 16 s to 12 s (the
straight, the 25 m transition and 58 m of the arc). The four studies share one output folder:
the case A2 = B3 = AW2 = C2 resolves to one scenario, so the engine computes it once (nine
simulations for the twelve cases). The measure is the RMS (mean removed, after the first
second) of the lateral and vertical accelerations of the floor at the car's centre, in the
car-body frame (the kinematic acceleration: on the arc its lateral part holds the centripetal
V^2 / R), from the time series the study files keep. Each assertion is one of the paper's
stated directions (secs. 5.1-5.4, conclusions 1-4), with the measured values in the comments;
the bounds of "changes little" are 3x the measured change. Measured through the engine
(2026-12-16): the same nine values to every printed digit as the former hand-run test (the
same scenarios), 97 s on 2 workers.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from studies.sweep_run import run_study
from studies.sweep_spec import load_study
from studies.sweep_store import read_series

STUDIES = Path(__file__).resolve().parents[2] / "studies"
#: the case names of seed 001, per study file, in the order of its swept values
NAMES = {
    "radius": ("A1", "A2", "A3"),
    "cant": ("B1", "B2", "A2"),
    "load": ("AW0", "A2", "AW3"),
    "tyre_stiffness": ("C1", "A2", "C3"),
}

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def rms(tmp_path_factory) -> dict[str, dict[str, float]]:
    """Floor-centre lateral and vertical acceleration RMS of every case [m/s^2]."""
    out = tmp_path_factory.mktemp("seed001")
    found: dict[str, dict[str, float]] = {}
    for study_name, names in NAMES.items():
        study = load_study(STUDIES / f"seed001_{study_name}.toml")
        short = dataclasses.replace(
            study, scenario=study.scenario.replace(**{"simulation.duration_s": 12.0})
        )
        table = run_study(short, out, backend="processes", workers=2, quiet=True)
        assert (table.status == "done").all()
        for name, key in zip(names, table.key, strict=True):
            d = read_series(out, key)
            keep = d.index.to_numpy() > 1.0
            found[name] = {}
            for comp in ("lateral", "vertical"):
                a = d[f"vehicle_floor_centre_{comp}_acceleration_mps2"].to_numpy()[keep]
                found[name][comp] = float(np.sqrt(np.mean((a - a.mean()) ** 2)))
    print(found)
    return found


def test_curve_radius_lateral_grows_as_r_falls_vertical_changes_little(rms):
    r = rms
    # sec. 5.1: lateral 0.498, 0.252, 0.136 m/s^2 for R = 50, 100, 200 m (ratios 1.98, 1.85)
    assert r["A1"]["lateral"] > 1.5 * r["A2"]["lateral"] > 1.5 * 1.5 * r["A3"]["lateral"]
    # vertical 0.0957, 0.0926, 0.0886: within 4.3 % of A2
    for c in ("A1", "A3"):
        assert r[c]["vertical"] == pytest.approx(r["A2"]["vertical"], rel=0.13)


def test_superelevation_3_to_9_percent_changes_both_little(rms):
    r = rms
    # sec. 5.2: lateral 0.2579, 0.2551, 0.2518 (2.4 %), vertical 0.0884, 0.0892, 0.0926 (4.6 %)
    for c in ("B1", "B2"):
        assert r[c]["lateral"] == pytest.approx(r["A2"]["lateral"], rel=0.07)
        assert r[c]["vertical"] == pytest.approx(r["A2"]["vertical"], rel=0.14)


def test_both_fall_as_the_load_grows_vertical_more(rms):
    r = rms
    # sec. 5.3: vertical 0.1348, 0.0926, 0.0899; lateral 0.25764, 0.25183, 0.25181 (the curve's
    # kinematic part, the same for every load, dominates the lateral RMS)
    for comp in ("lateral", "vertical"):
        assert r["AW0"][comp] > r["A2"][comp] > r["AW3"][comp]
    drop = {comp: 1.0 - r["AW3"][comp] / r["AW0"][comp] for comp in ("lateral", "vertical")}
    assert drop["vertical"] > 5.0 * drop["lateral"]  # measured 33 % against 2.3 %


def test_vertical_grows_with_the_driving_tyre_stiffness(rms):
    r = rms
    # sec. 5.4: vertical 0.0893, 0.0926, 0.0970 for 1.2, 2.4, 3.6 MN/m
    assert r["C1"]["vertical"] < r["A2"]["vertical"] < r["C3"]["vertical"]


@pytest.mark.xfail(
    strict=True,
    reason="not reproduced: lateral 0.25190, 0.25183, 0.25237 m/s^2 for C1, C2, C3 (no "
    "monotone growth): the lateral motion is driven by the side-face profiles through the "
    "steering tyres, and the driving tyres' radial stiffness only changes the bogie roll",
)
def test_lateral_grows_with_the_driving_tyre_stiffness(rms):
    r = rms
    assert r["C1"]["lateral"] < r["A2"]["lateral"] < r["C3"]["lateral"]

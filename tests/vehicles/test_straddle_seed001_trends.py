"""Seed 001 sec. 5's trends of the car-body floor accelerations (slow: nine 12 s runs).

Each case is the bundled example ``straddle_seed001_a2`` (AW2, C2, R = 100 m, 9 %, 30 km/h,
ISO 8608 grade A) with one change, run for 12 s: the straight, the 25 m transition and 58 m
of the arc. The measure is the RMS (mean removed, after the first second) of the lateral and
vertical accelerations of the floor at the car's centre, in the car-body frame (the
kinematic acceleration: on the arc its lateral part holds the centripetal V^2 / R). Each
assertion is one of the paper's stated directions (secs. 5.1-5.4, conclusions 1-4), with the
measured values in the comments; the bounds of "changes little" are 3x the measured change.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vbi.scenario import load_scenario
from vbi.simulate import simulate

EXAMPLES = Path(__file__).resolve().parents[2] / "vbi" / "examples"

pytestmark = pytest.mark.slow

CASES = {
    "A1": {"bridge.name": "seed001_a1_r50"},
    "A2": {},  # = B3, AW2, C2
    "A3": {"bridge.name": "seed001_a3_r200"},
    "B1": {"bridge.name": "seed001_b1_r100_3pct"},
    "B2": {"bridge.name": "seed001_b2_r100_6pct"},
    "AW0": {"vehicle.parameters": {"load": "AW0"}},
    "AW3": {"vehicle.parameters": {"load": "AW3"}},
    "C1": {"contact.tyre_radial_stiffness_N_per_m": 1.2e6},
    "C3": {"contact.tyre_radial_stiffness_N_per_m": 3.6e6},
}
_DONE: dict[str, dict[str, float]] = {}


def rms(case: str) -> dict[str, float]:
    """Floor-centre lateral and vertical acceleration RMS of one case [m/s^2] (cached)."""
    if case not in _DONE:
        base = load_scenario(EXAMPLES / "straddle_seed001_a2.toml")
        sc = base.replace(**{"simulation.duration_s": 12.0, **CASES[case]})
        d = simulate(scenario=sc).data
        keep = d.index.to_numpy() > 1.0
        out = {}
        for comp in ("lateral", "vertical"):
            a = d[f"vehicle_floor_centre_{comp}_acceleration_mps2"].to_numpy()[keep]
            out[comp] = float(np.sqrt(np.mean((a - a.mean()) ** 2)))
        _DONE[case] = out
    return _DONE[case]


def test_curve_radius_lateral_grows_as_r_falls_vertical_changes_little():
    r = {c: rms(c) for c in ("A1", "A2", "A3")}
    # sec. 5.1: lateral 0.498, 0.252, 0.136 m/s^2 for R = 50, 100, 200 m (ratios 1.98, 1.85)
    assert r["A1"]["lateral"] > 1.5 * r["A2"]["lateral"] > 1.5 * 1.5 * r["A3"]["lateral"]
    # vertical 0.0957, 0.0926, 0.0886: within 4.3 % of A2
    for c in ("A1", "A3"):
        assert r[c]["vertical"] == pytest.approx(r["A2"]["vertical"], rel=0.13)


def test_superelevation_3_to_9_percent_changes_both_little():
    r = {c: rms(c) for c in ("B1", "B2", "A2")}
    # sec. 5.2: lateral 0.2579, 0.2551, 0.2518 (2.4 %), vertical 0.0884, 0.0892, 0.0926 (4.6 %)
    for c in ("B1", "B2"):
        assert r[c]["lateral"] == pytest.approx(r["A2"]["lateral"], rel=0.07)
        assert r[c]["vertical"] == pytest.approx(r["A2"]["vertical"], rel=0.14)


def test_both_fall_as_the_load_grows_vertical_more():
    r = {c: rms(c) for c in ("AW0", "A2", "AW3")}
    # sec. 5.3: vertical 0.1348, 0.0926, 0.0899; lateral 0.25764, 0.25183, 0.25181 (the curve's
    # kinematic part, the same for every load, dominates the lateral RMS)
    for comp in ("lateral", "vertical"):
        assert r["AW0"][comp] > r["A2"][comp] > r["AW3"][comp]
    drop = {comp: 1.0 - r["AW3"][comp] / r["AW0"][comp] for comp in ("lateral", "vertical")}
    assert drop["vertical"] > 5.0 * drop["lateral"]  # measured 33 % against 2.3 %


def test_vertical_grows_with_the_driving_tyre_stiffness():
    r = {c: rms(c) for c in ("C1", "A2", "C3")}
    # sec. 5.4: vertical 0.0893, 0.0926, 0.0970 for 1.2, 2.4, 3.6 MN/m
    assert r["C1"]["vertical"] < r["A2"]["vertical"] < r["C3"]["vertical"]


@pytest.mark.xfail(
    strict=True,
    reason="not reproduced: lateral 0.25190, 0.25183, 0.25237 m/s^2 for C1, C2, C3 (no "
    "monotone growth): the lateral motion is driven by the side-face profiles through the "
    "steering tyres, and the driving tyres' radial stiffness only changes the bogie roll",
)
def test_lateral_grows_with_the_driving_tyre_stiffness():
    r = {c: rms(c) for c in ("C1", "A2", "C3")}
    assert r["C1"]["lateral"] < r["A2"]["lateral"] < r["C3"]["lateral"]

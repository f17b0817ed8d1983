"""The measured-data loop on the suspended monorail train (issue 15): for the tyre law, the
secondary suspension's vertical damping and an out-of-round driving tyre, the right effect is
named first, integer parameters exactly, continuous ones within 10 %, and the noise-weighted
residual over all channels falls by at least 70 %; a clean dataset gets nothing added.

Each dataset (:func:`vbi.loop.synthetic.sms_dataset`): the two normally loaded cars of seed
003 (massless hangers, RK3 at 4 ms) over a simply supported 30 m girder, two passages at 36
and 50 km/h on measured left and right profiles, seven channels (car-body floor vertical and
lateral, bogie vertical and roll, bridge mid-span displacement and acceleration) with noise of
about 5 % of their RMS. One loop costs 40 to 80 simulations of about 4 s each (1 worker).
"""

from __future__ import annotations

import pytest

from vbi.contact.radial import IWTCM_K2_N_PER_M2
from vbi.loop.driver import run_loop
from vbi.loop.synthetic import sms_dataset
from vehicles.suspended_monorail_params import SMSParameters

P = SMSParameters()


def _loop(root):
    return run_loop(root, workers=1)  # the cores are shared: the counts do not depend on it


def _assert_found(report, effect, target, expected, *, rel, after, fall=0.70):
    """The issue's bounds (continuous parameters within 10 %, ``e_all`` down by 70 %) and,
    inside them, ``rel`` and ``after`` near 3x what the loop achieves on these fixed-seed
    datasets (so that a regression of the loop shows)."""
    assert report.effects, f"nothing added; rejected: {[r.reason for r in report.rejected]}"
    first = report.effects[0]
    assert (first.candidate.effect, first.candidate.target) == (effect, target)
    for name, value in expected.items():
        got = first.parameters[name]
        if isinstance(value, int):
            assert got == value, name
        else:
            assert got == pytest.approx(value, rel=min(rel, 0.10)), name
    e0, e1 = report.error_before["all"], report.error_after["all"]
    assert e1 <= (1.0 - fall) * e0, (e0, e1)
    assert e1 <= after, e1
    assert report.verdict == "explained"


@pytest.mark.slow
def test_sms_secondary_vertical_damping_is_found_with_its_factor(tmp_path):
    # the air springs' vertical damping 1.6 times the declared value. Measured (2026-12-16):
    # factor 1.60033 (2e-4), e_all 0.201 -> 0.000 (the noise level), 48 simulations, 131 s
    # with one worker
    name = "air_spring_vertical_damping_Ns_per_m"
    truth = {f"vehicle.parameters.{name}": 1.6 * P.air_spring_vertical_damping_Ns_per_m}
    report = _loop(sms_dataset(tmp_path / "damping", truth=truth, seed=1))
    _assert_found(report, "suspension_change", name, {"factor": 1.6}, rel=1e-3, after=0.01)


@pytest.mark.slow
def test_sms_out_of_round_driving_tyre_is_found_with_its_tyre_order_and_amplitude(tmp_path):
    # order 3, 0.5 mm on the rear-right driving tyre of the lead bogie. The order line picks
    # the lead bogie; its vertical, roll and pitch channels tell the four tyres apart (the
    # Gauss-Newton step of the screening: 0.008, 0.409, 0.131 and 1.000 of the residual).
    # Measured (2026-12-16): amplitude 4.9997e-4 m, phases 0.699 and 0.700 rad (truth 0.7:
    # the phase of a cos(n x / R + phi) at t = 0), e_all 0.839 -> 0.0024, 64 simulations, 171 s
    # with one worker
    tyre = "car1_front_drive_rear_right"
    truth = {
        "contact.wheel_out_of_round": [
            {"wheel": tyre, "order": 3, "amplitude_m": 5e-4, "phase_rad": 0.7}
        ]
    }
    report = _loop(sms_dataset(tmp_path / "oor", truth=truth, seed=1))
    _assert_found(
        report,
        "wheel_out_of_roundness",
        tyre,
        {"order": 3, "amplitude_m": 5e-4},
        rel=2e-4,  # measured 5e-5
        after=0.01,
    )
    phases = report.effects[0].parameters["phase_rad"]
    assert list(phases.values()) == pytest.approx([0.7, 0.7], abs=2e-3)  # measured 6e-4


@pytest.mark.slow
def test_sms_tyre_law_is_found_with_its_quadratic_coefficient(tmp_path):
    # the records made with seed 003's IWTCM tyres (F = 2.80e6 d + 2.91e8 d^2), the declared
    # model with FIALA tyres of the IWTCM's linear stiffness 2.80e6 N/m: the stiffening law's
    # k2 (contact.tyre_quadratic_stiffness_N_per_m2) is found. Measured (2026-12-16): the
    # screening step explains 0.338 (k2) against 0.086 (k1 alone); k2 = 2.9114e8 N/m^2
    # (5e-4), e_all 0.502 -> 0.000 (the noise level), 62 simulations, 180 s with one worker
    truth = {"contact.tyre_model": "iwtcm", "contact.tyre_radial_stiffness_N_per_m": None}
    root = sms_dataset(
        tmp_path / "tyre", truth=truth, seed=1, tyre_model="fiala", tyre_stiffness_N_per_m=2.8e6
    )
    report = _loop(root)
    _assert_found(
        report,
        "nonlinear_contact",
        "driving tyres",
        {"k2_N_per_m2": IWTCM_K2_N_PER_M2},
        rel=1.5e-3,  # measured 5e-4
        after=0.01,
    )


@pytest.mark.slow
def test_sms_clean_records_get_nothing_added(tmp_path):
    # the declared model is the truth: the baseline error is at the noise level (measured
    # 0.000 after the noise is subtracted, 2026-12-16) and the loop stops there: 2 simulations
    # (the baseline), 14 s
    report = _loop(sms_dataset(tmp_path / "clean", seed=2))
    assert report.verdict == "clean"
    assert report.effects == []
    assert report.error_before["all"] < 0.01
    assert report.simulations == 2

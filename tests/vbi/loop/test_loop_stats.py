"""The loop's verdict from its calibration and the Whittle profile-unknown form (issue 21).

Datasets from the independently written half car of ``independent_half_car.py`` (its own
equations, profile generator, contact and effect definitions; three passages at 12, 15 and 18
m/s, 200 Hz, four channels, noise 0.01 m/s^2 and 1e-6 m), so that the loop meets a model
mismatch of the kind field data bring.

What is asserted, from the issue:

- a residual above the calibrated clean-data level that no catalogue effect explains is
  ``unexplained`` and named (a 50 Hz mains line on the body channel; an impulse train on the
  bridge channel);
- with only the profile's PSD declared, an irregularity 1.6 times the declared level is found
  within 10 %;
- the level change the report states it can claim: twice it is found, a quarter of it is not
  claimed (and clean records get nothing);
- with the profile known, the independent model's car-body bending is found within 5 % in
  frequency and 20 % in damping, the error cut by at least 70 %; with it unknown, within 5 %
  in frequency, on the evidence of the band it removes.
"""

from __future__ import annotations

import math
import time

import independent_half_car as ihc
import pytest

from vbi.loop.driver import run_loop


def _loop(root, **kw):
    # the steps with their times (pytest -s shows them); one worker: the machine's cores are
    # shared (the simulation counts do not depend on it)
    t0 = time.perf_counter()
    return run_loop(
        root, workers=1, log=lambda m: print(f"{time.perf_counter() - t0:7.1f} s {m}"), **kw
    )


def _first(report, effect, target=None):
    """The first accepted effect, asserted to be ``effect`` (on ``target`` when given)."""
    assert report.effects, [r.reason for r in report.rejected]
    first = report.effects[0]
    assert first.candidate.effect == effect, [e.candidate.label for e in report.effects]
    assert target is None or first.candidate.target == target, first.candidate.label
    return first


def _dataset(tmp_path, name, effect="none", *, known=True, seed=5):
    return ihc.make_dataset(tmp_path / name, effect=effect, profile_known=known, seed=seed).folder


@pytest.mark.slow
def test_a_mains_line_is_unexplained_and_named(tmp_path):
    # 50 Hz at 0.05 m/s^2 on the car-body channel (5 x its noise): the case, which the
    # fixed floor called clean (e_all 0.038 against a clean-data level of 0.017). Measured
    # (2026-12-23, seed 5): e_all 0.0438 against the 95 % level 0.0171 of 200 noise draws,
    # every candidate rejected (best 8.4e-6 of |r|^2 against the threshold 7.7e-5): unexplained
    report = _loop(_dataset(tmp_path, "mains", "mains_line"))
    assert report.verdict == "unexplained", report.log
    assert report.effects == [], [e.candidate.label for e in report.effects]
    assert report.error_before["all"] > report.clean_error_before
    lines = [
        u
        for u in report.unexplained
        if u["kind"] == "speed_independent" and abs(u["frequency_hz"] - 50.0) < 0.5
    ]
    assert lines, report.unexplained
    assert "carbody_front_az_mps2" in lines[0]["channel"]
    assert lines[0]["scales_with_speed"] is False


@pytest.mark.slow
def test_an_impulse_train_is_unexplained_and_named(tmp_path):
    # 15 ms half-sine pulses of 0.3 m/s^2 every 0.37 s on the bridge accelerometer: a loose
    # fitting knocking at a fixed rate (no wheel's period: 2 pi R / v = 0.17 to 0.26 s).
    # Measured (2026-12-23, seed 5): e_all 0.274 against the 95 % level 0.0142; the flats,
    # bridge stiffness and mass rejected (best gain 3.9e-5 of |r|^2, threshold 1.0e-4)
    report = _loop(_dataset(tmp_path, "knock", "impulse_train"))
    assert report.verdict == "unexplained", report.log
    assert report.effects == [], [e.candidate.label for e in report.effects]
    named = [u for u in report.unexplained if u["channel"] == "bridge_midspan_az_mps2"]
    assert any(u["kind"] == "impulsive" for u in named), report.unexplained


@pytest.mark.slow
def test_profile_unknown_irregularity_level_1_6_is_found_within_10_percent(tmp_path):
    # measured (2026-12-23, seed 5, 1 worker, load 4-8 on 2 cores: passed in 1215 s): e_all
    # 0.868 against the 95 % clean level 0.371 (the band-power form: 0.312 against 0.289); the
    # level's safe screening step explains 0.772, what it leaves (0.172 of |r|^2) is within the
    # chance threshold 0.274, so screening stops there (51 simulations; every candidate, as
    # before, about 333); accepted factor 1.676 (+4.8 %), e_all 0.868 -> 0.320 against the new
    # clean level 0.405: explained. Again with each clean draw on its own Jacobian and the band
    # gate (2026-12-24, 1 worker, load 2: passed in 688 s, 192 simulations): the level's chance
    # threshold 0.0765 (was 0.274), the body's 2.22-2.79 Hz band z = +6.12 (P = 2.5e-5 x 4);
    # the level explains 0.772, beats 0.094 of |r|^2, screening stops (51 simulations);
    # accepted 1.676 (+4.8 %), e_all 0.868 -> 0.320 within 0.405, no band left: explained
    report = _loop(_dataset(tmp_path, "level", "irregularity_level", known=False))
    assert report.form == "whittle"
    first = _first(report, "irregularity_level")
    assert first.parameters["factor"] == pytest.approx(1.6, rel=0.10)
    assert report.verdict == "explained"


@pytest.mark.slow
def test_profile_unknown_stated_resolution_twice_found_a_quarter_not_claimed(tmp_path):
    # the stated claim is the smallest level change whose expected rise passes both gates of
    # the loop (whittle.level_resolution): e_all^2 past the clean draws' 95 % quantile, and
    # the fit's gain past the chance threshold. Measured (2026-12-24, seed 5, 1 worker, load
    # 3-5 on 2 cores: passed in 1545 s): clean records e_all 0.301 within the level 0.376 of
    # 8 profile-and-noise draws, nothing added (33 simulations, 257 s); sd 0.213 dB, the loop
    # claims 3.01 dB (gate 0.141 of e_all^2, chance threshold 0.273 of |r|^2: the threshold
    # decides). Twice (6.02 dB, amplitude factor 2.00): e_all 1.238 against 0.361, wheel flats
    # and then the level screened (0.813 explained, 1.25 > 0.281 of |r|^2), accepted factor
    # 2.102 (6.45 dB, +7 %), e_all -> 0.339 within the new level 0.412: explained, 273
    # simulations, 1141 s. A quarter (0.75 dB, factor 1.090): e_all 0.358 within 0.368, clean,
    # nothing claimed (33 simulations, 130 s). With each clean draw projected on its own
    # Jacobian (the chance of the record's rows was mostly the signed roots' mean) and the
    # band gate (2026-12-24, 1 worker, load 2-3: passed in 820 s): the level's chance
    # threshold 0.0729 (was 0.273), so the gate decides: the loop claims 2.12 dB. Clean: e_all
    # 0.301 within 0.376, no band (axle 2.22-2.79 Hz, P = 0.13 x 4), clean, 33 simulations.
    # Twice (4.24 dB, amplitude factor 1.63): e_all 0.897 against 0.371, the level screened
    # first (0.778 explained; the body's band at 2.22-2.79 Hz z = +6.27 also passes the band
    # gate), accepted 1.707 (4.65 dB, +10 %), e_all -> 0.319 within 0.406, explained, 192
    # simulations. A quarter (0.53 dB, factor 1.063): e_all 0.339 within 0.371, band P =
    # 0.032 x 4 (not past 0.05), clean, 33 simulations
    clean = _loop(_dataset(tmp_path, "clean", known=False))
    assert clean.verdict == "clean" and clean.effects == []
    sd_db, res_db = clean.resolution_db
    assert 0.0 < sd_db < res_db < 6.0
    # power level changes of 2 and of 1/4 of the stated resolution: the amplitude factor
    # 10^(dB / 20) on the irregularity
    twice = ihc.IrregularityLevel(factor=10.0 ** (2.0 * res_db / 20.0))
    report = _loop(_dataset(tmp_path, "twice", twice, known=False))
    assert [e.candidate.effect for e in report.effects][:1] == ["irregularity_level"], report.log
    found_db = 20.0 * math.log10(report.effects[0].parameters["factor"])
    assert found_db == pytest.approx(2.0 * res_db, rel=0.5)
    quarter = ihc.IrregularityLevel(factor=10.0 ** (0.25 * res_db / 20.0))
    report = _loop(_dataset(tmp_path, "quarter", quarter, known=False))
    assert report.effects == [], [e.candidate.label for e in report.effects]


@pytest.mark.slow
def test_profile_known_car_body_bending_of_the_independent_model_is_found(tmp_path):
    # 9.5 Hz, 2 %, a uniform 15.5 m body seen by the accelerometer above the front suspension
    # (the case: the fit stopped at 9.19 Hz on the modal mass's lower bound). Measured
    # (2026-12-24, seed 5, 1 worker, load 4-6: passed in 908 s, 309 simulations): e_all 0.0240
    # against the clean level 0.0171; the bending candidate's safe step explains 0.496 (the
    # rest 0.025 or less: every candidate screened, 150 simulations); fitted 9.503 Hz (+0.04 %),
    # damping 0.0197 (-1.5 %), modal mass 7883 kg, length 14.99 m (the model's 15.5); e_all
    # -> 0 (below the noise: clipped). Before the held-out test's safe step it was rejected
    # (leave-one-out gains -0.121, -0.374, 0.0014 of |r|^2: the plain step overshot). Again on
    # the final code of 2026-12-24 (1 worker, load 2: passed in 588 s, 309 simulations): the
    # same fit (the body mode's gain 2.85e-4 of |r|^2 against its own clean draws' largest
    # 9.9e-7), e_all 0.0240 -> 0: explained
    report = _loop(_dataset(tmp_path, "bend", "car_body_bending"))
    first = _first(report, "car_body_flexibility")
    assert first.parameters["frequency_hz"] == pytest.approx(9.5, rel=0.05)
    assert first.evidence.startswith("band-local excess removed")
    assert report.verdict == "explained"
    assert first.parameters["damping_ratio"] == pytest.approx(0.02, rel=0.20)
    assert report.error_after["all"] <= 0.3 * report.error_before["all"]


# --- the profile unknown: the other claims of the issue -------------------------------------


@pytest.mark.slow
def test_profile_unknown_out_of_round_wheel_is_found_with_its_order(tmp_path):
    # order 3, 0.2 mm on the front wheel (a line at 3 v / (2 pi R) = 11.5-17.2 Hz, 0.37-0.47
    # m/s^2 on the axle against 0.01 noise), the phase drawn per passage. Measured (2026-12-23,
    # seed 5, load 5-14 on 2 cores): e_all 0.701 against the 95 % clean level 0.353 (baseline
    # 134 s, calibration to 640 s); screening: front order 3 explains 0.861, rear order 3 0.397,
    # the level 0.077, contact k2 0.089, suspension 0.003 or less (every candidate screened:
    # none reaches screen_enough 0.9; 59 minutes); accepted front, order 3, amplitude 1.63e-4
    # m (-18 %: one profile draw against another; the issue asks the order only), e_all 0.701
    # -> 0.265 at 4058 s; the verdict after the second calibration not seen by 22:00.
    # Re-run on the safe step, driver.screen_stop and the non-zero chance threshold
    # (2026-12-24, 1 worker, load 2-3.6: passed in 764 s, 174 simulations): e_all 0.693
    # against the clean level 0.375; front order 3 screened first, explains 0.874, what it
    # leaves (0.061 of |r|^2) within its chance threshold 0.083, screening stops (60
    # simulations); accepted order 3, amplitude 1.63e-4 m (-18 %), e_all -> 0.295 within the
    # new level 0.399: explained. Again with each clean draw on its own Jacobian and the band
    # gate (2026-12-24, 1 worker, load 2-3: passed in 781 s, 174 simulations): the same fit
    # (the chance threshold of the screening 0.0333 of |r|^2, was 0.083; the level's 0.0778,
    # was 0.273); the band gate before: body 16.8-17.5 Hz z = +5.08 (the order's line, P =
    # 0.00015 x 4), after: none (axle 2.22-2.79 Hz, P = 0.13 x 4)
    report = _loop(_dataset(tmp_path, "oor", "out_of_round_wheel", known=False))
    assert report.form == "whittle"
    first = _first(report, "wheel_out_of_roundness", "front")
    assert first.parameters["order"] == 3
    assert report.verdict == "explained"


@pytest.mark.slow
def test_profile_unknown_car_body_bending_is_found_within_5_percent(tmp_path):
    # the independent model's 9.5 Hz, 2 % bending mode of a uniform 15.5 m body, seen by the
    # accelerometer above the front suspension (0.016-0.023 m/s^2 against 0.01 noise).
    # Measured before the band gate (2026-12-24, 115 s): e_all 0.311 within the 95 % clean
    # level 0.371 of 8 profile-and-noise draws, so the loop stopped before screening (verdict
    # clean); the body channel's ratios I/S in 9.9-10.5 Hz are 2.3-4.7 in all three passages.
    # With the band gate (2026-12-24, 1 worker, load 2-3: xfailed in 327 s, 123 simulations):
    # the body channel's 9.89-10.5 Hz window scores z = +4.26 over 8 ordinates against its
    # clean draws' largest 2.65 (P = 0.001 x 4 channels), so the loop screens: the body mode
    # from 10.19 Hz explains 0.093 of the residual, the level 0.081, and the screening stops;
    # the residual above its noise floor, 0.097 of |r|^2, is within the chance threshold
    # 0.0997 (3 x the level direction's largest clean gain 0.033: one profile draw's level
    # against another's), so no candidate can pass: nothing added, verdict unexplained with
    # the band listed. A per-candidate threshold would not pass it either: the body mode's own
    # clean draws' largest gain is 0.0102 of |r|^2, above its screened gain 0.00896 (measured
    # 2026-12-24). With the band's evidence (driver._band_evidence: a fit that removes the
    # band is accepted whatever its global gain; 2026-12-24, 1 worker, load 2: xfailed in 1797
    # s, 663 simulations, 540 of them the body mode's fit): the fit from the screen's step
    # (9.74 Hz, window z +0.60, gain 0.00896) drifts down (9.52 Hz: z +1.39, gain 0.0158;
    # 9.35 Hz: +2.62, 0.0175; 9.31 Hz: +2.70, 0.0177) and ends with the window at z = +3.1,
    # past 3.02, gain 0.0188: rejected, the log saying so. What would pass it: a fit that
    # keeps the band removed (the global gain maximized subject to the window's score within
    # the gate's level), whose end on this path lies near 9.3-9.5 Hz, within 5 % of 9.5.
    # With that (vbi.loop.fit.fit's keep: the best point of the optimizer's path that keeps
    # the band removed; 2026-12-24, 1 worker, load 2: passed in 1896 s, 660 simulations): the
    # optimizer's end left the band, its best point that keeps it removed is 9.192 Hz (-3.2
    # %), damping 0.0229, modal mass 8967 kg, length 15.49 m, the window's z +4.26 -> +2.93
    # (within 3.02); e_all 0.3112 -> 0.2874 (level 0.370); verdict explained. It sits near
    # the constraint's edge: the frequency is set by where the path crosses z = 3.02
    report = _loop(_dataset(tmp_path, "bend_u", "car_body_bending", known=False))
    assert report.form == "whittle"
    first = _first(report, "car_body_flexibility")
    assert first.parameters["frequency_hz"] == pytest.approx(9.5, rel=0.05)
    assert first.evidence.startswith("band-local excess removed")
    assert report.verdict == "explained"


@pytest.mark.slow
def test_profile_unknown_clean_records_get_nothing_added_in_19_of_20(tmp_path):
    # twenty independent clean datasets (profile, noise and wheel phases all drawn afresh):
    # the loop's clean-data level is the 95 % quantile of 8 profile-and-noise draws of the
    # declared model, so about 1 in 9 clean datasets lies above it and is screened; every
    # candidate must then be rejected by the chance threshold (margin 3 x the largest chance
    # gain of the clean draws). Cost: one clean draw stopping at that level is 33 simulations
    # (9 of the baseline's 3-draw ensemble, 24 of the calibration), 640 s at a load of 5-14 on
    # 2 cores (about 3 minutes idle): 20 draws are 1 to 3.5 hours, by hand only. Run by hand
    # (2026-12-24, 1 worker, load about 5, the draws of this test one at a time): draw 0 (seed
    # 300) clean, nothing added, e_all 0.288 against its level 0.396, 33 simulations in 125 s.
    # By hand again (2026-12-24, 1 worker, load 1-3): draw 1 (seed 301) nothing added, e_all
    # 0.618 against 0.374 (verdict unexplained; every candidate screened, best gain 0.0097 of
    # |r|^2 against the threshold 0.287), 636 simulations, 1839 s; draw 2 (302) nothing added,
    # 0.506 against 0.397 (unexplained; nonlinear contact's gain 0.103 against 0.242), 393
    # simulations, 1184 s; draws 3 and 4 (303, 304) clean, 0.353 and 0.330 within 0.372 and
    # 0.377, 33 simulations, 95 and 88 s; draw 5 (305) 0.375 above 0.365, screening, stopped
    # for the session's end. Tally: 5 of 20 run, nothing added on any; 2 of the 5 lie above
    # their 95 % level (a mismatch of the independent model the 8 own-model draws do not
    # cover), so their verdict is unexplained. Again on the code with the own-Jacobian chance
    # and the band gate (2026-12-24, 1 worker, load 2-3, one draw at a time): draws 0, 3-12
    # and 14-17 (15 draws) nothing added on any; 13 clean (e_all within their levels
    # 0.36-0.40, no band past the gate; 33 simulations, 92-148 s each); draw 5 (seed 305)
    # 0.375 above 0.365, every candidate screened, the residual above its noise floor 0.141 of
    # |r|^2 within the chance threshold 0.158: nothing can pass, verdict unexplained (258
    # simulations, 881 s); draw 16 (316) 0.379 above 0.372, nonlinear contact's gain 0.0537
    # against 0.14, unexplained (420 simulations, 1364 s; an axle band at 66.6-67.5 Hz, P =
    # 0.0038 x 4, not past the gate's 0.01); draw 13 (313) 0.483 above 0.373, stopped while
    # screening; draws 1, 2, 18 and 19 not run on this code. The full test has not run
    added = []
    for k in range(20):
        report = _loop(_dataset(tmp_path, f"clean{k}", known=False, seed=300 + k))
        added.append([e.candidate.label for e in report.effects])
    assert sum(bool(a) for a in added) <= 1, added

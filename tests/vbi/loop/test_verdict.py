"""The loop's verdict follows its calibration (vbi.loop.driver.decide_verdict, issue 21), and
the Whittle form's level gate (vbi.loop.whittle.level_error_sq) has its closed form."""

import math

import numpy as np
import pytest

from vbi.loop.driver import decide_verdict
from vbi.loop.whittle import level_error_sq


def test_a_residual_above_the_clean_level_with_nothing_accepted_is_unexplained():
    # the mains-line case: e_all 0.038 against the report's own 95 % clean-data level
    # 0.017; the former fixed floor max(1.5 x 0.017, 0.02, 0.1) = 0.1 called it clean
    assert decide_verdict(False, 0.038, 0.038, 0.017, 0.017, True) == "unexplained"
    assert decide_verdict(False, 0.038, 0.038, 0.017, 0.017, False) == "unexplained"
    # ../shared/datasets/half_car_clean (measured 2026-12-16): 0.0033 within 0.017
    assert decide_verdict(False, 0.0033, 0.0033, 0.017, 0.017, False) == "clean"


def test_effects_added_are_explained_within_the_level_or_without_structure_left():
    assert decide_verdict(True, 0.43, 0.012, 0.017, 0.016, True) == "explained"
    # a fit that leaves 0.02 above a 0.017 level but no line, band or impulse: explained
    assert decide_verdict(True, 0.43, 0.020, 0.017, 0.016, False) == "explained"
    # a line left over after the accepted effect: unexplained (its signature is listed)
    assert decide_verdict(True, 0.43, 0.020, 0.017, 0.016, True) == "unexplained"


def test_a_band_excess_beyond_the_clean_draws_is_structure_whatever_e_all():
    # the independent half car's profile-unknown bending (measured 2026-12-24): e_all 0.311
    # within the level 0.371, but the body channel's band score z = 4.26 in 9.89-10.49 Hz
    # against its clean draws' largest 1.96-2.65 (P = 0.001 x 4 channels, past 0.2 x 0.05)
    assert decide_verdict(False, 0.311, 0.311, 0.371, 0.371, False) == "clean"
    assert decide_verdict(False, 0.311, 0.311, 0.371, 0.371, False, True) == "unexplained"
    assert decide_verdict(True, 0.311, 0.25, 0.371, 0.38, False, True) == "unexplained"
    assert decide_verdict(True, 0.311, 0.25, 0.371, 0.38, False, False) == "explained"


class _Terms:
    def __init__(self, w):
        self.n_ordinates = len(w)
        self.expected = np.ones(len(w))
        self.noise = 1.0 - np.asarray(w, float)


class _Channel:
    def __init__(self, w):
        self.whittle = _Terms(w)


class _Passage:
    def __init__(self, **channels):
        self.channels = {c: _Channel(w) for c, w in channels.items()}


def test_level_gate_is_the_expected_deviance_rise():
    # every ordinate signal (w = 1): E[d] rises by 2 (e^delta - 1 - delta) (exponential
    # ordinates scaled by a = e^delta); a channel of noise only (w = 0) does not move, and the
    # channels count once each
    d = 0.3
    exact = 2.0 * (math.exp(d) - 1.0 - d)
    assert level_error_sq([_Passage(a=[1.0] * 50)], d) == pytest.approx(exact, rel=1e-12)
    both = [_Passage(a=[1.0] * 50, b=[0.0] * 10), _Passage(a=[1.0] * 20, b=[0.0] * 5)]
    assert level_error_sq(both, d) == pytest.approx(0.5 * exact, rel=1e-12)
    # half the power is signal: a = 1 + (e^delta - 1) / 2
    a = 1.0 + 0.5 * math.expm1(d)
    assert level_error_sq([_Passage(a=[0.5] * 8)], d) == pytest.approx(
        2.0 * (a - 1.0 - math.log(a)), rel=1e-12
    )


def test_structure_counts_only_on_channels_above_the_clean_level():
    from vbi.loop.driver import structure_left

    # the catalogue's body-mass case after its fit (measured 2026-12-23): level 0.0159; an
    # 'ambiguous' 1.73 Hz family on bridge_uz (e_c 0.0018) and a broadband excess on bridge_az
    # (0.033): no structure the model fails to explain
    errors = {"body_az": 0.0, "bridge_az": 0.033, "bridge_uz": 0.0018, "all": 0.0166}
    line = {"kind": "ambiguous", "channel": "bridge_uz", "frequency_hz": 1.73}
    broad = {"kind": "broadband", "channel": "bridge_az", "error": 0.033}
    assert not structure_left([line, broad], errors, 0.0159)
    # the same line on the channel above the level (or on a channel list holding it) counts
    assert structure_left([{**line, "channel": "bridge_az"}], errors, 0.0159)
    assert structure_left([{**line, "channel": "bridge_uz,bridge_az"}], errors, 0.0159)
    # an impulsive channel above the level counts; one within it does not
    assert structure_left([{"kind": "impulsive", "channel": "bridge_az"}], errors, 0.0159)
    assert not structure_left([{"kind": "impulsive", "channel": "body_az"}], errors, 0.0159)


def test_the_worst_band_named_is_one_that_holds_a_share_of_the_record():
    # a 2 Hz response read 1.3 times the model's (power ratio 10 log10 1.69 = 2.28 dB) and a
    # 60 Hz trace of 1e-3 against the model's 1e-6 (60 dB, but 6e-7 of the record's power): the
    # worst band named is the 2 Hz one, not the empty one at 60 Hz (the Lerelva report named
    # the 20 Hz low-pass edge at 54 dB)
    import pandas as pd

    from vbi.loop.driver import WORST_BAND_SHARE, _remaining
    from vbi.loop.residual import passage_residual

    t = np.arange(0.0, 20.0, 1 / 200)
    idx = pd.Index(t, name="time_s")
    model = np.sin(2 * np.pi * 2 * t) + 1e-6 * np.sin(2 * np.pi * 60 * t)
    record = 1.3 * np.sin(2 * np.pi * 2 * t) + 1e-3 * np.sin(2 * np.pi * 60 * t)
    res = passage_residual(
        pd.DataFrame({"a": record}, index=idx), pd.DataFrame({"m": model}, index=idx), {"a": "m"}
    )
    assert WORST_BAND_SHARE == 0.01
    (broad,) = [u for u in _remaining([res], {"": 10.0}, 0.4, "time", 0.01) if
                u["kind"] == "broadband"]  # fmt: skip
    assert broad["band_hz"][0] <= 2.0 < broad["band_hz"][1]
    assert broad["ratio_db"] == pytest.approx(10 * math.log10(1.69), abs=0.05)

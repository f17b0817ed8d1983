"""Seed 003 sec. 4, Figure 10: where in frequency the IWTCM tyre raises the response over the
FIALA tyre at 3 MN/m, from the band RMS of the whole ``sms_tyre_iwtcm_vs_fiala`` example
(:func:`vbi.frequency.bands.welch_band_rms`, Welch PSD, 2 s segments).

The paper: the tyre-force spectrum is larger over the whole range; the bogie's is larger above
7.35 Hz with small differences at low frequency; the car body's is larger within 5.5-23.7 Hz;
the car body's and the bridge's differ little below 5.5 Hz, and the bridge's is larger over the
whole range. The paper gives no numbers for Figure 10, so each claim is asserted on the band-RMS
ratio with a stated band: "alike" within 10 %, "larger" above 1 (with the margins below).

Measured ratios (2026-12-16), bands 0.5-5.5 / 5.5-23.7 / 7.35-40 / 23.7-60 Hz: tyre 1.733,
1.123, 1.106, 1.966; bogie 1.001, 1.056, 1.232, 2.083; floor 0.986, 0.933, 1.055, 2.352; bridge
1.075, 1.034, 1.081, 1.543. The car body's 5.5-23.7 Hz claim is not reproduced (0.933): a
strict xfail. The four runs of the whole example take about 45 s: the slow suite.
"""

import numpy as np
import pytest

from vbi.frequency.bands import welch_band_rms
from vbi.plots import plot_paper_spectra

pytestmark = pytest.mark.slow

BANDS = [(0.5, 5.5), (5.5, 23.7), (7.35, 40.0), (23.7, 60.0)]
LOW, MID, HIGH, TOP = range(4)
COLUMNS = {
    "tyre": "tyre_car1_front_drive_front_left_Fz_N",
    "bogie": "vehicle_car1_front_bogie_vertical_acceleration_mps2",
    "floor": "vehicle_car1_floor_front_vertical_acceleration_mps2",
    "bridge": "bridge_span2_midspan_acceleration_mps2",
}


@pytest.fixture(scope="module")
def runs(sms_tyre_cases):
    return {"IWTCM": sms_tyre_cases["iwtcm"], "FIALA 3 MN/m": sms_tyre_cases["fiala_3MN"]}


@pytest.fixture(scope="module")
def ratios(runs):
    out = {}
    for name, col in COLUMNS.items():
        rms = []
        for r in runs.values():
            t = r.data.index.to_numpy(dtype=float)
            rms.append(welch_band_rms(r.data[col].to_numpy(), 1.0 / np.median(np.diff(t)), BANDS))
        out[name] = rms[0] / rms[1]
        print(f"{name:7s} IWTCM / FIALA band RMS {out[name].round(3)} in {BANDS} Hz")
    return out


#: "alike" in the paper's words ("relatively small discrepancies"): within 10 %
ALIKE = 0.1


def test_tyre_force_spectrum_is_larger_everywhere(ratios):
    # "obviously larger ... in the entire frequency domain": at least 5 % (measured >= 10.6 %)
    assert np.all(ratios["tyre"] > 1.05), ratios["tyre"]


def test_bogie_spectrum_is_larger_above_7_Hz_and_alike_below(ratios):
    # "bigger above 7.35 Hz": at least 15 % (measured 23 % and 108 %)
    r = ratios["bogie"]
    assert r[HIGH] > 1.15 and r[TOP] > 1.15
    assert abs(r[LOW] - 1.0) < ALIKE  # measured 0.1 %


def test_car_body_and_bridge_alike_below_5_5_Hz_and_bridge_larger_everywhere(ratios):
    assert abs(ratios["floor"][LOW] - 1.0) < ALIKE  # measured 1.4 %
    assert abs(ratios["bridge"][LOW] - 1.0) < ALIKE  # measured 7.5 %
    assert np.all(ratios["bridge"] > 1.0), ratios["bridge"]  # measured >= 3.4 %
    # ours: the car body's spectrum is larger in the 7.35-40 Hz band (measured 5.5 %); the
    # paper's 5.5-23.7 Hz claim is the xfail below
    assert ratios["floor"][HIGH] > 1.0


@pytest.mark.xfail(
    strict=True,
    reason="seed 003 Figure 10: the car body's spectrum is larger within 5.5-23.7 Hz under "
    "IWTCM; ours has a band-RMS ratio of 0.93 there (2026-12-16), larger only from 7.35 Hz up "
    "(Table A1's suspension is estimated)",
)
def test_car_body_spectrum_is_larger_within_5_5_to_23_7_Hz(ratios):
    assert ratios["floor"][MID] > 1.0


def test_the_spectra_figure_is_drawn(runs, tmp_path):
    path = plot_paper_spectra(runs, tmp_path / "spectra.png")
    assert path.stat().st_size > 30_000

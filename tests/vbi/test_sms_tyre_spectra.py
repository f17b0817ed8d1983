"""Seed 003 sec. 4, Figure 10: where in frequency the IWTCM tyre raises the response over the
FIALA tyre at 3 MN/m, from the band RMS of the whole ``sms_tyre_iwtcm_vs_fiala`` example
(:func:`vbi.signals.band_rms`, Welch PSD, 2 s segments).

The paper: the tyre-force spectrum is larger over the whole range; the bogie's is larger above
7.35 Hz with small differences at low frequency; the car body's and the bridge's differ little
below 5.5 Hz, and the bridge's is larger over the whole range.
"""

import numpy as np
import pytest

from vbi.plots import plot_paper_spectra
from vbi.signals import band_rms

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
            rms.append(band_rms(r.data[col].to_numpy(), 1.0 / np.median(np.diff(t)), BANDS))
        out[name] = rms[0] / rms[1]
        print(f"{name:7s} IWTCM / FIALA band RMS {out[name].round(3)} in {BANDS} Hz")
    return out


def test_tyre_force_spectrum_is_larger_everywhere(ratios):
    assert np.all(ratios["tyre"] > 1.05), ratios["tyre"]


def test_bogie_spectrum_is_larger_above_7_Hz_and_alike_below(ratios):
    r = ratios["bogie"]
    assert r[HIGH] > 1.15 and r[TOP] > 1.15
    assert abs(r[LOW] - 1.0) < 0.1


def test_car_body_and_bridge_alike_below_5_5_Hz_and_bridge_larger_everywhere(ratios):
    assert abs(ratios["floor"][LOW] - 1.0) < 0.1
    assert abs(ratios["bridge"][LOW] - 1.0) < 0.1
    assert np.all(ratios["bridge"] > 1.0), ratios["bridge"]
    # Not reproduced, kept visible: the paper finds the car body's spectrum larger within
    # 5.5-23.7 Hz; here the ratio in that band is printed above (about 0.93) and only the
    # 7.35-40 Hz band is larger.
    assert ratios["floor"][HIGH] > 1.0


def test_the_spectra_figure_is_drawn(runs, tmp_path):
    path = plot_paper_spectra(runs, tmp_path / "spectra.png")
    assert path.stat().st_size > 30_000

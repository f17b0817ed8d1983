"""Summaries declared by their kinds (issue 22 item 2): each quantity names its logged output,
columns and statistic; :func:`vbi.results.summarize` applies them and infers nothing from a
column's name."""

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from vbi.diagram import build_coupled_model
from vbi.results import summarize, summary_values
from vbi.scenario import load_scenario
from vbi.simulate import run
from vbi.systems.vehicle_kind import LoggedPort, SummaryQuantity

EXAMPLES = Path(__file__).resolve().parents[2] / "vbi" / "examples"


def _table(fs: float = 1000.0, seconds: float = 2.0) -> pd.DataFrame:
    t = np.arange(int(fs * seconds)) / fs
    return pd.DataFrame(
        {
            "a": 2.0 + 3.0 * np.sin(2 * np.pi * 5.0 * t),  # 5 Hz about 2: -1 to 5
            "b": -4.0 + 0.5 * np.sin(2 * np.pi * 50.0 * t),  # 50 Hz about -4: -4.5 to -3.5
            "flag": (np.arange(t.size) % 4 != 0).astype(float),  # a quarter of the samples 0
        },
        index=pd.Index(t, name="time_s"),
    )


def test_each_statistic_is_its_closed_form():
    data = _table()
    logged = {"x": LoggedPort(None, ["a", "b"]), "status": LoggedPort(None, ["flag"])}
    q = [
        SummaryQuantity("hi", "m", "x", "max"),
        SummaryQuantity("lo", "m", "x", "min"),
        SummaryQuantity("peak", "m", "x", "max_abs"),
        SummaryQuantity("half", "m", "x", "max_half_range"),
        SummaryQuantity("b_peak", "m", "x", "max_abs", ("b",)),
        SummaryQuantity("off", "-", "status", "fraction_zero"),
        SummaryQuantity("none", "m", "x", "max", ("not_logged",)),
        SummaryQuantity("absent", "m", "no_such_output", "max"),
    ]
    out = summary_values(tuple(q), data, logged)
    # the 5 and 50 Hz sines sampled at 1 kHz reach their crests exactly (t = 0.05 s + k 0.2 s,
    # 0.005 s + k 0.02 s)
    assert out["hi"] == pytest.approx(5.0, abs=1e-12)
    assert out["lo"] == pytest.approx(-4.5, abs=1e-12)
    assert out["peak"] == pytest.approx(5.0, abs=1e-12)  # a's crest above b's trough
    assert out["half"] == pytest.approx(3.0, abs=1e-12)  # a's amplitude, the larger
    assert out["b_peak"] == pytest.approx(4.5, abs=1e-12)
    assert out["off"] == 0.25  # exactly a quarter of 2000 samples
    assert "none" not in out and "absent" not in out


def test_the_low_passed_peak_has_the_butterworth_gain():
    # zero-phase 4th-order Butterworth (filtfilt of scipy's butter, bilinear with prewarping):
    # gain g = 1 / (1 + (tan(pi f / fs) / tan(pi fc / fs))^8) at f. A 25 Hz sine under a Hann
    # window over 4 s (zero at both ends: no edge transient) through a 20 Hz cut-off: its peak
    # times g = 0.1429 (the window's 0.5 Hz spread over the gain's slope: measured 1.16e-3
    # relative)
    fs, fc, f = 1000.0, 20.0, 25.0
    t = np.arange(4000) / fs
    x = np.sin(2 * np.pi * f * t) * np.sin(np.pi * t / t[-1]) ** 2
    data = pd.DataFrame({"c": x}, index=pd.Index(t, name="time_s"))
    gain = 1.0 / (1.0 + (np.tan(np.pi * f / fs) / np.tan(np.pi * fc / fs)) ** 8)
    q = SummaryQuantity("low", "m", "x", "max_abs_lowpass", cutoff_hz=fc)
    out = summary_values((q,), data, {"x": LoggedPort(None, ["c"])})
    assert out["low"] == pytest.approx(gain * np.abs(x).max(), rel=3.5e-3)
    with pytest.raises(ValueError, match="cutoff_hz"):
        SummaryQuantity("low", "m", "x", "max_abs_lowpass")
    with pytest.raises(ValueError, match="statistic = 'median' is not one of"):
        SummaryQuantity("m", "m", "x", "median")


def test_a_column_name_alone_makes_no_summary_quantity():
    # a column named as the bridge's mid-span series, with no quantity declared for it: only
    # its per-column statistics (the summary once read meaning from such names)
    data = _table().rename(columns={"a": "bridge_span1_midspan_displacement_m"})
    model = SimpleNamespace(summary=((), (), ()), logged={}, kind=None, vehicle_model=None)
    out = summarize(data, model)
    assert all(":" in k for k in out)
    assert out["bridge_span1_midspan_displacement_m:min"] == pytest.approx(-1.0, abs=1e-12)


def test_the_bridge_and_the_kind_declare_the_summary_of_a_run():
    sc = load_scenario(EXAMPLES / "bogie_us5.toml").replace(**{"simulation.duration_s": 0.5})
    model = build_coupled_model(sc)
    first, vehicle, last = model.summary
    assert [q.name for q in first] == [
        "bridge_midspan_min_displacement_m",
        "bridge_midspan_max_displacement_m",
        "bridge_midspan_max_abs_acceleration_mps2",
    ]
    assert [q.name for q in vehicle] == [
        "vehicle_max_abs_acceleration_mps2",  # the frame's bounce, its first DOF
        "contact_max_force_N",
        "contact_min_force_N",
        "contact_lift_off_fraction",
    ]
    result = run(model)
    data, s = result.data, result.summary
    mid = [f"bridge_span{k}_midspan_displacement_m" for k in (1, 2, 3)]
    assert s["bridge_midspan_min_displacement_m"] == data[mid].to_numpy().min()
    assert (
        s["vehicle_max_abs_acceleration_mps2"]
        == np.abs(data[f"vehicle_{model.vehicle_model.dof_names[0]}_acceleration_mps2"]).max()
    )
    forces = [c for p in [model.logged["contact_force"]] for c in p.columns]
    assert s["contact_min_force_N"] == data[forces].to_numpy().min()
    # the rotation (pitch, rad/s^2) declares no quantity: its column is no "vehicle_max"
    assert "bridge_midspan_max_abs_lateral_displacement_m" not in s  # no lateral modes

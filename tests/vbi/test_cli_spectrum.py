"""``vbi spectrum``: the response PSD table, summary and figure; errors named before work."""

import json

import numpy as np
import pandas as pd
import pytest

from vbi.cli import main
from vbi.frequency.linear_system import frequency_response, rigid_track_model
from vbi.frequency.ride import iso2631_weighted_rms, sperling_index
from vbi.frequency.spectra import rms_from_psd, temporal_psd, wheel_response_psd
from vehicles.coach_seed002 import SPEED_MPS, CoachParameters, coach_seed002_vertical

COLUMN = "vehicle_body_z_acceleration_mps2"


def test_spectrum_writes_the_psd_of_the_matrix_route(tmp_path, capsys):
    # The CSV's PSD (Diagram route) against seed 002 eq 5 evaluated on the coach's matrices
    # (vbi.frequency.linear_system) with the example's FRA class 4 input, independent rails.
    # Measured: 1.8e-8 of the peak PSD; the RMS in the summary is that of the table.
    out = tmp_path / "spec"
    code = main(["spectrum", "coach_seed002_45kmh", "--output", COLUMN, "--out", str(out),
                 "--n-freq", "400"])  # fmt: skip
    assert code == 0
    table = pd.read_csv(out / "spectrum.csv")
    summary = json.loads((out / "summary.json").read_text())
    assert (out / "spectrum.png").stat().st_size > 10_000
    f = table.frequency_hz.to_numpy()
    assert f.size == 400
    assert f[0] == SPEED_MPS / 80.0 and f[-1] == SPEED_MPS / 1.0  # the input band
    model = rigid_track_model(coach_seed002_vertical(CoachParameters()))
    s_r = temporal_psd("fra_class_4", f, SPEED_MPS, wavelength_min_m=1.0, wavelength_max_m=80.0)
    h = frequency_response(model, f, outputs=["body_z"], quantity="acceleration")
    ref = wheel_response_psd(
        h, f, s_r, model.input_offsets_m, SPEED_MPS, sides=model.input_sides, coherence=0.0
    )[:, 0]
    assert np.max(np.abs(table.psd.to_numpy() - ref)) < 6e-8 * ref.max()
    rms = float(rms_from_psd(f, table.psd.to_numpy(), method="simpson"))
    assert summary["rms"] == pytest.approx(rms, rel=1e-8)  # the CSV's 9 digits
    assert summary["unit"] == "m/s^2"
    assert summary["psd_unit"] == "(m/s^2)^2/Hz"
    # ride indices of the same table (vbi.frequency.ride; their weights are tested there)
    wz = float(sperling_index(f, table.psd.to_numpy(), "vertical", f_min=0.5, f_max=f[-1]))
    assert summary["sperling_wz"] == pytest.approx(wz, rel=1e-8)
    a_w = float(iso2631_weighted_rms(f, table.psd.to_numpy(), "Wk"))
    assert summary["iso2631_weighted_rms_mps2"] == pytest.approx(a_w, rel=1e-8)
    assert "RMS" in capsys.readouterr().out


def test_unknown_column_lists_close_names(tmp_path, capsys):
    code = main(["spectrum", "coach_seed002_45kmh", "--output", "vehicle_body_z_accel_mps2",
                 "--out", str(tmp_path / "x")])  # fmt: skip
    assert code == 2
    err = capsys.readouterr().err
    assert "'vehicle_body_z_accel_mps2' is not logged" in err and COLUMN in err
    assert not (tmp_path / "x").exists()


def test_a_part_that_is_not_smooth_is_named(tmp_path, capsys):
    text = (main.__globals__["EXAMPLES_DIR"] / "coach_seed002_45kmh.toml").read_text()
    text = text.replace(
        "[irregularity]",
        '[contact]\nwheel_flats = [{wheel = "wheelset1_left", depth_m = 1e-3, length_m = 0.05}]'
        "\n\n[irregularity]",
    )
    path = tmp_path / "flat.toml"
    path.write_text(text)
    code = main(["spectrum", str(path), "--output", COLUMN, "--out", str(tmp_path / "y")])
    assert code == 2
    assert "contact.wheel_flats is set" in capsys.readouterr().err


def test_bad_grid_is_refused_before_anything(tmp_path, capsys):
    code = main(["spectrum", "coach_seed002_45kmh", "--output", COLUMN, "--n-freq", "3",
                 "--out", str(tmp_path / "z")])  # fmt: skip
    assert code == 2
    assert "--n-freq 3: must be an integer >= 10" in capsys.readouterr().err
    code = main(["spectrum", "coach_seed002_45kmh", "--output", COLUMN, "--fmax", "0.1",
                 "--out", str(tmp_path / "z")])  # fmt: skip
    assert code == 2
    assert "V / wavelength_max_m = 0.1562 Hz" in capsys.readouterr().err

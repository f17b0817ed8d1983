"""The ``vbi`` command line: help, a run writing its files, errors without tracebacks."""

import json
import subprocess
import sys

import pandas as pd
import pytest

from vbi.cli import main


def test_help_lists_every_subcommand(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    for cmd in ("run", "validate", "examples", "keys", "psd", "bridge", "vehicle", "study"):
        assert cmd in out


def test_run_writes_series_summary_and_figures(tmp_path, capsys):
    out = tmp_path / "run"
    code = main(
        [
            "run",
            "moving_force",
            "--out",
            str(out),
            "--set",
            "bridge.n_modes=10",
            "--set",
            "simulation.time_step_s=2e-3",
            "--set",
            "simulation.output_rate_hz=500",
        ]
    )
    assert code == 0
    summary = json.loads((out / "summary.json").read_text())["summary"]
    data = pd.read_csv(out / "timeseries.csv", index_col="time_s")
    # the summary is the table's own minimum
    # (CSV digits: measured 7.7e-11, 2026-12-16)
    assert summary["bridge_midspan_min_displacement_m"] == pytest.approx(
        data["bridge_span1_midspan_displacement_m"].min(), rel=1e-9
    )
    # a 56.4 kN force on the VBI-2D beam: static P L^3 / (48 EI) = 0.377 mm, dynamic a bit more:
    # Fryba (1999) eq. 1.29, 400 terms, at the 500 Hz samples: -0.419278 mm. Ten modes and RK3
    # at 2 ms: measured 1.8e-5 from it (2026-12-16); 3x
    w_min = summary["bridge_midspan_min_displacement_m"]
    assert w_min < -0.377e-3
    assert w_min == pytest.approx(-0.419278e-3, rel=6e-5)
    assert (out / "time_histories.png").stat().st_size > 10_000
    assert (out / "acceleration_psd.png").stat().st_size > 10_000
    assert not (out / "paper_panels.png").exists()  # no tyred vehicle: no seed 003 panels


def test_bad_scenario_exits_nonzero_without_traceback(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[vehicle]\nkind = "sprung_mass"\nspeed_kmh = 0\n')
    proc = subprocess.run(
        [sys.executable, "-m", "vbi.cli", "run", str(bad), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
    )
    assert proc.returncode != 0
    assert "vehicle.speed_kmh = 0" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_validate_and_listings(capsys):
    assert main(["validate", "sprung_mass"]) == 0
    assert main(["examples"]) == 0
    assert main(["psd"]) == 0
    assert main(["keys"]) == 0
    out = capsys.readouterr().out
    assert "fra_class_5" in out and "speed_kmh" in out and "yang_yau_1997" in out


def test_vehicle_modes_table(capsys, tmp_path):
    out = tmp_path / "modes.csv"
    assert main(["vehicle", "modes", "--cars", "1", "--load", "empty", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "car body bounce" in text and "car body lateral pendulum" in text
    table = pd.read_csv(out)
    # lowest mode first, all within the requested band
    assert table["frequency_hz"].is_monotonic_increasing
    assert 0.05 < table["frequency_hz"].iloc[0] < table["frequency_hz"].iloc[-1] <= 25.0


def test_run_of_a_tyred_vehicle_writes_the_paper_panels(tmp_path):
    # seed 003 Figure 9's six panels for the suspended monorail train
    out = tmp_path / "sms"
    code = main(
        ["run", "sms_straight_empty_40kmh", "--out", str(out)]
        + ["--set", "simulation.duration_s=0.4", "--set", "bridge.n_modes=6"]
        + ["--set", "bridge.substructure_modes=10"]
    )
    assert code == 0
    assert (out / "paper_panels.png").stat().st_size > 20_000


# --- errors for people (issue 10): each bad input exits non-zero with a one-line message that
# names the key, file or line, before any model is built or step taken -----------------------


@pytest.fixture
def no_simulation(monkeypatch):
    """Record any model build or run: an input error must come before both."""
    import vbi.diagram
    import vbi.simulate

    calls = []

    def forbidden(name):
        def record(*a, **k):
            calls.append(name)
            raise AssertionError(f"{name} called")

        return record

    monkeypatch.setattr(vbi.diagram, "build_coupled_model", forbidden("build_coupled_model"))
    monkeypatch.setattr(vbi.simulate, "run", forbidden("run"))
    return calls


def _bad_inputs(tmp_path):
    folder = tmp_path / "a_folder"
    folder.mkdir()
    latin1 = tmp_path / "latin1.toml"
    # Latin-1 e-acute in a comment: line 3, column 26
    latin1.write_bytes(b'name = "x"\n[vehicle]\nkind = "sprung_mass" # Fr\xe9chet\n')
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    full = tmp_path / "full"
    full.mkdir()
    (full / "timeseries.csv").write_text("seed 7\n")
    return {
        "set_unknown_top": (["moving_force", "--set", "foo=1"], "--set foo: unknown key"),
        "set_name_not_str": (["moving_force", "--set", "name=5"], "name must be a string"),
        "set_unknown_table": (["moving_force", "--set", "bogus.x=1"], "unknown table 'bogus'"),
        "set_unknown_key": (
            ["moving_force", "--set", "vehicle.speed=60"],
            "unknown key vehicle.speed; allowed keys of [vehicle] are",
        ),
        "set_unknown_param": (
            ["sprung_mass", "--set", "vehicle.parameters.mass=1"],
            "vehicle.parameters.mass: unknown key",
        ),
        "set_not_a_table": (["moving_force", "--set", "vehicle.speed_kmh.x=1"], "not a table"),
        "set_bad_value": (
            ["moving_force", "--set", "vehicle.speed_kmh=fast"],
            "vehicle.speed_kmh = 'fast': must be a number",
        ),
        "set_no_equals": (["moving_force", "--set", "vehicle.speed_kmh"], "expected KEY=VALUE"),
        "folder_as_scenario": ([str(folder)], "a_folder' is a folder, not a scenario file"),
        "missing_scenario": ([str(tmp_path / "nope.toml")], "nope.toml' does not exist"),
        "not_utf8": ([str(latin1)], "latin1.toml:3:26: byte 0xe9 is not UTF-8"),
        "unwritable_out": (
            ["moving_force", "--out", str(blocker / "out")],
            "a_file/out' cannot be written",
        ),
        "out_holds_files": (["moving_force", "--out", str(full)], "already holds files"),
    }


CASES = [
    "set_unknown_top", "set_name_not_str", "set_unknown_table", "set_unknown_key",
    "set_unknown_param", "set_not_a_table", "set_bad_value", "set_no_equals",
    "folder_as_scenario", "missing_scenario", "not_utf8", "unwritable_out", "out_holds_files",
]  # fmt: skip


@pytest.mark.parametrize("case", CASES)
def test_bad_input_is_one_clear_line_before_any_simulation(case, tmp_path, capfd, no_simulation):
    # capfd: standard error at the file descriptor, as the terminal gets it. The command itself
    # (a Python started for it) is run by test_bad_scenario_exits_nonzero_without_traceback.
    args, message = _bad_inputs(tmp_path)[case]
    if "--out" not in args:
        args = [*args, "--out", str(tmp_path / "out")]
    code = main(["run", *args])
    err = capfd.readouterr().err
    assert code == 2, err
    assert message in err
    assert len(err.strip().splitlines()) == 1 and "internal error" not in err
    assert "Traceback" not in err
    assert no_simulation == []
    assert not (tmp_path / "out").exists()


def test_set_a_vehicle_parameter_and_the_manifest_records_it(tmp_path):
    out = tmp_path / "heavier"
    args = ["run", "sprung_mass", "--out", str(out), "--no-figures", "--set", "bridge.n_modes=10"]
    args += ["--set", "simulation.duration_s=0.05", "--set", "vehicle.parameters.mass_kg=6000"]
    assert main(args) == 0
    summary = json.loads((out / "summary.json").read_text())
    manifest = json.loads((out / "manifest.json").read_text())
    # at t = 0 the vehicle rests in static equilibrium over the support: contact force m g
    assert summary["summary"]["contact_max_force_N"] == pytest.approx(6000 * 9.81, rel=1e-9)
    params = manifest["scenario"]["vehicle"]["parameters"]
    assert params["mass_kg"] == 6000 and params["stiffness_N_per_m"] == 1595e3  # merged
    assert manifest["overrides"]["vehicle.parameters.mass_kg"] == 6000
    assert summary["overrides"] == manifest["overrides"]
    assert summary["scenario_hash"] == manifest["scenario_hash"]
    assert sorted(p.name for p in out.iterdir()) == [
        "manifest.json",
        "summary.json",
        "timeseries.csv",
    ]

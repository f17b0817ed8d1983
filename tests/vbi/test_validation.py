"""The validation pass (issue 10): what it finds for a good run, where its limits lie, and that
the Python entry points share it with the command line."""

import json
import re
from pathlib import Path

import numpy as np
import pytest

import vbi.diagram
import vbi.simulate
from vbi.cli import main
from vbi.config import ScenarioError
from vbi.diagram import build_coupled_model
from vbi.scenario import load_scenario, scenario_from_dict
from vbi.simulate import simulate
from vbi.validation import MIN_SAMPLES, MIN_STEPS, STEPS_PER_SPAN, check_runnable

EXAMPLES = Path(__file__).resolve().parents[2] / "vbi" / "examples"


def test_plan_of_the_sprung_mass_matches_its_built_model():
    sc = load_scenario(EXAMPLES / "sprung_mass.toml")
    plan = check_runnable(sc)
    # the default run ends when the contact leaves the 25 m span at 25 m/s: 1 s, 1000 steps
    # of 1 ms, 1001 samples at 1 kHz (t = 0 included)
    assert plan.duration_s == pytest.approx(1.0, rel=1e-15)
    assert (plan.steps, plan.samples) == (1000, 1001)
    # states: 2 x 1 vehicle DOF + 2 x 100 modes; the log: samples x columns x 8 bytes
    assert plan.n_states == 202
    assert plan.log_bytes == 1001 * plan.log_columns * 8
    model = build_coupled_model(sc)
    assert model.diagram.CreateDefaultContext().num_continuous_states() == plan.n_states
    assert model.duration_s == plan.duration_s


def test_validate_says_what_it_checked(capsys):
    assert main(["validate", "bogie_us5"]) == 0
    out = capsys.readouterr().out
    # bogie from 5 m before three 25 m spans until its rear axle (1.5 m behind) leaves them, at
    # 40 km/h: (75 + 5 + 1.5) m / 11.11 m/s = 7.335 s; 7335 steps of 1 ms; 500 Hz: 3668 samples
    assert "duration: 7.335 s (default: until the last contact leaves the bridge)" in out
    assert "steps: 7335 steps of 0.001 s; samples: 3668" in out
    assert "states: 56 (2 x 4 vehicle DOFs + 2 x 24 modes)" in out
    # the profile spans 2.5 m behind the front axle at t = 0 to 1 m ahead of it at the end:
    # -7.5 to 77.5 m, 85 m; a wavelength up to half of it: 42.5 m
    assert "wavelength_max_m = 50 m is clipped to 42.5 m" in out


def _measured(tmp_path: Path, start: float, end: float):
    s = np.linspace(start, end, 271)
    lines = ["distance_m,elevation_m"] + [f"{float(x)!r},0.0" for x in s]
    (tmp_path / "p.csv").write_text("\n".join(lines) + "\n")
    return scenario_from_dict(
        {
            "bridge": {"spans_m": [25.0], "n_modes": 5},
            "vehicle": {"kind": "sprung_mass", "speed_kmh": 90.0},
            "irregularity": {"kind": "measured", "file": "p.csv"},
        },
        base_dir=tmp_path,
    )


def test_a_measured_profile_must_cover_the_run(tmp_path):
    # the sprung mass at 25 m/s over 25 m: 1 s; its reach, 1 m behind and 1 m ahead of the
    # contact: the run needs -1 m to 26 m of profile
    plan = check_runnable(_measured(tmp_path, -1.0, 26.0))
    assert "the run needs -1 to 26 m" in plan.files[0]
    with pytest.raises(ScenarioError, match=r"covers -1 to 25.99 m, but the run needs -1 to 26"):
        check_runnable(_measured(tmp_path, -1.0, 25.99))
    with pytest.raises(ScenarioError, match=r"covers -0.99 to 26 m"):
        check_runnable(_measured(tmp_path, -0.99, 26.0))


def _sprung(**simulation):
    return scenario_from_dict(
        {
            "simulation": {"integrator": "radau3", **simulation},
            "bridge": {"spans_m": [25.0], "n_modes": 5},
            "vehicle": {"kind": "sprung_mass", "speed_kmh": 90.0},
        }
    )


def test_the_limits_lie_where_stated():
    # MIN_STEPS steps of 1 ms: 10 ms runs, 9 ms does not
    assert check_runnable(_sprung(duration_s=MIN_STEPS * 1e-3)).steps == MIN_STEPS
    with pytest.raises(ScenarioError, match="at least 10 are needed"):
        check_runnable(_sprung(duration_s=(MIN_STEPS - 1) * 1e-3))
    # MIN_SAMPLES samples over the default 1 s: 9 Hz logs 10, 8 Hz logs 9
    assert check_runnable(_sprung(output_rate_hz=MIN_SAMPLES - 1.0)).samples == MIN_SAMPLES
    with pytest.raises(ScenarioError, match="logs 9 sample"):
        check_runnable(_sprung(output_rate_hz=MIN_SAMPLES - 2.0))
    # STEPS_PER_SPAN steps to cross the 25 m span at 25 m/s: a step of 0.1 s at most
    dt = 25.0 / (STEPS_PER_SPAN * 25.0)
    assert check_runnable(_sprung(time_step_s=dt, output_rate_hz=10.0)).steps == 10
    with pytest.raises(ScenarioError, match=r"time_step_s <= 0.1 s at this speed"):
        check_runnable(_sprung(time_step_s=1.01 * dt, output_rate_hz=9.0))


def test_simulate_and_load_scenario_refuse_before_any_build(tmp_path, monkeypatch):
    def forbidden(*args, **kwargs):
        raise AssertionError("the model was built")

    monkeypatch.setattr(vbi.simulate, "build_coupled_model", forbidden)
    with pytest.raises(ScenarioError, match=r"covers 0 to 10 m, but the run needs -1 to 26"):
        simulate(scenario=_measured(tmp_path, 0.0, 10.0))
    with pytest.raises(ScenarioError, match=r"time_step_s = 0.5 s is too long"):
        simulate(scenario=_sprung(), time_step_s=0.5, output_rate_hz=1.0)
    # the file problems of load_scenario, for Python callers too
    (tmp_path / "folder").mkdir()
    with pytest.raises(ScenarioError, match="is a folder, not a scenario file"):
        load_scenario(tmp_path / "folder")
    with pytest.raises(ScenarioError, match="does not exist"):
        load_scenario(tmp_path / "nope.toml")
    (tmp_path / "l1.toml").write_bytes(b'name = "caf\xe9"\n')
    with pytest.raises(ScenarioError, match=r"l1.toml:1:12: byte 0xe9 is not UTF-8"):
        load_scenario(tmp_path / "l1.toml")


def test_a_run_on_the_approach_is_a_note_and_one_past_the_bridge_an_error():
    # the sprung mass 10 m before the bridge for 0.1 s at 25 m/s: its front (1 m ahead of the
    # contact) ends at -10 + 1 + 2.5 = -6.5 m, on rigid ground: allowed (wheel-defect runs)
    sc = _sprung(duration_s=0.1).replace(**{"vehicle.start_m": -10.0})
    (note,) = check_runnable(sc).notes
    assert "reaches s = -6.5 m by the end of the run" in note
    with pytest.raises(ScenarioError, match=r"past the bridge end at 25 m at t = 0"):
        check_runnable(sc.replace(**{"vehicle.start_m": 25.0}))


def test_a_fixed_explicit_step_is_checked_on_a_modal_table(tmp_path):
    # The sprung mass's beam (25 m, EI = 3.5e10 x 1.3901 N m^2, 18358 kg/m, undamped) as a
    # modal table, RK3 at a fixed 1 ms. f_n = n^2 f_1, f_1 = (pi / L)^2 sqrt(EI / m) / (2 pi)
    # (Fryba 1999 eq 1.13) = 4.0915 Hz: mode 9 at 331.4 Hz has w h = 2.08, past RK3's
    # stability limit sqrt(3) on the imaginary axis (Hairer & Wanner, Solving ODEs II,
    # sec. IV.2), mode 8 (261.9 Hz, w h = 1.645) is inside it.
    from bridges.modal_model import save_modal_table, simply_supported_beam

    ei, m, span = 3.5e10 * 1.3901, 18358.0, 25.0
    beam = simply_supported_beam(
        spans_m=[span],
        youngs_modulus_Pa=3.5e10,
        second_moment_m4=1.3901,
        mass_per_length_kg_per_m=m,
        n_modes=9,
        damping_ratio=0.0,
    )
    save_modal_table(beam, tmp_path / "beam9.npz", s_grid_m=np.linspace(0.0, span, 201))
    sc = _sprung(integrator="runge_kutta3", fixed_step=True, time_step_s=1e-3).replace(
        **{"bridge.kind": "modal_table", "bridge.table": str(tmp_path / "beam9.npz")}
    )
    f9 = 81 * (np.pi / span) ** 2 * np.sqrt(ei / m) / (2 * np.pi)
    assert 2 * np.pi * f9 * 1e-3 > np.sqrt(3.0)
    with pytest.raises(ScenarioError) as err:
        check_runnable(sc.replace(**{"bridge.n_modes": 9}))
    msg = str(err.value)
    assert "simulation.time_step_s = 0.001 s" in msg and "runge_kutta3" in msg
    assert "bridge mode 9 " in msg and f"{f9:.4g} Hz" in msg
    # the eight modes inside the limit run
    assert 2 * np.pi * f9 * (64 / 81) * 1e-3 < np.sqrt(3.0)
    assert check_runnable(sc.replace(**{"bridge.n_modes": 8})).n_modes == 8


def _forbid_builds(monkeypatch):
    """Any build of the coupled model or of a Diagram fails the test."""

    def forbidden(*args, **kwargs):
        raise AssertionError("a Drake system was built before the check")

    monkeypatch.setattr(vbi.simulate, "build_coupled_model", forbidden)
    monkeypatch.setattr(vbi.diagram, "DiagramBuilder", forbidden)


def test_validate_and_run_refuse_the_same_scenarios_before_any_build(tmp_path, monkeypatch, capsys):
    # two checks that ran only after the build (issue 22): Newmark (the fused system's
    # integrator) on a kind that is not linear, and a [sensors] column the run does not log
    _forbid_builds(monkeypatch)
    cases = {
        "exponential": (
            {
                "simulation": {"integrator": "newmark"},
                "vehicle": {"kind": "moving_force", "loads_N": [1e5]},
            },
            r"simulation.integrator = 'newmark' integrates a linear vehicle.*"
            r"vehicle.kind = 'moving_force' needs a Drake integrator",
        ),
        "sensors": (
            {
                "simulation": {"integrator": "radau3"},
                "vehicle": {"kind": "sprung_mass", "speed_kmh": 90.0},
                "sensors": {"gain": {"bridge_span1_midspan_acceleration": 2.0}},
            },
            r"sensors.gain.bridge_span1_midspan_acceleration: unknown column.*did you "
            r"mean 'bridge_span1_midspan_acceleration_mps2'",
        ),
    }
    for name, (table, message) in cases.items():
        table = {"bridge": {"spans_m": [25.0], "n_modes": 5}, **table}
        with pytest.raises(ScenarioError, match=message):
            simulate(scenario=scenario_from_dict(table))
        path = tmp_path / f"{name}.toml"
        path.write_text(_toml(table))
        assert main(["validate", str(path)]) != 0
        err = capsys.readouterr().err
        assert re.search(message, err), err
        assert "Traceback" not in err


def _toml(table: dict) -> str:
    lines = []
    for section, keys in table.items():
        flat = {k: v for k, v in keys.items() if not isinstance(v, dict)}
        lines.append(f"[{section}]")
        lines += [f"{k} = {json.dumps(v)}" for k, v in flat.items()]
        for k, v in keys.items():
            if isinstance(v, dict):
                lines.append(f"[{section}.{k}]")
                lines += [f"{json.dumps(a)} = {json.dumps(b)}" for a, b in v.items()]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize(
    "example, changes",
    [
        ("sprung_mass", {"bridge.n_modes": 10}),  # smooth track: no irregularity column
        ("bogie_us5", {}),  # a PSD profile under two axles
        ("moving_force", {}),
        (  # a strain fibre: strain and moment columns (EI of the analytic beam)
            "sprung_mass",
            {
                "bridge.n_modes": 10,
                "bridge.sensors_m": {"mid": 12.5},
                "bridge.strain_fibre_m": {"mid": -1.0},
            },
        ),
        (
            "bogie_us5",  # a wheel defect gives the irregularity columns on a smooth track
            {
                "irregularity.kind": "none",
                "contact.wheel_out_of_round": [{"wheel": "axle2", "order": 2, "amplitude_m": 1e-4}],
                "bridge.sensors_m": {"quarter": 6.25},
            },
        ),
    ],
)
def test_the_plan_lists_the_columns_the_built_model_logs(example, changes):
    sc = load_scenario(EXAMPLES / f"{example}.toml").replace(**changes)
    plan = check_runnable(sc)
    model = build_coupled_model(sc)
    assert plan.columns == tuple(c for p in model.logged.values() for c in p.columns)


@pytest.mark.parametrize(
    ("example", "column"),
    [
        # a multibody kind (its plant built alone) on a library FE line (sensors from its mesh)
        ("bogie3d_mixed_line", "vehicle_bogie_z_m"),
        # the two-car train on the straight CMS line, with a sensor of the scenario's own
        ("sms_straight_empty_40kmh", "bridge_quarter_lateral_acceleration_mps2"),
    ],
)
def test_a_multibody_kind_on_a_library_line_has_its_sensor_columns_checked_before_the_build(
    example, column, monkeypatch
):
    # issue 22: the [sensors] columns of multibody kinds and library lines were checked only
    # after the build (the CMS reduction and the Diagram); a misspelt one is now refused first
    sc = load_scenario(EXAMPLES / f"{example}.toml").replace(
        **{"bridge.sensors_m": {"quarter": 6.25}, "sensors.gain": {column: 1.1}}
    )
    plan = check_runnable(sc)
    assert column in plan.columns
    _forbid_builds(monkeypatch)
    with pytest.raises(ScenarioError, match=rf"sensors.gain.{column}x: unknown column.*did you"):
        check_runnable(sc.replace(**{"sensors.gain": {column + "x": 1.1}}))


def test_the_plan_of_a_multibody_kind_lists_the_columns_its_built_model_logs():
    # the columns from the plant built alone equal those of the coupled model, bridge first
    sc = load_scenario(EXAMPLES / "bogie3d_mixed_line.toml").replace(
        **{"sensors.gain": {"bridge_span2_midspan_displacement_m": 1.1}, "bridge.n_modes": 10}
    )
    plan = check_runnable(sc)
    model = build_coupled_model(sc)
    assert plan.columns == tuple(c for p in model.logged.values() for c in p.columns)

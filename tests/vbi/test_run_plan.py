"""One resolved run (issue 22 item 1): the vehicle is prepared once per run, the validation pass
runs once, every check runs before any Drake system is built, and ``vbi validate`` and
``vbi run`` refuse the same scenarios with the same message (item 7)."""

import dataclasses
import math
import pickle

import numpy as np
import pytest

import vbi.diagram
import vbi.simulate
import vbi.validation
from vbi import kinds
from vbi.cli import main
from vbi.config import ScenarioError
from vbi.diagram import build_coupled_model
from vbi.run_plan import resolve_run
from vbi.scenario import load_scenario
from vbi.simulate import simulate

_BRIDGE = "[bridge]\nspans_m = [25.0]\nn_modes = 5\n"
_SPRUNG = '[vehicle]\nkind = "sprung_mass"\nspeed_kmh = 90.0\n'
_RADAU = '[simulation]\nintegrator = "radau3"\n'

#: scenarios every check of the plan refuses, with a part of the message: each key the checks
#: of vbi.validation name (integrator, sensors, stability, steps, vehicle start, bridge sensors,
#: profile extent, a 3D vehicle's alignment, accuracy)
BAD = {
    "newmark_on_moving_force": (
        '[simulation]\nintegrator = "newmark"\n'
        + _BRIDGE
        + '[vehicle]\nkind = "moving_force"\nloads_N = [1e5]\n',
        "vehicle.kind = 'moving_force' needs a Drake integrator",
    ),
    "unknown_sensor_column": (
        _RADAU + _BRIDGE + _SPRUNG + '[sensors.gain]\n"bridge_span1_midspan_accel" = 2.0\n',
        "sensors.gain.bridge_span1_midspan_accel: unknown column",
    ),
    "unstable_explicit_step": (
        '[simulation]\nintegrator = "runge_kutta3"\ntime_step_s = 1e-3\n'
        "[bridge]\nspans_m = [25.0]\nn_modes = 20\n" + _SPRUNG,
        "is unstable for bridge mode 9",
    ),
    "too_few_steps": (
        '[simulation]\nintegrator = "radau3"\ntime_step_s = 0.5\noutput_rate_hz = 1.0\n'
        + _BRIDGE
        + _SPRUNG,
        "simulation.time_step_s = 0.5 s is too long",
    ),
    "vehicle_past_the_bridge": (
        _RADAU + _BRIDGE + _SPRUNG + "start_m = 30.0\n",
        "past the bridge end at 25 m",
    ),
    "bridge_sensor_off_the_bridge": (
        _RADAU + "[bridge]\nspans_m = [25.0]\nn_modes = 5\nsensors_m = {far = 40.0}\n" + _SPRUNG,
        "bridge.sensors_m.far = 40 m is off the bridge",
    ),
    "short_measured_profile": (
        _RADAU + _BRIDGE + _SPRUNG + '[irregularity]\nkind = "measured"\nfile = "p.csv"\n',
        "covers 0 to 10 m, but the run needs -1 to 26 m",
    ),
    "alignment_shorter_than_the_run": (  # a 3D vehicle: runge_kutta3 at its default step
        '[vehicle]\nkind = "bogie_3d"\n[[track.segments]]\ntype = "straight"\nlength_m = 1.0\n',
        "track.segments: the alignment is 1 m long",
    ),
    "loose_accuracy": (
        '[simulation]\nintegrator = "radau3"\nfixed_step = false\naccuracy = 0.5\n'
        + _BRIDGE
        + _SPRUNG,
        "simulation.accuracy = 0.5 is too loose",
    ),
}


def _forbid_builds(monkeypatch) -> None:
    """A Diagram builder or a modal bridge made anywhere fails the test."""

    def forbidden(*args, **kwargs):
        raise AssertionError("a Drake system was built before every check had run")

    monkeypatch.setattr(vbi.diagram, "DiagramBuilder", forbidden)
    monkeypatch.setattr(vbi.diagram, "ModalBridge", forbidden)


@pytest.mark.parametrize("name", sorted(BAD))
def test_a_failing_check_builds_nothing_and_validate_and_run_agree(
    name, tmp_path, monkeypatch, capsys
):
    text, message = BAD[name]
    (tmp_path / "p.csv").write_text(
        "distance_m,elevation_m\n" + "".join(f"{x:g},0.0\n" for x in range(11))
    )
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    _forbid_builds(monkeypatch)
    with pytest.raises(ScenarioError) as err:
        simulate(scenario=load_scenario(path))
    assert message in str(err.value)
    assert main(["validate", str(path)]) == 2
    validate = capsys.readouterr()
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--quiet", "--no-figures"]) == 2
    run = capsys.readouterr()
    # one line, the same from both commands and from simulate; no output folder
    assert validate.err == run.err == f"vbi: scenario error: {err.value}\n"
    assert not out.exists()


def test_one_vbi_run_prepares_the_vehicle_once_and_checks_once(tmp_path, monkeypatch):
    kind = kinds.get_kind("sprung_mass")
    prepared, checked = [], []

    def counting_prepare(params, vehicle):
        prepared.append(vehicle)
        return kind.prepare(params, vehicle)

    def counting_check(scenario):
        checked.append(scenario)
        return check(scenario)

    check = vbi.validation.check_runnable
    monkeypatch.setitem(
        kinds._REGISTRY, kind.name, dataclasses.replace(kind, prepare=counting_prepare)
    )
    monkeypatch.setattr(vbi.validation, "check_runnable", counting_check)
    monkeypatch.setattr(vbi.simulate, "check_runnable", counting_check)
    argv = ["run", "sprung_mass", "--out", str(tmp_path / "o"), "--quiet", "--no-figures"]
    argv += ["--set", "simulation.duration_s=0.05", "--set", "bridge.n_modes=10"]
    assert main(argv) == 0
    assert len(prepared) == 1  # was 5 (scenario, replace, validation twice, assembly)
    assert len(checked) == 1  # was 2 (cli, simulate.run)
    # a change of the [vehicle] table prepares the new vehicle, once
    sc = load_scenario(vbi.cli.EXAMPLES_DIR / "sprung_mass.toml")
    assert len(prepared) == 2
    faster = sc.replace(**{"vehicle.speed_kmh": 120.0})
    assert len(prepared) == 3
    plan = check(faster)
    build_coupled_model(plan)
    assert len(prepared) == 3 and plan.prepared is resolve_run(faster).prepared
    # the prepared vehicle is no part of the scenario's value: not pickled, not compared
    copy = pickle.loads(pickle.dumps(faster))
    assert copy == faster and "_prepared_vehicle" not in vars(copy)


def test_a_model_from_its_plan_is_the_model_from_its_scenario():
    sc = load_scenario(vbi.cli.EXAMPLES_DIR / "bogie_us5.toml").replace(
        **{"simulation.duration_s": 0.2}
    )
    plan = vbi.validation.check_runnable(sc)
    a, b = build_coupled_model(plan), build_coupled_model(sc)
    assert a.plan is plan and b.plan is None
    assert a.duration_s == b.duration_s == plan.duration_s == 0.2
    # the bogie's irregularity from 2.5 m behind the front axle at t = 0 (start -5 m) to 1 m
    # ahead of it at the end: -7.5 to -5 + 11.11 x 0.2 + 1 m
    lo, hi = plan.profile_extent_m
    assert lo == -7.5 and math.isclose(hi, -5.0 + 40 / 3.6 * 0.2 + 1.0, rel_tol=1e-15)
    s = np.linspace(lo, hi, 7)
    assert np.array_equal(
        a.irregularity.vertical(s, 0 * s)[0], b.irregularity.vertical(s, 0 * s)[0]
    )
    assert [p.columns for p in a.logged.values()] == [p.columns for p in b.logged.values()]

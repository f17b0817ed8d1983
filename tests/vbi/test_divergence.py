"""Divergence messages name the physical place (issue 10): the bridge mode with its number and
frequency, or the vehicle body and direction, besides the state; no internal text leaks."""

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from bridges.modal_model import simply_supported_beam
from vbi.cli import main
from vbi.config import ScenarioError
from vbi.diagram import build_coupled_model
from vbi.scenario import load_scenario
from vbi.simulate import SimulationDiverged, _integrate, simulate
from vbi.state_info import describe_state
from vbi.validation import check_runnable

EXAMPLES = Path(__file__).resolve().parents[2] / "vbi" / "examples"


def test_explicit_rk3_diverges_in_a_mode_beyond_its_stability_bound():
    # RK3 with 30 modes of the VBI-2D beam at a fixed 2 ms: the stiff modes are unstable.
    sc = load_scenario(EXAMPLES / "sprung_mass.toml").replace(
        **{
            "bridge.n_modes": 30,
            "simulation.integrator": "runge_kutta3",
            "simulation.time_step_s": 2e-3,
            "simulation.output_rate_hz": 500.0,
        }
    )
    # the validation pass refuses the run before it starts (vbi.validation._check_stability);
    # the divergence monitor is what catches an instability it cannot foresee (a library
    # line's modes, a vehicle's own), so it is exercised here on the built model directly
    with pytest.raises(ScenarioError) as refused:
        check_runnable(sc)
    with pytest.raises(SimulationDiverged) as info:
        _integrate(build_coupled_model(sc), None)
    exc = info.value
    k = exc.mode
    assert exc.quantity in (f"bridge_q{k}", f"bridge_qdot{k}")
    # Fryba (1999) eq. 1.13: f_k = (k pi / L)^2 sqrt(EI / m) / (2 pi), L = 25 m
    b = sc.bridge
    f_k = (
        (k * math.pi / 25.0) ** 2
        * math.sqrt(b.youngs_modulus_Pa * b.second_moment_m4 / b.mass_per_length_kg_per_m)
        / (2 * math.pi)
    )
    assert exc.frequency_hz == pytest.approx(f_k, rel=1e-12)
    # RK3's stability interval on the imaginary axis is |omega h| <= sqrt(3) (Hairer & Wanner
    # II, sec. IV.2): the mode that blows up lies beyond it
    assert 2 * math.pi * exc.frequency_hz * 2e-3 > math.sqrt(3)
    msg = str(exc)
    assert f"bridge mode {k} (span 1 vertical bending {k}; {f_k:.4g} Hz" in msg
    assert "@@" not in msg and exc.time_s > 0
    # the mode that blew up is one the validation pass found unstable (it names the first)
    first = int(str(refused.value).split("unstable for bridge mode ")[1].split(" ")[0])
    assert first <= k


def test_a_tiny_limit_names_the_vehicle_body_at_the_start():
    # the initial state already exceeds a 1e-9 limit: the first state checked is the body's
    sc = load_scenario(EXAMPLES / "sprung_mass.toml").replace(
        **{"bridge.n_modes": 10, "simulation.divergence_limit": 1e-9}
    )
    with pytest.raises(SimulationDiverged) as info:
        simulate(scenario=sc)
    exc = info.value
    assert exc.time_s == 0.0 and exc.quantity == "vehicle_body_z"
    assert exc.body == "body" and exc.direction == "vertical (z)" and exc.mode is None
    assert "vertical (z) displacement of the body of the sprung_mass vehicle" in str(exc)
    assert "simulation.divergence_limit = 1e-09" in str(exc) and "@@" not in str(exc)
    # the body state is its displacement from the unstretched spring: the static sag, as the
    # vehicle starts at s = 0 over the support, where the beam does not deflect
    sag = 5750.0 * 9.81 / 1595e3
    assert exc.value == pytest.approx(-sag, rel=1e-12)


def _fake_model(kind="bogie_3d"):
    modal = simply_supported_beam(spans_m=[25.0], youngs_modulus_Pa=3.5e10,
                                  second_moment_m4=1.3901, mass_per_length_kg_per_m=18358.0,
                                  n_modes=3)  # fmt: skip
    sim = SimpleNamespace(integrator="radau3", fixed_step=True, time_step_s=1e-3)
    sc = SimpleNamespace(vehicle=SimpleNamespace(kind=kind), simulation=sim)
    return SimpleNamespace(modal_model=modal, scenario=sc), modal


def test_state_names_of_every_part_are_described():
    model, modal = _fake_model()
    info = describe_state(model, "bridge_qdot2")
    assert info.mode == 2 and info.frequency_hz == modal.frequencies_hz[1]
    # omega_2 h = 2 pi f_2 h at the 1 ms step
    omega_h = 2 * np.pi * modal.frequencies_hz[1] * 1e-3
    assert f"2 pi f dt = {omega_h:.3g}" in info.description
    assert info.description.startswith("modal velocity of bridge mode 2 (span 1 vertical")
    info = describe_state(model, "bogie_plant:bogie_z_v")
    assert info.description == "vertical (z) velocity of the bogie of the bogie_3d vehicle"
    info = describe_state(model, "train_plant:car1_body_roll_w")
    assert (info.body, info.direction) == ("car1_body", "roll")
    assert info.description == "roll angular velocity of the car1 body of the bogie_3d vehicle"
    info = describe_state(model, "train_plant:car1_front_hanger_front_left_pin_q")
    assert info.description.startswith("angle of the joint car1 front hanger front left pin")
    info = describe_state(model, "vehicle_frame_pitch_rate")
    assert info.description == "pitch angular velocity of the frame of the bogie_3d vehicle"
    assert describe_state(model, "something_else").description == "something_else"


def test_cli_divergence_is_one_line_with_the_place(tmp_path, capfd):
    # in-process through the command's main, standard error read at the file descriptor (what
    # the terminal gets); test_cli.py runs the command itself (python -m vbi.cli) on an error
    code = main(
        ["run", "sprung_mass", "--out", str(tmp_path / "o")]
        + ["--set", "simulation.divergence_limit=1e-9", "--set", "bridge.n_modes=10"]
    )
    err = capfd.readouterr().err
    assert code == 1
    assert "Traceback" not in err and "@@" not in err
    assert "diverged at t = 0 s: vehicle_body_z" in err
    assert "the vertical (z) displacement of the body" in err
    assert not (tmp_path / "o").exists()  # no output folder for a failed run

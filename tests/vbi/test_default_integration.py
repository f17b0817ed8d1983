"""Defaults that run (issue 22 item 5): a scenario naming only a vehicle kind runs with the
integrator of its family and a step its bridge's modes allow, the same run as with those
defaults written out; ``vbi keys`` shows them."""

import math
import re

import numpy as np
import pytest

from vbi.cli import main
from vbi.run_plan import analytic_modal, default_time_step
from vbi.scenario import Scenario, scenario_from_dict
from vbi.simulate import simulate
from vbi.validation import check_runnable

# the default bridge: one 25 m span, EI = 3.5e10 x 1.3901 N m^2, 18358 kg/m, 20 modes, undamped;
# f_n = n^2 f_1, f_1 = (pi / L)^2 sqrt(EI / m) / (2 pi) = 4.0915 Hz (Fryba 1999 eq 1.13)
F1 = (math.pi / 25.0) ** 2 * math.sqrt(3.5e10 * 1.3901 / 18358.0) / (2 * math.pi)


@pytest.mark.parametrize(
    "n_modes, step",
    [
        # runge_kutta3 is stable for an undamped mode while 2 pi f h <= sqrt(3) (its stability
        # polynomial on the imaginary axis: Hairer & Wanner, Solving ODEs II, sec. IV.2):
        (5, 1e-3),  # mode 5, 102 Hz: h <= 2.69 ms
        (10, 5e-4),  # mode 10, 409 Hz: h <= 0.674 ms
        (20, 1e-4),  # mode 20, 1637 Hz: h <= 0.168 ms, 0.2 ms is past it
    ],
)
def test_the_default_explicit_step_is_the_longest_stable_one_of_the_series(n_modes, step):
    sc = Scenario().replace(**{"bridge.n_modes": n_modes})
    limit = math.sqrt(3.0) / (2 * math.pi * n_modes**2 * F1)
    # the next longer step of the series is past the limit (1 ms: the longest, the cap)
    assert step <= limit < {5e-4: 1e-3, 1e-4: 2e-4}.get(step, math.inf)
    assert default_time_step("runge_kutta3", True, analytic_modal(sc, True)) == step
    # an implicit or exponential integrator, or an error-controlled run: 1 ms
    assert default_time_step("radau3", True, analytic_modal(sc, True)) == 1e-3
    assert default_time_step("exponential_rk4", True, analytic_modal(sc, True)) == 1e-3
    assert default_time_step("runge_kutta3", False, analytic_modal(sc, True)) == 1e-3


FAMILIES = {
    # family: (the [vehicle] table, duration [s], the defaults written out)
    "linear": ({"kind": "sprung_mass"}, 0.2, ("exponential_rk4", 1e-3)),
    "moving_force": ({"kind": "moving_force", "loads_N": [1e5]}, 0.2, ("exponential_rk4", 1e-3)),
    "multibody": ({"kind": "bogie_3d"}, 0.03, ("runge_kutta3", 1e-4)),
}


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_a_scenario_naming_only_its_vehicle_runs_as_with_its_defaults_written_out(family):
    vehicle, duration, (integrator, step) = FAMILIES[family]
    bare = scenario_from_dict({"vehicle": vehicle, "simulation": {"duration_s": duration}})
    assert bare.simulation.integrator is None and bare.simulation.time_step_s is None
    plan = check_runnable(bare)  # refused before (runge_kutta3 at 1 ms on 20 modes)
    assert (plan.integrator, plan.time_step_s) == (integrator, step)
    explicit = bare.replace(**{"simulation.integrator": integrator, "simulation.time_step_s": step})
    a, b = simulate(scenario=bare), simulate(scenario=explicit)
    assert a.scenario == b.scenario == explicit  # the run records its resolved defaults
    assert a.stats["integrator"] == integrator and a.stats["time_step_s"] == step
    assert a.data.shape == b.data.shape and np.array_equal(a.data.to_numpy(), b.data.to_numpy())
    assert a.summary == b.summary


def test_validate_runs_a_bare_scenario_and_keys_shows_the_defaults(tmp_path, capsys):
    path = tmp_path / "bare.toml"
    path.write_text('[vehicle]\nkind = "bogie_3d"\n')
    assert main(["validate", str(path)]) == 0
    out = capsys.readouterr().out
    assert re.search(r"steps of 0\.0001 s; samples: \d+; integrator: runge_kutta3", out), out
    assert main(["keys"]) == 0
    out = capsys.readouterr().out
    assert "defaults of integrator and time_step_s by vehicle.kind" in out
    for kind, default in (
        ("sprung_mass", "'exponential_rk4' at 0.001 s"),
        ("moving_force", "'exponential_rk4' at 0.001 s"),
        ("bogie_3d", "'runge_kutta3' at 0.0001 s"),
    ):
        assert re.search(rf"^ +{kind} +{default}$", out, re.M), kind

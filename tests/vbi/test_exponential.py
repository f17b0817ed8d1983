"""Krogstad's exponential RK4 (``simulation.integrator = "exponential_rk4"``): the modal part
exact, the vehicle explicit.

References: the matrix functions ``phi_k`` of a harmonic oscillator in closed form
(``phi_1(hL) = (1/h) int_0^h e^{tL} dt``); free vibration of an undamped or damped mode
(``q0 cos(omega t)``, and ``e^{-zeta omega t}(cos omega_d t + zeta / sqrt(1 - zeta^2)
sin omega_d t) q0``); the order of convergence (4, Krogstad 2005) is tested with Drake's
integrators in test_integrators.py, the 100-mode sprung mass against its independent
reference in test_moving_loads.py.
"""

from pathlib import Path

import numpy as np
import pytest

from vbi.config import ScenarioError
from vbi.diagram import build_coupled_model
from vbi.exponential import ExponentialStepper, phi_functions
from vbi.scenario import load_scenario, scenario_from_dict
from vbi.simulate import SimulationDiverged, simulate

EXAMPLES = Path(__file__).resolve().parents[2] / "vbi" / "examples"


def test_phi_functions_of_an_oscillator_and_a_free_coordinate():
    h = 1e-3
    omega = np.array([0.0, 25.7, 2.57e5])  # free DOF, 4 Hz and 41 kHz beam modes
    e, p1, p2, p3 = phi_functions(omega, np.zeros(3), h)
    # free coordinate x'' = a: e^{hL} = [[1, h], [0, 1]], phi_k = I/k! + hL/(k+1)!
    np.testing.assert_allclose(e[0], [[1.0, h], [0.0, 1.0]], rtol=1e-15)
    np.testing.assert_allclose(p1[0], [[1.0, h / 2], [0.0, 1.0]], rtol=1e-15)
    np.testing.assert_allclose(p2[0], [[1 / 2, h / 6], [0.0, 1 / 2]], rtol=1e-14)
    np.testing.assert_allclose(p3[0], [[1 / 6, h / 24], [0.0, 1 / 6]], rtol=1e-14)
    for i in (1, 2):
        w = omega[i]
        c, s = np.cos(w * h), np.sin(w * h)
        # undamped oscillator: rotation; phi_1 its time average over the step
        exact_e = np.array([[c, s / w], [-w * s, c]])
        exact_p1 = np.array([[s / (w * h), (1 - c) / (w**2 * h)], [-(1 - c) / h, s / (w * h)]])
        # measured: 2e-16 (4 Hz) and 6e-14 (41 kHz, w h = 257 rad: nine squarings)
        for got, want in ((e[i], exact_e), (p1[i], exact_p1)):
            assert np.max(np.abs(got - want)) <= 2e-13 * np.max(np.abs(want))


def _off_bridge_stepper(zeta: float):
    """The 100-mode sprung mass parked 10 m before the beam: the contact sees no mode
    (every shape is zero there), so each mode vibrates freely."""
    sc = load_scenario(EXAMPLES / "sprung_mass.toml").replace(
        **{"vehicle.start_m": -10.0, "vehicle.speed_kmh": 1e-3, "bridge.damping_ratio": zeta}
    )
    model = build_coupled_model(sc)
    return model, ExponentialStepper(model.bridge, sc.vehicle.speed_mps)


@pytest.mark.parametrize("zeta", [0.0, 0.05])
def test_free_modes_are_integrated_exactly_at_any_frequency(zeta):
    # all 100 modes (4 Hz to 41 kHz) displaced by 1 mm, 1000 steps of 1 ms: the modal part
    # is exact, so neither the 41 kHz mode (257 rad per step) is damped nor any mode shifted
    # in phase (radau3 at this step damps the 41 kHz mode to nothing in one step)
    model, stepper = _off_bridge_stepper(zeta)
    n, nm = model.vehicle_model.n_dofs, model.modal_model.n_modes
    x0 = np.zeros(2 * (n + nm))
    x0[n : n + nm] = 1e-3
    x0[0] = -5750.0 * 9.81 / 1595e3  # the mass at rest on its spring on rigid ground
    states = stepper.advance(0.0, x0, n_samples=10, steps_per_sample=100, h=1e-3)
    t = 1.0
    w = model.modal_model.omegas
    wd = w * np.sqrt(1 - zeta**2)
    exact = (
        1e-3
        * np.exp(-zeta * w * t)
        * (np.cos(wd * t) + zeta / np.sqrt(1 - zeta**2) * np.sin(wd * t))
    )
    q = states[-1, n : n + nm]
    # measured: 7.6e-14 m of 1 mm undamped, 2.8e-15 m damped (the rounding of 1000 steps)
    assert np.max(np.abs(q - exact)) < 2.5e-13
    # the vehicle stays at rest in its static position (no contact with any mode)
    assert states[-1, 0] == pytest.approx(x0[0], rel=1e-12)


def test_step_is_shortened_to_fill_the_output_period():
    # 0.7 ms does not divide the 1 ms output period: two steps of 0.5 ms per sample; the
    # logged samples are those of a Drake integrator
    sc = load_scenario(EXAMPLES / "sprung_mass.toml").replace(
        **{"simulation.duration_s": 0.05, "bridge.n_modes": 10}
    )
    exp = simulate(scenario=sc, integrator="exponential_rk4", time_step_s=7e-4)
    assert exp.stats["time_step_s"] == pytest.approx(5e-4, rel=1e-12)
    assert exp.stats["steps"] == 100 and exp.stats["derivative_evaluations"] == 400
    rk = simulate(scenario=sc, integrator="runge_kutta3", time_step_s=5e-4)
    np.testing.assert_array_equal(exp.data.index, rk.data.index)
    assert list(exp.data.columns) == list(rk.data.columns)


def test_newmark_is_for_linear_vehicles_only():
    # exponential_rk4 runs the moving force exactly (tests/vbi/test_moving_force_route.py);
    # Newmark's contact iteration needs the fused linear vehicle
    sc = load_scenario(EXAMPLES / "moving_force.toml").replace(
        **{"simulation.integrator": "newmark"}
    )
    with pytest.raises(ScenarioError, match="newmark.*moving_force"):
        simulate(scenario=sc)


def test_divergence_of_the_explicit_part_names_time_and_quantity(monkeypatch):
    # a 1e12 N/m tyre under a 500 kg wheel: omega = 4.5e4 rad/s, 45 rad per 1 ms step, far
    # outside the explicit part's stability region (|h omega| < 2.8); bilateral, so that
    # lift-off does not bound the growth. The validation pass refuses it (the contact check,
    # tests/vbi/test_contact_stability.py); bypassed here, the run's divergence monitor
    # (what catches a growth the check does not foresee) names the time and the quantity
    import vbi.validation
    from vbi.config import ScenarioError

    sc = scenario_from_dict(
        {
            "simulation": {"integrator": "exponential_rk4", "time_step_s": 1e-3},
            "contact": {"no_tension": False},
            "bridge": {"spans_m": [25.0], "n_modes": 5},
            "vehicle": {
                "kind": "quarter_car",
                "speed_kmh": 50.0,
                "parameters": {"tyre_stiffness_N_per_m": 1e12},
            },
        }
    )
    with pytest.raises(ScenarioError, match="is unstable for the contact 'wheel'"):
        simulate(scenario=sc)
    monkeypatch.setattr(vbi.validation, "_check_contact_stability", lambda *a, **k: None)
    with pytest.raises(SimulationDiverged) as info:
        simulate(scenario=sc)
    assert 0.0 < info.value.time_s < 0.1
    assert info.value.quantity.startswith("vehicle_")


def test_lift_off_with_exponential_rk4(tmp_path):
    # the quarter car of test_runs leaves the surface behind a 30 mm bump at 100 km/h: at
    # 0.5 ms, 5 times RK3's step, exponential_rk4 gives zero force in the air, the airborne
    # samples of RK3 at 0.1 ms, and the contact force history within 2.6e-6 of its peak
    # (measured; RK3 at 0.1 ms is itself within 1.3e-7 of RK5 at 10 us)
    from test_runs import _bump_scenario

    sc = _bump_scenario(tmp_path, no_tension=True)
    ref = simulate(scenario=sc, integrator="runge_kutta3", time_step_s=1e-4).data
    got = simulate(scenario=sc, integrator="exponential_rk4", time_step_s=5e-4).data
    force, status = got["contact_wheel_force_N"], got["contact_wheel_in_contact"]
    assert (status == 0).sum() > 5
    np.testing.assert_array_equal(status, ref["contact_wheel_in_contact"])
    assert np.all(force[status == 0] == 0.0)
    peak = ref["contact_wheel_force_N"].abs().max()
    assert np.max(np.abs(force - ref["contact_wheel_force_N"])) < 8e-6 * peak

"""The exact route of moving forces (``simulation.integrator = "exponential_rk4"`` on
``vehicle.kind = "moving_force"``, :mod:`vbi.moving_force_route`).

References: Fryba (1999) eq. 1.29 (undamped series solution of a moving force on a simply
supported beam); the damped multi-span case against the same modal equations written here and
integrated by scipy's DOP853 at tight tolerance (another integrator family, its own shapes and
positions); the outputs against the Drake ports of the same system at the same states.
"""

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from test_moving_loads import M_V, G, L, fryba_midspan

from vbi.config import ScenarioError
from vbi.diagram import build_coupled_model
from vbi.scenario import load_scenario, scenario_from_dict
from vbi.simulate import simulate
from vbi.validation import check_runnable

EXAMPLES = Path(__file__).resolve().parents[2] / "vbi" / "examples"


def test_exact_route_matches_fryba_series_to_modal_truncation():
    scenario = load_scenario(EXAMPLES / "moving_force.toml").replace(
        **{"simulation.integrator": "exponential_rk4"}
    )
    result = simulate(scenario=scenario)
    t = result.data.index.to_numpy()
    w = result.data["bridge_span1_midspan_displacement_m"].to_numpy()
    # the series to the model's 100 modes: what remains is the time discretisation
    ref = fryba_midspan(t, P=M_V * G, n_terms=100)
    err = np.max(np.abs(w - ref)) / np.max(np.abs(ref))
    print(f"exact route vs Fryba: {err:.3e} of the peak")
    assert t[-1] == pytest.approx(L / 25.0)
    # radau3 at 1 ms leaves 4.9e-5 against 400 terms (test_moving_loads); the exact route at
    # 1 ms (modes up to 41 kHz, omega h = 260): measured 2.8e-10 of the peak; 3x
    assert err < 1e-9


# a damped three-span line, two axles entering at the far end (direction -1), strain gauges
SPANS, EI, MU, ZETA, N_PER_SPAN = (4.0, 5.0, 4.0), 2.1e11 * 8e-4, 270.0, 0.02, 4
LOADS, OFFSETS, SPEED, START = (6.0e4, 4.0e4), (0.0, 2.5), 20.0, -1.0
SENSORS = {"a": 2.0, "b": 6.5, "c": 11.0}


def _scenario(integrator: str, **extra) -> dict:
    return {
        "simulation": {
            "integrator": integrator,
            "time_step_s": 1.0 / 1024,
            "output_rate_hz": 1024.0,
            "duration_s": 0.8,
            **extra,
        },
        "bridge": {
            "kind": "simply_supported",
            "spans_m": list(SPANS),
            "youngs_modulus_Pa": 2.1e11,
            "second_moment_m4": 8e-4,
            "mass_per_length_kg_per_m": MU,
            "n_modes": N_PER_SPAN * len(SPANS),
            "damping_ratio": ZETA,
            "sensors_m": SENSORS,
            "strain_fibre_m": {"a": -0.3, "b": -0.3},
        },
        "vehicle": {
            "kind": "moving_force",
            "speed_kmh": SPEED * 3.6,
            "start_m": START,
            "direction": -1,
            "loads_N": list(LOADS),
            "offsets_m": list(OFFSETS),
        },
    }


def _reference(t: np.ndarray) -> dict[str, np.ndarray]:
    """The spans' sine modes written here: ``phi = sin(j pi x / l)`` on each span, zero
    elsewhere, the axles at ``s = L_total - (start - a + v t)``, DOP853 from rest."""
    starts = np.concatenate([[0.0], np.cumsum(SPANS)[:-1]])
    total = float(np.sum(SPANS))
    # the lowest N_PER_SPAN * len(SPANS) frequencies of all spans' sine modes
    span = np.repeat(np.arange(len(SPANS)), 3 * N_PER_SPAN)
    j = np.tile(np.arange(1, 3 * N_PER_SPAN + 1), len(SPANS))
    lengths = np.asarray(SPANS)[span]
    k = j * np.pi / lengths
    keep = np.argsort(k**2, kind="stable")[: N_PER_SPAN * len(SPANS)]
    span, lengths, k = span[keep], lengths[keep], k[keep]
    w = k**2 * np.sqrt(EI / MU)
    m = MU * lengths / 2

    def shapes(x: np.ndarray) -> np.ndarray:
        local = x[..., None] - starts[span]
        on = (local >= 0) & (local <= lengths)
        return np.where(on, np.sin(k * np.clip(local, 0, lengths)), 0.0)

    def curvature(x: np.ndarray) -> np.ndarray:
        local = x[..., None] - starts[span]
        on = (local >= 0) & (local <= lengths)
        return np.where(on, -(k**2) * np.sin(k * np.clip(local, 0, lengths)), 0.0)

    def positions(tt):
        return total - (START - np.asarray(OFFSETS) + SPEED * tt)

    def rhs(tt, y):
        q, qd = y[: k.size], y[k.size :]
        f = -np.asarray(LOADS) @ shapes(positions(tt))
        return np.concatenate([qd, f / m - w**2 * q - 2 * ZETA * w * qd])

    sol = solve_ivp(
        rhs, (0, t[-1]), np.zeros(2 * k.size), method="DOP853", t_eval=t, rtol=1e-11, atol=1e-15
    )
    q = sol.y[: k.size].T
    x = np.array(list(SENSORS.values()))
    return {
        "disp": q @ shapes(x).T,
        "strain": 0.3 * (q @ curvature(x[:2]).T),  # -z w'' at z = -0.3 m
    }


def test_exact_route_matches_an_independent_damped_multispan_reference_at_fourth_order():
    errors = []
    for h in (1.0 / 1024, 1.0 / 2048):
        table = _scenario("exponential_rk4", static_equilibrium=False, time_step_s=h)
        data = simulate(scenario=scenario_from_dict(table)).data
        ref = _reference(data.index.to_numpy())
        disp = data[[f"bridge_{k}_displacement_m" for k in SENSORS]].to_numpy()
        strain = data[["bridge_a_strain", "bridge_b_strain"]].to_numpy()
        e_w = np.max(np.abs(disp - ref["disp"])) / np.max(np.abs(ref["disp"]))
        e_s = np.max(np.abs(strain - ref["strain"])) / np.max(np.abs(ref["strain"]))
        errors.append((e_w, e_s))
    print(f"exact route vs DOP853 (displacement, strain) at 1/1024 and 1/2048 s: {errors}")
    # axles cross six support points off the step grid; the cut steps keep fourth order
    # (without the cuts: 1.2e-4 and 4.5e-4, second order). Measured at 1/1024 s 6.3e-9 and
    # 1.44e-7 of the peak; 3x
    assert errors[0][0] < 2e-8
    assert errors[0][1] < 4.5e-7
    # order: measured ratios 16.2 (displacement) and 24.1 (strain) per halving, 2^4 = 16
    assert errors[0][0] / errors[1][0] > 12.0
    assert errors[0][1] / errors[1][1] > 12.0


def test_exact_route_agrees_with_radau3_at_a_fine_step_with_the_static_correction():
    # same scenario with the static correction and a load spread, both routes; radau3 at 1/8192
    # s resolves the 16 modes (highest 1.9 kHz: 2 pi f h = 1.5)
    extra = {"bridge.static_correction": True, "track.load_spread_m": 0.6}
    exact = simulate(scenario=scenario_from_dict(_scenario("exponential_rk4")).replace(**extra))
    drake = simulate(
        scenario=scenario_from_dict(_scenario("radau3", time_step_s=1.0 / 8192)).replace(**extra)
    )
    cols = ["bridge_a_strain", "bridge_b_strain", "bridge_c_displacement_m"]
    a, b = exact.data[cols].to_numpy(), drake.data[cols].to_numpy()
    err = np.max(np.abs(a - b), axis=0) / np.max(np.abs(b), axis=0)
    print(f"exact route vs radau3 at 1/8192 s: {err}")
    # radau3's own error at h = 1/8192 s: measured 6.0e-8 / 1.4e-8 / 2.0e-7 of the peak; 3x
    assert np.all(err < 6e-7)
    assert exact.stats["steps"] == 819  # 0.8 s at 1/1024 s, one step per sample


def test_output_values_equal_the_drake_ports():
    scenario = scenario_from_dict(_scenario("exponential_rk4")).replace(
        **{"bridge.static_correction": True, "track.load_spread_m": 0.6}
    )
    model = build_coupled_model(check_runnable(scenario))
    bridge, loads = model.bridge, model.vehicle
    context = model.diagram.CreateDefaultContext()
    rng = np.random.default_rng(3)
    n = bridge.n_modes
    x = rng.normal(size=2 * n) * 1e-4
    t = 0.31
    context.SetTime(t)
    bridge.GetMyMutableContextFromRoot(context).get_mutable_continuous_state_vector().SetFromVector(
        x
    )
    sub = bridge.GetMyContextFromRoot(context)
    s, s_dot = loads.points(np.array([t]))
    force = -loads.loads[None, :]
    values = bridge.output_values(x[None, :n], x[None, n:], s, s_dot, force)
    for name, value in values.items():
        port = bridge.GetOutputPort(name).Eval(sub)
        np.testing.assert_allclose(value[0], port, rtol=1e-12, atol=1e-14 * np.abs(port).max())


def test_newmark_on_moving_forces_is_refused_by_key():
    with pytest.raises(ScenarioError, match="simulation.integrator = 'newmark'"):
        check_runnable(scenario_from_dict(_scenario("newmark")))

"""Axle-load groups and direction of travel of the moving force (issue 20 items 4 and 5).

References
----------
Static response of a linear structure: superposition (the response to loads f_i P_i is
sum_i f_i P_i w(x; a_i), w the deflection influence line of a simply supported span, from the
elastic curve of a point load: any structural-analysis text, e.g. Hibbeler, Structural
Analysis, ch. 6). Direction of travel: the mirror image x -> L - x of a bridge, its sensors and
the load path is the same structure under the same loads, so the responses are equal.
"""

from __future__ import annotations

import numpy as np
import pytest

from vbi.cli import main
from vbi.config import ScenarioError
from vbi.diagram import build_coupled_model
from vbi.overrides import apply_overrides
from vbi.scenario import scenario_from_dict
from vbi.simulate import simulate, static_equilibrium

SPAN, E, I, MU = 4.17, 2.1e11, 8.05e-4, 270.0
EI = E * I
LOADS = [46597.5, 46597.5, 71490.4, 71490.4]
OFFSETS = [0.0, 2.5, 5.125, 7.675]
GROUPS = {"light_car": [0, 1], "heavy_car": [2, 3]}


def _deflection_line(x: float, a: np.ndarray) -> np.ndarray:
    """Deflection at ``x`` [m per N, upward] of a downward unit load at ``a`` on one span."""
    a = np.asarray(a, dtype=float)
    b = SPAN - a
    left = a * (SPAN - x) * (2 * SPAN * x - x * x - a * a)
    right = b * x * (SPAN**2 - b * b - x * x)
    w = -np.where(a <= x, left, right) / (6 * SPAN * EI)
    return np.where((a < 0) | (a > SPAN), 0.0, w)


def _scenario(vehicle: dict, **bridge) -> dict:
    return {
        "simulation": {"integrator": "radau3", "time_step_s": 1e-3, "duration_s": 0.01},
        "bridge": {
            "kind": "simply_supported",
            "spans_m": [SPAN],
            "youngs_modulus_Pa": E,
            "second_moment_m4": I,
            "mass_per_length_kg_per_m": MU,
            "n_modes": 60,
            "sensors_m": {"gauge": 1.085},
            **bridge,
        },
        "vehicle": {
            "kind": "moving_force",
            "speed_kmh": 75.0,
            "start_m": 6.0,
            "loads_N": LOADS,
            "offsets_m": OFFSETS,
            "axle_groups": GROUPS,
            **vehicle,
        },
    }


def _static(data: dict) -> float:
    model = build_coupled_model(scenario_from_dict(data))
    context = model.diagram.CreateDefaultContext()
    static_equilibrium(model, context)
    port = model.logged["bridge_displacement"]
    value = port.port.Eval(port.port.get_system().GetMyContextFromRoot(context))
    return float(value[port.columns.index("bridge_gauge_displacement_m")])


def test_group_load_factor_scales_the_static_response_exactly():
    base = _static(_scenario({}))
    heavy = _static(_scenario({"group_load_factors": {"heavy_car": 1.08}}))
    both = _static(_scenario({"group_load_factors": {"heavy_car": 1.08, "light_car": 0.9}}))
    double = _static(_scenario({"group_load_factors": {"heavy_car": 2.0}}))
    # the axles on the span at 6 m: positions 6 - offsets
    a = 6.0 - np.array(OFFSETS)
    w = np.array(LOADS) * _deflection_line(1.085, a)
    closed = {
        "base": w.sum(),
        "heavy": w[:2].sum() + 1.08 * w[2:].sum(),
        "both": 0.9 * w[:2].sum() + 1.08 * w[2:].sum(),
    }
    errors = {
        "base": abs(base / closed["base"] - 1),
        "heavy": abs(heavy / closed["heavy"] - 1),
        "both": abs(both / closed["both"] - 1),
    }
    print("static deflection against the closed form:", {k: f"{v:.1e}" for k, v in errors.items()})
    # measured 9.1e-9 .. 1.3e-8 (60 modes: the deflection's truncation); 3x
    assert max(errors.values()) < 4e-8
    # linearity: the heavy car's share from the factor-2 run, then any factor exactly
    heavy_share = double - base
    linear = abs(heavy - (base + 0.08 * heavy_share)) / abs(heavy)
    print(f"superposition of the heavy car's share: {linear:.1e}")
    # measured 1.1e-16 under OPENBLAS_CORETYPE Prescott, Haswell and Zen (round-off of a
    # linear solve); bound 1e-14
    assert linear < 1e-14


def test_group_factor_reachable_by_set_and_named_in_errors():
    scenario = scenario_from_dict(_scenario({}))
    changed = apply_overrides(scenario, {"vehicle.group_load_factors.heavy_car": 1.1})
    assert changed.vehicle.group_load_factors == {"heavy_car": 1.1}
    model = build_coupled_model(changed)
    assert np.array_equal(model.vehicle.loads, np.array(LOADS) * [1, 1, 1.1, 1.1])
    bad = {
        "vehicle.axle_groups.heavy_car = \\[2, 3, 4\\]: axle 4 is out of range": {
            "axle_groups": {"light_car": [0, 1], "heavy_car": [2, 3, 4]}
        },
        "vehicle.axle_groups.heavy_car = \\[1, 2, 3\\]: axle 1 is already in group 'light_car'": {
            "axle_groups": {"light_car": [0, 1], "heavy_car": [1, 2, 3]}
        },
        "vehicle.group_load_factors.locomotive = 1.2: no such group": {
            "group_load_factors": {"locomotive": 1.2}
        },
        "vehicle.group_load_factors.heavy_car = 0.0 is out of range": {
            "group_load_factors": {"heavy_car": 0.0}
        },
        "vehicle.axle_groups.light_car\\[0\\] = -1 is out of range": {
            "axle_groups": {"light_car": [-1]}
        },
        "vehicle.direction = 0 is not allowed: use 1": {"direction": 0},
    }
    for message, vehicle in bad.items():
        with pytest.raises(ScenarioError, match=message):
            scenario_from_dict(_scenario(vehicle))
    # the linear kinds do not read the groups or the direction yet: refused by name
    sprung = {"kind": "sprung_mass", "speed_kmh": 75.0}
    for key, val in (("direction", -1), ("axle_groups", {"a": [0]})):
        data = _scenario({})
        data["vehicle"] = {**sprung, key: val}
        with pytest.raises(ScenarioError, match=f"vehicle.{key} = .* does not apply to"):
            scenario_from_dict(data)


def _run(vehicle: dict, spans: list[float], sensors: dict[str, float], spread: float) -> dict:
    data = _scenario(vehicle, spans_m=spans, sensors_m=sensors, n_modes=40, damping_ratio=0.02)
    data["vehicle"].pop("axle_groups")
    data["simulation"]["duration_s"] = 0.5
    data["track"] = {"load_spread_m": spread}
    return simulate(scenario=scenario_from_dict(data)).data


@pytest.mark.parametrize("spread", [0.0, 0.4])
def test_direction_minus_one_equals_the_hand_mirrored_run(spread):
    """A train entering at the far end of an asymmetric two-span bridge (4.17 + 3.0 m, sensors
    off mid-span, unequal axle loads), dynamic at 75 km/h, against the same train with
    direction 1 on the mirrored bridge (spans reversed, sensors at L - x): equal."""
    spans, length = [SPAN, 3.0], SPAN + 3.0
    sensors = {"a": 1.085, "b": 5.9}
    train = {"start_m": -2.0, "loads_N": [46597.5, 71490.4, 60000.0, 52000.0]}
    backwards = _run({**train, "direction": -1}, spans, sensors, spread)
    mirrored = _run(train, spans[::-1], {k: length - x for k, x in sensors.items()}, spread)
    for k in ("a", "b"):
        col = f"bridge_{k}_displacement_m"
        ref = mirrored[col].to_numpy()
        err = np.max(np.abs(backwards[col].to_numpy() - ref)) / np.max(np.abs(ref))
        print(f"spread {spread}: sensor {k} peak {np.max(np.abs(ref)):.3e} m, difference {err:.1e}")
        # measured 8.8e-16 .. 1.5e-15 of the peak under OPENBLAS_CORETYPE Prescott, Haswell
        # and Zen (round-off: the mirrored sines differ in sign and rounding); bound 1e-14
        assert err < 1e-14
    pos_b = backwards["contact_axle1_position_m"].to_numpy()
    pos_m = mirrored["contact_axle1_position_m"].to_numpy()
    assert pos_b[0] == pytest.approx(length + 2.0)  # start_m: 2 m before the far end
    assert np.max(np.abs(pos_b - (length - pos_m))) < 1e-12
    assert np.all(backwards["contact_axle2_position_m"] > backwards["contact_axle1_position_m"])


def test_vbi_keys_lists_the_new_keys(capsys):
    assert main(["keys"]) == 0
    out = capsys.readouterr().out
    for key in ("direction", "axle_groups", "group_load_factors", "load_spread_m"):
        assert f"  {key} " in out
    assert "one of 1, -1" in out

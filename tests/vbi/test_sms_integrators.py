"""Issue 5 item 5: the headline suspended-monorail scenario (two cars, R = 100 m, normal load,
30 km/h) run with a fixed-step explicit integrator (RK3) and an implicit one (radau3, an
L-stable Radau IIA of another family and twice the step) agrees; symplectic (semi-explicit)
Euler, one derivative per step, converges to them at first order."""

from pathlib import Path

import numpy as np
import pytest

from vbi.scenario import load_scenario
from vbi.simulate import simulate

EXAMPLES = Path(__file__).resolve().parents[2] / "vbi" / "examples"
#: peak -> (tolerance of radau3 at 4 ms against RK3 at 2 ms, tolerance of symplectic Euler at
#: 2 ms against RK3 at 0.5 ms), about 3x what each achieves (measured 2026-12-16: radau3
#: 2.7e-6, 5.9e-7, 5.1e-5, 7.1e-5, 1.7e-5, 1.8e-3; Euler 3.6e-5, 7.4e-5, 4.8e-4, 1.3e-3,
#: 1.3e-4, 2.9e-3)
PEAKS = {
    "bridge_midspan_min_displacement_m": (1e-5, 1.1e-4),
    "driving_tyre_max_radial_force_N": (2e-6, 2.2e-4),
    "driving_tyre_max_radial_force_amplitude_N": (1.5e-4, 1.5e-3),
    "guide_tyre_max_radial_force_N": (2.1e-4, 4e-3),
    "car_body_floor_max_abs_lateral_acceleration_mps2": (5e-5, 4e-4),
    "car_body_floor_max_abs_vertical_acceleration_mps2": (5.5e-3, 9e-3),
}


@pytest.fixture(scope="module")
def runs():
    sc = load_scenario(EXAMPLES / "sms_curve_r100_normal_30kmh.toml").replace(**{
        "bridge.n_modes": 20, "simulation.duration_s": 1.0, "simulation.output_rate_hz": 250.0,
    })  # fmt: skip
    cases = {
        "rk3_2ms": ("runge_kutta3", 2e-3),
        "radau3_4ms": ("radau3", 4e-3),
        "rk3_0.5ms": ("runge_kutta3", 5e-4),
        "euler_2ms": ("semi_explicit_euler", 2e-3),
        "euler_1ms": ("semi_explicit_euler", 1e-3),
    }
    return {k: simulate(scenario=sc, integrator=i, time_step_s=h) for k, (i, h) in cases.items()}


def _fz(result):
    return result.data[[c for c in result.data.columns if c.endswith("_Fz_N")]].to_numpy()


def test_explicit_and_implicit_agree_on_the_headline_case(runs):
    explicit, implicit = runs["rk3_2ms"], runs["radau3_4ms"]
    for key, (rel, _) in PEAKS.items():
        print(f"{key}: RK3 {explicit.summary[key]:.6g}, radau3 {implicit.summary[key]:.6g}")
        assert implicit.summary[key] == pytest.approx(explicit.summary[key], rel=rel)
    # whole histories, not only peaks (measured 7.2e-5 of the largest force; 3x)
    a, b = _fz(explicit), _fz(implicit)
    assert np.max(np.abs(a - b)) < 2.5e-4 * np.max(np.abs(a))


def test_symplectic_euler_converges_at_first_order(runs):
    # Error of the tyre-force histories against RK3 at 0.5 ms: halving the step halves it
    # (first order: measured ratio 2.03, 2026-12-16), at 2 ms it is 1.5e-3 of the largest
    # force; RK3 at 2 ms is far closer (2.5e-5, 0.017 of Euler's; not its third order: at
    # 1 ms it is 2.3e-5: a floor that does not fall with the step, cause not traced). Bounds 3x.
    ref = _fz(runs["rk3_0.5ms"])
    scale = np.max(np.abs(ref))
    err = {k: np.max(np.abs(_fz(runs[k]) - ref)) / scale for k in ("euler_2ms", "euler_1ms")}
    err_rk3 = np.max(np.abs(_fz(runs["rk3_2ms"]) - ref)) / scale
    ratio = err["euler_2ms"] / err["euler_1ms"]
    print(f"tyre-force history error: Euler 2 ms {err['euler_2ms']:.2e}, 1 ms "
          f"{err['euler_1ms']:.2e} (ratio {ratio:.2f}); RK3 2 ms {err_rk3:.2e}")  # fmt: skip
    assert 1.9 < ratio < 2.1
    assert err["euler_2ms"] < 4.5e-3
    assert err_rk3 < 0.05 * err["euler_2ms"]
    for key, (_, rel) in PEAKS.items():
        assert runs["euler_2ms"].summary[key] == pytest.approx(
            runs["rk3_0.5ms"].summary[key], rel=rel
        ), key

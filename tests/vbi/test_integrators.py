"""Observed convergence order of Drake's fixed-step integrators, and implicit/explicit agreement.

The expected orders are written here from the literature (``ORDER``), not read from the
package's own table, so that a wrong entry there cannot make the test agree with itself.
Reference for the orders: Hairer, Norsett & Wanner, *Solving ODEs I* (explicit Euler 1, RK2 2,
RK3 3, RK5 5; symplectic/semi-explicit Euler 1), Hairer & Wanner, *Solving ODEs II*
(implicit Euler 1, 2-stage Radau IIA 3) and Krogstad, J. Comput. Phys. 203 (2005) (the
exponential RK4 of vbi.exponential, 4).
"""

from pathlib import Path

import numpy as np
import pytest

from vbi.scenario import load_scenario
from vbi.simulate import simulate

EXAMPLES = Path(__file__).resolve().parents[2] / "vbi" / "examples"
MID = "bridge_span1_midspan_displacement_m"
ACC = "vehicle_body_z_acceleration_mps2"
VEL = "bridge_span1_midspan_velocity_mps"


def smooth_case():
    """The VBI-2D sprung mass with 4 modes over 0.4 s: smooth forcing (the contact enters at
    s = 0 where every mode shape vanishes), highest mode 65 Hz."""
    sc = load_scenario(EXAMPLES / "sprung_mass.toml")
    return sc.replace(
        **{
            "bridge.n_modes": 4,
            "simulation.duration_s": 0.4,
            "simulation.output_rate_hz": 250.0,
            "simulation.fixed_step": True,
        }
    )


@pytest.fixture(scope="module")
def reference():
    # RK5 at 1/32 ms: its error is about 3e-10 x 8^-5 = 1e-14 of the peak (RK5 at 0.25 ms
    # measured 3.0e-10), far below the finest error of every method checked (1.0e-10,
    # exponential RK4)
    sc = smooth_case()
    r = simulate(scenario=sc, integrator="runge_kutta5", time_step_s=1e-3 / 32)
    return r.data


def history_error(data, ref, columns=(MID, VEL, ACC)) -> float:
    """Max-norm error of the mid-span deflection, the mid-span velocity and the vehicle
    acceleration histories, each relative to its reference peak. The velocity matters: the
    positions of semi-explicit (symplectic) Euler coincide with leapfrog's and are 2nd order,
    its velocities are 1st order."""
    return max(np.max(np.abs(data[c] - ref[c])) / np.max(np.abs(ref[c])) for c in columns)


#: Classical order of each Drake integrator, from the literature:
ORDER = {
    # Krogstad's exponential RK4 (vbi.exponential): order 4 (S. Krogstad, Generalized integrating
    # factor methods for stiff PDEs, J. Comput. Phys. 203 (2005) 72-88)
    "exponential_rk4": 4,
    # symplectic (semi-explicit) Euler: order 1 (Hairer, Lubich & Wanner, *Geometric Numerical
    # Integration*, 2nd ed., 2006, sec. I.1.2; Drake's SemiExplicitEulerIntegrator
    # documentation: "first-order")
    "semi_explicit_euler": 1,
    # explicit two-stage Runge-Kutta (Heun, explicit trapezoid): order 2 (Hairer, Norsett &
    # Wanner, *Solving ODEs I*, 2nd ed., 1993, sec. II.1; Drake RungeKutta2Integrator)
    "runge_kutta2": 2,
    # Kutta's three-stage method: order 3 (Hairer, Norsett & Wanner I, sec. II.1; Drake
    # RungeKutta3Integrator)
    "runge_kutta3": 3,
    # Dormand-Prince RK5(4): order 5 (Dormand & Prince, J. Comput. Appl. Math. 6, 1980;
    # Hairer, Norsett & Wanner I, sec. II.5; Drake RungeKutta5Integrator)
    "runge_kutta5": 5,
    # backward Euler: order 1 (Hairer & Wanner, *Solving ODEs II*, 2nd ed., 1996, sec. IV.3;
    # Drake ImplicitEulerIntegrator: "first-order")
    "implicit_euler": 1,
    # two-stage Radau IIA: order 2s - 1 = 3 (Hairer & Wanner II, sec. IV.5; Drake
    # RadauIntegrator<T, 2>)
    "radau3": 3,
}
#: Finest pair, measured 2026-12-16: semi_explicit_euler 0.990, runge_kutta2 2.002,
#: runge_kutta3 2.989, runge_kutta5 5.002, implicit_euler 0.990, radau3 2.998: all within
#: 0.011 of the classical order. The tolerance is 0.05 (3x the largest deviation, rounded up).
ORDER_TOL = 0.05

STEPS = {  # steps in the asymptotic range of each method, halved three times
    "semi_explicit_euler": 1e-3 / 4,
    "runge_kutta2": 1e-3,
    "runge_kutta3": 2e-3,
    "runge_kutta5": 2e-3,
    "implicit_euler": 1e-3 / 8,
    "radau3": 2e-3,
    # Krogstad's exponential RK4 (vbi.exponential): steps that divide the 4 ms output period
    "exponential_rk4": 4e-3,
}
#: Simulated time [s] of the order check. Implicit Euler needs steps down to 1/64 ms to be in
#: its asymptotic range and Drake's implicit Euler does two Newton solves per step: over the
#: first 0.1 s of the same run (the reference is the same trajectory, cut there) the check
#: takes about 10 s instead of 40 s. Measured orders 0.918 / 0.958 over 0.4 s, 0.981 / 0.990
#: over 0.1 s (last two pairs).
DURATION = {"implicit_euler": 0.1}


@pytest.mark.parametrize("integrator", list(STEPS))
def test_observed_order(integrator, reference):
    duration = DURATION.get(integrator, 0.4)
    sc = smooth_case().replace(**{"simulation.duration_s": duration})
    ref = reference.loc[reference.index <= duration + 1e-9]
    h0 = STEPS[integrator]
    errors = []
    for k in range(4):
        r = simulate(scenario=sc, integrator=integrator, time_step_s=h0 / 2**k)
        np.testing.assert_array_equal(r.data.index, ref.index)
        errors.append(history_error(r.data, ref))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    print(f"{integrator}: errors {np.array(errors)}, observed orders {orders}")
    # the observed order of the finest pair of steps against the classical one
    assert abs(orders[-1] - ORDER[integrator]) < ORDER_TOL
    assert np.all(np.diff(errors) < 0)


def test_implicit_and_explicit_agree():
    """radau3 (implicit, L-stable) and runge_kutta5 (explicit) on the sprung mass with 20 modes
    (highest 1.6 kHz, inside RK5's stability region at 0.1 ms)."""
    sc = load_scenario(EXAMPLES / "sprung_mass.toml").replace(**{"bridge.n_modes": 20})
    explicit = simulate(scenario=sc, integrator="runge_kutta5", time_step_s=1e-4)
    implicit = simulate(scenario=sc, integrator="radau3", time_step_s=1e-3)
    # the physical outputs: deflection and vehicle acceleration (radau3 at 1 ms damps the
    # kHz modes that show in the deck velocity, as an L-stable method should)
    err = history_error(implicit.data, explicit.data, (MID, ACC))
    print(f"radau3 (1 ms) vs runge_kutta5 (0.1 ms): max history error {err:.2e} of peak")
    # measured 2026-12-16: history 2.57e-4 of the peak, peaks 2.1e-5 (deflection) and 4.2e-5
    # (acceleration), error-controlled radau3 2.57e-4; tolerances 3x
    assert err < 8e-4
    for key, rel in (
        ("bridge_midspan_min_displacement_m", 6e-5),
        ("vehicle_max_abs_acceleration_mps2", 1.5e-4),
    ):
        assert implicit.summary[key] == pytest.approx(explicit.summary[key], rel=rel)
    # error-controlled radau3 agrees as well
    controlled = simulate(
        scenario=sc, integrator="radau3", fixed_step=False, accuracy=1e-6, time_step_s=1e-2
    )
    assert history_error(controlled.data, explicit.data, (MID, ACC)) < 8e-4

"""Seed 004's indicators (vbi.seed004_indicators) against closed forms."""

import math

import numpy as np
import pytest

from vbi.seed004_indicators import (
    accuracy_deviation,
    deviation_curve,
    fit_deviation,
    fitted_step_limit,
    largest_step_within,
    newmark_accuracy_deviation,
    second_difference,
    sine_accuracy_deviation,
    stability_deviation,
)


def test_second_difference_of_a_quadratic_is_exact_and_the_deviation_vanishes():
    # x = 3 t^2 - t + 0.2: D2 x = 6 exactly (Taylor: the 3-point rule's error is h^2 x''''/12)
    dt = 1e-3
    t = np.arange(200) * dt
    x = 3.0 * t**2 - t + 0.2
    d2 = second_difference(x, dt)
    # measured 6.2e-11 (x ~ 0.1 m over dt^2 = 1e-6 s^2: eps x / dt^2); 3x
    np.testing.assert_allclose(d2, 6.0, rtol=0, atol=2e-10)
    assert abs(accuracy_deviation(np.full_like(t, 6.0), x, dt)) < 3e-11  # measured 1.0e-11


@pytest.mark.parametrize("omega_dt", [0.05, 0.3, 1.0, 2.0])
def test_sine_deviation_is_the_closed_form_of_the_second_difference(omega_dt):
    # x = A sin(w t), a = -A w^2 sin(w t) exact, sampled at the crests (w dt divides pi / 2
    # when the phase is chosen so): D2 x = -(4 / dt^2) sin^2(w dt / 2) x, eta = 1 - sinc^2
    omega, amplitude = 2 * math.pi * 40.0, 2e-3
    dt = omega_dt / omega
    t = np.arange(int(20 * 2 * math.pi / omega_dt)) * dt
    phase = math.pi / 2  # a sample at t = 0 on a crest, then every 2 pi / (w dt) samples
    x = amplitude * np.sin(omega * t + phase)
    a = -(omega**2) * x
    eta = accuracy_deviation(a, x, dt)
    expected = sine_accuracy_deviation(omega, dt)
    # measured <= 2.0e-13 (round-off of the second difference, eps / (w dt)^2 at w dt = 0.05)
    assert eta == pytest.approx(expected, abs=6e-13)


def test_displacement_with_a_known_error_gives_that_deviation():
    # the displacement 7 % short of the exact one: its second difference 7 % short of a
    dt = 2e-4
    t = np.arange(5000) * dt
    x = 1e-3 * np.sin(2 * math.pi * 5.0 * t) + 1e-4 * np.sin(2 * math.pi * 13.0 * t)
    a = -((2 * math.pi * 5.0) ** 2) * 1e-3 * np.sin(2 * math.pi * 5.0 * t) - (
        (2 * math.pi * 13.0) ** 2
    ) * 1e-4 * np.sin(2 * math.pi * 13.0 * t)
    eta = accuracy_deviation(a, 0.93 * x, dt)
    # the 13 Hz part's own sinc^2 at w dt = 0.016 (about (w dt)^2 / 12 = 2.2e-5 of its
    # share): measured 0.07 + 1.02e-5; 3x
    assert eta == pytest.approx(0.07, abs=3e-5)
    # several channels: the maximum over all of them (wheelsets of a car)
    two = accuracy_deviation(
        np.column_stack([a, 0.5 * a]), np.column_stack([0.93 * x, 0.5 * x]), dt
    )
    assert two == pytest.approx(eta, abs=1e-12)


@pytest.mark.parametrize("omega_dt", [0.1, 0.5, 1.0, 3.0])
def test_newmark_average_acceleration_deviation_on_a_free_mode(omega_dt):
    # an undamped oscillator x'' = -w^2 x by Newmark's average acceleration rule (Newmark 1959;
    # eqs 34-35 of seed 004, gamma = 1/2, beta = 1/4), the acceleration logged as -w^2 x_k:
    # eta = (w dt)^2 / (4 + (w dt)^2), 20 % at w dt = 1
    omega = 2 * math.pi * 30.0
    h = omega_dt / omega
    n = 4000
    x, v = np.empty(n), 0.0
    x[0] = 1e-3
    a = -(omega**2) * x[0]
    s = 1.0 + 0.25 * h * h * omega**2
    for k in range(n - 1):
        xp = x[k] + h * v + 0.25 * h * h * a
        a1 = -(omega**2) * xp / s
        x[k + 1] = xp + 0.25 * h * h * a1
        v += 0.5 * h * (a + a1)
        a = a1
    eta = accuracy_deviation(-(omega**2) * x, x, h)
    # exact at every sample (the ratio D2 x / a is the same constant): measured <= 1.2e-14
    assert eta == pytest.approx(float(newmark_accuracy_deviation(omega, h)), abs=4e-14)
    if omega_dt == 1.0:
        assert eta == pytest.approx(0.2, abs=4e-14)


def test_stability_deviation_is_the_relative_change_against_the_reference():
    assert stability_deviation(8.0, 10.0) == pytest.approx(-0.2, abs=1e-15)
    np.testing.assert_allclose(stability_deviation(np.array([10.0, 12.5]), 10.0), [0.0, 0.25])
    with pytest.raises(ValueError, match="reference peak"):
        stability_deviation(1.0, 0.0)


def test_fit_recovers_the_papers_table_4_parameters_from_their_own_curve():
    # the paper's bogie (a, b, c) = (10.88, 217.19, -10.96) and rail (1864.13, 23.98,
    # -1863.80) sampled at the 300 km/h steps of Table 3: the fit gives back the curve
    steps = np.array([2.4e-3, 1.2e-3, 6e-4, 2.4e-4, 1.2e-4, 6e-5, 2.4e-5, 1.2e-5, 6e-6, 2.4e-6])
    for p in [(10.88, 217.19, -10.96), (1864.13, 23.98, -1863.80)]:
        eta = deviation_curve(steps, *p)
        fit = fit_deviation(steps, eta)
        # the curve (the rail's a and c nearly trade against each other, a b t being almost
        # linear over the steps): measured 1.8e-15 % (bogie), 2.3e-13 % (rail); the
        # parameters: 3.3e-15 and 2.7e-13 relative. The fit stops at its own tolerance
        # (scipy's ftol 1.5e-8), so the bounds are that, not 3x round-off
        np.testing.assert_allclose(deviation_curve(steps, *fit), eta, rtol=0, atol=1e-6)
        np.testing.assert_allclose(fit, p, rtol=1e-7)


def test_step_limits_of_the_papers_fits():
    # eq 36 = 20 % at ln((20 - c) / a) / b: the bogie of Table 4 at 4.8 ms (Table 5 states
    # "less than 4.0e-3 s"), the wheelset at 2.13 ms (2.0e-3 s); closed form here
    assert fitted_step_limit(10.88, 217.19, -10.96) == pytest.approx(
        math.log(30.96 / 10.88) / 217.19, rel=1e-12
    )
    assert fitted_step_limit(22.85, 300.59, -23.32) == pytest.approx(2.13e-3, abs=1e-5)
    assert fitted_step_limit(-1.0, 10.0, 0.0) == math.inf  # never reaches 20 %
    # largest computed step with it and every smaller one within 20 %
    steps = [1e-3, 2e-3, 4e-3, 8e-3]
    assert largest_step_within(steps, [0.01, 0.1, 0.25, 0.15]) == 2e-3
    assert largest_step_within(steps, [0.3, 0.1, 0.1, 0.1]) == 0.0


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="positive number of seconds"):
        second_difference(np.zeros(5), 0.0)
    with pytest.raises(ValueError, match="at least 3"):
        second_difference(np.zeros(2), 1e-3)
    with pytest.raises(ValueError, match="differ in shape"):
        accuracy_deviation(np.zeros(5), np.zeros(6), 1e-3)
    with pytest.raises(ValueError, match="3 or more"):
        fit_deviation([1e-3, 2e-3], [1.0, 2.0])

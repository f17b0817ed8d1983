"""Response spectra with wheel time lags (vbi.frequency.spectra): physics and exact identities."""

import math

import numpy as np
import pytest

from vbi.frequency.bands import psd_band_rms, third_octave_bands
from vbi.frequency.linear_system import frequency_response, rigid_track_model
from vbi.frequency.spectra import (
    band_variance_from_psd,
    response_csd,
    response_psd,
    rms_from_psd,
    temporal_psd,
    time_lags,
    welch_expectation,
    wheel_input_csd,
    wheel_response_psd,
)
from vbi.track.psd import band_variance, get_psd
from vehicles.linear_models import BogieParameters, bogie_4dof


def test_temporal_psd_keeps_the_band_variance():
    # S_r df = S dOmega (Jacobian 2 pi / V): the variance of a wavelength band is the same in
    # time and space. Reference: the catalogue's own Gauss-Legendre band integral.
    v = 12.5
    lam_min, lam_max = 1.0, 80.0
    f = np.geomspace(v / lam_max, v / lam_min, 4001)
    s_r = temporal_psd("fra_class_4", f, v, wavelength_min_m=lam_min, wavelength_max_m=lam_max)
    var_t = band_variance_from_psd(f, s_r, method="simpson")
    var_x = band_variance("fra_class_4", wavelength_min_m=lam_min, wavelength_max_m=lam_max)
    # measured 4e-9 relative (Simpson on 4001 log-spaced points)
    assert var_t == pytest.approx(var_x, rel=2e-8)


def test_temporal_psd_per_cycle_is_seed002_eq3():
    # Seed 002 eqs 2-3: f = n V, S(f) = S(n) / V with n in cycle/m; the catalogue's ISO 8608
    # entry is G_d(n) / (2 pi) per rad/m, so both routes give the same S_r.
    v = 20.0
    f = np.linspace(0.5, 20.0, 50)
    entry = get_psd("iso8608_c")
    gd0, n0 = entry.parameters["Gd_n0"], entry.parameters["n0"]
    by_cycle = temporal_psd(lambda n: gd0 * (n / n0) ** -2, f, v, per="cycle/m")
    by_catalogue = temporal_psd("iso8608_c", f, v)
    np.testing.assert_allclose(by_cycle, gd0 * (f / v / n0) ** -2 / v, rtol=1e-14)
    np.testing.assert_allclose(by_catalogue, by_cycle, rtol=1e-14)


def test_two_identical_wheels_give_the_cos_squared_filter():
    # |1 + exp(-i 2 pi f a / V)|^2 = 4 cos^2(pi f a / V) (bounce), |1 - ...|^2 = 4 sin^2 (pitch).
    a, v = 2.5, 10.0
    f = np.linspace(0.0, 20.0, 801)
    h = np.zeros((f.size, 2, 2), complex)
    h[:, 0] = [1.0, 1.0]
    h[:, 1] = [1.0, -1.0]
    s = wheel_response_psd(h, f, np.ones(f.size), [0.0, a], v)
    np.testing.assert_allclose(s[:, 0], 4.0 * np.cos(np.pi * f * a / v) ** 2, atol=1e-13)
    np.testing.assert_allclose(s[:, 1], 4.0 * np.sin(np.pi * f * a / v) ** 2, atol=1e-13)


def test_two_axle_pitch_vanishes_where_the_wheelbase_is_whole_wavelengths():
    # Issue 13: at f = k V / b (wheelbase b = k wavelengths) both axles see the same input, so
    # the symmetric bogie's pitch is not excited and its bounce is that of both axles in
    # phase: PSD 4 |H_1|^2 S_r, twice the amplitude of one axle alone.
    model = rigid_track_model(bogie_4dof(BogieParameters()))
    v = 12.5
    b = float(np.ptp(model.input_offsets_m))
    f = np.array([1.0, 2.0, 3.0]) * v / b
    h = frequency_response(model, f, outputs=["frame_z", "frame_pitch"], quantity="acceleration")
    s_r = np.ones(f.size)
    s = wheel_response_psd(h, f, s_r, model.input_offsets_m, v)
    one_axle = np.abs(h[:, 0, 0]) ** 2
    np.testing.assert_allclose(s[:, 0], 4.0 * one_axle, rtol=1e-12)
    assert np.all(s[:, 1] <= 1e-24 * np.abs(h[:, 1, 0]) ** 2)
    # midway, at half-wavelength spacing, the bounce cancels instead
    f_half = np.array([0.5, 1.5]) * v / b
    h = frequency_response(model, f_half, outputs=["frame_z"], quantity="acceleration")
    s = wheel_response_psd(h, f_half, np.ones(2), model.input_offsets_m, v)
    assert np.all(s[:, 0] <= 1e-24 * np.abs(h[:, 0, 0]) ** 2)


def test_fast_sum_equals_the_full_double_sum():
    # wheel_response_psd (lagged sums per rail) is algebraically the double sum
    # sum_jk H_j^* H_k S_jk of seed 002 eq 5.
    rng = np.random.default_rng(3)
    n_f, n_out, n_w = 40, 3, 6
    f = np.linspace(0.1, 15.0, n_f)
    h = rng.normal(size=(n_f, n_out, n_w)) + 1j * rng.normal(size=(n_f, n_out, n_w))
    s_r = rng.uniform(0.5, 2.0, n_f)
    offsets = np.array([0.0, 0.0, 2.5, 2.5, 14.0, 14.0])
    sides = np.array([0, 1, 0, 1, 0, 1])
    gamma = np.linspace(0.0, 1.0, n_f)
    csd = wheel_input_csd(f, s_r, offsets, 10.0, sides=sides, coherence=gamma)
    np.testing.assert_allclose(csd, np.conj(np.swapaxes(csd, 1, 2)), atol=1e-15)  # Hermitian
    full = response_psd(h, csd)
    fast = wheel_response_psd(h, f, s_r, offsets, 10.0, sides=sides, coherence=gamma)
    np.testing.assert_allclose(fast, full, rtol=1e-12)
    np.testing.assert_allclose(np.diagonal(response_csd(h, csd), axis1=1, axis2=2).real, full)


def test_independent_rails_halve_bounce_and_identical_rails_give_no_roll():
    # A left-right symmetric vehicle: bounce sees the mean of the rails (PSD S/2 for
    # independent rails, S for identical ones) and roll their difference (zero if identical).
    from vehicles.coach_seed002 import CoachParameters, coach_seed002_vertical

    model = rigid_track_model(coach_seed002_vertical(CoachParameters()))
    v = 12.5
    f = np.linspace(0.2, 12.0, 60)
    h = frequency_response(model, f, outputs=["body_z", "body_roll"], quantity="acceleration")
    args = (h, f, np.ones(f.size), model.input_offsets_m, v)
    same = wheel_response_psd(*args, sides=model.input_sides, coherence=1.0)
    indep = wheel_response_psd(*args, sides=model.input_sides, coherence=0.0)
    np.testing.assert_allclose(indep[:, 0], 0.5 * same[:, 0], rtol=1e-9)
    assert np.all(same[:, 1] <= 1e-12 * indep[:, 1].max())  # round-off: measured 1.3e-16
    assert np.all(indep[:, 1] > 0.0)


# measured on this grid: Simpson -2.7e-7, trapezoid 3.4e-5 (quadrature error only)
SIMPSON_TOL, TRAPEZOID_TOL = 1e-6, 1e-4


def test_sdof_white_noise_variance():
    # z'' + 2 zeta w z' + w^2 z = a(t), a white with two-sided PSD S0 per rad/s (Newland
    # 1993, eq. 7.31: E[z^2] = pi S0 / (2 zeta w^3), E[x^2] = int_-inf^inf S_x(w) dw). One-sided
    # in Hz the forcing PSD is G = 4 pi S0. The SDOF is a mass on a contact spring-damper
    # driven by r with r'' white (S_r = G / (2 pi f)^4); z = r - x is the contact deflection.
    from vbi.systems.linear_vehicle import LinearVehicleModel

    mass, fn, zeta = 1000.0, 2.0, 0.05
    wn = 2.0 * math.pi * fn
    vehicle = LinearVehicleModel(
        name="sdof",
        mass=np.array([[mass]]),
        damping=np.zeros((1, 1)),
        stiffness=np.zeros((1, 1)),
        dof_names=("z",),
        vertical_dofs=np.ones(1),
        contact_map=np.ones((1, 1)),
        contact_offsets_m=np.zeros(1),
        contact_names=("c",),
        contact_law={
            "law": "linear",
            "stiffness_N_per_m": mass * wn**2,
            "damping_Ns_per_m": 2.0 * zeta * wn * mass,
        },
    )
    model = rigid_track_model(vehicle)
    s0 = 1e-3
    g = 4.0 * math.pi * s0
    f = np.concatenate([np.geomspace(1e-3, 1.5, 400)[:-1], np.linspace(1.5, 2.5, 2001)[:-1]])
    f = np.concatenate([f, np.geomspace(2.5, 100.0, 600)])
    hx = frequency_response(model, f)[:, 0, 0]
    s_z = np.abs(1.0 - hx) ** 2 * g / (2.0 * math.pi * f) ** 4
    expected = math.pi * s0 / (2.0 * zeta * wn**3)
    below = g / wn**4 * f[0]  # [0, f[0]]: the receptance z/a is flat, 1 / wn^2
    simpson = rms_from_psd(f, s_z, method="simpson") ** 2 + below
    trapezoid = rms_from_psd(f, s_z) ** 2 + below
    assert simpson == pytest.approx(expected, rel=SIMPSON_TOL)
    assert trapezoid == pytest.approx(expected, rel=TRAPEZOID_TOL)


@pytest.mark.parametrize("n", [7, 8])
def test_simpson_is_exact_for_quadratics_on_uneven_grids(n):
    x = np.sort(np.random.default_rng(n).uniform(0.0, 3.0, n))
    y = 2.0 - x + 0.5 * x**2
    exact = lambda t: 2.0 * t - 0.5 * t**2 + t**3 / 6.0  # noqa: E731
    got = band_variance_from_psd(x, y, method="simpson")
    assert got == pytest.approx(exact(x[-1]) - exact(x[0]), rel=1e-13)
    # a band inside the grid: the PSD is interpolated linearly at the edges, so use a line
    got = band_variance_from_psd(x, 1.0 + x, f_min=x[1] + 0.01, f_max=x[-2] - 0.01)
    lo, hi = x[1] + 0.01, x[-2] - 0.01
    assert got == pytest.approx(hi - lo + 0.5 * (hi**2 - lo**2), rel=1e-13)


def test_psd_band_rms_adds_up_in_squares_and_third_octaves_tile():
    f = np.linspace(0.0, 100.0, 2001)
    s = np.stack([1.0 / (1.0 + f), np.exp(-f / 10.0)], axis=1)
    centres, edges = third_octave_bands(0.5, 80.0)
    # IEC 61260-1 base-10 bands: 1 Hz and 10 Hz are exact mid-band frequencies
    assert np.any(np.isclose(centres, 1.0)) and np.any(np.isclose(centres, 10.0))
    np.testing.assert_allclose(edges[1:] / edges[:-1], 10.0**0.1)
    rms = psd_band_rms(f, s, edges)
    total = band_variance_from_psd(f, s, f_min=edges[0], f_max=edges[-1])
    np.testing.assert_allclose(np.sum(rms**2, axis=0), total, rtol=1e-12)


def test_welch_expectation_of_white_noise_is_flat():
    # The window's spectral kernel integrates to 1 (Parseval), so a flat PSD is unbiased.
    fe, ex = welch_expectation(
        lambda nu: np.full(nu.shape, 3.0), fs_hz=100.0, nperseg=256, f_max_hz=50.0
    )
    inner = (fe > 2.0) & (fe < 45.0)
    np.testing.assert_allclose(ex[inner], 3.0, rtol=1e-3)


def test_time_lags_and_bad_input():
    np.testing.assert_allclose(time_lags([0.0, 2.896, 14.63], 12.5), [0.0, 0.23168, 1.1704])
    f = np.linspace(0.1, 1.0, 5)
    with pytest.raises(ValueError, match="speed_mps"):
        temporal_psd("fra_class_4", f, 0.0)
    with pytest.raises(ValueError, match="coherence"):
        wheel_input_csd(f, np.ones(5), [0.0, 1.0], 10.0, sides=[0, 1], coherence=1.5)
    with pytest.raises(ValueError, match="sides"):
        wheel_input_csd(f, np.ones(5), [0.0, 1.0], 10.0, sides=[0, 2])
    with pytest.raises(ValueError, match="not finite"):
        temporal_psd("fra_class_4", np.linspace(0.0, 1.0, 5), 10.0)
    with pytest.raises(ValueError, match="h must have shape"):
        wheel_response_psd(np.ones((5, 1, 3)), f, np.ones(5), [0.0, 1.0], 10.0)

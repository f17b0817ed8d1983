"""The Whittle form's statistics (vbi.loop.whittle, issue 21).

References: the exponential distribution of periodogram ordinates about the spectrum and its
Whittle likelihood (Whittle 1953; Percival and Walden 1993, ch. 6); the F(2, nu) ratio of an
ordinate to an expected spectrum estimated with nu degrees of freedom; the correlation of
Hann-tapered ordinates (the Fourier coefficients of w^2 = 3/8 - cos/2 + cos(2 .)/8); Euler's
constant as -E[log E] for E ~ Exp(1).
"""

import math

import numpy as np
import pytest
from scipy.optimize import least_squares, minimize_scalar
from scipy.signal import butter, lfilter

from vbi.loop.residual import noise_psd
from vbi.loop.whittle import (
    CLEAN_DEVIANCE,
    clean_deviance,
    deviance,
    deviance_residuals,
    ensemble_dof,
    tapered_periodogram,
    whittle_terms,
)


def test_signed_roots_square_to_the_deviance_and_are_smooth_at_one():
    u = np.array([0.01, 0.3, 0.9, 1.0, 1.1, 3.0, 20.0])
    for nu in (math.inf, 17.2, 4.0):
        r = deviance_residuals(u, 1.0, nu)
        assert np.allclose(r**2, deviance(u, 1.0, nu), rtol=1e-12, atol=1e-15)
        assert np.all(np.sign(r) == np.sign(u - 1.0))
        # slope at u = 1 from both sides: sqrt(nu / (nu + 2)) (1 for exponential ordinates);
        # the one-sided differences agree to O(h): measured 1e-6 apart at h = 1e-6
        h = 1e-6
        right = deviance_residuals(1.0 + h, 1.0, nu) / h
        left = -deviance_residuals(1.0 - h, 1.0, nu) / h
        slope = 1.0 if math.isinf(nu) else math.sqrt(nu / (nu + 2.0))
        assert right == pytest.approx(slope, rel=1e-5) and left == pytest.approx(slope, rel=1e-5)
    # the F(2, nu) deviance tends to the exponential 2 (u - 1 - log u)
    assert np.allclose(deviance(u, 1.0, 1e9), 2 * (u - 1 - np.log(u)), rtol=1e-6)


def test_clean_deviance_is_two_gamma_and_its_f_form_matches_samples():
    assert clean_deviance() == CLEAN_DEVIANCE == pytest.approx(2 * 0.5772156649015329, rel=1e-15)
    assert clean_deviance(1e7) == pytest.approx(CLEAN_DEVIANCE, rel=1e-6)
    rng = np.random.default_rng(3)
    for nu in (6.0, 17.2):
        u = rng.exponential(size=200_000) / (rng.chisquare(nu, 200_000) / nu)  # F(2, nu)
        d = deviance(u, 1.0, nu)
        # 4 standard errors of the sample mean (measured 0.3 and 0.6 of one)
        assert np.mean(d) == pytest.approx(clean_deviance(nu), abs=4 * np.std(d) / 447.2)


def test_hann_ordinates_correlate_as_the_taper_says_and_the_ensemble_dof_follows():
    # rho_1 = (1/2 / (3/4))^2 = 4/9, rho_2 = (1/8 / (3/4))^2 = 1/36 (w^2 coefficients)
    nu1 = ensemble_dof(1024, 1, 1)  # 3 bins: var = (3 + 4 rho_1 + 2 rho_2) / 9
    assert nu1 == pytest.approx(2.0 / ((3 + 16 / 9 + 2 / 36) / 9), rel=1e-9)
    assert ensemble_dof(1024, 1, 0) == pytest.approx(2.0, rel=1e-12)
    assert ensemble_dof(1024, 3, 2) == pytest.approx(3 * ensemble_dof(1024, 1, 2), rel=1e-12)


def test_least_squares_on_the_signed_roots_is_the_whittle_estimate_of_a_level():
    # exponential ordinates about a S0: the Whittle estimate of a is mean(I / S0) in closed
    # form (d/da sum (I/(a S0) + log(a S0)) = 0); scipy's least_squares on r_k(a) reaches it
    rng = np.random.default_rng(5)
    s0 = np.exp(np.linspace(0.0, -6.0, 400))
    i = 2.56 * s0 * rng.exponential(size=s0.size)
    sol = least_squares(
        lambda a: deviance_residuals(i, a[0] * s0),
        [1.0],
        bounds=(0.1, 10.0),
        xtol=1e-12,
        ftol=1e-12,
    )
    assert sol.x[0] == pytest.approx(np.mean(i / s0), rel=1e-6)


def _coloured(rng, n):
    """A resonant AR(2) series (a peak at 0.1 fs, about 10 % damped)."""
    return lfilter([1.0], [1.0, -1.6, 0.8], rng.standard_normal(n + 500))[500:]


def test_level_estimate_from_three_draws_is_unbiased_with_the_fisher_spread():
    # a record and K = 3 model draws of the same coloured process, 1500 samples at 200 Hz:
    # the level that minimises the F(2, nu) deviance has mean 0 (the exponential deviance is
    # biased by E[1/S_hat] = nu/(nu-2): +0.12 measured) and spread sqrt((nu + 4) / (nu M))
    # (nu = 11.2; measured over 300 draws: mean -0.0065 +- 0.0037, sd 0.063 against 0.060:
    # +5 %, the ensemble's smoothing correlates neighbouring S_hat; tolerance 20 %)
    rng = np.random.default_rng(1)
    est, predicted = [], []
    for _ in range(150):
        t = whittle_terms(
            _coloured(rng, 1500), [_coloured(rng, 1500) for _ in range(3)], 200.0, 0.0
        )

        def total(la, t=t):
            return float(np.sum(deviance(t.periodogram, t.expected * math.exp(la), t.dof)))

        est.append(minimize_scalar(total, bounds=(-2, 2), method="bounded").x)
        predicted.append(1.0 / math.sqrt(t.level_information))
    sd = float(np.std(est))
    assert abs(np.mean(est)) < 3 * sd / math.sqrt(len(est))
    assert sd == pytest.approx(np.mean(predicted), rel=0.2)


def test_white_noise_record_uses_the_band_above_its_noise_only():
    # a record of pure sensor noise has no ordinate whose smoothed periodogram is 3 times the
    # noise spectrum (10 of 499 with a threshold of 2); a low-passed signal has ordinates up to
    # its corner only
    rng = np.random.default_rng(2)
    fs, n, sigma = 200.0, 2000, 0.01
    noise = sigma * rng.standard_normal(n)
    t = whittle_terms(noise, [sigma * rng.standard_normal(n)], fs, sigma)
    assert t.n_ordinates <= 1  # measured 0 of 499 (chance: a 13-bin mean of nu ~ 14 above 3)
    b, a = butter(4, 5.0, fs=fs)  # 4th order low pass at 5 Hz: 80 dB down by 50 Hz
    sig = lfilter(b, a, rng.standard_normal(n)) + noise
    t = whittle_terms(sig, [sig], fs, sigma)
    f, i = tapered_periodogram(sig, fs)
    assert t.n_ordinates > 10 and np.all(t.frequency_hz < 20.0)
    assert np.all(np.round(np.diff(t.frequency_hz) / (f[1] - f[0])) % 2 == 0)  # every other
    assert np.all(t.noise == pytest.approx(noise_psd(sigma, fs, t.frequency_hz)))


def test_a_calibration_record_is_judged_on_the_measured_records_ordinates():
    # the calibration's clean records must give the same measure on the same ordinates as the
    # record (their chance gains project onto the candidates' Jacobian rows): a clean record
    # of another level decides another band by itself (measured 66 against 77 ordinates) but
    # uses exactly the record's when they are given
    rng = np.random.default_rng(2)
    fs, n, sigma = 200.0, 2000, 0.01
    b, a = butter(4, 5.0, fs=fs)

    def record(level):
        return level * lfilter(b, a, rng.standard_normal(n)) + sigma * rng.standard_normal(n)

    draws = [record(1.0) for _ in range(3)]
    measured = whittle_terms(record(1.6), draws, fs, sigma)
    clean = record(1.0)
    own = whittle_terms(clean, draws, fs, sigma)
    assert own.n_ordinates != measured.n_ordinates
    fixed = whittle_terms(clean, draws, fs, sigma, frequencies_hz=measured.frequency_hz)
    assert np.array_equal(fixed.frequency_hz, measured.frequency_hz)
    assert np.array_equal(fixed.expected, measured.expected)

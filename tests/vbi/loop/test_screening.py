"""The loop's screening step and its stop (vbi.loop.fit.safe_step, vbi.loop.driver.screen_stop;
issue 21).

The case: a level parameter ``theta`` (log of the power ratio) fitted by the Whittle deviance of
exponential ordinates ``I_k = a E_k`` against ``S_k = e^theta`` (Whittle 1953; Percival and
Walden 1993, ch. 6). Its deviance ``sum 2 (u - 1 - log u)``, ``u = I / S``, is far from
quadratic in ``theta`` when the record's level ``a`` is far from the model's: from ``theta = 0``
the Gauss-Newton step of the signed roots overshoots ``log a`` for ``a`` well below 1 (a record
13 dB below the model: measured, the plain step lands at -4.55 against the optimum -3.00 and
raises the deviance from 2052 to 2338). The optimum of the deviance in ``theta`` is known in
closed form: ``theta* = log(mean I)`` (d/dtheta sum(theta + I e^-theta) = 0).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from vbi.loop.driver import screen_stop
from vbi.loop.fit import explained_fraction, safe_step
from vbi.loop.whittle import CLEAN_DEVIANCE, deviance, deviance_residuals

M = 400  # ordinates


def _case(a: float, seed: int):
    rng = np.random.default_rng(seed)
    periodogram = a * rng.exponential(size=M)

    def residual(x):
        return deviance_residuals(periodogram, np.full(M, math.exp(float(x[0]))))

    x0 = np.zeros(1)
    r0 = residual(x0)
    h = 1e-7
    jac = ((residual(x0 + h) - r0) / h)[:, None]
    return periodogram, residual, x0, r0, jac


def test_the_plain_gauss_newton_step_overshoots_a_far_level_and_the_safe_one_does_not():
    periodogram, residual, x0, r0, jac = _case(0.05, seed=1)
    lo, hi = np.array([-5.0]), np.array([5.0])
    dx = np.linalg.lstsq(jac, -r0, rcond=None)[0]
    plain = residual(x0 + dx)
    optimum = math.log(float(np.mean(periodogram)))  # closed form (module docstring)
    # the case is one the plain step fails: past the optimum, and the deviance rises
    assert x0[0] + dx[0] < optimum - 1.0  # measured -4.55 against -3.00
    assert plain @ plain > r0 @ r0  # measured 2338 against 2052
    x, r, used = safe_step(residual, x0, r0, jac, lo, hi)
    assert r @ r < r0 @ r0  # measured 670 (the optimum's 450)
    assert abs(x[0] - optimum) < abs(x0[0] + dx[0] - optimum)  # -2.10 against -4.55
    assert 1 <= used <= 3  # measured 2: t = 1 refused, then the quadratic's minimum
    assert np.allclose(r, residual(x), rtol=0, atol=0)
    floor = M * CLEAN_DEVIANCE  # E[sum d_k] of a clean record
    frac = explained_fraction(r0, r, floor)
    # the reported fraction is the actual decrease (measured 0.869), never a linear prediction
    assert frac == pytest.approx((r0 @ r0 - r @ r) / (r0 @ r0 - floor), rel=1e-12)
    assert 0.0 <= frac <= 1.0


@pytest.mark.parametrize("a", [0.01, 0.05, 0.2, 0.8, 1.0, 1.3, 5.0, 50.0])
@pytest.mark.parametrize("bound", [0.5, 5.0])
def test_the_safe_step_never_raises_the_deviance_and_stays_in_the_bounds(a, bound):
    for seed in range(5):
        _, residual, x0, r0, jac = _case(a, seed)
        lo, hi = np.array([-bound]), np.array([bound])
        x, r, used = safe_step(residual, x0, r0, jac, lo, hi)
        assert r @ r <= r0 @ r0
        assert lo[0] <= x[0] <= hi[0]
        assert used <= 3
        frac = explained_fraction(r0, r, M * CLEAN_DEVIANCE)
        assert 0.0 <= frac <= 1.0


def test_a_linear_residual_takes_the_full_step_in_one_evaluation():
    # r = A x - b is exactly its linearization: the step is the least-squares solution and the
    # actual decrease equals the predicted one (ratio 1)
    rng = np.random.default_rng(3)
    a = rng.standard_normal((50, 2))
    b = rng.standard_normal(50)
    x0 = np.zeros(2)
    x, r, used = safe_step(lambda x: a @ x - b, x0, -b, a, np.full(2, -9.0), np.full(2, 9.0))
    assert used == 1
    assert x == pytest.approx(np.linalg.lstsq(a, b, rcond=None)[0], rel=1e-12)
    assert r == pytest.approx(a @ x - b, rel=1e-12)


def test_a_step_that_explains_nothing_reports_a_zero_fraction():
    r0 = np.ones(10)
    assert explained_fraction(r0, 2.0 * r0, 1.0) == 0.0  # worse than without the candidate
    assert explained_fraction(r0, np.zeros(10), 1.0) == 1.0  # below the floor: clipped
    assert explained_fraction(r0, r0, 20.0) == 0.0  # nothing above the floor


def test_the_screening_stops_at_a_clear_winner_only():
    base, threshold = 0.49, 1e-3
    # the independent half car's out-of-round wheel (profile unknown, measured 2026-12-23):
    # its candidate (lines at its order: prior 10) explained 0.861; a significant majority
    assert "signature-backed" in screen_stop(0.861, base, 10.0, threshold)
    # the same share without signature evidence (a suspension factor): go on
    assert screen_stop(0.861, base, 0.0, threshold) == ""
    # a minority share is no winner (a majority whose remainder beats the threshold beats it
    # itself: f base > (1 - f) base > threshold)
    assert screen_stop(0.40, base, 10.0, threshold) == ""
    # what it leaves within the chance threshold: no candidate can be told apart from it
    assert "within the chance" in screen_stop(1.0 - 0.5 * threshold / base, base, 0.0, threshold)


# --- the stated resolution follows the calibration's gates (vbi.loop.whittle.level_resolution)

N_ORD = 2000  # ordinates of the synthetic channel
CLEAN_DRAWS = 8  # the loop's CLEAN_PROFILE_DRAWS
MARGIN = 3.0  # run_loop's default margin


def _terms(periodogram):
    from vbi.loop.whittle import WhittleTerms

    f = np.arange(periodogram.size, dtype=float)
    one = np.ones(periodogram.size)
    return WhittleTerms(f, periodogram, one, np.zeros(periodogram.size), 1)  # dof = inf


def _as_residuals(terms):
    from types import SimpleNamespace

    return [SimpleNamespace(channels={"a": SimpleNamespace(whittle=terms)})]


def _excess(periodogram, delta=0.0):
    """``mean_k d_k`` against a model of level ``e^delta`` (``|r|^2`` of one channel)."""
    return float(np.mean(deviance(periodogram, np.full(periodogram.size, math.exp(delta)))))


def _level_jacobian(periodogram):
    """``d r / d delta`` of the vector ``r_k / sqrt(n)`` on ``periodogram`` (central)."""
    h = 1e-6
    up = deviance_residuals(periodogram, np.full(periodogram.size, math.exp(h)))
    down = deviance_residuals(periodogram, np.full(periodogram.size, math.exp(-h)))
    return (up - down) / (2.0 * h * math.sqrt(periodogram.size))


def _calibration(seed, record):
    """The loop's two gates on clean exponential records (``S = 1``; driver.run_loop): the
    95 % quantile of the clean draws' ``e_all^2`` (mean deviance less its mean over the draws,
    clipped at 0 as the report's error), and the chance threshold, margin times the largest
    ``|P_j r|^2`` of the clean draws' vectors ``r_k / sqrt(n)`` on the level direction ``j``
    of each draw's own ordinates (driver._Calibration.chance; ``record`` is the record the
    loop would take the Jacobian on, which no longer enters the chance: on its rows the chance
    is about (E r_k)^2 = 0.118, the signed deviance roots of exponential ordinates having mean
    -0.344, McCullagh and Nelder 1989, sec. 2.4; on its own, chi^2_1-like of mean 1.055 / n,
    test_a_clean_draw_gains_by_chance_one_over_the_ordinates_on_its_own_jacobian)."""
    del record
    rng = np.random.default_rng(seed)
    clean = rng.exponential(size=(CLEAN_DRAWS, N_ORD))
    e2 = np.array([_excess(c) for c in clean])
    gate = float(np.quantile(np.maximum(e2 - e2.mean(), 0.0), 0.95))
    vectors = [deviance_residuals(c, np.ones(N_ORD)) / math.sqrt(N_ORD) for c in clean]
    chance = max(
        float(v @ j) ** 2 / float(j @ j)
        for v, j in zip(vectors, (_level_jacobian(c) for c in clean), strict=True)
    )
    return gate, MARGIN * chance, e2.mean()


def test_a_clean_draw_gains_by_chance_one_over_the_ordinates_on_its_own_jacobian():
    # driver._Calibration.chance on clean exponential records (S = 1) and the level direction
    # taken on the record's ordinates: each draw is projected on its own rows g(u_k) s_k
    # (whittle.residual_slopes). r g = -(u - 1) (the score: mean zero), so n |P_j r|^2 =
    # (sum (u - 1))^2 / sum g^2 has the mean 1 / E[g^2] = 1 / E[(u - 1)^2 / d(u)] = 1.0548
    # (quadrature over the exponential density) for any n. Measured (300 draws): n gain
    # 1.025 at n = 500, 1.023 at n = 2000 (Monte Carlo sd 0.085); on the record's rows (the
    # code before) 52 and 211: about n (E r)^2, 0.105 of |r|^2 at every n
    from types import SimpleNamespace

    from scipy.integrate import quad

    from vbi.loop.driver import _Calibration

    def g2(u):
        return (u - 1.0) ** 2 / (2.0 * (u - 1.0 - math.log(u))) * math.exp(-u)

    expected = 1.0 / (quad(g2, 0.0, 1.0)[0] + quad(g2, 1.0, np.inf)[0])
    assert expected == pytest.approx(1.0548, abs=1e-4)
    rng = np.random.default_rng(31)
    for n in (500, 2000):
        record = rng.exponential(size=n)
        cal = object.__new__(_Calibration)
        cal.obj = SimpleNamespace(form="whittle", channels=["a"])
        cal.base = SimpleNamespace(residuals=_as_residuals(_terms(record)))
        clean = rng.exponential(size=(300, n))
        cal.residual_sets = [_as_residuals(_terms(c)) for c in clean]
        cal.vectors = [deviance_residuals(c, np.ones(n)) / math.sqrt(n) for c in clean]
        gains = cal.chance([_level_jacobian(record)[:, None]])
        assert n * float(np.mean(gains)) == pytest.approx(expected, rel=0.25)


def test_the_stated_resolution_is_the_closed_form_of_the_calibration_gates():
    from scipy.special import lambertw

    from vbi.loop.whittle import level_resolution

    periodogram = np.random.default_rng(12).exponential(size=N_ORD)
    gate, threshold, _ = _calibration(11, periodogram)
    record = _terms(periodogram)
    sd_db, claimed_db = level_resolution(_as_residuals(record), gate, threshold, 1)
    db = 10.0 / math.log(10.0)
    # Fisher information of the log-level: 1 per exponential ordinate
    assert sd_db == pytest.approx(db / math.sqrt(N_ORD), rel=1e-12)
    # every ordinate scaled by g = e^delta raises E[d] by 2 (g - 1 - delta) (Whittle 1953;
    # expected_deviance_rise); the claim needs the larger of the two gates: e^delta - delta =
    # c = 1 + need / 2, whose roots are delta = -c - W_k(-e^-c) (W_-1: the increase, W_0: the
    # decrease, which needs the larger |delta|)
    need = max(gate, threshold)
    c = 1.0 + 0.5 * need
    up = float(np.real(-c - lambertw(-math.exp(-c), -1)))
    down = float(np.real(-c - lambertw(-math.exp(-c), 0)))
    assert up > 0.0 > down and -down > up
    # measured 5.1e-12 (bisection to 2^-40 of 5 Np); gate 0.032, threshold 0.0033: 0.80 dB
    assert claimed_db == pytest.approx(-down * db, rel=2e-11)


def test_a_level_change_twice_the_stated_resolution_passes_both_gates_a_quarter_fails():
    # records of N_ORD exponential ordinates about e^delta (Whittle 1953); the loop screens a
    # record whose e_all^2 beats the clean quantile, and accepts the level when the fit's gain
    # of |r|^2 (to the closed-form optimum log mean I, module docstring) beats the threshold.
    # The stated change is the one whose *expected* rise meets the gates, so twice it passes
    # nearly always and a quarter of it about as often as the gate lets clean scatter through
    # (the clean e_all^2's 95 % quantile of 8 draws: 1 in 9 above it). Measured over 200
    # calibrations: stated 0.48-1.31 dB (the gate decides: 0.03-0.06 of e_all^2 against
    # chance thresholds of 2e-3-6e-3), twice passes in 398 of 400 records (both signs), a
    # quarter in 16 of 400, clean records in 0 of 200; here over 40 (80 records each)
    from vbi.loop.whittle import level_resolution

    passed = {2.0: 0, -2.0: 0, 0.25: 0, -0.25: 0, 0.0: 0}
    for seed in range(40):
        rng = np.random.default_rng(200 + seed)
        probe = rng.exponential(size=N_ORD)  # the record the resolution is stated on
        gate, threshold, offset = _calibration(100 + seed, probe)
        _, claimed_db = level_resolution(_as_residuals(_terms(probe)), gate, threshold, 1)
        assert 0.3 < claimed_db < 2.0
        delta = claimed_db / (10.0 / math.log(10.0))
        for factor in passed:
            record = math.exp(factor * delta) * rng.exponential(size=N_ORD)
            e2 = _excess(record) - offset
            gain = _excess(record) - _excess(record, math.log(float(np.mean(record))))
            passed[factor] += bool(e2 > gate and gain > threshold)
    # measured 40, 40, 3, 2, 0 of 40
    assert passed[2.0] + passed[-2.0] >= 76, passed
    assert passed[0.25] + passed[-0.25] <= 10, passed
    assert passed[0.0] <= 4, passed


def test_the_expected_rise_of_an_estimated_spectrum_is_its_f_deviance_expectation():
    # u ~ F(2, nu) (the expected spectrum of K draws has nu degrees of freedom): the rise
    # against adaptive quadrature of the F(2, nu) density (1 + 2 u / nu)^-(nu / 2 + 1);
    # measured 3.5e-5 at delta = 0.35 and 1.8e-3 at delta = 0.05 (128 Gauss-Legendre nodes)
    from scipy.integrate import quad

    from vbi.loop.whittle import expected_deviance_rise

    nu = 11.17  # ensemble_dof of three draws, one bin of smoothing either side

    def mean_deviance(g):
        def f(u):
            return float(deviance(np.array([g * u]), np.ones(1), nu)[0]) * (1.0 + 2.0 * u / nu) ** (
                -(0.5 * nu + 1.0)
            )

        return quad(f, 0.0, 1.0)[0] + quad(f, 1.0, np.inf)[0]

    for d, tol in ((0.35, 1e-4), (0.05, 5e-3)):
        exact = mean_deviance(math.exp(d)) - mean_deviance(1.0)
        got = float(expected_deviance_rise(np.array([math.exp(d)]), nu)[0])
        assert got == pytest.approx(exact, rel=tol)
    # small changes: nu / (nu + 4) of the exponential rise (the log-scale's Fisher information)
    small = float(expected_deviance_rise(np.array([math.exp(0.01)]), nu)[0])
    assert small / (2.0 * (math.exp(0.01) - 1.01)) == pytest.approx(nu / (nu + 4.0), rel=0.02)
    assert expected_deviance_rise(np.array([2.0]))[0] == pytest.approx(2.0 * (1 - math.log(2)))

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
from vbi.loop.whittle import CLEAN_DEVIANCE, deviance_residuals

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

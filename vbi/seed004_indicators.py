"""Seed 004's indicators of a time step: calculation accuracy and calculation stability.

Seed 004 (sec. 3.4) judges an integration time step per component (car body, bogie,
wheelset, rail, track slab, bridge) by the maximum vertical acceleration:

- *calculation accuracy* (sec. 3.4.1): the logged acceleration against the second derivative
  of the logged displacement; the deviation of the maximum, below 20 % for a usable step.
  Here the second derivative is the central second difference of the displacement samples
  (the step's own samples), and the deviation is taken relative to the logged maximum:

      eta = (max|a| - max|D2 x|) / max|a|,  D2 x_k = (x_{k+1} - 2 x_k + x_{k-1}) / dt^2.

  For a sine of angular frequency ``omega`` sampled at ``dt``, ``D2 x = -(4/dt^2)
  sin^2(omega dt / 2) x``, so an exact signal has ``eta = 1 - sinc^2``
  (:func:`sine_accuracy_deviation`), which vanishes as ``dt -> 0``. Newmark's average
  acceleration rule obeys ``D2 x_k = (a_{k-1} + 2 a_k + a_{k+1}) / 4`` exactly; on an
  undamped mode of ``omega`` it gives ``eta = (omega dt)^2 / (4 + (omega dt)^2)``
  (:func:`newmark_accuracy_deviation`): 20 % at ``omega dt = 1``. The second difference
  loses ``~ eps |x| / dt^2`` to round-off: a displacement with a large static part (the car
  body's 0.27 m sag in its suspension) gives a few per cent at the finest steps (-2.6 % at
  3.6 us in seed 004's study), a floor, not an error of the run.
- *calculation stability* (sec. 3.4.2): the maximum acceleration at a step against the one
  at the 1/1000 m displacement step (``dt = 0.001 m / v``), :func:`stability_deviation`.

The deviation against the step is fitted by ``eta = a e^(b t) + c`` (seed 004 eq 36, Tables
4 and 6; eta in %, t in s) with :func:`fit_deviation`, and the largest step within the 20 %
criterion is read from the steps computed (:func:`largest_step_within`) or from the fit
(:func:`fitted_step_limit`).

References
----------
.. [1] Seed 004, sec. 3.4 (indicators), sec. 5 and eq 36, Tables 3-6.
.. [2] N. M. Newmark, "A method of computation for structural dynamics", J. Eng. Mech. Div.
   ASCE 85(EM3), 1959, 67-94 (the average acceleration rule).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence

import numpy as np
from scipy.optimize import OptimizeWarning, curve_fit

__all__ = [
    "CRITERION",
    "STABILITY_DISPLACEMENT_STEP_M",
    "accuracy_deviation",
    "deviation_curve",
    "fit_deviation",
    "fitted_step_limit",
    "largest_step_within",
    "newmark_accuracy_deviation",
    "second_difference",
    "sine_accuracy_deviation",
    "stability_deviation",
]

#: the paper's criterion on either deviation (sec. 3.4.1: "less than 20 %")
CRITERION = 0.20
#: the displacement step of the reference run of the stability deviation [m] (sec. 3.4.2)
STABILITY_DISPLACEMENT_STEP_M = 1.0e-3


def second_difference(x: np.ndarray, dt: float) -> np.ndarray:
    """Central second difference of uniformly sampled ``x`` along axis 0.

    Parameters
    ----------
    x : ndarray, shape (N, ...)
        Samples [m] at the spacing ``dt``; N >= 3.
    dt : float
        Sample spacing [s], > 0.

    Returns
    -------
    ndarray, shape (N - 2, ...)
        ``(x[k+1] - 2 x[k] + x[k-1]) / dt^2`` [m/s^2] at the interior samples ``k = 1 .. N-2``.
    """
    x = np.asarray(x, dtype=float)
    if not (math.isfinite(dt) and dt > 0.0):
        raise ValueError(f"dt = {dt!r}: the sample spacing must be a positive number of seconds")
    if x.shape[0] < 3:
        raise ValueError(f"{x.shape[0]} sample(s): a second difference needs at least 3")
    return (x[2:] - 2.0 * x[1:-1] + x[:-2]) / (dt * dt)


def accuracy_deviation(acceleration: np.ndarray, displacement: np.ndarray, dt: float) -> float:
    """Seed 004's calculation-accuracy deviation of the maximum vertical acceleration.

    Parameters
    ----------
    acceleration, displacement : ndarray, shape (N,) or (N, channels)
        The logged acceleration [m/s^2] and displacement [m] of one component at the same
        uniform samples (a component of several bodies, e.g. the four wheelsets of a car:
        one column each; the maximum is taken over all of them).
    dt : float
        Sample spacing [s].

    Returns
    -------
    float
        ``(max|a| - max|D2 x|) / max|a|`` over the interior samples (dimensionless; positive
        when the second derivative of the displacement peaks lower than the acceleration).
    """
    a = np.asarray(acceleration, dtype=float)
    x = np.asarray(displacement, dtype=float)
    if a.shape != x.shape:
        raise ValueError(f"acceleration {a.shape} and displacement {x.shape} differ in shape")
    peak = float(np.max(np.abs(a[1:-1])))
    if peak == 0.0:
        raise ValueError("the acceleration is zero throughout: no deviation relative to it")
    return (peak - float(np.max(np.abs(second_difference(x, dt))))) / peak


def sine_accuracy_deviation(omega: float | np.ndarray, dt: float) -> float | np.ndarray:
    """:func:`accuracy_deviation` of an exact sine of ``omega`` [rad/s] sampled at ``dt`` [s]
    at its crests: ``1 - (sin(omega dt / 2) / (omega dt / 2))^2``."""
    half = 0.5 * np.asarray(omega, dtype=float) * dt
    return 1.0 - np.sinc(half / np.pi) ** 2


def newmark_accuracy_deviation(omega: float | np.ndarray, dt: float) -> float | np.ndarray:
    """:func:`accuracy_deviation` of Newmark's average acceleration rule on an undamped mode
    of ``omega`` [rad/s] at the step ``dt`` [s]: ``(omega dt)^2 / (4 + (omega dt)^2)``.

    The rule's solution is ``x_k = cos(Omega k dt)`` with ``tan(Omega dt / 2) = omega dt / 2``
    and ``a_k = -omega^2 x_k``, so ``D2 x_k / a_k = 4 sin^2(Omega dt / 2) / (omega dt)^2 =
    1 / (1 + (omega dt / 2)^2)`` at every sample.
    """
    wh2 = (np.asarray(omega, dtype=float) * dt) ** 2
    return wh2 / (4.0 + wh2)


def stability_deviation(peak: float | np.ndarray, reference_peak: float) -> float | np.ndarray:
    """Seed 004's calculation-stability deviation: ``(peak - reference) / reference`` of the
    maximum vertical acceleration at a step against the one at the 1/1000 m displacement
    step (sec. 3.4.2; dimensionless, negative where the larger step loses amplitude)."""
    if not reference_peak > 0.0:
        raise ValueError(f"reference peak {reference_peak!r}: must be positive")
    return (np.asarray(peak, dtype=float) - reference_peak) / reference_peak


def deviation_curve(t: np.ndarray, a: float, b: float, c: float) -> np.ndarray:
    """Seed 004 eq 36: ``eta = a e^(b t) + c`` (eta in %, ``t`` [s], ``b`` [1/s])."""
    return a * np.exp(b * np.asarray(t, dtype=float)) + c


def fit_deviation(steps: Sequence[float], eta_percent: Sequence[float]) -> tuple[float, ...]:
    """Least-squares fit of seed 004 eq 36 to deviations against the step (scipy curve_fit).

    Parameters
    ----------
    steps : sequence of float
        Time steps [s] (at least 3).
    eta_percent : sequence of float
        Deviations at those steps [%] (as Tables 4 and 6 give them).

    Returns
    -------
    (a, b, c) : tuple of float
        ``a`` [%], ``b`` [1/s], ``c`` [%]. Started from several rates ``b`` (``1/t_max`` to
        ``100/t_max``, ``a`` and ``c`` then linear), the fit of least residual is kept.
    """
    t = np.asarray(steps, dtype=float)
    y = np.asarray(eta_percent, dtype=float)
    if t.size < 3 or t.size != y.size:
        raise ValueError(f"{t.size} steps and {y.size} deviations: eq 36 needs 3 or more pairs")
    best, best_res = None, math.inf
    for rate in (0.3, 1.0, 3.0, 10.0, 30.0, 100.0):
        b0 = rate / float(np.max(t))
        basis = np.column_stack([np.exp(b0 * t), np.ones_like(t)])
        (a0, c0), *_ = np.linalg.lstsq(basis, y, rcond=None)
        try:
            # a covariance left unestimated is no failure, nor a trial rate whose exponential
            # overflows (its residual is infinite: the fit moves away from it)
            with warnings.catch_warnings(), np.errstate(over="ignore"):
                warnings.simplefilter("ignore", OptimizeWarning)
                p, _ = curve_fit(deviation_curve, t, y, p0=(a0, b0, c0), maxfev=20000)
        except RuntimeError:  # no convergence from this start
            continue
        res = float(np.sum((deviation_curve(t, *p) - y) ** 2))
        if np.all(np.isfinite(p)) and res < best_res:
            best, best_res = p, res
    if best is None:
        raise ValueError("eq 36 could not be fitted to these deviations from any start")
    return tuple(float(v) for v in best)


def fitted_step_limit(a: float, b: float, c: float, limit_percent: float = 100 * CRITERION):
    """The step [s] at which eq 36 reaches ``limit_percent`` [%]: ``ln((limit - c) / a) / b``;
    ``inf`` where the fitted curve stays below the limit for every positive step."""
    ratio = (limit_percent - c) / a if a != 0.0 else -1.0
    if ratio <= 0.0 or b == 0.0:
        return math.inf
    t = math.log(ratio) / b
    return t if t > 0.0 else (math.inf if b < 0.0 else 0.0)


def largest_step_within(
    steps: Sequence[float], deviations: Sequence[float], limit: float = CRITERION
) -> float:
    """Largest computed step [s] such that it and every smaller step keep ``|deviation| <=
    limit`` (dimensionless); 0 when the smallest step already exceeds it."""
    t = np.asarray(steps, dtype=float)
    e = np.abs(np.asarray(deviations, dtype=float))
    order = np.argsort(t)
    out = 0.0
    for ti, ei in zip(t[order], e[order], strict=True):
        if not ei <= limit:
            break
        out = float(ti)
    return out

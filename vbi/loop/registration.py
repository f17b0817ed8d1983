"""Time registration: each passage's arrival time, a shift of the model against its record,
fitted before any other parameter (records cut by hand start at an unknown time).

The model series ``s(t)`` is shifted, not simulated again: ``s_tau(t) = s(t - tau)`` is
interpolated linearly from the logged series (:func:`model_on_times`; held at its first and
last values outside the run), so registering costs no simulation. :func:`register` finds
``tau`` in ``[-tau_max, tau_max]`` in two steps, on the compared band (the channels
low-passed, :mod:`vbi.loop.band`):

1. the integer lag ``L`` of the largest weighted cross-correlation over all channels,
   ``c(L) = sum_c w_c sum_i m_c[i] s_c[i - L]`` (FFT, ``scipy.signal.correlate``), with
   ``w_c = 1 / P_c`` (each channel's signal power, so that channels of any unit count alike);
2. a sub-sample refinement: the bounded 1-D least squares
   ``min_tau sum_c w_c sum_i (m_c[i] - s_tau,c[i])^2`` over ``[(L - 1) dt, (L + 1) dt]``
   (``scipy.optimize.minimize_scalar``, bounded Brent, to 1e-3 of a sample).

The weights of a channel set to 0 leave it out (the loop's leave-one-channel-out test of the
shift). For a model that matches the record up to a shift and white noise, the least-squares
shift is the maximum-likelihood estimate; its standard deviation is ``sigma / sqrt(sum
s'(t_i)^2)`` (Cramer-Rao; Kay, Fundamentals of Statistical Signal Processing: Estimation
Theory, 1993, sec. 3.11, range estimation).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize_scalar
from scipy.signal import correlate

__all__ = ["Registration", "model_on_times", "register"]


@dataclass(frozen=True)
class Registration:
    """A passage's fitted shift.

    Attributes
    ----------
    shift_s : float
        ``tau`` [s]: the model is compared as ``s(t - tau)`` (positive: the train arrives later
        in the record than in the model).
    lag_samples : int
        The integer lag of the cross-correlation's peak.
    at_bound : bool
        The shift is at ``+-tau_max`` (the bound may be too tight).
    """

    shift_s: float
    lag_samples: int
    at_bound: bool


def model_on_times(
    t: ArrayLike, t_model: ArrayLike, y_model: ArrayLike, shift_s: float = 0.0
) -> NDArray[np.float64]:
    """The model ``y(t - shift_s)`` at the times ``t`` (linear interpolation, all columns in
    one pass; the first and last values held outside ``t_model``).

    Parameters
    ----------
    t : array_like, (n,)
        Times [s].
    t_model : array_like, (k,)
        Strictly increasing model times [s].
    y_model : array_like, (k,) or (k, m)
        Model values.
    shift_s : float
        Shift [s].

    Returns
    -------
    numpy.ndarray, (n,) or (n, m)
    """
    tt = np.asarray(t, dtype=float) - shift_s
    tm = np.asarray(t_model, dtype=float)
    y = np.asarray(y_model, dtype=float)
    tt = np.clip(tt, tm[0], tm[-1])
    i = np.clip(np.searchsorted(tm, tt, side="right") - 1, 0, tm.size - 2)
    w = (tt - tm[i]) / (tm[i + 1] - tm[i])
    if y.ndim == 2:
        w = w[:, None]
    return y[i] * (1.0 - w) + y[i + 1] * w


def register(
    t: ArrayLike,
    measured: ArrayLike,
    t_model: ArrayLike,
    y_model: ArrayLike,
    *,
    max_shift_s: float,
    weights: ArrayLike | None = None,
    band: Callable[[NDArray[np.float64]], NDArray[np.float64]] | None = None,
) -> Registration:
    """The shift ``tau`` of the model that best matches the record (module docstring).

    Parameters
    ----------
    t : array_like, (n,)
        Uniform record times [s].
    measured : array_like, (n, m)
        The record's channels, already in the compared band.
    t_model, y_model : array_like, (k,), (k, m)
        The model's times [s] and the same channels (unfiltered).
    max_shift_s : float
        Bound ``tau_max`` [s] (>= 0; 0 returns 0).
    weights : array_like, (m,), optional
        Channel weights ``w_c`` (default ``1 / <m_c^2>``); 0 leaves a channel out.
    band : callable, optional
        Applied to the shifted model series ``(n, m)`` before comparison (the low-pass).

    Returns
    -------
    Registration
    """
    tt = np.asarray(t, dtype=float)
    m = np.asarray(measured, dtype=float)
    if m.ndim == 1:
        m = m[:, None]
    ym = np.asarray(y_model, dtype=float)
    if ym.ndim == 1:
        ym = ym[:, None]
    if weights is None:
        w = 1.0 / np.maximum(np.mean(m * m, axis=0), 1e-300)
    else:
        w = np.asarray(weights, dtype=float)
    dt = float(np.median(np.diff(tt)))
    lmax = int(np.floor(max_shift_s / dt + 1e-9))
    if max_shift_s <= 0.0 or not np.any(w > 0):
        return Registration(0.0, 0, False)
    filt = band or (lambda x: x)

    def shifted(tau: float) -> NDArray[np.float64]:
        return filt(model_on_times(tt, t_model, ym, tau))

    s0 = shifted(0.0)
    n = tt.size
    corr = np.zeros(2 * n - 1)
    for c in np.flatnonzero(w > 0):
        corr += w[c] * correlate(m[:, c], s0[:, c], mode="full", method="fft")
    lags = np.arange(-(n - 1), n)
    inside = np.abs(lags) <= lmax
    lag = int(lags[inside][np.argmax(corr[inside])])

    def cost(tau: float) -> float:
        r = m - shifted(tau)
        return float(np.sum(w * np.sum(r * r, axis=0)))

    lo = max((lag - 1) * dt, -max_shift_s)
    hi = min((lag + 1) * dt, max_shift_s)
    sol = minimize_scalar(cost, bounds=(lo, hi), method="bounded", options={"xatol": 1e-3 * dt})
    tau = float(sol.x)
    if cost(lag * dt) < cost(tau):
        tau = lag * dt
    at_bound = abs(abs(tau) - max_shift_s) <= 1e-2 * dt
    return Registration(tau, lag, at_bound)

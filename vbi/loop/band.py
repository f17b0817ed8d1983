"""The compared band: a zero-phase low-pass applied alike to measured records and model series
before any residual, and the noise level of a quiet record in that band.

``[[channel]] lowpass_hz = f_c`` filters the channel with a Butterworth low-pass of order
:data:`LOWPASS_ORDER` run forward and backward (``scipy.signal.sosfiltfilt``): no phase shift
(so the filter cannot mimic a time shift or a sensor delay), magnitude ``|H(f)|^2`` of the
order-4 design, i.e. an order-8 roll-off (-48 dB per octave) and -6.02 dB (amplitude 1/2) at
``f_c``. The edges use odd reflection over ``3 (2 n_sections + 1)`` samples (scipy's default).

References
----------
Gustafsson, F. (1996) Determining the initial states in forward-backward filtering, IEEE
Trans. Signal Process. 44(4), 988-992 (the edge handling of ``filtfilt``). Oppenheim, A.V.,
Schafer, R.W., Discrete-Time Signal Processing, 3rd ed., sec. 7.3 (Butterworth design by the
bilinear transform).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray
from scipy.signal import butter, sosfiltfilt

__all__ = ["LOWPASS_ORDER", "band_limit", "lowpass", "noise_levels"]

#: order of the Butterworth design (run forward and backward: order 8 in magnitude)
LOWPASS_ORDER = 4


def lowpass(values: ArrayLike, fs: float, cutoff_hz: float) -> NDArray[np.float64]:
    """Zero-phase Butterworth low-pass of uniformly sampled series.

    Parameters
    ----------
    values : array_like, (n,) or (n, m)
        Samples (columns filtered independently).
    fs : float
        Sampling rate [Hz].
    cutoff_hz : float
        -6 dB frequency of the forward-backward filter [Hz], ``0 < cutoff_hz < fs / 2``.

    Returns
    -------
    numpy.ndarray
        The filtered samples, same shape.

    Raises
    ------
    ValueError
        A cutoff outside ``(0, fs / 2)``.
    """
    x = np.asarray(values, dtype=float)
    if not 0.0 < cutoff_hz < 0.5 * fs:
        raise ValueError(
            f"lowpass cutoff {cutoff_hz!r} Hz: must be > 0 and below the Nyquist frequency "
            f"{0.5 * fs:g} Hz"
        )
    sos = butter(LOWPASS_ORDER, cutoff_hz, btype="low", fs=fs, output="sos")
    pad = min(3 * (2 * sos.shape[0] + 1), x.shape[0] - 1)
    return sosfiltfilt(sos, x, axis=0, padlen=pad)


#: the largest distance of a time stamp from the uniform grid through the first and last,
#: as a share of the step: stamps written with fewer digits than the step carries (the
#: Lerelva records' 1/1024 s printed to 1e-5 s, off the grid by up to 0.51 % of the step) are
#: uniform; a dropped or repeated sample (a whole step) is not
GRID_JITTER = 0.1


def uniform_rate(t: np.ndarray) -> float | None:
    """Sampling rate of uniformly sampled time stamps, or None if they are not uniform.

    Parameters
    ----------
    t : ndarray
        Increasing time stamps [s], two or more.

    Returns
    -------
    float or None
        ``(n - 1) / (t[-1] - t[0])`` [Hz] when every stamp lies within ``GRID_JITTER`` steps
        of the uniform grid ``t[0] + i (t[-1] - t[0]) / (n - 1)`` (the rate from the whole
        record, not a step rounded in the file), else None.
    """
    t = np.asarray(t, dtype=float)
    n = t.size
    if n < 2 or not t[-1] > t[0]:
        return None
    dt = (t[-1] - t[0]) / (n - 1)
    grid = t[0] + dt * np.arange(n)
    return float(1.0 / dt) if np.max(np.abs(t - grid)) <= GRID_JITTER * dt else None


def _rate(index: pd.Index) -> float:
    t = index.to_numpy(dtype=float)
    fs = uniform_rate(t)
    return fs if fs is not None else float(1.0 / np.median(np.diff(t)))


def band_limit(frame: pd.DataFrame, cutoffs: Mapping[str, float | None]) -> pd.DataFrame:
    """``frame`` with each column named in ``cutoffs`` (a cutoff not None) low-passed.

    Parameters
    ----------
    frame : pandas.DataFrame
        Columns indexed by time [s], uniformly sampled.
    cutoffs : mapping
        ``{column: cutoff [Hz] or None}``; columns not named are returned unchanged.

    Returns
    -------
    pandas.DataFrame
        A copy (or ``frame`` itself when nothing is filtered).
    """
    cols = [c for c, f in cutoffs.items() if f is not None and c in frame.columns]
    if not cols:
        return frame
    fs = _rate(frame.index)
    out = frame.copy()
    for f in sorted({float(cutoffs[c]) for c in cols}):
        same = [c for c in cols if float(cutoffs[c]) == f]
        out[same] = lowpass(frame[same].to_numpy(dtype=float), fs, f)
    return out


def noise_levels(record: pd.DataFrame, cutoffs: Mapping[str, float | None]) -> dict[str, float]:
    """Noise standard deviation of each column of a quiet record in the compared band.

    Parameters
    ----------
    record : pandas.DataFrame
        A record without a passage (the dataset's ``noise_record``), indexed by time [s].
    cutoffs : mapping
        ``{column: lowpass_hz or None}`` of the channels.

    Returns
    -------
    dict
        ``{column: std of the record after the channel's low-pass}`` (mean removed).
    """
    limited = band_limit(record, cutoffs)
    return {c: float(np.std(limited[c].to_numpy(dtype=float))) for c in cutoffs}

"""Signal processing of logged series (filters used by the summaries)."""

from __future__ import annotations

import numpy as np
from scipy.signal import butter, filtfilt

#: cut-off of the low-pass applied to bridge accelerations in the summaries and figures
#: (seed 003 low-passes them at 20 Hz) [Hz]
BRIDGE_ACCELERATION_CUTOFF_HZ = 20.0


def lowpass(x, fs: float, fc: float, order: int = 4) -> np.ndarray:
    """Zero-phase Butterworth low-pass of ``x`` (along axis 0).

    Parameters
    ----------
    x : array_like
        Samples, shape ``(n,)`` or ``(n, m)`` (columns filtered independently).
    fs : float
        Sampling rate [Hz].
    fc : float
        Cut-off frequency [Hz] (seed 003 low-passes bridge accelerations at 20 Hz).
    order : int
        Butterworth order (doubled by the forward-backward pass of ``filtfilt``).

    Returns
    -------
    ndarray
        Filtered samples, same shape; ``x`` unchanged if ``fc`` is at or above the Nyquist
        frequency, or the series is too short for ``filtfilt``'s padding.
    """
    x = np.asarray(x, float)
    if fc >= 0.5 * fs:
        return x.copy()
    b, a = butter(order, fc / (0.5 * fs))
    if x.shape[0] <= 3 * max(len(a), len(b)):
        return x.copy()
    return filtfilt(b, a, x, axis=0)


def band_rms(x, fs: float, bands: list[tuple[float, float]], segment_s: float = 2.0) -> np.ndarray:
    """RMS of ``x`` in frequency bands, from its Welch power spectral density.

    ``sqrt(integral of the one-sided PSD over [f_lo, f_hi))`` for each band: the part of the
    signal's standard deviation in the band (Parseval), the quantity behind seed 003's
    band-wise comparison of spectra (sec. 4, Figure 10).

    Parameters
    ----------
    x : array_like, (n,)
        Samples (the mean is removed).
    fs : float
        Sampling rate [Hz].
    bands : list of (float, float)
        Frequency bands ``(f_lo, f_hi)`` [Hz].
    segment_s : float
        Welch segment length [s] (frequency resolution ``1 / segment_s``); shortened to the
        series if longer.

    Returns
    -------
    ndarray, (len(bands),)
        Band RMS values, in the unit of ``x``.
    """
    from scipy.signal import welch

    x = np.asarray(x, float)
    x = x - x.mean()
    nper = int(min(x.size, max(16, round(segment_s * fs))))
    f, p = welch(x, fs=fs, nperseg=nper)
    out = np.empty(len(bands))
    for i, (lo, hi) in enumerate(bands):
        sel = (f >= lo) & (f < hi)
        out[i] = np.sqrt(np.trapezoid(p[sel], f[sel])) if sel.sum() > 1 else 0.0
    return out

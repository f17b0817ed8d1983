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

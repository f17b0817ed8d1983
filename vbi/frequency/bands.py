"""Frequency bands and the RMS in them: one definition of fractional-octave bands.

* :func:`fractional_octave_bands`: IEC 61260-1 base-10 bands (octave ratio ``G = 10^(3/10)``)
  of any fraction ``1/b`` of an octave; :func:`third_octave_bands` the one-third octaves as
  centres and shared edges. A frequency ``f`` belongs to the band ``f_lo <= f < f_hi``
  (:func:`band_index`).
* :func:`psd_band_rms`: the RMS of a one-sided PSD in each band, integrated exactly for a PSD
  piecewise linear on its grid (the squares add up to the whole band's variance).
* :func:`welch_band_rms`: the RMS of a sampled signal in each band, from its Welch PSD
  (trapezoid over the bins inside the band; seed 003's band-wise comparison of spectra).

The loop's spectral residual (:func:`vbi.loop.residual.band_table`: band powers as bin sums)
and the frequency-domain spectra use these bands.

References
----------
IEC 61260-1:2014, Electroacoustics - Octave-band and fractional-octave-band filters, part 1
(mid-band frequencies ``1000 G^(x/b)``, ``b`` odd, and ``1000 G^((2x+1)/(2b))``, ``b`` even).
Welch, P.D. (1967) IEEE Trans. Audio Electroacoust. 15(2), 70-73.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.signal import welch

from vbi.frequency.spectra import _frequencies

__all__ = [
    "band_index",
    "fractional_octave_bands",
    "psd_band_rms",
    "third_octave_bands",
    "welch_band_rms",
]

_G = 10.0**0.3  # IEC 61260 base-10 octave ratio


def fractional_octave_bands(
    f_lo_hz: float, f_hi_hz: float, fraction: int = 3
) -> NDArray[np.float64]:
    """IEC 61260 base-10 fractional-octave bands between two frequencies.

    Mid-band frequencies ``1000 G^(x/b)`` (``b`` odd) or ``1000 G^((2x+1)/(2b))`` (``b``
    even), ``G = 10^(3/10)``; edges ``f_m G^(-1/(2b))`` and ``f_m G^(1/(2b))``. Adjacent bands
    touch.

    Parameters
    ----------
    f_lo_hz, f_hi_hz : float
        Range [Hz] (> 0): every band that overlaps it.
    fraction : int
        ``b``: 1 for octaves, 3 for third-octaves.

    Returns
    -------
    numpy.ndarray, (k, 3)
        Rows ``(lower edge, mid-band, upper edge)`` [Hz], increasing.
    """
    if isinstance(fraction, bool) or not isinstance(fraction, int) or fraction < 1:
        raise ValueError(f"fraction = {fraction!r}: must be an integer >= 1 (1 octave, 3 third)")
    if not (0.0 < f_lo_hz < f_hi_hz and math.isfinite(f_hi_hz)):
        raise ValueError(f"band range ({f_lo_hz!r}, {f_hi_hz!r}) Hz: need 0 < f_lo < f_hi")
    b = fraction
    half = _G ** (1.0 / (2 * b))

    def mid(x: NDArray[np.float64]) -> NDArray[np.float64]:
        return 1000.0 * _G ** (x / b if b % 2 else (2 * x + 1) / (2 * b))

    def index(f: float) -> float:  # inverse of mid
        e = b * math.log(f / 1000.0) / math.log(_G)
        return e if b % 2 else e - 0.5

    x = np.arange(math.floor(index(f_lo_hz / half)), math.ceil(index(f_hi_hz * half)) + 1)
    fm = mid(x.astype(float))
    bands = np.column_stack([fm / half, fm, fm * half])
    keep = (bands[:, 2] > f_lo_hz) & (bands[:, 0] < f_hi_hz)
    return bands[keep]


def third_octave_bands(
    f_min_hz: float, f_max_hz: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Base-10 one-third-octave bands overlapping ``[f_min_hz, f_max_hz]`` (IEC 61260-1).

    Returns
    -------
    centres : numpy.ndarray (n_b,)
        Exact mid-band frequencies ``1000 G^(x/3) = 10^(x/10 + 3)`` Hz.
    edges : numpy.ndarray (n_b + 1,)
        Band edges ``centre * G^(-+1/6)`` [Hz] (adjacent bands share one).
    """
    lo, hi = float(f_min_hz), float(f_max_hz)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 < lo < hi):
        raise ValueError(f"need 0 < f_min_hz < f_max_hz; got {f_min_hz!r}, {f_max_hz!r}")
    bands = fractional_octave_bands(lo, hi, 3)
    return bands[:, 1], np.append(bands[:, 0], bands[-1, 2])


def band_index(f_hz: ArrayLike, bands: NDArray[np.float64]) -> NDArray[np.intp]:
    """Index of the band of :func:`fractional_octave_bands` rows ``bands`` (touching,
    increasing) holding each frequency, ``f_lo <= f < f_hi``; -1 outside every band."""
    f = np.asarray(f_hz, dtype=float)
    k = np.searchsorted(bands[:, 0], f, side="right") - 1
    inside = (k >= 0) & (f < bands[np.clip(k, 0, None), 2])
    return np.where(inside, k, -1)


def psd_band_rms(f_hz: ArrayLike, psd: ArrayLike, edges_hz: ArrayLike) -> NDArray[np.float64]:
    """RMS of a PSD in each of consecutive frequency bands (e.g. :func:`third_octave_bands`).

    Parameters
    ----------
    f_hz : array_like (n_f,)
        Frequencies [Hz], increasing.
    psd : array_like (n_f, ...)
        One-sided PSD, frequency along axis 0.
    edges_hz : array_like (n_b + 1,)
        Increasing band edges [Hz] inside ``[f_hz[0], f_hz[-1]]``.

    Returns
    -------
    numpy.ndarray (n_b, ...)
        RMS of each band; the PSD is taken piecewise linear between grid points and band
        edges (trapezoid rule on the grid refined by the edges), so the squares of the band
        values add up to the variance of the whole band.
    """
    f = _frequencies(f_hz)
    s = np.asarray(psd, dtype=float)
    if s.shape[:1] != (f.size,):
        raise ValueError(f"psd must have {f.size} rows (one per frequency); got {s.shape}")
    e = _frequencies(edges_hz, "edges_hz")
    if e[0] < f[0] or e[-1] > f[-1]:
        raise ValueError(
            f"edges_hz must lie inside the grid [{f[0]}, {f[-1]}] Hz; got [{e[0]}, {e[-1]}]"
        )
    grid = np.union1d(f, e)
    flat = s.reshape(f.size, -1)
    sg = np.stack([np.interp(grid, f, flat[:, k]) for k in range(flat.shape[1])], axis=1)
    pieces = 0.5 * (sg[1:] + sg[:-1]) * np.diff(grid)[:, None]
    cum = np.concatenate([np.zeros((1, sg.shape[1])), np.cumsum(pieces, axis=0)])
    idx = np.searchsorted(grid, e)
    var = np.diff(cum[idx], axis=0)
    return np.sqrt(np.maximum(var, 0.0)).reshape((e.size - 1, *s.shape[1:]))


def welch_band_rms(
    x: ArrayLike, fs: float, bands: list[tuple[float, float]], segment_s: float = 2.0
) -> NDArray[np.float64]:
    """RMS of a sampled signal ``x`` in frequency bands, from its Welch power spectral density.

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
    x = np.asarray(x, float)
    x = x - x.mean()
    nper = int(min(x.size, max(16, round(segment_s * fs))))
    f, p = welch(x, fs=fs, nperseg=nper)
    out = np.empty(len(bands))
    for i, (lo, hi) in enumerate(bands):
        sel = (f >= lo) & (f < hi)  # the bins of the band, as band_index assigns them
        out[i] = np.sqrt(np.trapezoid(p[sel], f[sel])) if sel.sum() > 1 else 0.0
    return out

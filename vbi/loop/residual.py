"""Residuals between measured passages and a simulated model: time domain and spectra.

The model's ``Result.data`` (logged at its own rate) is interpolated linearly onto the measured
time base, on the overlap of the two time ranges only (:func:`align`). Per channel and passage
(:func:`passage_residual`) follow:

**Time-domain error** (known track profile: the time histories are comparable). With ``m`` the
measured samples, ``s`` the model on the same times, ``sigma`` the channel's declared sensor
noise standard deviation (0 if not declared) and ``<.>`` the mean over the samples::

    e_t^2 = (<(m - s)^2> - sigma^2) / (<m^2> - sigma^2),     e_t = sqrt(max(e_t^2, 0))

the *noise-weighted normalized residual*: the residual power in excess of what the sensor
noise explains, over the power of the noise-free signal. If ``m = s_true + n`` with ``n``
zero-mean noise of variance ``sigma^2`` independent of the signal, a perfect model
(``s = s_true``) gives ``E[<(m - s)^2>] = sigma^2`` so ``e_t^2 = 0`` in expectation (with
standard deviation ``sqrt(2 / N) sigma^2 / <s_true^2>`` for white Gaussian noise of ``N``
samples), and a model that predicts zero gives ``e_t = 1`` exactly; a model off by a gain
``g`` gives ``|1 - g|``. Values are not demeaned (a bridge's static deflection is signal).

**Spectral error** (unknown profile: only spectra compare). Welch PSDs of measured and model
(:func:`welch_psd`), band powers ``P_m``, ``P_s`` in fractional-octave bands
(:func:`fractional_octave_bands`) with the white-noise power ``P_n`` of each band removed from
the measured one, ``P_m' = max(P_m - P_n, 0)``::

    e_f^2 = sum_b (sqrt(P_m'_b) - sqrt(P_s_b))^2 / sum_b P_m'_b

the same normalized residual with the phase in each band forgiven (two band-limited signals of
RMS ``A`` and ``B`` differ by at least ``|A - B|``): 0 for spectra that agree, 1 for a zero
model, ``|1 - g|`` for a gain ``g``. The band table (:func:`band_table`) gives
``10 log10(P_m' / P_s)`` per band where the band's signal is above its noise.

**Combined error** (:func:`error_table`, :func:`combined_error`; the report's
``error_before`` / ``error_after``): per channel, numerators and denominators summed over the
passages weighted by their duration (the error of the concatenated records); over all channels,
``sqrt(max(mean_c e_c^2, 0))`` (each channel counts once whatever its unit).

References
----------
Welch, P.D. (1967) The use of fast Fourier transform for the estimation of power spectra,
IEEE Trans. Audio Electroacoust. 15(2), 70-73. IEC 61260-1:2014 (fractional-octave bands,
base-10 ratio ``G = 10^(3/10)``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray
from scipy.signal import welch

from vbi.checked_csv import suggest
from vbi.frequency.bands import band_index, fractional_octave_bands
from vbi.loop.dataset import MIN_SAMPLES, TIME_COLUMN, Dataset

__all__ = [
    "Aligned",
    "ChannelResidual",
    "PassageResidual",
    "ResidualError",
    "align",
    "band_table",
    "combined_error",
    "dataset_residuals",
    "default_nperseg",
    "error_table",
    "fractional_octave_bands",
    "noise_psd",
    "passage_residual",
    "welch_psd",
]

FORMS = ("time", "spectral", "whittle")


class ResidualError(ValueError):
    """Measured and simulated series cannot be compared (columns, overlap, sampling)."""


# ------------------------------------------------------------------ alignment
@dataclass(frozen=True, eq=False)
class Aligned:
    """Measured and simulated channels on the measured time base (the overlap only).

    Attributes
    ----------
    measured, simulated : pandas.DataFrame
        Same index (``time_s``, the measured times in the overlap) and columns (channel
        names); ``simulated`` is the model linearly interpolated.
    """

    measured: pd.DataFrame
    simulated: pd.DataFrame

    @property
    def time_s(self) -> NDArray[np.float64]:
        """Sample times [s]."""
        return self.measured.index.to_numpy(dtype=float)

    @property
    def sample_rate_hz(self) -> float:
        """``1 / median(dt)`` [Hz]."""
        return float(1.0 / np.median(np.diff(self.time_s)))

    @property
    def uniform(self) -> bool:
        """True if every step is within 0.1 % of the median step."""
        dt = np.diff(self.time_s)
        med = np.median(dt)
        return bool(np.max(np.abs(dt - med)) <= 1e-3 * med)


def _model_columns(simulated: pd.DataFrame, columns: Mapping[str, str]) -> None:
    have = [str(c) for c in simulated.columns]
    for channel, col in columns.items():
        if col not in simulated.columns:
            raise ResidualError(
                f"channel {channel!r}: model column {col!r} is not in the simulated data"
                f"{suggest(col, have)}"
            )


def align(
    measured: pd.DataFrame,
    simulated: pd.DataFrame,
    columns: Mapping[str, str],
    *,
    min_samples: int = MIN_SAMPLES,
) -> Aligned:
    """Resample the model onto the measured time base, on the overlap of the two ranges.

    Parameters
    ----------
    measured : pandas.DataFrame
        Measured channels indexed by time [s] (a passage's ``data``), strictly increasing.
    simulated : pandas.DataFrame
        The model's ``Result.data``: indexed by ``time_s`` [s], non-decreasing (repeated times
        keep their last row), with the model columns.
    columns : mapping
        ``{channel name: model column}`` (``Dataset.model_columns``).
    min_samples : int
        Least number of measured samples in the overlap.

    Returns
    -------
    Aligned
        The measured samples with ``t`` in ``[max(t_m0, t_s0), min(t_m1, t_s1)]`` and the
        model linearly interpolated at the same times (all channels in one vectorized pass).

    Raises
    ------
    ResidualError
        A channel or model column is missing, the simulated time decreases, or the overlap has
        fewer than ``min_samples`` measured samples.
    """
    for channel in columns:
        if channel not in measured.columns:
            raise ResidualError(f"channel {channel!r} is not a column of the measured data")
    _model_columns(simulated, columns)
    ts = simulated.index.to_numpy(dtype=float)
    ys = simulated[list(columns.values())].to_numpy(dtype=float)
    step = np.diff(ts)
    if np.any(step < 0.0):
        i = int(np.flatnonzero(step < 0.0)[0])
        raise ResidualError(f"simulated time decreases at row {i + 1} ({ts[i]!r} -> {ts[i + 1]!r})")
    keep = np.r_[step > 0.0, True]  # repeated times: keep the last row
    ts, ys = ts[keep], ys[keep]
    if ts.size < 2:
        raise ResidualError("simulated data has fewer than 2 distinct times")
    tm = measured.index.to_numpy(dtype=float)
    lo, hi = max(tm[0], ts[0]), min(tm[-1], ts[-1])
    inside = (tm >= lo - 1e-9) & (tm <= hi + 1e-9)
    t = tm[inside]
    if t.size < min_samples:
        raise ResidualError(
            f"measured [{tm[0]:g}, {tm[-1]:g}] s and simulated [{ts[0]:g}, {ts[-1]:g}] s overlap "
            f"on {t.size} measured samples; at least {min_samples} are needed"
        )
    i = np.clip(np.searchsorted(ts, t, side="right") - 1, 0, ts.size - 2)
    w = np.clip((t - ts[i]) / (ts[i + 1] - ts[i]), 0.0, 1.0)[:, None]
    interp = ys[i] * (1.0 - w) + ys[i + 1] * w
    index = pd.Index(t, name=TIME_COLUMN)
    names = list(columns)
    meas = pd.DataFrame(
        measured.loc[inside, names].to_numpy(dtype=float), index=index, columns=names
    )
    return Aligned(meas, pd.DataFrame(interp, index=index, columns=names))


# ------------------------------------------------------------------ spectra
def default_nperseg(n: int) -> int:
    """Welch segment length for ``n`` samples: the largest power of 2 <= ``n / 4`` (about seven
    half-overlapping segments), at least 16 (or ``n`` if shorter)."""
    if n < 1:
        raise ValueError(f"n = {n!r}: must be >= 1")
    return min(n, max(16, 1 << max(int(math.floor(math.log2(max(n // 4, 1)))), 0)))


def welch_psd(
    x: ArrayLike, fs: float, *, nperseg: int | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """One-sided Welch power spectral density (Hann window, half overlap, mean removed).

    Parameters
    ----------
    x : array_like, (n,) or (n, m)
        Uniformly sampled series (columns independent).
    fs : float
        Sampling rate [Hz].
    nperseg : int, optional
        Segment length; default :func:`default_nperseg`.

    Returns
    -------
    f, psd : numpy.ndarray
        Frequencies [Hz] (step ``fs / nperseg``) and PSD [unit^2/Hz], ``(nf,)`` or
        ``(nf, m)``; ``sum(psd) * df`` is the variance (Parseval).
    """
    arr = np.asarray(x, dtype=float)
    seg = default_nperseg(arr.shape[0]) if nperseg is None else int(nperseg)
    if not 2 <= seg <= arr.shape[0]:
        raise ValueError(f"nperseg = {nperseg!r}: must be >= 2 and <= the {arr.shape[0]} samples")
    f, p = welch(arr, fs=fs, window="hann", nperseg=seg, detrend="constant", axis=0)
    return f, p


def noise_psd(noise_rms: float, fs: float, frequency_hz: ArrayLike) -> NDArray[np.float64]:
    """Expected one-sided PSD of white noise of standard deviation ``noise_rms`` sampled at
    ``fs``: ``2 sigma^2 / fs`` inside ``(0, fs/2)``, half that at 0 and at ``fs / 2`` (the bins
    Welch does not double), so that it integrates to ``sigma^2``."""
    f = np.asarray(frequency_hz, dtype=float)
    edge = (f <= 0.0) | np.isclose(f, 0.5 * fs, rtol=1e-12, atol=0.0)
    return np.where(edge, 1.0, 2.0) * (noise_rms * noise_rms / fs)


def band_table(
    frequency_hz: ArrayLike,
    psd_measured: ArrayLike,
    psd_model: ArrayLike,
    psd_noise: ArrayLike | float = 0.0,
    *,
    fraction: int = 3,
    f_min_hz: float | None = None,
    f_max_hz: float | None = None,
    min_snr_db: float = 0.0,
) -> pd.DataFrame:
    """Band powers and the noise-removed log-ratio measured / model in fractional-octave bands.

    Parameters
    ----------
    frequency_hz : array_like, (nf,)
        Uniform Welch frequencies [Hz] (from 0).
    psd_measured, psd_model : array_like, (nf,)
        PSDs on that grid [unit^2/Hz].
    psd_noise : array_like or float
        Noise PSD of the measured channel (:func:`noise_psd`).
    fraction : int
        1 octave, 3 third-octave bands.
    f_min_hz, f_max_hz : float, optional
        Range; default from the first non-zero bin to the last bin.
    min_snr_db : float
        A band's ratio is given only where its noise-removed measured power is at least this
        much above the band's noise power.

    Returns
    -------
    pandas.DataFrame
        One row per band holding at least one bin (``f_lo <= f < f_hi``): ``f_lo_hz``,
        ``f_mid_hz``, ``f_hi_hz``, ``n_bins``, ``measured_power``, ``model_power``,
        ``noise_power``, ``signal_power`` (measured - noise, may be < 0), ``snr_db``,
        ``ratio_db = 10 log10(signal / model)`` (NaN where the SNR is below ``min_snr_db``,
        +inf where the model band is empty) and ``valid`` (SNR ok and finite ratio). Powers
        are ``sum(psd) * df`` [unit^2].
    """
    f = np.asarray(frequency_hz, dtype=float)
    pm = np.asarray(psd_measured, dtype=float)
    ps = np.asarray(psd_model, dtype=float)
    pn = np.broadcast_to(np.asarray(psd_noise, dtype=float), f.shape)
    if f.size < 2:
        raise ValueError("band_table needs at least 2 frequency bins")
    df = f[1] - f[0]
    lo = f[f > 0][0] if f_min_hz is None else float(f_min_hz)
    hi = f[-1] + 0.5 * df if f_max_hz is None else float(f_max_hz)
    bands = fractional_octave_bands(lo, hi, fraction)
    k = band_index(f, bands)
    use = (f > 0) & (f >= lo) & (f < hi) & (k >= 0)
    nb = bands.shape[0]
    kk = k[use]

    def total(p: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.bincount(kk, weights=p[use], minlength=nb) * df

    n_bins = np.bincount(kk, minlength=nb)
    meas, model, noise = total(pm), total(ps), total(pn)
    signal = meas - noise
    with np.errstate(divide="ignore", invalid="ignore"):
        snr_db = 10.0 * np.log10(np.where(signal > 0, signal, np.nan) / noise)
        snr_ok = (signal > 0) & ((noise <= 0) | (snr_db >= min_snr_db))
        ratio = np.where(snr_ok, 10.0 * np.log10(signal / model), np.nan)
    table = pd.DataFrame(
        {
            "f_lo_hz": bands[:, 0],
            "f_mid_hz": bands[:, 1],
            "f_hi_hz": bands[:, 2],
            "n_bins": n_bins,
            "measured_power": meas,
            "model_power": model,
            "noise_power": noise,
            "signal_power": signal,
            "snr_db": snr_db,
            "ratio_db": ratio,
            "valid": snr_ok & np.isfinite(ratio),
        }
    )
    return table[table["n_bins"] > 0].reset_index(drop=True)


# ------------------------------------------------------------------ per channel and passage
@dataclass(frozen=True, eq=False)
class ChannelResidual:
    """Residual of one channel in one passage (see the module docstring for the errors).

    Attributes
    ----------
    channel, model_column : str
        Names of the measured channel and of the model column.
    n_samples : int
        Measured samples in the overlap.
    duration_s, sample_rate_hz : float
        Overlap duration [s] (``n / fs``) and measured sampling rate [Hz].
    noise_rms : float
        Declared sensor noise standard deviation (0 if not declared).
    measured_ms, model_ms, residual_ms : float
        ``<m^2>``, ``<s^2>``, ``<(m - s)^2>`` [unit^2].
    frequency_hz, psd_measured, psd_model, psd_residual, psd_noise : numpy.ndarray
        Welch frequencies [Hz] and PSDs [unit^2/Hz] of ``m``, ``s``, ``m - s`` and the expected
        noise PSD.
    bands : pandas.DataFrame
        :func:`band_table` of measured against model.
    spectral_mismatch, spectral_power : float
        ``sum_b (sqrt(P_m') - sqrt(P_s))^2`` and ``sum_b P_m'`` [unit^2].
    whittle : vbi.loop.whittle.WhittleTerms or None
        The periodogram's Whittle terms against an ensemble of model draws (the
        profile-unknown form, :func:`vbi.loop.whittle.whittle_residual`); None otherwise.
    """

    channel: str
    model_column: str
    n_samples: int
    duration_s: float
    sample_rate_hz: float
    noise_rms: float
    measured_ms: float
    model_ms: float
    residual_ms: float
    frequency_hz: NDArray[np.float64]
    psd_measured: NDArray[np.float64]
    psd_model: NDArray[np.float64]
    psd_residual: NDArray[np.float64]
    psd_noise: NDArray[np.float64]
    bands: pd.DataFrame
    spectral_mismatch: float
    spectral_power: float
    whittle: Any = None

    def _parts(self, form: str) -> tuple[float, float]:
        if form == "time":
            s2 = self.noise_rms**2
            return self.residual_ms - s2, self.measured_ms - s2
        if form == "spectral":
            return self.spectral_mismatch, self.spectral_power
        if form == "whittle":  # mean excess deviance per ordinate (per second: pooled by count)
            w = self.whittle
            if w is None or w.n_ordinates == 0:
                return 0.0, 0.0
            return w.excess_deviance / self.duration_s, w.n_ordinates / self.duration_s
        raise ValueError(f"form = {form!r}: allowed {', '.join(map(repr, FORMS))}")

    def error_sq(self, form: str = "time") -> float:
        """Unclipped squared error (0 in expectation for a perfect model; NaN if the signal
        is not above the noise)."""
        num, den = self._parts(form)
        return num / den if den > 0 else math.nan

    def error(self, form: str = "time") -> float:
        """``sqrt(max(error_sq, 0))``: 0 perfect, 1 for a zero model."""
        e2 = self.error_sq(form)
        return math.sqrt(max(e2, 0.0)) if math.isfinite(e2) else math.nan

    @property
    def time_error(self) -> float:
        """Time-domain noise-weighted normalized residual ``e_t``."""
        return self.error("time")

    @property
    def spectral_error(self) -> float:
        """Band-spectral normalized residual ``e_f``."""
        return self.error("spectral")


@dataclass(frozen=True, eq=False)
class PassageResidual:
    """All channels of one passage.

    Attributes
    ----------
    passage : str
        Label (the passage file's stem).
    aligned : Aligned
        The measured and resampled model series.
    channels : dict
        ``{channel name: ChannelResidual}``, in channel order.
    """

    passage: str
    aligned: Aligned
    channels: dict[str, ChannelResidual]


def _uniform(aligned: Aligned) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    m = aligned.measured.to_numpy(dtype=float)
    s = aligned.simulated.to_numpy(dtype=float)
    fs = aligned.sample_rate_hz
    if aligned.uniform:
        return m, s, fs
    t = aligned.time_s
    tu = t[0] + np.arange(int(math.floor((t[-1] - t[0]) * fs + 1e-9)) + 1) / fs
    cols_m = [np.interp(tu, t, m[:, j]) for j in range(m.shape[1])]
    cols_s = [np.interp(tu, t, s[:, j]) for j in range(s.shape[1])]
    return np.column_stack(cols_m), np.column_stack(cols_s), fs


def passage_residual(
    measured: pd.DataFrame,
    simulated: pd.DataFrame,
    columns: Mapping[str, str],
    noise_rms: Mapping[str, float | None] | None = None,
    *,
    passage: str = "",
    nperseg: int | None = None,
    fraction: int = 3,
    f_min_hz: float | None = None,
    f_max_hz: float | None = None,
    min_snr_db: float = 0.0,
    min_samples: int = MIN_SAMPLES,
) -> PassageResidual:
    """Time-domain and spectral residual of every channel of one passage.

    Parameters
    ----------
    measured : pandas.DataFrame
        Measured channels indexed by time [s].
    simulated : pandas.DataFrame
        The model's ``Result.data`` (indexed by ``time_s``).
    columns : mapping
        ``{channel name: model column}``.
    noise_rms : mapping, optional
        ``{channel name: sensor noise standard deviation}`` (missing or None: 0).
    passage : str
        Label for reports.
    nperseg : int, optional
        Welch segment length (default :func:`default_nperseg` of the overlap length).
    fraction, f_min_hz, f_max_hz, min_snr_db
        Bands of :func:`band_table`.
    min_samples : int
        Least number of samples of the overlap.

    Returns
    -------
    PassageResidual
        Spectra use the measured sampling rate (a non-uniform measured time base is first
        interpolated onto a uniform one at its median step).
    """
    aligned = align(measured, simulated, columns, min_samples=min_samples)
    noise = {c: float((noise_rms or {}).get(c) or 0.0) for c in columns}
    m, s, fs = _uniform(aligned)
    seg = default_nperseg(m.shape[0]) if nperseg is None else nperseg
    f, pm = welch_psd(m, fs, nperseg=seg)
    _, ps = welch_psd(s, fs, nperseg=seg)
    _, pr = welch_psd(m - s, fs, nperseg=seg)
    mt = aligned.measured.to_numpy(dtype=float)
    st = aligned.simulated.to_numpy(dtype=float)
    n = mt.shape[0]
    ms_m = np.mean(mt * mt, axis=0)
    ms_s = np.mean(st * st, axis=0)
    ms_r = np.mean((mt - st) ** 2, axis=0)
    out: dict[str, ChannelResidual] = {}
    for j, (channel, col) in enumerate(columns.items()):
        pn = noise_psd(noise[channel], fs, f)
        bands = band_table(
            f,
            pm[:, j],
            ps[:, j],
            pn,
            fraction=fraction,
            f_min_hz=f_min_hz,
            f_max_hz=f_max_hz,
            min_snr_db=min_snr_db,
        )
        clean = np.maximum(bands["signal_power"].to_numpy(), 0.0)
        model = bands["model_power"].to_numpy()
        out[channel] = ChannelResidual(
            channel=channel,
            model_column=col,
            n_samples=n,
            duration_s=n / aligned.sample_rate_hz,
            sample_rate_hz=fs,
            noise_rms=noise[channel],
            measured_ms=float(ms_m[j]),
            model_ms=float(ms_s[j]),
            residual_ms=float(ms_r[j]),
            frequency_hz=f,
            psd_measured=pm[:, j],
            psd_model=ps[:, j],
            psd_residual=pr[:, j],
            psd_noise=pn,
            bands=bands,
            spectral_mismatch=float(np.sum((np.sqrt(clean) - np.sqrt(model)) ** 2)),
            spectral_power=float(np.sum(clean)),
        )
    return PassageResidual(passage, aligned, out)


def dataset_residuals(
    dataset: Dataset, simulated: Mapping[str, pd.DataFrame], **kwargs
) -> list[PassageResidual]:
    """:func:`passage_residual` of every passage of ``dataset``.

    Parameters
    ----------
    dataset : Dataset
        The measured passages and channels.
    simulated : mapping
        ``{passage.file: the model's Result.data for that passage}``.
    **kwargs
        Passed to :func:`passage_residual`.
    """
    out = []
    for p in dataset.passages:
        if p.file not in simulated:
            raise ResidualError(f"no simulated data for passage {p.file!r}")
        out.append(
            passage_residual(
                p.data,
                simulated[p.file],
                dataset.model_columns,
                dataset.noise_rms,
                passage=p.name,
                **kwargs,
            )
        )
    return out


# ------------------------------------------------------------------ combined errors
def _sqrt_clip(e2: float) -> float:
    return math.sqrt(max(e2, 0.0)) if math.isfinite(e2) else math.nan


def _mean_finite(values: Sequence[float]) -> float:
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    return float(np.mean(v)) if v.size else math.nan


def error_table(residuals: Sequence[PassageResidual], form: str = "time") -> pd.DataFrame:
    """Errors per passage and channel, pooled per channel and over all channels.

    Parameters
    ----------
    residuals : sequence of PassageResidual
        One per passage (same channels).
    form : {"time", "spectral"}
        Time-domain (known profile) or spectral (unknown profile) error.

    Returns
    -------
    pandas.DataFrame
        Rows: the passages then ``"all"``; columns: the channels then ``"all"``. Cell
        ``(p, c)`` is the error of channel ``c`` in passage ``p``; row ``"all"`` pools the
        passages (duration-weighted sums of numerators and denominators); column ``"all"`` is
        ``sqrt(max(mean over channels of the squared errors, 0))``. NaN where a channel's
        signal is not above its noise (left out of the means).
    """
    if form not in FORMS:
        raise ValueError(f"form = {form!r}: allowed {', '.join(map(repr, FORMS))}")
    if not residuals:
        raise ValueError("error_table needs at least one passage residual")
    channels = list(residuals[0].channels)
    rows: dict[str, list[float]] = {}
    num = dict.fromkeys(channels, 0.0)
    den = dict.fromkeys(channels, 0.0)
    for r in residuals:
        if list(r.channels) != channels:
            raise ValueError(
                f"passage {r.passage!r} has channels {list(r.channels)}, not {channels}"
            )
        e2 = []
        for c in channels:
            cr = r.channels[c]
            a, b = cr._parts(form)
            num[c] += cr.duration_s * a
            den[c] += cr.duration_s * b
            e2.append(cr.error_sq(form))
        rows[r.passage or f"passage {len(rows) + 1}"] = [
            *map(_sqrt_clip, e2),
            _sqrt_clip(_mean_finite(e2)),
        ]
    pooled = [num[c] / den[c] if den[c] > 0 else math.nan for c in channels]
    rows["all"] = [*map(_sqrt_clip, pooled), _sqrt_clip(_mean_finite(pooled))]
    return pd.DataFrame.from_dict(rows, orient="index", columns=[*channels, "all"])


def combined_error(residuals: Sequence[PassageResidual], form: str = "time") -> dict[str, float]:
    """``{channel: pooled error, "all": error over all channels}``: the report's
    ``error_before`` / ``error_after`` (the ``"all"`` row of :func:`error_table`)."""
    row = error_table(residuals, form).loc["all"]
    return {str(k): float(v) for k, v in row.items()}

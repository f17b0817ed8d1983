"""The profile-unknown form on the periodogram's statistics (Whittle likelihood).

With only the track's PSD declared, one profile draw of the model cannot be compared with the
record sample by sample, nor band by band without the scatter of one draw (issue 21). The
statistics of a spectrum are known instead: an ordinate of the (tapered) periodogram of a
stationary series is, to first order, ``I_k = S_k E_k`` with ``E_k`` exponential of mean 1
(``chi^2_2 / 2``), independent between ordinates two Fourier frequencies apart, about the
expected spectrum ``S_k`` (Whittle 1953; Percival and Walden 1993, ch. 6). The log-likelihood
of the record is then ``-sum_k (log S_k + I_k / S_k)``; its deviance from the saturated model
(``S_k = I_k``) is a sum of terms

    d_k = 2 (x_k - 1 - log x_k),      x_k = I_k / S_k,

each a least-squares square once written as the signed root ``r_k = sign(x_k - 1) sqrt(d_k)``
(smooth at ``x_k = 1``, where ``r_k ~ x_k - 1``), so the loop's Gauss-Newton screening and its
bounded :func:`scipy.optimize.least_squares` fit (:mod:`vbi.loop.fit`) minimise the deviance,
i.e. maximise the Whittle likelihood. For a clean record ``E[d_k] = 2 gamma`` (Euler's
constant: ``E[log E_k] = -gamma``); a spectrum off by a factor ``a`` in every ordinate gives
``E[d_k] = 2 gamma + 2 (a - 1 - log a)``, so the error of a channel

    e^2 = mean_k d_k - E_clean[d_k]  ~  (log a)^2

is the RMS log-spectral mismatch in nepers of power (``4.34 e`` dB).

**Expected spectrum.** From an ensemble: the model's periodograms of ``K`` profile draws
(fixed seeds, the same for every parameter vector: common random numbers keep the finite
differences smooth), averaged and smoothed over ``2 m + 1`` Fourier frequencies, plus the
white sensor-noise spectrum ``2 sigma^2 / fs``. This holds for every channel, the part that
moves onto the bridge (non-stationary) as well as the vehicle's stationary response; the
linearized Diagram (``vbi spectrum``) is not used.

**The ensemble's own scatter.** ``S_k`` is estimated: a mean of ``K (2 m + 1)`` ordinates of
``nu / 2`` independent ones' worth (adjacent ordinates of a Hann-tapered periodogram correlate,
:func:`ensemble_dof`), so ``S_hat_k ~ S_k chi^2_nu / nu`` and the ratio ``u_k = I_k / S_hat_k``
is ``F(2, nu)``-distributed, not exponential: ``E[1 / S_hat]`` exceeds ``1 / S`` by ``nu / (nu -
2)`` (15 % for three draws), and the exponential likelihood would bias a fitted level by as
much. The terms are therefore the ``F(2, nu)`` deviance

    d_k = 2 [(nu / 2 + 1) log((nu + 2 u_k) / (nu + 2)) - log u_k],

which tends to the exponential one as ``nu -> inf``, is 0 at ``u_k = 1`` and has its clean
expectation :func:`clean_deviance` (``2 gamma`` for ``nu -> inf``).

**Band.** Ordinates ``2, 4, ...`` below the Nyquist frequency where the record's smoothed
periodogram is at least twice the noise spectrum (the signal above the noise), decided from
the record alone, so that every model of a fit is judged on the same ordinates.

**Resolution.** A level factor on the signal part, ``S_k = e^delta S_model,k + S_noise,k``,
has Fisher information ``nu / (nu + 4) sum_k w_k^2`` with ``w_k = S_model,k / S_k`` (the
information of the log-scale of ``F(2, nu)``; 1 per exponential ordinate): ``sd(delta) =
sqrt((nu + 4) / (nu M_eff))``, ``M_eff = sum w^2`` over every channel and passage
(:func:`level_resolution`). What the loop *claims* is coarser: a change must pass its gates,
raise ``e_all^2`` past the clean-data quantile and give a fit's gain past the chance threshold;
the expected rise per ordinate is closed form (:func:`expected_deviance_rise`), so the stated
claimable change is the one whose rise meets the larger gate (:func:`level_resolution`).

References
----------
Whittle, P. (1953) Estimation and information in stationary time series, Arkiv for Matematik
2(5), 423-434. Percival, D.B., Walden, A.T. (1993) Spectral Analysis for Physical Applications,
Cambridge University Press, ch. 6 (statistics of the tapered periodogram). McCullagh, P.,
Nelder, J.A. (1989) Generalized Linear Models, 2nd ed., sec. 2.4 (deviance residuals).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import quad
from scipy.signal import get_window, periodogram

from vbi.loop.residual import (
    PassageResidual,
    align,
    band_table,
    noise_psd,
    passage_residual,
    welch_psd,
)

__all__ = [
    "CLEAN_DEVIANCE",
    "WhittleTerms",
    "clean_deviance",
    "deviance",
    "deviance_residuals",
    "ensemble_dof",
    "expected_deviance_rise",
    "expected_spectrum",
    "level_error_sq",
    "level_resolution",
    "level_scores",
    "residual_slopes",
    "tapered_periodogram",
    "whittle_residual",
    "whittle_terms",
    "with_level",
]

#: ``E[2 (E - 1 - log E)]`` for ``E`` exponential of mean 1: ``2 gamma`` (Euler's constant)
CLEAN_DEVIANCE = 2.0 * 0.5772156649015329
#: half-width ``m`` of the smoothing of the ensemble spectrum [Fourier frequencies]
SMOOTH_BINS = 1
#: the record's smoothed periodogram over the noise spectrum above which an ordinate is used
MIN_SIGNAL_TO_NOISE = 3.0


def tapered_periodogram(x: ArrayLike, fs: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """One-sided Hann-tapered periodogram of the whole record ``x`` (``(n,)`` or ``(n, m)``,
    sampled at ``fs`` [Hz], the mean removed): the Fourier frequencies ``j fs / n`` [Hz] and the
    ordinates [unit^2/Hz], whose expectation for white noise of variance ``sigma^2`` is
    ``2 sigma^2 / fs`` (:func:`vbi.loop.residual.welch_psd` with one segment of the whole
    record)."""
    arr = np.asarray(x, dtype=float)
    return periodogram(arr, fs=fs, window="hann", detrend="constant", axis=0)


def deviance(
    periodogram_: ArrayLike, expected: ArrayLike, nu: float = math.inf
) -> NDArray[np.float64]:
    """Deviance terms of ``u = I_k / S_k``: ``2 (u - 1 - log u)`` (exponential ordinates,
    ``nu = inf``) or the ``F(2, nu)`` form of the module docstring (an estimated ``S_k`` of
    ``nu`` degrees of freedom); >= 0, 0 at ``u = 1``."""
    u = np.maximum(np.asarray(periodogram_, float), 1e-300) / np.asarray(expected, float)
    if not math.isfinite(nu):
        return 2.0 * (u - 1.0 - np.log(u))
    return 2.0 * ((0.5 * nu + 1.0) * np.log1p(2.0 * (u - 1.0) / (nu + 2.0)) - np.log(u))


def deviance_residuals(
    periodogram_: ArrayLike, expected: ArrayLike, nu: float = math.inf
) -> NDArray[np.float64]:
    """Signed square roots ``r_k = sign(u - 1) sqrt(d_k)`` of :func:`deviance`:
    ``sum r_k^2`` is the deviance, and ``r_k = (u - 1) sqrt(nu / (nu + 2)) + O((u - 1)^2)``
    near ``u = 1`` (smooth there: Gauss-Newton applies)."""
    u = np.maximum(np.asarray(periodogram_, float), 1e-300) / np.asarray(expected, float)
    d = np.maximum(deviance(periodogram_, expected, nu), 0.0)
    return np.sign(u - 1.0) * np.sqrt(d)


def residual_slopes(
    periodogram_: ArrayLike, expected: ArrayLike, nu: float = math.inf
) -> NDArray[np.float64]:
    """``d r_k / d log S_k`` of :func:`deviance_residuals` at fixed ``I_k``: a model change
    moves the residual of ordinate ``k`` by this slope times ``d log S_k``, so a Jacobian row
    of the Whittle form is ``g(u_k) s_k``, ``s_k`` the model's (record-free) change of ``log
    S_k`` and ``g`` this slope at the record's ratio ``u_k = I_k / S_k``.

    ``g = -nu (u - 1) / ((nu + 2 u) r)`` (``-(u - 1) / r`` for exponential ordinates, ``nu =
    inf``), ``-sqrt(nu / (nu + 2))`` at ``u = 1``; always negative. ``r g`` is minus the
    score of ``log S_k`` (half the deviance's derivative), of mean zero on clean ordinates
    (``E[u - 1] = 0`` for exponential ones): a clean record's residual is uncorrelated with
    its *own* Jacobian, not with another record's, whose rows carry the other ``g(u_k)``
    (the chance gains of :mod:`vbi.loop.driver` project each clean draw on its own rows).
    """
    u = np.maximum(np.asarray(periodogram_, float), 1e-300) / np.asarray(expected, float)
    r = deviance_residuals(periodogram_, expected, nu)
    share = 1.0 if not math.isfinite(nu) else nu / (nu + 2.0 * u)
    limit = -1.0 if not math.isfinite(nu) else -math.sqrt(nu / (nu + 2.0))
    near = np.abs(u - 1.0) < 1e-6
    with np.errstate(divide="ignore", invalid="ignore"):
        g = -share * (u - 1.0) / r
    return np.where(near, limit, g)


@lru_cache(maxsize=256)
def _clean_deviance(nu: float) -> float:
    if not math.isfinite(nu):
        return CLEAN_DEVIANCE

    def term(u: float) -> float:  # d(u) times the F(2, nu) density
        d = 2.0 * ((0.5 * nu + 1.0) * math.log1p(2.0 * (u - 1.0) / (nu + 2.0)) - math.log(u))
        return d * (1.0 + 2.0 * u / nu) ** (-(0.5 * nu + 1.0))

    return float(quad(term, 0.0, 1.0)[0] + quad(term, 1.0, math.inf)[0])


def clean_deviance(nu: float = math.inf) -> float:
    """``E[d_k]`` of a clean ordinate: ``u ~ F(2, nu)`` (``2 gamma`` for ``nu = inf``)."""
    return _clean_deviance(round(float(nu), 3) if math.isfinite(nu) else math.inf)


@lru_cache(maxsize=64)
def _taper_correlation(n: int, lags: int) -> tuple[float, ...]:
    w2 = get_window("hann", n) ** 2
    c = np.abs(np.fft.fft(w2)[: lags + 1]) ** 2 / np.sum(w2) ** 2
    return tuple(float(x) for x in c)


def ensemble_dof(n_samples: int, draws: int, smooth_bins: int = SMOOTH_BINS) -> float:
    """Degrees of freedom ``nu`` of the expected spectrum of :func:`expected_spectrum`:
    ``2 / var(S_hat / S)`` with ``var = sum_{i,j} rho_|i-j| / (K (2 m + 1)^2)`` over the
    smoothing window, ``rho_l = |sum_t w_t^2 e^(-2 pi i l t / n)|^2 / (sum_t w_t^2)^2`` the
    correlation of Hann-tapered periodogram ordinates ``l`` apart (0.44 at ``l = 1``, 0.03 at
    ``l = 2``; Percival and Walden 1993, sec. 6.6)."""
    m = int(smooth_bins)
    rho = _taper_correlation(int(n_samples), 2 * m)
    lag = np.abs(np.subtract.outer(np.arange(2 * m + 1), np.arange(2 * m + 1)))
    var = float(np.sum(np.asarray(rho)[lag])) / (draws * (2 * m + 1) ** 2)
    return 2.0 / var


def _smooth(p: NDArray[np.float64], m: int) -> NDArray[np.float64]:
    """Running mean over ``2 m + 1`` ordinates along axis 0 (shorter windows at the ends)."""
    if m <= 0:
        return p
    kernel = np.ones(2 * m + 1)
    flat = p.reshape(p.shape[0], -1)
    num = np.apply_along_axis(lambda c: np.convolve(c, kernel, mode="same"), 0, flat)
    den = np.convolve(np.ones(p.shape[0]), kernel, mode="same")[:, None]
    return (num / den).reshape(p.shape)


def expected_spectrum(
    draw_periodograms: ArrayLike, noise: ArrayLike | float = 0.0, *, smooth_bins: int = SMOOTH_BINS
) -> NDArray[np.float64]:
    """Expected periodogram of a record from ``K`` model draws: their mean, smoothed over
    ``2 smooth_bins + 1`` Fourier frequencies, plus the noise spectrum.

    Parameters
    ----------
    draw_periodograms : array_like, (K, nf) or (K, nf, m)
        :func:`tapered_periodogram` of each draw.
    noise : array_like or float
        Noise spectrum on the same grid (:func:`vbi.loop.residual.noise_psd`).
    """
    mean = np.mean(np.asarray(draw_periodograms, float), axis=0)
    return _smooth(mean, smooth_bins) + np.asarray(noise, float)


@dataclass(frozen=True, eq=False)
class WhittleTerms:
    """Whittle terms of one channel in one passage (module docstring).

    Attributes
    ----------
    frequency_hz : numpy.ndarray
        The used ordinates' frequencies [Hz].
    periodogram, expected, noise : numpy.ndarray
        ``I_k`` of the record, ``S_k`` of the model (noise included) and the noise part
        [unit^2/Hz] on them.
    draws : int
        ``K``, the model's profile draws.
    dof : float
        ``nu`` of the expected spectrum (:func:`ensemble_dof`; inf: known exactly).
    """

    frequency_hz: NDArray[np.float64]
    periodogram: NDArray[np.float64]
    expected: NDArray[np.float64]
    noise: NDArray[np.float64]
    draws: int
    dof: float = math.inf

    @property
    def n_ordinates(self) -> int:
        """Ordinates used (the band the channel resolves)."""
        return int(self.frequency_hz.size)

    @property
    def residuals(self) -> NDArray[np.float64]:
        """:func:`deviance_residuals` on the used ordinates."""
        return deviance_residuals(self.periodogram, self.expected, self.dof)

    @property
    def slopes(self) -> NDArray[np.float64]:
        """:func:`residual_slopes` on the used ordinates."""
        return residual_slopes(self.periodogram, self.expected, self.dof)

    @property
    def clean_deviance(self) -> float:
        """``E[d_k]`` of a clean ordinate (:func:`clean_deviance` of :attr:`dof`)."""
        return clean_deviance(self.dof)

    @property
    def excess_deviance(self) -> float:
        """``sum_k (d_k - E_clean[d_k])``: 0 in expectation for a perfect model."""
        d = deviance(self.periodogram, self.expected, self.dof)
        return float(np.sum(d - self.clean_deviance))

    @property
    def level_information(self) -> float:
        """``nu / (nu + 4) sum_k w_k^2``, ``w_k`` the model's signal share of ``S_k`` (module
        docstring)."""
        w = 1.0 - self.noise / self.expected
        factor = 1.0 if not math.isfinite(self.dof) else self.dof / (self.dof + 4.0)
        return factor * float(np.sum(w * w))


def whittle_terms(
    record: ArrayLike,
    draws: Sequence[ArrayLike],
    fs: float,
    noise_rms: float,
    *,
    smooth_bins: int = SMOOTH_BINS,
    min_snr: float = MIN_SIGNAL_TO_NOISE,
    frequencies_hz: ArrayLike | None = None,
) -> WhittleTerms:
    """Whittle terms of a record against ``K`` model draws on the same time base.

    Parameters
    ----------
    record : array_like, (n,)
        The measured series (uniform sampling ``fs``).
    draws : sequence of array_like, (n,)
        The model's series of each profile draw at the same times.
    fs : float
        Sampling rate [Hz].
    noise_rms : float
        The record's sensor-noise standard deviation.
    smooth_bins, min_snr
        :data:`SMOOTH_BINS`, :data:`MIN_SIGNAL_TO_NOISE`.
    frequencies_hz : array_like, optional
        Use these Fourier frequencies [Hz] instead of the band the record decides: the
        ordinates of the measured record, for a clean synthetic record of the calibration,
        so that its error and its chance gains are the same measure on the same ordinates.
    """
    f, i_rec = tapered_periodogram(record, fs)
    i_mod = np.array([tapered_periodogram(d, fs)[1] for d in draws])
    pn = noise_psd(noise_rms, fs, f)
    s = expected_spectrum(i_mod, pn, smooth_bins=smooth_bins)
    j = np.arange(f.size)
    # every other ordinate from 2 (the taper's leakage of the mean reaches ordinate 1), below
    # the Nyquist frequency, where the record's smoothed periodogram stands above the noise
    level = _smooth(i_rec, 2 * smooth_bins + 2)
    use = (j >= 2) & (j % 2 == 0) & (j < f.size - 1) & (level >= min_snr * pn)
    if frequencies_hz is not None:
        idx = np.rint(np.asarray(frequencies_hz, float) / (f[1] - f[0])).astype(int)
        use = np.zeros(f.size, bool)
        use[idx[(idx >= 0) & (idx < f.size)]] = True
    s_use = np.maximum(s[use], 1e-300)
    nu = ensemble_dof(np.shape(record)[0], len(draws), smooth_bins)
    return WhittleTerms(f[use], i_rec[use], s_use, np.minimum(pn[use], s_use), len(draws), nu)


def whittle_residual(
    measured: pd.DataFrame,
    simulated: Sequence[pd.DataFrame],
    columns: Mapping[str, str],
    noise_rms: Mapping[str, float | None] | None = None,
    *,
    passage: str = "",
    frequencies_hz: Mapping[str, ArrayLike] | None = None,
) -> PassageResidual:
    """:func:`vbi.loop.residual.passage_residual` of a record against an ensemble of model
    draws: the model's Welch spectrum and band table are the draws' mean, and each channel
    carries its :class:`WhittleTerms` (``ChannelResidual.whittle``).

    Parameters
    ----------
    measured : pandas.DataFrame
        Measured channels indexed by time [s].
    simulated : sequence of pandas.DataFrame
        The model's ``Result.data`` of each profile draw (``K >= 1``).
    columns, noise_rms, passage
        As :func:`vbi.loop.residual.passage_residual`.
    frequencies_hz : mapping, optional
        Per channel, the ordinates to use (:func:`whittle_terms`).
    """
    if not simulated:
        raise ValueError("whittle_residual needs at least one model draw")
    first = passage_residual(measured, simulated[0], columns, noise_rms, passage=passage)
    aligned = [first.aligned] + [align(measured, d, columns) for d in simulated[1:]]
    n = min(a.measured.shape[0] for a in aligned)
    m = first.aligned.measured.to_numpy(float)[:n]
    sims = [a.simulated.to_numpy(float)[:n] for a in aligned]
    fs = first.aligned.sample_rate_hz
    channels = {}
    for j, (name, cr) in enumerate(first.channels.items()):
        nperseg = 2 * (cr.frequency_hz.size - 1)
        welch = [welch_psd(s[:, j], fs, nperseg=min(nperseg, n))[1] for s in sims]
        ps = np.mean(welch, axis=0) if welch[0].shape == cr.psd_model.shape else cr.psd_model
        bands = band_table(cr.frequency_hz, cr.psd_measured, ps, cr.psd_noise)
        clean = np.maximum(bands["signal_power"].to_numpy(), 0.0)
        model = bands["model_power"].to_numpy()
        use = None if frequencies_hz is None else frequencies_hz.get(name)
        terms = whittle_terms(
            m[:, j], [s[:, j] for s in sims], fs, cr.noise_rms, frequencies_hz=use
        )
        channels[name] = replace(
            cr,
            psd_model=ps,
            bands=bands,
            spectral_mismatch=float(np.sum((np.sqrt(clean) - np.sqrt(model)) ** 2)),
            spectral_power=float(np.sum(clean)),
            whittle=terms,
        )
    return PassageResidual(first.passage, first.aligned, channels)


#: Gauss-Legendre nodes of the clean ratio's expectation in :func:`expected_deviance_rise`
#: (on the probability scale; 0.03 % from adaptive quadrature at a 5 % level change, nu = 11)
RISE_NODES = 128


@lru_cache(maxsize=64)
def _clean_ratio_nodes(nu: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Quantiles ``u(p) = (nu / 2) (p^(-2 / nu) - 1)`` of ``F(2, nu)`` (its survival function
    is ``(1 + 2 u / nu)^(-nu / 2)``) at Gauss-Legendre nodes ``p`` on (0, 1), and weights."""
    x, w = np.polynomial.legendre.leggauss(RISE_NODES)
    p = 0.5 * (x + 1.0)
    return 0.5 * nu * np.expm1(-2.0 / nu * np.log(p)), 0.5 * w


def expected_deviance_rise(a: ArrayLike, nu: float = math.inf) -> NDArray[np.float64]:
    """Expected rise of a clean ordinate's deviance when the record's spectrum is ``a`` times
    the model's: ``E[d(a U)] - E[d(U)]``, ``U`` the clean ratio.

    For exponential ordinates (``nu = inf``) it is closed form: ``u = a E`` with ``E``
    exponential of mean 1 gives ``E[d] = 2 (a E[E] - 1 - log a - E[log E]) = 2 (a - 1 - log a)
    + 2 gamma`` (``E[log E] = -gamma``; Whittle 1953, Percival and Walden 1993, ch. 6), so
    ``n`` ordinates scaled by ``a`` raise the deviance by ``2 n (a - 1 - log a)`` in
    expectation. For ``U ~ F(2, nu)`` (an expected spectrum estimated with ``nu`` degrees of
    freedom, :func:`ensemble_dof`) the rise is the difference of the expectations of the
    ``F(2, nu)`` deviance, integrated over the quantiles of ``U`` (:data:`RISE_NODES`):
    about ``nu / (nu + 4)`` times the exponential one for small ``log a`` (the Fisher
    information of the log-scale), 0.69 of it at ``a = e^0.35``, ``nu = 11``.
    """
    arr = np.asarray(a, float)
    if not math.isfinite(nu):
        return 2.0 * (arr - 1.0 - np.log(arr))
    u, w = _clean_ratio_nodes(round(float(nu), 3))
    one = np.ones_like(u)
    clean = float(w @ deviance(u, one, nu))
    scaled = deviance(arr[..., None] * u, one, nu)
    return scaled @ w - clean


def level_error_sq(
    residuals: Sequence[PassageResidual], delta: float, n_channels: int | None = None
) -> float:
    """Expected rise of ``e_all^2`` (the whittle error) when the signal's power level changes
    by ``delta`` nepers on clean records: per ordinate the ratio becomes ``a_k = 1 + w_k
    (e^delta - 1)`` (``w_k`` the model's signal share of ``S_k``) and ``E[d_k]`` rises by
    :func:`expected_deviance_rise` of ``a_k`` at the terms' ``dof``; averaged per channel over
    its ordinates of all passages, then over the channels that have ordinates (as ``e_all``),
    or over ``n_channels`` (those without add 0: the rise of ``|r|^2`` of
    :meth:`vbi.loop.fit.Objective.vector`, whose weights are ``1 / sqrt(C M_c)``)."""
    per: dict[str, list[NDArray[np.float64]]] = {}
    for r in residuals:
        for c, cr in r.channels.items():
            t = cr.whittle
            if t is not None and t.n_ordinates:
                a = 1.0 + (1.0 - t.noise / t.expected) * math.expm1(delta)
                per.setdefault(c, []).append(expected_deviance_rise(a, getattr(t, "dof", math.inf)))
    if not per:
        return 0.0
    rises = [float(np.mean(np.concatenate(v))) for v in per.values()]
    return float(np.sum(rises)) / (n_channels or len(rises))


def with_level(residuals: Sequence[PassageResidual], delta: float) -> list[PassageResidual]:
    """The residuals with each channel's expected spectrum's signal part scaled by
    ``e^delta``, ``S_k -> e^delta (S_k - N_k) + N_k`` (the noise part ``N_k`` kept): the
    model of a power level changed by ``delta`` nepers, without a simulation (for the level
    direction of :meth:`vbi.loop.fit.Objective.vector`)."""
    g = math.exp(delta)
    out = []
    for r in residuals:
        channels = {
            c: cr
            if cr.whittle is None
            else replace(
                cr,
                whittle=replace(
                    cr.whittle,
                    expected=g * (cr.whittle.expected - cr.whittle.noise) + cr.whittle.noise,
                ),
            )
            for c, cr in r.channels.items()
        }
        out.append(replace(r, channels=channels))
    return out


def _smallest_level(rise: Callable[[float], float], need: float, sign: float) -> float:
    """The smallest ``|delta|`` [Np] of sign ``sign`` with ``rise(delta) >= need`` (bisection:
    the rise grows with ``|delta|``); inf if 5 Np (21.7 dB) do not reach it."""
    lo, hi = 0.0, 5.0
    if need <= 0.0:
        return 0.0
    if rise(sign * hi) < need:
        return math.inf
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if rise(sign * mid) < need else (lo, mid)
    return hi


def level_resolution(
    residuals: Sequence[PassageResidual],
    excess: float,
    threshold: float = 0.0,
    n_channels: int | None = None,
) -> tuple[float, float]:
    """The smallest level change of the signal the Whittle form resolves, and the loop claims.

    A change of the signal's power level by ``delta`` nepers is claimed when it passes both
    gates of the loop, in expectation (:func:`level_error_sq`, the closed form of
    :func:`expected_deviance_rise` per ordinate): it raises ``e_all^2`` past the clean-data
    level, by ``excess``, so that the loop screens at all; and fitting it lowers ``|r|^2`` by
    more than the chance threshold (the expected gain of the fit is the rise it removes).

    Parameters
    ----------
    residuals : sequence of PassageResidual
        From :func:`whittle_residual` (every channel and passage).
    excess : float
        The rise of ``e_all^2`` above the clean records' mean that the loop's clean-data level
        lets through: its quantile of the clean draws' ``e_all^2`` (whose mean is 0: the
        calibration's offsets are that mean per channel).
    threshold : float
        The chance threshold on ``|r|^2`` the acceptance applies (margin times the largest
        chance gain of the clean draws).
    n_channels : int, optional
        The channels of ``|r|^2`` (:func:`level_error_sq`).

    Returns
    -------
    sd_db, claimed_db : float
        ``sd(delta)`` of the power level (module docstring), and the smallest ``|delta|``
        that passes both gates for an increase and for a decrease alike (the larger of the
        two: a decrease raises the deviance less), in dB of power (``10 log10 e`` per neper).
    """
    info = 0.0
    for r in residuals:
        for cr in r.channels.values():
            if cr.whittle is not None:
                info += cr.whittle.level_information
    if info <= 0.0:
        return math.inf, math.inf
    sd = math.sqrt(1.0 / info)

    def e2(d: float) -> float:
        return level_error_sq(residuals, d)

    def r2(d: float) -> float:
        return level_error_sq(residuals, d, n_channels)

    claimed = max(
        max(_smallest_level(e2, excess, s), _smallest_level(r2, threshold, s)) for s in (1, -1)
    )
    db = 10.0 / math.log(10.0)
    return sd * db, claimed * db


def level_scores(
    periodogram_: ArrayLike, expected: ArrayLike, nu: float = math.inf
) -> NDArray[np.float64]:
    """Score of the log-level of each ordinate, ``d log L / d log a`` at ``a = 1`` for ``I_k =
    a S_k U_k``: ``u - 1`` for exponential ordinates, ``nu (u - 1) / (nu + 2 u)`` for ``U ~
    F(2, nu)`` (bounded by ``nu / 2``: one outlying ordinate cannot dominate); mean 0 on clean
    ordinates, variance the Fisher information ``1`` or ``nu / (nu + 4)`` (module docstring).
    It is ``-r g`` of :func:`deviance_residuals` and :func:`residual_slopes`."""
    u = np.maximum(np.asarray(periodogram_, float), 1e-300) / np.asarray(expected, float)
    if not math.isfinite(nu):
        return u - 1.0
    return nu * (u - 1.0) / (nu + 2.0 * u)

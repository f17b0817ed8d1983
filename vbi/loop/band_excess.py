"""Band-local level changes of the Whittle form: a scan over windows and its calibration.

The global error ``e_all`` of the profile-unknown form averages the deviance over every
ordinate of every channel, so a change confined to a narrow band of one channel is diluted
below the clean-data level (issue 21: a car-body bending at 9.5 Hz raising nine of the body
channel's 150 ordinates by factors 2-5 left ``e_all`` at 0.311 against the level 0.371). The
locally most powerful test of a level change in a window is the sum of the ordinates' scores
(:func:`vbi.loop.whittle.level_scores`); :func:`band_scan` takes its largest standardized
value over the windows of a channel, and :func:`band_gate` compares it per channel with the
same maximum on the loop's clean draws through the law of maxima
(:func:`gumbel_exceedance`), with a Bonferroni correction over the channels.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vbi.loop.residual import PassageResidual
from vbi.loop.signatures import LineFamily
from vbi.loop.whittle import level_scores

__all__ = [
    "BandExcess",
    "BandGate",
    "band_family",
    "band_gate",
    "band_scan",
    "gumbel_exceedance",
    "window_score",
]

#: half-width of the band scan's windows relative to their centre frequency: the half-power
#: band ``2 zeta f`` of a mode of up to 4 % damping (at least the channel's ordinate spacing)
SCAN_HALF_WIDTH = 0.04
#: the band gate's share of the clean records' false-alarm rate ``1 - quantile``
GATE_SHARE = 0.2
#: Euler's constant: the mean of the standard Gumbel law
EULER_GAMMA = 0.5772156649015329


@dataclass(frozen=True)
class BandExcess:
    """The most significant band-local level change of the record against the model.

    Attributes
    ----------
    channel : str
    low_hz, high_hz : float
        The window [Hz] (the same in every passage: a feature that does not move with speed).
    z : float
        Its standardized score ``sum_k s_k / sqrt(sum_k info_k)`` (:func:`level_scores`):
        about N(0, 1) on clean ordinates for one window; positive where the record has power
        the model lacks.
    n_ordinates : int
        Ordinates in the window over all passages.
    centre_hz : float
        The window's centre [Hz].
    ratio_db : float
        ``10 log10`` of the mean ratio ``I_k / S_k`` over the window.
    """

    channel: str
    low_hz: float
    high_hz: float
    z: float
    n_ordinates: int
    centre_hz: float = math.nan
    ratio_db: float = math.nan


def _channel_scores(
    residuals: Sequence[PassageResidual], channels: Sequence[str] | None
) -> dict[str, tuple[NDArray, NDArray, NDArray, float, NDArray]]:
    """Per channel with Whittle terms, pooled over the passages and sorted by frequency: the
    ordinates' frequencies [Hz], level scores (:func:`level_scores`), their information, the
    largest ordinate spacing [Hz] and the ratios ``I / S``."""
    by: dict[str, list[tuple[NDArray, NDArray, NDArray, float, NDArray]]] = {}
    for r in residuals:
        for c, cr in r.channels.items():
            t = cr.whittle
            if t is None or not t.n_ordinates or (channels is not None and c not in channels):
                continue
            nu = getattr(t, "dof", math.inf)
            info = 1.0 if not math.isfinite(nu) else nu / (nu + 4.0)
            spacing = float(np.min(np.diff(t.frequency_hz))) if t.n_ordinates > 1 else 0.0
            s = level_scores(t.periodogram, t.expected, nu)
            u = t.periodogram / t.expected
            by.setdefault(c, []).append((t.frequency_hz, s, np.full(s.size, info), spacing, u))
    out = {}
    for c, parts in by.items():
        f = np.concatenate([p[0] for p in parts])
        order = np.argsort(f, kind="stable")
        out[c] = (
            f[order],
            np.concatenate([p[1] for p in parts])[order],
            np.concatenate([p[2] for p in parts])[order],
            max(p[3] for p in parts),
            np.concatenate([p[4] for p in parts])[order],
        )
    return out


def window_score(
    residuals: Sequence[PassageResidual], channel: str, low_hz: float, high_hz: float
) -> float:
    """The standardized score ``z`` of a level change on ``channel``'s ordinates in
    ``[low_hz, high_hz]`` (every passage pooled, as :func:`band_scan` scores its windows): how
    a fitted model leaves a window the gate found. NaN without ordinates there."""
    parts = _channel_scores(residuals, [channel]).get(channel)
    if parts is None:
        return math.nan
    f, s, info = parts[0], parts[1], parts[2]
    inside = (f >= low_hz) & (f <= high_hz)
    if not inside.any():
        return math.nan
    return float(np.sum(s[inside]) / math.sqrt(float(np.sum(info[inside]))))


def band_scan(
    residuals: Sequence[PassageResidual],
    channels: Sequence[str] | None = None,
    half_width: float = SCAN_HALF_WIDTH,
) -> BandExcess | None:
    """The largest ``|z|`` of a band-local level change over every channel and window.

    A level factor ``a`` on the ordinates of a window (a resonance the model lacks, a band the
    model over-predicts) has the locally most powerful test ``sum_k s_k`` (the score of
    ``log a``, :func:`level_scores`), of variance ``sum_k info_k`` on clean ordinates. The
    global error ``e_all`` dilutes such a change by the channel's whole band and the other
    channels (issue 21: a car-body bending raising nine of 150 ordinates of one channel of
    four by a factor 2-5). The windows are centred on each used ordinate of the channel,
    ``half_width`` of the centre frequency either side (at least the channel's ordinate
    spacing, so that every passage has an ordinate in it), pooled over the passages.
    The maximum over windows is not N(0, 1): the loop calibrates it on its clean draws
    (:func:`vbi.loop.driver.run_loop`).

    Returns
    -------
    BandExcess or None
        None when no channel has Whittle terms.
    """
    best: BandExcess | None = None
    for c, (f, s, info, spacing, u) in _channel_scores(residuals, channels).items():
        cs = np.concatenate([[0.0], np.cumsum(s)])
        ci = np.concatenate([[0.0], np.cumsum(info)])
        hw = np.maximum(half_width * f, spacing)
        lo = np.searchsorted(f, f - hw, side="left")
        hi = np.searchsorted(f, f + hw, side="right")
        z = (cs[hi] - cs[lo]) / np.sqrt(np.maximum(ci[hi] - ci[lo], 1e-300))
        k = int(np.argmax(np.abs(z)))
        if best is None or abs(z[k]) > abs(best.z):
            ratio = float(np.mean(u[lo[k] : hi[k]]))
            best = BandExcess(
                c,
                float(f[lo[k]]),
                float(f[hi[k] - 1]),
                float(z[k]),
                int(hi[k] - lo[k]),
                float(f[k]),
                10.0 * math.log10(max(ratio, 1e-300)),
            )
    return best


#: Monte Carlo replicates of the Gumbel pivot in :func:`gumbel_exceedance`
PIVOT_REPLICATES = 40_000


@lru_cache(maxsize=32)
def _gumbel_pivot(n: int) -> NDArray[np.float64]:
    """Sorted replicates of ``T = (X - mu_hat) / beta_hat`` for ``n + 1`` standard Gumbel
    values, the moments' estimates from the first ``n`` (its law does not depend on the true
    location and scale; a fixed seed: deterministic)."""
    x = np.random.default_rng(20261224).gumbel(size=(PIVOT_REPLICATES, n + 1))
    beta = np.std(x[:, :n], axis=1, ddof=1) * math.sqrt(6.0) / math.pi
    mu = np.mean(x[:, :n], axis=1) - EULER_GAMMA * beta
    return np.sort((x[:, n] - mu) / beta)


def gumbel_exceedance(value: float, clean: ArrayLike) -> float:
    """``P(max > value)`` for a maximum whose clean values are ``clean``, by the Gumbel law
    of maxima (Fisher-Tippett; Coles 2001, sec. 3.1) with location and scale estimated from
    ``clean`` by moments (scale ``beta = s sqrt(6) / pi``, location ``mean - gamma beta``).

    Eight clean draws rank a record no better than 1 in 9, and the plug-in law with estimated
    parameters understates the tail (measured: a nominal 5 % gate passed 13 % of clean
    records). The probability is therefore the predictive one: that of the pivot ``T = (X -
    mu_hat) / beta_hat``, whose law depends on the number of clean values only (as Student's
    t for the normal), by :data:`PIVOT_REPLICATES` Monte Carlo replicates, and beyond their
    largest the plug-in law scaled to meet it. 1 with fewer than three clean values or none
    that differ.

    Coles, S. (2001) An Introduction to Statistical Modeling of Extreme Values, Springer.
    """
    x = np.asarray(clean, float)
    x = x[np.isfinite(x)]
    if x.size < 3 or float(np.std(x)) == 0.0:
        return 1.0
    beta = float(np.std(x, ddof=1)) * math.sqrt(6.0) / math.pi
    mu = float(np.mean(x)) - EULER_GAMMA * beta
    t = (float(value) - mu) / beta
    pivot = _gumbel_pivot(int(x.size))
    above = pivot.size - int(np.searchsorted(pivot, t, side="right"))
    if above > 0:
        return above / pivot.size
    last = float(pivot[-1])

    def plug(v: float) -> float:
        return float(-np.expm1(-np.exp(-v)))

    return plug(t) * (1.0 / pivot.size) / plug(last)


@dataclass(frozen=True)
class BandGate:
    """The band-local gate of the loop (module docstring).

    Attributes
    ----------
    excess : BandExcess
        The record's most significant window on the channel of smallest probability.
    clean_max : float
        The largest ``|z|`` of the clean draws on that channel.
    probability : float
        :func:`gumbel_exceedance` of the record's ``|z|`` among the clean draws' on it.
    n_channels : int
        Channels tested (the Bonferroni factor).
    significant : bool
        ``n_channels probability < GATE_SHARE (1 - quantile)``.
    """

    excess: BandExcess
    clean_max: float
    probability: float
    n_channels: int
    significant: bool

    def describe(self) -> str:
        """One line for the loop's log."""
        e = self.excess
        return (
            f"{e.channel} {e.low_hz:.3g}-{e.high_hz:.3g} Hz: band score z = {e.z:+.3g} over "
            f"{e.n_ordinates} ordinates (clean draws' largest |z| on the channel "
            f"{self.clean_max:.3g}; P = {self.probability:.2g} x {self.n_channels} channels)"
        )

    def as_remaining(self) -> dict[str, object]:
        """The entry of the report's unexplained list."""
        e = self.excess
        return {
            "channel": e.channel,
            "kind": "band_excess",
            "band_hz": [round(e.low_hz, 3), round(e.high_hz, 3)],
            "z": round(e.z, 3),
            "clean_max_z": round(self.clean_max, 3),
            "probability": self.probability,
            "scales_with_speed": False,
        }


def band_gate(
    record: Sequence[PassageResidual],
    clean: Sequence[Sequence[PassageResidual]],
    channels: Sequence[str],
    quantile: float = 0.95,
    half_width: float = SCAN_HALF_WIDTH,
) -> BandGate | None:
    """Whether the record has a band-local level change beyond its clean draws'.

    Per channel, the record's largest ``|z|`` (:func:`band_scan`) against the clean draws'
    largest ``|z|`` on the same ordinates (the calibration's records of the current model):
    its :func:`gumbel_exceedance`. The channel of smallest probability is reported, and the
    gate is passed when that probability times the number of channels is below
    :data:`GATE_SHARE` times ``1 - quantile``: the loop's other gate, ``e_all`` past the
    clean-data quantile, already passes ``1 - quantile`` of clean records (more with eight
    draws), and this second look must add only a share of it. Measured on the independent
    half car's clean records (2026-12-24): a lone 3-ordinate window at 59 Hz on the axle
    channel at P = 0.012 x 4 = 0.048 (past 0.05, not past 0.01); its bending at 0.001 x 4.

    Returns
    -------
    BandGate or None
        None without Whittle terms or clean draws.
    """
    best: BandGate | None = None
    names = list(channels)
    for c in names:
        rec = band_scan(record, [c], half_width)
        if rec is None:
            continue
        zs = [b for b in (band_scan(s, [c], half_width) for s in clean) if b is not None]
        if not zs:
            continue
        cl = np.abs([b.z for b in zs])
        p = gumbel_exceedance(abs(rec.z), cl)
        if best is None or p < best.probability:
            sig = len(names) * p < GATE_SHARE * (1.0 - quantile)
            best = BandGate(rec, float(np.max(cl)), p, len(names), sig)
    return best


def band_family(gate: BandGate, speeds_mps: Mapping[str, float]) -> LineFamily:
    """The gate's band as a line family of kind ``"band_excess"`` (the same window in every
    passage ``speeds_mps`` names), so that the candidates read it as they read a
    speed-independent line: the start of a body mode's frequency
    (:func:`vbi.loop.effects.candidates`)."""
    e = gate.excess
    names = tuple(speeds_mps)
    return LineFamily(
        kind="band_excess",
        order=None,
        order_estimate=math.nan,
        frequency_hz=e.centre_hz,
        passages=names,
        speeds_mps=tuple(float(speeds_mps[n]) for n in names),
        frequencies_hz=tuple(e.centre_hz for _ in names),
        channels=(e.channel,),
        order_rms_hz=math.nan,
        constant_rms_hz=0.0,
        speed_exponent=0.0,
        tolerance_hz=0.5 * (e.high_hz - e.low_hz),
        excess_db=e.ratio_db,
        lines=(),
    )

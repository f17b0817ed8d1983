"""Back-calculation of the running-surface excitation from bogie and car-body accelerations.

Seed 000 (Jiang et al. 2019) sec. 3, eqs 27-31: on straight track the bogie's pitch and the
side forces of its guide and stabilizing tyres are neglected, and the vertical equation of a
bogie with two axles of driving tyres (two tyres per axle, left = right) holds one unknown,
the excitation ``z_e(t)`` under the front axle (the rear axle sees it ``tau = 2 s_D / V``
later)::

    m_b z_b'' = 2 K_D (z_e(t) - z_b) + 2 K_D (z_e(t - tau) - z_b)
              + 2 C_D (z_e'(t) - z_b') + 2 C_D (z_e'(t - tau) - z_b')
              - 2 K_S (z_b - z_c) - 2 C_2 (z_b' - z_c'),      C_2 = C_S + C_V sin a

(eq 28 with the front tyres' damper term its eq 29 uses), ``z_b`` the bogie and ``z_c`` the
car-body floor above it (the air springs). Collecting the unknown::

    (2 K_D + 2 C_D d/dt) [z_e(t) + z_e(t - tau)] = g(t)
    g = m_b z_b'' + 4 K_D z_b + 4 C_D z_b' + 2 K_S (z_b - z_c) + 2 C_2 (z_b' - z_c')

Seed 000 integrates this delay equation in Simulink (eqs 29-31: RK4, transport delays, the
result fed back as the next input). Here it is solved in the frequency domain, which is the
same linear equation without the time stepping: the measured accelerations are band-passed
(0.5-10 Hz, sec. 5), resampled (eq 32), integrated (``Z = -A / w^2``), and::

    Z_e(w) = G(w) / [(2 K_D + 2 i w C_D) c(w)],     c(w) = 1 + exp(-i w tau)

The comb ``c`` vanishes at ``f_k = (2k + 1) / (2 tau) = (2k + 1) V / (4 s_D)``: a profile
component of wavelength ``4 s_D / (2k + 1)`` lifts one axle while it drops the other, so it
moves the bogie in pitch only and the bounce equation cannot see it (at 40 km/h with
``s_D = 0.75`` m: 3.7 Hz, inside the band). ``1 / c`` is replaced by its Tikhonov form
``conj(c) / (|c|^2 + eps^2)``: the recovered profile lacks those components in bands of
about ``eps / (2 tau)`` Hz around ``f_k`` instead of amplifying noise there without bound.
``eps = 0.03`` (measured on simulated round trips, ``tests/vbi/test_backcalc.py``): the
one-third octave holding 3.7 Hz at 40 km/h comes out 0.1-1.6 dB low, every other band within
0.2 dB; ``eps = 0.02`` lets the record's start and end ring at ``f_k`` (+2 dB in that band
with 2 s trimmed), ``eps = 0.05`` cuts 1.5-2.2 dB, ``eps = 0.1`` 3-3.6 dB.

The record is zero-padded before the transforms (the convolution is linear, not circular);
its first and last ``trim_s`` seconds, where the band-pass and the comb start and stop, are
dropped from the result.

References
----------
.. [000] Y. Jiang et al., Simplified and relatively precise back-calculation method for the
   pavement excitation of the monorail, Int. J. Pavement Eng. (2019), eqs 27-32, sec. 5.
.. [T] A.N. Tikhonov, V.Y. Arsenin, *Solutions of Ill-Posed Problems*, Winston 1977
   (regularized inverse of a filter with zeros).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import fft as sfft
from scipy import signal

from vbi.track.profile import Profile

__all__ = [
    "BAND_HZ",
    "BackcalcResult",
    "BogieBounce",
    "back_calculate",
    "band_pass",
    "min_duration_s",
    "resample_eq32",
]

#: seed 000 sec. 5: the band that affects the stability of bogies [Hz]
BAND_HZ = (0.5, 10.0)


def _check(name: str, value: float, *, low: float = 0.0, strict: bool = True) -> float:
    v = float(value)
    ok = math.isfinite(v) and (v > low if strict else v >= low)
    if not ok:
        rel = ">" if strict else ">="
        raise ValueError(f"{name} = {value!r}: must be finite and {rel} {low:g}")
    return v


@dataclass(frozen=True)
class BogieBounce:
    """The bogie's parameters in seed 000 eq 28 (names of seed 000 Table 1).

    Attributes
    ----------
    mass_kg : float
        ``m_b``, bogie mass [kg].
    tyre_stiffness_N_per_m : float
        ``K_D``, radial stiffness of one driving tyre [N/m] (two per axle).
    tyre_damping_Ns_per_m : float
        ``C_D``, radial damping of one driving tyre [N s/m].
    air_spring_stiffness_N_per_m : float
        ``K_S``, vertical stiffness of one air spring [N/m] (two per bogie).
    vertical_damping_Ns_per_m : float
        ``C_S + C_V sin a``, vertical damping between bogie and body per side [N s/m].
    half_wheelbase_m : float
        ``s_D``, half the distance between the bogie's two axles [m].
    """

    mass_kg: float
    tyre_stiffness_N_per_m: float
    tyre_damping_Ns_per_m: float
    air_spring_stiffness_N_per_m: float
    vertical_damping_Ns_per_m: float
    half_wheelbase_m: float

    def __post_init__(self) -> None:
        _check("mass_kg", self.mass_kg)
        _check("tyre_stiffness_N_per_m", self.tyre_stiffness_N_per_m)
        _check("tyre_damping_Ns_per_m", self.tyre_damping_Ns_per_m, strict=False)
        _check("air_spring_stiffness_N_per_m", self.air_spring_stiffness_N_per_m, strict=False)
        _check("vertical_damping_Ns_per_m", self.vertical_damping_Ns_per_m, strict=False)
        _check("half_wheelbase_m", self.half_wheelbase_m)

    def delay_s(self, speed_mps: float) -> float:
        """``tau = 2 s_D / V``: the rear axle's lag behind the front one [s]."""
        return 2.0 * self.half_wheelbase_m / _check("speed_mps", speed_mps)


@dataclass(frozen=True, eq=False)
class BackcalcResult:
    """A back-calculated excitation.

    Attributes
    ----------
    profile : Profile
        ``z_e`` on the distance grid of the front axle (``s = s_0 + V t``) [m].
    time_s : ndarray
        Times of the samples [s] (the record's clock, ends trimmed).
    elevation_m : ndarray
        ``z_e(t)`` under the front axle [m], band-limited to ``band_hz``.
    rate_hz : float
        Sample rate of ``time_s`` [Hz].
    delay_s : float
        ``tau = 2 s_D / V`` [s].
    notches_hz : ndarray
        The comb's zeros ``(2k + 1) / (2 tau)`` inside ``band_hz`` [Hz]: the profile there is
        not observable from the bogie's bounce.
    """

    profile: Profile
    time_s: NDArray[np.float64]
    elevation_m: NDArray[np.float64]
    rate_hz: float
    delay_s: float
    notches_hz: NDArray[np.float64]


def _band_gain(w_hz: NDArray[np.float64], rate_hz: float, band_hz: tuple[float, float], order: int):
    """``|H(f)|^2`` of the ``order``-th order Butterworth band-pass: the gain of the filter run
    forward and backward (zero phase)."""
    sos = signal.butter(order, band_hz, btype="bandpass", fs=rate_hz, output="sos")
    _, h = signal.sosfreqz(sos, worN=w_hz, fs=rate_hz)
    return np.abs(h) ** 2


def _check_band(band_hz: tuple[float, float], rate_hz: float) -> tuple[float, float]:
    lo, hi = (float(b) for b in band_hz)
    if not (0.0 < lo < hi < 0.5 * rate_hz):
        raise ValueError(
            f"band_hz = ({lo:g}, {hi:g}) Hz must satisfy 0 < low < high < rate / 2 = "
            f"{0.5 * rate_hz:g} Hz"
        )
    return lo, hi


def min_duration_s(band_hz: tuple[float, float] = BAND_HZ, trim_s: float = 3.0) -> float:
    """Shortest record :func:`back_calculate` takes [s]: ``2 trim_s`` plus two periods of the
    band's lower edge (what is left is at least that long)."""
    return 2.0 * float(trim_s) + 2.0 / float(band_hz[0])


def band_pass(
    x: ArrayLike,
    rate_hz: float,
    band_hz: tuple[float, float] = BAND_HZ,
    order: int = 4,
    *,
    keep_tails: bool = False,
) -> NDArray[np.float64]:
    """Zero-phase Butterworth band-pass (seed 000 sec. 5: 0.5-10 Hz) of a 1-D series.

    The gain ``|H|^2`` of an ``order``-th order design run forward and backward (-6 dB at the
    edges, zero phase), applied to the zero-padded series by FFT: a linear convolution, whose
    ring-out beyond the ends is returned too with ``keep_tails`` (``tail`` samples before and
    after; see ``_tail_samples``).

    Raises
    ------
    ValueError
        A band not inside ``(0, rate_hz / 2)``.
    """
    fs = _check("rate_hz", rate_hz)
    band = _check_band(band_hz, fs)
    x = np.asarray(x, dtype=float)
    tail = _tail_samples(band[0], fs)
    n_fft = sfft.next_fast_len(x.size + 2 * tail, real=True)
    gain = _band_gain(sfft.rfftfreq(n_fft, 1.0 / fs), fs, band, order)
    y = sfft.irfft(sfft.rfft(x, n_fft) * gain, n_fft)
    if not keep_tails:
        return y[: x.size]
    return np.concatenate([y[n_fft - tail :], y[: x.size + tail]])


def _tail_samples(low_hz: float, rate_hz: float) -> int:
    """Samples the band-pass rings on beyond an end: 8 periods of its lower edge."""
    return int(math.ceil(8.0 / low_hz * rate_hz))


def resample_eq32(x: ArrayLike, rate_hz: float, new_rate_hz: float) -> NDArray[np.float64]:
    """Seed 000 eq 32: ``z_2(k) = z_1(round((k - 1) f_1 / f_2) + 1)``, k = 1, 2, ...

    The nearest earlier-or-later sample of the ``rate_hz`` series at each time of the
    ``new_rate_hz`` grid (no interpolation, no anti-aliasing: band-pass first). Samples up to
    the last one of ``x`` are returned.
    """
    f1, f2 = _check("rate_hz", rate_hz), _check("new_rate_hz", new_rate_hz)
    x = np.asarray(x, dtype=float)
    n2 = int(math.floor((x.shape[0] - 1) * f2 / f1 + 1e-9)) + 1
    idx = np.minimum(np.round(np.arange(n2) * f1 / f2).astype(np.intp), x.shape[0] - 1)
    return x[idx]


def _excitation_spectrum(
    acc_b: NDArray[np.float64],
    acc_c: NDArray[np.float64],
    bogie: BogieBounce,
    tau: float,
    fs: float,
    eps: float,
    n_fft: int,
) -> NDArray[np.complex128]:
    """``Z_e(w)`` from the band-passed accelerations (module docstring)."""
    w = 2.0 * np.pi * sfft.rfftfreq(n_fft, 1.0 / fs)
    ab, ac = sfft.rfft(acc_b, n_fft), sfft.rfft(acc_c, n_fft)
    inv_w2 = np.zeros_like(w)
    inv_w2[1:] = -1.0 / w[1:] ** 2  # displacement per acceleration; DC removed by the band
    zb, zc = ab * inv_w2, ac * inv_w2
    iw = 1j * w
    kd, cd = bogie.tyre_stiffness_N_per_m, bogie.tyre_damping_Ns_per_m
    ks, c2 = bogie.air_spring_stiffness_N_per_m, bogie.vertical_damping_Ns_per_m
    g = bogie.mass_kg * ab + (4 * kd + 4 * cd * iw) * zb + (2 * ks + 2 * c2 * iw) * (zb - zc)
    comb = 1.0 + np.exp(-iw * tau)
    return g * np.conj(comb) / ((2 * kd + 2 * cd * iw) * (np.abs(comb) ** 2 + eps**2))


def back_calculate(
    *,
    time_s: ArrayLike,
    bogie_acceleration_mps2: ArrayLike,
    floor_acceleration_mps2: ArrayLike,
    bogie: BogieBounce,
    speed_mps: float,
    front_axle_start_m: float = 0.0,
    band_hz: tuple[float, float] = BAND_HZ,
    rate_hz: float = 100.0,
    regularization: float = 0.03,
    trim_s: float = 3.0,
    spacing_m: float | None = None,
    name: str = "backcalc",
) -> BackcalcResult:
    """Running-surface excitation under a bogie's driving wheels (seed 000 eqs 27-32).

    Parameters
    ----------
    time_s : array_like (n,)
        Increasing sample times of the record [s], uniform to 1 % of the step (the mean step
        is used).
    bogie_acceleration_mps2 : array_like (n,)
        Vertical acceleration at the bogie centre ``z_b''`` [m/s^2] (seed 000 sensor b_1).
    floor_acceleration_mps2 : array_like (n,)
        Vertical acceleration of the car-body floor above the bogie ``z_c''`` [m/s^2]
        (sensor c_1, over the air springs).
    bogie : BogieBounce
        The bogie's parameters (eq 28).
    speed_mps : float
        Constant running speed ``V`` [m/s].
    front_axle_start_m : float
        Arc length of the bogie's front axle at ``t = 0`` [m]: the profile's distance is
        ``front_axle_start_m + V t``.
    band_hz : (float, float)
        Band-pass of the accelerations [Hz] (seed 000: 0.5-10 Hz).
    rate_hz : float
        Rate the band-passed record is resampled to by eq 32 [Hz] (seed 000: 100 Hz); a
        record sampled slower is kept at its own rate. Must exceed ``2 band_hz[1]``.
    regularization : float
        ``eps`` of the comb's Tikhonov inverse (module docstring) [-], in (0, 1).
    trim_s : float
        Dropped from each end of the result [s].
    spacing_m : float, optional
        Distance step of the returned profile [m] (linear interpolation); default ``V /
        rate``.
    name : str
        Name of the profile.

    Returns
    -------
    BackcalcResult

    Raises
    ------
    ValueError
        Inconsistent lengths, a non-uniform or non-increasing time, non-finite values, a rate
        too low for the band, or a record shorter than ``2 trim_s`` plus two of the band's
        longest periods; each message names the argument.
    """
    t = np.asarray(time_s, dtype=float)
    acc_b = np.asarray(bogie_acceleration_mps2, dtype=float)
    acc_c = np.asarray(floor_acceleration_mps2, dtype=float)
    for label, a in (("bogie_acceleration_mps2", acc_b), ("floor_acceleration_mps2", acc_c)):
        if a.shape != t.shape or t.ndim != 1:
            raise ValueError(f"{label} has shape {a.shape}; time_s has {t.shape} (1-D, equal)")
    for label, a in (
        ("time_s", t),
        ("bogie_acceleration_mps2", acc_b),
        ("floor_acceleration_mps2", acc_c),
    ):
        if not np.all(np.isfinite(a)):
            raise ValueError(
                f"{label}: sample {int(np.flatnonzero(~np.isfinite(a))[0])} is not finite"
            )
    if t.size < 3 or np.any(np.diff(t) <= 0.0):
        raise ValueError("time_s must hold 3 or more strictly increasing samples")
    dt = (t[-1] - t[0]) / (t.size - 1)
    if np.max(np.abs(np.diff(t) - dt)) > 1e-2 * dt:
        raise ValueError(f"time_s must be uniformly sampled to 1 % (mean step {dt:g} s)")
    v = _check("speed_mps", speed_mps)
    eps = float(regularization)
    if not (0.0 < eps < 1.0):
        raise ValueError(f"regularization = {regularization!r}: must be in (0, 1)")
    trim = _check("trim_s", trim_s, strict=False)
    record_rate = 1.0 / dt
    lo, hi = _check_band(band_hz, record_rate)
    fs = min(_check("rate_hz", rate_hz), record_rate)
    if fs <= 2.0 * hi:
        raise ValueError(
            f"the record's rate {record_rate:g} Hz (or rate_hz) must exceed twice the band's "
            f"upper edge {hi:g} Hz"
        )
    duration = t[-1] - t[0]
    needed = min_duration_s((lo, hi), trim)
    if duration < needed:
        raise ValueError(
            f"the record lasts {duration:g} s; at least {needed:g} s are needed (2 x trim_s "
            f"= {2 * trim:g} s plus two periods of the band's lower edge {lo:g} Hz)"
        )
    # band-pass at the record's rate with the ring-out on both sides kept (so the series
    # integrates to zero: no 1 / w^2 leakage), then eq 32 (alias-free after the low-pass)
    tail = _tail_samples(lo, record_rate)
    acc = [band_pass(a, record_rate, (lo, hi), keep_tails=True) for a in (acc_b, acc_c)]
    t_first = t[0] - tail / record_rate
    if fs < record_rate:
        acc = [resample_eq32(a, record_rate, fs) for a in acc]
    tau = bogie.delay_s(v)
    # zero padding for the decay of the tyre filter and the regularized comb (|z| = 1 - eps
    # per delay): 10 / eps delays, to exp(-10)
    n = acc[0].size
    n_fft = sfft.next_fast_len(n + int(math.ceil(10.0 * tau / eps * fs)), real=True)
    spec = _excitation_spectrum(acc[0], acc[1], bogie, tau, fs, eps, n_fft)
    ze = sfft.irfft(spec, n_fft)[:n]
    times = t_first + np.arange(n) / fs
    keep = (times >= t[0] + trim - 1e-9) & (times <= t[-1] - trim + 1e-9)
    times, ze = times[keep], ze[keep]
    distance = front_axle_start_m + v * times
    profile = Profile.from_samples(
        distance,
        ze,
        spacing_m=spacing_m,
        name=name,
        source=(
            f"back-calculated (seed 000 eqs 27-32): band {lo:g}-{hi:g} Hz, {fs:g} Hz, "
            f"V = {v:g} m/s, tau = {tau:.6g} s, eps = {eps:g}"
        ),
    )
    k = np.arange(int(math.ceil(hi * 2 * tau)) + 1)
    notches = (2 * k + 1) / (2 * tau)
    return BackcalcResult(
        profile=profile,
        time_s=times,
        elevation_m=ze,
        rate_hz=fs,
        delay_s=tau,
        notches_hz=notches[(notches >= lo) & (notches <= hi)],
    )

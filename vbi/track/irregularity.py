"""Track irregularity: random profiles from a PSD, PSD estimation, left/right sets.

Random profiles are generated from a one-sided spatial PSD (:mod:`vbi.track.psd`) by the
inverse-FFT random-phase method of seed 000 (eqs 9-12) or by a trigonometric series; they
are returned as :class:`vbi.track.profile.Profile` (piecewise-linear, fast evaluation). A
:class:`TrackIrregularity` groups the vertical and lateral profiles of the left and right
rails / running surfaces. :class:`Profile`, :func:`load_profile_csv`, :func:`~vbi.track.psd.psd`,
:func:`get_psd` and :func:`psd_names` are re-exported here.

Conventions
-----------
PSDs are one-sided in the angular spatial frequency ``Omega`` [rad/m], ``sigma^2 =
int_0^inf S(Omega) dOmega``. With ``N`` samples per period at spacing ``ds`` (period
``L = N ds``, bin width ``dOmega = 2 pi / L``), a generated sample is

.. math:: z_n = \\sum_k \\sqrt{2 w_k S(\\Omega_k) \\Delta\\Omega}\\,
   \\cos(\\Omega_k s_n + \\phi_k),

over the FFT bins ``Omega_k = k dOmega`` of the wavelength band, with phases ``phi_k``
uniform in ``[0, 2 pi)`` and ``w_k`` the fraction of the bin's cell inside the band (1
inside, 1/2 for a bin on a band edge). In FFT form (``z = irfft(X)``, numpy's ``1/N``
inverse) this is ``|X_k| = N sqrt(w_k S(Omega_k) dOmega / 2)``: seed 000 eq 11 with its
two-sided spectrum ``S_x = S / 2`` (``S_x(f) df = S(Omega) dOmega / 2``). Consequences,
exact for every seed (amplitudes are deterministic, only phases are random):

* the one-sided periodogram of one period equals ``S(Omega_k)`` at every interior bin;
* the variance over one period is ``sum_k w_k S(Omega_k) dOmega``, the band integral
  ``int S dOmega`` to second order in ``dOmega``;
* the mean over one period is 0 (no DC bin). The profile holds ``N + 1`` samples, the last
  repeating the first (one closed period of the periodic sample).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import signal

from vbi.track.profile import Profile, _finite, _positive, load_profile_csv
from vbi.track.psd import get_psd, psd, psd_names, resolve_psd

__all__ = [
    "Profile",
    "TrackIrregularity",
    "generate_profile",
    "get_psd",
    "load_profile_csv",
    "profile_psd",
    "psd",
    "psd_names",
]

_TWO_PI = 2.0 * math.pi
PSDLike = str | Callable[[NDArray[np.float64]], ArrayLike]
SeedLike = int | np.random.SeedSequence


# --------------------------------------------------------------------- generation
def _validate_band(
    length_m: float, spacing_m: float, wavelength_min_m: float, wavelength_max_m: float
) -> tuple[float, float, float, float]:
    length = _positive("length_m", length_m)
    ds = _positive("spacing_m", spacing_m)
    if 2.0 * ds > length:
        raise ValueError(f"spacing_m must be in (0, length_m / 2 = {length / 2}] m; got {ds}")
    lam_min = _finite("wavelength_min_m", wavelength_min_m)
    lam_max = _finite("wavelength_max_m", wavelength_max_m)
    if not (2.0 * ds <= lam_min < length):
        raise ValueError(
            f"wavelength_min_m must be in [2 * spacing_m, length_m) = [{2 * ds}, {length}) m "
            f"(Nyquist limit); got {lam_min}"
        )
    if not (lam_min < lam_max <= length):
        raise ValueError(
            f"wavelength_max_m must be in (wavelength_min_m, length_m] = ({lam_min}, {length}] "
            f"m; got {lam_max}"
        )
    return length, ds, lam_min, lam_max


def _rng(seed: SeedLike) -> np.random.Generator:
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer | np.random.SeedSequence):
        raise ValueError(
            f"seed must be a non-negative int or numpy.random.SeedSequence; got {seed!r}"
        )
    if isinstance(seed, int | np.integer) and seed < 0:
        raise ValueError(f"seed must be >= 0; got {seed}")
    return np.random.default_rng(seed)


def _seed_text(seed: SeedLike) -> str:
    if isinstance(seed, np.random.SeedSequence):
        return f"SeedSequence(entropy={seed.entropy}, spawn_key={seed.spawn_key})"
    return repr(int(seed))


def _spectrum_values(fn: Callable, omega: NDArray[np.float64]) -> NDArray[np.float64]:
    s = np.broadcast_to(np.asarray(fn(omega), dtype=float), omega.shape)
    bad = ~(np.isfinite(s) & (s >= 0.0))
    if np.any(bad):
        w = float(omega[np.flatnonzero(bad)[0]])
        raise ValueError(f"psd must be finite and >= 0 in the band; S({w} rad/m) = {s[bad][0]}")
    return s


def generate_profile(
    psd: PSDLike,
    *,
    length_m: float,
    spacing_m: float,
    wavelength_min_m: float,
    wavelength_max_m: float,
    seed: SeedLike,
    start_m: float = 0.0,
    method: str = "fft",
    n_frequencies: int | None = None,
) -> Profile:
    """Random irregularity sample whose one-sided PSD is ``psd`` inside a wavelength band.

    Parameters
    ----------
    psd : str or callable
        Catalogue name (:func:`vbi.track.psd.psd_names`) or a vectorized callable
        ``S(Omega)`` [m^2/(rad/m)], one-sided in ``Omega`` [rad/m].
    length_m : float
        Profile extent [m]: ``N = round(length_m / spacing_m)`` samples per period plus the
        closing sample (``N + 1`` in all, extent ``N spacing_m``).
    spacing_m : float
        Sample spacing [m].
    wavelength_min_m, wavelength_max_m : float
        Band [m]: ``2 spacing_m <= wavelength_min_m < wavelength_max_m <= length_m``. The
        spectrum is zero outside ``2 pi / wavelength_max_m <= Omega <= 2 pi /
        wavelength_min_m``.
    seed : int or numpy.random.SeedSequence
        Seed of ``numpy.random.default_rng``; the same seed gives the same profile.
    start_m : float, optional
        Arc length of the first sample [m] (does not change the sample values).
    method : {"fft", "trigonometric"}, optional
        ``"fft"`` (default): inverse FFT with random phases on the FFT bins ``Omega_k =
        2 pi k / (N ds)`` (seed 000 eqs 9-12, normalised as in the module notes); the
        sample is periodic with period ``N ds``.
        ``"trigonometric"``: sum of ``n_frequencies`` cosines at the midpoints of equal
        sub-bands of the band, amplitude ``sqrt(2 S dOmega)``, random phases, followed by
        removal of the sample mean (not periodic; PSD matches only on average).
    n_frequencies : int, optional
        Number of cosines of the trigonometric method; default the number of FFT bins in the
        band (same resolution ``2 pi / length``). Ignored by ``"fft"``.

    Returns
    -------
    Profile
        Zero-mean sample (over one period for ``"fft"``). For ``"fft"`` its variance is
        ``sum_k w_k S(Omega_k) dOmega`` for every seed, the band integral
        (:func:`vbi.track.psd.band_variance`) to second order in ``dOmega``.

    Raises
    ------
    ValueError
        Any invalid argument (the message names the parameter, value and allowed range), or a
        band containing no frequency bin.

    References
    ----------
    Seed 000 (Jiang et al. 2019), eqs 9-12; Shinozuka & Deodatis, Simulation of stochastic
    processes by spectral representation, Appl. Mech. Rev. 44 (1991).
    """
    length, ds, lam_min, lam_max = _validate_band(
        length_m, spacing_m, wavelength_min_m, wavelength_max_m
    )
    s0 = _finite("start_m", start_m)
    if method not in ("fft", "trigonometric"):
        raise ValueError(f"method must be 'fft' or 'trigonometric'; got {method!r}")
    if n_frequencies is not None and (
        isinstance(n_frequencies, bool)
        or not isinstance(n_frequencies, int | np.integer)
        or n_frequencies < 1
    ):
        raise ValueError(f"n_frequencies must be a positive int or None; got {n_frequencies!r}")
    fn = resolve_psd(psd)
    rng = _rng(seed)
    n = int(round(length / ds))  # samples per period; the profile adds the closing sample
    w_lo, w_hi = _TWO_PI / lam_max, _TWO_PI / lam_min
    d_omega = _TWO_PI / (n * ds)
    k = np.arange(n // 2 + 1)
    omega = k * d_omega
    # Fraction of each bin's cell [Omega_k - dOmega/2, Omega_k + dOmega/2] inside the band:
    # 1 inside, 1/2 for a bin on an edge, so sum(weight S dOmega) is the band integral to
    # second order. DC and Nyquist bins are never used.
    weight = np.clip(
        (np.minimum(omega + 0.5 * d_omega, w_hi) - np.maximum(omega - 0.5 * d_omega, w_lo))
        / d_omega,
        0.0,
        1.0,
    )
    weight[0] = 0.0
    if n % 2 == 0:
        weight[-1] = 0.0
    band = weight > 1e-12
    if not np.any(band):
        raise ValueError(
            f"the band [{lam_min}, {lam_max}] m holds no FFT frequency bin for length_m = "
            f"{length}; widen the band or lengthen the profile"
        )
    label = psd if isinstance(psd, str) else getattr(psd, "name", type(psd).__name__)
    if method == "fft":
        # Phases for every rfft bin, so a seed keeps its phases when the band changes.
        phase = rng.uniform(0.0, _TWO_PI, size=k.size)
        spectrum = np.zeros(k.size, dtype=complex)
        s_k = _spectrum_values(fn, omega[band])
        spectrum[band] = n * np.sqrt(weight[band] * s_k * d_omega / 2.0) * np.exp(1j * phase[band])
        z = np.fft.irfft(spectrum, n=n)
        z = np.append(z, z[0])  # one closed period: z(start + n ds) = z(start)
    else:
        m = max(1, int(np.sum(weight))) if n_frequencies is None else int(n_frequencies)
        dw = (w_hi - w_lo) / m
        wj = w_lo + dw * (np.arange(m) + 0.5)
        aj = np.sqrt(2.0 * _spectrum_values(fn, wj) * dw)
        phj = rng.uniform(0.0, _TWO_PI, size=m)
        s = ds * np.arange(n + 1)
        z = np.empty(n + 1)
        chunk = max(1, 2_000_000 // m)
        for a in range(0, n + 1, chunk):  # bounded memory: chunk x m cosines at a time
            z[a : a + chunk] = np.cos(np.outer(s[a : a + chunk], wj) + phj) @ aj
        z -= z.mean()
    return Profile(
        s0,
        ds,
        z,
        name=str(label),
        source=(
            f"generate_profile(method={method!r}, band=[{lam_min}, {lam_max}] m, "
            f"length={length} m, spacing={ds} m, seed={_seed_text(seed)})"
        ),
    )


def profile_psd(
    profile: Profile,
    *,
    segment_m: float | None = None,
    window: str = "hann",
    overlap: float = 0.5,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Welch estimate of the one-sided spatial PSD of a profile.

    Parameters
    ----------
    profile : Profile
        The sampled irregularity.
    segment_m : float, optional
        Welch segment length [m] (sets the resolution ``2 pi / segment_m`` rad/m); default
        ``profile.length_m / 8``. Must be in ``[4 ds, length]``.
    window : str, optional
        Window name for :func:`scipy.signal.get_window`.
    overlap : float, optional
        Segment overlap fraction in ``[0, 1)``.

    Returns
    -------
    omega : numpy.ndarray
        Angular spatial frequency [rad/m], ``omega = 2 pi f`` with ``f`` in cycle/m
        (includes 0).
    S : numpy.ndarray
        One-sided PSD [m^2/(rad/m)], ``S_omega = S_f / (2 pi)`` (so that ``sum S dOmega``
        is the variance), mean removed per segment.
    """
    if not isinstance(profile, Profile):
        raise ValueError(f"profile must be a Profile; got {type(profile).__name__}")
    seg = profile.length_m / 8.0 if segment_m is None else _positive("segment_m", segment_m)
    nper = int(round(seg / profile.ds_m))
    if not (4 <= nper <= profile.n_points):
        raise ValueError(
            f"segment_m must be in [4 * ds, length] = [{4 * profile.ds_m}, "
            f"{profile.length_m}] m; got {seg}"
        )
    ov = float(overlap)
    if not (0.0 <= ov < 1.0):
        raise ValueError(f"overlap must be in [0, 1); got {overlap!r}")
    f, s_f = signal.welch(
        profile.elevation_m,
        fs=1.0 / profile.ds_m,
        window=window,
        nperseg=nper,
        noverlap=int(round(ov * nper)),
        detrend="constant",
        scaling="density",
        return_onesided=True,
    )
    return _TWO_PI * f, s_f / _TWO_PI


# -------------------------------------------------------------------- track set
def _zeros_pair(shape: tuple[int, ...]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    return np.zeros(shape), np.zeros(shape)


@dataclass(frozen=True, eq=False)
class TrackIrregularity:
    """Vertical and lateral irregularity of the left and right rails / running surfaces.

    Parameters
    ----------
    vertical_left, vertical_right, lateral_left, lateral_right : Profile or None
        Profiles along the arc length; ``None`` means zero (smooth).
    lower_lateral_left, lower_lateral_right : Profile or None
        Lateral profiles of the lower side faces (a straddle beam's stabilizing-tyre faces, seed
        000 eq 22's ``z_SLe``, ``z_SRe``); both ``None``: the lower faces are the ``lateral``
        profiles (one profile per face).

    Notes
    -----
    ``side`` arrays use 0 = left, 1 = right. Sign conventions (upward / outward positive)
    are those of the caller's contact model; this class only stores and evaluates.
    """

    vertical_left: Profile | None = None
    vertical_right: Profile | None = None
    lateral_left: Profile | None = None
    lateral_right: Profile | None = None
    lower_lateral_left: Profile | None = None
    lower_lateral_right: Profile | None = None

    def __post_init__(self) -> None:
        for key in (
            "vertical_left",
            "vertical_right",
            "lateral_left",
            "lateral_right",
            "lower_lateral_left",
            "lower_lateral_right",
        ):
            value = getattr(self, key)
            if value is not None and not isinstance(value, Profile):
                raise ValueError(f"{key} must be a Profile or None; got {type(value).__name__}")

    @staticmethod
    def _pair(
        left: Profile | None, right: Profile | None, s: ArrayLike, side: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        s = np.asarray(s, dtype=float)
        side = np.asarray(side)
        if side.shape != s.shape:
            raise ValueError(f"side must have the shape of s {s.shape}; got {side.shape}")
        is_left = side == 0
        if np.any(~is_left & (side != 1)):
            raise ValueError("side must contain only 0 (left) or 1 (right)")
        if left is right:
            return left.evaluate(s) if left is not None else _zeros_pair(s.shape)
        zl, dl = left.evaluate(s) if left is not None else _zeros_pair(s.shape)
        zr, dr = right.evaluate(s) if right is not None else _zeros_pair(s.shape)
        return np.where(is_left, zl, zr), np.where(is_left, dl, dr)

    def vertical(
        self, s: ArrayLike, side: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Vertical irregularity [m] and its slope dz/ds [-] at ``s`` [m] on ``side``.

        Parameters
        ----------
        s : array_like
            Arc lengths [m].
        side : array_like of int
            Same shape as ``s``: 0 = left, 1 = right.
        """
        return self._pair(self.vertical_left, self.vertical_right, s, side)

    def lateral(
        self, s: ArrayLike, side: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Lateral irregularity [m] and its slope dy/ds [-] at ``s`` [m] on ``side``."""
        return self._pair(self.lateral_left, self.lateral_right, s, side)

    @property
    def has_lower_faces(self) -> bool:
        """True if the lower faces have profiles of their own."""
        return self.lower_lateral_left is not None or self.lower_lateral_right is not None

    def lower_lateral(
        self, s: ArrayLike, side: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Lateral irregularity [m] and slope [-] of the lower side faces (:meth:`lateral`
        when they have no profiles of their own)."""
        if not self.has_lower_faces:
            return self.lateral(s, side)
        return self._pair(self.lower_lateral_left, self.lower_lateral_right, s, side)

    @classmethod
    def zero(cls) -> TrackIrregularity:
        """Perfectly smooth track (all profiles zero)."""
        return cls()

    @classmethod
    def smooth(cls) -> TrackIrregularity:
        """Alias of :meth:`zero`."""
        return cls()

    @classmethod
    def from_psd(
        cls,
        vertical_psd: PSDLike | None,
        *,
        lateral_psd: PSDLike | None = None,
        length_m: float,
        spacing_m: float,
        wavelength_min_m: float,
        wavelength_max_m: float,
        seed: SeedLike,
        start_m: float = 0.0,
        same_left_right: bool = False,
        method: str = "fft",
    ) -> TrackIrregularity:
        """Random profiles from PSDs (see :func:`generate_profile` for the arguments).

        Left and right are independent samples with seeds derived from ``seed`` by
        ``numpy.random.SeedSequence(seed).spawn(4)`` (vertical left, vertical right, lateral
        left, lateral right), or one shared profile when ``same_left_right`` is true.
        """
        _validate_band(length_m, spacing_m, wavelength_min_m, wavelength_max_m)
        _rng(seed)  # validates the seed
        root = (
            seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(int(seed))
        )
        # Same children as root.spawn(4), without mutating a caller's SeedSequence.
        children = [
            np.random.SeedSequence(root.entropy, spawn_key=(*root.spawn_key, i)) for i in range(4)
        ]
        kwargs = dict(
            length_m=length_m,
            spacing_m=spacing_m,
            wavelength_min_m=wavelength_min_m,
            wavelength_max_m=wavelength_max_m,
            start_m=start_m,
            method=method,
        )
        out: dict[str, Profile | None] = {}
        for comp, spec, (sl, sr) in (
            ("vertical", vertical_psd, children[:2]),
            ("lateral", lateral_psd, children[2:]),
        ):
            if spec is None:
                out[f"{comp}_left"] = out[f"{comp}_right"] = None
                continue
            left = generate_profile(spec, seed=sl, **kwargs)
            out[f"{comp}_left"] = left
            out[f"{comp}_right"] = (
                left if same_left_right else generate_profile(spec, seed=sr, **kwargs)
            )
        return cls(**out)

    @classmethod
    def from_csv(
        cls,
        *,
        vertical_left: str | os.PathLike[str] | None = None,
        vertical_right: str | os.PathLike[str] | None = None,
        lateral_left: str | os.PathLike[str] | None = None,
        lateral_right: str | os.PathLike[str] | None = None,
        **kwargs: object,
    ) -> TrackIrregularity:
        """Measured profiles from CSV files (see :func:`load_profile_csv` for ``kwargs``).

        A path given for several profiles is read once and shared.
        """
        cache: dict[Path, Profile] = {}
        out: dict[str, Profile | None] = {}
        for key, path in (
            ("vertical_left", vertical_left),
            ("vertical_right", vertical_right),
            ("lateral_left", lateral_left),
            ("lateral_right", lateral_right),
        ):
            if path is None:
                out[key] = None
                continue
            p = Path(path)
            if p not in cache:
                cache[p] = load_profile_csv(p, **kwargs)  # type: ignore[arg-type]
            out[key] = cache[p]
        return cls(**out)

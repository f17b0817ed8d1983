"""Response spectra of a linear vehicle to random track irregularity, with wheel time lags.

Seed 002 (Gangadharan, Sujatha & Ramamurti 2008), eqs 2-9: every wheel of a vehicle running at
constant speed ``V`` over a homogeneous irregularity ``r(x)`` sees the same random process,
delayed by the time the vehicle needs to cover the distance between the wheels. The response
PSD is then the double sum over wheels of receptance products, input PSD and a phase factor
of the time lags.

Conventions
-----------
* Harmonic convention: ``H_oj(f)`` is the complex amplitude of output ``o`` when input ``j``
  is ``r_j(t) = exp(i 2 pi f t)`` (all other inputs zero); Fourier transform
  ``X(f) = int x(t) exp(-i 2 pi f t) dt``.
* Wheel ``j`` is ``offset_j`` [m] behind the vehicle's reference point
  (:attr:`vbi.systems.linear_vehicle.LinearVehicleModel.contact_offsets_m`), so it meets the
  irregularity ``tau_j = offset_j / V`` later: ``r_j(t) = r(V (t - tau_j))`` and
  ``R_j(f) = R(f) exp(-i 2 pi f tau_j)``.
* Cross-spectral density of the inputs ``S_jk = E[R_j^* R_k]`` (normalised), so that for
  wheels on the same rail (or identical rails)

  .. math:: S_{jk}(f) = S_r(f)\\, e^{\\,i 2\\pi f (\\tau_j - \\tau_k)} ,

  Hermitian in ``(j, k)``; the response PSD of output ``o`` is

  .. math:: S_y(f) = \\sum_{j,k} H_{oj}^*(f)\\, H_{ok}(f)\\, S_{jk}(f) ,

  seed 002 eq 5 with eq 6 written in this convention (the seed's eq 6 has the opposite sign
  in the exponent together with its own placement of the conjugate; the product is the same
  real PSD). Seed 002's eq 9 replaces ``Re(H_j^* H_k e^{i phi})`` by ``|H_j||H_k| cos phi``,
  exact only when all receptances share one phase; here the full complex product is kept.
* Left and right rails: each wheel has a side (0 left, 1 right). The two rails have the same
  PSD and a real coherence ``gamma`` in [0, 1]: 1 identical rails, 0 independent rails (then
  the input cross-spectral matrix is block diagonal by side). Independent rails of PSD ``S``
  are the same as uncorrelated mean (vertical profile / alignment, PSD ``S / 2``) and
  difference (cross level / gauge, PSD ``2 S``) processes.
* Different irregularity components that are mutually uncorrelated (vertical and lateral,
  seed 002 sec. 3) add: compute each one's response PSD from its own ``H`` and sum them.
* All PSDs are one-sided: ``sigma^2 = int_0^inf S(f) df``. Temporal PSDs are in
  [unit^2/Hz] on the temporal frequency ``f = V / lambda`` [Hz].

References
----------
.. [002] K.V. Gangadharan, C. Sujatha, V. Ramamurti, Dynamic response of railroad vehicles: a
   frequency domain approach, Int. J. Heavy Vehicle Systems 15(1), 2008, eqs 2-9.
.. [R64] J.D. Robson, An Introduction to Random Vibration, Elsevier 1964 (multiple correlated
   inputs).
.. [NS] D.E. Newland, An Introduction to Random Vibrations, Spectral and Wavelet Analysis,
   3rd ed., Longman 1993, ch. 7 (response of multi-input systems).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vbi.track.psd import resolve_psd

__all__ = [
    "band_variance_from_psd",
    "response_csd",
    "response_psd",
    "rms_from_psd",
    "temporal_psd",
    "time_lags",
    "welch_expectation",
    "wheel_input_csd",
    "wheel_response_psd",
]

_TWO_PI = 2.0 * math.pi


# ----------------------------------------------------------------------------- validation
def _frequencies(f_hz: ArrayLike, name: str = "f_hz") -> NDArray[np.float64]:
    f = np.asarray(f_hz, dtype=float)
    if f.ndim != 1 or f.size < 2:
        raise ValueError(f"{name} must be a 1-D array of at least 2 frequencies; got {f.shape}")
    if not np.all(np.isfinite(f)) or np.any(f < 0.0):
        raise ValueError(f"{name} must be finite and >= 0 Hz; got min {np.nanmin(f)!r}")
    if np.any(np.diff(f) <= 0.0):
        raise ValueError(f"{name} must be strictly increasing")
    return f


def _speed(speed_mps: float) -> float:
    v = float(speed_mps)
    if not (math.isfinite(v) and v > 0.0):
        raise ValueError(f"speed_mps must be finite and > 0 m/s; got {speed_mps!r}")
    return v


def _offsets(offsets_m: ArrayLike) -> NDArray[np.float64]:
    a = np.asarray(offsets_m, dtype=float)
    if a.ndim != 1 or a.size < 1 or not np.all(np.isfinite(a)):
        raise ValueError(f"offsets_m must be a finite 1-D array (one per wheel); got {a!r}")
    return a


def _sides(sides: ArrayLike | None, n: int) -> NDArray[np.int_]:
    if sides is None:
        return np.zeros(n, dtype=int)
    s = np.asarray(sides)
    if s.shape != (n,) or not np.all((s == 0) | (s == 1)):
        raise ValueError(f"sides must hold {n} entries of 0 (left) or 1 (right); got {s!r}")
    return s.astype(int)


def _coherence(coherence: ArrayLike, n_f: int) -> NDArray[np.float64]:
    g = np.asarray(coherence, dtype=float)
    if g.ndim == 0:
        g = np.full(n_f, float(g))
    if g.shape != (n_f,) or not np.all((g >= 0.0) & (g <= 1.0)):
        raise ValueError(
            f"coherence must be a number or one value per frequency in [0, 1] (0 independent "
            f"rails, 1 identical rails); got {coherence!r}"
        )
    return g


def _input_psd(s_r: ArrayLike, n_f: int) -> NDArray[np.float64]:
    s = np.asarray(s_r, dtype=float)
    if s.shape != (n_f,) or not np.all(np.isfinite(s)) or np.any(s < 0.0):
        raise ValueError(f"s_r must hold {n_f} finite values >= 0 (one per frequency)")
    return s


def _response_matrix(h: ArrayLike, n_f: int, n_w: int | None = None) -> NDArray[np.complex128]:
    h = np.asarray(h, dtype=complex)
    if h.ndim != 3 or h.shape[0] != n_f or (n_w is not None and h.shape[2] != n_w):
        want = f"({n_f}, n_out, {n_w if n_w is not None else 'n_wheels'})"
        raise ValueError(f"h must have shape {want} (frequency, output, wheel); got {h.shape}")
    return h


# ------------------------------------------------------------------------------ input PSD
def temporal_psd(
    spectrum: str | Callable[[NDArray[np.float64]], ArrayLike],
    f_hz: ArrayLike,
    speed_mps: float,
    *,
    wavelength_min_m: float | None = None,
    wavelength_max_m: float | None = None,
    per: str = "rad/m",
) -> NDArray[np.float64]:
    """Temporal one-sided PSD ``S_r(f)`` [m^2/Hz] seen by a wheel at speed ``V``.

    Parameters
    ----------
    spectrum : str or callable
        Catalogue name (:func:`vbi.track.psd.psd_names`; one-sided ``S(Omega)`` in
        m^2/(rad/m)) or a vectorized callable. With ``per="rad/m"`` the callable maps the
        angular spatial frequency ``Omega`` [rad/m] to m^2/(rad/m) (the catalogue's
        convention); with ``per="cycle/m"`` it maps ``n`` [cycle/m] to m^2/(cycle/m) = m^3
        (ISO 8608 ``G_d(n)``, seed 002 Figure 4).
    f_hz : array_like
        Temporal frequencies [Hz], ``>= 0``, increasing.
    speed_mps : float
        Vehicle speed ``V`` [m/s].
    wavelength_min_m, wavelength_max_m : float, optional
        Band of the irregularity [m]: ``S_r = 0`` outside ``V / lambda_max <= f <= V /
        lambda_min`` (as :func:`vbi.track.irregularity.generate_profile` makes its samples).
    per : {"rad/m", "cycle/m"}
        Convention of a callable ``spectrum`` (catalogue names are always "rad/m").

    Returns
    -------
    numpy.ndarray
        ``S_r(f)`` [m^2/Hz] with ``sigma^2 = int S_r df``.

    Notes
    -----
    With ``Omega = 2 pi f / V`` the variance in a band is invariant, ``S_r df = S dOmega``, so
    the Jacobian is ``dOmega / df = 2 pi / V``:

    .. math:: S_r(f) = \\frac{2\\pi}{V} S\\!\\left(\\Omega = \\frac{2\\pi f}{V}\\right)
              = \\frac{1}{V} G\\!\\left(n = \\frac{f}{V}\\right),

    the second form being seed 002 eqs 2-3 (``n`` in cycle/m, ``G = 2 pi S``).

    Raises
    ------
    ValueError
        Bad frequencies, speed, band or ``per``; a spectrum that is not finite and >= 0 at a
        frequency in the band (e.g. ``f = 0`` for a spectrum with a pole there: give
        ``wavelength_max_m`` or start the grid above 0).
    """
    f = _frequencies(f_hz)
    v = _speed(speed_mps)
    if per not in ("rad/m", "cycle/m"):
        raise ValueError(f"per must be 'rad/m' or 'cycle/m'; got {per!r}")
    if isinstance(spectrum, str) and per != "rad/m":
        raise ValueError("per must be 'rad/m' for a catalogue spectrum (the catalogue's unit)")
    fn = resolve_psd(spectrum)
    lo, hi = 0.0, math.inf
    if wavelength_max_m is not None:
        lam = float(wavelength_max_m)
        if not (math.isfinite(lam) and lam > 0.0):
            raise ValueError(f"wavelength_max_m must be finite and > 0 m; got {wavelength_max_m!r}")
        lo = v / lam
    if wavelength_min_m is not None:
        lam = float(wavelength_min_m)
        if not (math.isfinite(lam) and lam > 0.0):
            raise ValueError(f"wavelength_min_m must be finite and > 0 m; got {wavelength_min_m!r}")
        hi = v / lam
    if hi <= lo:
        raise ValueError(
            f"wavelength_min_m must be < wavelength_max_m; got {wavelength_min_m!r} >= "
            f"{wavelength_max_m!r}"
        )
    inside = (f >= lo) & (f <= hi)
    out = np.zeros_like(f)
    if np.any(inside):
        fi = f[inside]
        with np.errstate(divide="ignore", invalid="ignore"):
            if per == "rad/m":
                s = _TWO_PI / v * np.asarray(fn(_TWO_PI * fi / v), dtype=float)
            else:
                s = np.asarray(fn(fi / v), dtype=float) / v
        s = np.broadcast_to(s, fi.shape)
        bad = ~(np.isfinite(s) & (s >= 0.0))
        if np.any(bad):
            fb = float(fi[np.flatnonzero(bad)[0]])
            raise ValueError(
                f"the spectrum is not finite and >= 0 at f = {fb} Hz (Omega = "
                f"{_TWO_PI * fb / v} rad/m); give wavelength_max_m or start f_hz above 0"
            )
        out[inside] = s
    return out


def time_lags(offsets_m: ArrayLike, speed_mps: float) -> NDArray[np.float64]:
    """Time lag ``tau_j = offset_j / V`` [s] of each wheel behind the reference point.

    Parameters
    ----------
    offsets_m : array_like
        Distance of each wheel behind the vehicle's reference point [m] (seed 002 Table 1:
        differences of these are its ``b_1 .. b_6``).
    speed_mps : float
        Speed ``V`` [m/s].
    """
    return _offsets(offsets_m) / _speed(speed_mps)


def wheel_input_csd(
    f_hz: ArrayLike,
    s_r: ArrayLike,
    offsets_m: ArrayLike,
    speed_mps: float,
    *,
    sides: ArrayLike | None = None,
    coherence: ArrayLike = 1.0,
) -> NDArray[np.complex128]:
    """Cross-spectral density matrix of the wheels' irregularity inputs.

    Parameters
    ----------
    f_hz : array_like (n_f,)
        Frequencies [Hz].
    s_r : array_like (n_f,)
        Temporal PSD of one rail [m^2/Hz] (:func:`temporal_psd`).
    offsets_m : array_like (n_w,)
        Wheel offsets behind the reference point [m].
    speed_mps : float
        Speed [m/s].
    sides : array_like of int (n_w,), optional
        0 left, 1 right; default all on one rail.
    coherence : float or array_like (n_f,)
        Coherence ``gamma`` of the left and right rails in [0, 1] (1 identical, 0
        independent).

    Returns
    -------
    numpy.ndarray (n_f, n_w, n_w), complex
        ``S_jk(f) = S_r(f) c_jk(f) exp(i 2 pi f (tau_j - tau_k))`` with ``c_jk = 1`` on the same
        side and ``gamma`` across, in the module's convention ``S_jk = E[R_j^* R_k]``.
    """
    f = _frequencies(f_hz)
    s = _input_psd(s_r, f.size)
    tau = time_lags(offsets_m, speed_mps)
    side = _sides(sides, tau.size)
    gamma = _coherence(coherence, f.size)
    same = side[:, None] == side[None, :]
    c = np.where(same[None, :, :], 1.0, gamma[:, None, None])
    phase = np.exp(1j * _TWO_PI * f[:, None, None] * (tau[None, :, None] - tau[None, None, :]))
    return s[:, None, None] * c * phase


def response_csd(h: ArrayLike, input_csd: ArrayLike) -> NDArray[np.complex128]:
    """Cross-spectral density matrix of the outputs, ``S_yy = H^* S_rr H^T``.

    Parameters
    ----------
    h : array_like (n_f, n_out, n_w)
        Frequency response matrices from each input to each output.
    input_csd : array_like (n_f, n_w, n_w)
        Input cross-spectral matrices ``S_jk = E[R_j^* R_k]`` (:func:`wheel_input_csd`).

    Returns
    -------
    numpy.ndarray (n_f, n_out, n_out), complex
        ``S_ab = sum_jk H_aj^* S_jk H_bk`` (``E[Y_a^* Y_b]``); the diagonal is the PSD.
    """
    csd = np.asarray(input_csd, dtype=complex)
    if csd.ndim != 3 or csd.shape[1] != csd.shape[2]:
        raise ValueError(f"input_csd must have shape (n_f, n_w, n_w); got {csd.shape}")
    h = _response_matrix(h, csd.shape[0], csd.shape[1])
    return np.einsum("faj,fjk,fbk->fab", h.conj(), csd, h)


def response_psd(h: ArrayLike, input_csd: ArrayLike) -> NDArray[np.float64]:
    """Auto PSD of each output: ``S_y = sum_jk H_j^* H_k S_jk`` (seed 002 eq 5).

    Parameters
    ----------
    h : array_like (n_f, n_out, n_w)
        Frequency response matrices.
    input_csd : array_like (n_f, n_w, n_w)
        Input cross-spectral matrices (:func:`wheel_input_csd`).

    Returns
    -------
    numpy.ndarray (n_f, n_out)
        One-sided PSD of each output [output unit^2/Hz].
    """
    csd = np.asarray(input_csd, dtype=complex)
    if csd.ndim != 3 or csd.shape[1] != csd.shape[2]:
        raise ValueError(f"input_csd must have shape (n_f, n_w, n_w); got {csd.shape}")
    h = _response_matrix(h, csd.shape[0], csd.shape[1])
    return np.einsum("foj,fjk,fok->fo", h.conj(), csd, h).real


def wheel_response_psd(
    h: ArrayLike,
    f_hz: ArrayLike,
    s_r: ArrayLike,
    offsets_m: ArrayLike,
    speed_mps: float,
    *,
    sides: ArrayLike | None = None,
    coherence: ArrayLike = 1.0,
) -> NDArray[np.float64]:
    """Response PSD to one irregularity component with wheel time lags (seed 002 eqs 5-9).

    The same result as ``response_psd(h, wheel_input_csd(...))`` in ``O(n_w)`` per frequency
    instead of ``O(n_w^2)``: the lagged responses of each rail are summed first,
    ``G_s = sum_{j on s} H_j exp(-i 2 pi f tau_j)``, and

    .. math:: S_y = S_r \\left(|G_0|^2 + |G_1|^2 + 2 \\gamma\\, \\mathrm{Re}(G_0^* G_1)\\right).

    Parameters
    ----------
    h : array_like (n_f, n_out, n_w)
        Frequency responses from each wheel's input to each output.
    f_hz, s_r, offsets_m, speed_mps, sides, coherence
        As :func:`wheel_input_csd`.

    Returns
    -------
    numpy.ndarray (n_f, n_out)
        One-sided response PSD.
    """
    f = _frequencies(f_hz)
    s = _input_psd(s_r, f.size)
    tau = time_lags(offsets_m, speed_mps)
    h = _response_matrix(h, f.size, tau.size)
    side = _sides(sides, tau.size)
    gamma = _coherence(coherence, f.size)
    lagged = h * np.exp(-1j * _TWO_PI * f[:, None, None] * tau[None, None, :])
    g0 = lagged[:, :, side == 0].sum(axis=2)
    g1 = lagged[:, :, side == 1].sum(axis=2)
    total = np.abs(g0) ** 2 + np.abs(g1) ** 2 + 2.0 * gamma[:, None] * (g0.conj() * g1).real
    return s[:, None] * total


# ------------------------------------------------------------------------ RMS from PSD
def _simpson_weights(x: NDArray[np.float64]) -> NDArray[np.float64]:
    """Quadrature weights of composite Simpson on a non-uniform grid.

    Pairs of intervals use the three-point rule exact for quadratics,
    ``(h0 + h1)/6 [(2 - h1/h0) y0 + (h0 + h1)^2/(h0 h1) y1 + (2 - h0/h1) y2]``; an odd last
    interval uses the quadratic through the last three points integrated over that interval.
    """
    n = x.size
    w = np.zeros(n)
    if n == 2:
        h = x[1] - x[0]
        return np.array([0.5 * h, 0.5 * h])
    h = np.diff(x)
    m = (n - 1) // 2 * 2  # number of intervals covered by pairs
    h0, h1 = h[0:m:2], h[1:m:2]
    hs = h0 + h1
    np.add.at(w, np.arange(0, m, 2), hs / 6.0 * (2.0 - h1 / h0))
    np.add.at(w, np.arange(1, m, 2), hs / 6.0 * hs * hs / (h0 * h1))
    np.add.at(w, np.arange(2, m + 1, 2), hs / 6.0 * (2.0 - h0 / h1))
    if m < n - 1:  # one interval left over: [x[n-2], x[n-1]]
        a, b = h[-2], h[-1]
        w[-1] += (2.0 * b * b + 3.0 * a * b) / (6.0 * (a + b))
        w[-2] += (b * b + 3.0 * a * b) / (6.0 * a)
        w[-3] -= b**3 / (6.0 * a * (a + b))
    return w


def _clip_to_band(
    f: NDArray[np.float64], s: NDArray[np.float64], f_min: float | None, f_max: float | None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    lo = f[0] if f_min is None else float(f_min)
    hi = f[-1] if f_max is None else float(f_max)
    if not (math.isfinite(lo) and math.isfinite(hi) and f[0] <= lo < hi <= f[-1]):
        raise ValueError(
            f"the band must satisfy f_hz[0] <= f_min < f_max <= f_hz[-1] = [{f[0]}, {f[-1]}] "
            f"Hz; got f_min = {f_min!r}, f_max = {f_max!r}"
        )
    inner = (f > lo) & (f < hi)
    fb = np.concatenate([[lo], f[inner], [hi]])
    flat = s.reshape(f.size, -1)
    ends = np.stack([np.interp([lo, hi], f, flat[:, k]) for k in range(flat.shape[1])], axis=1)
    sb = np.concatenate([ends[:1], flat[inner], ends[1:]], axis=0)
    return fb, sb.reshape((fb.size, *s.shape[1:]))


def band_variance_from_psd(
    f_hz: ArrayLike,
    psd: ArrayLike,
    *,
    f_min: float | None = None,
    f_max: float | None = None,
    method: str = "trapezoid",
) -> NDArray[np.float64]:
    """Variance ``int_{f_min}^{f_max} S(f) df`` of a one-sided PSD.

    Parameters
    ----------
    f_hz : array_like (n_f,)
        Frequencies [Hz], increasing.
    psd : array_like (n_f, ...)
        One-sided PSD, frequency along axis 0 (any trailing shape, e.g. outputs).
    f_min, f_max : float, optional
        Band [Hz] inside the grid; the PSD is interpolated linearly at the band edges.
        Default the whole grid.
    method : {"trapezoid", "simpson"}
        Quadrature: trapezoid (exact for piecewise-linear ``S``) or composite Simpson on the
        (possibly non-uniform) grid (exact for quadratics).

    Returns
    -------
    numpy.ndarray
        Variance [unit^2], shape ``psd.shape[1:]``.
    """
    f = _frequencies(f_hz)
    s = np.asarray(psd, dtype=float)
    if s.shape[:1] != (f.size,):
        raise ValueError(f"psd must have {f.size} rows (one per frequency); got {s.shape}")
    if method not in ("trapezoid", "simpson"):
        raise ValueError(f"method must be 'trapezoid' or 'simpson'; got {method!r}")
    fb, sb = _clip_to_band(f, s, f_min, f_max)
    if method == "trapezoid":
        return np.trapezoid(sb, fb, axis=0)
    w = _simpson_weights(fb)
    return np.tensordot(w, sb, axes=(0, 0))


def rms_from_psd(
    f_hz: ArrayLike,
    psd: ArrayLike,
    *,
    f_min: float | None = None,
    f_max: float | None = None,
    method: str = "trapezoid",
) -> NDArray[np.float64]:
    """RMS ``sqrt(int S df)`` of a one-sided PSD (see :func:`band_variance_from_psd`)."""
    return np.sqrt(band_variance_from_psd(f_hz, psd, f_min=f_min, f_max=f_max, method=method))


def welch_expectation(
    psd_fn: Callable[[NDArray[np.float64]], ArrayLike],
    *,
    fs_hz: float,
    nperseg: int,
    f_max_hz: float,
    window: str = "hann",
    oversample: int = 8,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Expected value of a Welch PSD estimate of a process with one-sided PSD ``psd_fn``.

    A Welch estimate (``scipy.signal.welch``, ``scaling="density"``) averages windowed
    periodograms; its expectation is the true PSD smoothed by the window's spectral kernel,

    .. math:: E[\\hat S(f_k)] = \\int_0^\\infty S(\\nu)\\,[K(f_k - \\nu) + K(f_k + \\nu)]\\,
              d\\nu, \\qquad K(\\delta) = \\frac{|W(\\delta)|^2}{f_s \\sum_n w_n^2},

    with ``W`` the window's discrete-time Fourier transform (Bendat & Piersol, *Random Data*,
    4th ed. 2010, sec. 11.5). Comparing a simulated Welch PSD with this, rather than with
    ``S(f_k)``, removes the estimator's leakage and resolution bias (in the notches of a
    wheel-lag response, next to sharp peaks), leaving only its random error.

    Parameters
    ----------
    psd_fn : callable
        ``S(f)`` [unit^2/Hz], one-sided, vectorized over frequency (returns shape (n,) or
        (n, ...)); taken as zero above ``f_max_hz``.
    fs_hz : float
        Sampling rate of the estimate [Hz].
    nperseg : int
        Welch segment length [samples].
    f_max_hz : float
        Highest frequency of the result and of the integral [Hz], ``<= fs_hz / 2``.
    window : {"hann", "boxcar"}
        Welch window (``"hann"`` is scipy's default, periodic).
    oversample : int
        Fine-grid points per Welch bin for the integral.

    Returns
    -------
    f_hz : numpy.ndarray
        The Welch frequencies ``k fs / nperseg <= f_max_hz``.
    expected : numpy.ndarray
        Expected Welch estimate at ``f_hz`` (the segment mean removal of ``detrend`` is not
        modelled: it only changes the first bins).
    """
    fs = float(fs_hz)
    n = int(nperseg)
    if not (math.isfinite(fs) and fs > 0.0):
        raise ValueError(f"fs_hz must be finite and > 0; got {fs_hz!r}")
    if n < 8:
        raise ValueError(f"nperseg must be >= 8 samples; got {nperseg!r}")
    if not (0.0 < float(f_max_hz) <= 0.5 * fs):
        raise ValueError(f"f_max_hz must be in (0, fs_hz / 2 = {0.5 * fs}]; got {f_max_hz!r}")
    if oversample < 1:
        raise ValueError(f"oversample must be >= 1; got {oversample!r}")
    k = np.arange(n)
    if window == "hann":
        w = 0.5 - 0.5 * np.cos(_TWO_PI * k / n)
    elif window == "boxcar":
        w = np.ones(n)
    else:
        raise ValueError(f"window must be 'hann' or 'boxcar'; got {window!r}")
    n_fft = n * int(oversample)
    kernel = np.abs(np.fft.fft(w, n_fft)) ** 2 / (fs * np.sum(w * w))
    d_nu = fs / n_fft
    nu = d_nu * np.arange(int(math.floor(float(f_max_hz) / d_nu)) + 1)
    s = np.asarray(psd_fn(nu), dtype=float)
    if s.shape[:1] != nu.shape:
        raise ValueError(f"psd_fn must return one row per frequency; got shape {s.shape}")
    weights = np.full(nu.size, d_nu)
    weights[0] = weights[-1] = 0.5 * d_nu  # trapezoid on the fine grid
    kk = np.arange(int(math.floor(float(f_max_hz) * n / fs)) + 1) * int(oversample)
    j = np.arange(nu.size)
    kmat = kernel[(kk[:, None] - j[None, :]) % n_fft] + kernel[(kk[:, None] + j[None, :]) % n_fft]
    flat = s.reshape(nu.size, -1)
    expected = (kmat * weights[None, :]) @ flat
    return kk / int(oversample) * fs / n, expected.reshape((kk.size, *s.shape[1:]))

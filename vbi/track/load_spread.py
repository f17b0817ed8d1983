"""Load spreading by the rail and sleepers: how a wheel's force reaches the deck.

A contact force ``F`` at arc length ``s`` does not load the deck at one point: the rail, a beam
on the sleepers, spreads it over a length. The deck is loaded by ``F w_j`` at ``s + d_j``
(fractions ``w_j`` summing to one at offsets ``d_j``), so any point-load function ``f`` of the
load position (a mode shape, an influence line) becomes

    f_spread(s) = sum_j w_j f(s + d_j)  ~=  int k(x) f(s + x) dx,

and by reciprocity the deck displacement a wheel sees is the same weighted mean of the deck
under the rail. Two kernels ``k``:

``winkler``
    The rail as an infinite Euler-Bernoulli beam on a Winkler foundation (Hetenyi 1946,
    ch. 2; Zimmermann's track model): under a point load ``P`` the foundation pressure is ::

        q(x) = P / (2 L) exp(-|x| / L) (cos(|x| / L) + sin(|x| / L)),

    ``L = (4 EI_rail / k)^(1/4)`` the rail's characteristic length [m] (``k`` the support
    modulus [N/m^2]; about 0.5-1 m on ballasted track, less on stiff open decks). ``q``
    integrates to ``P``, peaks at ``P / (2 L)`` and is slightly negative for
    ``3 pi / 4 < |x| / L < 7 pi / 4`` (the rail lifts there). The rule truncates it at
    ``|x| = 5 pi L / 2``, where its running integral is exactly ``P`` again, and integrates
    with composite Gauss-Legendre (:data:`WINKLER_SUBINTERVALS` sub-intervals per side, 4
    points each), weights normalized to sum to one: a smooth ``f`` is integrated to round-off,
    a kinked one (an influence line, a mode cut off at a support) to ``O((L / n)^2)``.
``en1991_sleepers``
    EN 1991-2:2003 sec. 6.3.6.1 (Figure 6.11): a point force is shared by three rail support
    points, ``P / 4``, ``P / 2``, ``P / 4`` at ``-a, 0, +a`` with ``a`` the sleeper spacing [m].

Near a bridge end the part of the spread load beyond the deck falls on the abutment (the
approach track): the shapes there are those of rigid ground (zero, or the modal table's taper),
so that part does not load the deck; the kernel is not renormalized onto the deck.

References
----------
.. [1] M. Hetenyi, *Beams on Elastic Foundation*, University of Michigan Press, 1946, ch. 2
   (infinite beam under a concentrated force, eqs. 10-11).
.. [2] EN 1991-2:2003, *Actions on structures - Part 2: Traffic loads on bridges*, sec. 6.3.6.1
   (longitudinal distribution of a point force by the rail).
.. [3] C. Esveld, *Modern Railway Track*, 2nd ed., MRT-Productions, 2001, sec. 7.2 (the
   characteristic length of the rail on an elastic foundation).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

#: the kernels of ``track.load_spread_kernel``
KERNELS = ("winkler", "en1991_sleepers")

#: Gauss-Legendre sub-intervals per side of the Winkler kernel (4 points each)
WINKLER_SUBINTERVALS = 40

#: the Winkler kernel is truncated at ``|x| = WINKLER_REACH L`` (its running integral is 1 there)
WINKLER_REACH = 2.5 * np.pi


def winkler_kernel(x: np.ndarray, characteristic_length_m: float) -> np.ndarray:
    """Foundation pressure per unit load of a rail on a Winkler foundation [1/m] (Hetenyi 1946).

    ``k(x) = exp(-|x| / L) (cos(|x| / L) + sin(|x| / L)) / (2 L)`` at distance ``x`` [m] from
    the load, ``L`` the characteristic length [m]; ``int k dx = 1``.
    """
    length = float(characteristic_length_m)
    u = np.abs(np.asarray(x, dtype=float)) / length
    return np.exp(-u) * (np.cos(u) + np.sin(u)) / (2.0 * length)


@dataclass(frozen=True)
class LoadSpread:
    """A contact force shared by points at fixed distances from the contact.

    Attributes
    ----------
    offsets_m : ndarray, (nq,)
        Distances of the points from the contact along the track [m], increasing.
    weights : ndarray, (nq,)
        Fraction of the force at each point [-], summing to one.
    kernel : str
        ``"winkler"`` or ``"en1991_sleepers"`` (see the module).
    length_m : float
        The kernel's length [m]: the characteristic length, or the sleeper spacing.
    """

    offsets_m: np.ndarray
    weights: np.ndarray
    kernel: str
    length_m: float

    @property
    def reach_m(self) -> float:
        """Largest distance of a point from the contact [m]."""
        return float(np.max(np.abs(self.offsets_m)))

    @property
    def smooth(self) -> bool:
        """A continuous kernel (its spread shapes are smooth and are tabulated)."""
        return self.kernel == "winkler"

    def points(self, s: np.ndarray) -> np.ndarray:
        """The loaded points of contacts at ``s`` [m], contact by contact: ``(len(s) nq,)``."""
        return (np.asarray(s, dtype=float)[:, None] + self.offsets_m).reshape(-1)

    def combine(self, values: np.ndarray) -> np.ndarray:
        """Weighted sums of ``values`` at :meth:`points`, ``(m nq, ...) -> (m, ...)``."""
        nq = self.weights.size
        v = np.asarray(values)
        return np.tensordot(self.weights, v.reshape(-1, nq, *v.shape[1:]), axes=([0], [1]))

    def spread(self, fn: Callable[[np.ndarray], np.ndarray]) -> Callable[[np.ndarray], np.ndarray]:
        """``fn`` of a point load's position (any array-valued ``s -> (len(s), ...)``, e.g. an
        influence line or mode shapes) as the function of the spread load's position."""
        return lambda s: self.combine(fn(self.points(s)))


def winkler_spread(characteristic_length_m: float) -> LoadSpread:
    """The Winkler kernel's rule for characteristic length ``L`` [m] (> 0; see the module)."""
    length = float(characteristic_length_m)
    if not (np.isfinite(length) and length > 0):
        raise ValueError(f"characteristic_length_m = {length!r} is out of range: allowed > 0")
    g, w = np.polynomial.legendre.leggauss(4)
    edges = np.linspace(0.0, WINKLER_REACH, WINKLER_SUBINTERVALS + 1)
    a, b = edges[:-1, None], edges[1:, None]
    u = (0.5 * (b - a) * g + 0.5 * (a + b)).ravel()
    wu = (0.5 * (b - a) * w).ravel() * np.exp(-u) * (np.cos(u) + np.sin(u)) / 2.0
    offsets = np.concatenate([-u[::-1], u]) * length
    weights = np.concatenate([wu[::-1], wu])
    return LoadSpread(offsets, weights / weights.sum(), "winkler", length)


def sleeper_spread(sleeper_spacing_m: float) -> LoadSpread:
    """EN 1991-2 sec. 6.3.6.1: ``1/4, 1/2, 1/4`` of the force at ``-a, 0, a`` (``a`` [m] > 0)."""
    a = float(sleeper_spacing_m)
    if not (np.isfinite(a) and a > 0):
        raise ValueError(f"sleeper_spacing_m = {a!r} is out of range: allowed > 0")
    return LoadSpread(np.array([-a, 0.0, a]), np.array([0.25, 0.5, 0.25]), "en1991_sleepers", a)


def load_spread(kernel: str, length_m: float) -> LoadSpread | None:
    """The rule of ``kernel`` (:data:`KERNELS`) with its length [m]; ``None`` (point loads)
    for a length of zero."""
    if kernel not in KERNELS:
        raise ValueError(f"kernel = {kernel!r} is not allowed: use one of {', '.join(KERNELS)}")
    if length_m == 0:
        return None
    return winkler_spread(length_m) if kernel == "winkler" else sleeper_spread(length_m)


class DiscreteSpreadShapes:
    """Mode shapes under a load spread over a few points: ``sum_j w_j shapes(s + d_j)``.

    Parameters
    ----------
    shapes : ModeShapes
        The point-load shapes (:class:`bridges.modal_model.ModeShapes`).
    spread : LoadSpread
        The rule.
    """

    def __init__(self, shapes, spread: LoadSpread) -> None:
        self.shapes, self.spread = shapes, spread
        self.n_modes = shapes.n_modes

    def evaluate(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Spread shapes [-] and slopes [1/m], each ``(len(s), n_modes)``."""
        phi, dphi = self.shapes.evaluate(self.spread.points(np.asarray(s, dtype=float)))
        return self.spread.combine(phi), self.spread.combine(dphi)


def winkler_sine_shapes(
    s: np.ndarray,
    span_start_m: np.ndarray,
    span_length_m: np.ndarray,
    wavenumber_per_m: np.ndarray,
    characteristic_length_m: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Sine modes of simply supported spans under the Winkler-spread load, in closed form.

    ``Phi(s) = int_0^l sin(k y) k_W(y - x) dy`` with ``x = s - s0`` (``s0``, ``l``, ``k``: the
    span start, length and wavenumber of each mode) and ``k_W`` :func:`winkler_kernel` (not
    truncated): with ``k_W(x) = Re[(1 - i) exp(c |x| / L)] / (2 L)``, ``c = -1 + i``, and
    ``sin(k y) = (e^{iky} - e^{-iky}) / 2i``, each part of the span on either side of ``x``
    is an integral of an exponential. The slope is ``int_0^l k cos(k y) k_W(y - x) dy`` (the
    shape vanishes at both supports, so the convolution's derivative is that of the shape).

    Parameters
    ----------
    s : ndarray, (m,)
        Load positions [m].
    span_start_m, span_length_m, wavenumber_per_m : ndarray, (n,)
        Of each mode [m, m, 1/m].
    characteristic_length_m : float
        ``L`` [m] > 0.

    Returns
    -------
    phi, dphi : ndarray, (m, n)
        Spread shapes [-] and their slopes [1/m].
    """
    beta = 1.0 / float(characteristic_length_m)
    c = complex(-1.0, 1.0) * beta
    k = np.asarray(wavenumber_per_m, dtype=float)
    x = np.asarray(s, dtype=float)[:, None] - span_start_m
    length = np.broadcast_to(span_length_m, x.shape)
    mid = np.clip(x, 0.0, length)
    # int_0^l exp(+-i k y + c |y - x|) dy over [0, mid] (y <= x) and [mid, l] (y >= x):
    # the exponentials shared by +k and -k once (their real parts are <= 0: no overflow)
    # (beyond a support one part is empty: x clipped there, so that its two terms cancel
    # without overflowing)
    left_x, right_x = np.maximum(x, 0.0), np.minimum(x, length)
    ek = np.exp(1j * k * mid)
    near, far = np.exp(c * (left_x - mid)), np.exp(c * left_x)
    end, back = np.exp(c * (length - right_x)), np.exp(c * (mid - right_x))
    el = np.exp(1j * k * span_length_m)
    plus = (ek * near - far) / (1j * k - c) + (el * end - ek * back) / (1j * k + c)
    ek, el = ek.conj(), el.conj()
    minus = (ek * near - far) / (-1j * k - c) + (el * end - ek * back) / (-1j * k + c)
    weight = 0.5 * beta * complex(1.0, -1.0)
    phi = np.real(weight * (plus - minus) / 2j)
    dphi = np.real(weight * k * (plus + minus) / 2.0)
    return phi, dphi


class WinklerSineShapes:
    """Sine modes (:class:`bridges.modal_model.SineModeShapes`) under the Winkler-spread load,
    evaluated in closed form (:func:`winkler_sine_shapes`)."""

    def __init__(self, shapes, characteristic_length_m: float) -> None:
        self.shapes, self.length_m = shapes, float(characteristic_length_m)
        self.n_modes = shapes.n_modes

    def evaluate(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Spread shapes [-] and slopes [1/m], each ``(len(s), n_modes)``."""
        sh = self.shapes
        return winkler_sine_shapes(
            s, sh.span_start_m, sh.span_length_m, sh.wavenumber_per_m, self.length_m
        )


#: Gauss-Legendre points per piece of :func:`winkler_hermite_values`
HERMITE_GAUSS_POINTS = 8

_HERMITE_VALUE = np.array(  # coefficients of t^0..t^3 of the basis of [y_a, h m_a, y_b, h m_b]
    [[1.0, 0.0, -3.0, 2.0], [0.0, 1.0, -2.0, 1.0], [0.0, 0.0, 3.0, -2.0], [0.0, 0.0, -1.0, 1.0]]
)
_HERMITE_SLOPE = np.array(  # their t-derivatives
    [[0.0, -6.0, 6.0, 0.0], [1.0, -4.0, 3.0, 0.0], [0.0, 6.0, -6.0, 0.0], [0.0, -2.0, 3.0, 0.0]]
)


def winkler_hermite_values(
    s_m: np.ndarray,
    values: np.ndarray,
    slopes: np.ndarray,
    taper_m: float,
    characteristic_length_m: float,
    targets_m: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Tabulated shapes (cubic Hermite on a grid, linear tapers to zero beyond its ends: the
    interpolant of :class:`bridges.modal_model.TabulatedModeShapes`) under the Winkler-spread
    load, at ``targets_m``: :func:`winkler_hermite_pieces` of the grid's intervals and tapers.

    Returns
    -------
    values, slopes : ndarray, (len(targets_m), n_modes)
        Spread shapes [-] and slopes [1/m].
    """
    grid = np.asarray(s_m, dtype=float)
    tau = float(taper_m)
    y0, y1 = values[0], values[-1]
    h = np.diff(grid)[:, None]
    rows = np.concatenate(  # per piece [y_a, h m_a, y_b, h m_b] (tapers: linear, h m = y)
        [
            np.stack([np.zeros_like(y0), y0, y0, y0])[None],
            np.stack([values[:-1], h * slopes[:-1], values[1:], h * slopes[1:]], axis=1),
            np.stack([y1, -y1, np.zeros_like(y1), -y1])[None],
        ]
    )
    lo = np.concatenate([[grid[0] - tau], grid[:-1], [grid[-1]]])
    hi = np.concatenate([[grid[0]], grid[1:], [grid[-1] + tau]])
    return winkler_hermite_pieces(lo, hi, rows, characteristic_length_m, targets_m)


def hermite_pieces(fn, breakpoints_m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A function that is a cubic between ``breakpoints_m`` (continuous, zero outside them:
    e.g. the influence lines of simply supported spans) as Hermite pieces, exactly: on each
    piece the cubic through ``fn`` at ``t = 0, 1/3, 2/3, 1``, its end slopes by the four-point
    formulas ``(-11 y0 + 18 y1 - 9 y2 + 2 y3) / 2`` and its mirror (exact for cubics).

    Returns
    -------
    lo, hi : ndarray, (P,)
        The pieces' ends [m].
    rows : ndarray, (P, 4, n)
        ``[y_a, h m_a, y_b, h m_b]`` of each piece and column of ``fn``.
    """
    bp = np.unique(np.asarray(breakpoints_m, dtype=float))
    lo, hi = bp[:-1], bp[1:]
    t = np.array([0.0, 1.0, 2.0, 3.0]) / 3.0
    y = fn((lo[:, None] + (hi - lo)[:, None] * t).reshape(-1))
    y = np.asarray(y, dtype=float).reshape(lo.size, 4, -1)
    start = 0.5 * (-11.0 * y[:, 0] + 18.0 * y[:, 1] - 9.0 * y[:, 2] + 2.0 * y[:, 3])
    end = 0.5 * (11.0 * y[:, 3] - 18.0 * y[:, 2] + 9.0 * y[:, 1] - 2.0 * y[:, 0])
    return lo, hi, np.stack([y[:, 0], start, y[:, 3], end], axis=1)


def winkler_hermite_pieces(
    lo: np.ndarray,
    hi: np.ndarray,
    rows: np.ndarray,
    characteristic_length_m: float,
    targets_m: np.ndarray,
    *,
    reach: float = 21.0,
    chunk: int = 64,
) -> tuple[np.ndarray, np.ndarray]:
    """A piecewise cubic (zero outside its pieces) under the Winkler-spread load.

    The convolution with :func:`winkler_kernel` piece by piece: each piece split at the
    target, :data:`HERMITE_GAUSS_POINTS` Gauss-Legendre points on each part (the kernel is
    smooth on either side of the load, so the pieces' cubics are integrated to about
    round-off for pieces up to about the kernel's length), pieces within ``reach`` kernel
    lengths of the target (the kernel is below 1e-9 of its peak beyond 21). Slopes: the same
    for the derivative (the function is continuous, so the convolution's derivative is the
    convolution of its derivative).

    Parameters
    ----------
    lo, hi : ndarray, (P,)
        Ends of the pieces [m], increasing, not overlapping.
    rows : ndarray, (P, 4, n)
        Hermite coefficients ``[y_a, h m_a, y_b, h m_b]`` of each piece (``h = hi - lo``).
    characteristic_length_m : float
        ``L`` [m].
    targets_m : ndarray, (m,)
        Load positions [m], increasing.

    Returns
    -------
    values, slopes : ndarray, (m, n)
        The spread function [-] and its slope [1/m].
    """
    length = float(characteristic_length_m)
    xi, wi = np.polynomial.legendre.leggauss(HERMITE_GAUSS_POINTS)
    targets = np.asarray(targets_m, dtype=float)
    out_v = np.zeros((targets.size, rows.shape[2]))
    out_d = np.zeros_like(out_v)
    for i in range(0, targets.size, chunk):
        s = targets[i : i + chunk]
        p0 = int(np.searchsorted(hi, s[0] - reach * length))
        p1 = int(np.searchsorted(lo, s[-1] + reach * length, side="right"))
        if p1 <= p0:
            continue
        a, b = lo[p0:p1], hi[p0:p1]
        cut = np.clip(s[:, None], a, b)  # (t, p): each piece split at the load
        wv = np.zeros((s.size, p1 - p0, 4))
        wd = np.zeros_like(wv)
        for left, right in ((a, cut), (cut, b)):
            half = 0.5 * (right - left)  # (t, p)
            y = (left + half)[..., None] + half[..., None] * xi  # (t, p, g)
            tt = (y - a[:, None]) / (b - a)[:, None]
            k = winkler_kernel(y - s[:, None, None], length) * (half[..., None] * wi)
            powers = np.stack([np.ones_like(tt), tt, tt * tt, tt**3], axis=-1)  # (t, p, g, 4)
            kp = np.einsum("tpg,tpgr->tpr", k, powers)
            wv += kp @ _HERMITE_VALUE.T
            wd += (kp @ _HERMITE_SLOPE.T) / (b - a)[:, None]
        out_v[i : i + chunk] = np.einsum("tpj,pjn->tn", wv, rows[p0:p1])
        out_d[i : i + chunk] = np.einsum("tpj,pjn->tn", wd, rows[p0:p1])
    return out_v, out_d


def tabulated_spread_values(
    shapes, spread: LoadSpread, grid_m: np.ndarray, *, chunk: int = 64
) -> tuple[np.ndarray, np.ndarray]:
    """Spread shapes and slopes of ``shapes`` on ``grid_m`` [m], ``(len(grid), n_modes)`` each
    (slopes: the spread of the slopes), evaluated ``chunk`` grid points at a time."""
    grid = np.asarray(grid_m, dtype=float)
    values = np.empty((grid.size, shapes.n_modes))
    slopes = np.empty_like(values)
    for i in range(0, grid.size, chunk):
        phi, dphi = shapes.evaluate(spread.points(grid[i : i + chunk]))
        values[i : i + chunk] = spread.combine(phi)
        slopes[i : i + chunk] = spread.combine(dphi)
    return values, slopes

"""Horizontal alignment segments (straight, circular arc, clothoid) in closed form.

Each segment is a frozen dataclass that knows its length, its signed curvature at both ends and
its pose in its own local frame (start at the origin, heading 0 along the local x axis, local y to
the left). :class:`vbi.track.geometry.Alignment` chains segments into a track.

Sign conventions
----------------
- Curvature is signed: positive for a curve to the left (``direction=+1``, heading increasing
  counter-clockwise), negative for a curve to the right (``direction=-1``).
- Cant (superelevation angle, rotation of the track about its tangent) is given per segment as a
  magnitude in the curve's own sense: positive raises the *outer* rail (the right rail of a left
  curve, the left rail of a right curve). On a :class:`Straight`, which has no side, a positive
  cant raises the right rail (the sense of a left curve). The alignment stores the *signed* cant
  ``direction * cant``: positive means the right rail is higher and the track's up vector leans to
  the left (+y).

References
----------
.. [1] M. Abramowitz, I. A. Stegun, *Handbook of Mathematical Functions*, Dover, 1965, sec. 7.3
   (Fresnel integrals ``C(t) = int_0^t cos(pi u^2/2) du``, ``S(t)`` with ``sin``).
.. [2] E. Bertolazzi, M. Frego, "G1 fitting with clothoids", Math. Methods Appl. Sci. 38 (2015)
   881-897: generalised clothoid with curvature ``k0 + a s`` written as a shifted standard
   clothoid, and its ill-conditioning when ``|k0 / a|`` is large.
.. [3] Seed 001 eq 17: curve superelevation ``tan(gamma) = V^2 / (g R)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike
from scipy.special import fresnel

__all__ = [
    "Arc",
    "Clothoid",
    "Segment",
    "Straight",
    "equilibrium_cant",
    "quadratic_heading_integral",
]

#: Largest ``|k0 / a|`` [m] (shift of the standard clothoid) for which the Fresnel closed form is
#: used; beyond it the difference C(t) - C(t0) of two large arguments loses ~eps ``|k0/a|`` metres
#: and a composite Gauss-Legendre rule is used instead (ref. [2]).
FRESNEL_SHIFT_MAX_M = 1.0e4

_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)
_GL_X01 = 0.5 * (_GL_X + 1.0)  # nodes on [0, 1]
_GL_W01 = 0.5 * _GL_W  # weights on [0, 1]
_CANT_MAX = 0.5 * math.pi


def _check_positive(name: str, value: float, *, allow_inf: bool = False) -> float:
    """Return ``float(value)`` or raise ``ValueError`` naming the parameter and its range."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r} is invalid: must be a number > 0") from None
    ok = v > 0.0 and (math.isfinite(v) or (allow_inf and v == math.inf))
    if not ok:
        allowed = "> 0 (math.inf allowed for a straight end)" if allow_inf else "finite and > 0"
        raise ValueError(f"{name} = {value!r} is invalid: must be {allowed}")
    return v


def _check_direction(value: int) -> int:
    if value not in (1, -1) or isinstance(value, bool):
        raise ValueError(
            f"direction = {value!r} is invalid: must be +1 (curve to the left) "
            "or -1 (curve to the right)"
        )
    return int(value)


def _check_cant(name: str, value: float | None) -> float | None:
    if value is None:
        return None
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r} is invalid: must be a number in rad") from None
    if not (math.isfinite(v) and abs(v) < _CANT_MAX):
        raise ValueError(f"{name} = {value!r} rad is invalid: must be in (-pi/2, pi/2)")
    return v


def equilibrium_cant(speed_mps: ArrayLike, radius_m: ArrayLike, g: float = 9.81) -> np.ndarray:
    """Equilibrium cant angle ``gamma = atan(V^2 / (g R))`` (seed 001 eq 17).

    At this cant the resultant of gravity and the centripetal acceleration of a vehicle running at
    ``speed_mps`` is normal to the canted running surface (no lateral specific force).

    Parameters
    ----------
    speed_mps : array_like
        Vehicle speed V [m/s], >= 0.
    radius_m : array_like
        Curve radius R [m], > 0 (``inf`` gives 0).
    g : float, optional
        Gravitational acceleration [m/s^2], > 0.

    Returns
    -------
    numpy.ndarray or float
        Cant angle [rad] in [0, pi/2).

    Raises
    ------
    ValueError
        If a speed is negative or not finite, a radius not > 0, or ``g`` not > 0.
    """
    v = np.asarray(speed_mps, dtype=float)
    r = np.asarray(radius_m, dtype=float)
    if not np.all(np.isfinite(v) & (v >= 0.0)):
        raise ValueError(f"speed_mps = {speed_mps!r} is invalid: must be finite and >= 0")
    if not np.all(r > 0.0):
        raise ValueError(f"radius_m = {radius_m!r} is invalid: must be > 0")
    _check_positive("g", g)
    out = np.arctan(v * v / (g * r))
    return float(out) if out.ndim == 0 else out


def quadratic_heading_integral(
    k0: float, a: float, u: ArrayLike, panel_m: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """``int_0^u (cos, sin)(k0 t + a t^2 / 2) dt`` by composite 16-point Gauss-Legendre.

    Panels of length ``panel_m`` (default: heading change <= 0.25 rad and <= 5 m per panel) make
    the rule exact to rounding for the entire integrand; vectorized over ``u``.

    Parameters
    ----------
    k0 : float
        Curvature at ``t = 0`` [1/m].
    a : float
        Curvature rate [1/m^2].
    u : array_like
        Upper limits [m], >= 0.
    panel_m : float, optional
        Panel length [m].

    Returns
    -------
    x, y : numpy.ndarray
        Local coordinates [m], same shape as ``u``.
    """
    u = np.asarray(u, dtype=float)
    umax = float(np.max(u)) if u.size else 0.0
    if panel_m is None:
        kmax = abs(k0) + abs(a) * umax
        panel_m = min(5.0, 0.25 / kmax) if kmax > 0.0 else 5.0
    npan = int(math.ceil(umax / panel_m)) + 1
    edges = panel_m * np.arange(npan + 1)

    def _panel(t0: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        t = t0[..., None] + h[..., None] * _GL_X01
        th = t * (k0 + 0.5 * a * t)
        return h * (np.cos(th) @ _GL_W01), h * (np.sin(th) @ _GL_W01)

    px, py = _panel(edges[:-1], np.full(npan, panel_m))
    cx = np.concatenate(([0.0], np.cumsum(px)))
    cy = np.concatenate(([0.0], np.cumsum(py)))
    i = np.clip((u // panel_m).astype(int), 0, npan - 1)
    rx, ry = _panel(edges[i], u - edges[i])
    return cx[i] + rx, cy[i] + ry


def _arc_pose(k: float, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact pose on a circle of signed curvature ``k`` (``k = 0``: straight line).

    Chord ``2 sin(k u / 2) / k = u sinc(k u / 2 pi)`` at angle ``k u / 2``: no cancellation for
    large radii.
    """
    chord = u * np.sinc(k * u / (2.0 * math.pi))
    half = 0.5 * k * u
    return chord * np.cos(half), chord * np.sin(half), k * u


@dataclass(frozen=True)
class Segment:
    """Base class of horizontal alignment segments (do not instantiate)."""

    length_m: float
    """Segment length along the centreline [m], > 0."""

    @property
    def curvature_start(self) -> float:
        """Signed curvature at the segment start [1/m] (positive to the left)."""
        raise NotImplementedError

    @property
    def curvature_end(self) -> float:
        """Signed curvature at the segment end [1/m]."""
        raise NotImplementedError

    @property
    def curvature_rate(self) -> float:
        """Curvature change per unit length [1/m^2] (constant within a segment)."""
        return (self.curvature_end - self.curvature_start) / self.length_m

    def local_pose(self, u: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pose at local arc length ``u`` in the segment's own frame.

        The frame has its origin at the segment start, x along the start tangent, y to the left.

        Parameters
        ----------
        u : array_like
            Local arc length [m], normally in [0, ``length_m``].

        Returns
        -------
        x, y, theta : numpy.ndarray
            Local position [m] and heading change [rad], same shape as ``u``.
        """
        raise NotImplementedError


@dataclass(frozen=True)
class Straight(Segment):
    """Straight (tangent) segment.

    Parameters
    ----------
    length_m : float
        Length [m], > 0.
    cant_rad : float, optional
        Constant cant [rad], positive raising the right rail, in (-pi/2, pi/2).
    """

    cant_rad: float = 0.0
    """Constant cant [rad]; positive raises the right rail."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "length_m", _check_positive("length_m", self.length_m))
        cant = _check_cant("cant_rad", self.cant_rad)
        object.__setattr__(self, "cant_rad", 0.0 if cant is None else cant)

    @property
    def curvature_start(self) -> float:
        return 0.0

    @property
    def curvature_end(self) -> float:
        return 0.0

    def local_pose(self, u: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        u = np.asarray(u, dtype=float)
        return u.copy(), np.zeros_like(u), np.zeros_like(u)


@dataclass(frozen=True)
class Arc(Segment):
    """Circular arc of constant radius.

    Parameters
    ----------
    length_m : float
        Arc length [m], > 0.
    radius_m : float
        Radius [m], finite and > 0.
    direction : int, optional
        +1 curve to the left, -1 curve to the right.
    cant_rad : float or None, optional
        Constant cant [rad], positive raising the outer rail, in (-pi/2, pi/2). ``None``: the
        equilibrium cant of the alignment's design speed (0 if it has none).
    """

    radius_m: float
    """Radius [m], finite and > 0."""
    direction: int = 1
    """+1 curve to the left, -1 to the right."""
    cant_rad: float | None = None
    """Constant cant [rad], positive raising the outer rail; None: from the design speed."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "length_m", _check_positive("length_m", self.length_m))
        object.__setattr__(self, "radius_m", _check_positive("radius_m", self.radius_m))
        object.__setattr__(self, "direction", _check_direction(self.direction))
        object.__setattr__(self, "cant_rad", _check_cant("cant_rad", self.cant_rad))

    @property
    def curvature_start(self) -> float:
        return self.direction / self.radius_m

    @property
    def curvature_end(self) -> float:
        return self.direction / self.radius_m

    def local_pose(self, u: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return _arc_pose(self.curvature_start, np.asarray(u, dtype=float))


@dataclass(frozen=True)
class Clothoid(Segment):
    """Clothoid (Euler spiral) transition: curvature linear in arc length.

    Curvature ``k(u) = k0 + (k1 - k0) u / L`` with ``k0 = direction / radius_start_m`` and
    ``k1 = direction / radius_end_m``; an infinite radius is a straight end. Positions come from
    the Fresnel integrals in closed form (shifted standard clothoid, ref. [2]); a composite
    Gauss-Legendre rule is used only when the shift ``|k0 / a|`` exceeds
    :data:`FRESNEL_SHIFT_MAX_M` (almost constant curvature), where the closed form loses digits.

    Parameters
    ----------
    length_m : float
        Length [m], > 0.
    radius_start_m, radius_end_m : float
        Radii at the start and end [m], > 0 (``math.inf`` for a straight end).
    direction : int, optional
        +1 curve to the left, -1 curve to the right.
    cant_start_rad, cant_end_rad : float or None, optional
        Cant at the ends [rad], positive raising the outer rail; linear run-out in between.
        ``None``: interpolated linearly in s between the neighbouring fixed cant values, so the
        run-out joins the adjacent straight and arc continuously.
    """

    radius_start_m: float
    """Radius at the start [m] (inf: straight end)."""
    radius_end_m: float
    """Radius at the end [m] (inf: straight end)."""
    direction: int = 1
    """+1 curve to the left, -1 to the right."""
    cant_start_rad: float | None = None
    """Cant at the start [rad]; None: continuous with the neighbours."""
    cant_end_rad: float | None = None
    """Cant at the end [rad]; None: continuous with the neighbours."""
    _k0: float = field(init=False, repr=False, compare=False, default=0.0)
    _a: float = field(init=False, repr=False, compare=False, default=0.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, "length_m", _check_positive("length_m", self.length_m))
        for name in ("radius_start_m", "radius_end_m"):
            value = _check_positive(name, getattr(self, name), allow_inf=True)
            object.__setattr__(self, name, value)
        object.__setattr__(self, "direction", _check_direction(self.direction))
        for name in ("cant_start_rad", "cant_end_rad"):
            object.__setattr__(self, name, _check_cant(name, getattr(self, name)))
        k0 = self.direction / self.radius_start_m
        k1 = self.direction / self.radius_end_m
        object.__setattr__(self, "_k0", k0)
        object.__setattr__(self, "_a", (k1 - k0) / self.length_m)

    @property
    def curvature_start(self) -> float:
        return self.direction / self.radius_start_m

    @property
    def curvature_end(self) -> float:
        return self.direction / self.radius_end_m

    def local_pose(self, u: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        u = np.asarray(u, dtype=float)
        k0, a = self._k0, self._a
        theta = u * (k0 + 0.5 * a * u)
        if a == 0.0:
            return _arc_pose(k0, u)
        b = k0 / a  # shift: the standard clothoid's origin lies at u = -b
        if abs(b) > FRESNEL_SHIFT_MAX_M:
            x, y = quadratic_heading_integral(k0, a, u)
            return x, y, theta
        # theta(u) = sg (pi/2) t^2 - k0^2 / (2a),  t = c (u + b),  c = sqrt(|a| / pi)
        sg = 1.0 if a > 0.0 else -1.0
        c = math.sqrt(abs(a) / math.pi)
        s_t, c_t = fresnel(c * (u + b))
        s_0, c_0 = fresnel(c * b)
        dc = (c_t - c_0) / c
        ds = sg * (s_t - s_0) / c
        ph = -0.5 * k0 * b
        cp, sp = math.cos(ph), math.sin(ph)
        return cp * dc - sp * ds, sp * dc + cp * ds, theta

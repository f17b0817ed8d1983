"""Track alignment: chained straight, arc and clothoid segments with cant; fast projection.

Frames (DESIGN.md section 3)
----------------------------
- World: X east, Y north, Z up (right-handed). Heading is measured counter-clockwise from +X.
- Track: ``s`` along the centreline, ``y`` lateral positive to the left looking forward, ``z`` up.
  The *canted* track frame at ``s`` is the horizontal frame ``(t, n, up)`` rotated about the
  tangent so that the right rail rises by the signed cant ``phi``::

      n_c = cos(phi) n - sin(phi) up,     u_c = sin(phi) n + cos(phi) up

  i.e. for positive ``phi`` (normal superelevation of a left curve) ``u_c`` leans towards the
  centre of the curve. :meth:`Alignment.frame` returns ``[t, n_c, u_c]`` as columns.

The centreline is horizontal, ``Z = start_xyz_m[2]``: a vertical gradient is not modelled (it
would make ``s`` differ from the horizontal arc length; add it with a vertical profile when a
study needs it). Beyond ``[0, total_length]`` the alignment continues straight along the end
tangents with the end cant, so projection of points slightly beyond the ends stays well defined.

Evaluation
----------
At construction every segment is sampled at stations (spacing <= ``station_spacing_m`` and
<= 0.2 rad of heading change) whose poses come from the segments' closed forms (exact circle
chords; Fresnel integrals for clothoids). Between stations the heading is exactly quadratic in
``s``, and ``position`` adds the 4-point Gauss-Legendre integral of ``(cos, sin)(theta)`` from
the station on the left: rounding-level accuracy (~1e-13 m), no loop over points, no branch per
segment type. :meth:`Alignment.project` takes the nearest station (k-d tree) or a caller's guess
and iterates on the tangent condition ``(P - c(s)) . t(s) = 0`` with the foot point on the
osculating circle (exact on arcs and straights) plus a Halley correction for the curvature rate
(cubic convergence on clothoids): 2-3 vectorized iterations reach rounding level.

References
----------
.. [1] Seed 001 eq 17: superelevation ``tan(gamma) = V^2 / (g R)``.
.. [2] E. Bertolazzi, M. Frego, "G1 fitting with clothoids", Math. Methods Appl. Sci. 38 (2015)
   881-897 (clothoid closed forms).
.. [3] W. Wang, H. Pottmann, Y. Liu, "Fitting B-spline curves to point clouds by
   curvature-based squared distance minimization", ACM TOG 25 (2006) 214-238 (point-to-curve
   foot point by Newton iteration on the orthogonality condition).
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial import cKDTree

from vbi.track.segments import (
    Arc,
    Clothoid,
    Segment,
    Straight,
    equilibrium_cant,
)

__all__ = [
    "Alignment",
    "Arc",
    "Clothoid",
    "Segment",
    "Straight",
    "TrackProjection",
    "equilibrium_cant",
]

# 4 nodes: exact to rounding for <= 0.2 rad of heading change per station interval (the
# Gauss-Legendre remainder ~ (k h)^8 (4!)^4 / (9 (8!)^3) h ~ 1e-15 h).
_GL_X, _GL_W = np.polynomial.legendre.leggauss(4)
_GL_X01 = 0.5 * (_GL_X + 1.0)
_GL_W01 = 0.5 * _GL_W
_MAX_STATION_TURN_RAD = 0.2
_TREE_SPACING_M = 2.0
# Columns of the station table.
_S, _X, _Y, _TH, _K, _A, _PHI, _DPHI = range(8)
# A run of constant curvature is projected in closed form when it turns by less than this
# [rad] (the branch cut of the angle about its centre lies opposite the run's middle).
_RUN_MAX_TURN_RAD = 2.0 * math.pi - 1.0
# ... and when every point is farther than this fraction of the radius from the centre.
_RUN_MIN_RADIUS_FRACTION = 0.1


class TrackProjection(NamedTuple):
    """Projection of points on the alignment with the track frame at their stations.

    All arrays have shape ``(n,)`` except ``trig``; see :meth:`Alignment.project_frame`.
    """

    s: np.ndarray  #: station [m]
    y: np.ndarray  #: canted lateral offset [m], left positive
    z: np.ndarray  #: canted vertical offset [m]
    heading: np.ndarray  #: heading [rad] at ``s`` (counter-clockwise from +X)
    cant: np.ndarray  #: signed cant [rad] at ``s`` (positive: right rail up)
    curvature: np.ndarray  #: signed horizontal curvature [1/m] at ``s``
    trig: np.ndarray  #: (2, 2, n): ``[cos; sin]`` of ``[heading; cant]``

    @property
    def tangent(self) -> np.ndarray:
        """Unit horizontal tangents ``(cos theta, sin theta, 0)``, shape ``(n, 3)``."""
        c, s = self.trig[:, 0]
        return np.stack((c, s, np.zeros_like(c)), axis=-1)

    @property
    def lateral_normal(self) -> np.ndarray:
        """Unit horizontal normals to the left ``(-sin theta, cos theta, 0)``, ``(n, 3)``."""
        c, s = self.trig[:, 0]
        return np.stack((-s, c, np.zeros_like(c)), axis=-1)


class Alignment:
    """Horizontal alignment of consecutive segments with cant, G1 continuous by construction.

    Parameters
    ----------
    segments : sequence of Segment
        :class:`Straight`, :class:`Arc` and :class:`Clothoid` in running order. Each starts at the
        end position and heading of the previous one (G1). Curvature jumps at joints are allowed
        (e.g. straight to arc) unless ``require_g2``.
    start_xyz_m : sequence of 3 floats, optional
        World position of ``s = 0`` [m].
    start_heading_rad : float, optional
        Heading at ``s = 0`` [rad], counter-clockwise from +X (east).
    design_speed_mps : float, optional
        Design speed [m/s]: arcs with ``cant_rad=None`` get the equilibrium cant
        ``atan(V^2 / (g R))`` (seed 001 eq 17). Without it they get zero cant.
    max_cant_rad : float, optional
        Upper limit (0, pi/2) on the cant derived from ``design_speed_mps`` (explicit cants are
        kept as given). E.g. ``atan(0.09)`` for the 9 % superelevation rate of seed 001.
    require_g2 : bool, optional
        Raise ``ValueError`` if curvature jumps by more than 1e-12 1/m at a joint.
    station_spacing_m : float, optional
        Largest station spacing [m] of the internal table used for evaluation and projection.
    g : float, optional
        Gravitational acceleration [m/s^2] for the equilibrium cant.

    Raises
    ------
    ValueError
        On an empty or invalid segment list, or a parameter out of range (the message names it).
    """

    def __init__(
        self,
        segments: Sequence[Segment],
        *,
        start_xyz_m: Sequence[float] = (0.0, 0.0, 0.0),
        start_heading_rad: float = 0.0,
        design_speed_mps: float | None = None,
        max_cant_rad: float | None = None,
        require_g2: bool = False,
        station_spacing_m: float = 0.25,
        g: float = 9.81,
    ) -> None:
        segs = tuple(segments)
        if not segs:
            raise ValueError("segments = () is invalid: must hold at least one segment")
        for i, seg in enumerate(segs):
            if not isinstance(seg, Straight | Arc | Clothoid):
                raise ValueError(
                    f"segments[{i}] = {seg!r} is invalid: must be Straight, Arc or Clothoid"
                )
        p0 = np.asarray(start_xyz_m, dtype=float)
        if p0.shape != (3,) or not np.all(np.isfinite(p0)):
            raise ValueError(f"start_xyz_m = {start_xyz_m!r} is invalid: must be 3 finite floats")
        if not math.isfinite(float(start_heading_rad)):
            raise ValueError(
                f"start_heading_rad = {start_heading_rad!r} is invalid: must be finite"
            )
        if design_speed_mps is not None and not (
            math.isfinite(float(design_speed_mps)) and design_speed_mps >= 0.0
        ):
            raise ValueError(
                f"design_speed_mps = {design_speed_mps!r} is invalid: must be finite and >= 0"
            )
        if max_cant_rad is not None and not (0.0 < float(max_cant_rad) < 0.5 * math.pi):
            raise ValueError(f"max_cant_rad = {max_cant_rad!r} is invalid: must be in (0, pi/2)")
        if not (math.isfinite(float(station_spacing_m)) and station_spacing_m > 0.0):
            raise ValueError(
                f"station_spacing_m = {station_spacing_m!r} is invalid: must be finite and > 0"
            )
        if not (math.isfinite(float(g)) and g > 0.0):
            raise ValueError(f"g = {g!r} is invalid: must be finite and > 0")

        self._segments = segs
        self._z0 = float(p0[2])
        lengths = np.array([seg.length_m for seg in segs])
        self._bounds = np.concatenate(([0.0], np.cumsum(lengths)))
        self._length = float(self._bounds[-1])
        k_start = np.array([seg.curvature_start for seg in segs])
        k_end = np.array([seg.curvature_end for seg in segs])
        self._jumps = k_start[1:] - k_end[:-1]
        if require_g2 and self._jumps.size and np.max(np.abs(self._jumps)) > 1e-12:
            i = int(np.argmax(np.abs(self._jumps)))
            raise ValueError(
                f"require_g2: curvature jumps by {self._jumps[i]:.6g} 1/m at the joint of "
                f"segments[{i}] and segments[{i + 1}] (s = {self._bounds[i + 1]:.6g} m); "
                "allowed |jump| <= 1e-12 1/m (insert a Clothoid)"
            )
        cant0, cant1 = self._resolve_cant(design_speed_mps, max_cant_rad, g)
        self._build_table(p0[:2], float(start_heading_rad), station_spacing_m, cant0, cant1)

    # ------------------------------------------------------------------ construction
    def _resolve_cant(
        self, speed: float | None, cant_max: float | None, g: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Signed cant at the start and end of each segment [rad] (positive: right rail up)."""
        n = len(self._segments)
        c0 = np.full(n, np.nan)
        c1 = np.full(n, np.nan)
        for i, seg in enumerate(self._segments):
            if isinstance(seg, Straight):
                c0[i] = c1[i] = seg.cant_rad
            elif isinstance(seg, Arc):
                mag = seg.cant_rad
                if mag is None:
                    mag = 0.0 if speed is None else equilibrium_cant(speed, seg.radius_m, g)
                    if cant_max is not None:
                        mag = min(mag, cant_max)
                c0[i] = c1[i] = seg.direction * mag
            else:
                if seg.cant_start_rad is not None:
                    c0[i] = seg.direction * seg.cant_start_rad
                if seg.cant_end_rad is not None:
                    c1[i] = seg.direction * seg.cant_end_rad
        # A free clothoid end at the start or end of the alignment with an infinite radius has
        # zero cant (run-out from level track); other free ends are linear in s between the
        # neighbouring fixed values (constant beyond the last one).
        first, last = self._segments[0], self._segments[-1]
        if isinstance(first, Clothoid) and np.isnan(c0[0]) and first.radius_start_m == math.inf:
            c0[0] = 0.0
        if isinstance(last, Clothoid) and np.isnan(c1[-1]) and last.radius_end_m == math.inf:
            c1[-1] = 0.0
        s_all = np.concatenate((self._bounds[:-1], self._bounds[1:]))
        c_all = np.concatenate((c0, c1))
        order = np.argsort(s_all, kind="stable")
        s_all, c_all = s_all[order], c_all[order]
        fixed = ~np.isnan(c_all)
        if not np.any(fixed):
            return np.zeros(n), np.zeros(n)
        for arr, s_q in ((c0, self._bounds[:-1]), (c1, self._bounds[1:])):
            free = np.isnan(arr)
            arr[free] = np.interp(s_q[free], s_all[fixed], c_all[fixed])
        return c0, c1

    def _build_table(
        self, xy0: np.ndarray, th0: float, spacing: float, cant0: np.ndarray, cant1: np.ndarray
    ) -> None:
        rows = []
        xy, th = xy0.copy(), th0
        for i, seg in enumerate(self._segments):
            L = seg.length_m
            kmax = max(abs(seg.curvature_start), abs(seg.curvature_end))
            step = min(spacing, _MAX_STATION_TURN_RAD / kmax) if kmax > 0.0 else spacing
            m = max(1, math.ceil(L / step - 1e-9))
            u = np.linspace(0.0, L, m + 1)
            lx, ly, lth = seg.local_pose(u)
            c, s = math.cos(th), math.sin(th)
            wx = xy[0] + c * lx - s * ly
            wy = xy[1] + s * lx + c * ly
            k = seg.curvature_start + seg.curvature_rate * u
            dphi = (cant1[i] - cant0[i]) / L
            tab = np.column_stack(
                (
                    self._bounds[i] + u,
                    wx,
                    wy,
                    th + lth,
                    k,
                    np.full(m + 1, seg.curvature_rate),
                    cant0[i] + dphi * u,
                    np.full(m + 1, dphi),
                )
            )
            rows.append(tab[:-1])
            xy = np.array([wx[-1], wy[-1]])
            th = th + float(lth[-1])
        end = np.array([[self._length, xy[0], xy[1], th, 0.0, 0.0, cant1[-1], 0.0]])
        first = rows[0][:1].copy()
        first[0, [_K, _A, _DPHI]] = 0.0
        body = np.vstack(rows)
        # Columns of the table as contiguous rows (8, n_stations + 2); rows 0 and -1 are the
        # straight extensions before s = 0 and after s = total_length.
        self._cols = np.ascontiguousarray(np.vstack((first, body, end)).T)
        self._edges = np.concatenate((body[:, _S], [np.nextafter(self._length, np.inf)]))
        # Coarse lookup for project(): every stride-th station (~_TREE_SPACING_M apart); the
        # k-d tree query cost grows with the number of stations, the iteration converges from
        # metres away.
        self._tree_stride = max(1, round(_TREE_SPACING_M / spacing))
        self._tree = cKDTree(body[:: self._tree_stride, _X : _Y + 1])
        self._build_runs()

    def _build_runs(self) -> None:
        """Maximal runs of constant curvature (straights, arcs and the end extensions).

        ``self._run_starts`` holds their first stations (for :func:`bisect.bisect_right`) and
        ``self._runs`` per run ``(lo, hi, k, s_m, x, y, cos, sin)``: bounds [m], curvature
        [1/m], an anchor station ``s_m`` (the middle of a finite run) with its point and the
        cosine and sine of its heading; ``None`` for a run that is not projected in closed form
        (a clothoid, or a run turning by more than ``_RUN_MAX_TURN_RAD``).
        """
        spans: list[list] = [[-math.inf, 0.0, 0.0]]  # [lo, hi, k]; the extension before 0
        for i, seg in enumerate(self._segments):
            k = seg.curvature_start if seg.curvature_rate == 0.0 else math.nan
            lo, hi = float(self._bounds[i]), float(self._bounds[i + 1])
            if spans[-1][2] == k:  # nan never compares equal: clothoids stay apart
                spans[-1][1] = hi
            else:
                spans.append([lo, hi, k])
        if spans[-1][2] == 0.0:
            spans[-1][1] = math.inf
        else:
            spans.append([self._length, math.inf, 0.0])
        runs = []
        for lo, hi, k in spans:
            if math.isnan(k) or (k != 0.0 and abs(k) * (hi - lo) > _RUN_MAX_TURN_RAD):
                runs.append(None)
                continue
            # anchor in the middle (1 m into the extensions of an infinite run)
            lo_f = lo if math.isfinite(lo) else min(hi, 0.0) - 1.0
            hi_f = hi if math.isfinite(hi) else max(lo, self._length) + 1.0
            s_m = 0.5 * (lo_f + hi_f)
            row, h = self._rows(np.array([s_m]))
            x, y = self._xy(row, h)
            th = float(self._heading(row, h)[0])
            runs.append((lo, hi, k, s_m, float(x[0]), float(y[0]), math.cos(th), math.sin(th)))
        self._run_starts = [lo for lo, _, _ in spans]
        self._runs = tuple(runs)

    # ------------------------------------------------------------------ properties
    @property
    def segments(self) -> tuple[Segment, ...]:
        """The segments in running order."""
        return self._segments

    @property
    def total_length(self) -> float:
        """Total centreline length [m]."""
        return self._length

    @property
    def boundaries(self) -> np.ndarray:
        """Stations of the segment joints [m], ``(n_segments + 1,)`` from 0 to ``total_length``."""
        return self._bounds.copy()

    @property
    def curvature_jumps(self) -> np.ndarray:
        """Curvature jump start(i+1) - end(i) at each joint [1/m], ``(n_segments - 1,)``."""
        return self._jumps.copy()

    def segment_index(self, s: ArrayLike) -> np.ndarray:
        """Index of the segment containing station ``s`` [m] (clipped to the first/last)."""
        s = np.asarray(s, dtype=float)
        i = np.searchsorted(self._bounds, s, side="right") - 1
        return np.clip(i, 0, len(self._segments) - 1)

    # ------------------------------------------------------------------ evaluation core
    def _rows(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Station-table columns ``(8, n)`` at ``s`` (1-D) and the offsets ``h = s - s_row``."""
        row = self._cols.take(self._edges.searchsorted(s, "right"), axis=1)
        return row, s - row[_S]

    @staticmethod
    def _xy(row: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Centreline XY at ``s_row + h``: station + Gauss-Legendre integral of the heading."""
        t = h[:, None] * _GL_X01
        th = row[_TH, :, None] + t * (row[_K, :, None] + 0.5 * row[_A, :, None] * t)
        return row[_X] + h * (np.cos(th) @ _GL_W01), row[_Y] + h * (np.sin(th) @ _GL_W01)

    @staticmethod
    def _heading(row: np.ndarray, h: np.ndarray) -> np.ndarray:
        return row[_TH] + h * (row[_K] + 0.5 * row[_A] * h)

    def _flat(self, s: ArrayLike) -> tuple[np.ndarray, tuple[int, ...]]:
        s = np.asarray(s, dtype=float)
        return s.reshape(-1), s.shape

    # ------------------------------------------------------------------ public evaluation
    def position(self, s: ArrayLike) -> np.ndarray:
        """World position of the centreline at station ``s``.

        Parameters
        ----------
        s : array_like
            Stations [m], any shape.

        Returns
        -------
        numpy.ndarray
            Positions [m], shape ``s.shape + (3,)``.
        """
        sf, shape = self._flat(s)
        row, h = self._rows(sf)
        x, y = self._xy(row, h)
        return np.stack((x, y, np.full_like(x, self._z0)), axis=-1).reshape(shape + (3,))

    def heading(self, s: ArrayLike) -> np.ndarray:
        """Heading [rad] (counter-clockwise from +X, continuous, not wrapped), shape of ``s``."""
        sf, shape = self._flat(s)
        row, h = self._rows(sf)
        return self._heading(row, h).reshape(shape)

    def curvature(self, s: ArrayLike) -> np.ndarray:
        """Signed horizontal curvature [1/m] (positive to the left), shape of ``s``."""
        sf, shape = self._flat(s)
        row, h = self._rows(sf)
        return (row[_K] + row[_A] * h).reshape(shape)

    def cant(self, s: ArrayLike) -> np.ndarray:
        """Signed cant [rad]: positive raises the right rail (banks into a left curve)."""
        sf, shape = self._flat(s)
        row, h = self._rows(sf)
        return (row[_PHI] + row[_DPHI] * h).reshape(shape)

    def tangent(self, s: ArrayLike) -> np.ndarray:
        """Unit horizontal tangent ``(cos theta, sin theta, 0)``, shape ``s.shape + (3,)``."""
        th = self.heading(s)
        return np.stack((np.cos(th), np.sin(th), np.zeros_like(th)), axis=-1)

    def lateral_normal(self, s: ArrayLike) -> np.ndarray:
        """Unit horizontal normal to the left ``(-sin theta, cos theta, 0)`` (not canted)."""
        th = self.heading(s)
        return np.stack((-np.sin(th), np.cos(th), np.zeros_like(th)), axis=-1)

    def frame(self, s: ArrayLike) -> np.ndarray:
        """Rotation matrices of the canted track frame, shape ``s.shape + (3, 3)``.

        Columns: tangent ``t``, canted lateral ``n_c`` (to the left), canted up ``u_c``; world
        components of a track-frame vector ``v`` are ``frame(s) @ v``.
        """
        sf, shape = self._flat(s)
        row, h = self._rows(sf)
        return self._frame(self._heading(row, h), row[_PHI] + row[_DPHI] * h).reshape(
            shape + (3, 3)
        )

    def position_and_frame(self, s: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`position` and :meth:`frame` from one table lookup."""
        sf, shape = self._flat(s)
        row, h = self._rows(sf)
        x, y = self._xy(row, h)
        pos = np.stack((x, y, np.full_like(x, self._z0)), axis=-1)
        rot = self._frame(self._heading(row, h), row[_PHI] + row[_DPHI] * h)
        return pos.reshape(shape + (3,)), rot.reshape(shape + (3, 3))

    @staticmethod
    def _frame(th: np.ndarray, phi: np.ndarray) -> np.ndarray:
        c, s = np.cos(th), np.sin(th)
        cp, sp = np.cos(phi), np.sin(phi)
        rot = np.empty(th.shape + (3, 3))
        rot[:, 0, 0], rot[:, 1, 0], rot[:, 2, 0] = c, s, 0.0
        rot[:, 0, 1], rot[:, 1, 1], rot[:, 2, 1] = -s * cp, c * cp, -sp
        rot[:, 0, 2], rot[:, 1, 2], rot[:, 2, 2] = -s * sp, c * sp, cp
        return rot

    # ------------------------------------------------------------------ projection
    def project(
        self,
        points: ArrayLike,
        s_guess: ArrayLike | None = None,
        *,
        tol_m: float = 1e-5,
        max_iter: int = 12,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Project world points onto the alignment: ``(s, y, z)`` in the canted track frame.

        Solves ``(P - c(s)) . t(s) = 0`` (the tangent is horizontal, so ``s`` does not depend on
        cant), then ``y = (P - c(s)) . n_c(s)``, ``z = (P - c(s)) . u_c(s)``; hence
        ``position(s) + y n_c + z u_c == P``. The step is the exact foot point on the osculating
        circle, ``ds = atan2(k d_t, 1 - k d_n) / k`` (exact on straights and arcs), divided by the
        Halley factor ``1 - f f'' / (2 f'^2)`` with ``f'' = a d_n`` for the curvature rate ``a``
        of clothoids (cubic convergence). With ``s_guess`` in a run of constant curvature
        (straights and arcs, joined while their curvature is equal) the foot point is the
        closed form on that line or circle, without iteration, when it falls in the run.

        Parameters
        ----------
        points : array_like
            World points [m], shape ``(n, 3)`` (or ``(3,)``).
        s_guess : array_like, optional
            Stations [m] near the answer (e.g. from the previous time step), shape ``(n,)``;
            default: the nearest station of the internal table (k-d tree).
        tol_m : float, optional
            Stop after a step whose largest update is below ``tol_m`` [m] (the offsets are then
            corrected to second order in the step); with the cubic convergence the remaining
            error is of order ``tol_m^3 / R^2``, far below rounding.
        max_iter : int, optional
            Iteration limit.

        Returns
        -------
        s, y, z : numpy.ndarray
            Station [m], canted lateral offset [m] (left positive), canted vertical offset [m],
            each of shape ``(n,)`` (scalars for a single point).

        Raises
        ------
        ValueError
            If ``points`` has the wrong shape, or the iteration does not converge (point beyond
            the centre of curvature or ambiguous: keep ``|y|`` well below the radius).

        Notes
        -----
        The answer is the closest centreline point for points within the reach of the curve
        (``|y|`` below the smallest radius, and the alignment not coming back near itself).
        """
        single = np.shape(points) == (3,)
        r = self.project_frame(points, s_guess, tol_m=tol_m, max_iter=max_iter)
        if single:
            return r.s[0], r.y[0], r.z[0]
        return r.s, r.y, r.z

    def project_frame(
        self,
        points: ArrayLike,
        s_guess: ArrayLike | None = None,
        *,
        tol_m: float = 1e-5,
        max_iter: int = 12,
    ) -> TrackProjection:
        """:meth:`project` and the track frame at the projected stations, in one pass.

        The heading, cant and curvature come from the station table at the final ``s`` (the
        same values as :meth:`heading`, :meth:`cant` and :meth:`curvature` there), with their
        cosines and sines.

        Parameters
        ----------
        points : array_like
            World points [m], shape ``(n, 3)`` (or ``(3,)``, giving arrays of shape ``(1,)``).
        s_guess : array_like, optional
            Stations [m] near the answer, shape ``(n,)`` (see :meth:`project`).
        tol_m : float, optional
            Tolerance [m] of the iteration (see :meth:`project`).
        max_iter : int, optional
            Iteration limit.

        Returns
        -------
        TrackProjection
            ``s`` [m], ``y`` [m], ``z`` [m], ``heading`` [rad], ``cant`` [rad], ``curvature``
            [1/m] and ``trig`` (2, 2, n): ``[cos; sin]`` of ``[heading; cant]``.

        Raises
        ------
        ValueError
            As :meth:`project`.
        """
        p = np.asarray(points, dtype=float)
        p = p.reshape(1, 3) if p.shape == (3,) else p
        if p.ndim != 2 or p.shape[1] != 3:
            raise ValueError(f"points of shape {np.shape(points)} is invalid: must be (n, 3)")
        px, py = p[:, 0], p[:, 1]
        s, dn = self._foot(px, py, s_guess, tol_m, max_iter)
        row, h = self._rows(s)  # cant is only C0 at joints: evaluate it at the final s
        angles = np.empty((2, s.size))
        np.add(row[_TH], h * (row[_K] + 0.5 * row[_A] * h), out=angles[0])
        np.add(row[_PHI], row[_DPHI] * h, out=angles[1])
        trig = np.empty((2, 2, s.size))  # [cos; sin] x [heading; cant]
        np.cos(angles, out=trig[0])
        np.sin(angles, out=trig[1])
        cp, sp = trig[0, 1], trig[1, 1]
        dz = p[:, 2] - self._z0
        yo = dn * cp - dz * sp
        zo = dn * sp + dz * cp
        return TrackProjection(s, yo, zo, angles[0], angles[1], row[_K] + row[_A] * h, trig)

    def _foot(
        self,
        px: np.ndarray,
        py: np.ndarray,
        s_guess: ArrayLike | None,
        tol_m: float,
        max_iter: int,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Foot points: stations ``s`` [m] and horizontal offsets ``(P - c(s)) . n(s)`` [m]."""
        if s_guess is None:
            n = px.size
            _, idx = self._tree.query(np.column_stack((px, py)), workers=-1 if n > 20000 else 1)
            row = self._cols.take(idx * self._tree_stride + 1, axis=1)
            s, h = row[_S].copy(), np.zeros(n)
            x, y = row[_X], row[_Y]
        else:
            s = np.asarray(s_guess, dtype=float)
            if s.shape != px.shape:
                s = np.broadcast_to(s, px.shape)
            if s.size:
                run = self._runs[bisect_right(self._run_starts, float(s[0])) - 1]
                if run is not None:
                    foot = self._foot_on_run(px, py, run)
                    if foot is not None:
                        return foot
            row, h = self._rows(s)
            x, y = self._xy(row, h)
        tol2 = tol_m * tol_m
        for _ in range(max_iter):
            th = self._heading(row, h)
            k = row[_K] + row[_A] * h
            c, sn = np.cos(th), np.sin(th)
            dx, dy = px - x, py - y
            dt = dx * c + dy * sn
            dn = dy * c - dx * sn
            den = 1.0 - k * dn
            # foot point on the osculating circle, ds = atan(q)/q * dt/den with q = k dt/den,
            # with a Halley correction for the curvature rate a (f'' = a dn).
            dtd = dt / den
            q = k * dtd
            q += np.copysign(1e-300, q)
            ds = np.arctan(q) / q * dtd / (1.0 - 0.5 * row[_A] * dn * dtd / den)
            s = s + ds
            if ds @ ds < tol2:
                # Last (small) step: (P - c(s + d)) . n(s + d) = dn - k d (dt - d/2) + O(d^3).
                return s, dn - k * ds * (dt - 0.5 * ds)
            row, h = self._rows(s)
            x, y = self._xy(row, h)
        if not (np.all(den > 0.0) and np.max(np.abs(ds)) < 1e-6):
            raise ValueError(
                f"project: no convergence in max_iter = {max_iter} iterations "
                f"(max |ds| = {np.max(np.abs(ds)):.3g} m); points must lie within the "
                "reach of the curve (|y| well below the radius)"
            )
        th = self._heading(row, h)
        return s, (py - y) * np.cos(th) - (px - x) * np.sin(th)

    @staticmethod
    def _foot_on_run(
        px: np.ndarray, py: np.ndarray, run: tuple[float, ...]
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """Closed-form foot points on the line or circle of a constant-curvature run.

        With ``(a, b)`` the components of ``P`` minus the anchor point along the tangent and the
        left normal at the anchor station ``s_m``, a straight gives ``s = s_m + a``, ``d_n = b``.
        On a circle of radius ``R`` turning to the side ``g = sign(k)`` the centre lies at
        ``(0, g R)``; with ``w = R - g b`` the foot point turns by ``atan2(a, w)`` about it,
        ``s = s_m + R atan2(a, w)``, and ``d_n = g (R - rho)``, ``rho = hypot(a, w)``, is
        evaluated as ``(b (R + w) - g a^2) / (R + rho)`` (no cancellation of ``R - rho``).

        Returns
        -------
        tuple of ndarray or None
            ``(s, d_n)`` [m], or ``None`` if a foot point leaves the run or a point lies near
            the centre of curvature (then the iteration decides).
        """
        lo, hi, k, s_m, x_m, y_m, c, sn = run
        dx, dy = px - x_m, py - y_m
        a = dx * c + dy * sn
        b = dy * c - dx * sn
        if k == 0.0:
            s, dn = a + s_m, b
        else:
            g, r = math.copysign(1.0, k), 1.0 / abs(k)
            w = r - g * b
            rho = np.hypot(a, w)
            if rho.min() < _RUN_MIN_RADIUS_FRACTION * r:
                return None
            s = np.arctan2(a, w)
            s *= r
            s += s_m
            dn = b * (r + w)
            dn -= g * (a * a)
            dn /= r + rho
        if s.min() < lo or s.max() > hi:
            return None
        return s, dn

"""Contact kinematics of every tyre from a multibody plant's state, vectorized over the tyres.

:class:`TyreKinematics` turns the plant state ``[q; v]`` into the geometry of each tyre's contact
with its surface (:class:`ContactKinematics`): contact point, deflection on a rigid track and its
rate, contact frame, slip velocities, the tyre's arc length ``s`` and its rate (the equations
are in :mod:`vbi.systems.tyre_contact`). It is the plant-state half of
:class:`~vbi.systems.tyre_contact.TyreTrackContact` (the other half, the forces, is
:mod:`vbi.systems.tyre_forces`).

Hot-path layout
---------------
Everything constant is arranged once, at construction:

* one *gather* matrix ``G`` maps the carrier bodies' rotations, origins and velocities, packed
  as ``K = [R_b e_x, R_b e_y, R_b e_z, o_b, v_b, w_b]`` (3, 6 nb), to the world vectors of all
  tyres at once, ``K G`` (3, n_pts + 5 nt): the wheel centres (and the servoed body's origin),
  the carrier origins, the centre offsets ``R c``, the spin axes ``R a``, the origin velocities
  and the angular velocities;
* one rotation about ``Z`` by the track heading takes the last four groups to the horizontal
  track basis ``(t, n, Z)`` together; the ``t`` and ``n`` rows are repeated after ``Z`` so that
  a cross product is three array operations (``a x b = a[1:4] b[2:5] - a[2:5] b[1:4]``);
* the surface normals ``N = sign u_c`` (running surfaces) or ``sign n_c`` (side faces) are
  ``A [sin phi, cos phi] + B [cos phi, -sin phi]`` with constant 0 / +-1 coefficients (exact);
* the normal, heading, lateral and lever vectors of all tyres are rows of one (14, nt) array,
  so that the normal velocity and both slip velocities are one product and one sum.

Only the track lookup (:meth:`Alignment.project_frame`: stations, offsets, heading, cant and
curvature in one pass) and the carriers' poses and Jacobians are computed outside this
module.

Compiled path (``compiled=True`` and numba installed): the same formulas as loops over the
tyres in :mod:`vbi.systems.tyre_kernels`. For carriers on six-joint chains
(:class:`~vbi.systems.carriers.FloatingChainCarriers`) the whole evaluation is three compiled
calls: the chains' poses, the gather, and the closed-form projection of
:meth:`Alignment.project_frame` when every point lies on one constant-curvature run
(:func:`projection_tables`; otherwise ``project_frame`` iterates as before), then the contact
geometry. The numpy code above is the reference the tests compare against.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from vbi.systems import tyre_kernels
from vbi.systems.carriers import Carriers, FloatingChainCarriers
from vbi.systems.tyre_set import RUNNING, PrescribedTravel, TyreSet
from vbi.track import geometry
from vbi.track.geometry import Alignment, TrackProjection


class ContactKinematics(NamedTuple):
    """Geometry of every tyre from the plant state (arrays over the ``nt`` tyres).

    Vectors are given by their components in the horizontal track basis ``(t, n, Z)`` at each
    tyre's ``s`` (``n = Z x t``); :meth:`to_world` turns them to world components.
    """

    s: np.ndarray  #: (nt,) arc length of the tyre centre's projection [m]
    s_dot: np.ndarray  #: (nt,) its rate [m/s]
    trig: np.ndarray  #: (2, nt): cos and sin of the track heading at ``s``
    frames: np.ndarray  #: (14, nt): N, heading x, lateral y, lever P - origin, lever t and n again
    origin: np.ndarray  #: (3, nt) origin of each tyre's carrier body, world [m]
    deflection_and_rate: np.ndarray  #: (2, nt): rigid-track deflection [m] and its rate [m/s]
    slip_velocity: np.ndarray  #: (2, nt): body-point velocity at P along x and y [m/s]
    normal_axis: np.ndarray  #: (nt,) N . a, the sine of the camber [-]
    reference_offsets: np.ndarray  #: (2, nt): y_ref, z_ref [m]
    c0: np.ndarray
    c1: np.ndarray
    travel: tuple  #: (s, s_dot, tangent (3,)) of the servoed body origin, or ()

    @property
    def vectors(self) -> np.ndarray:
        """(12, nt): N, heading x, lateral y, lever ``P - origin`` (three rows each)."""
        return self.frames[:12]

    @property
    def normal(self) -> np.ndarray:
        """Surface normal ``N`` (3, nt), track basis."""
        return self.frames[0:3]

    @property
    def heading(self) -> np.ndarray:
        """Contact-frame ``x`` (3, nt), track basis."""
        return self.frames[3:6]

    @property
    def lateral(self) -> np.ndarray:
        """Contact-frame ``y`` (3, nt), track basis."""
        return self.frames[6:9]

    @property
    def lever(self) -> np.ndarray:
        """``P - carrier origin`` (3, nt) [m], track basis."""
        return self.frames[9:12]

    @property
    def deflection(self) -> np.ndarray:
        """Rigid-track deflection (nt,) [m]."""
        return self.deflection_and_rate[0]

    @property
    def rate(self) -> np.ndarray:
        """Rigid-track deflection rate (nt,) [m/s]."""
        return self.deflection_and_rate[1]

    @property
    def vx(self) -> np.ndarray:
        """Body-point velocity at ``P`` along the heading (nt,) [m/s]."""
        return self.slip_velocity[0]

    @property
    def vy(self) -> np.ndarray:
        """Body-point velocity at ``P`` along the contact-frame ``y`` (nt,) [m/s]."""
        return self.slip_velocity[1]

    @property
    def camber(self) -> np.ndarray:
        """``asin(N . a)`` (nt,) [rad]."""
        return np.arcsin(np.clip(self.normal_axis, -1.0, 1.0))

    @property
    def y_ref(self) -> np.ndarray:
        """Lateral (``n``) offset of ``P`` from the bridge reference line (nt,) [m]."""
        return self.reference_offsets[0]

    @property
    def z_ref(self) -> np.ndarray:
        """Vertical (``Z``) offset of ``P`` from the bridge reference line (nt,) [m]."""
        return self.reference_offsets[1]

    def to_world(self, v: np.ndarray) -> np.ndarray:
        """World components of track-basis vectors ``v`` (3, nt)."""
        ch, sh = self.trig
        return np.array([ch * v[0] - sh * v[1], sh * v[0] + ch * v[1], v[2]])

    @property
    def point(self) -> np.ndarray:
        """Contact points ``P`` (3, nt), world [m]."""
        return self.origin + self.to_world(self.lever)


def gather_matrix(tyres: TyreSet, n_bodies: int, travel_body: int | None) -> np.ndarray:
    """The constant ``G`` (6 nb, n_pts + 5 nt) of the module docstring.

    Parameters
    ----------
    tyres : TyreSet
    n_bodies : int
        Number of carrier bodies ``nb``.
    travel_body : int or None
        Carrier whose origin is projected with the tyre centres (the servoed body), if any.

    Returns
    -------
    ndarray
        Column groups: wheel centres (nt), the servoed origin (0 or 1), carrier origins (nt),
        centre offsets (nt), spin axes (nt), origin velocities (nt), angular velocities (nt).
        Rows ``6 b + [0, 1, 2]`` weight body ``b``'s rotation columns, ``6 b + 3`` its origin,
        ``6 b + 4`` its velocity, ``6 b + 5`` its angular velocity.
    """
    nt = tyres.n
    n_pts = nt + (travel_body is not None)
    g = np.zeros((6 * n_bodies, n_pts + 5 * nt))
    rows = 6 * tyres.carrier
    k = np.arange(nt)
    d0, a0, v0, w0, o0 = n_pts + nt, n_pts + 2 * nt, n_pts + 3 * nt, n_pts + 4 * nt, n_pts
    for j in range(3):
        g[rows + j, k] = tyres.centre_m[:, j]
        g[rows + j, d0 + k] = tyres.centre_m[:, j]
        g[rows + j, a0 + k] = tyres.axis[:, j]
    g[rows + 3, k] = 1.0
    g[rows + 3, o0 + k] = 1.0
    g[rows + 4, v0 + k] = 1.0
    g[rows + 5, w0 + k] = 1.0
    if travel_body is not None:
        g[6 * travel_body + 3, nt] = 1.0
    return g


def projection_tables(alignment: Alignment) -> tuple | None:
    """The arguments after the guess of ``vbi.systems.tyre_kernels.project_on_run`` for
    ``alignment``: its constant-curvature runs ``(lo, hi, k, s_m, x, y, cos, sin, ok)``, their
    starts, the station table and its edges, the centreline height and the nearest approach
    to a centre (``None`` if the alignment has no such tables)."""
    if not all(hasattr(alignment, k) for k in ("_runs", "_run_starts", "_cols", "_edges", "_z0")):
        return None
    runs = np.zeros((len(alignment._runs), 9))
    for i, run in enumerate(alignment._runs):
        if run is not None:
            runs[i, :8], runs[i, 8] = run, 1.0
    return (
        runs,
        np.asarray(alignment._run_starts, dtype=float),
        np.ascontiguousarray(alignment._cols, dtype=float),
        np.ascontiguousarray(alignment._edges, dtype=float),
        float(alignment._z0),
        float(geometry._RUN_MIN_RADIUS_FRACTION),  # the iteration's own threshold
    )


class TyreKinematics:
    """The plant-state half of the tyre contact: :class:`ContactKinematics` from ``[q; v]``.

    Parameters
    ----------
    alignment : Alignment
        Track centreline with cant.
    tyres : TyreSet
    carriers : Carriers
        Poses and velocities of the tyre-carrying bodies (:mod:`vbi.systems.carriers`).
    travel : PrescribedTravel, optional
        The servoed carrier body's origin is projected with the tyres.
    reference_height_m : float
        Height of the bridge's modal reference line above the track-frame origin [m].
    projection_tol_m : float
        ``tol_m`` of :meth:`Alignment.project`, warm-started from the previous evaluation.
    compiled : bool
        Use ``vbi.systems.tyre_kernels.contact_geometry`` (when numba is there); ``False``
        keeps the numpy reference code.
    """

    def __init__(
        self,
        alignment: Alignment,
        tyres: TyreSet,
        carriers: Carriers,
        *,
        travel: PrescribedTravel | None = None,
        reference_height_m: float = 0.0,
        projection_tol_m: float = 1e-3,
        compiled: bool = True,
    ) -> None:
        self.alignment, self.tyres, self.carriers, self.travel = alignment, tyres, carriers, travel
        self.compiled = bool(compiled) and tyre_kernels.AVAILABLE
        self.reference_height_m = float(reference_height_m)
        self.projection_tol_m = float(projection_tol_m)
        nt = tyres.n
        self._nt = nt
        self._n_pts = nt + (travel is not None)
        self._gather = gather_matrix(
            tyres, carriers.n_bodies, None if travel is None else travel.body
        )
        run = tyres.surface == RUNNING
        sign = tyres.normal_sign
        self._running = run
        # N = [nn; nz] = A [sin phi; cos phi] + B [cos phi; -sin phi] (one of A, B is zero)
        a = np.where(run, sign, 0.0)
        b = np.where(run, 0.0, sign)
        self._n_sin_cos = a
        self._n_cos_sin = np.array([b, -b])
        # height of C above the surface: sign (z_c or y_c - offset) = A z_c + B y_c - sign offset
        self._h_z, self._h_y, self._h_off = a, b, sign * tyres.offset_m
        bounds = alignment.boundaries
        eps = 1e-6 * np.minimum(1.0, np.diff(bounds))
        rates = (alignment.cant(bounds[1:] - eps) - alignment.cant(bounds[:-1] + eps)) / (
            np.diff(bounds) - 2 * eps
        )
        self._cant_rates = rates if np.any(rates != 0.0) else None
        self._guess: tuple[float, np.ndarray, np.ndarray] | None = None
        self._n_cos_sin_c = np.ascontiguousarray(self._n_cos_sin)
        self._h_off_c = np.ascontiguousarray(self._h_off, dtype=float)
        self._fused = None
        if self.compiled and isinstance(carriers, FloatingChainCarriers) and carriers.compiled:
            self._fused = self._fused_tables()

    def _fused_tables(self) -> dict | None:
        """Constants of the one-call path: the carriers' chains, the tyres on them and the
        alignment's closed-form runs (``None`` if the alignment has no run table)."""
        runs = projection_tables(self.alignment)
        if runs is None:
            return None
        ty = self.tyres
        return dict(
            x_index=self.carriers._x_index_c,
            carrier=np.ascontiguousarray(ty.carrier, dtype=np.int64),
            centre=np.ascontiguousarray(ty.centre_m, dtype=float),
            axis=np.ascontiguousarray(ty.axis, dtype=float),
            travel_body=-1 if self.travel is None else int(self.travel.body),
            runs=runs,
        )

    def _project(self, pts: np.ndarray, t: float) -> TrackProjection:
        guess = None
        if self._guess is not None and self._guess[1].size == pts.shape[0]:
            t0, s_prev, sd_prev = self._guess
            guess = s_prev + sd_prev * (t - t0)
        try:
            return self.alignment.project_frame(pts, guess, tol_m=self.projection_tol_m)
        except ValueError:
            return self.alignment.project_frame(pts, None, tol_m=self.projection_tol_m)

    def __call__(self, x: np.ndarray, t: float = 0.0) -> ContactKinematics:
        """Contact geometry and rigid-track deflections from the plant state ``x`` at ``t`` [s].

        ``t`` only predicts the warm start of the projection from the previous call.
        """
        if self._fused is not None:
            return self._fused_call(np.asarray(x, dtype=float), t)
        nt, n_pts = self._nt, self._n_pts
        o, rot, vo, w, c0, c1 = self.carriers.kinematics(np.asarray(x, dtype=float))
        nb = o.shape[0]
        packed = np.empty((3, nb, 6))
        packed[:, :, :3] = rot.transpose(1, 0, 2)
        packed[:, :, 3] = o.T
        packed[:, :, 4] = vo.T
        packed[:, :, 5] = w.T
        world = packed.reshape(3, 6 * nb) @ self._gather
        s, yc, zc, _, _, kap_all, trig = self._project(world[:, :n_pts].T, t)
        if self.compiled:
            return self._compiled_rest(world, s, yc, zc, kap_all, trig, vo, c0, c1, t)
        kap = kap_all[:nt]
        ch, sh = trig[0, 0, :nt], trig[1, 0, :nt]
        cp, sp = trig[0, 1, :nt], trig[1, 1, :nt]
        # world -> track basis (t, n, Z, t, n): centre offsets, spin axes, v_o and w together
        vw = world[:, n_pts + nt :].reshape(3, 4, nt)
        tb = np.empty((5, 4, nt))
        np.multiply(ch, vw[0], out=tb[0])
        tb[0] += sh * vw[1]
        np.multiply(ch, vw[1], out=tb[1])
        tb[1] -= sh * vw[0]
        tb[2] = vw[2]
        tb[3:] = tb[:2]
        d, a, v = tb[:3, 0], tb[:3, 1], tb[:3, 2]
        a_t, a_n, a_z = a
        fr = np.empty((14, nt))
        fr[0] = 0.0
        nrm = fr[0:3]
        nn, nz = fr[1], fr[2]
        np.add(self._n_sin_cos * trig[::-1, 1, :nt], self._n_cos_sin * trig[:, 1, :nt], out=fr[1:3])
        na = nn * a_n + nz * a_z
        pn = np.sqrt(np.maximum(1.0 - na * na, 1e-12))
        k = self.tyres.radius_m / pn
        pc = k * (na * a - nrm)  # P - C
        np.add(d, pc, out=fr[9:12])  # lever P - origin
        fr[12:14] = fr[9:11]
        # heading x = a x N / |a x N| and lateral y = N x x (N has no t component)
        np.subtract(a_n * nz, a_z * nn, out=fr[3])
        np.multiply(a_t, fr[2:0:-1], out=fr[4:6])
        np.negative(fr[4], out=fr[4])
        fr[3:6] /= pn
        x_t, x_n, x_z = fr[3], fr[4], fr[5]
        np.subtract(nn * x_z, nz * x_n, out=fr[6])
        np.multiply(x_t, fr[2:0:-1], out=fr[7:9])
        np.negative(fr[8], out=fr[8])
        # body-point velocity at P, then its N, x and y components at once
        w5, l5 = tb[:, 3], fr[9:14]
        vp = w5[1:4] * l5[2:5] - w5[2:5] * l5[1:4]
        vp += v
        dots = (fr[:9].reshape(3, 3, nt) * vp).sum(axis=1)  # [N . v_P, x . v_P, y . v_P]
        y_c, z_c = yc[:nt], zc[:nt]
        ref = np.empty((2, nt))
        y_h, z_h = ref
        np.add(y_c * cp + z_c * sp, pc[1], out=y_h)
        np.add(z_c * cp - y_c * sp, pc[2], out=z_h)
        s_dot_all = np.empty(n_pts)
        s_dot = s_dot_all[:nt]
        np.divide(vp[0], 1.0 - kap * y_h, out=s_dot)
        dr = np.empty((2, nt))
        h0 = self._h_z * z_c + self._h_y * y_c - self._h_off
        np.subtract(self.tyres.radius_m * pn, h0, out=dr[0])
        np.negative(dots[0], out=dr[1])
        if self._cant_rates is not None:
            self._cant_rate_correction(dr, s[:nt], s_dot, y_h, z_h, cp, sp)
        z_h -= self.reference_height_m
        travel = self._travel(trig, yc, zc, kap_all, vo, s, s_dot_all)
        self._guess = (t, s, s_dot_all)
        return ContactKinematics(
            s=s[:nt],
            s_dot=s_dot,
            trig=trig[:, 0, :nt],
            frames=fr,
            origin=world[:, n_pts : n_pts + nt],
            deflection_and_rate=dr,
            slip_velocity=dots[1:],
            normal_axis=na,
            reference_offsets=ref,
            c0=c0,
            c1=c1,
            travel=travel,
        )

    def _cant_rate_correction(self, dr, s, s_dot, y_h, z_h, cp, sp) -> None:
        """Subtract from the deflection rate ``dr[1]`` the turning of the canted track frame
        along the path (``dphi/ds s_dot`` times the lever of each contact), in place."""
        al = self.alignment
        inside = (s >= 0.0) & (s <= al.total_length)
        dphi = np.where(inside, self._cant_rates[al.segment_index(s)], 0.0)
        other = np.where(self._running, y_h * cp - z_h * sp, -(y_h * sp + z_h * cp))
        dr[1] -= self.tyres.normal_sign * dphi * s_dot * other

    def _travel(self, trig, yc, zc, kap_all, vo, s, s_dot_all) -> tuple:
        """``(s, ds/dt, tangent)`` of the servo's body (the extra projected point ``nt``), its
        speed written into ``s_dot_all``; ``()`` without a prescribed travel."""
        tr, nt = self.travel, self._nt
        if tr is None:
            return ()
        (c_t, c_p), (s_t, s_p) = trig[:, :, nt].tolist()
        tangent = np.array([c_t, s_t, 0.0])
        y_b = float(yc[nt]) * c_p + float(zc[nt]) * s_p
        sd_b = float(vo[tr.body] @ tangent) / (1.0 - float(kap_all[nt]) * y_b)
        s_dot_all[nt] = sd_b
        return (float(s[nt]), sd_b, tangent)

    def _fused_call(self, x: np.ndarray, t: float) -> ContactKinematics:
        """:meth:`__call__` with the carriers, the gather and (on one constant-curvature run)
        the projection compiled (:mod:`vbi.systems.tyre_kernels`)."""
        k = self._fused
        o, rot, vo, w, c0, c1 = tyre_kernels.chain_kinematics(x, k["x_index"])
        world = tyre_kernels.gather_world(
            o, rot, vo, w, k["carrier"], k["centre"], k["axis"], k["travel_body"]
        )
        pts = world[:, : self._n_pts].T
        ok = False
        if self._guess is not None and self._guess[1].size == pts.shape[0]:
            t0, s_prev, sd_prev = self._guess
            ok, s, yc, zc, kap_all, trig = tyre_kernels.project_on_run(
                pts, s_prev[0] + sd_prev[0] * (t - t0), *k["runs"]
            )
        if not ok:
            s, yc, zc, _, _, kap_all, trig = self._project(pts, t)
        return self._compiled_rest(world, s, yc, zc, kap_all, trig, vo, c0, c1, t)

    def _compiled_rest(self, world, s, yc, zc, kap_all, trig, vo, c0, c1, t) -> ContactKinematics:
        """The rest of :meth:`__call__` by :func:`~vbi.systems.tyre_kernels.contact_geometry`."""
        nt, n_pts = self._nt, self._n_pts
        ty = self.tyres
        fr, ref, dr, dots, s_dot, na = tyre_kernels.contact_geometry(
            world, s, yc, zc, kap_all, trig, n_pts, self._n_sin_cos, self._n_cos_sin_c,
            self._h_z, self._h_y, self._h_off_c, ty.radius_m,
        )  # fmt: skip
        if self._cant_rates is not None:
            y_h, z_h = ref
            cp, sp = trig[0, 1, :nt], trig[1, 1, :nt]
            self._cant_rate_correction(dr, s[:nt], s_dot, y_h, z_h, cp, sp)
        ref[1] -= self.reference_height_m
        s_dot_all = np.empty(n_pts)
        s_dot_all[:nt] = s_dot
        travel = self._travel(trig, yc, zc, kap_all, vo, s, s_dot_all)
        self._guess = (t, s, s_dot_all)
        return ContactKinematics(
            s=s[:nt],
            s_dot=s_dot_all[:nt],
            trig=trig[:, 0, :nt],
            frames=fr,
            origin=world[:, n_pts : n_pts + nt],
            deflection_and_rate=dr,
            slip_velocity=dots[1:],
            normal_axis=na,
            reference_offsets=ref,
            c0=c0,
            c1=c1,
            travel=travel,
        )

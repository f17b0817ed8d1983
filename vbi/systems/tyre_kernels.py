"""Compiled kernels of the tyre contact's hot path (numba, ``cache=True``).

The tyre contact (:mod:`vbi.systems.tyre_contact`) evaluates, per derivative of the Diagram,
the carriers' poses (:class:`~vbi.systems.carriers.FloatingChainCarriers`), the contact
geometry of every tyre (:class:`~vbi.systems.tyre_kinematics.TyreKinematics`) and the forces
(:class:`~vbi.systems.tyre_forces.TyreForces`). Written in numpy over the tyres, each is a few
dozen array operations on arrays of 32 elements, so the cost is the per-call overhead of numpy
(about 1 us per operation), not arithmetic. Here the same formulas are loops over the bodies
and tyres compiled by numba: three calls per evaluation instead of about 200 numpy calls.

* ``chain_kinematics``: origins, rotations ``R = Rz(yaw) Rx(roll) Ry(pitch)``, velocities
  and revolute axes of bodies on six-joint chains from the world;
* ``contact_geometry``: from the carriers' world vectors and the track projection of the
  wheel centres, the normals, contact frames, levers, rigid-track deflections and their rates,
  slip velocities and arc-length rates;
* ``contact_forces``: deck motion, irregularity table lookup, polynomial radial laws,
  FIALA or linear slip forces, rolling resistance, the force and moment of each tyre in world
  components, their sums per carrier body, the servo of the prescribed travel, and the deck
  loads;
* ``chain_generalized_force``: ``J^T [M; F]`` of the six-joint chains.

The laws themselves (polynomial radial law, FIALA and linear slip, slip angle, rolling
resistance, the chain's rotation and angular velocity) are not written here: the kernels call
the functions of :mod:`vbi.contact.tyre_formulas`, the very source the numpy code evaluates on
arrays, compiled as scalar functions (:func:`~vbi.contact.tyre_formulas.with_formulas`). The
loops here only gather, scatter and sum; the results agree with the numpy code to rounding
(tests: ``tests/vbi/test_tyre_kernels.py``, 1e-10 relative at random states). The numpy code
is the fallback when numba is missing (:data:`AVAILABLE`).

The compiled machine code is cached beside this module (numba ``cache=True``), so only the
first run on a machine compiles (a few seconds); later imports load it.
"""

from __future__ import annotations

import importlib.util
import math

import numpy as np

from vbi.contact.tyre_formulas import (
    chain_angular_velocity,
    chain_axes,
    fiala_loaded,
    linear_slip,
    polynomial_radial,
    rolling_resistance,
    slip_angle,
    with_formulas,
)

#: True when the compiled kernels can be used (numba is a dependency; without it the numpy
#: code runs).
AVAILABLE = importlib.util.find_spec("numba") is not None


class _Lazy:
    """A kernel compiled at its first call: numba (0.4 s to import) is imported only by a
    run that uses a kernel, not by every ``import vbi`` (the 2D examples and the command
    line's start-up never pay it)."""

    def __init__(self, fn) -> None:
        self.py_func = fn
        self.__doc__, self.__name__ = fn.__doc__, fn.__name__
        self._compiled = None

    def __call__(self, *args):
        compiled = self._compiled
        if compiled is None:
            compiled = self._compiled = self._compile()
        return compiled(*args)

    def _compile(self):
        if not AVAILABLE:  # pragma: no cover - exercised only without numba
            return self.py_func
        from numba import njit  # lazy: numba's import time, see the class docstring

        jit = njit(cache=False, fastmath=False, error_model="numpy")
        fn = with_formulas(self.py_func, jit)  # the shared tyre formulas, compiled
        return njit(cache=True, fastmath=False, error_model="numpy")(fn)


def _jit(fn) -> _Lazy:
    return _Lazy(fn)


@_jit
def chain_kinematics(x, x_index):
    """Kinematics of bodies on six-joint chains (prismatic X, Y, Z; revolute yaw, roll, pitch).

    Parameters
    ----------
    x : ndarray, (nq + nv,)
        Plant state.
    x_index : ndarray of int, (nb, 12)
        Indices in ``x`` of ``X, Y, Z, yaw, roll, pitch`` and of their rates.

    Returns
    -------
    o, rot, v_o, w, c0, c1 : ndarray
        Origins (nb, 3), rotations (nb, 3, 3), origin velocities (nb, 3), angular velocities
        (nb, 3), the roll axis ``Rz x`` and the pitch axis ``Rz Rx y`` (nb, 3), world.
    """
    nb = x_index.shape[0]
    o = np.empty((nb, 3))
    rot = np.empty((nb, 3, 3))
    vo = np.empty((nb, 3))
    w = np.empty((nb, 3))
    c0 = np.empty((nb, 3))
    c1 = np.empty((nb, 3))
    for b in range(nb):
        j = x_index[b]
        yaw, roll, pitch = x[j[3]], x[j[4]], x[j[5]]
        dyaw, droll, dpitch = x[j[9]], x[j[10]], x[j[11]]
        r0, a1, r2, a0, _ = chain_axes(yaw, roll, pitch)
        wb = chain_angular_velocity(a0, a1, dyaw, droll, dpitch)
        for i in range(3):
            rot[b, i, 0] = r0[i]
            rot[b, i, 1] = a1[i]
            rot[b, i, 2] = r2[i]
            o[b, i] = x[j[i]]
            vo[b, i] = x[j[6 + i]]
            c0[b, i] = a0[i]
            c1[b, i] = a1[i]
            w[b, i] = wb[i]
    return o, rot, vo, w, c0, c1


@_jit
def chain_generalized_force(force, moment, c0, c1, v_index, nv):
    """``J^T [M; F]`` (nv,) of six-joint chains for forces and moments (nb, 3) about the body
    origins (:meth:`FloatingChainCarriers.generalized_force`)."""
    out = np.zeros(nv)
    for b in range(v_index.shape[0]):
        vi = v_index[b]
        m0, m1, m2 = moment[b, 0], moment[b, 1], moment[b, 2]
        out[vi[0]] = force[b, 0]
        out[vi[1]] = force[b, 1]
        out[vi[2]] = force[b, 2]
        out[vi[3]] = m2
        out[vi[4]] = m0 * c0[b, 0] + m1 * c0[b, 1] + m2 * c0[b, 2]
        out[vi[5]] = m0 * c1[b, 0] + m1 * c1[b, 1] + m2 * c1[b, 2]
    return out


@_jit
def contact_geometry(
    world, s, yc, zc, kap, trig, n_pts, n_sin_cos, n_cos_sin, h_z, h_y, h_off, radius
):
    """Contact geometry of every tyre (:meth:`TyreKinematics.__call__` after the projection).

    Parameters
    ----------
    world : ndarray, (3, n_pts + 5 nt)
        The gathered world vectors (:func:`~vbi.systems.tyre_kinematics.gather_matrix`).
    s, yc, zc, kap : ndarray, (n_pts,)
        Projection of the wheel centres (and the servoed origin): station, canted offsets,
        curvature.
    trig : ndarray, (2, 2, n_pts)
        ``[cos; sin]`` of ``[heading; cant]``.
    n_pts : int
    n_sin_cos, h_z, h_y, h_off, radius : ndarray, (nt,)
    n_cos_sin : ndarray, (2, nt)
        Constants of :class:`TyreKinematics`.

    Returns
    -------
    fr : ndarray, (14, nt)
    ref : ndarray, (2, nt)
        ``y_h, z_h`` of ``P`` (before the reference height is subtracted).
    dr : ndarray, (2, nt)
    dots : ndarray, (3, nt)
        ``N . v_P, x . v_P, y . v_P``.
    s_dot : ndarray, (nt,)
    na : ndarray, (nt,)
    """
    nt = radius.shape[0]
    fr = np.empty((14, nt))
    ref = np.empty((2, nt))
    dr = np.empty((2, nt))
    dots = np.empty((3, nt))
    s_dot = np.empty(nt)
    na_out = np.empty(nt)
    d0, a0, v0, w0 = n_pts + nt, n_pts + 2 * nt, n_pts + 3 * nt, n_pts + 4 * nt
    for i in range(nt):
        ch, sh = trig[0, 0, i], trig[1, 0, i]
        cp, sp = trig[0, 1, i], trig[1, 1, i]
        # world -> track basis (t, n, Z)
        dX, dY, d_z = world[0, d0 + i], world[1, d0 + i], world[2, d0 + i]
        aX, aY, a_z = world[0, a0 + i], world[1, a0 + i], world[2, a0 + i]
        vX, vY, v_z = world[0, v0 + i], world[1, v0 + i], world[2, v0 + i]
        wX, wY, w_z = world[0, w0 + i], world[1, w0 + i], world[2, w0 + i]
        d_t = ch * dX + sh * dY
        d_n = ch * dY - sh * dX
        a_t = ch * aX + sh * aY
        a_n = ch * aY - sh * aX
        v_t = ch * vX + sh * vY
        v_n = ch * vY - sh * vX
        w_t = ch * wX + sh * wY
        w_n = ch * wY - sh * wX
        nn = n_sin_cos[i] * sp + n_cos_sin[0, i] * cp
        nz = n_sin_cos[i] * cp + n_cos_sin[1, i] * sp
        na = nn * a_n + nz * a_z
        pn = math.sqrt(max(1.0 - na * na, 1e-12))
        k = radius[i] / pn
        pc_t = k * (na * a_t - 0.0)
        pc_n = k * (na * a_n - nn)
        pc_z = k * (na * a_z - nz)
        l_t, l_n, l_z = d_t + pc_t, d_n + pc_n, d_z + pc_z
        x_t = (a_n * nz - a_z * nn) / pn
        x_n = -(a_t * nz) / pn
        x_z = (a_t * nn) / pn
        y_t = nn * x_z - nz * x_n
        y_n = x_t * nz
        y_z = -(x_t * nn)
        fr[0, i], fr[1, i], fr[2, i] = 0.0, nn, nz
        fr[3, i], fr[4, i], fr[5, i] = x_t, x_n, x_z
        fr[6, i], fr[7, i], fr[8, i] = y_t, y_n, y_z
        fr[9, i], fr[10, i], fr[11, i] = l_t, l_n, l_z
        fr[12, i], fr[13, i] = l_t, l_n
        vp_t = w_n * l_z - w_z * l_n + v_t
        vp_n = w_z * l_t - w_t * l_z + v_n
        vp_z = w_t * l_n - w_n * l_t + v_z
        nv = 0.0 * vp_t + nn * vp_n + nz * vp_z
        dots[0, i] = nv
        dots[1, i] = x_t * vp_t + x_n * vp_n + x_z * vp_z
        dots[2, i] = y_t * vp_t + y_n * vp_n + y_z * vp_z
        y_h = yc[i] * cp + zc[i] * sp + pc_n
        z_h = zc[i] * cp - yc[i] * sp + pc_z
        ref[0, i], ref[1, i] = y_h, z_h
        s_dot[i] = vp_t / (1.0 - kap[i] * y_h)
        h0 = h_z[i] * zc[i] + h_y[i] * yc[i] - h_off[i]
        dr[0, i] = radius[i] * pn - h0
        dr[1, i] = -nv
        na_out[i] = na
    return fr, ref, dr, dots, s_dot, na_out


@_jit
def contact_forces(
    fr,
    dr_in,
    vxy_in,
    ref,
    s,
    s_dot,
    trig,
    deck,
    has_deck,
    irr_value,
    irr_slope,
    irr_mode,
    irr_table_f,
    irr_base,
    elevation,
    slope_table,
    oor_index,
    oor_table,
    normal_sign,
    k1,
    k2,
    cdamp,
    no_tension,
    slip_idx,
    slip_radius,
    spin,
    has_spin,
    fiala,
    slip_model,
    rolling,
    v_eps,
    membership,
    n_bodies,
):
    """Tyre forces, carrier wrenches and deck loads (:meth:`TyreForces.__call__`).

    Parameters
    ----------
    fr, ref : ndarray, (14, nt), (2, nt)
        From ``contact_geometry`` (``ref`` with the reference height subtracted).
    dr_in, vxy_in : ndarray, (2, nt)
        Rigid-track deflections and rates; slip velocities.
    s, s_dot : ndarray, (nt,)
    trig : ndarray, (2, nt)
        cos, sin of the heading.
    deck : ndarray, (6 nt,)
        Deck kinematics (ignored unless ``has_deck``).
    irr_value, irr_slope : ndarray, (nt,)
        Profile values and slopes when ``irr_mode == 1`` (computed outside).
    irr_mode : int
        0 no irregularity, 1 given values, 2 table lookup (``irr_table_f`` (5, nt): ``s0,
        1/ds, ds, last, last_seg``; ``irr_base``; ``elevation``; ``slope_table``).
    oor_index, oor_table : ndarray of int, (m,); ndarray, (4, m)
        Out-of-round tyres (:class:`vbi.systems.tyre_defects.TyreOutOfRound`): the tyre and
        ``n / R, a, phi, s(0)`` of each radius deviation ``a cos(n (s - s(0)) / R + phi)``,
        added to the deflection (and its slope times ``s'`` to the rate).
    normal_sign, k1, k2, cdamp : ndarray, (nt,)
        Normal signs and the merged polynomial law.
    no_tension : bool
    slip_idx : ndarray of int, (n_slip,)
    slip_radius : ndarray, (n_slip,)
    spin : ndarray, (nt,)
        Wheel spins (ignored unless ``has_spin``).
    fiala : ndarray, (6, n_slip)
        ``cx, cy, mu0, mu1, Rt, Crr``.
    slip_model : int
        0 FIALA, 1 linear.
    rolling : bool
        Rolling resistance (without spin input).
    v_eps : float
    membership : ndarray of int, (nt,)
        Carrier of each tyre.
    n_bodies : int

    Returns
    -------
    dr : ndarray, (2, nt)
        Deflections and rates.
    inc : ndarray of bool, (nt,)
    tyre : ndarray, (4, nt)
        ``Fx, Fy, Fz, Mz``.
    slip : ndarray, (2, nt)
        Slip angle, longitudinal slip.
    force_world : ndarray, (3, nt)
    body : ndarray, (6, n_bodies)
        Force then moment about each carrier origin, world.
    deck_loads : ndarray, (3, nt)
        ``F_v, F_l, M_t`` on the deck.
    """
    nt = fr.shape[1]
    dr = np.empty((2, nt))
    vxy = np.empty((2, nt))
    for i in range(nt):
        d0, d1 = dr_in[0, i], dr_in[1, i]
        vx, vy = vxy_in[0, i], vxy_in[1, i]
        if has_deck:
            y_ref, z_ref = ref[0, i], ref[1, i]
            lat0 = deck[nt + i] - deck[2 * nt + i] * z_ref
            lat1 = deck[4 * nt + i] - deck[5 * nt + i] * z_ref
            ver0 = deck[i] + deck[2 * nt + i] * y_ref
            ver1 = deck[3 * nt + i] + deck[5 * nt + i] * y_ref
            d0 = d0 + lat0 * fr[1, i] + ver0 * fr[2, i]
            d1 = d1 + lat1 * fr[1, i] + ver1 * fr[2, i]
            vx = vx - (lat1 * fr[4, i] + ver1 * fr[5, i])
            vy = vy - (lat1 * fr[7, i] + ver1 * fr[8, i])
        if irr_mode != 0:
            if irr_mode == 1:
                r, k = irr_value[i], irr_slope[i]
            else:
                u = (s[i] - irr_table_f[0, i]) * irr_table_f[1, i]
                j = int(min(max(u, 0.0), irr_table_f[4, i]))
                row = j + irr_base[i]
                k = slope_table[row]
                z = elevation[row] + (u - j) * irr_table_f[2, i] * k
                if u >= 0.0 and u <= irr_table_f[3, i]:
                    r = z
                else:
                    r, k = 0.0, 0.0
            sg = normal_sign[i]
            d0 += sg * r
            d1 += sg * k * s_dot[i]
        dr[0, i], dr[1, i] = d0, d1
        vxy[0, i], vxy[1, i] = vx, vy
    for j in range(oor_index.shape[0]):  # out-of-round tyres: a larger radius compresses more
        i = oor_index[j]
        kw, a = oor_table[0, j], oor_table[1, j]
        th = kw * (s[i] - oor_table[3, j]) + oor_table[2, j]
        dr[0, i] += a * math.cos(th)
        dr[1, i] -= a * kw * math.sin(th) * s_dot[i]
    tyre = np.zeros((4, nt))
    inc = np.empty(nt, dtype=np.bool_)
    for i in range(nt):
        f, touching = polynomial_radial(dr[0, i], dr[1, i], k1[i], k2[i], cdamp[i], no_tension)
        tyre[2, i], inc[i] = f, touching
    slip = np.zeros((2, nt))
    for j in range(slip_idx.shape[0]):
        i = slip_idx[j]
        vxs, vys = vxy[0, i], vxy[1, i]
        alpha, speed = slip_angle(vxs, vys, v_eps)
        slip[0, i] = alpha
        fz = tyre[2, i]
        re = slip_radius[j] - max(dr[0, i], 0.0)
        kappa = 0.0
        if has_spin:
            kappa = (spin[i] * re - vxs) / speed
            slip[1, i] = kappa
        cx, cy, mu0, mu1, rt, crr = (
            fiala[0, j],
            fiala[1, j],
            fiala[2, j],
            fiala[3, j],
            fiala[4, j],
            fiala[5, j],
        )
        fx, fy, mz = 0.0, 0.0, 0.0
        if fz > 0.0:
            if slip_model == 0:
                fx, fy, mz = fiala_loaded(fz, kappa, alpha, cx, cy, mu0, mu1, rt)
            else:
                fx, fy, mz = linear_slip(kappa, alpha, cx, cy, rt)
        if rolling and not has_spin:
            fx = rolling_resistance(fx, fz, re, vxs, crr, v_eps)
        tyre[0, i], tyre[1, i], tyre[3, i] = fx, fy, mz
    force_world = np.empty((3, nt))
    deck_loads = np.empty((3, nt))
    body = np.zeros((6, n_bodies))
    for i in range(nt):
        fx, fy, fz, mz = tyre[0, i], tyre[1, i], tyre[2, i], tyre[3, i]
        f_t = fr[3, i] * fx + fr[6, i] * fy + fr[0, i] * fz
        f_n = fr[4, i] * fx + fr[7, i] * fy + fr[1, i] * fz
        f_z = fr[5, i] * fx + fr[8, i] * fy + fr[2, i] * fz
        l_t, l_n, l_z = fr[9, i], fr[10, i], fr[11, i]
        m_t = l_n * f_z - l_z * f_n + fr[0, i] * mz
        m_n = l_z * f_t - l_t * f_z + fr[1, i] * mz
        m_z = l_t * f_n - l_n * f_t + fr[2, i] * mz
        ch, sh = trig[0, i], trig[1, i]
        fX = ch * f_t - sh * f_n
        fY = sh * f_t + ch * f_n
        b = membership[i]
        body[0, b] += fX
        body[1, b] += fY
        body[2, b] += f_z
        body[3, b] += ch * m_t - sh * m_n
        body[4, b] += sh * m_t + ch * m_n
        body[5, b] += m_z
        force_world[0, i], force_world[1, i], force_world[2, i] = fX, fY, f_z
        deck_loads[0, i] = -f_z
        deck_loads[1, i] = -f_n
        deck_loads[2, i] = ref[1, i] * f_n - ref[0, i] * f_z
    return dr, inc, tyre, slip, force_world, body, deck_loads


@_jit
def project_on_run(pts, guess0, runs, run_starts, cols, edges, z0, min_frac):
    """:meth:`Alignment.project_frame` in closed form on one constant-curvature run.

    The closed-form branch of :meth:`vbi.track.geometry.Alignment.project_frame` (the run of
    the first point's guess; ``Alignment._foot_on_run``) and its station-table lookup, compiled.

    Parameters
    ----------
    pts : ndarray, (n, 3)
        World points [m].
    guess0 : float
        Guess of the first point's station [m] (selects the run).
    runs : ndarray, (n_runs, 9)
        ``lo, hi, k, s_m, x, y, cos, sin, ok`` per run (``ok = 0``: no closed form).
    run_starts, cols, edges : ndarray
        The alignment's run starts, station-table columns (8, n_stations) and edges.
    z0 : float
        Height of the centreline [m].
    min_frac : float
        Nearest approach to a centre of curvature, as a fraction of the radius.

    Returns
    -------
    ok : bool
        False when a foot point leaves the run or nears its centre (then the caller iterates).
    s, y, z, curvature : ndarray, (n,)
    trig : ndarray, (2, 2, n)
        ``[cos; sin]`` of ``[heading; cant]``.
    """
    n = pts.shape[0]
    s = np.empty(n)
    yo = np.empty(n)
    zo = np.empty(n)
    kap = np.empty(n)
    trig = np.empty((2, 2, n))
    j = np.searchsorted(run_starts, guess0, side="right") - 1
    run = runs[j]
    if run[8] == 0.0:
        return False, s, yo, zo, kap, trig
    lo, hi, k, s_m, x_m, y_m, c, sn = run[0], run[1], run[2], run[3], run[4], run[5], run[6], run[7]
    dn = np.empty(n)
    for i in range(n):
        dx, dy = pts[i, 0] - x_m, pts[i, 1] - y_m
        a = dx * c + dy * sn
        b = dy * c - dx * sn
        if k == 0.0:
            si, di = a + s_m, b
        else:
            g = math.copysign(1.0, k)
            r = 1.0 / abs(k)
            w = r - g * b
            rho = math.hypot(a, w)
            if rho < min_frac * r:
                return False, s, yo, zo, kap, trig
            si = math.atan2(a, w) * r + s_m
            di = (b * (r + w) - g * (a * a)) / (r + rho)
        if si < lo or si > hi:
            return False, s, yo, zo, kap, trig
        s[i], dn[i] = si, di
    for i in range(n):
        col = np.searchsorted(edges, s[i], side="right")
        h = s[i] - cols[0, col]
        th = cols[3, col] + h * (cols[4, col] + 0.5 * cols[5, col] * h)
        phi = cols[6, col] + cols[7, col] * h
        ct, st, cp, sp = math.cos(th), math.sin(th), math.cos(phi), math.sin(phi)
        trig[0, 0, i], trig[1, 0, i], trig[0, 1, i], trig[1, 1, i] = ct, st, cp, sp
        dz = pts[i, 2] - z0
        yo[i] = dn[i] * cp - dz * sp
        zo[i] = dn[i] * sp + dz * cp
        kap[i] = cols[4, col] + cols[5, col] * h
    return True, s, yo, zo, kap, trig


@_jit
def gather_world(o, rot, vo, w, carrier, centre, axis, travel_body):
    """The world vectors of :func:`~vbi.systems.tyre_kinematics.gather_matrix` (3, n_pts +
    5 nt) from the carriers' kinematics, per tyre: wheel centres (and the servoed body's
    origin when ``travel_body >= 0``), carrier origins, centre offsets ``R c``, spin axes
    ``R a``, origin velocities and angular velocities."""
    nt = carrier.shape[0]
    n_pts = nt + (1 if travel_body >= 0 else 0)
    out = np.empty((3, n_pts + 5 * nt))
    o0, d0, a0, v0, w0 = n_pts, n_pts + nt, n_pts + 2 * nt, n_pts + 3 * nt, n_pts + 4 * nt
    for i in range(nt):
        b = carrier[i]
        for r in range(3):
            d = rot[b, r, 0] * centre[i, 0] + rot[b, r, 1] * centre[i, 1]
            d += rot[b, r, 2] * centre[i, 2]
            ax = rot[b, r, 0] * axis[i, 0] + rot[b, r, 1] * axis[i, 1]
            ax += rot[b, r, 2] * axis[i, 2]
            out[r, i] = o[b, r] + d
            out[r, o0 + i] = o[b, r]
            out[r, d0 + i] = d
            out[r, a0 + i] = ax
            out[r, v0 + i] = vo[b, r]
            out[r, w0 + i] = w[b, r]
    if travel_body >= 0:
        for r in range(3):
            out[r, nt] = o[travel_body, r]
    return out

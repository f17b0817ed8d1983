"""Tyre forces, generalized forces and deck loads from the contact kinematics.

:class:`TyreForces` is the second half of :class:`~vbi.systems.tyre_contact.TyreTrackContact`:
from a :class:`~vbi.systems.tyre_kinematics.ContactKinematics` (plant state only), the deck
kinematics, the wheel spins, the time and the prescribed travel it adds the deck motion and
the irregularities to the deflections and slip velocities, evaluates the radial and slip laws
and returns every tyre's forces (:class:`TyreContactResult`), the generalized forces ``J^T F``
of the plant and the loads on the deck (the equations are in :mod:`vbi.systems.tyre_contact`).

Hot-path layout: the deflections and their rates, and the two slip velocities, are updated as
(2, nt) pairs; the forces and moments of all tyres are one (2, 5, nt) array (the ``t`` and ``n``
rows repeated after ``Z``, so that the moment ``lever x f`` is three array operations) rotated
to world components at once and summed per carrier body by one product with a constant 0/1
membership matrix. The radial laws of all tyres are merged into one law when they are all
polynomial.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from vbi.contact.fiala import fiala_forces
from vbi.contact.radial import RadialLaw
from vbi.contact.tyre_formulas import linear_slip, rolling_resistance, slip_angle
from vbi.systems import tyre_kernels
from vbi.systems.carriers import Carriers
from vbi.systems.tyre_defects import TyreOutOfRound
from vbi.systems.tyre_irregularity import TyreIrregularity
from vbi.systems.tyre_kinematics import ContactKinematics
from vbi.systems.tyre_set import Irregularity, PrescribedTravel, TyreLaws, TyreSet


class TyreContactResult(NamedTuple):
    """Everything :meth:`TyreTrackContact.evaluate` computes (arrays per tyre)."""

    kinematics: ContactKinematics
    deflection: np.ndarray
    deflection_rate: np.ndarray
    in_contact: np.ndarray
    Fx: np.ndarray
    Fy: np.ndarray
    Fz: np.ndarray
    Mz: np.ndarray
    slip_angle: np.ndarray
    longitudinal_slip: np.ndarray
    force_world: np.ndarray  #: (3, nt) force on each tyre, world components [N]
    generalized_forces: np.ndarray
    deck_loads: np.ndarray  #: (3, nt): F_v, F_l, M_t on the deck
    travel_force: float  #: servo force along the tangent [N]


def _as_slice(idx: np.ndarray) -> slice | np.ndarray:
    """A contiguous index array as a slice (views instead of copies in the hot path)."""
    if idx.size and np.array_equal(idx, np.arange(idx[0], idx[-1] + 1)):
        return slice(int(idx[0]), int(idx[-1]) + 1)
    return idx


def merge_polynomial(laws: TyreLaws, nt: int) -> RadialLaw | None:
    """One per-tyre polynomial law equivalent to the groups of ``laws`` (None if impossible)."""
    groups = laws.radial
    if not all(law.kind == "polynomial" for law, _ in groups):
        return None
    if len({law.no_tension for law, _ in groups}) != 1:
        return None
    k1, k2, c = np.zeros(nt), np.zeros(nt), np.zeros(nt)
    for (law, _), idx in zip(groups, laws._radial_idx, strict=True):
        k1[idx], k2[idx], c[idx] = law.k1, law.k2, law.c
    return RadialLaw("polynomial", k1, k2, c, np.zeros(nt), no_tension=groups[0][0].no_tension)


class TyreForces:
    """Forces of the tyres from their kinematics (the second half of the tyre contact).

    Parameters
    ----------
    tyres : TyreSet
    laws : TyreLaws
    carriers : Carriers
        Maps the wrenches on the carrier bodies to generalized forces.
    irregularity : Irregularity, optional
    travel : PrescribedTravel, optional
    out_of_round : TyreOutOfRound, optional
        Radius deviations of out-of-round tyres (:mod:`vbi.systems.tyre_defects`), added to
        the deflections and their rates.
    compiled : bool
        Use ``vbi.systems.tyre_kernels.contact_forces`` (when numba is there and the radial
        laws merge into one polynomial law); ``False`` keeps the numpy reference code.
    """

    def __init__(
        self,
        tyres: TyreSet,
        laws: TyreLaws,
        carriers: Carriers,
        *,
        irregularity: Irregularity | None = None,
        travel: PrescribedTravel | None = None,
        out_of_round: TyreOutOfRound | None = None,
        compiled: bool = True,
    ) -> None:
        self.tyres, self.laws, self.carriers = tyres, laws, carriers
        self.out_of_round = out_of_round
        self.irregularity, self.travel = irregularity, travel
        nt, nb = tyres.n, carriers.n_bodies
        self._nt = nt
        self._slip = _as_slice(np.flatnonzero(tyres.slip))
        self._n_slip = int(np.count_nonzero(tyres.slip))
        self._slip_radius = tyres.radius_m[self._slip]
        self._radial = merge_polynomial(laws, nt)
        self._rolling_resistance = bool(np.any(np.asarray(laws.fiala.Crr) > 0.0))
        self._membership_t = np.ascontiguousarray(
            (tyres.carrier[None, :] == np.arange(nb)[:, None]).astype(float).T
        )
        self._gains = travel.gains if travel is not None else (0.0, 0.0)
        self._profiles = None if irregularity is None else TyreIrregularity(irregularity, tyres)
        self.compiled = bool(compiled) and tyre_kernels.AVAILABLE and self._radial is not None
        if self.compiled:
            self._setup_compiled()

    def _setup_compiled(self) -> None:
        """Constant arrays of :func:`~vbi.systems.tyre_kernels.contact_forces`."""
        ty, laws, nt = self.tyres, self.laws, self._nt
        law = self._radial
        full = [np.ascontiguousarray(np.broadcast_to(v, (nt,)), dtype=float) for v in
                (law.k1, law.k2, law.c)]  # fmt: skip
        slip_idx = np.flatnonzero(ty.slip).astype(np.int64)
        p = laws.fiala
        fiala = np.zeros((6, slip_idx.size))
        for row, v in enumerate((p.cx, p.cy, p.mu0, p.mu1, p.Rt, p.Crr)):
            fiala[row] = np.broadcast_to(np.asarray(v, dtype=float), (slip_idx.size,))
        empty = np.zeros(0)
        irr_mode, irr_f, irr_base, elev, slope = 0, np.zeros((5, nt)), np.zeros(nt, np.int64), \
            empty, empty  # fmt: skip
        if self._profiles is not None:
            irr_mode = 1
            if self._profiles.fused:
                irr_mode = 2
                s0, inv_ds, ds, last, last_seg, base, elev, slope = self._profiles._table
                irr_f = np.array([s0, inv_ds, ds, last, last_seg], dtype=float)
                irr_base = np.asarray(base, dtype=np.int64)
                elev, slope = np.ascontiguousarray(elev), np.ascontiguousarray(slope)
        oor = self.out_of_round
        self._const = dict(
            oor_index=np.zeros(0, np.int64) if oor is None else oor.index,
            oor_table=np.zeros((4, 0)) if oor is None else oor.table,
            irr_mode=irr_mode,
            irr_table_f=irr_f,
            irr_base=irr_base,
            elevation=elev,
            slope_table=slope,
            normal_sign=np.ascontiguousarray(ty.normal_sign, dtype=float),
            k1=full[0],
            k2=full[1],
            cdamp=full[2],
            no_tension=bool(law.no_tension),
            slip_idx=slip_idx,
            slip_radius=np.ascontiguousarray(ty.radius_m[slip_idx], dtype=float),
            fiala=fiala,
            slip_model=0 if laws.slip_model == "fiala" else 1,
            rolling=self._rolling_resistance,
            v_eps=float(laws.v_eps_mps),
            membership=np.ascontiguousarray(ty.carrier, dtype=np.int64),
            n_bodies=int(self.carriers.n_bodies),
        )
        self._empty = np.zeros(0)

    def __call__(
        self,
        kin: ContactKinematics,
        *,
        deck: np.ndarray | None = None,
        wheel_spin: np.ndarray | None = None,
        time_s: float = 0.0,
        speed_mps: float = 0.0,
        start_m: float = 0.0,
    ) -> TyreContactResult:
        """Tyre forces, generalized forces and deck loads for the kinematics ``kin``.

        Parameters
        ----------
        kin : ContactKinematics
        deck : array_like, (6 nt,), optional
            Deck kinematics ``[w_v, w_l, theta, w_v', w_l', theta']`` in blocks [m, rad, m/s,
            rad/s]; rigid track if ``None``.
        wheel_spin : array_like, (nt,), optional
            Spin [rad/s] of every tyre; free rolling (``kappa = 0``) if ``None``.
        time_s, speed_mps, start_m : float
            Time [s] and prescribed travel ``s = start_m + speed_mps t`` of the servo.
        """
        if self.compiled:
            return self._compiled(kin, deck, wheel_spin, time_s, speed_mps, start_m)
        laws, nt = self.laws, self._nt
        fr = kin.frames
        dr, vxy = kin.deflection_and_rate, kin.slip_velocity
        y_ref, z_ref = kin.reference_offsets
        if deck is not None:
            d = np.asarray(deck, dtype=float).reshape(2, 3, nt)  # [values; rates]
            lat = d[:, 1] - d[:, 2] * z_ref  # lateral (n) motion of the surface at P
            ver = d[:, 0] + d[:, 2] * y_ref  # vertical (Z)
            dr = dr + lat * fr[1] + ver * fr[2]
            xy = fr[3:9].reshape(2, 3, nt)
            vxy = vxy - (lat[1] * xy[:, 1] + ver[1] * xy[:, 2])
        if self._profiles is not None:  # surfaces shifted along their normals
            r, slope = self._profiles(kin.s)
            sign = self.tyres.normal_sign
            dr = dr.copy() if deck is None else dr
            dr[0] += sign * r
            dr[1] += sign * slope * kin.s_dot
        if self.out_of_round is not None:  # a larger radius compresses the tyre more
            z, dz = self.out_of_round(kin.s)
            dr = dr + np.array([z, dz * kin.s_dot])
        defl, rate = dr
        tyre = np.zeros((4, nt))  # Fx, Fy, Fz, Mz
        if self._radial is not None:
            fz, inc = self._radial.force(defl, rate)
        else:
            fz = np.empty(nt)
            inc = np.empty(nt, dtype=bool)
            for (law, _), idx in zip(laws.radial, laws._radial_idx, strict=True):
                fz[idx], inc[idx] = law.force(defl[idx], rate[idx])
        tyre[2] = fz
        slip = np.zeros((2, nt))  # alpha, kappa
        sl = self._slip
        if self._n_slip:
            p = laws.fiala
            vxs, vys = vxy[:, sl]
            alpha, speed = slip_angle(vxs, vys, laws.v_eps_mps)
            slip[0, sl] = alpha
            fzs = fz[sl]
            if wheel_spin is not None:
                re = self._slip_radius - np.maximum(defl[sl], 0.0)
                kappa = (np.asarray(wheel_spin, dtype=float)[sl] * re - vxs) / speed
                slip[1, sl] = kappa
            else:
                kappa = slip[1, sl]
            if laws.slip_model == "fiala":
                fx, fy, mz = fiala_forces(p, fzs, kappa, alpha)
            else:
                on = fzs > 0.0
                fx, fy, mz = (
                    np.where(on, v, 0.0) for v in linear_slip(kappa, alpha, p.cx, p.cy, p.Rt)
                )
            if wheel_spin is None and self._rolling_resistance:
                re = self._slip_radius - np.maximum(defl[sl], 0.0)
                fx = rolling_resistance(fx, fzs, re, vxs, p.Crr, laws.v_eps_mps)
            tyre[0, sl], tyre[1, sl], tyre[3, sl] = fx, fy, mz
        fx, fy, fz, mz = tyre
        # force f and moment m about the carrier origin, track basis (t, n, Z, t, n)
        fm = np.empty((2, 5, nt))
        f, m = fm[0], fm[1]
        np.add(fr[3:6] * fx + fr[6:9] * fy, fr[0:3] * fz, out=f[:3])
        f[3:] = f[:2]
        lever = fr[9:14]
        np.subtract(lever[1:4] * f[2:5], lever[2:5] * f[1:4], out=m[:3])
        m[:3] += fr[0:3] * mz
        ch, sh = kin.trig
        world = np.empty((2, 3, nt))  # [force; moment] x (X, Y, Z)
        np.subtract(ch * fm[:, 0], sh * fm[:, 1], out=world[:, 0])
        np.add(sh * fm[:, 0], ch * fm[:, 1], out=world[:, 1])
        world[:, 2] = fm[:, 2]
        body = world.reshape(6, nt) @ self._membership_t  # (6, nb): F, M per carrier
        f_travel = 0.0
        if self.travel is not None:
            k, c = self._gains
            s_b, sd_b, t_b = kin.travel
            f_travel = -k * (s_b - start_m - speed_mps * time_s) - c * (sd_b - speed_mps)
            body[:3, self.travel.body] += f_travel * t_b
        gen = self.carriers.generalized_force(body[:3].T, body[3:].T, kin.c0, kin.c1)
        deck_loads = np.empty((3, nt))
        np.negative(f[2], out=deck_loads[0])
        np.negative(f[1], out=deck_loads[1])
        np.subtract(z_ref * f[1], y_ref * f[2], out=deck_loads[2])
        return TyreContactResult(
            kinematics=kin,
            deflection=defl,
            deflection_rate=rate,
            in_contact=inc,
            Fx=fx,
            Fy=fy,
            Fz=fz,
            Mz=mz,
            slip_angle=slip[0],
            longitudinal_slip=slip[1],
            force_world=world[0],
            generalized_forces=gen,
            deck_loads=deck_loads,
            travel_force=float(f_travel),
        )

    def _compiled(self, kin, deck, wheel_spin, time_s, speed_mps, start_m) -> TyreContactResult:
        """:meth:`__call__` by :func:`~vbi.systems.tyre_kernels.contact_forces`."""
        k = self._const
        irr_value = irr_slope = self._empty
        if k["irr_mode"] == 1:
            irr_value, irr_slope = self._profiles(kin.s)
        deck_arr = self._empty if deck is None else np.asarray(deck, dtype=float)
        spin = self._empty if wheel_spin is None else np.asarray(wheel_spin, dtype=float)
        dr, inc, tyre, slip, force_world, body, deck_loads = tyre_kernels.contact_forces(
            kin.frames, kin.deflection_and_rate, kin.slip_velocity, kin.reference_offsets,
            kin.s, kin.s_dot, kin.trig, deck_arr, deck is not None, irr_value, irr_slope,
            k["irr_mode"], k["irr_table_f"], k["irr_base"], k["elevation"], k["slope_table"],
            k["oor_index"], k["oor_table"], k["normal_sign"], k["k1"], k["k2"], k["cdamp"],
            k["no_tension"], k["slip_idx"],
            k["slip_radius"], spin, wheel_spin is not None, k["fiala"], k["slip_model"],
            k["rolling"], k["v_eps"], k["membership"], k["n_bodies"],
        )  # fmt: skip
        f_travel = 0.0
        if self.travel is not None:
            kk, c = self._gains
            s_b, sd_b, t_b = kin.travel
            f_travel = -kk * (s_b - start_m - speed_mps * time_s) - c * (sd_b - speed_mps)
            body[:3, self.travel.body] += f_travel * t_b
        gen = self.carriers.generalized_force(body[:3].T, body[3:].T, kin.c0, kin.c1)
        return TyreContactResult(
            kinematics=kin,
            deflection=dr[0],
            deflection_rate=dr[1],
            in_contact=inc,
            Fx=tyre[0],
            Fy=tyre[1],
            Fz=tyre[2],
            Mz=tyre[3],
            slip_angle=slip[0],
            longitudinal_slip=slip[1],
            force_world=force_world,
            generalized_forces=gen,
            deck_loads=deck_loads,
            travel_force=float(f_travel),
        )

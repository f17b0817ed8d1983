"""Irregularity of every tyre's surface from one table lookup (the contact's hot path).

The contact shifts a running surface along ``u_c`` by the vertical profile of the tyre's side
and a side face along ``n_c`` by the lateral profile (a lower face, ``TyreSet.lower_face``, by
its own ``lower_lateral`` profile if the irregularity has one; :mod:`vbi.systems.tyre_contact`).
Through the :class:`~vbi.systems.tyre_set.Irregularity` interface that is a call per surface
kind and evaluation (running-surface, side-face, lower-face tyres), each evaluating and
merging the left and right profiles. :class:`TyreIrregularity` does the same for a
:class:`~vbi.track.irregularity.TrackIrregularity` of piecewise-linear
:class:`~vbi.track.profile.Profile` samples in one pass over all tyres: the samples and slopes
of the profiles in use are concatenated once into one table, every tyre keeps the constants of
its own profile (start, spacing, extent, offset in the table), and an evaluation is one index
computation and two gathers. The result is the profiles' own interpolation
(:meth:`Profile.evaluate`, same operations in the same order); the construction checks it
against the :class:`~vbi.systems.tyre_set.Irregularity` calls on sample points and otherwise
falls back to them.
"""

from __future__ import annotations

import numpy as np

from vbi.systems.tyre_set import RUNNING, Irregularity, TyreSet
from vbi.track.irregularity import TrackIrregularity
from vbi.track.profile import Profile


class TyreIrregularity:
    """Surface shift and its slope at every tyre (module docstring).

    Parameters
    ----------
    irregularity : Irregularity
        Vertical and lateral profiles.
    tyres : TyreSet
        The tyres (surface kind and side of each).
    """

    def __init__(self, irregularity: Irregularity, tyres: TyreSet) -> None:
        self.irregularity, self.tyres = irregularity, tyres
        run = tyres.surface == RUNNING
        lower = ~run & tyres.lower_face
        lower_fn = getattr(irregularity, "lower_lateral", irregularity.lateral)
        self._groups = tuple(
            (idx, tyres.side[idx], fn)
            for idx, fn in (
                (np.flatnonzero(run), irregularity.vertical),
                (np.flatnonzero(~run & ~lower), irregularity.lateral),
                (np.flatnonzero(lower), lower_fn),
            )
            if idx.size
        )
        self._table = _table(irregularity, tyres)
        if self._table is not None and not self._agrees(tyres):
            self._table = None

    @property
    def fused(self) -> bool:
        """True if the one-table evaluation is used."""
        return self._table is not None

    def __call__(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Profile value [m] and slope [-] of every tyre's surface at the tyres' ``s`` [m].

        Parameters
        ----------
        s : ndarray, (nt,)
            Arc lengths of the tyres [m].

        Returns
        -------
        value, slope : ndarray, (nt,)
            Zero for tyres whose surface has no profile or outside its profile.
        """
        if self._table is None:
            return self._by_groups(s)
        s0, inv_ds, ds, last, last_seg, base, elevation, slope = self._table
        u = (s - s0) * inv_ds
        inside = (u >= 0.0) & (u <= last)
        i = np.minimum(np.maximum(u, 0.0), last_seg).astype(np.intp)
        row = i + base
        k = slope.take(row)
        z = elevation.take(row) + (u - i) * ds * k
        return np.where(inside, z, 0.0), np.where(inside, k, 0.0)

    def _by_groups(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        value, slope = np.zeros(s.shape), np.zeros(s.shape)
        for idx, side, fn in self._groups:
            value[idx], slope[idx] = fn(s[idx], side)
        return value, slope

    def _agrees(self, tyres: TyreSet) -> bool:
        """The table gives what the interface calls give, bit for bit, on sample points
        spanning every profile in use and beyond its ends."""
        s0, inv_ds, ds, last, *_ = self._table
        used = last >= 0.0
        if not used.any():
            return True
        lo = float(np.min(s0[used] - 2.0 * ds[used]))
        hi = float(np.max(s0[used] + (last[used] + 2.0) * ds[used]))
        nodes = (s0[used][:, None] + ds[used][:, None] * np.arange(-1.0, 3.0)).ravel()
        points = np.concatenate([np.linspace(lo, hi, 2001), nodes])
        s_test = np.repeat(points[:, None], tyres.n, axis=1)  # (m, nt): every tyre everywhere
        value, slope = self(s_test)
        m = points.size
        for idx, side, fn in self._groups:
            v, k = fn(s_test[:, idx].ravel(), np.tile(side, m))
            if not (
                np.array_equal(v.reshape(m, -1), value[:, idx])
                and np.array_equal(k.reshape(m, -1), slope[:, idx])
            ):
                return False
        return True


def _table(irregularity: Irregularity, tyres: TyreSet) -> tuple[np.ndarray, ...] | None:
    """Per-tyre constants and the concatenated samples and slopes, or ``None`` if the
    irregularity is not made of :class:`Profile` samples."""
    if not isinstance(irregularity, TrackIrregularity):
        return None
    run = tyres.surface == RUNNING
    own_lower = irregularity.has_lower_faces
    chosen = []
    for r, side, low in zip(
        run.tolist(), tyres.side.tolist(), tyres.lower_face.tolist(), strict=True
    ):
        kind = "vertical" if r else ("lower_lateral" if low and own_lower else "lateral")
        profile = getattr(irregularity, f"{kind}_{'left' if side == 0 else 'right'}")
        if profile is not None and not isinstance(profile, Profile):
            return None
        chosen.append(profile)
    # one table: a zero row (tyres without a profile) then each distinct profile in use
    tables, offsets = [np.zeros(1)], {}
    slopes = [np.zeros(1)]
    start = 1
    for p in chosen:
        if p is not None and id(p) not in offsets:
            offsets[id(p)] = start
            tables.append(np.asarray(p.elevation_m, dtype=float))
            slopes.append(np.diff(p.elevation_m) / p.ds_m)  # as Profile: segment to the right
            slopes[-1] = np.append(slopes[-1], 0.0)  # pad to the samples' length
            start += p.elevation_m.size
    nt = tyres.n
    s0, inv_ds, ds = np.zeros(nt), np.ones(nt), np.ones(nt)
    last, last_seg, base = np.full(nt, -1.0), np.zeros(nt), np.zeros(nt, dtype=np.intp)
    for j, p in enumerate(chosen):
        if p is None:
            continue
        s0[j], ds[j], inv_ds[j] = p.s0_m, p.ds_m, 1.0 / p.ds_m
        last[j], last_seg[j] = float(p.elevation_m.size - 1), float(p.elevation_m.size - 2)
        base[j] = offsets[id(p)]
    return s0, inv_ds, ds, last, last_seg, base, np.concatenate(tables), np.concatenate(slopes)

"""Out-of-round tyres of a multibody vehicle: a harmonic radius deviation per tyre.

The 3D tyre contact (:mod:`vbi.systems.tyre_contact`) measures each tyre's deflection ``d``
along the surface normal. A tyre whose radius is ``R + dr`` compresses by ``dr`` more,
whichever side of its surface it runs on:

    d_i += dr_i(x_i),   d_i' += (d dr_i / dx) s_i',   x_i = s_i - s_i(0),
    dr_i(x) = a cos(n x / R_i + phi),

with ``s_i`` the arc length of the tyre centre's projection on the track, ``s_i(0)`` its
value at ``t = 0`` (rolling without slip: the tyre turns ``x / R_i`` radians over ``x``
metres) and ``R_i`` the tyre's unloaded radius. At speed ``V`` the deviation is heard at
``f = n V / (2 pi R_i)`` (:func:`vbi.track.wheel_defects.order_frequency_hz`). This is the
radius deviation of :mod:`vbi.track.wheel_defects` (Nielsen and Johansson 2000) under the
tyre instead of under a wheel of a linear vehicle: the scenario key is the same,
``contact.wheel_out_of_round = [{wheel = "<tyre name>", order, amplitude_m, phase_rad}]``.

:class:`TyreOutOfRound` holds the deviations of all tyres as flat arrays (one row per
deviation), evaluated in one vectorized pass (numpy path) or inside the compiled contact kernel
(``vbi.systems.tyre_kernels.contact_forces``, the same formula in its loop).

References
----------
.. [1] J.C.O. Nielsen, A. Johansson, Out-of-round railway wheels -- a literature survey,
   Proc. IMechE Part F 214, 2000, 79-91.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vbi.config import ScenarioError
from vbi.systems.tyre_set import TyreSet
from vbi.track.contact_profile import parse_wheel_defects

__all__ = ["TyreOutOfRound", "tyre_out_of_round"]


@dataclass(frozen=True)
class TyreOutOfRound:
    """Harmonic radius deviations of some tyres (module docstring).

    Attributes
    ----------
    n_tyres : int
        Number of tyres of the contact.
    index : ndarray of int, (m,)
        Tyre of each deviation.
    wavenumber : ndarray, (m,)
        ``n / R_i`` [rad/m].
    amplitude_m : ndarray, (m,)
        ``a`` [m].
    phase_rad : ndarray, (m,)
        ``phi`` [rad] at ``t = 0``.
    start_m : ndarray, (m,)
        Arc length ``s_i(0)`` of the deviation's tyre at ``t = 0`` [m].
    """

    n_tyres: int
    index: np.ndarray
    wavenumber: np.ndarray
    amplitude_m: np.ndarray
    phase_rad: np.ndarray
    start_m: np.ndarray

    @property
    def table(self) -> np.ndarray:
        """(4, m) rows ``wavenumber, amplitude, phase, start`` (the compiled kernel's input)."""
        return np.ascontiguousarray(
            np.array([self.wavenumber, self.amplitude_m, self.phase_rad, self.start_m], float)
        )

    def __call__(self, s: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Radius deviation [m] and its slope ``d dr / ds`` [-] of every tyre at arc lengths
        ``s`` (nt,) [m] (zero for round tyres)."""
        s = np.asarray(s, dtype=float)
        theta = self.wavenumber * (s[self.index] - self.start_m) + self.phase_rad
        z = np.zeros(self.n_tyres)
        dz = np.zeros(self.n_tyres)
        np.add.at(z, self.index, self.amplitude_m * np.cos(theta))
        np.add.at(dz, self.index, -self.amplitude_m * self.wavenumber * np.sin(theta))
        return z, dz


def tyre_out_of_round(
    tyres: TyreSet, entries: Sequence[dict[str, Any]], start_m: ArrayLike
) -> TyreOutOfRound | None:
    """Check ``contact.wheel_out_of_round`` against the tyres and build the deviations.

    Parameters
    ----------
    tyres : TyreSet
        The contact's tyres (names and unloaded radii).
    entries : sequence of dict
        The tables of ``contact.wheel_out_of_round`` (``wheel`` is a tyre name).
    start_m : array_like, (nt,)
        Arc length of every tyre at ``t = 0`` [m].

    Returns
    -------
    TyreOutOfRound or None
        ``None`` when ``entries`` is empty.

    Raises
    ------
    ScenarioError
        An unknown tyre, a missing key or a value out of range (naming the entry), or an
        amplitude not below the tyre's radius.
    """
    if not entries:
        return None
    start = np.asarray(start_m, dtype=float)
    if start.shape != (tyres.n,):
        raise ValueError(f"start_m has shape {start.shape}: expected ({tyres.n},), one per tyre")
    r_max = float(np.max(tyres.radius_m))
    parsed, _ = parse_wheel_defects(list(entries), [], list(tyres.names), r_max)
    idx = np.array([i for i, _ in parsed], dtype=np.int64)
    radius = tyres.radius_m[idx]
    amp = np.array([w.amplitude_m for _, w in parsed], dtype=float)
    too_big = np.flatnonzero(amp >= radius)
    if too_big.size:
        k = int(too_big[0])
        raise ScenarioError(
            f"contact.wheel_out_of_round[{k}].amplitude_m = {amp[k]:g} is out of range: allowed "
            f">= 0 and < the radius {radius[k]:g} m of tyre {tyres.names[idx[k]]!r}"
        )
    return TyreOutOfRound(
        n_tyres=tyres.n,
        index=idx,
        wavenumber=np.array([w.order for _, w in parsed], dtype=float) / radius,
        amplitude_m=amp,
        phase_rad=np.array([w.phase_rad for _, w in parsed], dtype=float),
        start_m=start[idx],
    )

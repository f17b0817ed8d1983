"""What a :class:`~vbi.systems.tyre_contact.TyreTrackContact` is made of: the tyres, their laws,
the prescribed travel and the irregularity interface.

:class:`TyreSet` places every tyre on its carrier body and names the surface it touches (a
running surface ``RUNNING`` or a side face ``FACE`` of the beam), :class:`TyreLaws` gives the
radial laws of :mod:`vbi.contact.radial` and the slip laws of :mod:`vbi.contact.fiala`,
:class:`PrescribedTravel` the speed servo on one carrier body. All are frozen descriptions,
validated at construction; the per-state computations are in
:mod:`vbi.systems.tyre_kinematics` and :mod:`vbi.systems.tyre_forces`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from vbi.contact.fiala import FialaParameters
from vbi.contact.radial import RadialLaw

RUNNING, FACE = 0, 1
SLIP_MODELS = ("fiala", "linear")


class Irregularity(Protocol):
    """Vertical and lateral irregularity at many points (:class:`TrackIrregularity`)."""

    def vertical(self, s: np.ndarray, side: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...

    def lateral(self, s: np.ndarray, side: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...


def _arr(x, n: int, dtype=float) -> np.ndarray:
    out = np.array(np.broadcast_to(np.asarray(x, dtype=dtype), (n,)))
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class TyreSet:
    """Tyres, where they sit on their carrier bodies and which surface each one touches.

    Attributes
    ----------
    names : tuple of str
        One name per tyre (``nt`` tyres).
    carrier : ndarray of int, (nt,)
        Index of the carrier body (in the carriers, :mod:`vbi.systems.carriers`) of each tyre.
    centre_m : ndarray, (nt, 3)
        Wheel centre in the carrier body frame [m].
    axis : ndarray, (nt, 3)
        Spin axis in the body frame (normalized here); choose its sense so that ``a x N`` points
        forward (``+y`` body axis for a driving tyre on a running surface below it).
    radius_m : ndarray, (nt,)
        Unloaded radius [m].
    surface : ndarray of int, (nt,)
        ``RUNNING`` (0: plane ``z_c = offset``) or ``FACE`` (1: plane ``y_c = offset``).
    offset_m : ndarray, (nt,)
        Position of the surface in the canted track frame [m].
    normal_sign : ndarray, (nt,)
        ``+1`` or ``-1``: the normal from the surface to the tyre is ``sign u_c`` or ``sign n_c``.
    side : ndarray of int, (nt,)
        Irregularity profile of each tyre: 0 left, 1 right.
    slip : ndarray of bool, (nt,)
        True for tyres with slip forces (driving tyres); False for radial-only tyres (guide and
        stabilizing tyres).
    lower_face : ndarray of bool, (nt,), optional
        True for side-face tyres on the lower face's profile (the stabilizing tyres of a
        straddle bogie: ``TrackIrregularity.lower_lateral``); default False (the face's
        profile, ``lateral``).
    """

    names: tuple[str, ...]
    carrier: np.ndarray
    centre_m: np.ndarray
    axis: np.ndarray
    radius_m: np.ndarray
    surface: np.ndarray
    offset_m: np.ndarray
    normal_sign: np.ndarray
    side: np.ndarray
    slip: np.ndarray
    lower_face: np.ndarray = False

    def __post_init__(self) -> None:
        n = len(self.names)
        put = object.__setattr__
        put(self, "carrier", _arr(self.carrier, n, int))
        put(self, "radius_m", _arr(self.radius_m, n))
        put(self, "surface", _arr(self.surface, n, int))
        put(self, "offset_m", _arr(self.offset_m, n))
        put(self, "normal_sign", _arr(self.normal_sign, n))
        put(self, "side", _arr(self.side, n, int))
        put(self, "slip", _arr(self.slip, n, bool))
        put(self, "lower_face", _arr(self.lower_face, n, bool))
        for key in ("centre_m", "axis"):
            v = np.array(np.broadcast_to(np.asarray(getattr(self, key), float), (n, 3)))
            if key == "axis":
                v /= np.linalg.norm(v, axis=1, keepdims=True)
            v.setflags(write=False)
            put(self, key, v)
        if n == 0:
            raise ValueError("TyreSet.names is empty: give at least one tyre")
        if np.any(self.radius_m <= 0.0):
            raise ValueError(f"TyreSet.radius_m = {self.radius_m}: must be > 0")
        if not np.all(np.isin(self.surface, (RUNNING, FACE))):
            raise ValueError(f"TyreSet.surface = {self.surface}: use 0 (running) or 1 (face)")
        if not np.all(np.abs(self.normal_sign) == 1.0):
            raise ValueError(f"TyreSet.normal_sign = {self.normal_sign}: use +1 or -1")
        if not np.all(np.isin(self.side, (0, 1))):
            raise ValueError(f"TyreSet.side = {self.side}: use 0 (left) or 1 (right)")

    @property
    def n(self) -> int:
        """Number of tyres."""
        return len(self.names)


@dataclass(frozen=True)
class PrescribedTravel:
    """Servo imposing ``s(t) = start_m + speed_mps t`` on a carrier body's origin.

    Attributes
    ----------
    speed_mps : float
        Prescribed speed ``V`` along the track [m/s] (a context parameter, see
        :meth:`~vbi.systems.tyre_contact.TyreTrackContact.set_travel`).
    start_m : float
        Arc length of the body origin at ``t = 0`` [m].
    mass_kg : float
        Mass the servo acts on [kg] (the gains are ``m w^2`` and ``2 zeta m w``).
    frequency_hz : float
        Servo natural frequency ``w / (2 pi)`` [Hz].
    damping_ratio : float
        Servo damping ratio ``zeta`` [-].
    body : int
        Carrier body index.
    """

    speed_mps: float
    start_m: float
    mass_kg: float
    frequency_hz: float = 2.0
    damping_ratio: float = 1.0
    body: int = 0

    @property
    def gains(self) -> tuple[float, float]:
        """Stiffness [N/m] and damping [N s/m] of the servo."""
        w = 2.0 * np.pi * self.frequency_hz
        return self.mass_kg * w * w, 2.0 * self.damping_ratio * self.mass_kg * w


@dataclass(frozen=True)
class TyreLaws:
    """Tyre laws of a :class:`TyreSet`.

    Attributes
    ----------
    radial : tuple of (RadialLaw, ndarray of int)
        Radial laws and the tyre indices each applies to (every tyre exactly once); per-contact
        parameter arrays of a law have the length of its index array.
    slip_model : str
        ``"fiala"`` (seed 003 eqs 23-28) or ``"linear"`` (the FIALA small-slip tangent:
        ``Fx = cx kappa``, ``Fy = cy alpha``, ``Mz = -(2 Rt / 3) cy alpha``) for slip tyres.
    fiala : FialaParameters
        Slip parameters of the slip tyres (scalars or arrays over the slip tyres, in order).
    v_eps_mps : float
        Regularization speed of the slip denominators [m/s].
    """

    radial: tuple[tuple[RadialLaw, np.ndarray], ...]
    fiala: FialaParameters
    slip_model: str = "fiala"
    v_eps_mps: float = 0.1
    _radial_idx: tuple = field(default=(), repr=False)

    def __post_init__(self) -> None:
        if self.slip_model not in SLIP_MODELS:
            raise ValueError(f"slip_model = {self.slip_model!r}: use one of {SLIP_MODELS}")
        object.__setattr__(
            self, "_radial_idx", tuple(np.asarray(i, dtype=int) for _, i in self.radial)
        )

"""FIALA tyre slip forces (longitudinal, lateral, aligning and rolling-resistance), vectorized.

All functions take numpy arrays with one entry per tyre (any broadcastable shapes) and contain no
Python loops. The radial (normal) force ``Fz`` is an input: it comes from a radial law of
:mod:`vbi.contact.radial` (linear for the classic FIALA tyre, the IWTCM polynomial of seed 003
eqs 20-22, or a table).

Contact frame and sign conventions. The frame is attached to the contact point: ``x`` along the
wheel heading in the running-surface plane, ``z`` along the surface normal pointing from the
surface into the tyre, ``y = z x x`` (to the left of the heading for a tyre running on top of a
surface). The spin ``omega`` [rad/s] is the wheel angular velocity about ``+y``; it is positive
when rolling forward.

* Longitudinal slip (SAE J670 / ISO 8855 "practical slip", as Chrono's ``kappa``)
  ``kappa = (omega Re - vx) / |vx|``: positive when driving (the tread moves backwards faster than
  the ground), ``-1`` for a locked wheel. ``Fx`` has the sign of ``kappa``.
* Slip angle ``alpha = atan2(-vy, |vx|)``: the angle from the contact-point velocity to the wheel
  heading, positive counter-clockwise about ``z``. With this sign the side force has the sign of
  ``alpha`` (``Fy ~ +cy alpha``, as written in seed 003 eq 27) and always opposes the lateral
  sliding velocity ``vy`` (it dissipates energy). Chrono's ``ChFialaTire`` uses the opposite
  angle, ``alpha_C = atan2(vy, |vx|)``, and writes ``Fy = -mu Fz (1 - H^3) sgn(alpha_C)``: the
  force is the same function of the velocities.
* Aligning moment ``Mz`` about ``+z``: it opposes the slip angle, i.e. it turns the wheel heading
  towards its velocity (positive pneumatic trail, ``Mz = -t Fy`` with ``t > 0``). Seed 003 eq 28
  prints ``+ sgn(sy)``, i.e. the same sign as its ``Fy``, which would be a negative trail; we
  follow the original FIALA / Adams model and Chrono, where ``Mz`` and ``Fy`` have opposite signs
  (Chrono's ``Mz = +mu Fz width (1 - H) H^3 sgn(alpha_C)`` is our ``Mz`` with ``width = 2 Rt``).
* Rolling-resistance moment ``My = -Crr Fz sgn(omega)`` about ``+y`` opposes the spin.

Model: seed 003 eqs 23-28, checked against the original FIALA model as implemented in Adams and
in Chrono's ``ChFialaTire::FialaPatchForces``.

* combined slip ``s = min(1, sqrt(kappa^2 + tan^2 alpha))`` (seed eq 24 with ``sx = kappa``,
  ``sy = tan alpha = u / v``; the squares were lost in the seed text; the clamp to 1 is Chrono's);
* friction blending ``mu = mu0 + (mu1 - mu0) s`` with ``mu0`` the static (peak) coefficient and
  ``mu1`` the sliding one (Chrono ``UMAX``, ``UMIN``), so ``mu`` runs from ``mu0`` at pure rolling
  to ``mu1`` at full sliding;
* critical slip ``kappa_c = mu Fz / (2 cx)`` (seed eq 24's ``s*``);
  ``Fx = cx kappa`` for ``|kappa| < kappa_c``, ``sgn(kappa) (mu Fz - (mu Fz)^2 / (4 |kappa| cx))``
  above (eq 25); ``Fx`` and ``dFx/dkappa`` are continuous at ``kappa_c`` and ``Fx -> mu Fz``;
* ``H = 1 - cy |tan alpha| / (3 mu Fz)`` (eq 26; the seed text prints ``|2cx|`` for
  ``|tan alpha|``), critical angle ``alpha_c = atan(3 mu Fz / cy)`` where ``H = 0``;
  ``Fy = mu Fz (1 - H^3) sgn(alpha)`` for ``|alpha| < alpha_c`` and ``mu Fz sgn(alpha)`` above
  (eq 27, whose first condition should read ``|sy| < s'``, not ``|sx| < s'``);
* ``Mz = -2 mu Fz Rt (1 - H) H^3 sgn(alpha)`` for ``|alpha| < alpha_c``, 0 above (eq 28, sign as
  discussed). ``Rt`` is the seed's "toroidal radius" of the tyre, Adams' ``R2`` (carcass
  cross-section radius, about half the section width); Chrono writes ``mu Fz width``, i.e.
  ``width = 2 Rt``. In brush-model terms ``2 Rt`` is the contact-patch half-length, and the
  small-slip pneumatic trail is ``t0 = 2 Rt / 3`` (``Mz ~ -(2 Rt / 3) cy alpha``).

All forces and moments vanish when ``Fz <= 0`` (lift-off).

References
----------
.. [1] Seed 003 (suspended monorail and curved bridge, VSD 60(8) 2022), section 2.3, eqs 23-28.
.. [2] Project Chrono, ``chrono_vehicle/wheeled_vehicle/tire/ChFialaTire.cpp``
   (``FialaPatchForces``, ``Advance``), after the MSC Adams/Tire Fiala model.
.. [3] E. Fiala, "Seitenkraefte am rollenden Luftreifen", VDI-Zeitschrift 96 (1954).
.. [4] H. B. Pacejka, *Tyre and Vehicle Dynamics*, 3rd ed., section 3.2 (brush model).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from vbi.contact.tyre_formulas import abs_tan, fiala_loaded, slip_angle

#: Default regularization speed [m/s] of the slip denominators (see :func:`slip_quantities`).
DEFAULT_V_EPS_M_PER_S = 0.1

ArrayLike = np.ndarray | float


@dataclass(frozen=True)
class FialaParameters:
    """Parameters of the FIALA slip model; each may be a scalar or an array per tyre.

    Attributes
    ----------
    cx : float or ndarray
        Longitudinal slip stiffness ``dFx/dkappa`` at zero slip [N] (Chrono ``CSLIP``).
    cy : float or ndarray
        Cornering stiffness ``dFy/dalpha`` at zero slip [N/rad] (Chrono ``CALPHA``).
    mu0 : float or ndarray
        Static (peak) friction coefficient [-], reached at zero combined slip (Chrono ``UMAX``).
    mu1 : float or ndarray
        Sliding friction coefficient [-], reached at combined slip >= 1 (Chrono ``UMIN``).
    Rt : float or ndarray
        FIALA "toroidal" (carcass cross-section) radius [m] of the aligning moment (seed 003
        eq 28; Adams ``R2``; Chrono's ``width`` is ``2 Rt``).
    unloaded_radius : float or ndarray
        Unloaded tyre radius [m]; the loaded rolling radius is ``unloaded_radius - deflection``.
    Crr : float or ndarray
        Rolling-resistance lever arm [m]: ``My = -Crr Fz sgn(omega)`` (Chrono
        ``m_rolling_resistance``). For a dimensionless coefficient ``f_r`` use ``f_r * radius``.
    source : str
        Where the values come from (paper, table, test rig, assumption).
    """

    cx: ArrayLike
    cy: ArrayLike
    mu0: ArrayLike
    mu1: ArrayLike
    Rt: ArrayLike
    unloaded_radius: ArrayLike
    Crr: ArrayLike = 0.0
    source: str = ""

    def __post_init__(self) -> None:
        for name in ("cx", "cy", "unloaded_radius"):
            if not np.all(np.asarray(getattr(self, name)) > 0.0):
                raise ValueError(f"FialaParameters.{name} must be positive")
        for name in ("mu0", "mu1", "Rt", "Crr"):
            if not np.all(np.asarray(getattr(self, name)) >= 0.0):
                raise ValueError(f"FialaParameters.{name} must be non-negative")


class FialaResult(NamedTuple):
    """Slip quantities and patch loads of :func:`fiala_tyre` (arrays per tyre)."""

    Fx: np.ndarray  #: longitudinal force [N]
    Fy: np.ndarray  #: lateral force [N]
    Mz: np.ndarray  #: aligning moment [N m]
    My: np.ndarray  #: rolling-resistance moment [N m]
    kappa: np.ndarray  #: longitudinal slip [-]
    alpha: np.ndarray  #: slip angle [rad]


def slip_quantities(
    v_forward: np.ndarray,
    v_lateral: np.ndarray,
    omega_spin: np.ndarray,
    radius: np.ndarray | float,
    *,
    v_eps: float = DEFAULT_V_EPS_M_PER_S,
) -> tuple[np.ndarray, np.ndarray]:
    """Longitudinal slip and slip angle from the contact-point kinematics.

    ``kappa = (omega_spin radius - v_forward) / max(|v_forward|, v_eps)`` and
    ``alpha = atan2(-v_lateral, max(|v_forward|, v_eps))``.

    The regularization replaces ``|v_forward|`` by ``v_eps`` below ``v_eps``: above that speed the
    definitions are exact; at standstill the slips stay finite (a spinning wheel has
    ``kappa = omega R / v_eps``, a lateral creep ``v`` has ``alpha = -atan(v / v_eps)``) instead of
    the 0/0 of the exact definitions, and the saturating FIALA laws keep the forces bounded by
    ``mu Fz``. (Chrono sets ``kappa = alpha = 0`` at exactly zero speed.)

    Parameters
    ----------
    v_forward : array_like
        Velocity [m/s] of the wheel centre (of the material contact point of a rigid disc) along
        the wheel heading ``x``, relative to the running surface.
    v_lateral : array_like
        Velocity [m/s] along the contact frame's ``y`` axis, relative to the surface.
    omega_spin : array_like
        Wheel spin [rad/s] about ``+y``, positive when rolling forward.
    radius : array_like
        Effective rolling radius ``Re`` [m]; Chrono uses the loaded radius
        ``unloaded_radius - deflection``.
    v_eps : float
        Regularization speed [m/s], positive.

    Returns
    -------
    kappa : ndarray
        Longitudinal slip [-], positive when driving, ``-1`` for a locked wheel.
    alpha : ndarray
        Slip angle [rad] in ``(-pi/2, pi/2)``, positive when the heading is counter-clockwise
        (about ``z``) from the velocity; the side force has its sign.

    Notes
    -----
    The seed 003 eq 23 text (``sx = (w Re - v) / ...``) lost its denominator in extraction; with
    ``w Re`` in the denominator it would be the traction-slip ratio ``kappa / (1 + kappa)``, which
    agrees with ``kappa`` to first order. We use Chrono's / SAE's ``kappa``.
    """
    if not v_eps > 0.0:
        raise ValueError("v_eps must be positive")
    vx = np.asarray(v_forward, dtype=float)
    vy = np.asarray(v_lateral, dtype=float)
    alpha, speed = slip_angle(vx, vy, v_eps)
    kappa = (np.asarray(omega_spin, dtype=float) * radius - vx) / speed
    return kappa, alpha


def combined_slip(kappa: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """Combined slip ``s = min(1, sqrt(kappa^2 + tan^2 alpha))`` [-] (seed 003 eq 24, Chrono)."""
    kappa = np.asarray(kappa, dtype=float)
    return np.minimum(1.0, np.hypot(kappa, abs_tan(np.asarray(alpha, dtype=float))))


def friction_coefficient(
    params: FialaParameters, kappa: np.ndarray, alpha: np.ndarray
) -> np.ndarray:
    """Blended friction ``mu = mu0 + (mu1 - mu0) s`` [-] with ``s`` of :func:`combined_slip`."""
    return params.mu0 + (params.mu1 - params.mu0) * combined_slip(kappa, alpha)


def critical_slips(
    params: FialaParameters, Fz: np.ndarray, kappa: np.ndarray, alpha: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Critical longitudinal slip and slip angle at the current friction.

    Returns
    -------
    kappa_c : ndarray
        ``mu Fz / (2 cx)`` [-]: end of the linear ``Fx = cx kappa`` range.
    alpha_c : ndarray
        ``atan(3 mu Fz / cy)`` [rad]: full sliding of the contact patch (``H = 0``).
    """
    mu_fz = friction_coefficient(params, kappa, alpha) * np.maximum(np.asarray(Fz, float), 0.0)
    return mu_fz / (2.0 * params.cx), np.arctan(3.0 * mu_fz / params.cy)


def fiala_forces(
    params: FialaParameters, Fz: np.ndarray, kappa: np.ndarray, alpha: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """FIALA longitudinal force, side force and aligning moment (seed 003 eqs 24-28).

    Parameters
    ----------
    params : FialaParameters
        Slip stiffnesses, friction coefficients and ``Rt`` (scalars or arrays per tyre).
    Fz : array_like
        Radial (normal) force [N], positive in compression; ``Fz <= 0`` gives zero loads.
    kappa : array_like
        Longitudinal slip [-] (:func:`slip_quantities`).
    alpha : array_like
        Slip angle [rad] (:func:`slip_quantities`); ``|alpha| >= pi/2`` is treated as sliding.

    Returns
    -------
    Fx : ndarray
        Longitudinal force [N] along the heading, sign of ``kappa``.
    Fy : ndarray
        Lateral force [N] along ``y``, sign of ``alpha``.
    Mz : ndarray
        Aligning moment [N m] about the contact normal, opposite in sign to ``alpha``.

    Notes
    -----
    The lateral branch uses ``H = clip(1 - cy |tan alpha| / (3 mu Fz), 0, 1)``: ``H = 0`` exactly
    when ``|alpha| >= alpha_c``, where the unclipped formulas give ``Fy = mu Fz sgn(alpha)`` and
    ``Mz = 0``, so the clip is the two-branch law of eqs 27-28 without a separate branch.
    The formulas are :func:`vbi.contact.tyre_formulas.fiala_loaded`, which the compiled tyre
    contact evaluates too.
    """
    fz = np.asarray(Fz, dtype=float)
    kappa = np.asarray(kappa, dtype=float)
    alpha = np.asarray(alpha, dtype=float)
    coef = (params.cx, params.cy, params.mu0, params.mu1, params.Rt)
    loaded = fz > 0.0
    if loaded.all():  # no lift-off (the usual case): no masking
        fx, fy, mz = fiala_loaded(fz, kappa, alpha, *coef)
        if fx.shape == fy.shape == mz.shape and fy.ndim:
            return fx, fy, mz
        zero = np.zeros(np.broadcast(fx, fy, mz).shape)  # common shape, arrays for scalars
        return np.asarray(fx + zero), np.asarray(fy + zero), np.asarray(mz + zero)
    # A lifted tyre has mu Fz = 0, so every force is zero or masked below.
    fx, fy, mz = fiala_loaded(np.where(loaded, fz, 0.0), kappa, alpha, *coef)
    zero = np.zeros(np.broadcast(fx, fy, mz).shape)
    return np.where(loaded, fx, zero), np.where(loaded, fy, zero), np.where(loaded, mz, zero)


def rolling_resistance_moment(
    params: FialaParameters, Fz: np.ndarray, omega_spin: np.ndarray, *, omega_eps: float = 0.0
) -> np.ndarray:
    """Rolling-resistance moment ``My = -Crr Fz sgn(omega)`` [N m] about the spin axis ``+y``.

    Parameters
    ----------
    params : FialaParameters
        Supplies ``Crr`` [m].
    Fz : array_like
        Radial force [N]; ``Fz <= 0`` gives zero moment.
    omega_spin : array_like
        Wheel spin [rad/s] about ``+y``.
    omega_eps : float
        If positive, ``sgn(omega)`` is replaced by ``tanh(omega / omega_eps)`` [rad/s] to avoid
        the jump at standstill (Chrono blends ``My`` in with a sine step in ``|vx|``).

    Returns
    -------
    ndarray
        Moment [N m], opposing the spin.
    """
    omega = np.asarray(omega_spin, dtype=float)
    sgn = np.tanh(omega / omega_eps) if omega_eps > 0.0 else np.sign(omega)
    return -params.Crr * np.maximum(np.asarray(Fz, dtype=float), 0.0) * sgn


def fiala_tyre(
    params: FialaParameters,
    Fz: np.ndarray,
    v_forward: np.ndarray,
    v_lateral: np.ndarray,
    omega_spin: np.ndarray,
    radius: np.ndarray | float,
    *,
    v_eps: float = DEFAULT_V_EPS_M_PER_S,
    omega_eps: float = 0.0,
) -> FialaResult:
    """Slips and all FIALA patch loads from kinematics in one call.

    Combines :func:`slip_quantities`, :func:`fiala_forces` and
    :func:`rolling_resistance_moment`; see them for the arguments and conventions.
    """
    kappa, alpha = slip_quantities(v_forward, v_lateral, omega_spin, radius, v_eps=v_eps)
    fx, fy, mz = fiala_forces(params, Fz, kappa, alpha)
    my = rolling_resistance_moment(params, Fz, omega_spin, omega_eps=omega_eps)
    return FialaResult(fx, fy, mz, my, kappa, alpha)

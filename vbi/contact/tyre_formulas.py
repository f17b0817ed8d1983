"""The tyre laws and the six-joint chain kinematics, written once for numpy and for numba.

Each function here is plain arithmetic on its arguments with numpy's element-wise functions
(``np.abs``, ``np.maximum``, ``np.hypot``, ...) and ``where`` for every choice, so the same
source serves two callers:

* numpy, on arrays with one entry per tyre or body (:func:`vbi.contact.fiala.fiala_forces`,
  :func:`vbi.contact.radial.polynomial_force`, the numpy paths of
  :class:`~vbi.systems.carriers.FloatingChainCarriers` and
  :class:`~vbi.systems.tyre_forces.TyreForces`), where ``where`` is :func:`numpy.where`;
* numba, on the scalars of one tyre or body inside the compiled loops of
  :mod:`vbi.systems.tyre_kernels` and :mod:`vbi.sensors_3d`: :func:`compiled` returns copies of
  these functions whose ``where`` is a scalar select (``a if c else b``, no 0-d array), for
  numba to compile and inline.

So a change of a law is made here once and both paths follow; the tests of the kernels
(``tests/vbi/test_tyre_kernels.py``) check that they agree to rounding.

Formulas: FIALA (seed 003 eqs 24-28, see :mod:`vbi.contact.fiala` for the conventions), the
polynomial radial law ``F = k1 d + k2 d^2 + c d'`` (seed 003 eqs 20-22), the slip angle
``alpha = atan2(-vy, max(|vx|, v_eps))``, the rotation ``R = Rz(yaw) Rx(roll) Ry(pitch)`` of a
body on a six-joint chain (prismatic X, Y, Z; revolute yaw, roll, pitch) and its angular
velocity ``w = yaw' z + roll' c0 + pitch' c1`` with ``c0 = Rz x``, ``c1 = Rz Rx y``.
"""

from __future__ import annotations

import hashlib
import inspect
import sys
import types
from typing import Any

import numpy as np

__all__ = [
    "FORMULAS",
    "abs_tan",
    "chain_angular_velocity",
    "chain_axes",
    "compiled",
    "fiala_loaded",
    "linear_slip",
    "polynomial_radial",
    "rolling_resistance",
    "slip_angle",
    "source_hash",
    "where",
]

where = np.where  # the numba copies select scalars instead (compiled)


def abs_tan(alpha):
    """``|tan(alpha)|``, infinite for ``|alpha| >= pi/2`` (full sliding)."""
    a = np.abs(alpha)
    return where(a < 0.5 * np.pi, np.tan(a), np.inf)  # tan >= 0 on [0, pi/2)


def polynomial_radial(d, rate, k1, k2, c, no_tension):
    """Polynomial radial law ``F = (k1 + k2 d) d + c d'`` [N] for deflection ``d`` [m] and
    rate [m/s]; with ``no_tension`` zero on lift-off (``d <= 0``) and never pulling.

    Returns ``(F, in_contact)`` (in contact always without ``no_tension``)."""
    f = (k1 + k2 * d) * d + c * rate
    touching = d > 0.0
    if no_tension:
        return where(touching, np.maximum(f, 0.0), 0.0), touching
    return f, np.logical_or(touching, True)


def fiala_loaded(fz, kappa, alpha, cx, cy, mu0, mu1, rt):
    """FIALA ``(Fx, Fy, Mz)`` [N, N, N m] for ``Fz >= 0`` [N] (seed 003 eqs 24-28, unmasked).

    ``mu Fz = 0`` (lift-off or no friction) gives ``H = 0``, ``Fy = Mz = 0`` and ``Fx = 0``.
    """
    tan_a = abs_tan(alpha)
    mu_fz = (mu0 + (mu1 - mu0) * np.minimum(1.0, np.hypot(kappa, tan_a))) * fz
    positive = mu_fz > 0.0  # False only for zero friction
    safe_mu_fz = where(positive, mu_fz, 1.0)

    # Longitudinal force, eq 25.
    abs_k = np.abs(kappa)
    safe_abs_k = where(abs_k > 0.0, abs_k, 1.0)
    fx_sat = np.sign(kappa) * (mu_fz - mu_fz * mu_fz / (4.0 * safe_abs_k * cx))
    fx = where(abs_k < mu_fz / (2.0 * cx), cx * kappa, fx_sat)

    # Lateral force and aligning moment, eqs 26-28 (H <= 1 by construction).
    h = np.maximum(1.0 - cy * tan_a / (3.0 * safe_mu_fz), 0.0) * positive
    sgn_a = np.sign(alpha)
    h3 = h * h * h
    fy = mu_fz * (1.0 - h3) * sgn_a
    mz = -2.0 * mu_fz * rt * (1.0 - h) * h3 * sgn_a
    return fx, fy, mz


def linear_slip(kappa, alpha, cx, cy, rt):
    """The linear slip law ``(Fx, Fy, Mz) = (cx kappa, cy alpha, -(2 Rt / 3) cy alpha)`` (the
    small-slip limit of FIALA), for a loaded tyre."""
    return cx * kappa, cy * alpha, -(2.0 * rt / 3.0) * cy * alpha


def slip_angle(vx, vy, v_eps):
    """``(alpha, speed)``: slip angle ``atan2(-vy, speed)`` [rad] with ``speed = max(|vx|,
    v_eps)`` [m/s] (the divisor of the longitudinal slip)."""
    speed = np.maximum(np.abs(vx), v_eps)
    return np.arctan2(-vy, speed), speed


def rolling_resistance(fx, fz, re, vx, crr, v_eps):
    """``Fx - Crr Fz / Re tanh(vx / v_eps)`` [N]: the rolling resistance of a free-rolling
    tyre (no spin input) of effective radius ``Re`` [m] as a longitudinal force."""
    return fx - crr * fz / re * np.tanh(vx / v_eps)


def chain_axes(yaw, roll, pitch):
    """Columns of ``R = Rz(yaw) Rx(roll) Ry(pitch)`` and the roll axis, world components.

    Returns
    -------
    r0, r1, r2, c0, c2 : tuple of 3
        ``R x``, ``R y = c1 = Rz Rx y`` (the pitch axis), ``R z``, ``c0 = Rz x`` (the roll
        axis) and ``c2 = Rz Rx z = c0 x c1``.
    """
    cy, sy = np.cos(yaw), np.sin(yaw)
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    zero = 0.0 * cy
    c0 = (cy, sy, zero)
    c1 = (-sy * cr, cy * cr, sr)
    c2 = (sy * sr, -cy * sr, cr)
    r0 = (cp * c0[0] - sp * c2[0], cp * c0[1] - sp * c2[1], cp * c0[2] - sp * c2[2])
    r2 = (sp * c0[0] + cp * c2[0], sp * c0[1] + cp * c2[1], sp * c0[2] + cp * c2[2])
    return r0, c1, r2, c0, c2


def chain_angular_velocity(c0, c1, dyaw, droll, dpitch):
    """Angular velocity ``yaw' z + roll' c0 + pitch' c1`` [rad/s] (world) of a body on a
    six-joint chain, from the axes of :func:`chain_axes` (``c0[2] = 0``)."""
    return (droll * c0[0] + dpitch * c1[0], droll * c0[1] + dpitch * c1[1], dyaw + dpitch * c1[2])


#: the functions :func:`compiled` copies (the names the kernels call)
FORMULAS = (
    "abs_tan",
    "polynomial_radial",
    "fiala_loaded",
    "linear_slip",
    "slip_angle",
    "rolling_resistance",
    "chain_axes",
    "chain_angular_velocity",
)


def source_hash() -> str:
    """First 12 hex digits of the SHA-256 of this module's source: part of the compiled
    kernels' cache names (numba's cache does not see a change of a called function in another
    file)."""
    return hashlib.sha256(inspect.getsource(sys.modules[__name__]).encode()).hexdigest()[:12]


_COMPILED: dict[str, Any] = {}


def compiled(jit) -> dict[str, Any]:
    """The functions of :data:`FORMULAS` compiled by ``jit`` (e.g. ``numba.njit(...)``), with
    ``where`` a scalar select, by name (built once)."""
    if not _COMPILED:
        scope: dict[str, Any] = dict(globals())

        def select(c, a, b):
            return a if c else b

        scope["where"] = jit(select)
        for name in FORMULAS:
            fn = globals()[name]
            copy = types.FunctionType(fn.__code__, scope, name, fn.__defaults__)
            scope[name] = _COMPILED[name] = jit(copy)
    return _COMPILED


def with_formulas(fn, jit):
    """A copy of ``fn`` that calls the compiled formulas (:func:`compiled`) by their names,
    named with :func:`source_hash` so that a cached compilation of it follows this module."""
    scope = {**fn.__globals__, **compiled(jit)}
    copy = types.FunctionType(fn.__code__, scope, fn.__name__, fn.__defaults__, fn.__closure__)
    copy.__qualname__ = f"{fn.__qualname__}_{source_hash()}"
    copy.__module__ = fn.__module__
    copy.__doc__ = fn.__doc__
    return copy

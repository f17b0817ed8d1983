"""Linearization of a Drake Diagram about an operating point and its frequency response.

:func:`linearize_diagram` returns ``x' = A dx + B du``, ``y = C dx + D du`` of any Diagram
about the state and input in a context, for one input port and any output ports of its
subsystems, by central differences of ``Diagram.EvalTimeDerivatives`` and of the output
ports. Drake's own ``pydrake.systems.primitives.Linearize`` (and
``FirstOrderTaylorApproximation``) differentiate by automatic differentiation and need every
subsystem converted to ``AutoDiffXd``; the package's Python ``LeafSystem`` s (contacts, modal
bridge, linear vehicle) are double-only, so ``Linearize`` of a coupled Diagram raises
(``... does not support scalar conversion``): the central differences here are what
``Linearize`` would give, to the truncation error ``O(h^2)`` of the step (zero for the
linear parts; about ``1e-9`` relative for a Hertz contact at the default step, measured in
``tests/vbi/frequency/test_frequency_linearize.py``). A MultibodyPlant alone is linearized by
``Linearize`` in :func:`vehicles.modes.linearize`.

:func:`frequency_response` evaluates ``H(f) = C (i w I - A)^{-1} B + D`` at many frequencies
through the complex Schur form of ``A`` (valid for a defective ``A``).

References
----------
.. [D] Drake ``systems::Linearize``
   (https://drake.mit.edu/doxygen_cxx/group__primitive__systems.html).
.. [F] B. Fornberg, Generation of finite difference formulas on arbitrarily spaced grids, Math.
   Comp. 51 (1988): central difference, truncation ``f''' h^2 / 6``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from numpy.typing import ArrayLike, NDArray

__all__ = ["OutputSelection", "StateSpace", "frequency_response", "linearize_diagram"]

_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class OutputSelection:
    """Elements of one output port of a subsystem of the Diagram.

    Attributes
    ----------
    system : System
        The subsystem owning the port.
    port : OutputPort
        Its (vector-valued) output port.
    indices : tuple of int
        The elements taken, in order.
    """

    system: object
    port: object
    indices: tuple[int, ...]


@dataclass(frozen=True)
class StateSpace:
    """``dx' = A dx + B du``, ``dy = C dx + D du`` about ``(x0, u0)`` with ``y0 = y(x0, u0)``.

    Attributes
    ----------
    a, b, c, d : ndarray
        ``(n, n)``, ``(n, m)``, ``(p, n)``, ``(p, m)``.
    x0, u0, y0 : ndarray
        Operating point: state, input, outputs.
    xdot0 : ndarray
        ``x'`` at the operating point (zero at an equilibrium).
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    x0: np.ndarray
    u0: np.ndarray
    y0: np.ndarray
    xdot0: np.ndarray


def _outputs(root, outputs: list[OutputSelection]) -> np.ndarray:
    parts = [
        np.asarray(o.port.Eval(o.system.GetMyContextFromRoot(root)), dtype=float)[list(o.indices)]
        for o in outputs
    ]
    return np.concatenate(parts) if parts else np.zeros(0)


def linearize_diagram(
    diagram,
    context,
    *,
    input_port=None,
    outputs: list[OutputSelection] | None = None,
    step: float = 1e-7,
) -> StateSpace:
    """Central-difference linearization of ``diagram`` about the state and input in ``context``.

    Parameters
    ----------
    diagram : Diagram
        A Diagram with continuous state only.
    context : Context
        Its root context: the operating point (``input_port`` must hold a fixed value). Left
        at the operating point on return.
    input_port : InputPort, optional
        The Diagram input port of ``u`` (``None``: no input, ``B`` and ``D`` empty).
    outputs : list of OutputSelection, optional
        Output elements ``y`` (``None``: none).
    step : float
        Step ``h_j = step * max(1, |z_j|)`` of each state and input element ``z_j`` [SI].

    Returns
    -------
    StateSpace

    Raises
    ------
    ValueError
        A Diagram with discrete or abstract state, a bad ``step``, or a value that is not
        finite at the operating point or at a perturbed point (named by its index).
    """
    if not (math.isfinite(step) and 0.0 < step < 1e-2):
        raise ValueError(f"step must be in (0, 1e-2); got {step!r}")
    if context.num_discrete_state_groups() or context.num_abstract_states():
        raise ValueError("linearize_diagram needs a Diagram with continuous state only")
    outputs = list(outputs or [])
    state = context.get_mutable_continuous_state_vector()
    x0 = state.CopyToVector()
    u0 = np.zeros(0)
    if input_port is not None:
        u0 = np.asarray(input_port.Eval(context), dtype=float).copy()
    n, m = x0.size, u0.size

    def evaluate(x: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        context.SetContinuousState(x)
        if input_port is not None:
            input_port.FixValue(context, u)
        xdot = diagram.EvalTimeDerivatives(context).CopyToVector()
        return xdot, _outputs(context, outputs)

    xdot0, y0 = evaluate(x0, u0)
    if not (np.all(np.isfinite(xdot0)) and np.all(np.isfinite(y0))):
        raise ValueError("the derivatives or outputs are not finite at the operating point")
    p = y0.size
    jac_f = np.zeros((n, n + m))
    jac_g = np.zeros((p, n + m))
    z0 = np.concatenate([x0, u0])
    for j in range(n + m):
        h = step * max(1.0, abs(z0[j]))
        zp, zm = z0.copy(), z0.copy()
        zp[j] += h
        zm[j] -= h
        fp, gp = evaluate(zp[:n], zp[n:])
        fm, gm = evaluate(zm[:n], zm[n:])
        jac_f[:, j] = (fp - fm) / (2.0 * h)
        jac_g[:, j] = (gp - gm) / (2.0 * h)
    evaluate(x0, u0)
    if not (np.all(np.isfinite(jac_f)) and np.all(np.isfinite(jac_g))):
        bad = int(np.flatnonzero(~np.isfinite(np.vstack([jac_f, jac_g])).all(axis=0))[0])
        raise ValueError(f"the Jacobian is not finite in column {bad} (state or input element)")
    return StateSpace(
        a=jac_f[:, :n],
        b=jac_f[:, n:],
        c=jac_g[:, :n],
        d=jac_g[:, n:],
        x0=x0,
        u0=u0,
        y0=y0,
        xdot0=xdot0,
    )


def frequency_response(
    a: ArrayLike,
    b: ArrayLike,
    c: ArrayLike,
    d: ArrayLike,
    f_hz: ArrayLike,
) -> NDArray[np.complex128]:
    """``H(f) = C (i 2 pi f I - A)^{-1} B + D`` at every frequency.

    Through the complex Schur form ``A = U T U^H`` (``T`` upper triangular; backward stable,
    and valid for a defective ``A``, e.g. the critically damped travel servo of a multibody
    vehicle or repeated rigid-body eigenvalues): ``H = (C U) (s I - T)^{-1} (U^H B) + D``, one
    triangular substitution per frequency, all frequencies at once, on the smaller side
    (``min(p, m)`` right-hand sides): ``O(n^3)`` once, then ``O(n_f n^2 min(p, m))``.

    Parameters
    ----------
    a, b, c, d : array_like
        State-space matrices ``(n, n)``, ``(n, m)``, ``(p, n)``, ``(p, m)``.
    f_hz : array_like (n_f,)
        Frequencies [Hz], finite and ``>= 0``.

    Returns
    -------
    ndarray (n_f, p, m), complex
        Output ``y_o`` per unit harmonic input ``u_j = exp(i 2 pi f t)``.
    """
    a = np.asarray(a, dtype=float)
    b, c, d = (np.atleast_2d(np.asarray(z, dtype=float)) for z in (b, c, d))
    f = np.asarray(f_hz, dtype=float)
    if f.ndim != 1 or not np.all(np.isfinite(f)) or np.any(f < 0.0):
        raise ValueError("f_hz must be a 1-D array of finite frequencies >= 0 Hz")
    n = a.shape[0]
    consistent = a.shape == (n, n) and b.shape[0] == n and c.shape[1] == n
    if not consistent or d.shape != (c.shape[0], b.shape[1]):
        raise ValueError(f"inconsistent shapes: A {a.shape}, B {b.shape}, C {c.shape}, D {d.shape}")
    s = 1j * _TWO_PI * f
    if n == 0:
        return np.broadcast_to(d.astype(complex), (f.size, *d.shape)).copy()
    t, u = sla.schur(a, output="complex")
    cu, ub = c @ u, u.conj().T @ b
    diag = s[:, None] - np.diag(t)[None, :]  # (n_f, n)
    p, m = c.shape[0], b.shape[1]
    if p <= m:  # Y (s I - T) = C U, column by column
        y = np.zeros((f.size, p, n), dtype=complex)
        for k in range(n):
            acc = cu[None, :, k] + np.einsum("fpj,j->fp", y[:, :, :k], t[:k, k])
            y[:, :, k] = acc / diag[:, None, k]
        return y @ ub + d[None]
    x = np.zeros((f.size, n, m), dtype=complex)  # (s I - T) X = U^H B, row by row upwards
    for k in range(n - 1, -1, -1):
        acc = ub[None, k, :] + np.einsum("j,fjm->fm", t[k, k + 1 :], x[:, k + 1 :, :])
        x[:, k, :] = acc / diag[:, k, None]
    return cu @ x + d[None]

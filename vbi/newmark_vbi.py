"""Newmark integration of the vertical VBI, with the wheel-rail forces iterated within a step.

Seed 004's scheme (sec. 3.2, eqs 33-35 and Figure 7) on the equations of
:class:`~vbi.systems.vertical_vbi.VerticalVbi` (a linear vehicle, its contacts and a modal
bridge or track). Every coordinate ``x`` (vehicle DOF or mode) obeys

    x'' = A = -Kt x - Ct x' + f0 + G(t) F,
    Kt = diag(M^-1 K, omega_n^2),  Ct = diag(M^-1 C, 2 zeta_n omega_n),
    G(t) = [M^-1 T^T; -phi(s(t))^T / m_n],  f0 = -g r (gravity on the vehicle),

and Newmark's rule (eqs 34-35) with parameters ``gamma``, ``beta``

    x_1 = x_0 + h x'_0 + h^2 ((1/2 - beta) A_0 + beta A_1),
    x'_1 = x'_0 + h ((1 - gamma) A_0 + gamma A_1).

The linear part is implicit: with the predictors ``x~``, ``x'~`` (the terms in step-0
quantities), ``S A_1 = -Kt x~ - Ct x'~ + f0 + G_1 F_1``, ``S = I + beta h^2 Kt + gamma h Ct``
(block diagonal: the vehicle's n x n block, the modes' scalars), so ``A_1 = A_free + S^-1 G_1
F_1`` and the contact deflections and rates at the step's end are affine in the contact
forces: ``(d, d') = c + J F_1``. The forces must satisfy the contact law ``F_1 = law(d, d')``
(Hertz with loss of contact, seed 004 eq 1): the paper iterates them within the step from the
previous forces (``F_0``, Figure 7); here the same fixed point is found by Newton's method on
the ``nc`` forces (the law's derivatives by central differences), which converges in a few
iterations at steps where the paper's plain iteration (contraction ``k_H beta h^2 / m``)
would not. Average acceleration (``gamma = 1/2``, ``beta = 1/4``) is unconditionally stable
and second-order accurate (Newmark 1959; Chopra, *Dynamics of Structures*, sec. 5.4-5.5);
``gamma >= 1/2`` and ``beta >= (gamma + 1/2)^2 / 4`` keep it unconditionally stable
(:func:`vbi.integrators.check_newmark`).

References
----------
.. [1] N. M. Newmark, "A method of computation for structural dynamics", J. Eng. Mech. Div.
   ASCE 85(EM3), 1959, 67-94.
.. [2] Seed 004, sec. 3.2, eqs 33-35, Figure 7.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from vbi.contact.radial import force_function
from vbi.integrators import check_newmark

__all__ = ["ContactIterationError", "NewmarkStepper"]

#: Newton iterations allowed per step for the contact forces
MAX_ITERATIONS = 50


class ContactIterationError(ValueError):
    """The contact forces of a Newmark step did not converge (the message names the time,
    the residual and the step to shorten)."""


#: steps per block of precomputed mode shapes and irregularities
BLOCK_STEPS = 256


class NewmarkStepper:
    """Newmark's method on a :class:`~vbi.systems.vertical_vbi.VerticalVbi` (module
    docstring), with the interface of :class:`~vbi.exponential.ExponentialStepper`.

    Parameters
    ----------
    base : ExponentialStepper
        The exponential stepper of the same system: its state layout (``n``, ``nc``, ``dim``,
        modal ``omega``, ``zeta``, gravity) and its track blocks (``_block``) are shared.
    gamma, beta : float
        Newmark's parameters (default average acceleration).
    """

    def __init__(self, base, *, gamma: float = 0.5, beta: float = 0.25) -> None:
        check_newmark(gamma, beta)
        self._base = base
        system = self.system = base.system
        self.n, self.nc, self.dim = base.n, base.nc, base.dim
        self._omega, self._zeta, self._gravity = base._omega, base._zeta, base._gravity
        self._block = base._block
        self.gamma, self.beta = float(gamma), float(beta)
        self.stages = 0  # contact-law evaluations, counted by advance
        n = self.n
        self._kv = system._minv_kc[:, :n]  # M^-1 K
        self._cv = system._minv_kc[:, n:]  # M^-1 C
        self._minv_tt = system._minv_tt

    def advance(
        self,
        t0: float,
        x0: np.ndarray,
        n_samples: int,
        steps_per_sample: int,
        h: float,
        on_sample: Callable[[float, np.ndarray], None] | None = None,
    ) -> np.ndarray:
        """As :meth:`ExponentialStepper.advance` (states at the sample times).

        Raises
        ------
        ContactIterationError
            The contact forces of a step did not converge (names the time and the step).
        """
        n, nc, dim = self.n, self.nc, self.dim
        g, b = self.gamma, self.beta
        om, ze = self._omega[n:], self._zeta[n:]
        kq, cq = om**2, 2.0 * ze * om
        s_modal = 1.0 + b * h * h * kq + g * h * cq
        s_vehicle = np.eye(n) + b * h * h * self._kv + g * h * self._cv
        sv_inv = np.linalg.inv(s_vehicle)
        bv = sv_inv @ self._minv_tt  # vehicle rows of S^-1 G (constant)
        force_of = force_function(self.system.law)
        gravity = self._gravity
        evaluations = 0

        def linear(x: np.ndarray, v: np.ndarray) -> np.ndarray:
            """``-Kt x - Ct x' + f0`` (D,)."""
            out = np.empty(dim)
            out[:n] = gravity - self._kv @ x[:n] - self._cv @ v[:n]
            out[n:] = -kq * x[n:] - cq * v[n:]
            return out

        kin0, track0, load0 = self._block(np.array([t0]))
        x = np.array(x0, dtype=float)
        dv = kin0[0] @ x + track0[0]
        force = force_of(dv[:nc], dv[nc:])
        acc = linear(x[:dim], x[dim:]) + load0[0] @ force
        out = np.empty((n_samples + 1, x0.size))
        out[0] = x
        total = n_samples * steps_per_sample
        done = 0
        eps_d, eps_v = 1e-10, 1e-7  # central-difference steps [m], [m/s]
        while done < total:
            steps = min(BLOCK_STEPS, total - done)
            times = t0 + (done + 1 + np.arange(steps)) * h
            kin, track, load = self._block(times)
            for k in range(steps):
                pos, vel = x[:dim], x[dim:]
                pos_p = pos + h * vel + h * h * (0.5 - b) * acc
                vel_p = vel + h * (1.0 - g) * acc
                rhs = linear(pos_p, vel_p)
                a_free = np.empty(dim)
                a_free[:n] = sv_inv @ rhs[:n]
                a_free[n:] = rhs[n:] / s_modal
                gain = np.empty((dim, nc))  # S^-1 G
                gain[:n] = bv
                gain[n:] = load[k, n:] / s_modal[:, None]
                c = kin[k] @ np.concatenate([pos_p + b * h * h * a_free, vel_p + g * h * a_free])
                c += track[k]
                jac = kin[k] @ np.vstack([b * h * h * gain, g * h * gain])  # (2 nc, nc)
                for _ in range(MAX_ITERATIONS):
                    d = c + jac @ force
                    law = force_of(d[:nc], d[nc:])
                    gd = force_of(d[:nc] + eps_d, d[nc:]) - force_of(d[:nc] - eps_d, d[nc:])
                    gv = force_of(d[:nc], d[nc:] + eps_v) - force_of(d[:nc], d[nc:] - eps_v)
                    evaluations += 5
                    residual = force - law
                    if np.max(np.abs(residual)) <= 1e-12 * np.max(np.abs(law)) + 1e-9:
                        break
                    tangent = (gd / (2 * eps_d))[:, None] * jac[:nc] + (gv / (2 * eps_v))[
                        :, None
                    ] * jac[nc:]
                    force = force - np.linalg.solve(np.eye(nc) - tangent, residual)
                else:
                    t = t0 + (done + k + 1) * h
                    raise ContactIterationError(
                        f"newmark: the contact forces did not converge at t = {t:.6g} s in "
                        f"{MAX_ITERATIONS} iterations (residual {np.max(np.abs(residual)):.3g} N): "
                        f"take a smaller simulation.time_step_s than {h:g} s"
                    )
                force = law
                acc = a_free + gain @ force
                x = np.concatenate([pos_p + b * h * h * acc, vel_p + g * h * acc])
                step = done + k + 1
                if step % steps_per_sample == 0:
                    i = step // steps_per_sample
                    out[i] = x
                    if on_sample is not None:
                        on_sample(t0 + step * h, x)
            done += steps
        self.evaluations = evaluations
        return out

"""Exponential Runge-Kutta integration of the vertical VBI: bridge modes exact, vehicle explicit.

The coupled equations of :class:`~vbi.systems.vertical_vbi.VerticalVbi` are split per
coordinate into a linear part ``L`` and the rest ``N``::

    y = (x, x')  for every coordinate x (vehicle DOF u_i or bridge mode q_n)
    y' = L y + N(t, y),   L = [[0, 1], [-omega_n^2, -2 zeta_n omega_n]] per mode,
                          L = [[0, 1], [0, 0]] per vehicle DOF,
    N = (0, a(t, y)):     a = M^-1 (T^T F - K u - C u') - g r      (vehicle)
                          a = -phi_n(s)^T F / m_n                   (bridge)

The stiff part (a 100-mode beam reaches 41 kHz) is the uncoupled modal oscillators, which
``L`` integrates exactly; ``N`` (the vehicle and the contact forces) is smooth and slow
(vehicle modes of a few Hz, contacts up to about 200 Hz). Krogstad's fourth-order
exponential Runge-Kutta method [1]_ (tableau in [2]_, Sect. 2.3)::

    U_2 = e^{hL/2} y + h a_21 N_1,            a_21 = phi_1(hL/2) / 2
    U_3 = e^{hL/2} y + h (a_31 N_1 + a_32 N_2), a_31 = phi_1(hL/2)/2 - phi_2(hL/2),
                                               a_32 = phi_2(hL/2)
    U_4 = e^{hL} y + h (a_41 N_1 + a_43 N_3),  a_41 = phi_1(hL) - 2 phi_2(hL),
                                               a_43 = 2 phi_2(hL)
    y+  = e^{hL} y + h (b_1 N_1 + b_2 (N_2 + N_3) + b_4 N_4),
          b_1 = phi_1 - 3 phi_2 + 4 phi_3,  b_2 = 2 phi_2 - 4 phi_3,  b_4 = 4 phi_3 - phi_2

with ``phi_k(z) = sum_j z^j / (j + k)!`` (``phi_0 = exp``). For ``L = 0`` it is the classical
RK4. For a force independent of the state the update is the exact response of every mode
to the quadratic through the generalized forces at ``t``, ``t + h/2`` and ``t + h`` (the
weights ``b_i`` are the integrals of the Lagrange basis against ``e^{(h - tau) L}``): no
stability limit from the modes and no numerical damping of them, unlike ``radau3`` (L-stable,
it damps the modes it cannot resolve). The step is limited by the vehicle and the forcing:
the explicit part's stability (``h omega < 2.8`` for the vehicle-contact frequencies, e.g.
0.55 for the 10-DOF car's Hertz wheelsets at 0.5 ms) and the accuracy of the force
interpolation.

The ``phi_k`` of each 2x2 block come from one batched matrix exponential (Taylor series with
scaling and squaring) of the augmented matrix
``[[hL, I, 0, 0], [0, 0, I, 0], [0, 0, 0, I], [0, 0, 0, 0]]``, whose first block row is
``[e^{hL}, phi_1, phi_2, phi_3]`` ([2]_, eq. 2.11 and Sect. 6). Mode shapes and
irregularity depend on time only; they are evaluated for a block of steps at once.

References
----------
.. [1] S. Krogstad, Generalized integrating factor methods for stiff PDEs, J. Comput. Phys.
   203 (2005) 72-88.
.. [2] M. Hochbruck, A. Ostermann, Exponential integrators, Acta Numerica 19 (2010) 209-286.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from vbi.contact.radial import force_function
from vbi.newmark_vbi import NewmarkStepper
from vbi.systems.vertical_vbi import VerticalVbi

#: the integrators that step the fused system themselves (:func:`run_exponential`), by their
#: ``simulation.integrator`` name: this module's and Newmark's (:mod:`vbi.newmark_vbi`)
EXPONENTIAL_INTEGRATORS = ("exponential_rk4", "newmark")

#: steps per block of precomputed mode shapes and irregularities
BLOCK_STEPS = 256


def phi_functions(omega: np.ndarray, zeta: np.ndarray, tau: float) -> np.ndarray:
    """``e^{tau L}``, ``phi_1(tau L)``, ``phi_2(tau L)``, ``phi_3(tau L)`` of the blocks
    ``L = [[0, 1], [-omega^2, -2 zeta omega]]``.

    Parameters
    ----------
    omega : ndarray (D,)
        Circular frequencies [rad/s] (0 for a free coordinate, ``x'' = a``).
    zeta : ndarray (D,)
        Damping ratios [-].
    tau : float
        Time step [s].

    Returns
    -------
    ndarray (4, D, 2, 2)
        The four matrix functions of every block.
    """
    omega, zeta = np.asarray(omega, dtype=float), np.asarray(zeta, dtype=float)
    dim = omega.size
    # balanced blocks S^-1 L S, S = diag(1, omega): [[0, omega], [-omega, -2 zeta omega]]
    # (norm omega tau instead of omega^2 tau: fewer squarings, no loss of the small entries)
    scale = np.where(omega > 0.0, omega, 1.0)
    aug = np.zeros((dim, 8, 8))
    aug[:, 0, 1] = scale * tau
    aug[:, 1, 0] = -(omega**2 / scale) * tau
    aug[:, 1, 1] = -2.0 * zeta * omega * tau
    eye = np.arange(6)
    aug[:, eye, eye + 2] = 1.0
    top = _expm(aug)[:, :2, :]  # (D, 2, 8): [e^A, phi_1(A), phi_2(A), phi_3(A)]
    out = top.reshape(dim, 2, 4, 2).transpose(2, 0, 1, 3).copy()
    out[:, :, 0, 1] /= scale  # back to the unbalanced blocks: S f(A) S^-1
    out[:, :, 1, 0] *= scale
    return out


def _expm(a: np.ndarray) -> np.ndarray:
    """Matrix exponentials of a stack ``a`` (m, k, k): Taylor series of degree 18 on
    ``a / 2^s`` with ``||a / 2^s||_1 <= 1/2`` (truncation below ``0.5^19 / 19! = 2e-23``),
    then ``s`` squarings (numpy's batched matmul: no per-matrix Python loop)."""
    norm = np.abs(a).sum(axis=1).max() if a.size else 0.0
    s = max(0, int(np.ceil(np.log2(norm / 0.5)))) if norm > 0.5 else 0
    x = a / 2.0**s
    eye = np.broadcast_to(np.eye(a.shape[-1]), a.shape)
    out = eye + x / 18.0
    for j in range(17, 0, -1):
        out = eye + np.matmul(x, out) / j
    for _ in range(s):
        out = np.matmul(out, out)
    return out


@dataclass(frozen=True)
class KrogstadCoefficients:
    """The coefficients of one step ``h`` of Krogstad's method for blocks ``(omega, zeta)``.

    ``e_half``, ``e_full``: ``(2, 2, D)`` arrays, ``[:, j]`` the column ``j`` of ``e^{cL h}``
    for every block (rows: position, velocity). The others, ``(2, D)``: ``h`` times the
    second column of the matrix coefficient of the tableau (the explicit part acts on the
    velocity row only).
    """

    h: float
    e_half: np.ndarray
    e_full: np.ndarray
    a21: np.ndarray
    a31: np.ndarray
    a32: np.ndarray
    a41: np.ndarray
    a43: np.ndarray
    b1: np.ndarray
    b2: np.ndarray
    b4: np.ndarray

    @classmethod
    def of(cls, omega: np.ndarray, zeta: np.ndarray, h: float) -> KrogstadCoefficients:
        """Coefficients of step ``h`` [s]."""
        e2, p1h, p2h, _ = phi_functions(omega, zeta, 0.5 * h)
        e1, p1, p2, p3 = phi_functions(omega, zeta, h)

        def col(m: np.ndarray) -> np.ndarray:  # h x second column, rows (position, velocity)
            return np.ascontiguousarray(h * m[:, :, 1].T)

        def cols(m: np.ndarray) -> np.ndarray:  # (2 columns, 2 rows, D)
            return np.ascontiguousarray(m.transpose(2, 1, 0))

        return cls(
            h=float(h),
            e_half=cols(e2),
            e_full=cols(e1),
            a21=col(0.5 * p1h),
            a31=col(0.5 * p1h - p2h),
            a32=col(p2h),
            a41=col(p1 - 2.0 * p2),
            a43=col(2.0 * p2),
            b1=col(p1 - 3.0 * p2 + 4.0 * p3),
            b2=col(2.0 * p2 - 4.0 * p3),
            b4=col(4.0 * p3 - p2),
        )


class ExponentialStepper:
    """Krogstad's exponential RK4 on a :class:`VerticalVbi` (see the module docstring).

    The state is the system's own, ``x = [u, q, u', q']``, viewed as a (2, D) array of
    positions and velocities (``D = n + N``).

    Parameters
    ----------
    system : VerticalVbi
        The fused vehicle-contact-bridge system.
    speed_mps : float
        Forward speed [m/s].
    """

    stages = 4

    def __init__(self, system: VerticalVbi, speed_mps: float) -> None:
        self.system, self.v = system, float(speed_mps)
        n, nm, nc = system.n_dofs, system.n_modes, system.n_contacts
        self.n, self.nc, self.dim = n, nc, n + nm
        modal = system.modal_model
        self._omega = np.concatenate([np.zeros(n), modal.omegas])
        self._zeta = np.concatenate([np.zeros(n), modal.damping_ratios])
        dim = self.dim
        # vehicle accelerations from its own springs and dampers: -M^-1 [K, C] [u; u']
        self._vehicle_kc = np.zeros((n, 2 * dim))
        self._vehicle_kc[:, :n] = system._minv_kc[:, :n]
        self._vehicle_kc[:, dim : dim + n] = system._minv_kc[:, n:]
        self._gravity = system._gravity_acc
        self._coefficients: dict[float, KrogstadCoefficients] = {}

    def coefficients(self, h: float) -> KrogstadCoefficients:
        """The (cached) coefficients of step ``h`` [s]."""
        c = self._coefficients.get(h)
        if c is None:
            c = self._coefficients[h] = KrogstadCoefficients.of(self._omega, self._zeta, h)
        return c

    def _block(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per time: the map from the state to the contact deflections and rates (2 nc, 2 D),
        the irregularity terms (2 nc) and the map from the forces to the accelerations
        (D, nc)."""
        sys, n, nc, dim = self.system, self.n, self.nc, self.dim
        phi, conv, r, r_dot = sys.track_many(times, self.v)
        m = times.size
        kin = np.zeros((m, 2 * nc, 2 * dim))
        kin[:, :nc, :n] = -sys._t
        kin[:, :nc, n:dim] = phi
        kin[:, nc:, n:dim] = conv
        kin[:, nc:, dim : dim + n] = -sys._t
        kin[:, nc:, dim + n :] = phi
        track = np.concatenate([r, r_dot], axis=1)
        load = np.empty((m, dim, nc))
        load[:, :n, :] = sys._minv_tt
        load[:, n:, :] = -phi.transpose(0, 2, 1) * sys._inv_mass[None, :, None]
        return kin, track, load

    def _accelerations(
        self, kin: np.ndarray, track: np.ndarray, load: np.ndarray
    ) -> Callable[[np.ndarray, int], np.ndarray]:
        """``acc(x, j)``: the accelerations ``a`` (D,) of the explicit part at state ``x`` and
        block time ``j`` (the contact law evaluated on the deflections)."""
        force_of, nc, n = force_function(self.system.law), self.nc, self.n
        gravity, vehicle_kc = self._gravity, self._vehicle_kc

        def acc(x: np.ndarray, j: int) -> np.ndarray:
            dv = kin[j] @ x
            dv += track[j]
            a = load[j] @ force_of(dv[:nc], dv[nc:])
            a[:n] += gravity - vehicle_kc @ x
            return a

        def acc_contact_only(x: np.ndarray, j: int) -> np.ndarray:
            # a vehicle whose only springs are its contacts (the moving sprung mass)
            dv = kin[j] @ x
            dv += track[j]
            a = load[j] @ force_of(dv[:nc], dv[nc:])
            a[:n] += gravity
            return a

        return acc if np.any(vehicle_kc) else acc_contact_only

    def advance(
        self,
        t0: float,
        x0: np.ndarray,
        n_samples: int,
        steps_per_sample: int,
        h: float,
        on_sample: Callable[[float, np.ndarray], None] | None = None,
    ) -> np.ndarray:
        """Integrate from ``(t0, x0)`` and return the states at the ``n_samples + 1`` sample
        times ``t0 + i steps_per_sample h`` (the first is ``x0``).

        ``on_sample(t, x)`` is called at every sample (e.g. a divergence check).
        """
        c = self.coefficients(h)
        eh0, eh1 = c.e_half[0], c.e_half[1]
        e0, e1 = c.e_full[0], c.e_full[1]
        out = np.empty((n_samples + 1, x0.size))
        out[0] = x = np.array(x0, dtype=float)
        total = n_samples * steps_per_sample
        done = 0
        while done < total:
            steps = min(BLOCK_STEPS, total - done)
            times = t0 + (done + 0.5 * np.arange(2 * steps + 1)) * h
            acc = self._accelerations(*self._block(times))
            for k in range(steps):
                y = x.reshape(2, -1)
                a1 = acc(x, 2 * k)
                ey = eh0 * y[0] + eh1 * y[1]
                a2 = acc((ey + c.a21 * a1).reshape(-1), 2 * k + 1)
                a3 = acc((ey + c.a31 * a1 + c.a32 * a2).reshape(-1), 2 * k + 1)
                ey = e0 * y[0] + e1 * y[1]
                a4 = acc((ey + c.a41 * a1 + c.a43 * a3).reshape(-1), 2 * k + 2)
                x = (ey + c.b1 * a1 + c.b2 * (a2 + a3) + c.b4 * a4).reshape(-1)
                step = done + k + 1
                if step % steps_per_sample == 0:
                    i = step // steps_per_sample
                    out[i] = x
                    if on_sample is not None:
                        on_sample(t0 + step * h, x)
            done += steps
        return out


def sample_grid(
    t0: float, duration_s: float, output_rate_hz: float, time_step_s: float
) -> tuple[float, int, float, int]:
    """The output period [s], the steps per sample, the step [s] (``time_step_s`` shortened
    so that whole steps fill one period) and the number of samples after ``t0`` up to
    ``duration_s``: the samples :func:`vbi.simulate.run` logs with a Drake integrator."""
    period = 1.0 / output_rate_hz
    per_sample = max(1, int(np.ceil(period / time_step_s - 1e-9)))
    n_samples = int(np.floor((duration_s - t0) / period + 1e-9))
    return period, per_sample, period / per_sample, n_samples


@dataclass
class ExponentialRun:
    """What :func:`run_exponential` returns."""

    logs: dict[str, tuple[np.ndarray, np.ndarray]]  #: logged key -> (times, values (m, cols))
    steps: int
    derivative_evaluations: int
    time_step_s: float  #: the step taken (the scenario's, shortened to divide the output period)


def run_exponential(
    model,
    context,
    *,
    time_step_s: float,
    output_rate_hz: float,
    duration_s: float,
    on_sample: Callable[[float, np.ndarray], None] | None = None,
) -> ExponentialRun:
    """Integrate a :class:`~vbi.diagram.CoupledModel` of a linear kind from the state in
    ``context`` with :class:`ExponentialStepper` and evaluate its logged outputs.

    The step is ``time_step_s``, shortened if needed so that a whole number of steps fills
    one output period; the outputs are logged at the multiples of the output period up to
    ``duration_s`` (the samples :func:`vbi.simulate.run` logs with a Drake integrator),
    evaluated for all samples at once (:meth:`VerticalVbi.output_values`). On return
    ``context`` holds the time and state of the last sample.

    Raises
    ------
    ValueError
        The model is not one fused :class:`VerticalVbi` (a linear vehicle kind).
    """
    system = model.bridge
    if not isinstance(system, VerticalVbi):
        raise ValueError(
            f"simulation.integrator = {model.scenario.simulation.integrator!r} integrates a "
            f"linear vehicle on a "
            f"vertical bridge (vehicle.kind = 'linear', 'sprung_mass', ...); this model's "
            f"vehicle is {type(model.vehicle).__name__}: use a Drake integrator"
        )
    t0 = context.get_time()
    period, per_sample, h, n_samples = sample_grid(t0, duration_s, output_rate_hz, time_step_s)
    sub = system.GetMyMutableContextFromRoot(context)
    v = system.speed(sub)
    sim = model.scenario.simulation
    stepper = ExponentialStepper(system, v)
    if sim.integrator == "newmark":
        stepper = NewmarkStepper(stepper, gamma=sim.newmark_gamma, beta=sim.newmark_beta)
    x0 = sub.get_continuous_state_vector().CopyToVector()
    states = stepper.advance(t0, x0, n_samples, per_sample, h, on_sample)
    times = t0 + np.arange(n_samples + 1) * period
    values: dict[str, list[np.ndarray]] = {}
    chunk = 2048
    for i in range(0, times.size, chunk):
        part = system.output_values(times[i : i + chunk], states[i : i + chunk], v)
        for name, val in part.items():
            values.setdefault(name, []).append(val)
    logs = {}
    for key, item in model.logged.items():
        if item.port.get_system() is not system:
            raise ValueError(f"logged output {key!r} is not a port of the fused system")
        logs[key] = (times, np.concatenate(values[item.port.get_name()], axis=0))
    context.SetTime(float(times[-1]))
    sub.get_mutable_continuous_state_vector().SetFromVector(states[-1])
    steps = n_samples * per_sample
    evaluations = getattr(stepper, "evaluations", stepper.stages * steps)
    return ExponentialRun(logs, steps, evaluations, h)

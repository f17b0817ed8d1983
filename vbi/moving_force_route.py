"""Moving forces on a modal bridge, integrated exactly: the modal response to time-only loads.

For ``vehicle.kind = "moving_force"`` the deck forces do not depend on the state: each mode is
a damped oscillator driven by a known function of time,

    q_n'' + 2 zeta_n omega_n q_n' + omega_n^2 q_n = a_n(t),
    a_n(t) = sum_i phi_n(s_i(t)) F_i / m_n,

(:class:`~vbi.systems.modal_bridge.ModalBridge`, with the spread shapes where the track spreads
the load). Over a step ``h`` the update

    y+ = e^{hL} y + h (b_1 a(t) + 2 b_2 a(t + h/2) + b_4 a(t + h))

(``y = (q_n, q_n')``, the weights of Krogstad's exponential RK4,
:class:`vbi.exponential.KrogstadCoefficients`) is the exact response of every mode to the
quadratic through ``a`` at the three times ([1]_, Sect. 2.3): no stability limit and no
numerical damping for any mode, and an error set only by how well a quadratic follows
``a_n(t)`` over a step (fourth order in ``h``). Where a load crosses a support within a step
(a span end or the bridge end, where ``phi_n'`` jumps and ``a_n`` has a kink) the step is cut
at the crossing and the two parts are composed (``e^{hL} = e^{h_2 L} e^{h_1 L}``), so the
kink costs no order. The forcing of a whole block of steps is evaluated at once
and the recurrence is a few array operations per step, so a passage of an eight-axle train over
18 modes at 1/1024 s takes a fraction of a second instead of a Drake integration of the
Diagram's Python systems.

The outputs the Diagram logs (sensor displacements, strains with the static correction, the
contact points and forces) are evaluated for all samples at once
(:meth:`~vbi.systems.modal_bridge.ModalBridge.output_values`).

References
----------
.. [1] S. Krogstad, Generalized integrating factor methods for stiff PDEs, J. Comput. Phys.
   203 (2005) 72-88.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from bridges.modal_model import ModalModel, SineModeShapes
from vbi.exponential import BLOCK_STEPS, ExponentialRun, KrogstadCoefficients, sample_grid
from vbi.systems.modal_bridge import ModalBridge
from vbi.systems.moving_loads import MovingLoads


class PrescribedForceStepper:
    """The exact modal response of a vertical :class:`ModalBridge` to :class:`MovingLoads`.

    Parameters
    ----------
    bridge : ModalBridge
        A vertical-only modal bridge.
    loads : MovingLoads
        The moving forces (positions and loads as functions of time).
    """

    stages = 3  #: forcing evaluations per step (t, t + h/2, t + h; the ends are shared)

    def __init__(self, bridge: ModalBridge, loads: MovingLoads) -> None:
        self.bridge, self.loads = bridge, loads
        self._omega = bridge.model.omegas
        self._zeta = bridge.model.damping_ratios
        self._force = -loads.loads  # upward on the deck
        self.kinks_m = support_positions(bridge.model)

    def crossing_times(self, t0: float, t1: float) -> np.ndarray:
        """The times in ``(t0, t1)`` [s] at which a load crosses a support (sorted)."""
        s0, rate = self.loads.points(np.array([0.0]))
        if rate[0, 0] == 0.0:
            return np.zeros(0)
        times = ((self.kinks_m[None, :] - s0[0][:, None]) / rate[0][:, None]).reshape(-1)
        return np.unique(times[(times > t0) & (times < t1)])

    def _cut_drive(self, t: float, h: float, cuts: np.ndarray) -> np.ndarray:
        """The forced part (2, N) of the step ``[t, t + h]`` cut at the times ``cuts``."""
        edges = np.concatenate([[t], cuts, [t + h]])
        drive = np.zeros((2, self._omega.size))
        for a, b in zip(edges[:-1], edges[1:], strict=True):
            c = KrogstadCoefficients.of(self._omega, self._zeta, b - a)
            f = self.forcing(np.array([a, 0.5 * (a + b), b]))[3]
            drive = c.e_full[0] * drive[0] + c.e_full[1] * drive[1]
            drive += c.b1 * f[0] + 2.0 * c.b2 * f[1] + c.b4 * f[2]
        return drive

    def forcing(self, times: np.ndarray) -> tuple[np.ndarray, ...]:
        """At ``times`` [s] (m,): contact positions and rates (m, nc), upward forces (m, nc)
        and the modal accelerations of the forces (m, N)."""
        s, s_dot = self.loads.points(times)
        force = np.broadcast_to(self._force, s.shape)
        phi = self.bridge.shapes_many(s, s_dot)[0]
        return s, s_dot, force, self.bridge.modal_load(force, phi)

    def advance(
        self,
        t0: float,
        x0: np.ndarray,
        n_samples: int,
        steps_per_sample: int,
        h: float,
        on_sample: Callable[[float, np.ndarray], None] | None = None,
    ) -> np.ndarray:
        """The states ``[q, q']`` (n_samples + 1, 2 N) at ``t0 + i steps_per_sample h`` from
        ``x0`` at ``t0`` (the first row is ``x0``); ``on_sample(t, x)`` at every sample."""
        c = KrogstadCoefficients.of(self._omega, self._zeta, h)
        e0, e1 = c.e_full[0], c.e_full[1]
        w_end, w_mid, w_next = c.b1, 2.0 * c.b2, c.b4
        out = np.empty((n_samples + 1, np.size(x0)))
        out[0] = np.asarray(x0, dtype=float)
        y = out[0].reshape(2, -1).copy()
        total, done = n_samples * steps_per_sample, 0
        while done < total:
            steps = min(BLOCK_STEPS, total - done)
            times = t0 + (done + 0.5 * np.arange(2 * steps + 1)) * h
            a = self.forcing(times)[3]
            # the forced part of every step at once: (steps, 2, N)
            drive = (
                w_end[None] * a[0:-1:2, None, :]
                + w_mid[None] * a[1::2, None, :]
                + w_next[None] * a[2::2, None, :]
            )
            t_block = t0 + done * h
            cuts = self.crossing_times(t_block, t_block + steps * h)
            step_of = np.floor((cuts - t_block) / h).astype(int)
            # a crossing within 1e-9 of a step's end is at the end: no cut
            inside = (cuts - (t_block + step_of * h) > 1e-9 * h) & (
                t_block + (step_of + 1) * h - cuts > 1e-9 * h
            )
            for k in np.unique(step_of[inside]):
                t_k = t_block + k * h
                drive[k] = self._cut_drive(t_k, h, cuts[inside & (step_of == k)])
            for k in range(steps):
                y = e0 * y[0] + e1 * y[1] + drive[k]
                step = done + k + 1
                if step % steps_per_sample == 0:
                    x = out[step // steps_per_sample] = y.reshape(-1)
                    if on_sample is not None:
                        on_sample(t0 + step * h, x)
            done += steps
        return out


def support_positions(model: ModalModel) -> np.ndarray:
    """Arc lengths [m] where the vertical shapes may have a kink: the bridge ends and, for the
    sine modes of simply supported spans, every span end (a continuous line's interior supports
    keep ``phi`` and ``phi'`` continuous)."""
    points = [0.0, float(model.length_m)]
    shapes = model.vertical
    if isinstance(shapes, SineModeShapes):
        points += [*shapes.span_start_m, *(shapes.span_start_m + shapes.span_length_m)]
    return np.unique(np.asarray(points, dtype=float))


def is_moving_force_model(model) -> bool:
    """Whether ``model`` (a :class:`~vbi.diagram.CoupledModel`) is moving forces on a
    vertical modal bridge, the model :func:`run_moving_force` integrates."""
    bridge = model.bridge
    return (
        isinstance(model.vehicle, MovingLoads)
        and isinstance(bridge, ModalBridge)
        and bridge.directions == ("vertical",)
    )


def run_moving_force(
    model,
    context,
    *,
    time_step_s: float,
    output_rate_hz: float,
    duration_s: float,
    on_sample: Callable[[float, np.ndarray], None] | None = None,
) -> ExponentialRun:
    """Integrate a moving-force :class:`~vbi.diagram.CoupledModel` with
    :class:`PrescribedForceStepper` from the state in ``context`` and evaluate its logged
    outputs at the multiples of the output period up to ``duration_s`` [s].

    The step is ``time_step_s`` [s], shortened if needed so that a whole number of steps
    fills one output period (as :func:`vbi.exponential.run_exponential`). On return
    ``context`` holds the time and state of the last sample.

    Raises
    ------
    ValueError
        The model is not moving forces on a vertical modal bridge.
    """
    if not is_moving_force_model(model):
        raise ValueError(
            "run_moving_force integrates vehicle.kind = 'moving_force' on a vertical modal bridge"
        )
    bridge, loads = model.bridge, model.vehicle
    t0 = context.get_time()
    period, per_sample, h, n_samples = sample_grid(t0, duration_s, output_rate_hz, time_step_s)
    sub = bridge.GetMyMutableContextFromRoot(context)
    x0 = sub.get_continuous_state_vector().CopyToVector()
    stepper = PrescribedForceStepper(bridge, loads)
    states = stepper.advance(t0, x0, n_samples, per_sample, h, on_sample)
    times = t0 + np.arange(n_samples + 1) * period
    s, s_dot, force, _ = stepper.forcing(times)
    n = bridge.n_modes
    values = bridge.output_values(states[:, :n], states[:, n:], s, s_dot, force)
    vehicle_values = {
        "contact_points": np.concatenate([s, s_dot], axis=1),
        "deck_forces": np.asarray(force),
    }
    logs = {}
    for key, item in model.logged.items():
        port, system = item.port, item.port.get_system()
        source = values if system is bridge else vehicle_values if system is loads else {}
        if port.get_name() not in source:
            raise ValueError(f"logged output {key!r} ({port.get_name()}) has no exact route")
        logs[key] = (times, source[port.get_name()])
    context.SetTime(float(times[-1]))
    sub.get_mutable_continuous_state_vector().SetFromVector(states[-1])
    steps = n_samples * per_sample
    return ExponentialRun(logs, steps, 2 * steps + 1, h)

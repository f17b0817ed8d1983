"""Simulation: static equilibrium, steady motion, Drake integrators, logging, divergence checks,
results.

References
----------
.. [1] Drake ``IntegratorBase`` and ``ResetIntegratorFromFlags``
   (https://drake.mit.edu/doxygen_cxx/group__integrators.html).
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
import pandas as pd
from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
from pydrake.systems.framework import EventStatus

from vbi.diagram import CoupledModel, build_coupled_model
from vbi.equilibrium import StaticEquilibriumError, solve_static_equilibrium, solve_steady_motion
from vbi.exponential import EXPONENTIAL_INTEGRATORS, run_exponential
from vbi.integrators import ERROR_CONTROLLED, INTEGRATOR_ORDER
from vbi.moving_force_route import is_moving_force_model, run_moving_force
from vbi.results import Result, summarize
from vbi.run_warnings import run_warnings
from vbi.scenario import Scenario
from vbi.sensor_effects import apply_sensor_effects
from vbi.state_info import describe_state
from vbi.validation import RunPlan, check_runnable

__all__ = [
    "INTEGRATOR_ORDER",
    "SimulationDiverged",
    "StaticEquilibriumError",
    "run",
    "simulate",
    "solve_static_equilibrium",
    "solve_steady_motion",
    "static_equilibrium",
]


class SimulationDiverged(RuntimeError):
    """The integration produced a non-finite or runaway state.

    Attributes
    ----------
    time_s : float
        Simulation time at which the divergence was detected [s].
    quantity : str
        Name of the offending state variable (or the failing computation).
    value : float
        Its value.
    description : str
        The physical quantity (:func:`vbi.state_info.describe_state`): the bridge mode with
        its number and frequency, or the vehicle body and direction; ``""`` if unknown.
    mode, frequency_hz, body, direction
        The same, as data (``None`` where they do not apply).
    """

    def __init__(
        self, time_s: float, quantity: str, value: float, detail: str = "", *, state=None
    ) -> None:
        self.time_s, self.quantity, self.value = time_s, quantity, value
        self.description = state.description if state is not None else ""
        self.mode = state.mode if state is not None else None
        self.frequency_hz = state.frequency_hz if state is not None else None
        self.body = state.body if state is not None else None
        self.direction = state.direction if state is not None else None
        msg = f"simulation diverged at t = {time_s:.6g} s: {quantity} = {value:.6g}"
        if self.description and self.description != quantity:
            msg += f", the {self.description}"
        super().__init__(msg + (f" ({detail})" if detail else ""))


def static_equilibrium(
    model: CoupledModel, context, *, tolerance: float = 1e-9, max_iterations: int = 30
) -> int:
    """Set the generalized positions in ``context`` to the static equilibrium under gravity.

    :func:`solve_static_equilibrium` on ``model.diagram`` with the model's vehicle motion
    (speed set to zero meanwhile, its own Newton start) and gravity.
    """
    return solve_static_equilibrium(
        model.diagram, context, motion=model.motion,
        gravity_mps2=model.scenario.simulation.gravity_mps2, tolerance=tolerance,
        max_iterations=max_iterations,
    )  # fmt: skip


def _diverged(model: CoupledModel, t: float, x: np.ndarray, limit: float) -> SimulationDiverged:
    """The divergence of the first state of ``x`` that is not finite or above ``limit``."""
    names = model.state_names()
    bad = int(np.flatnonzero(~np.isfinite(x) | (np.abs(x) > limit))[0])
    name = names[bad] if bad < len(names) else f"state[{bad}]"
    return SimulationDiverged(
        t, name, float(x[bad]),
        f"|state| above simulation.divergence_limit = {limit:g}, or not finite",
        state=describe_state(model, name),
    )  # fmt: skip


class _Monitor:
    """The Drake simulator's monitor: reports each step to ``progress`` and fails the step on
    a non-finite or runaway state, keeping the :class:`SimulationDiverged` it found in
    :attr:`diverged` (Drake passes only a message string through its exception)."""

    def __init__(
        self, model: CoupledModel, limit: float, progress: Callable[[float], None] | None
    ) -> None:
        self._model, self._limit, self._progress = model, limit, progress
        self.diverged: SimulationDiverged | None = None

    def __call__(self, context):
        if self._progress is not None:
            self._progress(context.get_time())
        x = context.get_continuous_state_vector().CopyToVector()
        if np.all(np.isfinite(x)) and (x.size == 0 or np.max(np.abs(x)) <= self._limit):
            return EventStatus.Succeeded()
        self.diverged = _diverged(self._model, context.get_time(), x, self._limit)
        return EventStatus.Failed(self._model.diagram, str(self.diverged))

    def failure(self, exc: RuntimeError, context) -> SimulationDiverged:
        """The typed divergence behind a simulator's ``exc`` (the integrator's own failure,
        named ``"integrator"``, when the monitor found none)."""
        if self.diverged is not None:
            return self.diverged
        return SimulationDiverged(context.get_time(), "integrator", float("nan"), str(exc).strip())


def _state_check(model: CoupledModel, limit: float):
    """``check(t, x)`` raising :class:`SimulationDiverged` on a NaN or ``|x| > limit``
    (the test of :class:`_Monitor` for the integrators of :mod:`vbi.exponential`)."""

    def check(t: float, x: np.ndarray) -> None:
        if np.abs(x).max() <= limit:  # False for a NaN
            return
        raise _diverged(model, t, x, limit)

    return check


def simulate(
    *,
    scenario: Scenario | RunPlan,
    integrator: str | None = None,
    time_step_s: float | None = None,
    fixed_step: bool | None = None,
    accuracy: float | None = None,
    output_rate_hz: float | None = None,
    duration_s: float | None = None,
    progress: Callable[[float], None] | None = None,
) -> Result:
    """Simulate ``scenario`` from static equilibrium and return the logged result.

    With ``simulation.steady_start`` (multibody vehicles) the run starts instead in
    quasi-static steady motion at speed (:func:`solve_steady_motion`, from the static
    equilibrium). Keyword arguments override the scenario's ``[simulation]`` table.
    ``scenario`` may be the plan :func:`vbi.validation.check_runnable` returned for it (no
    override then): the run is not checked or derived again.

    ``progress`` (e.g. a :class:`vbi.progress.ProgressReporter`) is called with the
    simulated time [s] after every integrator step; it does not change the integration.

    Returns
    -------
    Result
        Time series (pandas DataFrame indexed by ``time_s``, columns with units), summary of
        peaks and RMS values, and run statistics.

    Raises
    ------
    ScenarioError
        The scenario cannot run (:func:`vbi.validation.check_runnable`: checked before the
        model is built).
    SimulationDiverged
        A state became NaN or exceeded ``simulation.divergence_limit``; names time and quantity.
    """
    overrides = {
        f"simulation.{k}": v
        for k, v in dict(
            integrator=integrator,
            time_step_s=time_step_s,
            fixed_step=fixed_step,
            accuracy=accuracy,
            output_rate_hz=output_rate_hz,
            duration_s=duration_s,
        ).items()
        if v is not None
    }
    if isinstance(scenario, RunPlan):
        if overrides:
            raise TypeError(
                "simulate(scenario=plan, ...): the keyword overrides apply to a scenario, not "
                f"to a checked plan (got {', '.join(sorted(overrides))})"
            )
        plan = scenario
    else:
        if overrides:
            scenario = scenario.replace(**overrides)
        plan = check_runnable(scenario)  # the whole validation pass before anything is built
    return _integrate(build_coupled_model(plan), progress, plan)


def run(model: CoupledModel, *, progress: Callable[[float], None] | None = None) -> Result:
    """Integrate a built :class:`CoupledModel` (see :func:`simulate`); ``progress`` is called
    with the simulated time [s] after every step (from the step monitor, so the steps are
    those of a run without it). A model built from a checked plan
    (:attr:`CoupledModel.plan`) runs on it; one built from a scenario is checked first
    (:func:`vbi.validation.check_runnable`)."""
    plan = model.plan if model.plan is not None else check_runnable(model.scenario)
    return _integrate(model, progress, plan)


def _integrate(
    model: CoupledModel, progress: Callable[[float], None] | None, plan: RunPlan | None = None
) -> Result:
    """Integrate ``model`` and summarize; the plan's spans [m] (without a plan: the bridge's
    whole length) for the deflection warning (:func:`vbi.run_warnings.run_warnings`)."""
    sim = model.scenario.simulation
    exponential = sim.integrator in EXPONENTIAL_INTEGRATORS
    context = model.diagram.CreateDefaultContext()
    t0 = time.perf_counter()
    newton = static_equilibrium(model, context) if sim.static_equilibrium else 0
    model.motion.start(context)
    steady = 0
    if sim.steady_start:
        steady = solve_steady_motion(
            model.diagram, context, motion=model.motion, gravity_mps2=sim.gravity_mps2
        )
    if exponential:
        check = _state_check(model, sim.divergence_limit)

        def on_sample(t: float, x: np.ndarray) -> None:
            check(t, x)
            if progress is not None:
                progress(t)

        t_setup = time.perf_counter() - t0
        t1 = time.perf_counter()
        # the initial state too, as the Drake monitor checks it at Initialize
        on_sample(context.get_time(), context.get_continuous_state_vector().CopyToVector())
        route = run_moving_force if is_moving_force_model(model) else run_exponential
        out = route(
            model,
            context,
            time_step_s=sim.time_step_s,
            output_rate_hz=sim.output_rate_hz,
            duration_s=model.duration_s,
            on_sample=on_sample,
        )
        wall = time.perf_counter() - t1
        logs = out.logs
        steps, evaluations, step = out.steps, out.derivative_evaluations, out.time_step_s
    else:
        simulator = Simulator(model.diagram, context)
        integ = ResetIntegratorFromFlags(simulator, sim.integrator, sim.time_step_s)
        if sim.fixed_step or sim.integrator not in ERROR_CONTROLLED:
            integ.set_fixed_step_mode(True)
        else:
            integ.set_target_accuracy(sim.accuracy)
            integ.set_maximum_step_size(sim.time_step_s)
        monitor = _Monitor(model, sim.divergence_limit, progress)
        simulator.set_monitor(monitor)
        try:  # Initialize too: the monitor already checks the initial state
            simulator.Initialize()
            t_setup = time.perf_counter() - t0
            t1 = time.perf_counter()
            simulator.AdvanceTo(model.duration_s)
        except RuntimeError as exc:
            raise monitor.failure(exc, simulator.get_context()) from None
        wall = time.perf_counter() - t1
        logs = {}
        for key, item in model.logged.items():
            log = item.sink.FindLog(context)
            logs[key] = (log.sample_times(), log.data().T)
        steps = integ.get_num_steps_taken()
        evaluations = integ.get_num_derivative_evaluations()
        step = sim.time_step_s
    frames = [
        pd.DataFrame(
            logs[key][1], index=pd.Index(logs[key][0], name="time_s"), columns=item.columns
        )
        for key, item in model.logged.items()
    ]
    data = pd.concat(frames, axis=1)
    data = data[~data.index.duplicated(keep="last")]
    data = apply_sensor_effects(data, model.scenario.sensors)  # [sensors] gain and delay
    stats = {
        "wall_time_s": wall,
        "setup_time_s": t_setup,
        "simulated_time_s": model.duration_s,
        "real_time_factor": wall / model.duration_s,
        "steps": steps,
        "derivative_evaluations": evaluations,
        "newton_iterations_static": newton,
        "newton_iterations_steady": steady,
        "integrator": sim.integrator,
        "fixed_step": bool(sim.fixed_step or sim.integrator not in ERROR_CONTROLLED),
        "time_step_s": step,
    }
    return Result(
        scenario=model.scenario,
        data=data,
        summary=summarize(data, model),
        stats=stats,
        warnings=run_warnings(
            data, plan.spans_m if plan is not None else (model.modal_model.length_m,)
        ),
    )

"""The facts of one run, derived once: the resolved run.

:func:`resolve_run` derives from a scenario what the validation pass
(:func:`vbi.validation.check_runnable`), the assembly (:func:`vbi.diagram.build_coupled_model`)
and the simulation (:func:`vbi.simulate.simulate`) all need: the vehicle kind and its prepared
description (``kind.prepare``, once per ``[vehicle]`` table: :func:`vbi.scenario.prepare_vehicle`),
its reach, the bridge's extent (read from its table, no modal model built), the duration (the
default: until the last contact leaves the bridge) and the extent of the track irregularity the
run covers, and the ``[simulation]`` defaults that depend on the vehicle and the bridge (the
kind's integrator, a step stable for the bridge's modes: :func:`default_time_step`). Nothing here
builds a Drake system.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from bridges.library import build_line, get_bridge, is_straddle
from bridges.modal_model import ModalModel
from bridges.running_sampler import midspan_sensor_stations
from vbi import kinds
from vbi.config import ScenarioError
from vbi.file_checks import check_modal_table
from vbi.integrators import ERROR_CONTROLLED, step_amplification
from vbi.scenario import Scenario, prepare_vehicle, with_simulation
from vbi.scenario_parts import build_modal_model
from vbi.systems.vehicle_kind import Reach, VehicleKind

#: the default ``simulation.time_step_s`` [s]
DEFAULT_TIME_STEP_S = 1e-3
#: the steps a default explicit fixed step is taken from, longest first: 1, 0.5, 0.2, 0.1 ms...
#: down to 1 us
STEP_SERIES_S = tuple(m * 10.0**-e for e in range(3, 7) for m in (1.0, 0.5, 0.2)) + (1e-6,)


@dataclass(frozen=True)
class BridgeExtent:
    """The bridge's extent from its table (no modal model built).

    Attributes
    ----------
    length_m : float
        Length of the bridge [m].
    spans_m : tuple of float
        Span lengths [m] (the whole length for a modal table).
    spans_key : str
        The key (or the bridge) the spans come from, for messages.
    n_sensors : int
        Sensors the bridge itself defines (one per span, or a modal table's).
    n_grid : int
        Stations of a modal table's shape tables (0 otherwise).
    files : tuple of str
        The files read, each with what was found.
    """

    length_m: float
    spans_m: tuple[float, ...]
    spans_key: str
    n_sensors: int
    n_grid: int
    files: tuple[str, ...] = ()


@dataclass(frozen=True)
class ResolvedRun:
    """What :func:`resolve_run` derived from a scenario.

    Attributes
    ----------
    scenario : Scenario
        The scenario with its default integrator and step resolved.
    kind : VehicleKind
        The scenario's vehicle kind.
    prepared : object
        The kind's description of the vehicle (``kind.prepare``).
    reach : Reach
        How far the contacts reach about ``vehicle.start_m``.
    bridge : BridgeExtent
        The bridge's length, spans and table.
    duration_s : float
        Simulated time [s].
    default_duration : bool
        The duration is the default one (until the last contact leaves the bridge).
    profile_extent_m : tuple of float or None
        ``(start, end)`` [m] of the track irregularity the run covers, from the last contact
        at ``t = 0`` to the leading one at the end, with the vehicle's margins; ``None`` for
        a kind that reads no irregularity.
    modal : ModalModel or None
        The bridge's modal model where the default step needed it (:func:`default_time_step`).
    """

    scenario: Scenario
    kind: VehicleKind
    prepared: Any
    reach: Reach
    bridge: BridgeExtent
    duration_s: float
    default_duration: bool
    profile_extent_m: tuple[float, float] | None
    modal: ModalModel | None = None


def bridge_extent(scenario: Scenario) -> BridgeExtent:
    """The bridge's extent from its table: the spans of ``bridge.spans_m``, of the library
    line (:func:`bridges.library.get_bridge`) or the modal table file (checked whole,
    :func:`vbi.file_checks.check_modal_table`)."""
    b = scenario.bridge
    if b.kind in ("simply_supported", "span_line"):
        spans = tuple(b.spans_m)
        return BridgeExtent(sum(spans), spans, "bridge.spans_m", len(spans), 0)
    if b.kind == "library":
        spec = get_bridge(b.name)
        spans = tuple(s.length_m for s in spec.spans)
        key = f"the spans of bridge.name = {b.name!r}"
        return BridgeExtent(float(spec.pier_stations_m[-1]), spans, key, len(spans), 0)
    table = check_modal_table("bridge.table", b.table, scenario.base_dir)
    note = f"bridge.table {table.path}: {table.n_modes} modes on {table.n_grid} stations"
    key = f"the bridge of bridge.table = {b.table!r}"
    return BridgeExtent(
        table.length_m, (table.length_m,), key, table.n_sensors, table.n_grid, (note,)
    )


def library_sensor_names(scenario: Scenario) -> list[str]:
    """The named sensors of a library line (``bridge.kind = 'library'``) before its reduction:
    the line's own mid-span sensors (from its mesh, :func:`bridges.library.build_line`, or the
    straddle line's analytic modes, both cheap) and then ``bridge.sensors_m``'s, in the order
    the built model lists them (:meth:`~bridges.modal_model.ModalModel.with_sensors`)."""
    b = scenario.bridge
    if is_straddle(b.name):
        own = list(build_modal_model(b, scenario.base_dir, scenario.track).sensors_m)
    else:
        own = list(midspan_sensor_stations(build_line(get_bridge(b.name))))
    return list(dict.fromkeys([*own, *b.sensors_m]))


def run_duration(scenario: Scenario, reach: Reach, length_m: float) -> tuple[float, bool]:
    """The run's duration [s] and whether it is the default one: ``simulation.duration_s``,
    or until the last contact leaves the bridge of length ``length_m`` [m].

    Raises
    ------
    ScenarioError
        The default duration is not positive (the vehicle starts past the bridge).
    """
    sim, v = scenario.simulation, scenario.vehicle
    if sim.duration_s is not None:
        return sim.duration_s, False
    duration = (length_m - v.start_m + reach.last_contact_m) / v.speed_mps
    if duration <= 0:
        raise ScenarioError(
            f"vehicle.start_m = {v.start_m:g} m puts the whole vehicle (its last contact "
            f"{reach.last_contact_m:g} m behind start_m) past the bridge end at "
            f"{length_m:g} m: the vehicle never meets the bridge; give a start_m below "
            f"{length_m + reach.last_contact_m:g} m"
        )
    return duration, True


def analytic_modal(scenario: Scenario, needed: bool) -> ModalModel | None:
    """The bridge's modal model where it is known without a build or a reduction: simply
    supported spans and a modal table always, a span line (an eigen-solution, cached on disk)
    when ``needed``; ``None`` otherwise and for a library line."""
    kind = scenario.bridge.kind
    if kind in ("simply_supported", "modal_table") or (kind == "span_line" and needed):
        return build_modal_model(scenario.bridge, scenario.base_dir, scenario.track)
    return None


def default_time_step(integrator: str, fixed: bool, modal: ModalModel | None) -> float:
    """The default ``simulation.time_step_s`` [s] of ``integrator``.

    :data:`DEFAULT_TIME_STEP_S`; for an explicit integrator at a fixed step (one with a
    stability limit, :func:`vbi.integrators.step_amplification`) on a bridge whose modes
    ``modal`` are known before the build, the longest step of :data:`STEP_SERIES_S` at which
    no mode grows (growth factor per step at most 1): for ``runge_kutta3`` ``2 pi f_max h <=
    sqrt(3)`` undamped. A library line (``modal`` ``None``), or modes no step of the series
    carries, keep 1 ms (the validation pass names the mode and the stable step).
    """
    if modal is None or not fixed:
        return DEFAULT_TIME_STEP_S
    omega, zeta = modal.omegas, modal.damping_ratios
    for h in STEP_SERIES_S:
        growth = step_amplification(integrator, omega, zeta, h)
        if growth is None:
            return DEFAULT_TIME_STEP_S
        if np.all(growth <= 1.0 + 1e-12):
            return h
    return DEFAULT_TIME_STEP_S


def _resolve_simulation(scenario: Scenario, kind: VehicleKind) -> tuple[Scenario, Any]:
    """``scenario`` with its default integrator (the kind's) and step resolved, and the modal
    model the default step needed (or ``None``)."""
    sim = scenario.simulation
    if sim.integrator is not None and sim.time_step_s is not None:
        return scenario, None
    integrator = sim.integrator or kind.default_integrator
    modal, step = None, sim.time_step_s
    if step is None:
        fixed = sim.fixed_step or integrator not in ERROR_CONTROLLED
        modal = analytic_modal(scenario, True) if fixed else None
        step = default_time_step(integrator, fixed, modal)
    return with_simulation(scenario, integrator=integrator, time_step_s=step), modal


def resolve_run(scenario: Scenario) -> ResolvedRun:
    """Derive the facts of ``scenario``'s run (see the module docstring); no checks but those
    the derivation needs (the kind's parameters, a vehicle that meets the bridge).

    Raises
    ------
    ScenarioError
        The vehicle cannot be prepared, the modal table is unreadable or the default duration
        is not positive (:func:`run_duration`).
    """
    v = scenario.vehicle
    kind = kinds.get_kind(v.kind)
    prepared = prepare_vehicle(scenario)
    scenario, modal = _resolve_simulation(scenario, kind)
    reach = kind.reach(prepared)
    bridge = bridge_extent(scenario)
    duration, default = run_duration(scenario, reach, bridge.length_m)
    extent = None
    if "irregularity" in kind.scenario_keys:
        extent = (v.start_m - reach.behind_m, v.start_m + v.speed_mps * duration + reach.ahead_m)
    return ResolvedRun(
        scenario=scenario,
        kind=kind,
        prepared=prepared,
        reach=reach,
        bridge=bridge,
        duration_s=float(duration),
        default_duration=default,
        profile_extent_m=extent,
        modal=modal,
    )

"""Scenario -> Drake Diagram: one assembly for every vehicle kind.

The vehicle kind (:mod:`vbi.kinds`) adds the vehicle and its contact system and returns the
ports the bridge meets (:class:`~vbi.systems.vehicle_kind.VehicleHandles`); this module adds the
modal bridge and wires them::

    vehicle.contact_points --> bridge.contact_points
    vehicle.deck_forces -----> bridge.deck_forces         (interface "vertical")
                          or   bridge.deck_loads_3d       (interface "3d")
    bridge.deck_kinematics --> vehicle.deck_kinematics   (vertical, or 3D: deck_kinematics_3d)

A 3D vehicle on a bridge with vertical modes only is joined through two constant gains
(vertical rows of the deck loads in, vertical deck kinematics out). Every logged quantity is an
output port with named columns (units in the names), listed in :attr:`CoupledModel.logged`.

For the linearization (:mod:`vbi.linearize`) two options of :func:`build_coupled_model`:
``irregularity_input=True`` replaces the track irregularity inside the contact system by an
exported input port ``"irregularity"`` (``r`` [m] then ``dr/dt`` [m/s] under each contact),
and ``rigid_deck=True`` leaves the bridge out (the deck kinematics held at zero: the vehicle
on a rigid track).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Adder, ConstantVectorSource, LogVectorOutput, MatrixGain

from bridges.modal_model import ModalModel
from vbi.config import ScenarioError
from vbi.motion import FixedLoadsMotion, VehicleMotion
from vbi.run_plan import ResolvedRun, resolve_run
from vbi.scenario import Scenario
from vbi.scenario_parts import build_alignment, build_irregularity, build_modal_model
from vbi.signals import BRIDGE_ACCELERATION_CUTOFF_HZ
from vbi.systems.modal_bridge import ModalBridge
from vbi.systems.tyre_set import RUNNING
from vbi.systems.vehicle_kind import (
    LoggedPort,
    SummaryQuantity,
    VehicleHandles,
    VehicleKind,
    VehicleSetup,
)
from vbi.track.load_spread import load_spread

__all__ = ["CoupledModel", "LoggedPort", "bridge_columns", "bridge_summary", "build_coupled_model"]


@dataclass
class CoupledModel:
    """The built Diagram with handles on its parts.

    Attributes
    ----------
    scenario : Scenario
    diagram : Diagram
    bridge : ModalBridge or VerticalVbi or None
        The bridge system (for the linear kinds the fused vehicle-contact-bridge system,
        which is also ``vehicle`` and ``contact``); ``None`` with ``rigid_deck``.
    vehicle : System
        The vehicle system (a LinearVehicle, MovingLoads or the MultibodyPlant).
    contact : System or None
        The contact system.
    modal_model : ModalModel
    vehicle_model : object
        The kind's description: a LinearVehicleModel, the axle loads of a moving force, the
        multibody vehicle's handle.
    irregularity : TrackIrregularity or None
    duration_s : float
        Simulated time [s].
    logged : dict of str to LoggedPort
    motion : VehicleMotion
    kind : VehicleKind
    plan : RunPlan or None
        The checked plan the model was built from (:func:`vbi.validation.check_runnable`);
        ``None`` for a model built from a scenario (:func:`vbi.simulate.run` checks it then).
    summary : tuple of tuple of SummaryQuantity
        The declared summary quantities in their order (:func:`vbi.results.summarize`): the
        bridge's first (:func:`bridge_summary`), the vehicle's
        (:attr:`VehicleHandles.summary <vbi.systems.vehicle_kind.VehicleHandles.summary>`), the
        bridge's last; the kind's derived quantities (:attr:`VehicleKind.summary`) come after
        the first group.
    """

    scenario: Scenario
    diagram: Diagram
    bridge: ModalBridge
    vehicle: Any
    contact: Any
    modal_model: ModalModel
    vehicle_model: Any
    irregularity: object | None
    duration_s: float
    logged: dict[str, LoggedPort] = field(default_factory=dict)
    motion: VehicleMotion = field(default_factory=FixedLoadsMotion)
    kind: VehicleKind | None = None
    plan: Any = None
    summary: tuple[tuple[SummaryQuantity, ...], ...] = ()

    def state_names(self) -> list[str]:
        """Names of the Diagram's continuous state variables in state-vector order."""
        names: list[str] = []
        ctx = self.diagram.CreateDefaultContext()
        for system in self.diagram.GetSystems():
            n = system.GetMyContextFromRoot(ctx).num_continuous_states()
            if hasattr(system, "state_names"):
                names += system.state_names()
            elif hasattr(system, "GetStateNames") and n:
                names += [f"{system.get_name()}:{k}" for k in system.GetStateNames(False)]
            else:
                names += [f"{system.get_name()}:x{k}" for k in range(n)]
        return names


def build_coupled_model(
    scenario: Scenario | Any, *, irregularity_input: bool = False, rigid_deck: bool = False
) -> CoupledModel:
    """Build the coupled Diagram of ``scenario``.

    Parameters
    ----------
    scenario : Scenario or RunPlan
        The scenario, or the plan :func:`vbi.validation.check_runnable` returned for it: the
        prepared vehicle, its reach, the duration, the irregularity's extent (and the modal
        model, where the checks built it) are taken from the plan, nothing is derived again.
        A scenario is resolved here (:func:`vbi.run_plan.resolve_run`), not checked.
    irregularity_input : bool
        Export the contact's irregularity input as the Diagram input port ``"irregularity"``
        (2 nc: ``r`` [m] then ``dr/dt`` [m/s] per contact) instead of the scenario's profile
        (the track is smooth but for that input).
    rigid_deck : bool
        No bridge: the deck kinematics at the contacts are held at zero.

    Raises
    ------
    ScenarioError
        ``irregularity_input`` for a vehicle kind whose contact has no such port.

    Returns
    -------
    CoupledModel
        The Diagram, its systems, the logged ports and the duration [s] (by default until the
        last contact leaves the bridge).
    """
    plan = None
    if isinstance(scenario, ResolvedRun):
        resolved = scenario
    elif isinstance(scenario, Scenario):
        resolved = resolve_run(scenario)
    else:  # a RunPlan (vbi.validation imports this module)
        plan, resolved = scenario, scenario.resolved
    scenario = resolved.scenario
    v_cfg, sim = scenario.vehicle, scenario.simulation
    kind, prepared, reach = resolved.kind, resolved.prepared, resolved.reach
    duration = resolved.duration_s
    modal = plan.modal if plan is not None and plan.modal is not None else None
    if modal is None:
        modal = build_modal_model(scenario.bridge, scenario.base_dir, scenario.track)
    modal = modal.with_load_spread(
        load_spread(scenario.track.load_spread_kernel, scenario.track.load_spread_m)
    )
    profile = None
    if resolved.profile_extent_m is not None and not irregularity_input:
        profile = build_irregularity(
            scenario.irregularity, scenario.base_dir, *resolved.profile_extent_m
        )
    builder = DiagramBuilder()
    setup = VehicleSetup(
        prepared=prepared,
        vehicle=v_cfg,
        contact=scenario.contact,
        gravity_mps2=sim.gravity_mps2,
        irregularity=profile,
        alignment=build_alignment(scenario) if kind.needs_alignment else None,
        modal=None if rigid_deck else modal,
        irregularity_input=irregularity_input,
    )
    handles = kind.build(builder, setup)
    surface_shift = None
    if irregularity_input:
        if handles.irregularity_input is not None:
            builder.ExportInput(handles.irregularity_input, "irregularity")
        elif handles.interface == "3d" and handles.deck_kinematics is not None:
            surface_shift = _surface_shift_input(builder, handles, setup.alignment, v_cfg, reach)
        else:
            raise ScenarioError(
                f"vehicle.kind = {v_cfg.kind!r} takes no irregularity input: the "
                "linearization with irregularity inputs supports the linear vehicle kinds and "
                "the 3D (tyre) kinds"
            )
    deck_in = handles.deck_kinematics
    if surface_shift is not None:
        deck_in = surface_shift.get_input_port(0)  # the bridge's (or rigid deck's) share
    first, last = (), ()
    if rigid_deck:
        bridge = None
        if deck_in is not None:
            zero = np.zeros(deck_in.size())
            src = builder.AddNamedSystem("rigid_deck", ConstantVectorSource(zero))
            builder.Connect(src.get_output_port(), deck_in)
        logged = dict(handles.logged)
    else:
        bridge = handles.bridge
        if bridge is None:
            bridge = _add_bridge(builder, modal, replace(handles, deck_kinematics=deck_in))
        logged = {**_bridge_logged(bridge), **handles.logged}
        first, last = bridge_summary(bridge.sensor_names)
    for item in logged.values():
        item.sink = LogVectorOutput(item.port, builder, 1.0 / sim.output_rate_hz)
    diagram = builder.Build()
    diagram.set_name(f"vbi: {scenario.name}")
    return CoupledModel(
        scenario=scenario,
        diagram=diagram,
        bridge=bridge,
        vehicle=handles.vehicle,
        contact=handles.contact,
        modal_model=modal,
        vehicle_model=handles.model,
        irregularity=profile,
        duration_s=float(duration),
        logged=logged,
        motion=handles.motion,
        kind=kind,
        plan=plan,
        summary=(first, handles.summary, last),
    )


def _surface_shift_input(builder: DiagramBuilder, handles: VehicleHandles, alignment, v_cfg, reach):
    """The irregularity of a 3D (tyre) kind as the exported input ``"irregularity"``.

    Input ``[r (nt), r' (nt)]``: the shift of each tyre's surface, along the vertical for a
    running surface and along the lateral (left positive) for a side face, and its rate. A shift
    of the surface is a deck motion at that tyre (:mod:`vbi.systems.tyre_contact`: a running
    surface follows ``w_v Z``, a side face ``w_l n``), so the input is added to the deck
    kinematics: ``deck = bridge (or 0) + G [r; r']``. The contact shifts its surfaces along the
    canted ``u_c`` and ``n_c``, equal to ``Z`` and ``n`` on an uncanted track; a canted track is
    refused.

    Returns
    -------
    Adder
        Its input 0 takes the bridge's deck kinematics (or zeros); its output feeds the vehicle.
    """
    tyres = getattr(handles.contact, "tyres", None)
    if tyres is None:
        raise ScenarioError(
            f"vehicle.kind = {v_cfg.kind!r}: its contact lists no tyres and surfaces, so the "
            "irregularity input cannot be placed on its deck kinematics"
        )
    nt = tyres.n
    # where the tyres stand in the linearization (the vehicle does not travel): its reach about
    # start_m, one metre more each way
    s_grid = np.linspace(
        v_cfg.start_m - reach.behind_m - 1.0, v_cfg.start_m + reach.ahead_m + 1.0, 401
    )
    if alignment is not None and np.any(np.abs(alignment.cant(s_grid)) > 1e-12):
        raise ScenarioError(
            "the track is canted near the vehicle: the 3D irregularity input (a deck motion "
            "along the vertical and the horizontal normal) needs an uncanted track there"
        )
    gain = np.zeros((6 * nt, 2 * nt))
    idx = np.arange(nt)
    row = np.where(tyres.surface == RUNNING, 0, 1) * nt + idx  # w_v or w_l block
    gain[row, idx] = 1.0
    gain[3 * nt + row, nt + idx] = 1.0
    shift = builder.AddNamedSystem("irregularity_to_deck", MatrixGain(gain))
    add = builder.AddNamedSystem("deck_plus_irregularity", Adder(2, 6 * nt))
    builder.ExportInput(shift.get_input_port(), "irregularity")
    builder.Connect(shift.get_output_port(), add.get_input_port(1))
    builder.Connect(add.get_output_port(), handles.deck_kinematics)
    return add


def _add_bridge(builder: DiagramBuilder, modal: ModalModel, v: VehicleHandles) -> ModalBridge:
    """The modal bridge, wired to the vehicle's ports through its interface."""
    nc = len(v.contact_names)
    directions = ("vertical",)
    if v.interface == "3d":
        directions = tuple(
            d for d in ("vertical", "lateral", "torsion") if getattr(modal, d) is not None
        )
    bridge = builder.AddNamedSystem("bridge", ModalBridge(modal, nc, directions=directions))
    builder.Connect(v.contact_points, bridge.contact_points_port)
    if v.interface == "vertical":
        builder.Connect(v.deck_forces, bridge.deck_forces_port)
        if v.deck_kinematics is not None:
            builder.Connect(bridge.deck_kinematics_port, v.deck_kinematics)
    elif len(directions) > 1:
        builder.Connect(v.deck_forces, bridge.deck_loads_3d_port)
        builder.Connect(bridge.deck_kinematics_3d_port, v.deck_kinematics)
    else:  # vertical-only bridge: vertical rows of the loads in, vertical kinematics out
        eye, zero = np.eye(nc), np.zeros((nc, nc))
        loads = builder.AddNamedSystem("vertical_loads", MatrixGain(np.hstack([eye, zero, zero])))
        kin = np.zeros((6 * nc, 2 * nc))
        kin[:nc, :nc] = eye
        kin[3 * nc : 4 * nc, nc:] = eye
        expand = builder.AddNamedSystem("deck_kinematics_3d", MatrixGain(kin))
        builder.Connect(v.deck_forces, loads.get_input_port())
        builder.Connect(loads.get_output_port(), bridge.deck_forces_port)
        builder.Connect(bridge.deck_kinematics_port, expand.get_input_port())
        builder.Connect(expand.get_output_port(), v.deck_kinematics)
    return bridge


def bridge_columns(
    sensor_names: list[str], strain_names: list[str], moments: bool, lateral: bool
) -> dict[str, list[str]]:
    """The columns the bridge logs, by logged output: displacement, velocity and acceleration
    at its named sensors, strain (and, with ``moments``, moment) at its fibre sensors
    ``strain_names``, the lateral ones for a bridge with lateral modes."""
    columns = {
        "bridge_displacement": [f"bridge_{k}_displacement_m" for k in sensor_names],
        "bridge_velocity": [f"bridge_{k}_velocity_mps" for k in sensor_names],
        "bridge_acceleration": [f"bridge_{k}_acceleration_mps2" for k in sensor_names],
    }
    if strain_names:
        # w'' from the modes (or with the static correction): -z w'' and, where EI is known,
        # the sagging moment EI w'' (vbi.systems.bridge_sensors)
        columns["bridge_strain"] = [f"bridge_{k}_strain" for k in strain_names]
        if moments:
            columns["bridge_moment"] = [f"bridge_{k}_moment_Nm" for k in strain_names]
    if lateral:
        columns["bridge_lateral"] = [f"bridge_{k}_lateral_displacement_m" for k in sensor_names]
        columns["bridge_lateral_acceleration"] = [
            f"bridge_{k}_lateral_acceleration_mps2" for k in sensor_names
        ]
    return columns


def bridge_summary(
    sensor_names: list[str],
) -> tuple[tuple[SummaryQuantity, ...], tuple[SummaryQuantity, ...]]:
    """The bridge's summary quantities at its mid-span sensors (the spans' own
    ``span<k>_midspan``, and any sensor named ``midspan`` or ``<name>_midspan``), those that
    come first in a summary and those that come last: the least and largest deflection and
    the largest ``|acceleration|``; then the largest ``|lateral deflection|`` and the largest
    ``|acceleration|`` and ``|lateral acceleration|`` low-passed at
    :data:`~vbi.signals.BRIDGE_ACCELERATION_CUTOFF_HZ` (seed 003's bridge quantities). Columns of
    :func:`bridge_columns`."""
    mid = [k for k in sensor_names if f"_{k}".endswith("_midspan")]
    columns = bridge_columns(mid, [], False, True)

    def q(name, unit, output, statistic, cutoff=None) -> SummaryQuantity:
        return SummaryQuantity(name, unit, output, statistic, tuple(columns[output]), cutoff)

    fc = BRIDGE_ACCELERATION_CUTOFF_HZ
    low = f"lowpass_{fc:g}Hz"
    first = (
        q("bridge_midspan_min_displacement_m", "m", "bridge_displacement", "min"),
        q("bridge_midspan_max_displacement_m", "m", "bridge_displacement", "max"),
        q("bridge_midspan_max_abs_acceleration_mps2", "m/s^2", "bridge_acceleration", "max_abs"),
    )
    last = (
        q("bridge_midspan_max_abs_lateral_displacement_m", "m", "bridge_lateral", "max_abs"),
        q(
            f"bridge_midspan_max_abs_acceleration_{low}_mps2", "m/s^2", "bridge_acceleration",
            "max_abs_lowpass", fc,
        ),
        q(
            f"bridge_midspan_max_abs_lateral_acceleration_{low}_mps2", "m/s^2",
            "bridge_lateral_acceleration", "max_abs_lowpass", fc,
        ),
    )  # fmt: skip
    return first, last


def _bridge_logged(bridge: ModalBridge) -> dict[str, LoggedPort]:
    ports = {
        "bridge_displacement": bridge.sensor_displacements_port,
        "bridge_velocity": bridge.sensor_velocities_port,
        "bridge_acceleration": bridge.sensor_accelerations_port,
        "bridge_strain": getattr(bridge, "sensor_strains_port", None),
        "bridge_moment": getattr(bridge, "sensor_moments_port", None),
        "bridge_lateral": getattr(bridge, "sensor_lateral_displacements_port", None),
        "bridge_lateral_acceleration": getattr(bridge, "sensor_lateral_accelerations_port", None),
    }
    columns = bridge_columns(
        bridge.sensor_names,
        getattr(bridge, "strain_names", []),
        hasattr(bridge, "sensor_moments_port"),
        "lateral" in bridge.directions,
    )
    return {key: LoggedPort(ports[key], names) for key, names in columns.items()}

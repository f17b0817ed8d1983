"""Scenario -> Drake Diagram: the wiring of vehicle, wheel-track contact and modal bridge.

All the wiring lives here::

    vehicle.contact_points ---> bridge.contact_points, contact.contact_points
    vehicle.wheel_kinematics -> contact.wheel_kinematics
    bridge.deck_kinematics ---> contact.deck_kinematics
    contact.wheel_forces -----> vehicle.wheel_forces
    contact.deck_forces ------> bridge.deck_forces

For a moving force the vehicle is :class:`~vbi.systems.moving_loads.MovingLoads`, wired
straight to the bridge. Every logged quantity is an output port with named columns (units in
the names), listed in :attr:`CoupledModel.logged`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder, OutputPort
from pydrake.systems.primitives import LogVectorOutput, VectorLogSink

from bridges.modal_model import (
    ModalModel,
    load_modal_table,
    rayleigh_coefficients,
    rayleigh_damping_ratios,
    simply_supported_beam,
)
from vbi.config import ScenarioError, from_table
from vbi.contact.radial import IWTCM_C_NS_PER_M, IWTCM_K1_N_PER_M, IWTCM_K2_N_PER_M2, RadialLaw
from vbi.motion import FixedLoadsMotion, LinearVehicleMotion, VehicleMotion
from vbi.scenario import (
    MULTIBODY_VEHICLES,
    BridgeConfig,
    ContactConfig,
    IrregularityConfig,
    Scenario,
)
from vbi.systems.linear_vehicle import LinearVehicle, LinearVehicleModel
from vbi.systems.modal_bridge import ModalBridge
from vbi.systems.moving_loads import MovingLoads
from vbi.systems.wheel_track import WheelTrackContact
from vehicles.linear_models import LINEAR_VEHICLES


@dataclass
class LoggedPort:
    """An output port to log, with one column name (unit included) per element."""

    port: OutputPort
    columns: list[str]
    sink: VectorLogSink | None = None


@dataclass
class CoupledModel:
    """The built Diagram with handles on its parts."""

    scenario: Scenario
    diagram: Diagram
    bridge: ModalBridge
    vehicle: LinearVehicle | MovingLoads
    contact: WheelTrackContact | None
    modal_model: ModalModel
    vehicle_model: LinearVehicleModel | None
    irregularity: object | None
    duration_s: float
    logged: dict[str, LoggedPort] = field(default_factory=dict)
    motion: VehicleMotion = field(default_factory=FixedLoadsMotion)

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


def build_modal_model(cfg: BridgeConfig, base_dir=".") -> ModalModel:
    """The bridge's :class:`ModalModel` from its scenario table (damping applied)."""
    if cfg.kind == "simply_supported":
        model = simply_supported_beam(
            spans_m=cfg.spans_m,
            youngs_modulus_Pa=cfg.youngs_modulus_Pa,
            second_moment_m4=cfg.second_moment_m4,
            mass_per_length_kg_per_m=cfg.mass_per_length_kg_per_m,
            n_modes=cfg.n_modes,
            damping_ratio=cfg.damping_ratio,
        )
    elif cfg.kind == "library":
        from bridges.reduction import reduce_line

        # reduced (CMS) or full FE modes of a library line, cached on disk by their inputs;
        # Rayleigh damping below replaces the modal ratio when given
        model = reduce_line(
            cfg.name,
            n_modes=cfg.n_modes,
            method=cfg.method,
            substructure_modes=cfg.substructure_modes,
            damping=cfg.damping_ratio or None,
            kind=cfg.model,
            mesh_size_m=cfg.mesh_size_m,
        )
    else:
        from pathlib import Path

        model = load_modal_table(Path(base_dir) / cfg.table).truncated(cfg.n_modes)
        if cfg.damping_ratio > 0:
            model = model.with_damping(np.full(model.n_modes, cfg.damping_ratio))
    if cfg.rayleigh_frequencies_hz:
        (f1, f2), (z1, z2) = cfg.rayleigh_frequencies_hz, cfg.rayleigh_damping_ratios
        alpha, beta = rayleigh_coefficients(f1, z1, f2, z2)
        model = model.with_damping(rayleigh_damping_ratios(model.omegas, alpha, beta))
    if cfg.sensors_m:
        model = model.with_sensors(cfg.sensors_m)
    return model


def build_contact_law(cfg: ContactConfig, vehicle: LinearVehicleModel) -> RadialLaw:
    """Radial law for all contacts: scenario keys override the vehicle's own values."""
    own = dict(vehicle.contact_law)
    law = cfg.law or own.get("law", "linear")
    nc = vehicle.n_contacts

    def pick(key: str, default=None):
        v = getattr(cfg, key)
        if v is None:
            v = own.get(key, default)
        return v

    zeros = np.zeros(nc)
    if law == "iwtcm":
        k1, k2 = IWTCM_K1_N_PER_M, IWTCM_K2_N_PER_M2
        c = IWTCM_C_NS_PER_M if cfg.damping_Ns_per_m is None else cfg.damping_Ns_per_m
        return RadialLaw(
            "polynomial", np.full(nc, k1), np.full(nc, k2), np.full(nc, c), zeros, cfg.no_tension
        )
    if law == "hertz":
        g = pick("hertz_G_m_per_N23")
        if g is None:
            raise ScenarioError("contact.hertz_G_m_per_N23 is required for contact.law = 'hertz'")
        c = pick("damping_Ns_per_m", 0.0)
        return RadialLaw("hertz", zeros, zeros, np.full(nc, c), np.full(nc, g), cfg.no_tension)
    k1 = pick("stiffness_N_per_m")
    if k1 is None:
        raise ScenarioError(f"contact.stiffness_N_per_m is required for contact.law = {law!r}")
    k2 = pick("quadratic_stiffness_N_per_m2", 0.0) if law == "polynomial" else 0.0
    c = pick("damping_Ns_per_m", 0.0)
    return RadialLaw(
        "polynomial", np.full(nc, k1), np.full(nc, k2), np.full(nc, c), zeros, cfg.no_tension
    )


def build_irregularity(cfg: IrregularityConfig, base_dir, start_m: float, end_m: float):
    """Track irregularity covering ``[start_m, end_m]``, or ``None`` for a smooth track."""
    if cfg.kind == "none":
        return None
    from pathlib import Path

    from vbi.track import irregularity as irr

    if cfg.kind == "measured":
        left = irr.load_profile_csv(Path(base_dir) / cfg.file)
        right = irr.load_profile_csv(Path(base_dir) / cfg.file_right) if cfg.file_right else left
        return irr.TrackIrregularity(vertical_left=left, vertical_right=right)
    length = end_m - start_m
    kwargs = dict(
        length_m=length,
        spacing_m=cfg.spacing_m,
        wavelength_min_m=cfg.wavelength_min_m,
        wavelength_max_m=min(cfg.wavelength_max_m, length / 2),
        start_m=start_m,
    )

    def pair(psd: str, seed: int):
        left = irr.generate_profile(psd, seed=seed, **kwargs)
        right = (
            left
            if cfg.same_left_right
            else irr.generate_profile(psd, seed=seed + 1_000_003, **kwargs)
        )
        return left, right

    left, right = pair(cfg.psd, cfg.seed)
    lat_left = lat_right = None
    if cfg.lateral_psd:
        lat_left, lat_right = pair(cfg.lateral_psd, cfg.seed + 2_000_029)
    return irr.TrackIrregularity(
        vertical_left=left, vertical_right=right, lateral_left=lat_left, lateral_right=lat_right
    )


def _unit_suffix(dof: str, kind: str) -> str:
    rot = dof.endswith("pitch") or dof.endswith("roll") or dof.endswith("yaw")
    return {"disp": "rad" if rot else "m", "acc": "rad_per_s2" if rot else "mps2"}[kind]


def build_coupled_model(scenario: Scenario) -> CoupledModel:
    """Build the coupled Diagram of ``scenario``.

    Returns
    -------
    CoupledModel
        The Diagram, its systems, the logged ports and the default duration [s] (until the
        last contact leaves the bridge).
    """
    if scenario.vehicle.kind in MULTIBODY_VEHICLES:
        from vbi.diagram_3d import build_multibody_model

        return build_multibody_model(scenario)
    v_cfg, sim = scenario.vehicle, scenario.simulation
    modal = build_modal_model(scenario.bridge, scenario.base_dir)
    builder = DiagramBuilder()
    vehicle_model = None
    contact = None
    profile = None
    speed = v_cfg.speed_mps
    if v_cfg.kind == "moving_force":
        loads = np.asarray(v_cfg.loads_N, dtype=float)
        offsets = np.asarray(v_cfg.offsets_m or np.zeros(loads.size), dtype=float)
    else:
        params_cls, make = LINEAR_VEHICLES[v_cfg.kind]
        vehicle_model = make(from_table(params_cls, v_cfg.parameters, "vehicle.parameters"))
        offsets = vehicle_model.contact_offsets_m
    duration = sim.duration_s
    if duration is None:
        duration = (modal.length_m - v_cfg.start_m + float(np.max(offsets))) / speed
        if duration <= 0:
            raise ScenarioError(
                f"vehicle.start_m = {v_cfg.start_m} puts the vehicle past the bridge end "
                f"({modal.length_m} m): give simulation.duration_s or a smaller start"
            )
    if vehicle_model is None:
        vehicle = builder.AddNamedSystem(
            "vehicle", MovingLoads(loads, offsets, speed, v_cfg.start_m)
        )
        nc = loads.size
        contact_names = [f"axle{k + 1}" for k in range(nc)]
        bridge = builder.AddNamedSystem("bridge", ModalBridge(modal, nc))
        builder.Connect(vehicle.contact_points_port, bridge.contact_points_port)
        builder.Connect(vehicle.deck_forces_port, bridge.deck_forces_port)
    else:
        nc = vehicle_model.n_contacts
        contact_names = list(vehicle_model.contact_names)
        law = build_contact_law(scenario.contact, vehicle_model)
        profile = build_irregularity(
            scenario.irregularity,
            scenario.base_dir,
            v_cfg.start_m - float(offsets.max()) - 1.0,
            v_cfg.start_m + speed * duration + 1.0,
        )
        vehicle = builder.AddNamedSystem(
            "vehicle",
            LinearVehicle(
                vehicle_model, speed_mps=speed, start_m=v_cfg.start_m, gravity_mps2=sim.gravity_mps2
            ),
        )
        bridge = builder.AddNamedSystem("bridge", ModalBridge(modal, nc))
        contact = builder.AddNamedSystem("contact", WheelTrackContact(law, nc, profile=profile))
        builder.Connect(vehicle.contact_points_port, bridge.contact_points_port)
        builder.Connect(vehicle.contact_points_port, contact.contact_points_port)
        builder.Connect(vehicle.wheel_kinematics_port, contact.wheel_kinematics_port)
        builder.Connect(bridge.deck_kinematics_port, contact.deck_kinematics_port)
        builder.Connect(contact.wheel_forces_port, vehicle.wheel_forces_port)
        builder.Connect(contact.deck_forces_port, bridge.deck_forces_port)
    logged = _logged_ports(bridge, vehicle, contact, vehicle_model, contact_names, profile)
    period = 1.0 / sim.output_rate_hz
    for item in logged.values():
        item.sink = LogVectorOutput(item.port, builder, period)
    diagram = builder.Build()
    diagram.set_name(f"vbi: {scenario.name}")

    return CoupledModel(
        scenario=scenario,
        diagram=diagram,
        bridge=bridge,
        vehicle=vehicle,
        contact=contact,
        modal_model=modal,
        vehicle_model=vehicle_model,
        irregularity=profile,
        duration_s=float(duration),
        logged=logged,
        motion=(
            FixedLoadsMotion()
            if vehicle_model is None
            else LinearVehicleMotion(vehicle, contact.law, sim.gravity_mps2)
        ),
    )


def _logged_ports(bridge, vehicle, contact, vehicle_model, contact_names, profile):
    sensors = bridge.sensor_names
    logged = {
        "bridge_displacement": LoggedPort(
            bridge.sensor_displacements_port, [f"bridge_{k}_displacement_m" for k in sensors]
        ),
        "bridge_velocity": LoggedPort(
            bridge.sensor_velocities_port, [f"bridge_{k}_velocity_mps" for k in sensors]
        ),
        "bridge_acceleration": LoggedPort(
            bridge.sensor_accelerations_port, [f"bridge_{k}_acceleration_mps2" for k in sensors]
        ),
        "contact_position": LoggedPort(
            vehicle.contact_points_port,
            [f"contact_{k}_position_m" for k in contact_names]
            + [f"contact_{k}_speed_mps" for k in contact_names],
        ),
    }
    if vehicle_model is not None:
        dofs = vehicle_model.dof_names
        logged["vehicle_displacement"] = LoggedPort(
            vehicle.displacements_port, [f"vehicle_{d}_{_unit_suffix(d, 'disp')}" for d in dofs]
        )
        logged["vehicle_acceleration"] = LoggedPort(
            vehicle.accelerations_port,
            [f"vehicle_{d}_acceleration_{_unit_suffix(d, 'acc')}" for d in dofs],
        )
        logged["contact_force"] = LoggedPort(
            contact.wheel_forces_port, [f"contact_{k}_force_N" for k in contact_names]
        )
        logged["contact_deflection"] = LoggedPort(
            contact.contact_deflections_port, [f"contact_{k}_deflection_m" for k in contact_names]
        )
        logged["contact_status"] = LoggedPort(
            contact.contact_status_port, [f"contact_{k}_in_contact" for k in contact_names]
        )
        if profile is not None:
            logged["irregularity"] = LoggedPort(
                contact.irregularity_port, [f"contact_{k}_irregularity_m" for k in contact_names]
            )
    else:
        logged["contact_force"] = LoggedPort(
            vehicle.deck_forces_port, [f"contact_{k}_deck_force_N" for k in contact_names]
        )
    return logged

"""Vehicle kinds of the vertical plane: the moving force and the linear matrix vehicles.

``moving_force`` (:class:`~vbi.systems.moving_loads.MovingLoads`, ``vehicle.loads_N`` and
``vehicle.offsets_m``) loads the deck without feeling it. The linear kinds (sprung mass, quarter
car, 4-DOF bogie, the 10-DOF railway car of seed 004, user matrices: :mod:`vehicles.linear_models`)
are a :class:`~vbi.systems.linear_vehicle.LinearVehicle` on a
:class:`~vbi.systems.wheel_track.WheelTrackContact` with the radial law of ``[contact]`` (or the
vehicle's own), the track irregularity and the wheel defects of ``[contact]``
(:mod:`vbi.track.contact_profile`); the effect keys of their parameters (suspension and mass
factors, car-body flexibility: :mod:`vehicles.linear_effects`) shape their matrices.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from vbi.config import ScenarioError
from vbi.contact.radial import IWTCM_C_NS_PER_M, IWTCM_K1_N_PER_M, IWTCM_K2_N_PER_M2, RadialLaw
from vbi.motion import FixedLoadsMotion, LinearVehicleMotion
from vbi.systems.linear_vehicle import LinearVehicle, LinearVehicleModel
from vbi.systems.moving_loads import MovingLoads
from vbi.systems.vehicle_kind import (
    CONTACT_SUMMARY,
    LoggedPort,
    Reach,
    SummaryQuantity,
    VehicleHandles,
    VehicleKind,
    VehicleSetup,
)
from vbi.systems.vertical_vbi import VerticalVbi
from vbi.systems.wheel_track import WheelTrackContact
from vbi.track.contact_profile import contact_profile
from vehicles.coach_seed002 import CoachParameters, coach_seed002_vertical
from vehicles.linear_effects import LinearEffectParameters, apply_linear_effects
from vehicles.linear_models import LINEAR_VEHICLES
from vehicles.linear_train import prepare_train

#: the load spread by the rail and sleepers (vbi.track.load_spread), read by every vertical kind
SPREAD_KEYS = frozenset({"track.load_spread_m", "track.load_spread_kernel"})

#: scenario keys read by the linear kinds (the radial law, the wheel defects, the irregularity)
LINEAR_KEYS = frozenset(
    {
        "contact.law",
        "contact.stiffness_N_per_m",
        "contact.quadratic_stiffness_N_per_m2",
        "contact.damping_Ns_per_m",
        "contact.hertz_G_m_per_N23",
        "contact.no_tension",
        "contact.wheel_out_of_round",
        "contact.wheel_flats",
        "irregularity",
        *SPREAD_KEYS,
    }
)


def build_contact_law(cfg, vehicle: LinearVehicleModel) -> RadialLaw:
    """Radial law for all contacts: ``[contact]`` keys (``cfg``, a
    :class:`vbi.scenario.ContactConfig`) override the vehicle's own values."""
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


def _unit_suffix(dof: str, kind: str) -> str:
    rot = dof.endswith("pitch") or dof.endswith("roll") or dof.endswith("yaw")
    return {"disp": "rad" if rot else "m", "acc": "rad_per_s2" if rot else "mps2"}[kind]


def _position_columns(names: list[str]) -> list[str]:
    """The contact points' arc lengths [m] and speeds [m/s]."""
    return [f"contact_{k}_position_m" for k in names] + [f"contact_{k}_speed_mps" for k in names]


# --- moving force -------------------------------------------------------------------------


@dataclass(frozen=True)
class NoParameters:
    """A kind without ``[vehicle.parameters]`` (the moving force takes ``vehicle.loads_N``)."""


@dataclass(frozen=True)
class AxleLoads:
    """The axles of a moving force: loads [N] (the group load factors applied), distances
    behind the first [m] and the direction of travel (1 or -1)."""

    loads_N: np.ndarray
    offsets_m: np.ndarray
    direction: int = 1


def group_factors(n_axles: int, groups: dict, factors: dict) -> np.ndarray:
    """Factor of each axle [-] from ``vehicle.axle_groups`` and ``vehicle.group_load_factors``
    (an axle in no group, or in a group without a factor: 1).

    Raises
    ------
    ScenarioError
        An axle index out of range, an axle in two groups, a factor on an undeclared group.
    """
    out = np.ones(n_axles)
    owner: dict[int, str] = {}
    for name, axles in groups.items():
        for k in axles:
            if not 0 <= k < n_axles:
                raise ScenarioError(
                    f"vehicle.axle_groups.{name} = {list(axles)}: axle {k} is out of range: the "
                    f"vehicle has {n_axles} axles (vehicle.loads_N), allowed 0..{n_axles - 1}"
                )
            if k in owner:
                raise ScenarioError(
                    f"vehicle.axle_groups.{name} = {list(axles)}: axle {k} is already in group "
                    f"{owner[k]!r}: an axle belongs to one group at most"
                )
            owner[k] = name
    for name, f in factors.items():
        if name not in groups:
            raise ScenarioError(
                f"vehicle.group_load_factors.{name} = {f!r}: no such group in "
                f"vehicle.axle_groups (declared: {', '.join(groups) or 'none'})"
            )
        out[list(groups[name])] = f
    return out


def _prepare_loads(params: NoParameters, vehicle) -> AxleLoads:
    if not vehicle.loads_N:
        raise ScenarioError("vehicle.loads_N is required for vehicle.kind = 'moving_force'")
    if vehicle.offsets_m and len(vehicle.offsets_m) != len(vehicle.loads_N):
        raise ScenarioError(
            f"vehicle.offsets_m has {len(vehicle.offsets_m)} entries but vehicle.loads_N has "
            f"{len(vehicle.loads_N)}: give one offset per load"
        )
    loads = np.asarray(vehicle.loads_N, dtype=float)
    offsets = np.asarray(vehicle.offsets_m or np.zeros(loads.size), dtype=float)
    if vehicle.axle_groups or vehicle.group_load_factors:
        loads = loads * group_factors(loads.size, vehicle.axle_groups, vehicle.group_load_factors)
    return AxleLoads(loads, offsets, vehicle.direction)


def _axle_names(axles: AxleLoads) -> list[str]:
    return [f"axle{k + 1}" for k in range(axles.loads_N.size)]


def _moving_force_columns(axles: AxleLoads) -> dict[str, list[str]]:
    """The logged columns of a moving force, by logged output."""
    names = _axle_names(axles)
    return {
        "contact_position": _position_columns(names),
        "contact_force": [f"contact_{k}_deck_force_N" for k in names],
    }


def _build_moving_force(builder: DiagramBuilder, setup: VehicleSetup) -> VehicleHandles:
    axles, v_cfg = setup.prepared, setup.vehicle
    # direction -1: start_m is measured from the far end of the bridge (none: s = 0)
    far_end = setup.modal.length_m if setup.modal is not None else 0.0
    vehicle = builder.AddNamedSystem(
        "vehicle",
        MovingLoads(
            axles.loads_N,
            axles.offsets_m,
            v_cfg.speed_mps,
            v_cfg.start_m,
            direction=axles.direction,
            far_end_m=far_end,
        ),
    )
    columns = _moving_force_columns(axles)
    logged = {
        "contact_position": LoggedPort(vehicle.contact_points_port, columns["contact_position"]),
        "contact_force": LoggedPort(vehicle.deck_forces_port, columns["contact_force"]),
    }
    names = _axle_names(axles)
    return VehicleHandles(
        vehicle=vehicle,
        contact=None,
        contact_names=names,
        contact_points=vehicle.contact_points_port,
        deck_forces=vehicle.deck_forces_port,
        deck_kinematics=None,
        interface="vertical",
        logged=logged,
        motion=FixedLoadsMotion(),
        model=axles,
        summary=CONTACT_SUMMARY,
    )


MOVING_FORCE = VehicleKind(
    name="moving_force",
    description=(
        "constant axle loads moving at the speed (vehicle.loads_N, vehicle.offsets_m; "
        "vehicle.axle_groups and group_load_factors, vehicle.direction)"
    ),
    parameters=NoParameters,
    prepare=_prepare_loads,
    build=_build_moving_force,
    reach=lambda axles: Reach(0.0, float(np.max(axles.offsets_m)), float(np.max(axles.offsets_m))),
    scenario_keys=frozenset(
        {
            "vehicle.loads_N",
            "vehicle.offsets_m",
            "vehicle.axle_groups",
            "vehicle.group_load_factors",
            "vehicle.direction",
            *SPREAD_KEYS,
        }
    ),
    n_dofs=lambda axles: 0,
    columns=lambda axles, profile: _flat(_moving_force_columns(axles)),
    # the forces depend on time only: the modal response is integrated exactly
    # (vbi.moving_force_route)
    default_integrator="exponential_rk4",
)


# --- linear vehicles ----------------------------------------------------------------------


def _linear_reach(model: LinearVehicleModel) -> Reach:
    last = float(np.max(model.contact_offsets_m))
    return Reach(ahead_m=1.0, behind_m=last + 1.0, last_contact_m=last)


_COMPOSED = ContextVar("linear_kinds_composed", default=False)


@contextmanager
def composed_systems() -> Iterator[None]:
    """Within this block the linear kinds build three systems (:class:`LinearVehicle`,
    :class:`WheelTrackContact` and the assembly's :class:`~vbi.systems.modal_bridge.ModalBridge`)
    instead of the fused :class:`~vbi.systems.vertical_vbi.VerticalVbi`: the same equations
    by the route of the separate systems, for comparisons and benchmarks."""
    token = _COMPOSED.set(True)
    try:
        yield
    finally:
        _COMPOSED.reset(token)


def _build_linear(builder: DiagramBuilder, setup: VehicleSetup) -> VehicleHandles:
    """The linear vehicle, its contacts and (unless :func:`composed_systems`) the bridge in
    one :class:`VerticalVbi`."""
    model, v_cfg = setup.prepared, setup.vehicle
    law = build_contact_law(setup.contact, model)
    # the track irregularity, plus the wheel defects of [contact] under their wheels
    profile = contact_profile(
        setup.irregularity,
        v_cfg.start_m - model.contact_offsets_m,
        setup.contact.wheel_out_of_round,
        setup.contact.wheel_flats,
        list(model.contact_names),
        getattr(model, "wheel_radius_m", None) or LinearEffectParameters.wheel_radius_m,
    )
    sides = getattr(model, "contact_sides", None)
    if _COMPOSED.get() or setup.modal is None or setup.irregularity_input:
        return _build_linear_composed(builder, setup, law, profile)
    r0 = _start_irregularity(profile, model, v_cfg.start_m, sides)
    vbi = builder.AddNamedSystem(
        "vbi",
        VerticalVbi(
            model,
            law,
            setup.modal,
            speed_mps=v_cfg.speed_mps,
            start_m=v_cfg.start_m,
            gravity_mps2=setup.gravity_mps2,
            profile=profile,
            sides=sides,
        ),
    )
    return VehicleHandles(
        vehicle=vbi,
        contact=vbi,
        contact_names=list(model.contact_names),
        contact_points=vbi.contact_points_port,
        deck_forces=vbi.deck_forces_port,
        deck_kinematics=None,
        interface="vertical",
        logged=_linear_logged(vbi, vbi, model, profile),
        motion=LinearVehicleMotion(vbi, law, setup.gravity_mps2, r0),
        model=model,
        bridge=vbi,
        summary=_linear_summary(model),
    )


def _start_irregularity(profile, model: LinearVehicleModel, start_m: float, sides) -> np.ndarray:
    """Irregularity [m] under each contact at the start (the Newton start of the motion)."""
    if profile is None:
        return np.zeros(model.n_contacts)
    s0 = start_m - model.contact_offsets_m.astype(float)
    side = np.zeros(model.n_contacts, dtype=int) if sides is None else np.asarray(sides, int)
    return np.asarray(profile.vertical(s0, side)[0], dtype=float)


def _build_linear_composed(
    builder: DiagramBuilder, setup: VehicleSetup, law, profile
) -> VehicleHandles:
    model, v_cfg = setup.prepared, setup.vehicle
    vehicle = builder.AddNamedSystem(
        "vehicle",
        LinearVehicle(
            model, speed_mps=v_cfg.speed_mps, start_m=v_cfg.start_m, gravity_mps2=setup.gravity_mps2
        ),
    )
    contact = builder.AddNamedSystem(
        "contact",
        WheelTrackContact(
            law,
            model.n_contacts,
            profile=profile,
            sides=getattr(model, "contact_sides", None),
            irregularity_input=setup.irregularity_input,
        ),
    )
    builder.Connect(vehicle.contact_points_port, contact.contact_points_port)
    builder.Connect(vehicle.wheel_kinematics_port, contact.wheel_kinematics_port)
    builder.Connect(contact.wheel_forces_port, vehicle.wheel_forces_port)
    return VehicleHandles(
        vehicle=vehicle,
        contact=contact,
        contact_names=list(model.contact_names),
        contact_points=vehicle.contact_points_port,
        deck_forces=contact.deck_forces_port,
        deck_kinematics=contact.deck_kinematics_port,
        interface="vertical",
        logged=_linear_logged(vehicle, contact, model, profile),
        motion=LinearVehicleMotion(
            vehicle,
            law,
            setup.gravity_mps2,
            _start_irregularity(
                profile, model, v_cfg.start_m, getattr(model, "contact_sides", None)
            ),
        ),
        model=model,
        irregularity_input=contact.irregularity_input_port,
        summary=_linear_summary(model),
    )


def _linear_columns(model: LinearVehicleModel, profile: bool) -> dict[str, list[str]]:
    """The logged columns of a linear vehicle and its contacts, by logged output (the
    irregularity under each contact with a ``profile``)."""
    names = list(model.contact_names)
    dofs = model.dof_names
    columns = {
        "contact_position": _position_columns(names),
        "vehicle_displacement": [f"vehicle_{d}_{_unit_suffix(d, 'disp')}" for d in dofs],
        "vehicle_acceleration": [
            f"vehicle_{d}_acceleration_{_unit_suffix(d, 'acc')}" for d in dofs
        ],
        "contact_force": [f"contact_{k}_force_N" for k in names],
        "contact_deflection": [f"contact_{k}_deflection_m" for k in names],
        "contact_status": [f"contact_{k}_in_contact" for k in names],
    }
    if profile:
        columns["irregularity"] = [f"contact_{k}_irregularity_m" for k in names]
    for key, unit in _SENSOR_UNITS.items() if model.sensor_names else ():
        columns[f"vehicle_sensor_{key}"] = [
            f"vehicle_sensor_{k}_{key}_{unit}" for k in model.sensor_names
        ]
    return columns


#: the point sensors' logged quantities and their units
_SENSOR_UNITS = {"displacement": "m", "velocity": "mps", "acceleration": "mps2"}


def _flat(columns: dict[str, list[str]]) -> list[str]:
    return [c for names in columns.values() for c in names]


def _linear_logged(vehicle, contact, model: LinearVehicleModel, profile) -> dict[str, LoggedPort]:
    """The logged outputs of a linear vehicle and its contacts (``vehicle`` and ``contact`` may
    be one fused system: the ports have the same names)."""
    ports = {
        "contact_position": vehicle.contact_points_port,
        "vehicle_displacement": vehicle.displacements_port,
        "vehicle_acceleration": vehicle.accelerations_port,
        "contact_force": contact.wheel_forces_port,
        "contact_deflection": contact.contact_deflections_port,
        "contact_status": contact.contact_status_port,
        "irregularity": getattr(contact, "irregularity_port", None),
        "vehicle_sensor_displacement": getattr(vehicle, "vehicle_sensor_displacements_port", None),
        "vehicle_sensor_velocity": getattr(vehicle, "vehicle_sensor_velocities_port", None),
        "vehicle_sensor_acceleration": getattr(vehicle, "vehicle_sensor_accelerations_port", None),
    }
    return {
        key: LoggedPort(ports[key], names)
        for key, names in _linear_columns(model, profile is not None).items()
    }


def _linear_summary(model: LinearVehicleModel) -> tuple[SummaryQuantity, ...]:
    """The largest |acceleration| of the first DOF (the car body's bounce; absent when that
    DOF is a rotation, whose column is in rad/s^2), then the contacts' quantities."""
    col = f"vehicle_{model.dof_names[0]}_acceleration_mps2"
    first = SummaryQuantity(
        "vehicle_max_abs_acceleration_mps2", "m/s^2", "vehicle_acceleration", "max_abs", (col,)
    )
    return (first, *CONTACT_SUMMARY)


def with_sensors(model: LinearVehicleModel, params) -> LinearVehicleModel:
    """``model`` with the point sensors of ``params.sensors`` (the
    :class:`~vehicles.linear_effects.LinearEffectParameters` key), checked against its DOFs."""
    sensors = getattr(params, "sensors", None)
    if not sensors:
        return model
    try:
        return dataclasses.replace(model, sensors=dict(sensors))
    except ValueError as exc:
        raise ScenarioError(str(exc)) from None


def _prepare_linear(params, make: Callable[..., LinearVehicleModel]) -> LinearVehicleModel:
    """One vehicle of a linear kind, or the train of ``params.cars``
    (:mod:`vehicles.linear_train`), each car with its sensors and effect keys."""

    def car(p) -> LinearVehicleModel:
        return apply_linear_effects(with_sensors(make(p), p), p)

    return prepare_train(params, car) if getattr(params, "cars", None) else car(params)


def linear_kind(
    name: str, description: str, parameters: type, make: Callable[..., LinearVehicleModel]
) -> VehicleKind:
    """The :class:`VehicleKind` of a linear vehicle whose parameters ``make`` turns into a
    :class:`~vbi.systems.linear_vehicle.LinearVehicleModel` with the parameters' point sensors;
    the effect keys of the parameters (:mod:`vehicles.linear_effects`) are applied to it."""
    return VehicleKind(
        name=name,
        description=description,
        parameters=parameters,
        # sensors first: a flexible body adds its bending entry to every sensor row
        prepare=lambda params, vehicle: _prepare_linear(params, make),
        build=_build_linear,
        reach=_linear_reach,
        scenario_keys=LINEAR_KEYS,
        n_dofs=lambda model: model.n_dofs,
        columns=lambda model, profile: _flat(_linear_columns(model, profile)),
        # the bridge modes exact, the vehicle and its contacts explicit (vbi.exponential)
        default_integrator="exponential_rk4",
    )


_DESCRIPTIONS = {
    "sprung_mass": "moving sprung mass (Yang & Yau 1997)",
    "quarter_car": "quarter car: body on a suspension on a wheel",
    "bogie_4dof": "2D bogie / half car: frame bounce and pitch, two axles",
    "railway_car_10dof": "10-DOF railway car of seed 004 (Hertz wheels)",
    "linear": "any linear vehicle given by its matrices",
    "coach_seed002": "17-DOF coach of seed 002 (vertical: body, bogies, wheelsets; two rails)",
}

#: the vertical-plane kinds, in the order of ``vbi keys``
KINDS = (
    MOVING_FORCE,
    *(
        linear_kind(kind, _DESCRIPTIONS[kind], params_cls, make)
        for kind, (params_cls, make) in {
            **LINEAR_VEHICLES,
            "coach_seed002": (CoachParameters, coach_seed002_vertical),
        }.items()
    ),
)

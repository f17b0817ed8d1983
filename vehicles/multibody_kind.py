"""One mechanism for every multibody (MultibodyPlant) vehicle kind on a 3D alignment.

A multibody kind is its parameter dataclass, an ``add`` function that puts the plant and its
:class:`~vbi.systems.tyre_contact.TyreTrackContact` in a ``DiagramBuilder`` (the rubber-tyred
bogie of :mod:`vehicles.bogie3d`, the suspended monorail train of
:mod:`vehicles.suspended_monorail_train`) and its reach along the track. :func:`multibody_kind`
turns them into a :class:`~vbi.systems.vehicle_kind.VehicleKind`: the 3D deck interface, the
logged outputs (tyre forces, contact status, joint positions, rates and accelerations, and the
point accelerations of the vehicle's ``sensor_points()``) and the
:class:`~vbi.motion.MultibodyMotion` of the prescribed-travel servo.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from pydrake.multibody.tree import JointIndex
from pydrake.systems.framework import DiagramBuilder

from vbi.motion import MultibodyMotion
from vbi.sensors_3d import PointAccelerometers
from vbi.systems.vehicle_kind import (
    CONTACT_SUMMARY,
    LoggedPort,
    Reach,
    SummaryQuantity,
    VehicleHandles,
    VehicleKind,
    VehicleSetup,
)
from vehicles.bogie3d import tyre_model_from_config

#: scenario keys read by every multibody kind
MULTIBODY_KEYS = frozenset(
    {
        "contact.tyre_model",
        "contact.tyre_radial_stiffness_N_per_m",
        # the alignment (not the load spread of the vertical kinds)
        "track.segments",
        "track.start_heading_rad",
        "track.design_speed_kmh",
        "irregularity",
        "irregularity.lateral_psd",
        "irregularity.lateral_same_left_right",
        "irregularity.lateral_seed",
        "irregularity.stabilizing_psd",
        "simulation.steady_start",
    }
)


#: read by the multibody kinds with the tyre effects (``tyre_effects=True``): out-of-round
#: tyres and a quadratic radial stiffness of the linear and FIALA tyres
TYRE_EFFECT_KEYS = frozenset(
    {"contact.wheel_out_of_round", "contact.tyre_quadratic_stiffness_N_per_m2"}
)


def joint_names(plant) -> list[str]:
    """Names of the plant's single-DOF joints in generalized-coordinate order."""
    joints = []
    for i in range(plant.num_joints()):
        j = plant.get_joint(JointIndex(i))
        if j.num_positions() == 1:
            joints.append((j.position_start(), j.name()))
    return [n for _, n in sorted(joints)]


def _logged(builder: DiagramBuilder, vehicle) -> dict[str, LoggedPort]:
    plant, contact = vehicle.plant, vehicle.contact
    names = list(vehicle.tyre_names)
    joints = [plant.GetJointByName(n) for n in joint_names(plant)]

    def unit(j, rot: str, lin: str) -> str:
        return rot if j.type_name() == "revolute" else lin

    logged = {
        "tyre_forces": LoggedPort(
            contact.tyre_forces_port,
            [f"tyre_{n}_{c}" for c in ("Fx_N", "Fy_N", "Fz_N", "Mz_Nm") for n in names],
        ),
        "contact_status": LoggedPort(
            contact.contact_status_port, [f"tyre_{n}_in_contact" for n in names]
        ),
        "vehicle_positions": LoggedPort(
            plant.get_state_output_port(),
            [f"vehicle_{j.name()}_{unit(j, 'rad', 'm')}" for j in joints]
            + [f"vehicle_{j.name()}_rate_{unit(j, 'radps', 'mps')}" for j in joints],
        ),
        "vehicle_acceleration": LoggedPort(
            plant.get_generalized_acceleration_output_port(),
            [f"vehicle_{j.name()}_acceleration_{unit(j, 'rad_per_s2', 'mps2')}" for j in joints],
        ),
    }
    if hasattr(vehicle, "sensor_points"):
        chains = vehicle.sensor_chains() if hasattr(vehicle, "sensor_chains") else None
        meters = builder.AddNamedSystem(
            "vehicle_accelerometers",
            PointAccelerometers(plant, vehicle.sensor_points(), chains=chains),
        )
        meters.connect(builder, plant)
        logged["vehicle_point_acceleration"] = LoggedPort(
            meters.output_port, meters.column_names("vehicle_")
        )
    return logged


def _has(name: str, role: str) -> bool:
    """``role`` is a ``_``-separated part of the tyre or point ``name`` (``drive`` in
    ``front_drive_left``, ``body_cg`` in ``car1_body_cg``)."""
    return f"_{role}_" in f"_{name}_"


def _summary(tyres: list[str], points: list[str]) -> tuple[SummaryQuantity, ...]:
    """Seed 003's output quantities of a tyred vehicle (its driving and guide tyres by the
    names the vehicle gives them; the car-body floor, car-body CoM and bogie accelerometers of
    its ``sensor_points()``), after the contacts' lift-off fraction."""
    drive = [n for n in tyres if _has(n, "drive")]
    guide = [n for n in tyres if _has(n, "guide")]

    def tyre(names: list[str], component: str) -> tuple[str, ...]:
        return tuple(f"tyre_{n}_{component}" for n in names)

    def point(role: str, direction: str, unit: str) -> tuple[str, ...]:
        return tuple(
            f"vehicle_{p}_{direction}_acceleration_{unit}" for p in points if _has(p, role)
        )

    forces, meters = "tyre_forces", "vehicle_point_acceleration"
    out = [
        *CONTACT_SUMMARY,
        SummaryQuantity("driving_tyre_max_radial_force_N", "N", forces, "max", tyre(drive, "Fz_N")),
        SummaryQuantity("driving_tyre_min_radial_force_N", "N", forces, "min", tyre(drive, "Fz_N")),
        SummaryQuantity(
            "driving_tyre_max_radial_force_amplitude_N", "N", forces, "max_half_range",
            tyre(drive, "Fz_N"),
        ),
        SummaryQuantity("guide_tyre_max_radial_force_N", "N", forces, "max", tyre(guide, "Fz_N")),
        SummaryQuantity(
            "driving_tyre_max_abs_side_force_N", "N", forces, "max_abs", tyre(drive, "Fy_N")
        ),
        SummaryQuantity(
            "driving_tyre_max_abs_aligning_torque_Nm", "N m", forces, "max_abs",
            tyre(drive, "Mz_Nm"),
        ),
    ]  # fmt: skip
    for name, role, direction, unit, units in (
        ("car_body_floor", "floor", "vertical", "mps2", "m/s^2"),
        ("car_body_floor", "floor", "lateral", "mps2", "m/s^2"),
        ("car_body", "body_cg", "roll", "radps2", "rad/s^2"),
        ("car_body", "body_cg", "pitch", "radps2", "rad/s^2"),
        ("bogie", "bogie", "vertical", "mps2", "m/s^2"),
    ):
        out.append(
            SummaryQuantity(
                f"{name}_max_abs_{direction}_acceleration_{unit}", units, meters, "max_abs",
                point(role, direction, unit),
            )
        )  # fmt: skip
    return tuple(out)


def multibody_kind(
    name: str,
    description: str,
    parameters: type,
    add: Callable[..., Any],
    reach: Callable[[Any], tuple[float, float]],
    n_dofs: Callable[[Any], int] | None = None,
    default_tyre_model: str = "iwtcm",
    tyre_effects: bool = False,
    summary: Callable[[Any, Any], dict[str, float]] | None = None,
) -> VehicleKind:
    """The :class:`VehicleKind` of a multibody vehicle.

    Parameters
    ----------
    name, description : str
        ``vehicle.kind`` value and its one-line description.
    parameters : type
        Dataclass of ``[vehicle.parameters]``.
    add : callable
        ``add(builder, alignment, params, *, speed_mps, start_m, tyre_model,
        radial_stiffness_N_per_m, irregularity, gravity_mps2)`` -> vehicle handle with
        ``plant``, ``contact`` (a ``TyreTrackContact``), ``tyre_names``, ``set_pose_on_track``,
        ``set_travel_velocity`` and optionally ``sensor_points()`` (and ``sensor_chains()``:
        the six-joint chains of the sensor bodies, for the accelerometers' closed form).
    reach : callable
        ``params -> (ahead, behind)``: how far the contacts (plus a margin) reach ahead of and
        behind ``vehicle.start_m`` [m]; the default run ends when the last one is ``behind``
        past the bridge end.
    n_dofs : callable, optional
        ``params -> int``: the plant's degrees of freedom (for the size estimate of the
        validation pass, before the plant is built).
    default_tyre_model : str
        ``contact.tyre_model`` when the scenario leaves it unset.
    tyre_effects : bool
        ``add`` takes ``wheel_out_of_round`` (the ``contact.wheel_out_of_round`` tables, tyre
        names as ``wheel``: :mod:`vbi.systems.tyre_defects`) and ``radial_quadratic_N_per_m2``
        (``contact.tyre_quadratic_stiffness_N_per_m2``); the kind then reads those keys.
    summary : callable, optional
        ``summary(data, vehicle) -> dict``: the kind's own summary quantities
        (:attr:`VehicleKind.summary`; default none).
    """

    def build(builder: DiagramBuilder, setup: VehicleSetup) -> VehicleHandles:
        tyre_model, stiffness = tyre_model_from_config(setup.contact, default_tyre_model)
        extra = {}
        if tyre_effects and setup.contact.wheel_out_of_round:
            extra["wheel_out_of_round"] = list(setup.contact.wheel_out_of_round)
        k2 = getattr(setup.contact, "tyre_quadratic_stiffness_N_per_m2", None)
        if tyre_effects and k2 is not None:
            extra["radial_quadratic_N_per_m2"] = float(k2)
        vehicle = add(
            builder,
            setup.alignment,
            setup.prepared,
            speed_mps=setup.vehicle.speed_mps,
            start_m=setup.vehicle.start_m,
            tyre_model=tyre_model,
            radial_stiffness_N_per_m=stiffness,
            irregularity=setup.irregularity,
            gravity_mps2=setup.gravity_mps2,
            **extra,
        )
        c = vehicle.contact
        logged = _logged(builder, vehicle)
        points = list(vehicle.sensor_points()) if hasattr(vehicle, "sensor_points") else []
        return VehicleHandles(
            vehicle=vehicle.plant,
            contact=c,
            contact_names=list(vehicle.tyre_names),
            contact_points=c.contact_points_port,
            deck_forces=c.deck_loads_port,
            deck_kinematics=c.deck_kinematics_port,
            interface="3d",
            logged=logged,
            motion=MultibodyMotion(vehicle),
            model=vehicle,
            summary=_summary(list(vehicle.tyre_names), points),
        )

    def kind_reach(params) -> Reach:
        ahead, behind = reach(params)
        return Reach(ahead_m=ahead, behind_m=behind, last_contact_m=behind)

    return VehicleKind(
        name=name,
        description=description,
        parameters=parameters,
        build=build,
        reach=kind_reach,
        needs_alignment=True,
        multibody=True,
        scenario_keys=MULTIBODY_KEYS | TYRE_EFFECT_KEYS if tyre_effects else MULTIBODY_KEYS,
        n_dofs=n_dofs,
        **({"summary": summary} if summary is not None else {}),
        # what the 3D examples run (a stable step for the bridge: vbi.run_plan)
        default_integrator="runge_kutta3",
    )

"""Scenario -> Drake Diagram for multibody vehicles on a 3D alignment (a rubber-tyred bogie, the
suspended monorail train).

The wiring::

    plant.state ---------------> tyre_contact.plant_state
    tyre_contact.generalized_forces -> plant.applied_generalized_force
    tyre_contact.contact_points --> bridge.contact_points
    bridge.deck_kinematics_3d ---> tyre_contact.deck_kinematics
    tyre_contact.deck_loads -----> bridge.deck_loads_3d

A bridge with vertical modes only is joined through two constant gains (vertical rows of the
deck loads in, vertical deck kinematics out). The alignment comes from ``[track]``, from a
library bridge's own line, or is a straight track.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, MatrixGain

from vbi.config import ScenarioError, choice, from_table, value
from vbi.diagram import CoupledModel, LoggedPort, build_irregularity, build_modal_model
from vbi.motion import MultibodyMotion
from vbi.scenario import Scenario
from vbi.sensors_3d import PointAccelerometers
from vbi.systems.modal_bridge import ModalBridge
from vbi.track.geometry import Alignment, Arc, Clothoid, Straight, equilibrium_cant
from vehicles.bogie3d import BogieParameters, add_bogie, connect_bridge, tyre_model_from_config
from vehicles.suspended_monorail import add_train
from vehicles.suspended_monorail import connect_bridge as connect_train_bridge
from vehicles.suspended_monorail_params import LOAD_CASES, SMSParameters

_SEGMENT_KEYS = {
    "straight": {"type", "length_m", "cant_rad"},
    "arc": {"type", "length_m", "radius_m", "direction", "cant_rad"},
    "clothoid": {
        "type",
        "length_m",
        "radius_start_m",
        "radius_end_m",
        "direction",
        "cant_start_rad",
        "cant_end_rad",
    },
}


def _segment(seg: dict, i: int):
    key = f"track.segments[{i}]"
    if not isinstance(seg, dict) or seg.get("type") not in _SEGMENT_KEYS:
        raise ScenarioError(
            f"{key}.type = {seg.get('type') if isinstance(seg, dict) else seg!r}: use one of "
            + ", ".join(repr(k) for k in _SEGMENT_KEYS)
        )
    kind = seg["type"]
    unknown = sorted(set(seg) - _SEGMENT_KEYS[kind])
    if unknown:
        raise ScenarioError(
            f"{key}.{unknown[0]}: unknown key for a {kind}; allowed "
            + ", ".join(sorted(_SEGMENT_KEYS[kind]))
        )
    args = {k: (math.inf if v == "inf" else v) for k, v in seg.items() if k != "type"}
    try:
        if kind == "straight":
            return Straight(**args)
        if kind == "arc":
            return Arc(**args)
        return Clothoid(**args)
    except (TypeError, ValueError) as exc:
        raise ScenarioError(f"{key}: {exc}") from None


def build_alignment(scenario: Scenario) -> Alignment:
    """The alignment the vehicle runs on (see the module docstring)."""
    track = scenario.track
    if track.segments:
        segments = [_segment(seg, i) for i, seg in enumerate(track.segments)]
        speed = None if track.design_speed_kmh is None else track.design_speed_kmh / 3.6
        try:
            return Alignment(
                segments, start_heading_rad=track.start_heading_rad, design_speed_mps=speed
            )
        except ValueError as exc:
            raise ScenarioError(f"track.segments: {exc}") from None
    if scenario.bridge.kind == "library":
        from bridges.library import get_bridge

        return get_bridge(scenario.bridge.name).alignment()
    length = sum(scenario.bridge.spans_m) + 200.0
    return Alignment([Straight(length)], start_xyz_m=(-100.0, 0.0, 0.0))


def equilibrium_cant_rad(speed_kmh: float, radius_m: float) -> float:
    """``atan(V^2 / (g R))`` [rad] for a speed in km/h (seed 001 eq 17)."""
    return float(equilibrium_cant(speed_kmh / 3.6, radius_m))


@dataclass(frozen=True)
class SMSTrainParameters(SMSParameters):
    """:class:`~vehicles.suspended_monorail_params.SMSParameters` plus the train's make-up:
    the keys of ``[vehicle.parameters]`` for ``vehicle.kind = 'sms_train'``."""

    n_cars: int = value("number of coupled cars (seed 003: 2)", 2, ge=1)
    load: str = choice("load case: 'empty' (AW0) or 'normal'", LOAD_CASES, "normal")


@dataclass(frozen=True)
class MultibodyKind:
    """How :func:`build_multibody_model` builds one multibody vehicle kind.

    Attributes
    ----------
    params_cls : type
        Dataclass of ``[vehicle.parameters]``.
    add : callable
        ``add(builder, alignment, params, *, speed_mps, start_m, tyre_model,
        radial_stiffness_N_per_m, irregularity, gravity_mps2)`` -> vehicle handle (with
        ``plant``, ``contact``, ``tyre_names``, ``set_pose_on_track``, ``set_travel_velocity``).
    reach_m : callable
        ``params -> (ahead, behind)``: how far the vehicle's contacts (plus a margin) reach ahead
        of and behind ``vehicle.start_m`` [m]; the default run ends when the last contact is
        ``behind`` past the bridge end.
    connect : callable
        ``connect(builder, vehicle, bridge)`` for a 3D bridge.
    """

    params_cls: type
    add: Callable[..., Any]
    reach_m: Callable[[Any], tuple[float, float]]
    connect: Callable[..., None]


def _add_bogie(builder, alignment, params, **kw):
    return add_bogie(builder, alignment, params, **kw)


def _add_sms_train(builder, alignment, params, **kw):
    return add_train(builder, alignment, params, n_cars=params.n_cars, load=params.load, **kw)


def _bogie_reach(p) -> tuple[float, float]:
    r = 2.0 * p.driving_half_wheelbase_m + 2.0
    return r, r


def _train_reach(p) -> tuple[float, float]:
    # start_m is the lead car body's centre: the front tyres are bogie_half_distance +
    # driving_half_wheelbase ahead of it, the last ones (n - 1) car spacings more behind
    ends = p.bogie_half_distance_m + p.driving_half_wheelbase_m
    return ends + 2.0, (p.n_cars - 1) * p.car_spacing_m + ends + 2.0


#: multibody vehicle kind -> how to build it
MULTIBODY_KINDS = {
    "bogie_3d": MultibodyKind(BogieParameters, _add_bogie, _bogie_reach, connect_bridge),
    "sms_train": MultibodyKind(
        SMSTrainParameters, _add_sms_train, _train_reach, connect_train_bridge
    ),
}
#: multibody vehicle kind -> its parameter dataclass
MULTIBODY_PARAMETERS = {k: v.params_cls for k, v in MULTIBODY_KINDS.items()}


def build_multibody_model(scenario: Scenario) -> CoupledModel:
    """Build the coupled Diagram of a multibody-vehicle scenario (``vehicle.kind`` one of
    :data:`MULTIBODY_KINDS`: ``'bogie_3d'``, ``'sms_train'``).

    Logged outputs: bridge sensor displacements and accelerations (vertical, and lateral for a
    3D bridge), tyre forces per tyre (``tyre_<name>_Fx_N`` longitudinal, ``_Fy_N`` side,
    ``_Fz_N`` radial, ``_Mz_Nm`` aligning torque), contact status, joint positions, rates and
    accelerations and, for vehicles with ``sensor_points()``, the point accelerations of
    :class:`~vbi.sensors_3d.PointAccelerometers` (``vehicle_<point>_vertical_acceleration_mps2``
    ... in the body frame).

    Returns
    -------
    CoupledModel
        With ``vehicle`` the plant, ``contact`` the tyre-track contact and ``motion`` a
        :class:`~vbi.motion.MultibodyMotion` (static equilibrium at rest, then travel speed).
    """
    v_cfg, sim = scenario.vehicle, scenario.simulation
    kind = MULTIBODY_KINDS[v_cfg.kind]
    modal = build_modal_model(scenario.bridge, scenario.base_dir)
    alignment = build_alignment(scenario)
    params = from_table(kind.params_cls, v_cfg.parameters, "vehicle.parameters")
    tyre_model, stiffness = tyre_model_from_config(scenario.contact)
    speed = v_cfg.speed_mps
    ahead, behind = kind.reach_m(params)
    duration = sim.duration_s
    if duration is None:
        duration = (modal.length_m - v_cfg.start_m + behind) / speed
        if duration <= 0:
            raise ScenarioError(
                f"vehicle.start_m = {v_cfg.start_m} puts the vehicle past the bridge end "
                f"({modal.length_m} m): give simulation.duration_s or a smaller start"
            )
    profile = build_irregularity(
        scenario.irregularity,
        scenario.base_dir,
        v_cfg.start_m - behind,
        v_cfg.start_m + speed * duration + ahead,
    )
    builder = DiagramBuilder()
    vehicle = kind.add(
        builder,
        alignment,
        params,
        speed_mps=speed,
        start_m=v_cfg.start_m,
        tyre_model=tyre_model,
        radial_stiffness_N_per_m=stiffness,
        irregularity=profile,
        gravity_mps2=sim.gravity_mps2,
    )
    names = list(vehicle.tyre_names)
    nt = len(names)
    directions = tuple(
        d for d in ("vertical", "lateral", "torsion") if getattr(modal, d) is not None
    )
    bridge = builder.AddNamedSystem("bridge", ModalBridge(modal, nt, directions=directions))
    if len(directions) > 1:
        kind.connect(builder, vehicle, bridge)
    else:  # vertical-only bridge: vertical rows of the loads in, vertical kinematics out
        c = vehicle.contact
        eye, zero = np.eye(nt), np.zeros((nt, nt))
        loads = builder.AddNamedSystem("vertical_loads", MatrixGain(np.hstack([eye, zero, zero])))
        kin = np.zeros((6 * nt, 2 * nt))
        kin[:nt, :nt] = eye
        kin[3 * nt : 4 * nt, nt:] = eye
        expand = builder.AddNamedSystem("deck_kinematics_3d", MatrixGain(kin))
        builder.Connect(c.contact_points_port, bridge.contact_points_port)
        builder.Connect(c.deck_loads_port, loads.get_input_port())
        builder.Connect(loads.get_output_port(), bridge.deck_forces_port)
        builder.Connect(bridge.deck_kinematics_port, expand.get_input_port())
        builder.Connect(expand.get_output_port(), c.deck_kinematics_port)

    plant = vehicle.plant
    sensors = bridge.sensor_names
    joints = [plant.GetJointByName(n) for n in _joint_names(plant)]
    logged = {
        "bridge_displacement": LoggedPort(
            bridge.sensor_displacements_port, [f"bridge_{k}_displacement_m" for k in sensors]
        ),
        "bridge_acceleration": LoggedPort(
            bridge.sensor_accelerations_port, [f"bridge_{k}_acceleration_mps2" for k in sensors]
        ),
        "tyre_forces": LoggedPort(
            vehicle.contact.tyre_forces_port,
            [f"tyre_{n}_{c}" for c in ("Fx_N", "Fy_N", "Fz_N", "Mz_Nm") for n in names],
        ),
        "contact_status": LoggedPort(
            vehicle.contact.contact_status_port, [f"tyre_{n}_in_contact" for n in names]
        ),
        "vehicle_positions": LoggedPort(
            plant.get_state_output_port(),
            [f"vehicle_{j.name()}_{'rad' if j.type_name() == 'revolute' else 'm'}" for j in joints]
            + [
                f"vehicle_{j.name()}_rate_{'radps' if j.type_name() == 'revolute' else 'mps'}"
                for j in joints
            ],
        ),
        "vehicle_acceleration": LoggedPort(
            plant.get_generalized_acceleration_output_port(),
            [
                f"vehicle_{j.name()}_acceleration_"
                f"{'rad_per_s2' if j.type_name() == 'revolute' else 'mps2'}"
                for j in joints
            ],
        ),
    }
    if hasattr(vehicle, "sensor_points"):
        meters = builder.AddNamedSystem(
            "vehicle_accelerometers", PointAccelerometers(plant, vehicle.sensor_points())
        )
        meters.connect(builder, plant)
        logged["vehicle_point_acceleration"] = LoggedPort(
            meters.output_port, meters.column_names("vehicle_")
        )
    if "lateral" in directions:
        logged["bridge_lateral"] = LoggedPort(
            bridge.sensor_lateral_displacements_port,
            [f"bridge_{k}_lateral_displacement_m" for k in sensors],
        )
        logged["bridge_lateral_acceleration"] = LoggedPort(
            bridge.sensor_lateral_accelerations_port,
            [f"bridge_{k}_lateral_acceleration_mps2" for k in sensors],
        )
    for item in logged.values():
        item.sink = LogVectorOutput(item.port, builder, 1.0 / sim.output_rate_hz)
    diagram = builder.Build()
    diagram.set_name(f"vbi: {scenario.name}")
    return CoupledModel(
        scenario=scenario,
        diagram=diagram,
        bridge=bridge,
        vehicle=plant,
        contact=vehicle.contact,
        modal_model=modal,
        vehicle_model=None,
        irregularity=profile,
        duration_s=float(duration),
        logged=logged,
        motion=MultibodyMotion(vehicle),
    )


def _joint_names(plant) -> list[str]:
    """Names of the plant's single-DOF joints in generalized-coordinate order."""
    joints = []
    for i in range(plant.num_joints()):
        from pydrake.multibody.tree import JointIndex

        j = plant.get_joint(JointIndex(i))
        if j.num_positions() == 1:
            joints.append((j.position_start(), j.name()))
    return [n for _, n in sorted(joints)]


#: the tyre-model comparison of seed 003 sec. 4: IWTCM and FIALA at three radial stiffnesses
TYRE_STUDY_CASES = {
    "iwtcm": {"contact.tyre_model": "iwtcm"},
    **{
        f"fiala_{k:g}MN": {
            "contact.tyre_model": "fiala",
            "contact.tyre_radial_stiffness_N_per_m": k * 1e6,
        }
        for k in (3, 5, 7)
    },
}

#: summary entries compared by :func:`tyre_model_study` (seed 003's quantities, with units)
TYRE_STUDY_QUANTITIES = (
    "driving_tyre_max_radial_force_amplitude_N",
    "driving_tyre_max_radial_force_N",
    "driving_tyre_min_radial_force_N",
    "car_body_floor_max_abs_vertical_acceleration_mps2",
    "car_body_floor_max_abs_lateral_acceleration_mps2",
    "bogie_max_abs_vertical_acceleration_mps2",
    "bridge_midspan_max_abs_acceleration_lowpass_20Hz_mps2",
    "bridge_midspan_max_abs_lateral_acceleration_lowpass_20Hz_mps2",
    "bridge_midspan_min_displacement_m",
)


def run_tyre_cases(scenario: Scenario, cases: dict | None = None) -> dict:
    """Run ``scenario`` once per tyre-model case.

    Parameters
    ----------
    scenario : Scenario
        The base case, e.g. ``vbi/examples/sms_tyre_iwtcm_vs_fiala.toml``.
    cases : dict, optional
        ``label -> overrides`` (default :data:`TYRE_STUDY_CASES`: IWTCM, FIALA 3 / 5 / 7 MN/m).

    Returns
    -------
    dict of str to vbi.results.Result
        One result per case, in the order of ``cases``.
    """
    from vbi.simulate import simulate

    return {
        label: simulate(scenario=scenario.replace(**changes))
        for label, changes in (cases or TYRE_STUDY_CASES).items()
    }


def tyre_study_table(results: dict):
    """Seed 003's peak quantities of tyre-model runs (:func:`run_tyre_cases`) as a table.

    Returns
    -------
    pandas.DataFrame
        One row per case, columns :data:`TYRE_STUDY_QUANTITIES` plus ``real_time_factor``.
    """
    import pandas as pd

    rows = {}
    for label, r in results.items():
        row = {q: r.summary.get(q, float("nan")) for q in TYRE_STUDY_QUANTITIES}
        row["real_time_factor"] = r.stats.get("real_time_factor", float("nan"))
        rows[label] = row
    return pd.DataFrame.from_dict(rows, orient="index")


def tyre_model_study(
    scenario: Scenario, cases: dict | None = None, figure: str | Path | None = None
):
    """Run ``scenario`` once per tyre-model case and tabulate seed 003's peak quantities
    (:func:`run_tyre_cases`, :func:`tyre_study_table`).

    Parameters
    ----------
    scenario : Scenario
        The base case, e.g. ``vbi/examples/sms_tyre_iwtcm_vs_fiala.toml``.
    cases : dict, optional
        ``label -> overrides`` (default :data:`TYRE_STUDY_CASES`: IWTCM, FIALA 3 / 5 / 7 MN/m).
    figure : str or Path, optional
        PNG file for the cases' seed 003 Figure 9 panels overlaid
        (:func:`vbi.plots.plot_paper_panels`); their Figure 10 spectra go to
        ``<stem>_spectra.png`` beside it (:func:`vbi.plots.plot_paper_spectra`).

    Returns
    -------
    pandas.DataFrame
        One row per case, columns :data:`TYRE_STUDY_QUANTITIES` plus ``real_time_factor``.
    """
    results = run_tyre_cases(scenario, cases)
    if figure is not None:
        from vbi.plots import plot_paper_panels, plot_paper_spectra

        plot_paper_panels(results, figure)
        figure = Path(figure)
        plot_paper_spectra(results, figure.with_name(figure.stem + "_spectra.png"))
    return tyre_study_table(results)

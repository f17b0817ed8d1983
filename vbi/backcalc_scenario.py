"""Back-calculation of a record with the vehicle and the run a scenario describes.

:func:`bogie_from_scenario` reads seed 000 eq 28's bogie parameters off the scenario's linear
vehicle as the run would build it (``[vehicle.parameters]`` with its effect keys, the
``[contact]`` law): the bogie's mass ``M[z_b, z_b]``, the air springs' and dampers' ``2 K_S =
K[z_b, z_b]`` and ``2 C_2 = C[z_b, z_b]`` (the tyres are contacts, not in ``K``), and its two
contacts (one axle of two driving tyres each: ``K_D`` half an axle's stiffness) with ``2 s_D``
the distance between them. :func:`back_calculate_record` runs
:func:`vbi.track.backcalc.back_calculate` on a checked record (:mod:`vbi.track.backcalc_record`)
at the scenario's speed, with the profile's distance that of the bogie's front axle
(``vehicle.start_m`` minus its offset, plus ``V t``). A 3D car whose parameters state their eq 28
bogie (``bogie_bounce()`` and ``front_axle_ahead_m(k)``: the ``straddle_seed000`` kind) is
read the same way, from its floor points ``floor_bogie<k>``.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from vbi import kinds
from vbi.config import ScenarioError
from vbi.scenario import Scenario, prepare_vehicle
from vbi.systems.linear_vehicle import LinearVehicleModel
from vbi.track.backcalc import BAND_HZ, BackcalcResult, BogieBounce, back_calculate, min_duration_s
from vbi.track.backcalc_record import read_record
from vehicles.linear_kinds import build_contact_law

__all__ = ["back_calculate_record", "bogie_from_scenario", "default_columns"]


def default_columns(bogie: int, multibody: bool = False) -> tuple[str, str]:
    """The logged columns of bogie ``bogie``'s acceleration and of the floor above it (a
    linear vehicle's sensor, or a multibody car's floor point ``floor_bogie<k>``)."""
    if multibody:
        return (
            f"vehicle_bogie{bogie}_z_acceleration_mps2",
            f"vehicle_floor_bogie{bogie}_vertical_acceleration_mps2",
        )
    return (
        f"vehicle_bogie{bogie}_z_acceleration_mps2",
        f"vehicle_sensor_floor_above_bogie{bogie}_acceleration_mps2",
    )


def bogie_from_scenario(scenario: Scenario, bogie: int = 1) -> tuple[BogieBounce, float]:
    """Bogie ``bogie``'s eq 28 parameters and the arc length of its front axle at t = 0 [m].

    Raises
    ------
    ScenarioError
        A vehicle that is not linear, has no DOF ``bogie<k>_z``, or whose bogie does not stand
        on two linear contacts.
    """
    v = scenario.vehicle
    model = prepare_vehicle(scenario)
    if hasattr(model, "bogie_bounce"):  # a 3D car stating its eq 28 bogie (straddle_seed000)
        if scenario.contact.tyre_model == "iwtcm":
            raise ScenarioError(
                "the back-calculation needs linear driving tyres (contact.tyre_model = "
                "'fiala' or 'linear', constant radial stiffness); got 'iwtcm'"
            )
        bb = model.bogie_bounce()
        k = scenario.contact.tyre_radial_stiffness_N_per_m
        if k is not None:
            bb = dataclasses.replace(bb, tyre_stiffness_N_per_m=float(k))
        return bb, float(v.start_m + model.front_axle_ahead_m(bogie))
    if not isinstance(model, LinearVehicleModel):
        raise ScenarioError(
            f"vehicle.kind = {v.kind!r}: the back-calculation needs a linear vehicle with "
            "bogies (e.g. 'straddle_seed000_vertical')"
        )
    dof = f"bogie{bogie}_z"
    if dof not in model.dof_names:
        raise ScenarioError(
            f"vehicle.kind = {v.kind!r} has no DOF {dof!r} (its DOFs: "
            f"{', '.join(model.dof_names)}); choose another bogie"
        )
    i = model.dof_names.index(dof)
    axles = np.flatnonzero(model.contact_map[:, i] != 0.0)
    if axles.size != 2:
        raise ScenarioError(
            f"bogie {bogie} of vehicle.kind = {v.kind!r} stands on {axles.size} contact(s); "
            "seed 000's back-calculation needs a bogie on two axles"
        )
    law = build_contact_law(scenario.contact, model)
    if law.kind != "polynomial" or np.any(law.k2[axles] != 0.0):
        raise ScenarioError(
            "the back-calculation needs linear driving tyres (contact.law = 'linear'); got "
            f"{scenario.contact.law or model.contact_law.get('law')!r}"
        )
    offsets = model.contact_offsets_m[axles]
    params = BogieBounce(
        mass_kg=float(model.mass[i, i]),
        tyre_stiffness_N_per_m=0.5 * float(law.k1[axles[0]]),
        tyre_damping_Ns_per_m=0.5 * float(law.c[axles[0]]),
        air_spring_stiffness_N_per_m=0.5 * float(model.stiffness[i, i]),
        vertical_damping_Ns_per_m=0.5 * float(model.damping[i, i]),
        half_wheelbase_m=0.5 * float(abs(offsets[1] - offsets[0])),
    )
    return params, float(v.start_m - offsets.min())


def back_calculate_record(
    record_path: str | Path,
    scenario: Scenario,
    *,
    bogie: int = 1,
    bogie_column: str | None = None,
    floor_column: str | None = None,
    spacing_m: float | None = None,
    band_hz: tuple[float, float] = BAND_HZ,
    trim_s: float = 3.0,
) -> BackcalcResult:
    """Back-calculate the excitation under bogie ``bogie`` from the record at ``record_path``.

    The record's ``time_s`` is the scenario's clock (``t = 0`` at ``vehicle.start_m``);
    ``bogie_column`` and ``floor_column`` default to :func:`default_columns`.

    Raises
    ------
    ScenarioError
        The scenario's vehicle cannot be back-calculated (:func:`bogie_from_scenario`).
    RecordError
        A bad record (:func:`vbi.track.backcalc_record.read_record`).
    """
    params, front = bogie_from_scenario(scenario, bogie)
    cols = default_columns(bogie, kinds.get_kind(scenario.vehicle.kind).multibody)
    cols = (bogie_column or cols[0], floor_column or cols[1])
    record = read_record(
        record_path,
        cols,
        min_rate_hz=2.0 * band_hz[1],
        min_duration_s=min_duration_s(band_hz, trim_s),
    )
    return back_calculate(
        time_s=record.time_s,
        bogie_acceleration_mps2=record.channels[cols[0]],
        floor_acceleration_mps2=record.channels[cols[1]],
        bogie=params,
        speed_mps=scenario.vehicle.speed_mps,
        front_axle_start_m=front,
        band_hz=band_hz,
        trim_s=trim_s,
        spacing_m=spacing_m,
        name=Path(record_path).stem,
    )

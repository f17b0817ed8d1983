"""Trains of linear cars: ``vehicle.parameters.cars`` for every linear kind.

A train is N cars of one linear kind, each at its distance ``front_m`` behind the train's front
(front reference point to front reference point, e.g. front axle to front axle) and each with
its own parameters where they differ from the kind's ``[vehicle.parameters]``. The cars are
not coupled to each other (no couplers or buffers: seed 004's four CRH3 cars, Table 1, are
independent 10-DOF cars on one track), so the train is the block-diagonal model

    M = diag(M_1 ... M_N),  C = diag(C_1 ...),  K = diag(K_1 ...),  T = diag(T_1 ...),

with the contacts of car ``k`` at ``front_k + a_i`` behind the front. Every name is prefixed by
its car: DOFs ``car2_body_z``, contacts ``car2_wheelset1`` (logged as
``contact_car2_wheelset1_force_N``), sensors ``car2_<name>``. One model, so everything that
takes a linear vehicle (the fused system, the exponential integrator, the static
equilibrium, linearization) takes a train.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np
import scipy.linalg

from vbi.config import ScenarioError, from_table
from vbi.systems.linear_vehicle import LinearVehicleModel

__all__ = ["car_parameters", "prepare_train", "train_model"]

KEY = "vehicle.parameters.cars"


def car_parameters(params: Any) -> list[tuple[float, Any]]:
    """``(front_m, parameters)`` of each car of ``params.cars``: the kind's parameters with the
    car's own keys replacing theirs (each checked as the kind's table is).

    Raises
    ------
    ScenarioError
        A car without ``front_m`` (after the first), a ``front_m`` not increasing, an unknown
        or out-of-range key, or ``cars`` inside a car.
    """
    out = []
    for i, car in enumerate(params.cars):
        path = f"{KEY}[{i}]"
        if not isinstance(car, dict):
            raise ScenarioError(f"{path} = {car!r}: must be a table {{front_m = ..., ...}}")
        car = dict(car)
        front = car.pop("front_m", 0.0 if i == 0 else None)
        if front is None:
            raise ScenarioError(
                f"{path}.front_m is required: the car's front reference point behind the "
                "train's front [m] (front axle to front axle)"
            )
        if isinstance(front, bool) or not isinstance(front, int | float) or front < 0:
            raise ScenarioError(f"{path}.front_m = {front!r}: must be a number >= 0 [m]")
        if "cars" in car:
            raise ScenarioError(f"{path}.cars: a car cannot hold cars")
        required = {  # the kind's required keys (a matrix kind's matrices) from its table
            f.name: getattr(params, f.name)
            for f in dataclasses.fields(params)
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        }
        checked = from_table(type(params), {**required, **car}, path)
        own = dataclasses.replace(params, cars=[], **{k: getattr(checked, k) for k in car})
        out.append((float(front), own))
    return out


def prepare_train(params: Any, make_car: Callable[[Any], LinearVehicleModel]) -> LinearVehicleModel:
    """The train of ``params.cars``, each car made by ``make_car`` from its parameters
    (:func:`car_parameters`), joined by :func:`train_model`."""
    cars = car_parameters(params)
    models = [make_car(p) for _, p in cars]
    return train_model(models, [f for f, _ in cars])


def train_model(models: list[LinearVehicleModel], fronts_m: list[float]) -> LinearVehicleModel:
    """The block-diagonal train of ``models`` with car ``k``'s front ``fronts_m[k]`` [m] behind
    the train's front (module docstring).

    Raises
    ------
    ScenarioError
        Cars that overlap (a car's front not behind the previous car's last contact), or cars
        whose contact laws or wheel radii differ (one law serves all contacts), naming the key.
    """
    for k in range(1, len(models)):
        last = fronts_m[k - 1] + float(np.max(models[k - 1].contact_offsets_m))
        if not fronts_m[k] > last:
            raise ScenarioError(
                f"{KEY}[{k}].front_m = {fronts_m[k]:g}: the car overlaps car {k}, whose last "
                f"contact is {last:g} m behind the train's front; allowed > {last:g} (front "
                "axle to front axle)"
            )
        for attr in ("contact_law", "wheel_radius_m"):
            if getattr(models[k], attr) != getattr(models[0], attr):
                raise ScenarioError(
                    f"{KEY}[{k}]: its {attr} {getattr(models[k], attr)!r} differs from the "
                    f"first car's {getattr(models[0], attr)!r}: the cars of a train share one "
                    "contact law (keep the keys that set it equal)"
                )
    first = models[0]

    def prefixed(k: int, names) -> tuple[str, ...]:
        return tuple(f"car{k + 1}_{n}" for n in names)

    sizes = [m.n_dofs for m in models]
    sensors = {}
    for k, m in enumerate(models):
        before, after = sum(sizes[:k]), sum(sizes[k + 1 :])
        for name, row in m.sensors.items():
            sensors[f"car{k + 1}_{name}"] = np.concatenate([np.zeros(before), row, np.zeros(after)])
    kwargs: dict[str, Any] = dict(
        name=f"train of {len(models)} {first.name}",
        mass=scipy.linalg.block_diag(*(m.mass for m in models)),
        damping=scipy.linalg.block_diag(*(m.damping for m in models)),
        stiffness=scipy.linalg.block_diag(*(m.stiffness for m in models)),
        dof_names=sum((prefixed(k, m.dof_names) for k, m in enumerate(models)), ()),
        vertical_dofs=np.concatenate([m.vertical_dofs for m in models]),
        contact_map=scipy.linalg.block_diag(*(m.contact_map for m in models)),
        contact_offsets_m=np.concatenate(
            [f + m.contact_offsets_m for f, m in zip(fronts_m, models, strict=True)]
        ),
        contact_names=sum((prefixed(k, m.contact_names) for k, m in enumerate(models)), ()),
        contact_law=dict(first.contact_law),
        source="; ".join(dict.fromkeys(m.source for m in models)),
        wheel_radius_m=first.wheel_radius_m,
        sensors=sensors,
    )
    if hasattr(first, "contact_sides"):  # a kind whose contacts sit on two rails
        kwargs["contact_sides"] = np.concatenate([m.contact_sides for m in models])
    return type(first)(**kwargs)

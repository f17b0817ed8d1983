"""The loop's vehicle-mass effect on a train of cars (issue 23 item 1: one mechanism for every
linear kind and for the loop): the common body-mass factor multiplies every car's own, and each
car of ``vehicle.parameters.cars`` has its own candidate."""

from __future__ import annotations

from pathlib import Path

import pytest

from vbi.loop.effects import _body_masses, vehicle_model
from vbi.overrides import apply_overrides
from vbi.scenario import load_scenario

EXAMPLE = Path(__file__).resolve().parents[3] / "vbi" / "examples" / "railway_car_seed004.toml"
CARS = [{"front_m": 0.0}, {"front_m": 25.0, "body_mass_factor": 1.2}, {"front_m": 50.0}]


def _body_mass_per_car(scenario) -> list[float]:
    model = vehicle_model(scenario)
    names = list(model.dof_names)
    return [float(model.mass[i, i]) for i, n in enumerate(names) if n.endswith("_body_z")]


@pytest.fixture(scope="module")
def train():
    sc = load_scenario(EXAMPLE)
    single = vehicle_model(sc)
    i = list(single.dof_names).index("body_z")
    body = float(single.mass[i, i])
    return apply_overrides(sc, {"vehicle.parameters.cars": CARS}), body


def test_the_declared_train_has_each_cars_own_body_mass(train):
    sc, body = train
    # M_bb of the single car, car 2 declared 1.2 times (to round-off: the same matrices)
    assert _body_mass_per_car(sc) == pytest.approx([body, 1.2 * body, body], rel=1e-14)


def test_the_common_factor_multiplies_every_cars_own(train):
    sc, body = train
    got = _body_mass_per_car(apply_overrides(sc, _body_masses(sc, 1.5)))
    assert got == pytest.approx([1.5 * body, 1.8 * body, 1.5 * body], rel=1e-14)


@pytest.mark.parametrize("car", [0, 1, 2])
def test_a_cars_own_factor_moves_that_car_only(train, car):
    sc, body = train
    got = _body_mass_per_car(apply_overrides(sc, _body_masses(sc, 0.8, car=car)))
    declared = [body, 1.2 * body, body]
    expected = [m * (0.8 if k == car else 1.0) for k, m in enumerate(declared)]
    assert got == pytest.approx(expected, rel=1e-14)


def test_each_car_of_a_train_is_a_candidate_and_a_single_car_has_none(train):
    from types import SimpleNamespace

    from vbi.loop.effects import candidates

    sc, _ = train
    no_channels = SimpleNamespace(channel_names=[], channel=None)
    labels = [c.label for c in candidates(sc, no_channels) if c.effect == "vehicle_mass"]
    assert labels == ["vehicle_mass[body]", "vehicle_mass[car1]", "vehicle_mass[car2]",
                      "vehicle_mass[car3]"]  # fmt: skip
    single = load_scenario(EXAMPLE)
    labels = [c.label for c in candidates(single, no_channels) if c.effect == "vehicle_mass"]
    assert labels == ["vehicle_mass[body]"]

"""Trains of linear cars (vehicle.parameters.cars, vehicles.linear_train)."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from vbi.config import ScenarioError
from vbi.diagram import build_coupled_model
from vbi.scenario import load_scenario
from vbi.simulate import run

EXAMPLE = Path(__file__).resolve().parents[2] / "vbi" / "examples" / "railway_car_seed004.toml"
FRONTS = (0.0, 25.0, 50.0)  # seed 004's CRH3 cars, front axle to front axle [m] (estimate)


@pytest.fixture(scope="module")
def on_profile(tmp_path_factory):
    """The seed 004 car on a measured (file) profile: the same elevations whatever the run's
    range, 1 mm at 20 m and 0.3 mm at 3 m wavelength."""
    path = tmp_path_factory.mktemp("profile") / "profile.csv"
    s = np.arange(-120.0, 200.0, 0.05)
    z = 1e-3 * np.sin(2 * np.pi * s / 20.0) + 3e-4 * np.sin(2 * np.pi * s / 3.0 + 0.4)
    pd.DataFrame({"distance_m": s, "elevation_m": z}).to_csv(path, index=False)
    return load_scenario(EXAMPLE).replace(
        **{
            "irregularity.kind": "measured",
            "irregularity.file": str(path),
            "simulation.integrator": "runge_kutta3",
            "simulation.time_step_s": 1e-4,
            "simulation.duration_s": 0.2,
            "bridge.spans_m": [200.0],  # the run's checks want the cars on a bridge (rigid here)
        }
    )


def _run(scenario, **changes):
    return run(build_coupled_model(scenario.replace(**changes), rigid_deck=True)).data


def test_train_of_identical_cars_is_the_superposition_of_single_cars(on_profile):
    # on a rigid deck the cars do not interact: car k of the train is the single car started
    # front_k behind (its contacts at the same s at every time), to round-off
    train = _run(
        on_profile,
        **{
            "vehicle.parameters": {"cars": [{"front_m": f} for f in FRONTS]},
            "vehicle.start_m": 60.0,
        },
    )
    for k, front in enumerate(FRONTS):
        single = _run(on_profile, **{"vehicle.start_m": 60.0 - front})
        for q in ("contact_wheelset1_force_N", "contact_wheelset4_force_N",
                  "vehicle_body_z_acceleration_mps2", "vehicle_bogie2_pitch_rad"):  # fmt: skip
            mine = train[q.replace("contact_", f"contact_car{k + 1}_").replace(
                "vehicle_", f"vehicle_car{k + 1}_")].to_numpy()  # fmt: skip
            ref = single[q].to_numpy()
            # measured at most 3.8e-14 of the peak (OPENBLAS_CORETYPE Prescott, Haswell, Zen
            # alike; 2026-12-23): the block-diagonal products' round-off; 3x
            np.testing.assert_allclose(mine, ref, rtol=0, atol=1.2e-13 * np.max(np.abs(ref)))
    assert np.ptp(train["contact_car2_wheelset1_force_N"]) > 1e3  # the profile excites them


@pytest.mark.parametrize(
    "cars, match",
    [
        ([{}, {"front_m": 10.0}], r"cars\[1\]\.front_m = 10: the car overlaps car 1, whose last "
         r"contact is 18\.75 m"),
        ([{}, {}], r"cars\[1\]\.front_m is required"),
        ([{}, {"front_m": 25.0, "body_mass_kg": -1.0}],
         r"vehicle\.parameters\.cars\[1\]\.body_mass_kg = -1\.0 is out of range"),
        ([{}, {"front_m": 25.0, "wheel_radius_m": 0.43}], r"cars\[1\]: its contact_law"),
        ([{}, {"front_m": 25.0, "cars": []}], r"cars\[1\]\.cars: a car cannot hold cars"),
    ],
    ids=["overlap", "no_front", "range", "law", "nested"],
)  # fmt: skip
def test_bad_trains_are_named_before_anything_is_built(cars, match):
    with pytest.raises(ScenarioError, match=match):
        load_scenario(EXAMPLE).replace(**{"vehicle.parameters": {"cars": cars}})

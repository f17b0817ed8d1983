"""Vehicle kind ``straddle_seed001``: the single-axle-bogie straddle monorail car of seed 001
(:mod:`vehicles.straddle_seed001`).

``[vehicle.parameters]`` are the fields of
:class:`~vehicles.straddle_seed001_params.Seed001Parameters` (``load = "AW0" | "AW2" | "AW3"``,
``driving_radial_stiffness_N_per_m`` for C1-C3, ...); ``contact.tyre_model`` defaults to
``"linear"`` (seed 001 eq 13) and ``contact.tyre_radial_stiffness_N_per_m`` overrides the
driving-tyre stiffness.
"""

from __future__ import annotations

from vehicles.multibody_kind import multibody_kind
from vehicles.straddle_seed001 import add_seed001_car
from vehicles.straddle_seed001_params import Seed001Parameters


def _reach(p: Seed001Parameters) -> tuple[float, float]:
    r = p.bogie_half_distance_m + p.steering_half_wheelbase_m + p.driving_radius_m + 2.0
    return r, r


KIND = multibody_kind(
    "straddle_seed001",
    "straddle monorail car of seed 001, single-axle bogies (MultibodyPlant, 15 + 3 DOFs)",
    Seed001Parameters,
    add_seed001_car,
    _reach,
    n_dofs=lambda p: 18,  # 3 bodies x 6 joints: seed 001's 15 DOFs and 3 longitudinal
    default_tyre_model="linear",
)

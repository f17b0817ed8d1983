"""Vehicle kind ``straddle_seed000``: seed 000's double-axle-bogie straddle monorail car in 3D
(:mod:`vehicles.straddle_seed000`).

``[vehicle.parameters]`` are the fields of
:class:`~vehicles.straddle_seed000_params.Seed000Parameters` (the vertical ones shared with
``straddle_seed000_vertical``); ``contact.tyre_model`` defaults to ``"fiala"`` (seed 000 eqs
15-21: FIALA side forces of the driving tyres) and ``contact.tyre_radial_stiffness_N_per_m``
overrides ``K_D``.
"""

from __future__ import annotations

from vehicles.multibody_kind import multibody_kind
from vehicles.straddle_seed000 import add_seed000_car
from vehicles.straddle_seed000_params import Seed000Parameters


def _reach(p: Seed000Parameters) -> tuple[float, float]:
    r = p.half_bogie_distance_m + p.guide_half_wheelbase_m + p.guide_radius_m + 2.0
    return r, r


KIND = multibody_kind(
    "straddle_seed000",
    "straddle monorail car of seed 000, double-axle bogies (MultibodyPlant, 3 bodies x 6 DOFs)",
    Seed000Parameters,
    add_seed000_car,
    _reach,
    n_dofs=lambda p: 18,  # 3 bodies x 6 joints
    default_tyre_model="fiala",
)

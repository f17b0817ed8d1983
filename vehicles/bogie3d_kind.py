"""Vehicle kind ``bogie_3d``: the rigid rubber-tyred bogie of :mod:`vehicles.bogie3d`."""

from __future__ import annotations

from vehicles.bogie3d import BogieParameters, add_bogie
from vehicles.multibody_kind import multibody_kind


def _reach(p: BogieParameters) -> tuple[float, float]:
    r = 2.0 * p.driving_half_wheelbase_m + 2.0
    return r, r


KIND = multibody_kind(
    "bogie_3d",
    "rigid 3D bogie with driving and guide tyres (MultibodyPlant)",
    BogieParameters,
    add_bogie,
    _reach,
    n_dofs=lambda p: 6,  # the rigid bogie: three translations, three rotations
    tyre_effects=True,
)

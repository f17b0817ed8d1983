"""``vehicle.kind = "straddle_seed000_vertical"``: seed 000's car as a linear vehicle.

The vertical model of :mod:`vehicles.straddle_seed000_vertical` (car body and two double-axle
bogies, bounce and pitch; driving tyres as the contacts, air springs as the secondary) on the
linear kinds' machinery (:func:`vehicles.linear_kinds.linear_kind`): any bridge, the PSD or
measured irregularity, the effect keys. Its car-body floor sensors over the bogies are kept
when ``sensors`` adds more (the model merges them).
"""

from __future__ import annotations

import dataclasses

from vbi.systems.vehicle_kind import VehicleKind
from vehicles.linear_effects import apply_linear_effects
from vehicles.linear_kinds import linear_kind
from vehicles.straddle_seed000_vertical import (
    StraddleSeed000Parameters,
    straddle_seed000_vertical,
)

KIND: VehicleKind = dataclasses.replace(
    linear_kind(
        "straddle_seed000_vertical",
        "straddle monorail car of seed 000, vertical: body and two double-axle bogies "
        "(bounce, pitch), driving tyres, air springs",
        StraddleSeed000Parameters,
        straddle_seed000_vertical,
    ),
    # the model merges `sensors` with its floor sensors (linear_kind's default replaces them)
    prepare=lambda params, vehicle: apply_linear_effects(straddle_seed000_vertical(params), params),
)

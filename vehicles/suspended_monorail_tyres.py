"""Tyre set and tyre laws of the suspended monorail train (:mod:`vehicles.suspended_monorail`).

Each bogie carries the four driving tyres (the primary suspension, on the bottom running
flanges inside the box girder) and the four preloaded guide tyres (on the inner web faces) of
:func:`vehicles.bogie3d.tyre_set`, with the laws of :func:`vehicles.bogie3d.tyre_laws`.

Tyre order: per bogie (car 1 front, car 1 rear, car 2 front, ...) the eight tyres of
``vehicles.bogie3d.TYRE_NAMES``, prefixed ``car{c}_{front|rear}_``.

References
----------
.. [1] Seed 003, sec. 2.1 (vehicle components), sec. 2.3 (IWTCM and FIALA tyres).
"""

from __future__ import annotations

import numpy as np

from vbi.contact.radial import RadialLaw
from vbi.systems.tyre_contact import TyreLaws, TyreSet
from vehicles import bogie3d
from vehicles.suspended_monorail_layout import ENDS
from vehicles.suspended_monorail_params import SMSParameters


def train_tyres(p: SMSParameters, n_bogies: int) -> TyreSet:
    """The eight tyres of :func:`vehicles.bogie3d.tyre_set` for each of ``n_bogies`` bogies."""
    one = bogie3d.tyre_set(p.bogie_parameters())
    tags = [f"car{c + 1}_{end}" for c in range(n_bogies // 2) for end in ENDS]

    def tile(x):
        return np.concatenate([np.asarray(x)] * n_bogies)

    return TyreSet(
        names=tuple(f"{t}_{n}" for t in tags for n in one.names),
        carrier=np.repeat(np.arange(n_bogies), one.n),
        centre_m=tile(one.centre_m),
        axis=tile(one.axis),
        radius_m=tile(one.radius_m),
        surface=tile(one.surface),
        offset_m=tile(one.offset_m),
        normal_sign=tile(one.normal_sign),
        side=tile(one.side),
        slip=tile(one.slip),
    )


def train_tyre_laws(
    p: SMSParameters,
    n_bogies: int,
    tyre_model: str = "iwtcm",
    radial_stiffness_N_per_m: float | None = None,
    radial_quadratic_N_per_m2: float | None = None,
) -> TyreLaws:
    """:func:`vehicles.bogie3d.tyre_laws` of one bogie repeated for ``n_bogies`` bogies."""
    one = bogie3d.tyre_laws(
        p.bogie_parameters(), tyre_model, radial_stiffness_N_per_m, radial_quadratic_N_per_m2
    )
    groups = []
    for law, idx in one.radial:
        all_idx = np.concatenate([np.asarray(idx) + 8 * k for k in range(n_bogies)])
        n = all_idx.size

        def rep(v, n=n):
            return np.resize(np.asarray(v, float), n)

        groups.append(
            (RadialLaw("polynomial", rep(law.k1), rep(law.k2), rep(law.c), np.zeros(n)), all_idx)
        )
    return TyreLaws(radial=tuple(groups), fiala=one.fiala, slip_model=one.slip_model)


def driving_tyres(n_bogies: int) -> np.ndarray:
    """Indices of the driving tyres in the train's tyre order."""
    return (np.arange(n_bogies)[:, None] * 8 + bogie3d.DRIVING[None, :]).ravel()


def guide_tyres(n_bogies: int) -> np.ndarray:
    """Indices of the guide tyres in the train's tyre order."""
    return (np.arange(n_bogies)[:, None] * 8 + bogie3d.GUIDE[None, :]).ravel()

"""Vehicle kind ``sms_train``: the suspended monorail train of seed 003
(:mod:`vehicles.suspended_monorail_train`)."""

from __future__ import annotations

from dataclasses import dataclass

from vbi.config import choice, value
from vehicles.multibody_kind import multibody_kind
from vehicles.suspended_monorail_four_link import HANGER_MODELS
from vehicles.suspended_monorail_params import LOAD_CASES, SMSParameters
from vehicles.suspended_monorail_summary import train_summary
from vehicles.suspended_monorail_train import add_train
from vehicles.suspended_monorail_tyres import train_tyres


@dataclass(frozen=True)
class SMSTrainParameters(SMSParameters):
    """:class:`~vehicles.suspended_monorail_params.SMSParameters` plus the train's make-up:
    the keys of ``[vehicle.parameters]`` for ``vehicle.kind = 'sms_train'``."""

    n_cars: int = value("number of coupled cars (seed 003: 2)", 2, ge=1)
    load: str = choice("load case: 'empty' (AW0) or 'normal'", LOAD_CASES, "normal")
    hangers: str = choice(
        "four-link hangers: 'bodies' (rigid bars on pins, their local modes near 106 Hz cap "
        "RK3 at about 2.6 ms) or 'massless' (the same linkage, the mass lumped on beam and car "
        "body: RK3 stable at 4 ms)",
        HANGER_MODELS,
        "bodies",
    )

    @property
    def contact_names(self) -> tuple[str, ...]:
        """The tyre names (``contact.wheel_out_of_round`` entries name one)."""
        return train_tyres(self, 2 * self.n_cars).names

    @property
    def wheel_radius_m(self) -> float:
        """Rolling radius of the driving tyres [m] (their wheel orders)."""
        return float(self.driving_radius_m)


def _add(builder, alignment, params: SMSTrainParameters, **kw):
    return add_train(
        builder,
        alignment,
        params,
        n_cars=params.n_cars,
        load=params.load,
        hangers=params.hangers,
        **kw,
    )


def _reach(p: SMSTrainParameters) -> tuple[float, float]:
    # start_m is the lead car body's centre: the front tyres are bogie_half_distance +
    # driving_half_wheelbase ahead of it, the last ones (n - 1) car spacings more behind
    ends = p.bogie_half_distance_m + p.driving_half_wheelbase_m
    return ends + 2.0, (p.n_cars - 1) * p.car_spacing_m + ends + 2.0


KIND = multibody_kind(
    "sms_train",
    "suspended monorail train of seed 003 (MultibodyPlant, 40 DOFs per car)",
    SMSTrainParameters,
    _add,
    _reach,
    n_dofs=lambda p: 40 * p.n_cars,  # vehicles.suspended_monorail: 40 DOF per car
    tyre_effects=True,
    summary=train_summary,  # car-body lateral displacement, driving-tyre load imbalance
)

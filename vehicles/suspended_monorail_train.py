"""The suspended monorail train in a Diagram (:mod:`vehicles.suspended_monorail`).

:func:`add_train` adds the train plant of
:func:`~vehicles.suspended_monorail_plant.build_train_plant` and its
:class:`~vbi.systems.tyre_contact.TyreTrackContact` to a ``DiagramBuilder`` and returns the
handles (:class:`SuspendedMonorailTrain`); :func:`connect_bridge` wires a 3D modal bridge to
the contact.

Prescribed speed of a train: one servo, on the lead car body (a carrier without tyres, so the
contact system's :class:`~vbi.systems.tyre_contact.PrescribedTravel` applies it), sized by the
mass of the whole train; every other body is dragged through the coupler, the hangers, the
centre pins and the traction rods, and the driving tyres roll freely. Four servos on four
bogies would fight through the suspension (each bogie's spring between its own servo
reference and the car body's inertia); one servo on one body cannot.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JointIndex, RigidBody
from pydrake.systems.framework import DiagramBuilder

from vbi.systems.carriers import FloatingChainCarriers
from vbi.systems.tyre_contact import PrescribedTravel, TyreTrackContact
from vbi.systems.tyre_defects import tyre_out_of_round
from vbi.track.geometry import Alignment
from vehicles.suspended_monorail_initial_state import TrainInitialState
from vehicles.suspended_monorail_layout import ENDS, TrainLayout
from vehicles.suspended_monorail_params import SMSParameters
from vehicles.suspended_monorail_plant import build_train_plant
from vehicles.suspended_monorail_tyres import (
    driving_tyres,
    guide_tyres,
    train_tyre_laws,
    train_tyres,
)


@dataclass
class SuspendedMonorailTrain(TrainInitialState):
    """Handles on a train added to a DiagramBuilder by :func:`add_train`.

    The pose, velocity and equilibrium methods (``set_pose_on_track``,
    ``set_travel_velocity``, ``static_equilibrium``, ``static_deflection_m``) come from
    :class:`~vehicles.suspended_monorail_initial_state.TrainInitialState`.
    """

    plant: MultibodyPlant
    contact: TyreTrackContact
    params: SMSParameters
    layout: TrainLayout
    alignment: Alignment
    tyre_model: str
    gravity_mps2: float

    @property
    def n_cars(self) -> int:
        return len(self.layout.cars)

    @property
    def n_bogies(self) -> int:
        return 2 * self.n_cars

    @property
    def tyre_names(self) -> tuple[str, ...]:
        return self.contact.tyres.names

    @property
    def driving(self) -> np.ndarray:
        """Driving-tyre indices."""
        return driving_tyres(self.n_bogies)

    @property
    def guide(self) -> np.ndarray:
        """Guide-tyre indices."""
        return guide_tyres(self.n_bogies)

    @property
    def mass_kg(self) -> float:
        """Total mass of the train [kg]."""
        return self.n_cars * self.params.car_mass_kg(self.layout.load)

    def dof_table(self) -> pd.DataFrame:
        """One row per generalized coordinate: index, joint, body, kind, car, role."""
        rows = []
        for j in range(self.plant.num_joints()):
            joint = self.plant.get_joint(JointIndex(j))
            if joint.num_velocities() == 0:
                continue
            body = joint.child_body()
            name = body.name()
            base = name.split("_link_")[0]
            rows.append(
                dict(
                    v_index=joint.velocity_start(),
                    joint=joint.name(),
                    body=base,
                    kind=self.layout.kinds.get(base, "?"),
                    car=self.layout.car_of.get(base, -1) + 1,
                )
            )
        return pd.DataFrame(rows).sort_values("v_index").reset_index(drop=True)

    def sensor_chains(self) -> dict[str, list]:
        """The six-joint chains (X, Y, Z, yaw, roll, pitch from the world) of the car bodies and
        bogies, by body name: the accelerometers' closed form (:mod:`vbi.sensors_3d`)."""
        out = {}
        for car in self.layout.cars:
            out[car.car_body.name()] = list(car.car_body_joints)
            for body, joints in zip(car.bogies, car.bogie_joints, strict=True):
                out[body.name()] = list(joints)
        return out

    def sensor_points(self) -> dict[str, tuple[RigidBody, np.ndarray]]:
        """Named sensor points ``name -> (body, p_BoP_B [m])`` for logging accelerations.

        Per car: the car-body floor above each bogie (seed 003 sec. 3.2 measures there), the
        car-body CoM, and each bogie's centre (its CoM).
        """
        p, lay = self.params, self.layout
        out = {}
        for c, car in enumerate(lay.cars):
            cb = car.car_body
            floor = p.four_link_bottom_height_m - p.passenger_cg_below_pivots_m - 1.0
            z_cb = p.car_body(lay.load)[1]
            out[f"car{c + 1}_body_cg"] = (cb, np.zeros(3))
            for end, bg in zip(ENDS, car.bogies, strict=True):
                dx = lay.design_x_m[bg.name()] - lay.design_x_m[cb.name()]
                out[f"car{c + 1}_floor_{end}"] = (cb, np.array([dx, 0.0, floor - z_cb]))
                out[f"car{c + 1}_{end}_bogie"] = (bg, np.zeros(3))
        return out


def add_train(
    builder: DiagramBuilder,
    alignment: Alignment,
    params: SMSParameters | None = None,
    *,
    speed_mps: float,
    start_m: float,
    n_cars: int = 2,
    load: str = "normal",
    tyre_model: str = "iwtcm",
    radial_stiffness_N_per_m: float | None = None,
    irregularity=None,
    gravity_mps2: float = 9.81,
    servo_frequency_hz: float = 1.0,
    reference_height_m: float = 0.0,
    compiled: bool = True,
    hangers: str = "bodies",
    wheel_out_of_round: Sequence[dict] = (),
    radial_quadratic_N_per_m2: float | None = None,
) -> SuspendedMonorailTrain:
    """Add the train plant and its :class:`TyreTrackContact` to ``builder`` and connect them.

    Parameters
    ----------
    builder : DiagramBuilder
    alignment : Alignment
        Track the train runs on (running surface at the centreline's height).
    params : SMSParameters, optional
    speed_mps : float
        Prescribed forward speed [m/s] of the lead car body.
    start_m : float
        Arc length of the lead car body's centre at ``t = 0`` [m].
    n_cars : int
        Number of coupled cars (2 in seed 003).
    load : str
        ``"empty"`` (AW0) or ``"normal"``.
    tyre_model : str
        ``"linear"``, ``"fiala"`` or ``"iwtcm"`` (:func:`vehicles.bogie3d.tyre_laws`).
    radial_stiffness_N_per_m : float, optional
        Driving-tyre radial stiffness of the linear and FIALA models [N/m].
    irregularity : TrackIrregularity, optional
    gravity_mps2 : float
    servo_frequency_hz : float
        Natural frequency of the speed servo on the lead car body with the whole train's
        mass [Hz] (critically damped).
    reference_height_m : float
        Height of the bridge's modal reference line above the running surface [m].
    compiled : bool
        Contact evaluated by the compiled kernels (:mod:`vbi.systems.tyre_kernels`); ``False``
        keeps the numpy reference code.
    hangers : str
        ``"bodies"`` or ``"massless"`` four-link hangers
        (:mod:`vehicles.suspended_monorail_four_link`).
    wheel_out_of_round : sequence of dict
        ``contact.wheel_out_of_round`` tables ``{wheel = <tyre name>, order, amplitude_m,
        phase_rad}`` (:mod:`vbi.systems.tyre_defects`); the phase is that at ``t = 0``, when
        a tyre is at ``start_m`` plus its bogie's and its own design position.
    radial_quadratic_N_per_m2 : float, optional
        Driving-tyre ``k2`` of the linear and FIALA models [N/m^2]
        (:func:`vehicles.bogie3d.tyre_laws`).
    """
    p = params or SMSParameters()
    plant, layout = build_train_plant(
        p, n_cars=n_cars, load=load, gravity_mps2=gravity_mps2, hangers=hangers
    )
    plant = builder.AddNamedSystem("train_plant", plant)
    nb = 2 * n_cars
    # bogies and the lead car body hang from the world on six-joint chains: their poses,
    # velocities and J^T in closed form (vbi.systems.carriers.FloatingChainCarriers)
    chains = [j for car in layout.cars for j in car.bogie_joints]
    carriers = FloatingChainCarriers.from_joints(
        plant, [*chains, layout.cars[0].car_body_joints], compiled=compiled
    )
    travel = PrescribedTravel(
        speed_mps=speed_mps,
        start_m=start_m,
        mass_kg=n_cars * p.car_mass_kg(load),
        frequency_hz=servo_frequency_hz,
        body=nb,
    )
    tyres = train_tyres(p, nb)
    lead = layout.design_x_m[layout.cars[0].car_body.name()]
    bogie_x = np.array([layout.design_x_m[b.name()] - lead for b in layout.bogies])
    tyre_start = start_m + bogie_x[tyres.carrier] + tyres.centre_m[:, 0]
    contact = builder.AddNamedSystem(
        "train_contact",
        TyreTrackContact(
            alignment,
            tyres,
            carriers,
            train_tyre_laws(p, nb, tyre_model, radial_stiffness_N_per_m, radial_quadratic_N_per_m2),
            irregularity=irregularity,
            travel=travel,
            out_of_round=tyre_out_of_round(tyres, wheel_out_of_round, tyre_start),
            reference_height_m=reference_height_m,
            compiled=compiled,
        ),
    )
    builder.Connect(plant.get_state_output_port(), contact.plant_state_port)
    builder.Connect(
        contact.generalized_forces_port, plant.get_applied_generalized_force_input_port()
    )
    return SuspendedMonorailTrain(plant, contact, p, layout, alignment, tyre_model, gravity_mps2)


def connect_bridge(builder: DiagramBuilder, train: SuspendedMonorailTrain, bridge) -> None:
    """Wire a 3D :class:`~vbi.systems.modal_bridge.ModalBridge` (one contact per tyre)."""
    c = train.contact
    builder.Connect(c.contact_points_port, bridge.contact_points_port)
    builder.Connect(bridge.deck_kinematics_3d_port, c.deck_kinematics_port)
    builder.Connect(c.deck_loads_port, bridge.deck_loads_3d_port)

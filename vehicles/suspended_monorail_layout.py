"""Where everything sits in the suspended monorail plant (:mod:`vehicles.suspended_monorail`).

The handles on one car's bodies and joints (:class:`CarHandles`), the whole train's layout
with design positions and body kinds (:class:`TrainLayout`), and the names of a car's ends
(:data:`ENDS`) and of the body kinds (:data:`KINDS`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from pydrake.multibody.tree import RigidBody

#: A car's ends, in the order of every per-end list (front first).
ENDS = ("front", "rear")
#: Body kinds, the groups of the mode table (:mod:`vehicles.modes`).
KINDS = ("car_body", "bogie", "bolster", "hanging_beam", "hanger")


@dataclass
class CarHandles:
    """Bodies and joints of one car (front end first in every pair)."""

    car_body: RigidBody
    car_body_joints: list
    bogies: list = field(default_factory=list)
    bogie_joints: list = field(default_factory=list)
    bolsters: list = field(default_factory=list)
    bolster_joints: list = field(default_factory=list)
    hanging_beams: list = field(default_factory=list)
    centre_pins: list = field(default_factory=list)
    hangers: list = field(default_factory=list)  # per end: 4 bodies
    hanger_joints: list = field(default_factory=list)


@dataclass
class TrainLayout:
    """Where everything sits in the train plant.

    Built by :func:`~vehicles.suspended_monorail_plant.build_train_plant`.

    Attributes
    ----------
    cars : list of CarHandles
    design_x_m : dict
        Longitudinal design position of every named body [m] (train frame, lead car centre 0).
    design_z_m : dict
        Design height of every named body's origin [m] with unloaded tyres.
    kinds : dict
        Body name -> kind (one of :data:`KINDS`); ``car`` index in ``cars`` of each body.
    air_spring_nominal_m : float
        Nominal position of the vertical air-spring joints (levelled for the load case) [m].
    """

    cars: list
    design_x_m: dict
    design_z_m: dict
    kinds: dict
    car_of: dict
    air_spring_nominal_m: float
    load: str

    @property
    def bogies(self) -> list[RigidBody]:
        """All bogies in tyre order (car 1 front, car 1 rear, car 2 front, ...)."""
        return [b for car in self.cars for b in car.bogies]

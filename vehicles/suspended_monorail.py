"""Suspended monorail (SMS) train of seed 003 as one continuous Drake ``MultibodyPlant``.

Topology of one car (seed 003 sec. 2.1; ``q`` and ``v`` have the same size, no quaternions)::

    world --6 joints--> car body                                       (6 DOF)
    world --6 joints--> bogie (front, rear)                            (6 DOF each)
        bogie --air springs: x, y, z, yaw, roll, pitch--> bolster      (6 DOF each)
            bolster --centre pin: revolute z--> hanging beam           (1 DOF each)
                hanging beam --revolute x--> 4 hangers                 (1 DOF each, 4 per end)
                    hanger --rubber-bushed lower pin (bushing)--> car body
    car body --coupler bushing--> next car body

40 DOF per car: car body 6, per end bogie 6 + bolster 6 + centre pin 1 + hangers 4.

This module is the public face of the model; the parts live in

* :mod:`vehicles.suspended_monorail_bodies`: inertias, offset frames, six-joint chains;
* :mod:`vehicles.suspended_monorail_layout`: :class:`CarHandles`, :class:`TrainLayout`,
  :data:`ENDS`, ``KINDS``;
* :mod:`vehicles.suspended_monorail_suspension`: bolsters on air springs, traction rods,
  couplers;
* :mod:`vehicles.suspended_monorail_four_link`: the articulated four-link suspension (hangers,
  rubber blocks, anti-roll dampers), its equivalent pendulum (:func:`four_link_equivalent`)
  and test rig (:func:`four_link_rig`; Hartenberg & Denavit 1964, ch. 7);
* :mod:`vehicles.suspended_monorail_plant`: the train plant (:func:`build_train_plant`);
* :mod:`vehicles.suspended_monorail_tyres`: tyre set, tyre laws and tyre indices;
* :mod:`vehicles.suspended_monorail_initial_state`: design pose, travel velocity and static
  equilibrium of a train in a context;
* :mod:`vehicles.suspended_monorail_train`: :func:`add_train`, its handles
  (:class:`SuspendedMonorailTrain`) and :func:`~vehicles.suspended_monorail_train.connect_bridge`.

The names in ``__all__`` (the public API before the split) are importable from here.

References
----------
.. [1] Seed 003, sec. 2.1 (vehicle components, 42 DOF per car in UM), sec. 2.3 (IWTCM and
   FIALA tyres), sec. 5.2 (recommended suspension values).
"""

from __future__ import annotations

from vehicles.suspended_monorail_bodies import CHAIN
from vehicles.suspended_monorail_four_link import four_link_equivalent, four_link_rig
from vehicles.suspended_monorail_layout import ENDS, KINDS, CarHandles, TrainLayout
from vehicles.suspended_monorail_plant import build_train_plant
from vehicles.suspended_monorail_train import (
    SuspendedMonorailTrain,
    add_train,
    connect_bridge,
)
from vehicles.suspended_monorail_tyres import (
    driving_tyres,
    guide_tyres,
    train_tyre_laws,
    train_tyres,
)

__all__ = [
    "CHAIN",
    "ENDS",
    "KINDS",
    "CarHandles",
    "SuspendedMonorailTrain",
    "TrainLayout",
    "add_train",
    "build_train_plant",
    "connect_bridge",
    "driving_tyres",
    "four_link_equivalent",
    "four_link_rig",
    "guide_tyres",
    "train_tyre_laws",
    "train_tyres",
]

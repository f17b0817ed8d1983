"""A straddle-type monorail car in a Diagram: car body and bogies on six-joint chains.

:func:`car_plant` makes the rigid bodies of a straddle car (one car body, any number of
bogies, each on its own six-joint chain from the world: prismatic X, Y, Z, revolute yaw,
roll, pitch, no quaternions) in a continuous ``MultibodyPlant``; the suspension between them
is added by the vehicle's module (the hourglass springs of :mod:`vehicles.straddle_seed001`)
before :func:`add_straddle_car` finalizes the plant, adds the
:class:`~vbi.systems.tyre_contact.TyreTrackContact` of the bogies' tyres
(:mod:`vehicles.straddle_bogie`; closed-form carriers,
:class:`~vbi.systems.carriers.FloatingChainCarriers`) and connects them.

Prescribed speed: one servo on the car body (a carrier without tyres) sized by the car's
total mass; the bogies are dragged by their traction links and the driving tyres roll freely.

:class:`StraddleCar` holds the handles and sets the initial states: the design pose on the
track (bogies on the centreline at their arc length, the car body on the chord between its
bogies, everything lowered by the static sag), the travel velocities, the static equilibrium.

References
----------
.. [1] Seed 001, sec. 2.1, Fig. 2 (car body and two bogies, 15 DOF).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Joint, RigidBody
from pydrake.systems.framework import DiagramBuilder

from vbi.equilibrium import solve_static_equilibrium
from vbi.systems.carriers import FloatingChainCarriers
from vbi.systems.tyre_contact import PrescribedTravel, TyreLaws, TyreTrackContact
from vbi.track.geometry import Alignment
from vehicles.straddle_bogie import StraddleTyres
from vehicles.suspended_monorail_bodies import diagonal_inertia, six_joint_chain


@dataclass
class CarBodies:
    """The rigid bodies of a straddle car in a (not yet finalized) plant.

    Attributes
    ----------
    plant : MultibodyPlant
    car_body : RigidBody
    car_body_joints : list of Joint
        Its six joints X, Y, Z, yaw, roll, pitch.
    bogies : list of RigidBody
    bogie_joints : list of list of Joint
    design_x_m : list of float
        Longitudinal position of each bogie's CoM relative to the car body's [m].
    design_z_m : dict of str to float
        Design height of each body's CoM above the running surface [m] (before the sag).
    sag_m : dict of str to float
        Static sag of each body below its design height [m] (the Newton start).
    """

    plant: MultibodyPlant
    car_body: RigidBody
    car_body_joints: list[Joint]
    bogies: list[RigidBody]
    bogie_joints: list[list[Joint]]
    design_x_m: list[float]
    design_z_m: dict[str, float] = field(default_factory=dict)
    sag_m: dict[str, float] = field(default_factory=dict)


def car_plant(
    *,
    car_body_mass_kg: float,
    car_body_inertia_kg_m2,
    car_body_height_m: float,
    bogie_mass_kg: float,
    bogie_inertia_kg_m2,
    bogie_height_m: float,
    bogie_x_m,
    gravity_mps2: float = 9.81,
) -> CarBodies:
    """A continuous plant with the car body and its bogies on six-joint chains (not finalized).

    Heights are the design heights of the CoMs above the running surface [m]; ``bogie_x_m``
    the bogies' positions relative to the car body's CoM [m], front first.
    """
    plant = MultibodyPlant(0.0)
    world = plant.world_frame()
    cb, cb_j = six_joint_chain(
        plant, "car_body", world, diagonal_inertia(car_body_mass_kg, car_body_inertia_kg_m2)
    )
    bogies, joints = [], []
    for i, _ in enumerate(bogie_x_m):
        b, j = six_joint_chain(
            plant, f"bogie{i + 1}", world, diagonal_inertia(bogie_mass_kg, bogie_inertia_kg_m2)
        )
        bogies.append(b)
        joints.append(j)
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, -gravity_mps2])
    z = {"car_body": float(car_body_height_m)}
    z.update({b.name(): float(bogie_height_m) for b in bogies})
    return CarBodies(plant, cb, cb_j, bogies, joints, [float(x) for x in bogie_x_m], z)


@dataclass
class StraddleCar:
    """Handles on a straddle car added to a DiagramBuilder by :func:`add_straddle_car`."""

    plant: MultibodyPlant
    contact: TyreTrackContact
    bodies: CarBodies
    tyres: StraddleTyres
    alignment: Alignment
    tyre_model: str
    gravity_mps2: float
    mass_kg: float
    floor_offset_m: float = -0.9
    params: object = None

    @property
    def tyre_names(self) -> tuple[str, ...]:
        return self.tyres.tyres.names

    def _plant_context(self, root):
        return self.plant.GetMyMutableContextFromRoot(root)

    def _chain_q(self, s: float, z: float) -> np.ndarray:
        pos, frame = self.alignment.position_and_frame(np.array([s]))
        o = pos[0] + z * frame[0][:, 2]
        return np.r_[o, float(self.alignment.heading(s)), -float(self.alignment.cant(s)), 0.0]

    def set_pose_on_track(self, root_context, s_m: float | None = None) -> None:
        """Design pose with the car body's CoM at arc length ``s_m`` (default: the travel
        start), at rest: every bogie on the centreline at its own arc length, the car body on
        the chord between its first and last bogie, each body lowered by its static sag."""
        cctx = self.contact.GetMyContextFromRoot(root_context)
        s0 = self.contact.travel_values(cctx)[1] if s_m is None else float(s_m)
        bd = self.bodies
        ctx = self._plant_context(root_context)
        q = np.zeros(self.plant.num_positions())
        ends = []
        for bg, joints, dx in zip(bd.bogies, bd.bogie_joints, bd.design_x_m, strict=True):
            name = bg.name()
            qb = self._chain_q(s0 + dx, bd.design_z_m[name] - bd.sag_m.get(name, 0.0))
            q[[j.position_start() for j in joints]] = qb
            ends.append(s0 + dx)
        al = self.alignment
        sf, sr = ends[0], ends[-1]
        pf, pr = al.position(np.array([sf, sr]))
        chord = pf - pr
        heading = math.atan2(chord[1], chord[0])
        cant = 0.5 * (float(al.cant(sf)) + float(al.cant(sr)))
        up = al.frame(np.array([sf, sr]))[:, :, 2].sum(0)
        up /= np.linalg.norm(up)
        # the chord's point at the car body's position between the end bogies
        u = (0.0 - bd.design_x_m[-1]) / (bd.design_x_m[0] - bd.design_x_m[-1])
        base = pr + u * chord
        zc = bd.design_z_m["car_body"] - bd.sag_m.get("car_body", 0.0)
        q[[j.position_start() for j in bd.car_body_joints]] = np.r_[
            base + zc * up, heading, -cant, 0.0
        ]
        self.plant.SetPositions(ctx, q)
        self.plant.SetVelocities(ctx, np.zeros(self.plant.num_velocities()))

    def set_travel_velocity(self, root_context) -> None:
        """Velocities of every body moving with the track frame at the prescribed speed:
        ``v = V (1 - kappa y_h) t``, ``yaw' = V kappa``, ``roll' = -V dphi/ds`` at the current
        projection of each body's origin."""
        cctx = self.contact.GetMyContextFromRoot(root_context)
        speed = self.contact.travel_values(cctx)[0]
        ctx = self._plant_context(root_context)
        q = self.plant.GetPositions(ctx)
        v = np.zeros(self.plant.num_velocities())
        al = self.alignment
        for joints in [self.bodies.car_body_joints, *self.bodies.bogie_joints]:
            o = q[[j.position_start() for j in joints[:3]]]
            s, y, z = al.project(o)
            k = float(al.curvature(s))
            phi = float(al.cant(s))
            h = 1e-3
            dphi = float(al.cant(s + h) - al.cant(s - h)) / (2 * h)
            y_h = y * math.cos(phi) + z * math.sin(phi)
            t = al.tangent(s)
            v[[j.velocity_start() for j in joints]] = np.r_[
                speed * (1.0 - k * y_h) * t, speed * k, -speed * dphi, 0.0
            ]
        self.plant.SetVelocities(ctx, v)

    def static_equilibrium(self, diagram, root_context, **kwargs) -> int:
        """Static equilibrium under gravity (:func:`vbi.equilibrium.solve_static_equilibrium`)
        with the prescribed speed held at zero; returns the Newton iterations."""
        cctx = self.contact.GetMyMutableContextFromRoot(root_context)
        speed, _ = self.contact.travel_values(cctx)
        self.contact.set_travel(cctx, speed_mps=0.0)
        try:
            return solve_static_equilibrium(
                diagram, root_context, gravity_mps2=self.gravity_mps2, **kwargs
            )
        finally:
            self.contact.set_travel(cctx, speed_mps=speed)

    def sensor_chains(self) -> dict[str, list]:
        """Six-joint chains of the sensor bodies by name (:mod:`vbi.sensors_3d` closed form)."""
        out = {self.bodies.car_body.name(): list(self.bodies.car_body_joints)}
        for b, j in zip(self.bodies.bogies, self.bodies.bogie_joints, strict=True):
            out[b.name()] = list(j)
        return out

    def sensor_points(self) -> dict[str, tuple[RigidBody, np.ndarray]]:
        """Named sensor points: the car-body floor above each bogie and at the centre (seed 001
        sec. 4: accelerometers on the floor), the car-body CoM and each bogie's CoM."""
        cb = self.bodies.car_body
        out = {
            "body_cg": (cb, np.zeros(3)),
            "floor_centre": (cb, np.array([0.0, 0.0, self.floor_offset_m])),
        }
        for i, (b, dx) in enumerate(zip(self.bodies.bogies, self.bodies.design_x_m, strict=True)):
            out[f"floor_bogie{i + 1}"] = (cb, np.array([dx, 0.0, self.floor_offset_m]))
            out[f"bogie{i + 1}"] = (b, np.zeros(3))
        return out

    def tyre_forces(self, root_context) -> np.ndarray:
        """``Fx, Fy, Fz, Mz`` (4, nt) of every tyre in its contact frame [N, N m] (``Fz`` the
        radial force, positive in compression)."""
        ctx = self.contact.GetMyContextFromRoot(root_context)
        return self.contact.tyre_forces_port.Eval(ctx).reshape(4, -1)


def add_straddle_car(
    builder: DiagramBuilder,
    bodies: CarBodies,
    alignment: Alignment,
    tyres: StraddleTyres,
    laws: TyreLaws,
    *,
    mass_kg: float,
    speed_mps: float,
    start_m: float,
    tyre_model: str,
    irregularity=None,
    gravity_mps2: float = 9.81,
    servo_frequency_hz: float = 1.0,
    reference_height_m: float = 0.0,
    floor_offset_m: float = -0.9,
    name: str = "straddle",
    params: object = None,
) -> StraddleCar:
    """Finalize ``bodies.plant``, add it and the tyres' contact to ``builder`` and connect them.

    Carriers: the bogies (``TyreSet.carrier`` 0, 1, ...) then the car body (the servo's body).
    ``floor_offset_m`` is the floor's height relative to the car-body CoM [m].
    """
    plant = bodies.plant
    plant.Finalize()
    plant = builder.AddNamedSystem(f"{name}_plant", plant)
    nb = len(bodies.bogies)
    carriers = FloatingChainCarriers.from_joints(
        plant, [*bodies.bogie_joints, bodies.car_body_joints]
    )
    travel = PrescribedTravel(
        speed_mps=speed_mps,
        start_m=start_m,
        mass_kg=mass_kg,
        frequency_hz=servo_frequency_hz,
        body=nb,
    )
    contact = builder.AddNamedSystem(
        f"{name}_contact",
        TyreTrackContact(
            alignment,
            tyres.tyres,
            carriers,
            laws,
            irregularity=irregularity,
            travel=travel,
            reference_height_m=reference_height_m,
        ),
    )
    builder.Connect(plant.get_state_output_port(), contact.plant_state_port)
    builder.Connect(
        contact.generalized_forces_port, plant.get_applied_generalized_force_input_port()
    )
    return StraddleCar(
        plant,
        contact,
        bodies,
        tyres,
        alignment,
        tyre_model,
        gravity_mps2,
        mass_kg,
        floor_offset_m,
        params,
    )

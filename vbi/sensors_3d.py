"""Accelerometers on a multibody vehicle: point accelerations at named sensor points.

:class:`PointAccelerometers` reads the plant's state ``[q; v]`` and generalized accelerations
``v'`` and gives, for each named point ``P`` fixed on a body ``B``, the kinematic acceleration
of ``P`` (gravity not included, i.e. what a seismic accelerometer reads after removing the
static 1 g) expressed in the body frame ``B`` (x forward, y left, z up on the car body: the
floor's longitudinal, lateral and vertical), and ``B``'s angular acceleration in ``B`` (roll,
pitch, yaw). Output layout, per point: ``[a_x, a_y, a_z, alpha_x, alpha_y, alpha_z]`` (6
entries per point, in the order of the points).

For each sensor body (once, however many points it carries) a private plant context gives the
pose ``R_WB``, the spatial-velocity Jacobian ``J_B`` of its origin and the bias acceleration
``Jdot_B v``, so that ``V_WB = J_B v`` and ``A_WB = J_B v' + Jdot_B v`` (the body's spatial
velocity and acceleration, exactly what the plant's body-acceleration output computes); then
for all points at once ``a_P = a_Bo + alpha x r + omega x (omega x r)`` with
``r = R_WB p_BoP_B`` (world frame), rotated into ``B``. Only vector ports are read (the plant's
all-body pose, velocity and acceleration lists would be converted to Python objects for every
body of the plant). The ports are evaluated only when the output is (at the logging rate), so
the system adds nothing to the cost of a derivative evaluation.
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import BasicVector, LeafSystem

#: Components per sensor point, in output order.
COMPONENTS = ("ax", "ay", "az", "alpha_x", "alpha_y", "alpha_z")


class PointAccelerometers(LeafSystem):
    """Point accelerations and body angular accelerations at named points (module docstring).

    Parameters
    ----------
    plant : MultibodyPlant
        Finalized continuous plant (its body pose / velocity / acceleration ports are used).
    points : dict
        ``name -> (body, p_BoP_B (3,) [m])``, e.g. a vehicle's ``sensor_points()``.
    """

    def __init__(self, plant, points: dict) -> None:
        super().__init__()
        self.names = list(points)
        self.plant = plant
        bodies, slot = [], {}
        for n in self.names:
            body = points[n][0]
            if int(body.index()) not in slot:
                slot[int(body.index())] = len(bodies)
                bodies.append(body)
        self._bodies = tuple((b, b.body_frame()) for b in bodies)
        self._point_body = np.array([slot[int(points[n][0].index())] for n in self.names], int)
        self._p = np.array([np.asarray(points[n][1], float) for n in self.names]).reshape(-1, 3)
        self._context = plant.CreateDefaultContext()
        self._nv = plant.num_velocities()
        self.state_port = self.DeclareVectorInputPort(
            "plant_state", plant.num_positions() + self._nv
        )
        self.generalized_accelerations_port = self.DeclareVectorInputPort(
            "generalized_accelerations", self._nv
        )
        self.output_port = self.DeclareVectorOutputPort(
            "point_accelerations", BasicVector(6 * len(self.names)), self._calc
        )

    def connect(self, builder, plant) -> None:
        """Wire the plant's state and generalized-acceleration ports into this system."""
        builder.Connect(plant.get_state_output_port(), self.state_port)
        builder.Connect(
            plant.get_generalized_acceleration_output_port(), self.generalized_accelerations_port
        )

    def column_names(self, prefix: str = "vehicle_") -> list[str]:
        """Column names with units, ``<prefix><point>_<component>_<unit>``."""
        out = []
        for n in self.names:
            out += [
                f"{prefix}{n}_longitudinal_acceleration_mps2",
                f"{prefix}{n}_lateral_acceleration_mps2",
                f"{prefix}{n}_vertical_acceleration_mps2",
                f"{prefix}{n}_roll_acceleration_radps2",
                f"{prefix}{n}_pitch_acceleration_radps2",
                f"{prefix}{n}_yaw_acceleration_radps2",
            ]
        return out

    def body_kinematics(
        self, x: np.ndarray, vdot: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rotations ``R_WB`` (nb, 3, 3), spatial velocities ``[w; v]`` (nb, 6) [rad/s, m/s] and
        spatial accelerations ``[alpha; a]`` (nb, 6) [rad/s^2, m/s^2] of the body origins of
        the sensor bodies (world), from the plant state ``x`` and accelerations ``vdot``."""
        plant, ctx = self.plant, self._context
        plant.SetPositionsAndVelocities(ctx, x)
        nb = len(self._bodies)
        rot = np.empty((nb, 3, 3))
        jac = np.empty((nb, 6, self._nv))
        bias = np.empty((nb, 6))
        kv, world, origin = JacobianWrtVariable.kV, plant.world_frame(), np.zeros(3)
        for i, (body, frame) in enumerate(self._bodies):
            rot[i] = plant.EvalBodyPoseInWorld(ctx, body).rotation().matrix()
            jac[i] = plant.CalcJacobianSpatialVelocity(ctx, kv, frame, origin, world, world)
            bias[i] = plant.CalcBiasSpatialAcceleration(
                ctx, kv, frame, origin, world, world
            ).get_coeffs()
        vel = jac @ x[-self._nv :]
        acc = jac @ vdot + bias
        return rot, vel, acc

    def _calc(self, context, output) -> None:
        rot, vel, acc = self.body_kinematics(
            np.asarray(self.state_port.Eval(context)),
            np.asarray(self.generalized_accelerations_port.Eval(context)),
        )
        pb = self._point_body
        R, w, alpha, a_o = rot[pb], vel[pb, :3], acc[pb, :3], acc[pb, 3:]
        r = np.einsum("pij,pj->pi", R, self._p)
        a_p = a_o + _cross(alpha, r) + _cross(w, _cross(w, r))
        out = np.einsum("pji,pkj->pki", R, np.stack([a_p, alpha], axis=1))  # R^T [a_p, alpha]
        output.SetFromVector(out.ravel())


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross products of (n, 3) arrays."""
    i, j = [1, 2, 0], [2, 0, 1]
    return a[:, i] * b[:, j] - a[:, j] * b[:, i]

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

Bodies on six-joint chains from the world (prismatic X, Y, Z, revolute yaw, roll, pitch,
:class:`~vbi.systems.carriers.FloatingChainCarriers`; the ``chains`` argument) need no plant
context: ``R = Rz(yaw) Rx(roll) Ry(pitch)``, ``a_Bo = (X'', Y'', Z'')``,
``omega = yaw' Z + roll' c0 + pitch' c1`` and
``alpha = yaw'' Z + roll'' c0 + pitch'' c1 + roll' c0' + pitch' c1'`` with the roll axis
``c0 = Rz x`` and the pitch axis ``c1 = Rz Rx y``. When every sensor body is such a chain the
whole output is one compiled call (``chain_point_accelerations``, numba), about ten times
less than the plant queries; a test checks it against them.
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import BasicVector, LeafSystem

from vbi.contact.tyre_formulas import chain_angular_velocity, chain_axes
from vbi.systems import tyre_kernels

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
    chains : dict, optional
        ``body name -> its six joints`` (X, Y, Z, yaw, roll, pitch from the world) for sensor
        bodies on six-joint chains; when every sensor body has one the closed form is used
        (module docstring).
    compiled : bool
        Use the closed form (numba) when it applies; ``False`` keeps the plant queries.
    """

    def __init__(self, plant, points: dict, chains: dict | None = None, compiled: bool = True):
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
        chains = chains or {}
        self._chain_index = None
        if compiled and tyre_kernels.AVAILABLE and all(b.name() in chains for b in bodies):
            nq = plant.num_positions()
            idx = []
            for b in bodies:
                joints = list(chains[b.name()])
                if len(joints) != 6:
                    raise ValueError(f"chains[{b.name()!r}] must list six joints")
                q = [j.position_start() for j in joints]
                v = [j.velocity_start() for j in joints]
                idx.append([*q, *(nq + i for i in v), *v])
            self._chain_index = np.array(idx, dtype=np.int64)  # (nb, 18): q, x of v, v
            self._p_c = np.ascontiguousarray(self._p)
            self._point_body_c = self._point_body.astype(np.int64)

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

    def point_accelerations(self, x: np.ndarray, vdot: np.ndarray) -> np.ndarray:
        """The output (6 per point) from the plant state ``x`` and accelerations ``vdot``."""
        x, vdot = np.asarray(x, dtype=float), np.asarray(vdot, dtype=float)
        if self._chain_index is not None:
            return chain_point_accelerations(
                x, vdot, self._chain_index, self._point_body_c, self._p_c
            )
        rot, vel, acc = self.body_kinematics(x, vdot)
        pb = self._point_body
        R, w, alpha, a_o = rot[pb], vel[pb, :3], acc[pb, :3], acc[pb, 3:]
        r = np.einsum("pij,pj->pi", R, self._p)
        a_p = a_o + _cross(alpha, r) + _cross(w, _cross(w, r))
        out = np.einsum("pji,pkj->pki", R, np.stack([a_p, alpha], axis=1))  # R^T [a_p, alpha]
        return out.ravel()

    def _calc(self, context, output) -> None:
        output.SetFromVector(
            self.point_accelerations(
                self.state_port.Eval(context), self.generalized_accelerations_port.Eval(context)
            )
        )


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross products of (n, 3) arrays."""
    i, j = [1, 2, 0], [2, 0, 1]
    return a[:, i] * b[:, j] - a[:, j] * b[:, i]


@tyre_kernels._jit
def chain_point_accelerations(x, vdot, index, point_body, p):
    """Point accelerations and angular accelerations in the body frames (6 per point) of
    points ``p`` (np, 3) on bodies of six-joint chains (module docstring).

    ``index`` (nb, 18): per body the positions of ``X, Y, Z, yaw, roll, pitch`` in ``x``, of
    their rates in ``x`` and in ``vdot``; ``point_body`` (np,): the body of each point.
    """
    nb = index.shape[0]
    rot = np.empty((nb, 3, 3))
    w = np.empty((nb, 3))
    al = np.empty((nb, 3))
    ao = np.empty((nb, 3))
    for b in range(nb):
        j = index[b]
        yaw, roll, pitch = x[j[3]], x[j[4]], x[j[5]]
        dyaw, droll, dpitch = x[j[9]], x[j[10]], x[j[11]]
        ddyaw, ddroll, ddpitch = vdot[j[15]], vdot[j[16]], vdot[j[17]]
        r0, c1, r2, c0, c2 = chain_axes(yaw, roll, pitch)
        wb = chain_angular_velocity(c0, c1, dyaw, droll, dpitch)
        # the axes' rates: c0' = yaw' z x c0, c1' = yaw' z x c1 + roll' c0 x c1 (= c2)
        dc0 = (-c0[1] * dyaw, c0[0] * dyaw, 0.0)
        dc1 = (-c1[1] * dyaw + c2[0] * droll, c1[0] * dyaw + c2[1] * droll, c2[2] * droll)
        for i in range(3):
            rot[b, i, 0] = r0[i]
            rot[b, i, 1] = c1[i]
            rot[b, i, 2] = r2[i]
            w[b, i] = wb[i]
            al[b, i] = ddroll * c0[i] + ddpitch * c1[i] + droll * dc0[i] + dpitch * dc1[i]
            ao[b, i] = vdot[j[12 + i]]
        al[b, 2] += ddyaw
    n = p.shape[0]
    out = np.empty(6 * n)
    for k in range(n):
        b = point_body[k]
        r = np.empty(3)
        for i in range(3):
            r[i] = rot[b, i, 0] * p[k, 0] + rot[b, i, 1] * p[k, 1] + rot[b, i, 2] * p[k, 2]
        wx, wy, wz = w[b, 0], w[b, 1], w[b, 2]
        ax, ay, az = al[b, 0], al[b, 1], al[b, 2]
        # omega x r, then a_P = a_o + alpha x r + omega x (omega x r)
        ux, uy, uz = wy * r[2] - wz * r[1], wz * r[0] - wx * r[2], wx * r[1] - wy * r[0]
        a_p = (
            ao[b, 0] + (ay * r[2] - az * r[1]) + (wy * uz - wz * uy),
            ao[b, 1] + (az * r[0] - ax * r[2]) + (wz * ux - wx * uz),
            ao[b, 2] + (ax * r[1] - ay * r[0]) + (wx * uy - wy * ux),
        )
        for i in range(3):  # R^T a_P and R^T alpha
            out[6 * k + i] = rot[b, 0, i] * a_p[0] + rot[b, 1, i] * a_p[1] + rot[b, 2, i] * a_p[2]
            out[6 * k + 3 + i] = rot[b, 0, i] * ax + rot[b, 1, i] * ay + rot[b, 2, i] * az
    return out

"""Drake's linearization of the seed 001 car against seed 001 eqs 5-12 built by hand.

The stiffness and damping matrices are assembled from the relative displacements of seed 001
eqs 8-12 (``K = sum k a a^T`` for ``R = a . q``, i.e. eqs 3-4 substituted into eq 1) with the
car's parameters, in the plant's chain coordinates (X, Y, Z, yaw, roll, pitch of each body;
the paper's ``(-1)^n``, ``(-1)^i`` are the side and end signs ``y_n = +-L_y2``,
``dx_i = +-L_x``; the ``(-1)^n`` on ``theta_x11 L_z1`` in eq 12 is a misprint, a side-dependent
sign would cancel in the sum over both springs). Three terms the paper does not have are added
by hand with their formulas: the traction link and the pitch restraint (the plant's
longitudinal DOF and bogie pitch, see ``Seed001Parameters``), and the preload term of the
side-face tyres: a disc pressed on a plane with force ``P`` gains ``P y_c`` in yaw and
``P (y_c - r)`` in roll (``P`` times the second derivative of the deflection
``delta = r sqrt(1 - (N.a)^2) - h``; ``y_c`` the wheel centre's lateral distance from the bogie
CoM, ``r`` its radius).

The plant is linearized about its static equilibrium at a gravity of 0.01 m/s^2: the tyres stay
in contact (their laws are linear) while the weights' geometric terms, which eqs 5-7 leave out
(the -m g h of bodies on springs below their CoM), shrink to 1e-3 of their size. The driving
tyres have no slip forces here (eq 13 is radial only).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
from pydrake.systems.framework import DiagramBuilder

from vbi.track.geometry import Alignment, Straight
from vehicles import modes
from vehicles.straddle_seed001 import add_seed001_car, dof_indices
from vehicles.straddle_seed001_params import Seed001Parameters

X, Y, Z, YAW, ROLL, PITCH = range(6)  # six-joint chain order


@pytest.fixture(scope="module")
def linearized():
    p = Seed001Parameters()
    al = Alignment([Straight(200.0)], start_xyz_m=(-100.0, 0.0, 0.0))
    b = DiagramBuilder()
    car = add_seed001_car(
        b, al, p, speed_mps=0.0, start_m=100.0, driving_slip=False, gravity_mps2=0.01
    )
    d = b.Build()
    ctx = d.CreateDefaultContext()
    car.set_pose_on_track(ctx)
    car.static_equilibrium(d, ctx)
    return p, car, modes.linearize(car, ctx)


def hand_matrices(p: Seed001Parameters, car) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``M``, ``K``, ``C`` of seed 001 eqs 2 and 5-12 (plus the three stated terms)."""
    bd = car.bodies
    nv = car.plant.num_velocities()
    m = np.zeros((nv, nv))
    k = np.zeros((nv, nv))
    c = np.zeros((nv, nv))
    cb = bd.car_body_joints

    def v(chain, dof: int) -> int:
        return chain[dof].velocity_start()

    def spring(kk: float, cc: float, terms) -> None:
        a = np.zeros(nv)
        for (chain, dof), coef in terms:
            a[v(chain, dof)] += coef
        k[:] += kk * np.outer(a, a)
        c[:] += cc * np.outer(a, a)

    # eq 2: kinetic energy, principal axes along the chain axes at the level pose
    ixx, iyy, izz = p.car_body_inertia_kg_m2
    for dof, val in zip((X, Y, Z, YAW, ROLL, PITCH), (1, 1, 1, izz, ixx, iyy), strict=True):
        m[v(cb, dof), v(cb, dof)] = p.car_body_mass_kg if val == 1 else val
    bx, by, bz = p.bogie_inertia_kg_m2
    for bg in bd.bogie_joints:
        for dof, val in zip((X, Y, Z, YAW, ROLL, PITCH), (None,) * 3 + (bz, bx, by), strict=True):
            m[v(bg, dof), v(bg, dof)] = p.bogie_mass_kg if val is None else val
    lz1, ly2 = p.car_body_cg_above_springs_m, p.spring_half_spacing_m
    for bg, dx in zip(bd.bogie_joints, bd.design_x_m, strict=True):
        for yn in (ly2, -ly2):
            # eq 8: R_i1jn = z11 - z2i + y_n (theta_x11 - theta_x2i) - dx_i theta_y11
            spring(
                p.spring_vertical_stiffness_N_per_m,
                p.spring_vertical_damping_Ns_per_m,
                [((cb, Z), 1), ((bg, Z), -1), ((cb, ROLL), yn), ((bg, ROLL), -yn),
                 ((cb, PITCH), -dx)],
            )  # fmt: skip
            # eq 12: R_i5jn = y11 - y2i + L_z1 theta_x11 + dx_i theta_z11
            spring(
                p.spring_lateral_stiffness_N_per_m,
                p.spring_lateral_damping_Ns_per_m,
                [((cb, Y), 1), ((bg, Y), -1), ((cb, ROLL), lz1), ((cb, YAW), dx)],
            )
        # not in seed 001: traction link at the bogie CoM and the relative pitch restraint
        spring(
            p.traction_stiffness_N_per_m,
            p.traction_damping_Ns_per_m,
            [((cb, X), 1), ((bg, X), -1), ((cb, PITCH), -lz1)],
        )
        spring(
            p.bogie_pitch_stiffness_Nm_per_rad,
            p.bogie_pitch_damping_Nms_per_rad,
            [((cb, PITCH), 1), ((bg, PITCH), -1)],
        )
        for yn in (p.driving_half_track_m, -p.driving_half_track_m):
            # eq 9: R_i2jn = z2i + y_n theta_x2i
            spring(
                p.driving_radial_stiffness_N_per_m,
                p.driving_radial_damping_Ns_per_m,
                [((bg, Z), 1), ((bg, ROLL), yn)],
            )
        for xj in (p.steering_half_wheelbase_m, -p.steering_half_wheelbase_m):
            for _side in range(2):
                # eq 10: R_i3jn = y2i + x_j theta_z2i
                spring(
                    p.steering_stiffness_N_per_m,
                    p.steering_damping_Ns_per_m,
                    [((bg, Y), 1), ((bg, YAW), xj)],
                )
        for _side in range(2):
            # eq 11: R_i4jn = y2i + L_z3 theta_x2i
            spring(
                p.stabilizing_stiffness_N_per_m,
                p.stabilizing_damping_Ns_per_m,
                [((bg, Y), 1), ((bg, ROLL), p.stabilizing_below_cg_m)],
            )
        # not in seed 001: preload P of the disc tyres on the side faces
        for preload, r, kk, count in (
            (p.steering_preload_N, p.steering_radius_m, p.steering_stiffness_N_per_m, 4),
            (p.stabilizing_preload_N, p.stabilizing_radius_m, p.stabilizing_stiffness_N_per_m, 2),
        ):
            y_c = 0.5 * p.beam_width_m + r - preload / kk
            k[v(bg, YAW), v(bg, YAW)] += count * preload * y_c
            k[v(bg, ROLL), v(bg, ROLL)] += count * preload * (y_c - r)
    return m, k, c


def test_stiffness_and_damping_equal_seed001_eqs_5_to_12(linearized):
    p, car, lin = linearized
    m, k, c = hand_matrices(p, car)
    idx = dof_indices(car)  # the 15 DOFs of seed 001 Table 1
    assert idx.size == 15
    np.testing.assert_allclose(lin.M, m, rtol=1e-12, atol=1e-9)
    # measured: max |K_drake - K_hand| = 3.0e-5 max |K| (the residual weight at g = 0.01 on the
    # body pitch), max |C_drake - C_hand| = 7.7e-6 max |C|
    assert np.abs(lin.K - k).max() < 1e-4 * np.abs(k).max()
    assert np.abs(lin.C - c).max() < 3e-5 * np.abs(c).max()
    # the 15 x 15 block of Table 1 on its own, entry by entry relative to its diagonal
    scale = np.sqrt(np.outer(np.diag(k)[idx], np.diag(k)[idx]))
    assert np.abs(lin.K[np.ix_(idx, idx)] - k[np.ix_(idx, idx)]).max() < 1e-4 * scale.max()


def test_eigenfrequencies_of_the_hand_model_equal_the_mode_table(linearized):
    p, car, lin = linearized
    m, k, _ = hand_matrices(p, car)
    w2 = sla.eigh(k, m, eigvals_only=True)
    f_hand = np.sqrt(np.clip(w2, 0.0, None)) / (2.0 * np.pi)
    f_hand = f_hand[f_hand > 0.05]  # the free longitudinal motion (the servo is left out)
    table = modes.vehicle_modes(lin)
    assert len(table) == 17
    # measured 2.4e-4 relative: the residual weight's pendulum terms on the soft modes (bogie
    # pitch, car-body upper sway); the lowest mode is the car-body upper sway
    np.testing.assert_allclose(table["frequency_hz"].to_numpy(), f_hand, rtol=7.5e-4)
    assert table["description"].iloc[0].startswith("car body roll")


def test_mode_table_function_weightless_and_with_gravity(linearized):
    from vehicles.straddle_seed001 import mode_table

    p, car, lin = linearized
    m, k, _ = hand_matrices(p, car)
    f_hand = np.sqrt(np.clip(sla.eigh(k, m, eigvals_only=True), 0.0, None)) / (2.0 * np.pi)
    light = mode_table(p, gravity_mps2=0.01)
    np.testing.assert_allclose(light["frequency_hz"], f_hand[f_hand > 0.05], rtol=7.5e-4)
    # with the weights, the car body standing on springs 1.3 m below its CoM loses roll
    # stiffness (the -m g h the paper's eq 5 leaves out): upper sway 0.468 -> 0.360 Hz at AW2
    full = mode_table(p)
    assert full["description"].iloc[0].startswith("car body roll")
    assert full["frequency_hz"].iloc[0] < 0.85 * light["frequency_hz"].iloc[0]

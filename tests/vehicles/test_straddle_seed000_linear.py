"""Seed 000's 3D car linearized: Drake's matrices against the elements of seed 000 eqs 13-25.

Seed 000's equations of the bogie (eq 13 vertical, eq 24 lateral, eq 25 roll; eq 22 the guide
and stabilizing tyres' radial deformations ``Dz_G = y_b - phi_b h_G -+ psi_b s_G``,
``Dz_S = y_b + phi_b h_S``) are sums of linear elements, each ``k (e . (u_c - u_b))^2 / 2``
with ``u`` the small displacement of its attachment point. The hand matrices here are those
sums over the elements at the positions of seed 000 Table 1 (``l_S``, ``h_Sb``, ``l_V``,
``h_V``, ``s_G``, ``h_G``, ``h_S``, ``l_D``, ``s_D``), in one sign convention (right-handed
rotations about x forward, y left, z up; the paper's own signs are not consistent between
its equations, e.g. ``h_Sb w_b`` in eqs 24 and 25). Not in seed 000: the traction links and
the air springs' longitudinal stiffness (its longitudinal equations are left out).

Sources of the asserted numbers: the element sums (exact); for the tyres at the static
equilibrium, the preloads' geometric stiffness on top: a preloaded tyre whose disc turns by
``theta`` about an axis other than its own loses ``r theta^2 / 2`` of deflection (the
camber of a disc: ``-P r``) and its load ``P`` at the lever ``L`` of its centre acts as a
pendulum (``+P L``): pitch ``4 P_D (h_b + r_D)`` (the driving discs turn about their axles),
roll ``4 P_D h_b + sum P (y_c - r)`` and yaw ``sum P y_c`` (the face tyres, centres ``y_c``
out).
"""

from __future__ import annotations

import math

import numpy as np

from vehicles import modes
from vehicles.straddle_seed000 import equilibrium_car
from vehicles.straddle_seed000_params import Seed000Parameters

P = Seed000Parameters()
EX, EY, EZ = np.eye(3)
#: body DOFs in the hand matrices: x, y, z, roll, pitch, yaw (chain order X, Y, Z, yaw, roll,
#: pitch)
ORDER = (0, 1, 2, 4, 5, 3)


def _indices(car) -> np.ndarray:
    chains = [car.bodies.car_body_joints, *car.bodies.bogie_joints]
    return np.array([chains[b][j].velocity_start() for b in range(3) for j in ORDER])


def _row(body: int, r_b, e, other: int | None = None, r_o=None) -> np.ndarray:
    """``e . (u_other(r_o) - u_body(r_b))`` per DOF (18): small displacement ``d + theta x r``."""
    j = np.zeros(18)
    j[6 * body : 6 * body + 3] -= e
    j[6 * body + 3 : 6 * body + 6] -= np.cross(r_b, e)  # e . (theta x r) = theta . (r x e)
    if other is not None:
        j[6 * other : 6 * other + 3] += e
        j[6 * other + 3 : 6 * other + 6] += np.cross(r_o, e)
    return j


def _suspension(p: Seed000Parameters) -> tuple[np.ndarray, np.ndarray]:
    """Stiffness and damping of the air springs (eq 13: K_S, C_S; eqs 24-25: K_Sy, C_Sy), the
    lateral shock absorbers (C_V cos a lateral, C_V sin a vertical) and the traction links."""
    k, c = np.zeros((18, 18)), np.zeros((18, 18))
    dz = p.bogie_cg_height_m - p.body_cg_height_m
    cv, a = p.lateral_damper_damping_Ns_per_m, p.lateral_damper_angle_rad
    for bogie, dx in ((1, p.half_bogie_distance_m), (2, -p.half_bogie_distance_m)):
        for sl in (1.0, -1.0):
            rb = np.array([0.0, sl * p.air_spring_half_span_m, p.air_spring_above_bogie_m])
            for e, kk, cc in (
                (
                    EX,
                    p.air_spring_longitudinal_stiffness_N_per_m,
                    p.air_spring_lateral_damping_Ns_per_m,
                ),
                (EY, p.air_spring_lateral_stiffness_N_per_m, p.air_spring_lateral_damping_Ns_per_m),
                (EZ, p.air_spring_stiffness_N_per_m, p.air_spring_damping_Ns_per_m),
            ):
                j = _row(bogie, rb, e, 0, rb + [dx, 0.0, dz])
                k += kk * np.outer(j, j)
                c += cc * np.outer(j, j)
            rb = np.array([0.0, sl * p.lateral_damper_half_span_m, p.lateral_damper_above_bogie_m])
            for e, cc in ((EY, cv * math.cos(a)), (EZ, cv * math.sin(a))):
                j = _row(bogie, rb, e, 0, rb + [dx, 0.0, dz])
                c += cc * np.outer(j, j)
        j = _row(bogie, np.zeros(3), EX, 0, np.array([dx, 0.0, dz]))
        k += p.traction_stiffness_N_per_m * np.outer(j, j)
        c += p.traction_damping_Ns_per_m * np.outer(j, j)
    return k, c


def _tyres(p: Seed000Parameters, gravity_mps2: float) -> tuple[np.ndarray, np.ndarray]:
    """Tyre stiffness (elastic, eqs 21-25, plus the preloads' geometric terms) and damping."""
    k, c = np.zeros((18, 18)), np.zeros((18, 18))
    w, d_g = 0.5 * p.beam_width_m, p.guide_preload_N / p.guide_stiffness_N_per_m
    d_s = p.stabilizing_preload_N / p.stabilizing_stiffness_N_per_m
    load = p.driving_tyre_static_load_N(gravity_mps2)
    h_b, r_d = p.bogie_cg_below_top_m, p.driving_radius_m
    for bogie in (1, 2):
        face = []  # (x, height, stiffness, damping, preload, centre's lateral distance, radius)
        for x in (p.guide_half_wheelbase_m, -p.guide_half_wheelbase_m):
            face.append((x, p.guide_above_bogie_m, p.guide_stiffness_N_per_m,
                         p.guide_damping_Ns_per_m, p.guide_preload_N,
                         w + p.guide_radius_m - d_g, p.guide_radius_m))  # fmt: skip
        face.append((0.0, -p.stabilizing_below_bogie_m, p.stabilizing_stiffness_N_per_m,
                     p.stabilizing_damping_Ns_per_m, p.stabilizing_preload_N,
                     w + p.stabilizing_radius_m - d_s, p.stabilizing_radius_m))  # fmt: skip
        roll = 4 * load * h_b
        yaw = 0.0
        for x, h, kk, cc, pre, yc, r in face:
            for _side in (0, 1):  # the left and the right tyre: eq 22's Dz_L and Dz_R
                j = _row(bogie, np.array([x, 0.0, h]), EY)
                k += kk * np.outer(j, j)
                c += cc * np.outer(j, j)
                roll += pre * (yc - r)
                yaw += pre * yc
        for x in (p.half_wheelbase_m, -p.half_wheelbase_m):
            for y in (p.driving_half_track_m, -p.driving_half_track_m):
                j = _row(bogie, np.array([x, y, 0.0]), EZ)
                k += p.tyre_stiffness_N_per_m * np.outer(j, j)
                c += p.tyre_damping_Ns_per_m * np.outer(j, j)
        i = 6 * bogie
        k[i + 3, i + 3] += roll
        k[i + 4, i + 4] += 4 * load * (h_b + r_d)
        k[i + 5, i + 5] += yaw
    return k, c


def test_suspension_matrices_are_the_elements_of_eqs_13_24_25():
    # without gravity (no preloads) Drake's plant part is the elements' sum; measured 5e-16
    car, _, ctx = equilibrium_car(P, gravity_mps2=0.0)
    lin = modes.linearize(car, ctx)
    idx = _indices(car)
    k, c = _suspension(P)
    np.testing.assert_allclose(lin.K_plant[np.ix_(idx, idx)], k, rtol=0, atol=1e-12 * abs(k).max())
    np.testing.assert_allclose(lin.C_plant[np.ix_(idx, idx)], c, rtol=0, atol=1e-12 * abs(c).max())


def test_tyre_tangents_are_eqs_21_to_25_with_the_preloads():
    # at the static equilibrium under gravity: the guide and stabilizing tyres' K_G Dz of eq 22
    # on both faces, the driving tyres' K_D at (+-s_D, +-l_D), and the preloads' geometric
    # terms (module docstring); measured 8e-8 (K) and 3e-9 (C) of the largest entry (the
    # contact's central differences)
    car, _, ctx = equilibrium_car(P, gravity_mps2=9.81)
    lin = modes.linearize(car, ctx)
    idx = _indices(car)
    k, c = _tyres(P, 9.81)
    kt = lin.K_tyres[np.ix_(idx, idx)]
    np.testing.assert_allclose(kt, k, rtol=0, atol=3e-7 * abs(k).max())
    ct = lin.C_tyres[np.ix_(idx, idx)]
    np.testing.assert_allclose(ct, c, rtol=0, atol=1e-8 * abs(c).max())


def test_no_tyre_couples_the_car_body():
    # the tyres touch the bogies only: no tyre stiffness on a car-body DOF (exact)
    car, _, ctx = equilibrium_car(P, gravity_mps2=9.81)
    lin = modes.linearize(car, ctx)
    idx = _indices(car)[:6]
    assert np.abs(lin.K_tyres[idx]).max() == 0.0 and np.abs(lin.K_tyres[:, idx]).max() == 0.0

"""The compiled tyre-contact kernels (:mod:`vbi.systems.tyre_kernels`) against the numpy
reference code they replace, on the two-car SMS train: contact geometry, forces, generalized
forces and deck loads at random states (1e-10 relative), and the closed-form six-joint-chain
carriers of the train against Drake's poses and Jacobians (:class:`PlantCarriers`)."""

import dataclasses

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from vbi.systems import tyre_kernels
from vbi.systems.carriers import PlantCarriers
from vbi.systems.tyre_kinematics import projection_tables
from vbi.track.geometry import Alignment, Arc, Straight
from vbi.track.irregularity import TrackIrregularity
from vehicles.suspended_monorail import add_train
from vehicles.suspended_monorail_params import SMSParameters

pytestmark = pytest.mark.skipif(not tyre_kernels.AVAILABLE, reason="numba not installed")

V = 30.0 / 3.6
OUTPUTS = (
    "generalized_forces",
    "deck_loads",
    "Fx",
    "Fy",
    "Fz",
    "Mz",
    "force_world",
    "deflection",
    "deflection_rate",
    "slip_angle",
    "longitudinal_slip",
    "in_contact",
)


def _pair(tyre_model="iwtcm", params=None, irregularity=None, start=28.0):
    """The same train twice: compiled kernels and the numpy reference."""
    # a straight into an R = 100 m arc (seed 003's curve); the train on both (start 28 m:
    # the projection iterates) or on the arc only (80 m: the compiled closed form)
    al = Alignment([Straight(30.0), Arc(100.0, 100.0)])
    out = []
    for compiled in (True, False):
        builder = DiagramBuilder()
        train = add_train(
            builder,
            al,
            params,
            speed_mps=V,
            start_m=start,
            tyre_model=tyre_model,
            irregularity=irregularity,
            compiled=compiled,
        )
        out.append((train, builder))
    return out


def _states(train, builder, rng, n):
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    train.set_pose_on_track(ctx)
    x0 = train.plant.GetPositionsAndVelocities(train.plant.GetMyContextFromRoot(ctx))
    nq = x0.size // 2
    for _ in range(n):
        x = x0.copy()
        x[:nq] += 2e-3 * rng.normal(size=nq)  # deflections of a few mm, both signs
        x[nq:] = 0.2 * rng.normal(size=nq)
        yield x


def _max_rel(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300)


@pytest.mark.parametrize(
    ("tyre_model", "start"), [("iwtcm", 28.0), ("linear", 28.0), ("iwtcm", 80.0)]
)
def test_compiled_contact_equals_the_numpy_code(tyre_model, start):
    # One source of the laws (vbi.contact.tyre_formulas: radial, FIALA, linear slip, slip
    # angle, chain axes), compiled for the kernels and called on arrays by the numpy code:
    # measured 1.9e-14 relative at most (Mz; the same before the formulas were shared, when
    # they were written twice); 1e-10 is the brief's bound for a new kernel.
    irr = TrackIrregularity.from_psd(
        "german_low_interference",
        lateral_psd="german_low_interference_alignment",
        length_m=150.0,
        spacing_m=0.1,
        wavelength_min_m=1.0,
        wavelength_max_m=80.0,
        seed=5,
    )
    (fast, builder), (ref, _) = _pair(tyre_model, irregularity=irr, start=start)
    assert fast.contact._forces.compiled and not ref.contact._forces.compiled
    assert fast.contact._forces._profiles.fused  # the one-table lookup inside the kernel
    assert fast.contact._kinematics._fused is not None  # carriers, gather, projection compiled
    rng = np.random.default_rng(11)
    nt = fast.contact.n_tyres
    lifted = 0
    for x in _states(fast, builder, rng, 6):
        deck = 1e-3 * rng.normal(size=6 * nt)
        spin = V / 0.5 + rng.normal(size=nt)
        for kw in ({}, {"deck": deck}, {"deck": deck, "wheel_spin": spin}):
            a = fast.contact.evaluate(x, time_s=0.4, **kw)
            b = ref.contact.evaluate(x, time_s=0.4, **kw)
            for name in OUTPUTS:
                assert _max_rel(getattr(a, name), getattr(b, name)) < 1e-10, name
            assert a.travel_force == pytest.approx(b.travel_force, rel=1e-12)
            lifted += int(np.sum(~b.in_contact))
        ka, kb = fast.contact.kinematics(x, 0.4), ref.contact.kinematics(x, 0.4)
        for name in ("s", "s_dot", "frames", "deflection_and_rate", "slip_velocity"):
            assert _max_rel(getattr(ka, name), getattr(kb, name)) < 1e-10, name
    assert lifted > 0  # the random states lift some tyres: the no-tension branch is covered


def test_compiled_contact_with_rolling_resistance_and_no_spin_input():
    # Rolling resistance (free rolling, no spin port) adds Fx = -Crr Fz / r_e tanh(vx / v_eps).
    params = dataclasses.replace(SMSParameters(), rolling_resistance_m=0.004)
    (fast, builder), (ref, _) = _pair("iwtcm", params=params)
    assert fast.contact._forces._rolling_resistance
    rng = np.random.default_rng(5)
    for x in _states(fast, builder, rng, 4):
        a, b = fast.contact.evaluate(x, time_s=0.1), ref.contact.evaluate(x, time_s=0.1)
        for name in OUTPUTS:
            assert _max_rel(getattr(a, name), getattr(b, name)) < 1e-10, name


def test_train_carriers_in_closed_form_equal_drake_poses_and_jacobians():
    # The train's bogies and lead car body hang from the world on six-joint chains
    # (suspended_monorail_bodies.six_joint_chain): FloatingChainCarriers' closed form against
    # Drake's EvalBodyPoseInWorld / CalcJacobianSpatialVelocity (PlantCarriers) at random
    # states, positions to 1e-12 m and generalized forces to 1e-12 relative (round-off).
    (fast, builder), _ = _pair()
    chain = fast.contact.carriers
    drake = PlantCarriers(fast.plant, [*fast.layout.bogies, fast.layout.cars[0].car_body])
    rng = np.random.default_rng(2)
    for x in _states(fast, builder, rng, 5):
        x = x.copy()
        nq = x.size // 2
        x[:nq] += 0.3 * rng.normal(size=nq)  # large rotations too
        a, b = chain.kinematics(x), drake.kinematics(x)
        for i in range(4):
            np.testing.assert_allclose(
                a[i], b[i], rtol=0, atol=1e-12 * max(1.0, np.abs(b[i]).max())
            )
        force, moment = rng.normal(size=(2, chain.n_bodies, 3)) * 1e4
        ga = chain.generalized_force(force, moment, a[4], a[5])
        gb = drake.generalized_force(force, moment, b[4], b[5])
        assert _max_rel(ga, gb) < 1e-12


def test_compiled_stacked_mode_shapes_equal_the_hermite_table():
    # vbi.systems.modal_kernels.hermite_shapes against HermiteShapeTable.evaluate (numpy) on
    # three random blocks, contacts inside the grid, on its nodes, and on both end tapers
    # (inside and beyond the taper): the same interpolant, 1e-12 relative (round-off).
    from vbi.systems.modal_bridge import _HERMITE, HermiteShapeTable
    from vbi.systems.modal_kernels import stacked_shapes

    rng = np.random.default_rng(4)
    grid = np.cumsum(rng.uniform(0.2, 0.6, 120))
    n_modes, blocks = 7, 3
    values = rng.normal(size=(grid.size, blocks * n_modes))
    slopes = rng.normal(size=(grid.size, blocks * n_modes))
    table = HermiteShapeTable(grid, values, slopes, blocks, taper_m=1.5)
    s = np.concatenate(
        [
            rng.uniform(grid[0], grid[-1], 40),
            grid[[0, 5, 60, -1]],
            grid[0] - [0.3, 1.0, 2.0],
            grid[-1] + [0.3, 1.0, 2.0],
        ]
    )
    s_dot = rng.normal(8.0, 1.0, s.size)
    ref = table.evaluate(s, s_dot)
    got = stacked_shapes(table, s, s_dot, _HERMITE)
    assert got.shape == ref.shape
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12 * np.abs(ref).max())


def test_accelerometers_in_closed_form_equal_the_plant_queries():
    # vbi.sensors_3d: point accelerations on the car bodies and bogies (six-joint chains)
    # from the closed form R = Rz Rx Ry, alpha = d/dt(yaw' Z + roll' c0 + pitch' c1), against
    # Drake's pose, Jacobian and bias acceleration of the same bodies at random states and
    # accelerations: 1e-12 relative (round-off).
    from vbi.sensors_3d import PointAccelerometers

    (train, builder), _ = _pair()
    points, chains = train.sensor_points(), train.sensor_chains()
    fast = PointAccelerometers(train.plant, points, chains=chains)
    slow = PointAccelerometers(train.plant, points)
    assert fast._chain_index is not None and slow._chain_index is None
    rng = np.random.default_rng(8)
    for x in _states(train, builder, rng, 4):
        x = x.copy()
        nq = x.size // 2
        x[:nq] += 0.2 * rng.normal(size=nq)  # large rotations: every term of alpha matters
        x[nq:] = rng.normal(size=nq)
        vdot = 10.0 * rng.normal(size=nq)
        a, b = fast.point_accelerations(x, vdot), slow.point_accelerations(x, vdot)
        assert _max_rel(a, b) < 1e-12


@pytest.mark.parametrize("start", [5.0, 60.0, 160.0])
def test_compiled_projection_on_a_run_equals_alignment_project_frame(start):
    # tyre_kernels.project_on_run (the closed-form branch of Alignment.project_frame on one
    # run, compiled) against Alignment.project_frame on points scattered about the track
    # (+-1.5 m laterally, +-1 m vertically) on the straight (5 m), on the R = 100 m arc
    # (60 m) and on the arc with cant (160 m): stations, offsets, curvature and the trig of
    # heading and cant to 1e-12 (round-off of the same formulas). Points spanning two runs
    # give ok = False (the caller then iterates).
    al = Alignment([Straight(30.0), Arc(100.0, 100.0), Arc(80.0, 150.0, cant_rad=0.05)])
    tables = projection_tables(al)
    rng = np.random.default_rng(int(start))
    s_true = start + rng.uniform(0.0, 20.0, 33)
    pts = al.position(s_true) + rng.uniform(-1.0, 1.0, (33, 3)) * [1.5, 1.5, 1.0]
    guess = s_true + rng.normal(0.0, 0.05, 33)
    ok, s, y, z, kap, trig = tyre_kernels.project_on_run(pts, guess[0], *tables)
    ref = al.project_frame(pts, guess, tol_m=1e-3)
    assert ok
    for got, want in ((s, ref.s), (y, ref.y), (z, ref.z), (kap, ref.curvature), (trig, ref.trig)):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * max(1.0, np.abs(want).max()))
    # across the straight-arc joint: no closed form
    pts2 = al.position(np.array([25.0, 35.0]))
    assert not tyre_kernels.project_on_run(pts2, 25.0, *tables)[0]


@pytest.mark.parametrize("start", [28.0, 80.0])
def test_train_derivatives_with_compiled_kernels_equal_the_numpy_code(start):
    # The whole Diagram (plant, tyre contact with irregularity, no bridge) at random states:
    # the time derivatives with the compiled kernels against the numpy reference, 1e-10
    # relative (the brief's bound; measured 1e-16).
    irr = TrackIrregularity.from_psd(
        "german_low_interference",
        lateral_psd="german_low_interference_alignment",
        length_m=150.0,
        spacing_m=0.1,
        wavelength_min_m=1.0,
        wavelength_max_m=80.0,
        seed=2,
    )
    (fast, b_fast), (ref, b_ref) = _pair(irregularity=irr, start=start)
    d_fast, d_ref = b_fast.Build(), b_ref.Build()
    c_fast, c_ref = d_fast.CreateDefaultContext(), d_ref.CreateDefaultContext()
    fast.set_pose_on_track(c_fast)
    x0 = c_fast.get_continuous_state_vector().CopyToVector()
    der_fast, der_ref = d_fast.AllocateTimeDerivatives(), d_ref.AllocateTimeDerivatives()
    rng = np.random.default_rng(int(start))
    nq = x0.size // 2
    for t in (0.1, 0.2, 0.3):
        x = x0.copy()
        x[:nq] += 2e-3 * rng.normal(size=nq)
        x[nq:] = 0.2 * rng.normal(size=nq)
        for d, c, der in ((d_fast, c_fast, der_fast), (d_ref, c_ref, der_ref)):
            c.SetTime(t)
            c.SetContinuousState(x)
            d.CalcTimeDerivatives(c, der)
        a, b = der_fast.CopyToVector(), der_ref.CopyToVector()
        assert _max_rel(a, b) < 1e-10

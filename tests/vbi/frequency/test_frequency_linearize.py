"""The coupled Diagram linearized about static equilibrium (vbi.linearize) against references.

References: the matrix route of :mod:`vbi.frequency.linear_system` (the same vehicle on a rigid
track with its Hertz contacts linearized at the static load, written from the matrices), the
exact time-lag identities of a two-axle vehicle (seed 002 eqs 6-9), and the closed-form
eigenvalues of a sprung mass on one bridge mode.
"""

from pathlib import Path

import numpy as np
import pytest

from vbi.config import ScenarioError
from vbi.frequency.linear_system import frequency_response, rigid_track_model, state_space
from vbi.frequency.spectra import wheel_response_psd
from vbi.frequency.state_space import frequency_response as ss_frequency_response
from vbi.linearize import linearize_scenario, mode_table, response_spectrum
from vbi.scenario import load_scenario
from vehicles.coach_seed002 import VERTICAL_DOFS, CoachParameters, coach_seed002_vertical

EXAMPLES = Path(__file__).resolve().parents[3] / "vbi" / "examples"
F_HZ = np.linspace(0.1, 30.0, 300)


def _column(dof: str, quantity: str) -> str:
    rot = dof.endswith(("roll", "pitch"))
    if quantity == "displacement":
        return f"vehicle_{dof}_{'rad' if rot else 'm'}"
    return f"vehicle_{dof}_acceleration_{'rad_per_s2' if rot else 'mps2'}"


@pytest.fixture(scope="module")
def coach():
    return linearize_scenario(load_scenario(EXAMPLES / "coach_seed002_45kmh.toml"))


@pytest.fixture(scope="module")
def coach_matrices():
    return rigid_track_model(coach_seed002_vertical(CoachParameters()))


@pytest.mark.parametrize("quantity", ["displacement", "acceleration"])
def test_coach_diagram_response_equals_the_matrix_route(coach, coach_matrices, quantity):
    # The Diagram (LinearVehicle + WheelTrackContact with the irregularity input port, rigid
    # deck) linearized by central differences about its Newton equilibrium, against H(f) from
    # the matrices with the Hertz tangent 1.5 P^(1/3) / G at the static loads. Both are the
    # same linear model; the difference is the O(h^2) truncation of the Hertz tangent.
    # Measured: 2.1e-8 of each output's largest |H| (all 17 DOFs, 8 inputs, 0.1-30 Hz).
    h_d = coach.frequency_response(F_HZ, [_column(d, quantity) for d in VERTICAL_DOFS])
    h_m = frequency_response(coach_matrices, F_HZ, outputs=list(VERTICAL_DOFS), quantity=quantity)
    scale = np.max(np.abs(h_m), axis=(0, 2), keepdims=True)
    assert np.max(np.abs(h_d - h_m) / scale) < 6e-8


def test_coach_diagram_eigenvalues_equal_the_matrix_route(coach, coach_matrices):
    # Measured: 4.3e-8 relative (scales as step^2: 4.3e-6 at step 1e-6).
    a, _, _, _ = state_space(coach_matrices)
    ref = np.linalg.eigvals(a)
    lam = coach.eigenvalues()
    assert lam.size == ref.size
    rel = np.abs(lam[:, None] - ref[None, :]).min(axis=1) / np.abs(lam)
    assert rel.max() < 1.5e-7


def test_two_axle_pitch_vanishes_and_bounce_doubles_on_the_diagram_route():
    # Issue 13 / seed 002 eq 9: at f = k V / b (wheelbase b = k wavelengths) both axles see
    # the same input: the symmetric bogie's pitch PSD vanishes and its bounce PSD is
    # 4 |H_1|^2 S_r (twice the amplitude of one axle). Here with H(f) of the linearized Diagram.
    lin = linearize_scenario(load_scenario(EXAMPLES / "bogie_us5.toml"))
    v = lin.speed_mps
    b = float(np.ptp(lin.offsets_m))
    f = np.array([1.0, 2.0, 3.0]) * v / b
    outs = ["vehicle_frame_z_acceleration_mps2", "vehicle_frame_pitch_acceleration_rad_per_s2"]
    h = lin.frequency_response(f, outs)
    s = wheel_response_psd(h, f, np.ones(f.size), lin.offsets_m, v)
    # measured: bounce 1.7e-12 from 4 |H_1|^2 (the central differences of the two axles'
    # columns differ at round-off), pitch 2.6e-27 of one axle's |H|^2 (amplitudes cancel to
    # 5e-14: round-off of the Schur substitution)
    np.testing.assert_allclose(s[:, 0], 4.0 * np.abs(h[:, 0, 0]) ** 2, rtol=5e-12)
    assert np.all(s[:, 1] <= 1e-25 * np.abs(h[:, 1, 0]) ** 2)
    # and the route's own PSD (the scenario's US level 5 input) is zero there too
    spec = response_spectrum(lin, f, outs[1:])
    assert np.all(spec.psd[:, 0] <= 1e-25 * spec.input_psd * np.abs(h[:, 1, 0]) ** 2)


def test_sprung_mass_on_one_bridge_mode_has_the_two_dof_eigenvalues():
    # deck = "modal": a sprung mass m on its contact spring k held at midspan of a simply
    # supported span with one mode (phi(L/2) = 1, modal mass M, frequency w_b): the undamped
    # two-DOF system [m 0; 0 M], [k -k phi; -k phi M w_b^2 + k phi^2] has the eigenvalues of
    # its characteristic quadratic in w^2 (below).
    sc = load_scenario(EXAMPLES / "sprung_mass.toml")
    sc = sc.replace(
        **{
            "bridge.n_modes": 1,
            "bridge.damping_ratio": 0.0,
            "irregularity.kind": "none",
        }
    )
    span = sc.bridge.spans_m[0]
    lin = linearize_scenario(sc, deck="modal", position_m=span / 2)
    p = lin.model.vehicle_model
    m, k = float(p.mass[0, 0]), float(p.contact_law["stiffness_N_per_m"])
    modal = lin.model.modal_model
    mb, wb = float(modal.modal_masses_kg[0]), float(modal.omegas[0])
    phi = float(modal.vertical.evaluate(np.array([span / 2]))[0][0, 0])
    kb = mb * wb**2
    # det([k - m w^2, -k phi; -k phi, kb + k phi^2 - mb w^2]) = 0
    a2, a1, a0 = m * mb, -(m * (kb + k * phi**2) + mb * k), k * kb
    w2 = np.roots([a2, a1, a0])
    expected = np.sort(np.sqrt(w2.real))
    lam = lin.eigenvalues()
    got = np.sort(np.unique(np.round(np.abs(lam), 9)))
    # measured: 1.1e-11 relative (a linear model: central differences exact to round-off);
    # undamped: real parts 1e-16 of |lambda|
    np.testing.assert_allclose(got, expected, rtol=4e-11)
    assert np.max(np.abs(lam.real)) < 1e-12 * np.max(np.abs(lam))


def test_state_space_response_solves_when_a_is_defective():
    # A double integrator (a Jordan block, no eigenvector basis): H = 1 / (i w)^2 exactly.
    a = np.array([[0.0, 1.0], [0.0, 0.0]])
    b, c, d = np.array([[0.0], [1.0]]), np.array([[1.0, 0.0]]), np.zeros((1, 1))
    f = np.array([0.5, 1.0, 4.0])
    h = ss_frequency_response(a, b, c, d, f)
    np.testing.assert_allclose(h[:, 0, 0], 1.0 / (2j * np.pi * f) ** 2, rtol=1e-13)


def test_bad_scenarios_are_named(coach):
    sc = coach.scenario
    with pytest.raises(ScenarioError, match="vehicle_body_z_acceleration_mps2"):
        linearize_scenario(sc, ["vehicle_body_z_acceleraton_mps2"])
    with pytest.raises(ScenarioError, match="deck must be one of rigid, modal"):
        linearize_scenario(sc, deck="flexible")
    flat = [{"wheel": "wheelset1_left", "depth_m": 1e-3, "length_m": 0.05}]
    with pytest.raises(ScenarioError, match="contact.wheel_flats .* not smooth"):
        linearize_scenario(sc.replace(**{"contact.wheel_flats": flat}))
    with pytest.raises(ScenarioError, match="irregularity.kind = 'none'"):
        response_spectrum(linearize_scenario(sc.replace(**{"irregularity.kind": "none"})), F_HZ)


# --------------------------------------------------------------------- multibody (sms_train)
#: slip forces off (stiffness > 0 is required), as vehicles.modes leaves them out: the Diagram
#: is linearized in steady motion at 40 km/h, where they would add c / V damping per tyre
NO_SLIP = {"cornering_stiffness_N_per_rad": 1e-9, "longitudinal_slip_stiffness_N": 1e-9}


SMS_OUTPUTS = ["vehicle_car1_body_z_m", "vehicle_car1_body_y_m"]


def _sms_one_car_scenario():
    return load_scenario(EXAMPLES / "sms_straight_empty_40kmh.toml").replace(
        **{
            "bridge.kind": "simply_supported",
            "bridge.spans_m": [25.0],
            "bridge.n_modes": 2,
            "vehicle.parameters": {"n_cars": 1, "load": "empty", **NO_SLIP},
            "vehicle.start_m": 12.5,
        }
    )


@pytest.fixture(scope="module")
def sms_one_car():
    return linearize_scenario(_sms_one_car_scenario(), SMS_OUTPUTS)


def _reference_sms_modes(step: float):
    """vehicles.modes: Drake Linearize of the plant + central-difference tyre tangents (relative
    ``step``), plus the prescribed-travel servo the Diagram holds (stiffness m w^2 and damping
    2 zeta m w along the track at the carrier's origin, vbi.systems.tyre_set.PrescribedTravel)."""
    import dataclasses

    from pydrake.multibody.tree import BodyIndex, JacobianWrtVariable
    from pydrake.systems.framework import DiagramBuilder

    from vbi.track.geometry import Alignment, Straight
    from vehicles import modes
    from vehicles.suspended_monorail_train import add_train

    builder = DiagramBuilder()
    train = add_train(
        builder, Alignment([Straight(90.0)]), speed_mps=0.0, start_m=45.0, n_cars=1, load="empty"
    )
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    train.set_pose_on_track(ctx)
    train.static_equilibrium(diagram, ctx)
    ref = modes.linearize(train, ctx, step=step)
    travel = train.contact.travel
    k_servo, c_servo = travel.gains
    plant = train.plant
    frame = plant.get_body(BodyIndex(travel.body)).body_frame()
    world = plant.world_frame()
    jx = plant.CalcJacobianTranslationalVelocity(
        ref.context, JacobianWrtVariable.kV, frame, np.zeros(3), world, world
    )[0]  # straight track along x: ds/dv of the carrier's origin
    servo = np.outer(jx, jx)
    ref = dataclasses.replace(ref, K=ref.K + k_servo * servo, C=ref.C + c_servo * servo)
    table = modes.vehicle_modes(ref, kinds=train.layout.kinds, cars=train.layout.car_of)
    return ref, table


#: central-difference steps of the mode-table comparison, each near the minimum of its
#: truncation + round-off error (test_sms_diagram_linearization_reproduces_the_mode_table)
SMS_DIAGRAM_STEP, SMS_REFERENCE_STEP = 3e-6, 1e-4


def test_sms_diagram_linearization_reproduces_the_mode_table():
    # The coupled Diagram (plant + TyreTrackContact + servo, rigid deck) linearized by central
    # differences about its static pose (in steady motion at 40 km/h: no gyroscopic or servo
    # term changes on a straight track), against vehicles.modes (the plant by Drake's
    # Linearize, the tyres' tangents by central differences) with the servo's spring added:
    # the same 28 modes below 25 Hz, frequencies and modal damping ratios.
    # Error of the method: a central difference of step h carries C_t h^2 (truncation) +
    # C_r / h (round-off, eps |f| / h). Measured 2026-12-23 (reference at 1e-4) on the
    # eigenvalues of A: 4.05e-7 at h = 1e-4 (truncation: C_t = 40.5), 6.45e-8 at h = 1e-7
    # (round-off: C_r = 6.45e-15); their sum is least at h = (C_r / 2 C_t)^(1/3) = 4.3e-6,
    # 2.5e-9 predicted at the step used, 3e-6. The reference's tyre tangents step
    # 1e-7 * max(|q|, 1e-3) (1e-10 m at q = 0, its default) gave round-off 3.1e-7 on the
    # damping ratios, 1e-4 (1e-7 m) gives 2.9e-10 (truncation there below round-off).
    # Measured at these steps, largest over OPENBLAS_CORETYPE = Prescott, Haswell, Zen and 1
    # and 2 BLAS threads (2026-12-23): frequencies 4.6e-10 relative, damping ratios 2.1e-10
    # absolute, the 39 oscillatory eigenvalues of A 2.07e-9 relative; tolerances ~3x.
    ref, table = _reference_sms_modes(SMS_REFERENCE_STEP)
    lin = linearize_scenario(_sms_one_car_scenario(), SMS_OUTPUTS, step=SMS_DIAGRAM_STEP)
    ours = mode_table(lin)
    assert len(ours) == len(table) == 28
    np.testing.assert_allclose(ours.frequency_hz, table.frequency_hz, rtol=1.5e-9)
    np.testing.assert_allclose(ours.damping_ratio, table.damping_ratio, atol=6e-10, rtol=0)
    assert list(ours.kind) == list(table.kind)
    # the eigenvalues of A against those of the reference's M v' + C v + K q = 0
    n = ref.M.shape[0]
    minv = np.linalg.inv(ref.M)
    a_ref = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ ref.K, -minv @ ref.C]])
    lam_ref = np.linalg.eigvals(a_ref)
    lam = lin.eigenvalues()
    osc = lam_ref[(lam_ref.imag > 0.0) & (np.abs(lam_ref) > 2 * np.pi * 0.05)]
    rel = np.abs(osc[:, None] - lam[None, :]).min(axis=1) / np.abs(osc)
    assert rel.max() < 6e-9


def test_sms_uniform_surface_shift_moves_the_car_body_with_it(sms_one_car):
    # A rigid, uncanted straight track shifted as a whole (all running surfaces up by r, all
    # guide faces left by r) moves the hanging train with it: at f -> 0 the car body's
    # vertical (lateral) displacement per unit shift is 1, summed over the inputs of that
    # component; the other component's inputs give 0. The departure from 1 is the
    # quasi-static term ~ (f / f_1)^2 of the lowest mode of that direction: lateral pendulum
    # 0.306 Hz -> 1.07e-5, bounce 1.54 Hz -> 4.2e-7 at f = 1 mHz. Measured: 1.02e-5, 4.3e-7;
    # cross terms 1.3e-10 and 3.7e-10 (2026-12-16).
    lin = sms_one_car
    h = lin.frequency_response(np.array([1e-3]))[0]  # (2 outputs, nt)
    running = np.array([d == "vertical" for d in lin.directions])
    z, y = h[0], h[1]
    assert abs(z[running].sum() - 1.0) < 1.5e-6
    assert abs(y[~running].sum() - 1.0) < 3e-5
    assert abs(z[~running].sum()) < 1.5e-9 and abs(y[running].sum()) < 1.5e-9


def test_sms_slip_damping_is_cornering_stiffness_over_speed(sms_one_car):
    # In steady motion at V the lateral slip angle of a driving tyre is alpha = -v_y / V, so
    # the FIALA force -c_y alpha is a damper c_y / V: on a bogie's lateral velocity the four
    # driving tyres give 4 c_y / V, on its yaw rate 4 c_y L_t^2 / V (L_t the half wheelbase;
    # free rolling: no longitudinal slip, so no c_x y^2 / V term). The difference of the
    # Diagram's damping with and without slip, against that. Measured: 3.8e-8 relative.
    from vehicles.suspended_monorail_params import SMSParameters

    p = SMSParameters()
    sc = sms_one_car.scenario.replace(**{"vehicle.parameters": {"n_cars": 1, "load": "empty"}})
    lin = linearize_scenario(sc, ["vehicle_car1_body_z_m"])
    plant = lin.model.vehicle_model.plant
    nq = plant.num_positions()
    ctx = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(ctx, lin.state_space.x0)
    m = plant.CalcMassMatrix(ctx)
    d_c = -m @ (lin.state_space.a[nq:, nq:] - sms_one_car.state_space.a[nq:, nq:])
    names = plant.GetVelocityNames(False)
    v = sc.vehicle.speed_mps
    cy, lt = p.cornering_stiffness_N_per_rad, p.driving_half_wheelbase_m
    for bogie in ("front", "rear"):
        y = names.index(f"car1_{bogie}_bogie_y_v")
        yaw = names.index(f"car1_{bogie}_bogie_yaw_w")
        assert d_c[y, y] == pytest.approx(4 * cy / v, rel=1.2e-7)
        assert d_c[yaw, yaw] == pytest.approx(4 * cy * lt**2 / v, rel=1.2e-7)


def test_sms_input_port_equals_the_profile_inside_the_contact(sms_one_car, tmp_path):
    # The 3D irregularity input enters as a deck motion at each tyre; the scenario's profile
    # shifts the running surfaces inside TyreTrackContact. A constant raise delta of the left
    # running surface (the right one level) by both routes: the static equilibrium with the
    # profile minus the smooth one, against delta times the static gain H(0) summed over the
    # left running-surface inputs. Car body: vertical delta / 2 (symmetric bogies), lateral
    # 1.6 delta (the hanging car sways under the cross level). Measured at delta = 25 um:
    # vertical 4.9e-5 relative (the IWTCM law's curvature: 2.0e-4 at 100 um, i.e. ~ delta),
    # lateral 3.7e-10 (2026-12-16).
    import pandas as pd

    from vbi.diagram import build_coupled_model
    from vbi.equilibrium import solve_static_equilibrium

    delta = 2.5e-5
    s = np.linspace(-100.0, 200.0, 3001)
    for name, z in (("left.csv", delta), ("right.csv", 0.0)):
        pd.DataFrame({"distance_m": s, "elevation_m": np.full(s.size, z)}).to_csv(
            tmp_path / name, index=False
        )
    outs = list(sms_one_car.output_names)  # car body z, y [m]
    h0 = sms_one_car.frequency_response(np.array([0.0]))[0].real
    left = (np.asarray(sms_one_car.directions) == "vertical") & (sms_one_car.sides == 0)
    predicted = delta * h0[:, left].sum(axis=1)

    def static(sc):
        model = build_coupled_model(sc, rigid_deck=True)
        ctx = model.diagram.CreateDefaultContext()
        solve_static_equilibrium(model.diagram, ctx, motion=model.motion)
        values = []
        for o in outs:
            item = next(i for i in model.logged.values() if o in i.columns)
            out = item.port.Eval(item.port.get_system().GetMyContextFromRoot(ctx))
            values.append(out[item.columns.index(o)])
        return np.array(values)

    base = sms_one_car.scenario
    profile = base.replace(
        **{
            "irregularity.kind": "measured",
            "irregularity.file": str(tmp_path / "left.csv"),
            "irregularity.file_right": str(tmp_path / "right.csv"),
            "irregularity.lateral_psd": "",
        }
    )
    moved = static(profile) - static(base.replace(**{"irregularity.kind": "none"}))
    assert predicted[0] == pytest.approx(delta / 2, rel=1e-8)
    assert moved[0] == pytest.approx(predicted[0], rel=1.5e-4)
    assert moved[1] == pytest.approx(predicted[1], rel=1.5e-9)


def test_a_canted_track_is_refused_for_the_3d_input():
    # The surface shift enters as a deck motion along Z and n; on a canted track the contact
    # shifts along u_c and n_c instead (cos 0.05 = 0.9988): refused rather than approximated.
    from vbi.scenario import scenario_from_dict

    canted = [{"type": "straight", "length_m": 110.0, "cant_rad": 0.05}]
    sc = scenario_from_dict(
        {
            "bridge": {"spans_m": [30.0], "n_modes": 4},
            "vehicle": {"kind": "bogie_3d", "speed_kmh": 30.0, "start_m": 15.0},
            "track": {"segments": canted},
        }
    )
    with pytest.raises(ScenarioError, match="canted near the vehicle"):
        linearize_scenario(sc)

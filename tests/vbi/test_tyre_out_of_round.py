"""Out-of-round tyres on the multibody kinds (:mod:`vbi.systems.tyre_defects`): the radius
deviation against the wheel-defect reference, the compiled kernel against the numpy code, the
driving-tyre force line at n V / (2 pi R) with the amplitude of the rigid bogie's linear
receptance, and the scenario key accepted on the tyred kinds, rejected elsewhere; the
quadratic radial stiffness of the linear and FIALA tyres."""

import math

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from vbi.config import ScenarioError
from vbi.contact.radial import IWTCM_K1_N_PER_M, IWTCM_K2_N_PER_M2
from vbi.scenario import scenario_from_dict
from vbi.simulate import simulate
from vbi.systems import tyre_kernels
from vbi.systems.tyre_defects import tyre_out_of_round
from vbi.track.geometry import Alignment, Straight
from vbi.track.irregularity import TrackIrregularity
from vbi.track.wheel_defects import out_of_roundness
from vehicles.bogie3d import BogieParameters, tyre_set
from vehicles.bogie3d import tyre_laws as bogie_tyre_laws
from vehicles.suspended_monorail import add_train

P = BogieParameters()
G = 9.81


def test_tyre_deviation_is_the_wheel_defect_reference_under_its_tyre():
    # dr = a cos(n (s - s0) / R + phi) of vbi.track.wheel_defects (Nielsen & Johansson 2000)
    # under tyre 1 (a driving tyre, R = 0.40 m) and tyre 6 (a guide tyre, R = 0.20 m), zero
    # elsewhere; two entries on one tyre add. Same formula: equal to round-off.
    tyres = tyre_set(P)
    start = np.linspace(-1.0, 1.0, 8)
    entries = [
        {"wheel": "drive_front_right", "order": 3, "amplitude_m": 4e-4, "phase_rad": 0.3},
        {"wheel": "guide_rear_left", "order": 1, "amplitude_m": 1e-4},
        {"wheel": "guide_rear_left", "order": 2, "amplitude_m": 5e-5, "phase_rad": -1.0},
    ]
    oor = tyre_out_of_round(tyres, entries, start)
    rng = np.random.default_rng(0)
    for s in rng.uniform(-5.0, 50.0, size=(5, 8)):
        z, dz = oor(s)
        ref = np.zeros((2, 8))
        for e in entries:
            i = tyres.names.index(e["wheel"])
            ref[:, i] += out_of_roundness(
                s[i] - start[i],
                order=e["order"],
                amplitude_m=e["amplitude_m"],
                radius_m=float(tyres.radius_m[i]),
                phase_rad=e.get("phase_rad", 0.0),
            )
        np.testing.assert_allclose(z, ref[0], rtol=1e-13, atol=1e-18)
        np.testing.assert_allclose(dz, ref[1], rtol=1e-13, atol=1e-18)


@pytest.mark.parametrize(
    ("entry", "match"),
    [
        ({"wheel": "drive_front", "order": 3, "amplitude_m": 1e-4}, r"\[0\].wheel = 'drive_fr"),
        ({"wheel": "guide_front_left", "order": 1, "amplitude_m": 0.3}, r"radius 0.2 m of tyre"),
        ({"wheel": "drive_front_left", "order": 1.5, "amplitude_m": 1e-4}, r"order = 1.5"),
    ],
)
def test_bad_tyre_entries_name_the_entry(entry, match):
    with pytest.raises(ScenarioError, match=match):
        tyre_out_of_round(tyre_set(P), [entry], np.zeros(8))


@pytest.mark.skipif(not tyre_kernels.AVAILABLE, reason="numba not installed")
def test_compiled_kernel_adds_the_deviation_as_the_numpy_code_does():
    # The SMS train with an irregular track and two out-of-round driving tyres: the compiled
    # kernel and the numpy code agree to 1e-10 relative (same formula; measured 7e-15), and
    # the deflection differs from that of round tyres by the deviation itself (numpy path);
    # the distance rolled starts from each tyre's place in the pose at t = 0.
    al = Alignment([Straight(150.0)])
    irr = TrackIrregularity.from_psd(
        "german_low_interference", length_m=150.0, spacing_m=0.1, wavelength_min_m=1.0,
        wavelength_max_m=80.0, seed=5,
    )  # fmt: skip
    entries = [
        {"wheel": "car1_front_drive_front_left", "order": 4, "amplitude_m": 5e-4, "phase_rad": 1},
        {"wheel": "car2_rear_drive_rear_right", "order": 2, "amplitude_m": 3e-4},
    ]
    trains = []
    for compiled, oor in ((True, entries), (False, entries), (False, [])):
        builder = DiagramBuilder()
        train = add_train(builder, al, speed_mps=8.0, start_m=40.0, irregularity=irr,
                          compiled=compiled, wheel_out_of_round=oor)  # fmt: skip
        trains.append((train, builder))
    (fast, builder), (ref, _), (round_, _) = trains
    assert fast.contact._forces.compiled and not ref.contact._forces.compiled
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    fast.set_pose_on_track(ctx)
    x0 = fast.plant.GetPositionsAndVelocities(fast.plant.GetMyContextFromRoot(ctx))
    rng = np.random.default_rng(3)
    oor = ref.contact._forces.out_of_round
    # x = s - s(0): s(0) is each tyre's arc length in the pose on the track at t = 0 (start
    # 40 m plus its bogie's and its own design position; a straight track: measured 4e-15 m)
    s_at_start = ref.contact.kinematics(x0, 0.0).s
    np.testing.assert_allclose(oor.start_m, s_at_start[oor.index], rtol=0, atol=1e-12)
    for _ in range(4):
        x = x0 + np.r_[2e-3 * rng.normal(size=x0.size // 2), 0.2 * rng.normal(size=x0.size // 2)]
        a, b = fast.contact.evaluate(x, time_s=0.3), ref.contact.evaluate(x, time_s=0.3)
        c = round_.contact.evaluate(x, time_s=0.3)
        for name in ("deflection", "deflection_rate", "Fz", "generalized_forces", "deck_loads"):
            va, vb = np.asarray(getattr(a, name)), np.asarray(getattr(b, name))
            assert np.max(np.abs(va - vb)) <= 1e-10 * np.max(np.abs(vb)), name
        kin = ref.contact.kinematics(x, 0.3)
        z, dz = oor(kin.s)
        assert np.count_nonzero(z) == 2
        np.testing.assert_allclose(b.deflection - c.deflection, z, rtol=0, atol=1e-15)
        np.testing.assert_allclose(
            b.deflection_rate - c.deflection_rate, dz * kin.s_dot, rtol=0, atol=1e-13
        )


def _bogie_run(entries, speed_mps=10.0, duration_s=4.0):
    # the rigid bogie on the rigid approach (start 80 m before a stiff 25 m beam), linear
    # tyres (k = 3 MN/m): only the tyre's radius deviation excites it
    return simulate(
        scenario=scenario_from_dict(
            {
                "simulation": {"duration_s": duration_s, "time_step_s": 1e-3,
                               "output_rate_hz": 500.0},
                "bridge": {"spans_m": [25.0], "youngs_modulus_Pa": 3.5e10,
                           "second_moment_m4": 1.39, "mass_per_length_kg_per_m": 18358.0,
                           "n_modes": 2},
                "vehicle": {"kind": "bogie_3d", "speed_kmh": speed_mps * 3.6, "start_m": -80.0},
                "contact": {"tyre_model": "linear", "tyre_radial_stiffness_N_per_m": 3e6,
                            "wheel_out_of_round": entries},
            }
        )
    )  # fmt: skip


def _receptance_force(k, c, omega, i_exc):
    """Complex force per metre of radius deviation on tyre ``i_exc`` of a rigid body (bounce,
    pitch, roll about the CoM) on the four vertical driving-tyre springs (Kelvin k, c) at
    ``omega``: (K + i w C - w^2 M) q = (k + i w c) a e_i, F_i = (k + i w c)(a - e_i . q)."""
    tyres = tyre_set(P)
    x, y = tyres.centre_m[:4, 0], tyres.centre_m[:4, 1]
    e = np.column_stack([np.ones(4), -x, y])  # tyre heave from (z, pitch, roll)
    kc = k + 1j * omega * c
    m = np.diag([P.mass_kg, P.pitch_inertia_kg_m2, P.roll_inertia_kg_m2])
    q = np.linalg.solve(kc * e.T @ e - omega**2 * m, kc * e[i_exc])
    return kc * (1.0 - e[i_exc] @ q)


def test_bogie_driving_tyre_force_line_at_n_v_over_2_pi_r_with_the_rigid_body_amplitude():
    # Order 3, 0.3 mm on the front-left driving tyre at 10 m/s: a line at f = n V / (2 pi R)
    # = 11.94 Hz (R = 0.40 m) in that tyre's Fz, found within one FFT bin; its amplitude is
    # that of the linear receptance of the rigid bogie (bounce, pitch and roll on the four
    # driving-tyre springs): measured 1112.7 N against 1114.4 N, 0.15 % (2026-12-16: the
    # longitudinal and guide-tyre couplings the linear model leaves out); band 0.5 %, 3x.
    n, a, v, phase = 3, 3e-4, 10.0, 0.4
    res = _bogie_run([{"wheel": "drive_front_left", "order": n, "amplitude_m": a,
                       "phase_rad": phase}], speed_mps=v)  # fmt: skip
    data = res.data
    t = data.index.to_numpy(float)
    fz = data["tyre_drive_front_left_Fz_N"].to_numpy(float)
    f = n * v / (2 * math.pi * P.driving_radius_m)
    sel = t >= 1.5  # the transient of the start (bogie modes, 2 % to 20 % damped) has decayed
    tt, ff = t[sel], fz[sel]
    spectrum = np.abs(np.fft.rfft(ff - ff.mean()))
    bins = np.fft.rfftfreq(ff.size, tt[1] - tt[0])
    assert abs(bins[np.argmax(spectrum)] - f) <= bins[1]
    w = 2 * math.pi * f
    basis = np.column_stack([np.cos(w * tt), np.sin(w * tt), np.ones_like(tt)])
    cos_part, sin_part, _ = np.linalg.lstsq(basis, ff, rcond=None)[0]
    amplitude = math.hypot(cos_part, sin_part)
    expected = abs(_receptance_force(3e6, P.driving_radial_damping_Ns_per_m, w, 0)) * a
    assert amplitude == pytest.approx(expected, rel=5e-3)
    # the round tyres (the other three) see the line only through the body: smaller
    other = data["tyre_drive_rear_right_Fz_N"].to_numpy(float)[sel]
    other_amp = math.hypot(*np.linalg.lstsq(basis, other, rcond=None)[0][:2])
    assert other_amp < 0.5 * amplitude


def test_out_of_round_key_is_read_by_the_tyred_kinds_only():
    entry = [{"wheel": "car2_front_drive_rear_left", "order": 2, "amplitude_m": 2e-4}]
    sc = scenario_from_dict(
        {"vehicle": {"kind": "sms_train"}, "contact": {"wheel_out_of_round": entry}}
    )
    assert sc.contact.wheel_out_of_round[0]["order"] == 2
    with pytest.raises(ScenarioError, match=r"wheel_out_of_round\[0\].wheel = 'axle1' is not a"):
        scenario_from_dict(
            {"vehicle": {"kind": "sms_train"},
             "contact": {"wheel_out_of_round": [{"wheel": "axle1", "order": 2,
                                                 "amplitude_m": 1e-4}]}}
        )  # fmt: skip
    with pytest.raises(ScenarioError, match=r"contact.wheel_flats = .* does not apply to"):
        scenario_from_dict(
            {"vehicle": {"kind": "bogie_3d"},
             "contact": {"wheel_flats": [{"wheel": "drive_front_left", "depth_m": 1e-4,
                                          "length_m": 0.05}]}}
        )  # fmt: skip
    with pytest.raises(ScenarioError, match=r"contact.wheel_out_of_round = .* does not apply to"):
        scenario_from_dict(
            {"vehicle": {"kind": "moving_force", "loads_N": [1e5]},
             "contact": {"wheel_out_of_round": entry}}
        )  # fmt: skip


def test_quadratic_tyre_stiffness_with_the_iwtcm_coefficients_is_the_iwtcm():
    # contact.tyre_quadratic_stiffness_N_per_m2 (the loop's nonlinear-contact effect on the
    # tyred kinds): FIALA at k1 = 2.80e6 N/m plus k2 = 2.91e8 N/m^2 is seed 003's IWTCM (eq
    # 20, FIALA slip): the same radial laws exactly, and the same static tyre force of a run.
    iw = bogie_tyre_laws(P, "iwtcm")
    fi = bogie_tyre_laws(P, "fiala", IWTCM_K1_N_PER_M, IWTCM_K2_N_PER_M2)
    for (a, ia), (b, ib) in zip(iw.radial, fi.radial, strict=True):
        np.testing.assert_array_equal(ia, ib)
        for name in ("k1", "k2", "c"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert fi.slip_model == iw.slip_model == "fiala"
    with pytest.raises(ScenarioError, match=r"tyre_quadratic_stiffness_N_per_m2 does not apply"):
        bogie_tyre_laws(P, "iwtcm", None, 1e8)
    with pytest.raises(ScenarioError, match=r"tyre_quadratic_stiffness_N_per_m2 = .* does not"):
        scenario_from_dict(
            {"vehicle": {"kind": "bogie_4dof"},
             "contact": {"tyre_quadratic_stiffness_N_per_m2": 1e8}}
        )  # fmt: skip

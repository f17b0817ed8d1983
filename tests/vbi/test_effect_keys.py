"""The catalogue of effects as scenario keys (issue 15), each on its own with physics.

wheel defects (contact.wheel_out_of_round, contact.wheel_flats; vbi.track.contact_profile),
irregularity.scale, vehicle.parameters.{stiffness,damping,body_mass}_factor and
flexible_body, bridge.{stiffness,mass}_factor, and the [sensors] table (gain, delay_s).
Runs are short and small (one or five bridge modes); a vehicle that starts 200 m before the
bridge runs on rigid ground (the mode shapes are zero off the bridge).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from bridges.modal_model import simply_supported_beam
from vbi.config import ScenarioError
from vbi.scenario import scenario_from_dict
from vbi.scenario_parts import build_modal_model
from vbi.sensor_effects import SensorsConfig, apply_sensor_effects, check_columns
from vbi.simulate import simulate
from vbi.track.contact_profile import ContactProfile, contact_profile, parse_wheel_defects
from vbi.track.irregularity import Profile, TrackIrregularity
from vbi.track.wheel_defects import OutOfRoundWheel, WheelFlat, out_of_roundness, wheel_flat

G = 9.81
R = 0.46  # m, the default wheel_radius_m


def run(table: dict):
    return simulate(scenario=scenario_from_dict(table))


# --- ContactProfile ------------------------------------------------------------------------


def test_contact_profile_adds_the_defects_under_their_wheel():
    # reference: the profile functions of vbi.track.wheel_defects at the distance rolled
    # x = s - s(0); irregularity passed through with its side; other contacts untouched
    start = np.array([10.0, 7.5, 0.0])
    oor = OutOfRoundWheel(3, 5e-4, R, 0.4)
    flat = WheelFlat(0.06, 1e-3, R, 0.7 * R)
    left = Profile(-5.0, 0.05, 1e-3 * np.sin(np.arange(801) * 0.05))
    right = Profile(-5.0, 0.05, 2e-3 * np.cos(np.arange(801) * 0.05))
    track = TrackIrregularity(vertical_left=left, vertical_right=right)
    profile = ContactProfile(track, start, [(1, oor)], [(1, flat), (2, flat)])
    side = np.array([0, 1, 1])
    for travel in np.linspace(0.0, 9.0, 37):
        s = start + travel
        z, dz = profile.vertical(s, side)
        r, slope = track.vertical(s, side)
        a, da = out_of_roundness(travel, order=3, amplitude_m=5e-4, radius_m=R, phase_rad=0.4)
        f, df = wheel_flat(travel, length_m=0.06, depth_m=1e-3, radius_m=R, position_m=0.7 * R)
        np.testing.assert_allclose(z, r + np.array([0.0, a + f, f]), rtol=1e-14, atol=1e-18)
        np.testing.assert_allclose(dz, slope + np.array([0.0, da + df, df]), rtol=1e-14)
    assert contact_profile(track, start, [], [], ["a", "b", "c"], R) is track
    with pytest.raises(ValueError, match=r"one entry per contact, shape \(3,\)"):
        profile.vertical(np.zeros(2), np.zeros(2))


@pytest.mark.parametrize(
    ("oor", "flats", "match"),
    [
        ([{"wheel": "middle", "order": 3, "amplitude_m": 1e-4}], [], r"\[0\].wheel = 'middle'.*"
         "use one of 'front', 'rear'"),
        ([{"wheel": "front", "order": 0, "amplitude_m": 1e-4}], [], r"\[0\].order = 0 is out"),
        ([{"wheel": "front", "order": 2.5, "amplitude_m": 1e-4}], [], r"order = 2.5: must be an "
         "integer"),
        ([{"wheel": "front", "order": 2, "amplitude_m": 0.5}], [], r"amplitude_m = 0.5 is out of "
         r"range: allowed >= 0 and < radius_m = 0.46 \(the rolling radius is vehicle"),
        ([{"wheel": "front", "order": 2}], [], r"\[0\].amplitude_m is required"),
        ([{"wheel": "front", "order": 2, "amplitude_m": 1e-4, "phase": 1}], [],
         r"\[0\].phase: unknown key"),
        ([], [{"wheel": "rear", "depth_m": 1e-3, "length_m": 3.0}], r"wheel_flats\[0\].length_m"
         r" = 3.0 is out of range: allowed > 0 and < the circumference"),
        ([], [{"wheel": "rear", "depth_m": -1e-3, "length_m": 0.05}], r"depth_m = -0.001 is out"),
        ([], ["rear"], r"wheel_flats\[0\] = 'rear': must be a table"),
    ],
)  # fmt: skip
def test_wheel_defect_errors_name_entry_key_and_range(oor, flats, match):
    with pytest.raises(ScenarioError, match=match):
        parse_wheel_defects(oor, flats, ["front", "rear"], R)


# --- wheel out-of-roundness and flats in a run ------------------------------------------------


def test_out_of_round_wheel_force_line_at_n_v_over_2_pi_r_with_sdof_amplitude():
    # moving sprung mass (Yang & Yau, m = 5750 kg, k = 1595 kN/m, damping ratio 0.2) on rigid
    # ground with an order-3 out-of-round wheel: base input r = a cos(n x / R + phi), x = V t,
    # so a line at f = n V / (2 pi R) = 3.114 Hz. Steady state of the SDOF (Chopra sec. 3.6):
    # z = H r with H = (k + i c w) / (k - m w^2 + i c w), contact force F - m g = m z'' =
    # -m w^2 z. Measured: complex amplitude error 7.6e-6 (the transient, e^-8 at t = 2.5 s).
    m, k, zeta, n, a, phase, v = 5750.0, 1595e3, 0.2, 3, 5e-4, 0.3, 3.0
    c = 2 * zeta * math.sqrt(k * m)
    res = run(
        {
            "simulation": {"duration_s": 6.0, "time_step_s": 2e-3, "output_rate_hz": 500.0},
            "bridge": {"n_modes": 1},
            "vehicle": {"kind": "sprung_mass", "speed_kmh": v * 3.6, "start_m": -200.0,
                        "parameters": {"damping_Ns_per_m": c}},
            "contact": {"wheel_out_of_round": [
                {"wheel": "wheel", "order": n, "amplitude_m": a, "phase_rad": phase}]},
        }
    )  # fmt: skip
    t = res.data.index.to_numpy()
    force = res.data["contact_wheel_force_N"].to_numpy()
    f = n * v / (2 * math.pi * R)
    w = 2 * math.pi * f
    sel = t >= 2.5
    tt, ff = t[sel], force[sel]
    spectrum = np.abs(np.fft.rfft(ff - ff.mean()))
    bins = np.fft.rfftfreq(ff.size, tt[1] - tt[0])
    assert abs(bins[np.argmax(spectrum)] - f) <= bins[1]
    basis = np.column_stack([np.cos(w * tt), np.sin(w * tt), np.ones_like(tt)])
    cos_part, sin_part, mean = np.linalg.lstsq(basis, ff, rcond=None)[0]
    h = (k + 1j * c * w) / (k - m * w * w + 1j * c * w)
    expected = -m * w * w * h * a * np.exp(1j * phase)  # complex amplitude of F - m g
    assert abs(complex(cos_part, -sin_part) - expected) < 3e-5 * abs(expected)
    assert mean == pytest.approx(m * G, rel=5e-7)  # measured 1.2e-7
    # the logged input under the wheel is the radius deviation itself
    x = res.data["contact_wheel_position_m"].to_numpy() + 200.0
    np.testing.assert_allclose(
        res.data["contact_wheel_irregularity_m"], a * np.cos(n * x / R + phase), atol=1e-15
    )


def test_wheel_flat_impact_repeats_every_revolution():
    # quarter car (tyre 2 MN/m, wheel 500 kg) at 20 m/s, a 60 mm flat 1 mm deep whose leading
    # edge reaches the contact after the wheel turned 1 rad (t_f = R / V): nothing before t_f;
    # then a force dip once per revolution T = 2 pi R / V = 0.1445 s, at the flat's middle
    # (t_f + L / (2 V) + k T, within one 0.2 ms sample) and, the 3 ms passage being short for
    # the 11 Hz wheel, nearly the tyre's k_t d = 2 kN (measured 1976 to 2010 N)
    v, depth, length = 20.0, 1e-3, 0.06
    res = run(
        {
            "simulation": {"duration_s": 0.8, "time_step_s": 2e-4, "output_rate_hz": 5000.0},
            "bridge": {"n_modes": 1},
            "vehicle": {"kind": "quarter_car", "speed_kmh": v * 3.6, "start_m": -200.0},
            "contact": {"wheel_flats": [
                {"wheel": "wheel", "depth_m": depth, "length_m": length, "angle_rad": 1.0}]},
        }
    )  # fmt: skip
    t = res.data.index.to_numpy()
    dip = 4500.0 * G - res.data["contact_wheel_force_N"].to_numpy()
    period, t_flat = 2 * math.pi * R / v, R / v
    assert np.all(dip[t <= t_flat] == 0.0)
    k = np.arange(5)
    centre = t_flat + length / (2 * v) + k * period
    found = np.array([t[np.argmax(np.where(np.abs(t - tc) < 0.2 * period, dip, -np.inf))]
                      for tc in centre])  # fmt: skip
    assert np.max(np.abs(found - centre)) <= 2e-4 + 1e-12
    np.testing.assert_allclose(np.interp(found, t, dip), 2e6 * depth, rtol=0.03)


# --- irregularity level ----------------------------------------------------------------------


def test_irregularity_scale_scales_the_force_fluctuation_exactly():
    # quarter car on the 25 m beam (linear system, linear contact that never lifts off): the
    # response to the profile is linear in it, F(scale) - F(0) = scale (F(1) - F(0)); the
    # fixed-step RK3 map is linear too, so only rounding remains (measured 3e-14 of the range)
    def force(scale):
        res = run(
            {
                "simulation": {"duration_s": 0.5},
                "bridge": {"n_modes": 3},
                "vehicle": {"kind": "quarter_car", "speed_kmh": 72.0},
                "irregularity": {"kind": "psd", "psd": "fra_class_5", "scale": scale},
            }
        )
        return res.data["contact_wheel_force_N"].to_numpy(), res.data[
            "contact_wheel_irregularity_m"
        ].to_numpy()

    (f0, r0), (f1, r1), (f2, r2) = force(0.0), force(1.0), force(2.5)
    assert not np.any(r0) and np.std(f1 - f0) > 100.0
    np.testing.assert_allclose(r2, 2.5 * r1, rtol=1e-14, atol=1e-18)
    np.testing.assert_allclose(f2 - f0, 2.5 * (f1 - f0), rtol=0, atol=1e-13 * np.ptp(f1 - f0))


# --- vehicle suspension, mass, flexibility ----------------------------------------------------


def test_body_mass_factor_static_contact_loads_carry_the_new_mass():
    # static equilibrium of the railway car of seed 004 with a 30 % heavier car body: the four
    # wheel loads sum to g (m_total + 0.3 m_body) (measured 6e-16)
    res = run(
        {
            # 10 steps (the least a run may take) of the L-stable radau3: RK3 at the default
            # 1 ms is unstable for mode 20 of the default bridge (1637 Hz, 2 pi f dt = 10 > sqrt 3)
            "simulation": {"duration_s": 0.01, "integrator": "radau3"},
            "vehicle": {"kind": "railway_car_10dof", "parameters": {"body_mass_factor": 1.3}},
        }
    )
    loads = res.data.filter(regex=r"^contact_wheelset\d_force_N$").iloc[0].sum()
    total = 19800.0 * 1.3 + 2 * 1600.0 + 4 * 1000.0
    assert loads == pytest.approx(G * total, rel=1e-12)


def test_suspension_factor_reaches_the_model_and_leaves_the_contact():
    from vbi.diagram import build_coupled_model

    sc = scenario_from_dict(
        {"vehicle": {"kind": "quarter_car", "parameters": {"stiffness_factor": 0.5}}}
    )
    model = build_coupled_model(sc)
    base = build_coupled_model(scenario_from_dict({"vehicle": {"kind": "quarter_car"}}))
    np.testing.assert_array_equal(model.vehicle_model.stiffness, 0.5 * base.vehicle_model.stiffness)
    np.testing.assert_array_equal(model.contact.law.k1, base.contact.law.k1)


def test_flexible_body_static_sag_and_logged_dof():
    # quarter car whose 10 m body bends at 9 Hz, suspended at its centre (phi(0) = -0.6078):
    # the suspension force m_b g at x = 0 loads q with phi(0) m_b g, gravity does not
    # (mass-orthogonal mode), so q_static = phi(0) m_b g / (m_q w^2) = -7.46 mm (measured
    # 1e-16; phi(0) from Blevins Table 8-1)
    mq, fq = 1000.0, 9.0
    body = {"frequency_hz": fq, "damping_ratio": 0.02, "modal_mass_kg": mq, "length_m": 10.0,
            "attachment_m": [0.0]}  # fmt: skip
    res = run(
        {
            "simulation": {"duration_s": 0.01},  # 10 steps: the least a run may take
            # the 8 modes RK3 carries at the default 1 ms (vbi.validation: stability)
            "bridge": {"n_modes": 8},
            "vehicle": {"kind": "quarter_car", "start_m": -200.0,
                        "parameters": {"flexible_body": body}},
        }
    )  # fmt: skip
    q0 = res.data["vehicle_body_bending_m"].iloc[0]
    expected = -0.6078222294 * 4000.0 * G / (mq * (2 * math.pi * fq) ** 2)
    assert q0 == pytest.approx(expected, rel=1e-12)
    assert res.data["contact_wheel_force_N"].iloc[0] == pytest.approx(4500.0 * G, rel=1e-12)


# --- bridge properties -----------------------------------------------------------------------


def test_bridge_factors_frequency_and_static_deflection():
    # simply supported beam: f1 = (pi / L)^2 sqrt(fk EI / (fm m)) / (2 pi) (Fryba 1999 eq 1.13)
    e, i, mu, span = 3.5e10, 1.3901, 18358.0, 25.0
    fk, fm = 1.7, 0.6
    cfg = dict(kind="simply_supported", spans_m=[span], youngs_modulus_Pa=e,
               second_moment_m4=i, mass_per_length_kg_per_m=mu, n_modes=5)  # fmt: skip
    sc = scenario_from_dict({"bridge": {**cfg, "stiffness_factor": fk, "mass_factor": fm}})
    model = build_modal_model(sc.bridge)
    f1 = (math.pi / span) ** 2 * math.sqrt(fk * e * i / (fm * mu)) / (2 * math.pi)
    assert model.frequencies_hz[0] == pytest.approx(f1, rel=1e-12)
    assert model.modal_masses_kg[0] == pytest.approx(fm * mu * span / 2, rel=1e-15)
    base = simply_supported_beam(
        spans_m=[span], youngs_modulus_Pa=e, second_moment_m4=i, mass_per_length_kg_per_m=mu,
        n_modes=5,
    )  # fmt: skip
    np.testing.assert_allclose(model.frequencies_hz / base.frequencies_hz, math.sqrt(fk / fm))

    # a 100 kN force standing (1 km/h) at midspan: static deflection P L^3 / (48 EI) times
    # the 5-mode share (96 / pi^4)(1 + 3^-4 + 5^-4), divided by fk, whatever fm;
    # equilibrium by Newton (measured 4e-9)
    def midspan(fk_, fm_):
        res = run(
            {
                "simulation": {"duration_s": 0.01},  # 10 steps: the least a run may take
                "bridge": {**cfg, "stiffness_factor": fk_, "mass_factor": fm_},
                "vehicle": {"kind": "moving_force", "speed_kmh": 1.0, "start_m": span / 2,
                            "loads_N": [1e5]},
            }
        )  # fmt: skip
        return res.data["bridge_span1_midspan_displacement_m"].iloc[0]

    share = 96 / math.pi**4 * (1 + 3.0**-4 + 5.0**-4)
    static = -1e5 * span**3 / (48 * e * i) * share
    assert midspan(1.0, 1.0) == pytest.approx(static, rel=1e-8)
    assert midspan(fk, fm) == pytest.approx(static / fk, rel=1e-8)


# --- sensors ---------------------------------------------------------------------------------


def test_sensor_gain_and_delay_on_a_table():
    t = np.arange(200) / 100.0  # 100 Hz
    y = np.sin(2 * np.pi * 1.3 * t) + 0.1 * t
    data = pd.DataFrame({"a": y, "b": 3.0 * t}, index=pd.Index(t, name="time_s"))
    cfg = SensorsConfig(gain={"a": 1.3}, delay_s={"a": 0.03, "b": 0.015})
    out = apply_sensor_effects(data, cfg)
    # a: delay of exactly 3 samples, then gain: y[k - 3], the first 3 samples hold y[0]
    np.testing.assert_allclose(out["a"].to_numpy()[3:], 1.3 * y[:-3], rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(out["a"].to_numpy()[:3], 1.3 * y[0])
    # b: half a sample on a ramp, linear interpolation is exact: 3 (t - 0.015)
    np.testing.assert_allclose(out["b"].to_numpy()[2:], 3.0 * (t[2:] - 0.015), rtol=1e-13)
    assert out["b"].iloc[0] == 0.0
    np.testing.assert_array_equal(data["a"], y)  # the input is left alone
    assert apply_sensor_effects(data, SensorsConfig()) is data
    with pytest.raises(ScenarioError, match=r"sensors.gain.c: unknown column 'c'"):
        check_columns(SensorsConfig(gain={"c": 2.0}), data.columns)


def test_sensor_keys_in_a_run():
    table = {
        "simulation": {"duration_s": 0.05},
        "bridge": {"n_modes": 2},
        "vehicle": {"kind": "moving_force", "loads_N": [1e5], "start_m": 5.0},
    }
    col = "bridge_span1_midspan_acceleration_mps2"
    plain = run(table).data[col].to_numpy()
    table["sensors"] = {"gain": {col: 0.8}, "delay_s": {col: 0.004}}
    shifted = run(table).data[col].to_numpy()
    # 4 samples at 1 kHz: an exact shift (measured 2e-16 of the peak)
    np.testing.assert_allclose(shifted[4:], 0.8 * plain[:-4], rtol=1e-12, atol=1e-14)
    table["sensors"] = {"gain": {"bridge_span1_midspan_acceleration": 2.0}}
    with pytest.raises(ScenarioError, match=f"did you mean {col!r}"):
        run(table)
    with pytest.raises(ScenarioError, match=r"sensors.gain.x = -1.0 is out of range"):
        scenario_from_dict({"sensors": {"gain": {"x": -1.0}}})


# --- scenario keys ---------------------------------------------------------------------------


def test_effect_keys_defaults_and_errors():
    sc = scenario_from_dict({"vehicle": {"kind": "bogie_4dof"}})
    changed = sc.replace(
        **{
            "contact.wheel_out_of_round": [{"wheel": "axle2", "order": 2, "amplitude_m": 1e-4}],
            "irregularity.scale": 0.5,
            "bridge.stiffness_factor": 1.1,
            "vehicle.parameters": {"damping_factor": 0.8},
            "sensors.gain": {"bridge_span1_midspan_displacement_m": 1.1},
        }
    )
    assert changed.contact.wheel_out_of_round[0]["order"] == 2
    with pytest.raises(ScenarioError, match=r"\[0\].wheel = 'wheel' is not a contact.*'axle1'"):
        sc.replace(**{"contact.wheel_flats": [{"wheel": "wheel", "depth_m": 0, "length_m": 0.1}]})
    with pytest.raises(ScenarioError, match=r"contact.wheel_out_of_round = .* does not apply to "
                       r"vehicle.kind = 'moving_force'"):  # fmt: skip
        scenario_from_dict(
            {
                "vehicle": {"kind": "moving_force", "loads_N": [1e5]},
                "contact": {"wheel_out_of_round": [{"wheel": "axle1", "order": 1,
                                                    "amplitude_m": 1e-4}]},
            }
        )  # fmt: skip
    with pytest.raises(ScenarioError, match=r"irregularity.scale = -0.5 is out of range"):
        sc.replace(**{"irregularity.scale": -0.5})
    with pytest.raises(ScenarioError, match=r"bridge.mass_factor = 0.0 is out of range"):
        sc.replace(**{"bridge.mass_factor": 0.0})
    with pytest.raises(ScenarioError, match=r"flexible_body.attachment_m has 2 points"):
        scenario_from_dict(
            {
                "vehicle": {"kind": "quarter_car", "parameters": {"flexible_body": {
                    "frequency_hz": 9.0, "damping_ratio": 0.02, "modal_mass_kg": 1e3,
                    "length_m": 10.0, "attachment_m": [1.0, -1.0]}}},
            }
        )  # fmt: skip

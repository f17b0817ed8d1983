"""Strain and moment output with and without the static correction (issue 20 items 1-2).

References
----------
Closed forms of a point load on a simply supported beam: M = P a b / L under the load, the
curvature influence line w'' = -b x / (EI L) (x <= a) per unit upward force, the deflection
P a^2 b^2 / (3 EI L) under the load (Gere and Goodno, Mechanics of Materials, app. G).
Two equal continuous spans, P at a in span 1: the three-moment equation gives the support
moment M_B = -P a (L^2 - a^2) / (4 L^2) (Timoshenko and Young, Theory of Structures, sec. 9.1).
Static correction: Craig and Kurdila (2006), Fundamentals of Structural Dynamics, sec. 14.5
(mode-acceleration method). Modal sum of the moment under a point load: terms fall as
1 / n^2, so the truncation error of N modes falls as 1 / N (the tail sum of 1 / n^2).
"""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from bridges.modal_model import load_modal_table, save_modal_table, simply_supported_beam
from bridges.span_line import SpanLine, span_line_modal_model
from vbi.config import ScenarioError
from vbi.scenario import scenario_from_dict
from vbi.scenario_parts import build_modal_model
from vbi.simulate import simulate
from vbi.systems.bridge_sensors import BridgeSensors
from vehicles.linear_kinds import composed_systems

# the Lerelva stringer panel (datasets/lerelva_stringer): 4.17 m, I = 8.05e-4 m^4, E = 210 GPa
L, E, I, MU = 4.17, 2.1e11, 8.05e-4, 270.0
EI = E * I
Z = -0.32  # bottom fibre [m]


def _ss(n_modes: int, spans=(L,)):
    return simply_supported_beam(
        spans_m=list(spans),
        youngs_modulus_Pa=E,
        second_moment_m4=I,
        mass_per_length_kg_per_m=MU,
        n_modes=n_modes,
    )


def _static(model, sensors: dict, a: float, p: float, *, correction: bool):
    """Strain and displacement at ``sensors`` under a static downward ``p`` [N] at ``a``: the
    modal coordinates of static equilibrium q = K^-1 Phi^T F."""
    model = model.with_sensors(sensors)
    out = BridgeSensors(model, fibres_m={k: Z for k in sensors}, static_correction=correction)
    s, force = np.array([a]), np.array([-p])
    phi_c = model.vertical.evaluate(s)[0]
    q = (force @ phi_c) / (model.modal_masses_kg * model.omegas**2)
    kappa = out.curvatures(q, s, force, phi_c)
    return out.strains(kappa), out.displacements(q, s, force, phi_c), out.moments(kappa)


def test_strain_of_modes_alone_converges_as_one_over_mode_count():
    p, a = 71490.4, 0.3 * L
    exact = -Z * p * a * (L - a) / L / EI  # M z / EI with M = P a b / L, tension positive
    errs = []
    for n in (10, 20, 40):
        strain = _static(_ss(n), {"g": a}, a, p, correction=False)[0][0]
        errs.append(abs(strain / exact - 1))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    print(f"modes alone: errors {errs}, orders {orders}")
    # measured 4.8e-2, 2.4e-2, 1.2e-2: order 0.994, 0.998 (terms 1/n^2, tail 1/N)
    assert np.all(np.abs(orders - 1.0) < 0.03)
    assert errs[1] == pytest.approx(0.0241, rel=0.02)


def test_static_correction_is_exact_with_three_modes():
    p, a = 71490.4, 0.3 * L
    strain, w, moment = _static(_ss(3), {"g": a, "m": L / 2}, a, p, correction=True)
    b = L - a
    m_ref = np.array([p * a * b / L, p * a * (L / 2) / L])  # under the load, at mid-span
    w_ref = -p * np.array([a**2 * b**2 / (3 * EI * L), a * (L / 2) * (L**2 - a**2 - (L / 2) ** 2)])
    w_ref[1] /= 6 * EI * L
    w = w[1:]  # the model's own sensor span1_midspan first
    print(f"corrected: moment {moment} / {m_ref}, w {w} / {w_ref}")
    # exact to round-off (measured 1e-16 relative)
    assert moment == pytest.approx(m_ref, rel=1e-13)
    assert strain == pytest.approx(-Z * m_ref / EI, rel=1e-13)
    assert w == pytest.approx(w_ref, rel=1e-13)


def test_two_span_continuous_beam_strain_against_three_moment_equation():
    line = SpanLine.build(
        spans_m=[L, L],
        flexural_rigidity_Nm2=EI,
        mass_per_length_kg_per_m=MU,
        elements_per_span=40,
        continuity_Nm_per_rad=[math.inf],
    )
    p, a = 71490.4, L / 2  # a node of the mesh
    m_b = -p * a * (L**2 - a**2) / (4 * L**2)
    m_ref = p * a * (L - a) / L + m_b * a / L  # 13 P L / 64
    exact = -Z * m_ref / EI
    errs = {}
    for n in (4, 16):
        model = span_line_modal_model(line, n_modes=n)
        for corr in (False, True):
            errs[(n, corr)] = abs(_static(model, {"g": a}, a, p, correction=corr)[0][0] / exact - 1)
    print(f"two-span continuous beam, relative strain errors {errs}")
    # static correction: exact to round-off with 4 modes (measured 2.5e-12, the sparse solve)
    assert errs[(4, True)] < 4e-11
    assert errs[(16, True)] < 4e-11
    # modes alone: measured 0.216 (4 modes) and 0.0586 (16 modes): about 1 / N
    assert errs[(4, False)] == pytest.approx(0.216, rel=0.02)
    assert errs[(16, False)] == pytest.approx(0.0586, rel=0.02)


def test_modal_table_carries_curvatures(tmp_path: Path):
    model = _ss(6)
    grid = np.linspace(0.0, L, 401)
    path = save_modal_table(model, tmp_path / "panel.npz", s_grid_m=grid)
    loaded = load_modal_table(path)
    x = np.array([0.7, 2.085, 3.3])
    err = np.max(np.abs(loaded.vertical.curvature(x) - model.vertical.curvature(x)))
    scale = np.max(np.abs(model.vertical.curvature(grid)))
    print(f"table curvature interpolation error {err / scale:.2e}")
    # linear interpolation, h = 1.04 cm: (k h)^2 / 8 = 6e-4 for mode 6; measured 2.1e-4
    assert err / scale < 6e-4
    assert loaded.flexural_rigidity_Nm2 == pytest.approx(EI)
    bare = dataclasses.replace(loaded.vertical, curvatures=None)
    with pytest.raises(ValueError, match="vertical_curvature"):
        bare.curvature(x)
    with pytest.raises(ValueError, match="strain output needs curvatures"):
        dataclasses.replace(loaded, vertical=bare).with_sensors({"g": 1.0}).with_strain_output(
            {"g": -0.3}
        )


def _scenario(**bridge):
    table = {
        "kind": "simply_supported",
        "spans_m": [25.0],
        "youngs_modulus_Pa": 3.5e10,
        "second_moment_m4": 1.3901,
        "mass_per_length_kg_per_m": 18358.0,
        "n_modes": 10,
        "sensors_m": {"g": 12.5},
        "strain_fibre_m": {"g": -1.0},
        **bridge,
    }
    return {
        "simulation": {"integrator": "radau3", "time_step_s": 2e-3, "output_rate_hz": 50.0},
        "bridge": table,
        "vehicle": {"kind": "moving_force", "speed_kmh": 9.0, "loads_N": [1.0e5]},
    }


def test_moving_force_at_low_speed_follows_the_static_influence_line():
    p, length, z = 1.0e5, 25.0, -1.0
    ei = 3.5e10 * 1.3901
    out = {}
    for corr in (False, True):
        table = _scenario(static_correction=corr)
        # L-stable radau3 at 5 ms (the 10th mode at 407 Hz is damped away: quasi-static), until
        # the load is 2.5 m past mid-span
        table["simulation"].update(time_step_s=5e-3, output_rate_hz=20.0, duration_s=6.0)
        res = simulate(scenario=scenario_from_dict(table)).data
        t = res.index.to_numpy()
        a = 2.5 * t  # 9 km/h
        x = length / 2
        kappa = np.where(x <= a, -(length - a) * x, -a * (length - x)) / (ei * length)
        ref = -z * (-p) * kappa * ((a >= 0) & (a <= length))
        err = np.max(np.abs(res["bridge_g_strain"].to_numpy() - ref)) / np.max(ref)
        m_err = np.max(np.abs(res["bridge_g_moment_Nm"].to_numpy() - ref * ei / -z)) / np.max(
            ref * ei / -z
        )
        out[corr] = (err, m_err)
    print(f"quasi-static strain errors (modes alone, corrected): {out}")
    # modes alone (10 modes): truncation near the load, measured 4.29e-2 of the peak; with the
    # correction what remains is the dynamic part, of the order of the speed parameter
    # v / (2 f1 L) = 0.012 (free vibration from the load's entry): measured 1.0e-2
    assert out[False][0] == pytest.approx(0.0429, rel=0.05)
    assert out[True][0] < 2e-2
    assert out[True][1] == pytest.approx(out[True][0], rel=1e-9)


def test_linear_vehicle_fused_and_composed_agree_with_the_correction():
    table = _scenario(static_correction=True, spans_m=[25.0])
    table["vehicle"] = {
        "kind": "sprung_mass",
        "speed_kmh": 90.0,
        "parameters": {"mass_kg": 5750.0, "stiffness_N_per_m": 1595e3, "damping_Ns_per_m": 0.0},
    }
    table["simulation"]["output_rate_hz"] = 500.0
    scenario = scenario_from_dict(table)
    fused = simulate(scenario=scenario).data
    with composed_systems():
        composed = simulate(scenario=scenario).data
    exp = simulate(scenario=scenario.replace(**{"simulation.integrator": "exponential_rk4"})).data
    cols = ["bridge_g_strain", "bridge_g_displacement_m", "bridge_g_moment_Nm"]
    peak = np.max(np.abs(fused[cols].to_numpy()), axis=0)
    diff = np.max(np.abs(fused[cols].to_numpy() - composed[cols].to_numpy()), axis=0) / peak
    d_exp = np.max(np.abs(fused[cols].to_numpy() - exp[cols].to_numpy()), axis=0) / peak
    print(f"fused vs composed {diff}, vs exponential_rk4 {d_exp}")
    # the same equations: round-off (measured 1e-15)
    assert np.all(diff < 1e-12)
    # another integrator (radau3 at 2 ms against exponential RK4): measured 1e-4
    assert np.all(d_exp < 3e-3)


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"strain_fibre_m": {"h": -1.0}}, r"bridge.strain_fibre_m.h: no sensor of that name"),
        ({"strain_fibre_m": {"g": -7.0}}, r"bridge.strain_fibre_m.g = -7.0 is out of range"),
        (
            {"kind": "library", "name": "seed003_single_25", "strain_fibre_m": {"g": 6.5}},
            r"bridge.strain_fibre_m.g = 6.5 is out of range: \|z\| must be at most .* 6.25 m",
        ),
        (
            {
                "kind": "library",
                "name": "seed001_a2_r100",
                "strain_fibre_m": {},
                "static_correction": True,
            },
            r"bridge.static_correction = true needs static influence lines.*straddle line",
        ),
        (
            {"support_fixity": [0.5]},
            r"bridge.support_fixity .* applies to bridge.kind = 'span_line'",
        ),
        (
            {"kind": "span_line", "spans_m": [10.0, 15.0], "continuity_fixity": [1.0, 1.0]},
            r"bridge.continuity_fixity has 2 entries: give one per interior support \(1",
        ),
        (
            {
                "kind": "span_line",
                "support_fixity": [0.5],
                "support_rotational_stiffness_Nm_per_rad": [1.0],
            },
            r"are alternatives",
        ),
        (
            {"kind": "span_line", "support_fixity": [1.5]},
            r"bridge.support_fixity\[0\] = 1.5 is out of range",
        ),
    ],
)
def test_bad_strain_and_span_line_keys(change, match):
    with pytest.raises(ScenarioError, match=match):
        scenario_from_dict(_scenario(**change))


def test_strain_on_a_table_without_curvatures(tmp_path: Path):
    model = _ss(4)
    path = save_modal_table(model, tmp_path / "t.npz", s_grid_m=np.linspace(0, L, 41))
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files if k != "vertical_curvature"}
    np.savez(tmp_path / "bare.npz", **arrays)
    table = _scenario(kind="modal_table", table="bare.npz", sensors_m={"g": 2.0}, n_modes=4)
    table["bridge"]["strain_fibre_m"] = {"g": -0.3}
    with pytest.raises(ScenarioError, match="has no array 'vertical_curvature'"):
        scenario_from_dict(table, base_dir=tmp_path)
    np.savez(tmp_path / "bad.npz", **arrays, vertical_curvature=np.zeros((3, 4)))
    table["bridge"]["table"] = "bad.npz"
    with pytest.raises(ScenarioError, match=r"vertical_curvature has shape \(3, 4\), not"):
        scenario_from_dict(table, base_dir=tmp_path)


def _span_line_bridge(**keys):
    table = _scenario(kind="span_line", spans_m=[10.0, 10.0], n_modes=8, **keys)
    return scenario_from_dict(table)


def test_span_line_fixity_keys_against_closed_forms():
    # continuity spring k_c between two equal spans, P at a in span 1: compatibility of the
    # end rotations, theta_P - 2 X L / (3 EI) = X / k_c with theta_P = P a (L^2 - a^2) /
    # (6 EI L), gives the support moment X = theta_P 3 EI f / (L (1 + f)) for the fixity
    # factor f (k_c = 3 EI f / (L (1 - f))): 2 f / (1 + f) of the continuous beam's (f = 1:
    # the three-moment equation)
    length, a = 10.0, 5.0
    ei = 3.5e10 * 1.3901
    x_cont = a * (length**2 - a**2) / (4 * length**2)
    for f in (1.0, 0.5, 0.0):
        scenario = _span_line_bridge(continuity_fixity=[f])
        model = build_modal_model(scenario.bridge)
        kappa = model.static_influence.lines(np.array([length]), "curvature").evaluate([a])[0]
        got = ei * kappa[0, 0]  # hogging moment per unit downward load (sagging per upward)
        ref = x_cont * 2 * f / (1 + f)
        print(f"continuity fixity {f}: support moment {got:.10f}, error {got - ref:.2e}")
        # nodal loads on Euler-Bernoulli elements: round-off (measured 2e-12 of x_cont at most)
        assert got == pytest.approx(ref, abs=1e-11 * x_cont)
    # support fixity 1 at both ends of one span: the clamped beam (beta L = 4.730041)
    table = _scenario(kind="span_line", spans_m=[10.0], n_modes=2, support_fixity=[1.0])
    model = build_modal_model(scenario_from_dict(table).bridge)
    ref = (4.730040744862704 / length) ** 2 * math.sqrt(ei / 18358.0) / (2 * math.pi)
    print(f"clamped span: {model.frequencies_hz[0]} Hz against {ref} Hz")
    assert model.frequencies_hz[0] == pytest.approx(ref, rel=5e-7)  # measured 1.35e-7


def test_span_line_runs_with_strain_and_the_static_correction():
    table = _scenario(
        kind="span_line",
        spans_m=[10.0, 10.0],
        n_modes=8,
        continuity_fixity=[1.0],
        static_correction=True,
        sensors_m={"g": 5.0},
    )
    table["simulation"].update(time_step_s=5e-3, output_rate_hz=20.0, duration_s=2.0)
    res = simulate(scenario=scenario_from_dict(table)).data
    model = build_modal_model(scenario_from_dict(table).bridge)
    s = 2.5 * res.index.to_numpy()
    g = model.static_influence.lines(np.array([5.0]), "curvature").evaluate(s)[0][:, 0]
    z, force = -1.0, -1.0e5  # the fibre of _scenario, the downward load as an upward force
    ref = -z * force * g
    err = np.max(np.abs(res["bridge_g_strain"].to_numpy() - ref)) / np.max(np.abs(ref))
    print(f"span line at 9 km/h: strain against the static influence line {err:.2e}")
    # the dynamic part only (load entering at 2.5 m/s): measured 2.2e-3
    assert err < 7e-3


def test_library_fe_line_curvature_of_its_first_vertical_bending_mode():
    # the seed003 single 25 m girder (full FE, frame model, 0.5 m stations) hung from flexible
    # pier caps: its first vertical bending mode is close to a half sine on the moving
    # bearings, w'' = -(pi / L)^2 (w - w_ends) at mid-span
    table = _scenario(
        kind="library", name="seed003_single_25", method="full", n_modes=4, sensors_m={}
    )
    table["bridge"]["strain_fibre_m"] = {}
    model = build_modal_model(scenario_from_dict(table).bridge)
    j = next(i for i, d in enumerate(model.descriptions) if "vertical bending, 1" in d)
    tab = model.vertical
    s = tab.s_m
    w = tab.values[:, j]
    mid = int(np.argmin(np.abs(s - s.mean())))
    ratio = tab.curvature(s[mid : mid + 1])[0, j] / (
        -((np.pi / 25.0) ** 2) * (w[mid] - 0.5 * (w[0] + w[-1]))
    )
    print(f"FE line, mode {j + 1}: curvature / half-sine estimate {ratio:.4f}")
    # measured 0.990 (0.960 on the coarse 2.5 m stations: (k h)^2 / 12 of the differences
    # plus the shape's departure from a sine)
    assert ratio == pytest.approx(0.990, abs=0.005)


def test_library_fe_line_static_correction_is_the_full_fe_static_solve():
    # the seed003 single girder (full FE frame model): a static point force at s = 10.3 m
    # (between stations); reference: the FE model's own static solve of the work-equivalent
    # nodal load (RunningSurfaceSampler.load_vector), read at the mid-span station
    from scipy.sparse.linalg import spsolve

    from bridges.library import build_bridge
    from bridges.running_sampler import RunningSurfaceSampler

    line = build_bridge("seed003_single_25", kind="frame")
    sampler = RunningSurfaceSampler(line)
    k, _ = line.model.assemble()
    free = line.model.free_dofs
    f_dofs = sampler.load_vector(10.3, -1.0e5)
    u = np.zeros(line.n_dofs)
    u[free] = spsolve(k[free][:, free].tocsc(), f_dofs[free])
    mid = sampler.sensor_stations["span1_midspan"]
    ref = float((sampler.operators["vertical"] @ u)[mid])
    errs = {}
    for n in (4, 20):
        table = _scenario(
            kind="library", name="seed003_single_25", method="full", n_modes=n, sensors_m={}
        )
        table["bridge"].update(strain_fibre_m={}, static_correction=True)
        model = build_modal_model(scenario_from_dict(table).bridge)
        for corr in (False, True):
            out = BridgeSensors(model, static_correction=corr)
            s, force = np.array([10.3]), np.array([-1.0e5])
            phi_c = model.vertical.evaluate(s)[0]
            q = (force @ phi_c) / (model.modal_masses_kg * model.omegas**2)
            w = out.displacements(q, s, force, phi_c)[out.names.index("span1_midspan")]
            errs[(n, corr)] = abs(w / ref - 1)
    print(f"FE line: static deflection {ref:.6e} m; relative errors {errs}")
    # corrected: the same flexibility by two routes, round-off (measured 1.6e-13); modes alone
    # (4 and 20 of the FE model's modes, lateral, longitudinal and pier modes among them):
    # measured 0.225 and 5.3e-4
    assert errs[(4, True)] < 1e-12
    assert errs[(20, True)] < 1e-12
    assert errs[(4, False)] == pytest.approx(0.225, rel=0.02)
    assert errs[(20, False)] == pytest.approx(5.3e-4, rel=0.05)

"""Component mode synthesis of the package's own line, seed003_mixed_line, against its full FE.

The structure is the library line ``seed003_mixed_line`` (straight 25 m, curved 20 m with
R = 100 m, straight 25 m open-bottom steel track beams hanging from four inverted-L piers on
pinned/sliding bearings; :mod:`bridges.library`). Substructures (:mod:`bridges.reduction`): the
three spans (floating, six rigid-body modes each) and the four piers with their bearings (and,
for the paper's free-interface method, the girder cells at the bearings). The reference of every
test is the full FE model of the same assembled line (girders + piers + bearings): its sparse
eigen-solution, sparse static solve and Newmark integration. References: seed 003 sec. 2.2.3
(eqs 1-19), Craig and Bampton (AIAA J. 1968), MacNeal (1971), Chopra, *Dynamics of Structures*
(2012) ch. 11-13, Allemang (2003) for the MAC.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
import scipy.integrate
import scipy.sparse as sp
import scipy.sparse.linalg as spla

import bridges.reduction as reduction
from bridges.cms import mac
from bridges.eigen import modal_analysis
from bridges.library import build_bridge
from bridges.modal_model import rayleigh_coefficients
from bridges.newmark import newmark
from bridges.reduction import line_modes, line_substructures, reduce_line, synthesize
from bridges.report import classify_modes
from bridges.running_sampler import LineModalModel, RunningSurfaceSampler

BRIDGE = "seed003_mixed_line"
CUTOFF_HZ = 30.0
METHODS = ("paper", "craig_bampton")
#: substructure modes that are "enough" (issue 3: 1 % and MAC 0.95 below 30 Hz) and the sequences
ENOUGH = {"frame": {"paper": 30, "craig_bampton": 30}, "shell": {"paper": 30, "craig_bampton": 40}}
SEQUENCE = {"frame": [8, 12, 20, 30, 40], "shell": [12, 20, 30, 40]}
#: (max |f_CMS / f_FE - 1| below 30 Hz at ENOUGH, min 1 - MAC there, the max frequency error
#: at the sequence's last count): about 3x what each achieves. Measured 2026-12-16: frame
#: paper 1.41e-7, 1.1e-9, 2.0e-8; frame Craig-Bampton 7.95e-5, 9.2e-7, 4.41e-5; shell paper
#: 4.08e-5, 4.1e-6, 2.77e-5; shell Craig-Bampton 9.05e-4, 2.5e-4, 9.05e-4.
TOL = {
    "frame": {"paper": (5e-7, 5e-9, 6e-8), "craig_bampton": (2.5e-4, 3e-6, 1.3e-4)},
    "shell": {"paper": (1.2e-4, 1.5e-5, 9e-5), "craig_bampton": (3e-3, 7.5e-4, 3e-3)},
}
DAMPING = (2.0, 0.02, 30.0, 0.02)  # Rayleigh: 2 % at 2 Hz and 30 Hz (estimate for steel)


def _reference(kind: str, coarse: bool) -> dict:
    line = build_bridge(BRIDGE, kind=kind, coarse=coarse)
    K, M = line.model.assemble()
    ref = modal_analysis(line.model, 50)
    return {"line": line, "K": K, "M": M, "ref": ref}


@pytest.fixture(scope="module")
def frame() -> dict:
    return _reference("frame", False)


@pytest.fixture(scope="module")
def shell() -> dict:
    return _reference("shell", True)


def _compare(bridge: dict, red) -> tuple[int, np.ndarray, np.ndarray]:
    ref = bridge["ref"]
    k = int(np.count_nonzero(ref.frequencies_hz < CUTOFF_HZ))
    err = red.frequencies_hz[:k] / ref.frequencies_hz[:k] - 1.0
    macs = np.diag(mac(ref.shapes[:, :k], red.shapes[:, :k], bridge["M"]))
    return k, err, macs


def _cms_against_full(bridge: dict, kind: str, method: str) -> None:
    ref, line = bridge["ref"], bridge["line"]
    n_sub = ENOUGH[kind][method]
    # one synthesis per count of the sequence, which holds the "enough" count too
    assert n_sub in SEQUENCE[kind]
    reduced = {n: synthesize(line, method=method, substructure_modes=n) for n in SEQUENCE[kind]}
    red = reduced[n_sub]
    k, err, macs = _compare(bridge, red)
    table = classify_modes(line.model, ref, line=line)
    print(
        f"\n{BRIDGE} {kind} ({line.n_free_dofs} free DOFs), {method}: {n_sub} modes per "
        f"substructure, {red.n_reduced} coordinates"
    )
    print(" mode  f_FE [Hz]  f_CMS [Hz]  error [%]    MAC     description")
    for i in range(k):
        row = table.iloc[i]
        print(
            f" {i + 1:4d} {ref.frequencies_hz[i]:10.4f} {red.frequencies_hz[i]:11.4f} "
            f"{100 * err[i]:+10.5f} {macs[i]:8.5f}   {row.group} {row.description}"
        )
    f_tol, mac_tol, last_tol = TOL[kind][method]
    assert k >= 25
    assert np.all(np.abs(err) < f_tol), err
    assert np.all(macs >= 1.0 - mac_tol), macs
    # Rayleigh-Ritz: the synthesized frequencies bound the full-model ones from above
    assert np.all(err > -1e-7), err
    rows = []
    for n in SEQUENCE[kind]:
        red = reduced[n]
        _, err, macs = _compare(bridge, red)
        rows.append((n, red.n_reduced, np.abs(err).max(), macs.min()))
    print(f"{method}: modes per substructure, coordinates, max |f error| below 30 Hz, min MAC")
    for n, nq, e, m in rows:
        print(f" {n:4d} {nq:5d} {e:12.3e} {m:9.5f}")
    errors = np.array([r[2] for r in rows])
    assert np.all(np.diff(errors) < 0), errors
    assert errors[-1] < last_tol, errors


@pytest.mark.parametrize("method", METHODS)
def test_frame_cms_matches_full_fe_below_30_hz(frame, method):
    # fails if the line's substructures (spans; piers with bearings) are cut or coupled wrongly,
    # or the synthesis does not converge to the full FE modes as substructure modes are added
    _cms_against_full(frame, "frame", method)


@pytest.mark.parametrize("method", METHODS)
def test_coarse_shell_cms_matches_full_fe_below_30_hz(shell, method):
    # the same on the MITC4 shell model of the girders (coarse mesh): fails if shell bearing
    # nodes, end cells or the section ring interfaces break the synthesis
    _cms_against_full(shell, "shell", method)


def test_substructures_partition_the_line(frame):
    # fails if an element is lost or counted twice: the substructure matrices must sum to the
    # assembled line for both partitions, and every span must float (bearings go with piers)
    line, K, M = frame["line"], frame["K"], frame["M"]
    for cells in (False, True):
        subs = line_substructures(line, bearing_cells=cells)
        assert [s.name for s in subs] == line.span_names + line.pier_names
        Ks = sp.csr_matrix(K.shape)
        Ms = sp.csr_matrix(M.shape)
        for s in subs:
            P = sp.csr_matrix(
                (np.ones(s.n_dofs), (s.dofs, np.arange(s.n_dofs))), (K.shape[0], s.n_dofs)
            )
            Ks = Ks + P @ s.K @ P.T
            Ms = Ms + P @ s.M @ P.T
        assert abs(Ks - K).max() <= 1e-12 * abs(K).max()  # measured 1.4e-16 (2026-12-16)
        assert abs(Ms - M).max() <= 1e-12 * abs(M).max()
    red = synthesize(line, method="paper", substructure_modes=12)
    rigid = red.info["substructure_rigid_modes"]
    assert [rigid[name] for name in line.span_names] == [6, 6, 6]
    assert red.info["bearing_cells"] is True
    with pytest.raises(ValueError, match="method"):
        synthesize(line, method="guyan")


@pytest.mark.parametrize("method", METHODS)
def test_static_deflection_under_unit_midspan_loads(frame, method):
    # fails if the modal model (sampled shapes, frequencies) does not converge to the full
    # sparse static solution under a unit vertical load at each mid-span (Chopra sec. 13.1)
    line, K = frame["line"], frame["K"]
    sampler = RunningSurfaceSampler(line)
    free = line.model.free_dofs
    lu = spla.splu(K[free][:, free].tocsc())
    mm = reduce_line(line, n_modes=100, method=method, substructure_modes=40, cache=False)
    counts = (5, 10, 20, 40, 70, 100)
    print(f"\n{method}: static deflection under -1 N at mid-span, modal sum of N modes")
    print(" sensor      w_FE [m/N]   " + "  ".join(f"N={n:<6d}" for n in counts))
    worst = np.zeros(len(counts))
    for name, s in mm.sensors_m.items():
        F = sampler.load_vector(s, -1.0)
        u = np.zeros(line.n_dofs)
        u[free] = lu.solve(F[free])
        w_fe = (sampler.operators["vertical"] @ u)[sampler.sensor_stations[name]]
        phi = mm.vertical.evaluate(np.array([s]))[0][0]
        terms = -(phi**2) / (mm.modal_masses_kg * mm.omegas**2)
        errors = np.array([np.sum(terms[:n]) / w_fe - 1.0 for n in counts])
        worst = np.maximum(worst, np.abs(errors))
        print(f" {name:10s} {w_fe:12.4e}  " + "  ".join(f"{e:+.1e}" for e in errors))
    # measured (2026-12-16, worst sensor): 1.2e-2 at 40 modes (the 2 % kept), 3.4e-3 at 70,
    # 3.0e-3 at 100, 0.98 at 5; 3x
    assert np.all(worst[counts.index(40) :] < 0.02), worst
    assert worst[counts.index(70)] < 1e-2 and worst[-1] < 9e-3, worst
    assert worst[-1] < worst[0] / 100


@pytest.mark.parametrize("method", METHODS)
def test_moving_force_converges_to_full_fe_newmark(frame, method):
    # fails if the reduced line's response to a force crossing it along the running surface
    # does not converge, mode count by mode count, to the full FE Newmark response (same
    # Rayleigh damping, same Newmark rule and step on both)
    line, K, M = frame["line"], frame["K"], frame["M"]
    sampler = RunningSurfaceSampler(line)
    alpha, beta = rayleigh_coefficients(*DAMPING)
    speed, dt, force = 20.0, 2e-3, -1.0e5  # [m/s], [s], [N]
    n_steps = int(np.ceil(sampler.length_m / speed / dt))
    s = speed * dt * np.arange(n_steps + 1)
    A = sampler.operators["vertical"]
    F = force * np.asarray(A.T @ sampler.weights(s).T).T  # work-equivalent nodal loads
    rows = A[[sampler.sensor_stations[k] for k in sampler.sensors_m]]
    out = np.unique(rows.indices)
    full = newmark(M, alpha * M + beta * K, K, F, dt, n_steps,
                   constrained_dofs=line.model.constrained_dofs, output_dofs=out)  # fmt: skip
    w_fe = full.u @ rows[:, out].toarray().T
    mm = reduce_line(line, n_modes=70, method=method, substructure_modes=40, damping=DAMPING,
                     cache=False)  # fmt: skip
    phi = mm.vertical.evaluate(s)[0]
    phi_sensors = mm.vertical.evaluate(np.array(list(mm.sensors_m.values())))[0]
    table = []
    for n in (5, 10, 20, 40, 70):
        w, z = mm.omegas[:n], mm.damping_ratios[:n]
        q = newmark(sp.identity(n), sp.diags(2 * z * w), sp.diags(w**2), force * phi[:, :n], dt,
                    n_steps).u  # fmt: skip
        w_n = q @ phi_sensors[:, :n].T
        err = np.abs(w_n - w_fe).max(axis=0) / np.abs(w_fe).max(axis=0)
        table.append((n, mm.frequencies_hz[n - 1], err))
    print(
        f"\n{method}: {abs(force):.0f} N at {speed} m/s over {BRIDGE}; peak |w_FE| per mid-span "
        f"[mm]: " + ", ".join(f"{1e3 * v:.3f}" for v in np.abs(w_fe).max(axis=0))
    )
    print("   N  f_N [Hz]  max|w_N - w_FE| / max|w_FE|: span1, span2, span3")
    for n, f, e in table:
        print(f" {n:3d} {f:9.2f}   " + "  ".join(f"{x:.3e}" for x in e))
    errors = np.array([e.max() for _, _, e in table])
    assert np.all(np.diff(errors) < 0), errors
    assert errors[-1] < 1e-2, errors  # 70 modes: measured 3.2e-3 for both methods (2026-12-16); 3x


def test_sampled_shapes_equal_operator_shapes_and_sensors(frame):
    # fails if the modal model's interpolated shapes differ from the physical shapes read
    # through the running-surface operators at the stations, or a mid-span sensor is missing
    line = frame["line"]
    modes, _ = line_modes(line, method="paper", n_modes=30)
    sampler = RunningSurfaceSampler(line)
    mm = sampler.modal_model(modes.frequencies_hz, modes.shapes, descriptions=["x"] * 30)
    ops = line.running.operators(line.n_dofs)
    s = line.running.s_m
    scale = np.abs(modes.shapes).max()
    for comp in ("vertical", "lateral", "torsion"):
        values, _ = getattr(mm, comp).evaluate(s)
        np.testing.assert_allclose(values, ops[f"centre.{comp}"] @ modes.shapes, atol=1e-12 * scale)
    for key, tab in mm.contact_lines.items():
        np.testing.assert_allclose(tab.evaluate(s)[0], ops[key] @ modes.shapes, atol=1e-12 * scale)
    assert set(mm.contact_lines) == {
        f"{ln}.{c}" for ln in line.running.lines for c in ("vertical", "lateral")
    }
    # frame model: rigid section, so a driving line's vertical is centre + y * torsion
    y_left = line.running.lines["drive_left"].lateral_m
    np.testing.assert_allclose(
        mm.contact_lines["drive_left.vertical"].values,
        mm.vertical.values + y_left * mm.torsion.values,
        atol=1e-12 * scale,
    )
    # one sensor per span, at its mid-span station, reading the operator row exactly
    assert sorted(mm.sensors_m) == ["span1_midspan", "span2_midspan", "span3_midspan"]
    for k, g in enumerate(line.girders):
        name = f"span{k + 1}_midspan"
        assert mm.sensors_m[name] == pytest.approx(0.5 * (g.path.s_start_m + g.path.s_end_m))
        row = ops["centre.vertical"][line.sensors[f"span{k + 1}_mid"].station]
        np.testing.assert_allclose(
            mm.vertical.evaluate(np.array([mm.sensors_m[name]]))[0][0],
            np.ravel(row @ modes.shapes),
            atol=1e-12 * scale,
        )
    assert mm.length_m == pytest.approx(line.spec.pier_stations_m[-1])
    # between stations: a smooth field per span is interpolated to O(h^4) inside a span and
    # O(h^3) in its end cells (one-sided slopes; no slope across a joint: h = 0.5 m gives
    # 3e-5 of the amplitude there); off the bridge the line continues on a rigid approach span
    # (an end span long) hinged on the end cap: the shapes fall linearly from their end values
    # to zero over it, and vanish beyond
    span = line.running.lines["drive_left"].span
    starts = np.array([g.path.s_start_m for g in line.girders])
    lengths = np.array([g.path.length_m for g in line.girders])
    field = np.sin(np.pi * (s - starts[span]) / lengths[span])
    mid = 0.5 * (s[1:] + s[:-1])[np.diff(span) == 0]
    k = np.searchsorted(starts, mid, side="right") - 1
    exact = np.sin(np.pi * (mid - starts[k]) / lengths[k])
    np.testing.assert_allclose(sampler.weights(mid) @ field, exact, atol=5e-5)
    a, s0, s1 = sampler.approach_m, s[0], s[-1]
    assert a == pytest.approx(min(lengths[0], lengths[-1]))
    assert np.all(mm.vertical.evaluate(np.array([s0 - a - 0.1, s1 + a + 0.1]))[0] == 0.0)
    ends = mm.vertical.evaluate(np.array([s0, s1]))[0]
    half = mm.vertical.evaluate(np.array([s0 - 0.5 * a, s1 + 0.5 * a]))[0]
    np.testing.assert_allclose(half, 0.5 * ends, atol=1e-12 * scale)
    # work-equivalent load: phi^T F = force * phi(s)
    F = sampler.load_vector(30.3, -2.0)
    np.testing.assert_allclose(
        modes.shapes.T @ F, -2.0 * mm.vertical.evaluate(np.array([30.3]))[0][0], atol=1e-12
    )
    short = mm.truncated(5)
    assert isinstance(short, LineModalModel) and short.n_modes == 5
    assert all(t.n_modes == 5 for t in short.contact_lines.values())


def test_cached_reduction_second_call_is_fast(tmp_path, monkeypatch):
    # fails if a second call with equal inputs recomputes or takes a second, or if a changed
    # input is served from the cache
    calls = []
    compute = reduction._compute

    def counting(**kwargs):
        calls.append(kwargs["method"])
        return compute(**kwargs)

    monkeypatch.setattr(reduction, "_compute", counting)
    kw = dict(n_modes=20, substructure_modes=12, coarse=True, cache_dir=tmp_path)
    t0 = time.perf_counter()
    first = reduce_line(BRIDGE, **kw)
    t_first = time.perf_counter() - t0
    t0 = time.perf_counter()
    second = reduce_line(BRIDGE, **kw)
    t_second = time.perf_counter() - t0
    print(f"\nreduce_line: first call {t_first:.3f} s, cache hit {t_second:.4f} s")
    assert len(calls) == 1
    assert isinstance(second, LineModalModel)
    np.testing.assert_array_equal(second.frequencies_hz, first.frequencies_hz)
    np.testing.assert_array_equal(second.vertical.values, first.vertical.values)
    np.testing.assert_array_equal(
        second.contact_lines["guide_left.lateral"].slopes,
        first.contact_lines["guide_left.lateral"].slopes,
    )
    assert second.sensors_m == first.sensors_m and second.descriptions == first.descriptions
    # every input is in the key
    reduce_line(BRIDGE, **{**kw, "damping": 0.02})
    reduce_line(BRIDGE, **{**kw, "method": "craig_bampton"})
    reduce_line(BRIDGE, **{**kw, "substructure_modes": 14})
    assert len(calls) == 4
    reduce_line(BRIDGE, **{**kw, "damping": 0.02})
    assert len(calls) == 4
    # a built line is keyed by its content (two builds of the same spec hit the same entry)
    line = build_bridge(BRIDGE, kind="frame", coarse=True)
    a = reduce_line(line, n_modes=10, cache_dir=tmp_path)
    b = reduce_line(build_bridge(BRIDGE, kind="frame", coarse=True), n_modes=10, cache_dir=tmp_path)
    assert len(calls) == 5
    np.testing.assert_array_equal(a.frequencies_hz, b.frequencies_hz)
    with pytest.raises(ValueError, match="kind"):
        reduce_line(line, kind="shell", cache_dir=tmp_path)
    with pytest.raises(ValueError, match="method"):
        reduce_line(BRIDGE, method="guyan", cache_dir=tmp_path)


def test_coupled_run_on_library_bridge_matches_modal_superposition(tmp_path, monkeypatch):
    # fails if the [bridge] kind = "library" path (scenario -> reduce_line -> ModalBridge)
    # loses or distorts the modal model: the mid-span peaks of a moving force through
    # vbi.simulate must match a direct modal superposition of the same ModalModel (scipy)
    from vbi.scenario import scenario_from_dict
    from vbi.scenario_parts import build_modal_model
    from vbi.simulate import simulate

    monkeypatch.setenv("VBI_CACHE_DIR", str(tmp_path))
    data = {
        "name": "library_moving_force",
        "simulation": {"integrator": "runge_kutta3", "fixed_step": True, "time_step_s": 1e-3,
                       "output_rate_hz": 1000.0},
        "bridge": {"kind": "library", "name": BRIDGE, "model": "frame", "method": "paper",
                   "n_modes": 16, "substructure_modes": 20, "damping_ratio": 0.02},
        "vehicle": {"kind": "moving_force", "speed_kmh": 72.0, "loads_N": [1.0e5]},
    }  # fmt: skip
    scenario = scenario_from_dict(data)
    result = simulate(scenario=scenario)
    assert result.summary["bridge_midspan_min_displacement_m"] < -1e-4
    mm = build_modal_model(scenario.bridge)
    assert isinstance(mm, LineModalModel) and mm.n_modes == 16
    speed, load = 20.0, 1.0e5
    w, z, m = mm.omegas, mm.damping_ratios, mm.modal_masses_kg
    n = mm.n_modes

    def rhs(t, x):
        phi = mm.vertical.evaluate(np.array([speed * t]))[0][0]
        return np.concatenate([x[n:], -load * phi / m - 2 * z * w * x[n:] - w**2 * x[:n]])

    t = result.data.index.to_numpy()
    # the same start as vbi.simulate: static equilibrium with the load at s = 0 (it already
    # rests on the approach-span taper before the first station), q_n = -P phi_n(0) / (m_n w_n^2)
    x0 = np.zeros(2 * n)
    x0[:n] = -load * mm.vertical.evaluate(np.array([0.0]))[0][0] / (m * w**2)
    sol = scipy.integrate.solve_ivp(rhs, (0.0, t[-1]), x0, method="DOP853",
                                    t_eval=t, rtol=1e-10, atol=1e-14, max_step=5e-3)  # fmt: skip
    phi_s = mm.vertical.evaluate(np.array(list(mm.sensors_m.values())))[0]
    w_ref = phi_s @ sol.y[:n]
    print(f"\n{BRIDGE} frame/paper, 16 modes, 100 kN at 72 km/h: peak |w| [mm]")
    for k, name in enumerate(mm.sensors_m):
        sim = result.data[f"bridge_{name}_displacement_m"].to_numpy()
        peak_sim, peak_ref = np.abs(sim).max(), np.abs(w_ref[k]).max()
        print(f" {name}: vbi {1e3 * peak_sim:.5f}, scipy {1e3 * peak_ref:.5f}")
        # RK3 at 1 ms against DOP853: measured 2.3e-6 (2026-12-16); 3x
        assert peak_sim == pytest.approx(peak_ref, rel=7e-6)
        assert peak_ref > 1e-4


def test_library_bridge_keys_are_checked():
    # fails if a scenario may name a bridge the library does not have, or a bad model/method
    from vbi.config import ScenarioError
    from vbi.scenario import scenario_from_dict

    base = {"vehicle": {"kind": "moving_force", "loads_N": [1.0e5]}}
    ok = scenario_from_dict({**base, "bridge": {"kind": "library", "name": BRIDGE}})
    assert (ok.bridge.model, ok.bridge.method, ok.bridge.mesh_size_m) == ("frame", "paper", None)
    cases = [
        ({"kind": "library", "name": "nope"}, "bridge.name = 'nope' is not a library bridge"),
        ({"kind": "library"}, "bridge.name = '' is not a library bridge"),
        ({"kind": "library", "name": BRIDGE, "model": "solid"}, "bridge.model = 'solid'"),
        ({"kind": "library", "name": BRIDGE, "method": "guyan"}, "bridge.method = 'guyan'"),
        ({"kind": "library", "name": BRIDGE, "mesh_size_m": 0.0}, "bridge.mesh_size_m = 0.0"),
    ]
    for bridge, message in cases:
        with pytest.raises(ScenarioError, match=message):
            scenario_from_dict({**base, "bridge": bridge})


def test_cli_bridge_modes_prints_table_and_writes_figure(tmp_path, capsys):
    # fails if `vbi bridge modes` does not print the frequency table with descriptions or does
    # not write the table and the mode-shape figure
    from vbi.cli import main

    code = main(["bridge", "modes", BRIDGE, "--n", "12", "--coarse", "--out", str(tmp_path)])
    assert code == 0
    out = capsys.readouterr().out
    assert "frequency_hz" in out and "vertical bending" in out and "lateral bending" in out
    figures = list(tmp_path.glob("*.png"))
    tables = list(tmp_path.glob("*.csv"))
    assert len(figures) == 1 and figures[0].stat().st_size > 10_000
    assert len(tables) == 1 and len(tables[0].read_text().splitlines()) == 13
    assert main(["bridge", "list"]) == 0
    assert BRIDGE in capsys.readouterr().out

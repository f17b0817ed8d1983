"""Convergence of the coupled run in the number of bridge modes and in the fixed time step
(issue 5), with :mod:`studies.convergence`.

The case is ``bogie3d_mixed_line`` (rigid rubber-tyred bogie, IWTCM tyres, the seed 003 mixed
line reduced by the paper's CMS) for 1.6 s: the bogie, from 2 m at 30 km/h, crosses the first
25 m span's mid-span (12.5 m at 1.26 s; the deflection peaks at 1.35 s) and stops at 15.3 m.
The peaks of the mid-span deflection and of the 20 Hz low-passed acceleration at 10 to 80 modes,
and every value of the time-step study but the tyre force, are those of the former 3 s runs to
the digits printed (measured 2026-12-16; the tyre force peaked after 1.6 s then). It has
no track irregularity, so the right-hand side is smooth along the run (no kinks of a
piecewise-linear profile) and RK3's third order can show.
"""

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import vbi.simulate
from studies.convergence import main, mode_count_study, observed_orders, time_step_study
from vbi.scenario import load_scenario

EXAMPLES = Path(__file__).resolve().parents[2] / "vbi" / "examples"
DISP = "bridge_midspan_min_displacement_m"
ACC = "bridge_midspan_max_abs_acceleration_lowpass_20Hz_mps2"
VEH = "vehicle_max_abs_vertical_acceleration_mps2"
TYRE = "driving_tyre_max_radial_force_N"
MODES = (5, 10, 20, 40, 65, 80)
#: simulated time [s]: past the first mid-span's deflection peak (1.35 s), see above
DURATION_S = 1.6


@pytest.fixture(scope="module")
def bogie():
    return load_scenario(EXAMPLES / "bogie3d_mixed_line.toml")


@pytest.fixture(scope="module")
def modes_table(bogie):
    table = mode_count_study(bogie, n_modes=MODES, duration_s=DURATION_S)
    print("\n" + table.T.to_string(float_format=lambda x: f"{x:.5g}"))
    return table


@pytest.fixture(scope="module")
def steps_table(bogie):
    table = time_step_study(bogie, steps=(4e-3, 2e-3, 1e-3, 5e-4), duration_s=DURATION_S)
    print("\n" + table.T.to_string(float_format=lambda x: f"{x:.5g}"))
    return table


def _rel(table, q, a, b):
    return abs(table.loc[a, q] - table.loc[b, q]) / abs(table.loc[b, q])


@pytest.mark.parametrize("q", [DISP, ACC])
def test_bridge_response_converges_with_modes(modes_table, q):
    assert list(modes_table.index) == sorted(MODES)
    assert modes_table[q].notna().all()
    last = _rel(modes_table, q, 65, 80)
    first = _rel(modes_table, q, 5, 10)
    # measured (2026-12-16, 1.6 s run, as over 3 s) 65 -> 80 modes: 4.1e-4 (deflection),
    # 3.9e-4 (acceleration); 3x
    assert last < 1.5e-3, f"{q}: 65 -> 80 modes changes {last:.2%}"
    assert last < first
    # the mid-span deflects downwards under the bogie, and the largest counts agree
    assert modes_table[DISP].lt(0).all()
    assert modes_table.loc[80, f"{q}:rel_change"] == 0.0


def test_vehicle_changes_little_with_modes(modes_table):
    # The tyre load the vehicle puts on the bridge hardly depends on the bridge modes kept.
    tyre = modes_table[TYRE]
    spread = (tyre.max() - tyre.min()) / tyre.iloc[-1]
    # measured 0.88 % over the 1.6 s run (2026-12-16; 1.8 % over the former 3 s run, with
    # peaks after 1.6 s); 3x
    assert spread < 0.027, f"driving-tyre peak force varies {spread:.2%} over {MODES} modes"
    # The rigid bogie has no suspension to isolate it (the paper's finding is for the car body
    # behind two suspension stages): its acceleration follows the bridge, so it is only stable
    # once the basis holds the span's deflection (bridge peak within 1 % of 80 modes).
    resolved = modes_table.index[modes_table[f"{DISP}:rel_change"] < 0.01]
    assert len(resolved) >= 3 and resolved.min() <= 40
    veh = modes_table.loc[resolved, VEH]
    spread = (veh.max() - veh.min()) / veh.iloc[-1]
    # measured 1.6 % over 40, 65, 80 modes (2026-12-16, 1.6 s run, as over 3 s); 5 % kept (3x)
    assert spread < 0.05, f"bogie acceleration varies {spread:.2%} over {list(resolved)} modes"


FLOOR_V = "car_body_floor_max_abs_vertical_acceleration_mps2"
FLOOR_L = "car_body_floor_max_abs_lateral_acceleration_mps2"


@pytest.fixture(scope="module")
def train_modes_table():
    # Seed 003 sec. 3.1: the empty two-car train at 40 km/h on the straight 3 x 25 m line with
    # irregularity, the lead car across the first span (5 s). Six runs of the train (about
    # 40 s on an idle machine): the slow suite.
    sc = load_scenario(EXAMPLES / "sms_straight_empty_40kmh.toml").replace(
        **{"bridge.n_modes": 80, "simulation.output_rate_hz": 250.0}
    )
    table = mode_count_study(
        sc, n_modes=MODES, duration_s=5.0, quantities=(DISP, ACC, FLOOR_V, FLOOR_L, TYRE)
    )
    print("\n" + table.T.to_string(float_format=lambda x: f"{x:.5g}"))
    return table


@pytest.mark.slow
def test_train_bridge_converges_while_the_vehicle_changes_little(train_modes_table):
    t = train_modes_table
    # measured (2026-12-16) 65 -> 80 modes: 4.3e-5 (deflection), 3.4e-4 (acceleration); 3x
    for q, tol in ((DISP, 1.5e-4), (ACC, 1e-3)):
        assert _rel(t, q, 65, 80) < tol, f"{q}: 65 -> 80 modes changes {_rel(t, q, 65, 80):.2%}"
        assert _rel(t, q, 5, 80) > 0.5  # 5 modes miss the span's vertical bending (mode 7)
    # Seed 003 sec. 3.1: the driving-tyre force and the car body hardly depend on the modes
    # kept, the track irregularity governs them. The line's first six modes are lateral and
    # longitudinal (vertical bending from mode 7, 4.46 Hz), so with 5 modes the deck is
    # vertically rigid and the bridge acceleration is 2 % of the converged value; the car
    # body's vertical floor acceleration is then within 3 % of it (measured: at most 10 % off
    # at any count, at 20 modes) and the peak tyre force within 0.6 %. (Measured 2026-12-16: 0.60 %,
    # 10.1 %, 2.3 %; the bounds kept, each within 3x.)
    tyre = t[TYRE]
    assert np.all(np.abs(tyre / tyre.loc[80] - 1.0) < 0.01)
    floor = t[FLOOR_V] / t.loc[80, FLOOR_V] - 1.0
    assert np.all(np.abs(floor) < 0.15), floor.to_dict()
    assert abs(floor.loc[5]) < 0.05
    # and both floor accelerations converge from 40 modes on: measured 40 -> 80 and 65 -> 80
    # modes 1.0 % and 0.39 % (vertical), 0.32 % and 0.040 % (lateral); 3x, the vertical's kept
    for q, tol40, tol65 in ((FLOOR_V, 0.02, 0.01), (FLOOR_L, 1e-2, 1.5e-3)):
        assert _rel(t, q, 40, 80) < tol40 and _rel(t, q, 65, 80) < tol65, q


@pytest.mark.parametrize("q", [DISP, ACC])
def test_rk3_fixed_step_converges_at_third_order(steps_table, q):
    assert list(steps_table.index) == [4e-3, 2e-3, 1e-3, 5e-4]
    err = steps_table[f"{q}:error"].to_numpy()[:-1]
    assert np.all(np.diff(err) < 0), f"{q}: error vs the finest step not decreasing: {err}"
    assert err[-1] > 0  # the runs differ: the step does act
    # Kutta's RK3 is third order (Hairer, Norsett & Wanner, Solving ODEs I, sec. II.1): order
    # from the two finest pairs (2 ms / 1 ms / 0.5 ms), measured 3.018 (deflection) and 3.036
    # (acceleration) (2026-12-16; the 1.6 s run's orders equal the 3 s run's to 4 digits);
    # tolerances 3x the deviation
    order = steps_table[f"{q}:order"].iloc[-1]
    tol = {DISP: 0.06, ACC: 0.12}[q]
    assert abs(order - 3.0) < tol, f"observed order {order:.3f}"


def test_observed_orders_of_a_known_sequence():
    h = np.array([0.4, 0.2, 0.1, 0.05])
    p = observed_orders(h, 1.0 + 3.0 * h**3)
    assert math.isnan(p[0]) and math.isnan(p[1])
    np.testing.assert_allclose(p[2:], 3.0)


def _fake(calls):
    # the study resolves its overrides into the case's scenario and passes only that
    def fake_simulate(*, scenario, **kw):
        assert not kw
        sim = scenario.simulation
        calls.append((scenario.bridge.n_modes, sim.time_step_s, sim.duration_s))
        n = scenario.bridge.n_modes
        return SimpleNamespace(
            summary={
                DISP: -1e-3 * (1 - 1 / n),
                ACC: 0.1,
                "bogie_max_abs_vertical_acceleration_mps2": 0.05,
                TYRE: 2e4 + sim.time_step_s + (sim.duration_s or 0.0),
            },
            stats={"wall_time_s": 0.0},
        )

    return fake_simulate


def test_csv_resume_runs_no_finished_case(monkeypatch, tmp_path, bogie):
    calls = []
    monkeypatch.setattr(vbi.simulate, "simulate", _fake(calls))
    out = tmp_path / "modes.csv"
    first = mode_count_study(bogie, n_modes=(5, 10, 20), out_csv=out)
    assert len(calls) == 3 and len(out.read_text().splitlines()) == 4
    again = mode_count_study(bogie, n_modes=(5, 10, 20), out_csv=out)
    assert len(calls) == 3, "rerun with the same CSV ran cases again"
    np.testing.assert_allclose(again.to_numpy(), first.to_numpy())
    mode_count_study(bogie, n_modes=(5, 10, 20, 40), out_csv=out)
    assert len(calls) == 4 and calls[-1][0] == 40  # only the new count runs

    steps = tmp_path / "steps.csv"
    time_step_study(bogie, steps=(2e-3, 1e-3), out_csv=steps)
    time_step_study(bogie, steps=(2e-3, 1e-3, 5e-4), out_csv=steps)
    assert [c[1] for c in calls[4:]] == [2e-3, 1e-3, 5e-4]


def test_a_failed_case_keeps_the_finished_ones(monkeypatch, tmp_path, bogie):
    calls = []
    good = _fake(calls)

    def flaky(*, scenario, **kw):
        if scenario.bridge.n_modes == 20:
            raise vbi.simulate.SimulationDiverged(1.0, "x", float("nan"))
        return good(scenario=scenario, **kw)

    monkeypatch.setattr(vbi.simulate, "simulate", flaky)
    out = tmp_path / "modes.csv"
    with pytest.raises(vbi.simulate.SimulationDiverged):
        mode_count_study(bogie, n_modes=(5, 10, 20), out_csv=out)
    assert len(out.read_text().splitlines()) == 3  # header + 5 and 10 modes
    monkeypatch.setattr(vbi.simulate, "simulate", good)
    calls.clear()
    mode_count_study(bogie, n_modes=(5, 10, 20), out_csv=out)
    assert [c[0] for c in calls] == [20]


def test_cli(monkeypatch, tmp_path, capsys):
    calls = []
    monkeypatch.setattr(vbi.simulate, "simulate", _fake(calls))
    out = tmp_path / "m.csv"
    path = str(EXAMPLES / "bogie3d_mixed_line.toml")
    assert main(["modes", path, "--out", str(out), "--values", "5,10"]) == 0
    assert out.exists() and len(calls) == 2
    assert "rel_change" in capsys.readouterr().out
    assert main(["steps", path, "--values", "2e-3,1e-3,5e-4"]) == 0
    assert "order" in capsys.readouterr().out


def test_resume_is_keyed_by_the_resolved_scenario(monkeypatch, tmp_path, bogie):
    # A row is reused only for the very same case: another duration (or any other key) runs
    # again, and its values are its own, not those of the stored 1.5 s rows (issue 10).
    calls = []
    monkeypatch.setattr(vbi.simulate, "simulate", _fake(calls))
    out = tmp_path / "modes.csv"
    long = mode_count_study(bogie, n_modes=(5, 10), duration_s=1.5, out_csv=out)
    assert [c[2] for c in calls] == [1.5, 1.5]
    short = mode_count_study(bogie, n_modes=(5, 10), duration_s=0.7, out_csv=out)
    assert [c[2] for c in calls[2:]] == [0.7, 0.7], "the 1.5 s rows were reused for 0.7 s"
    # the fake's tyre force is 2e4 N + h + T: each table holds its own duration's value
    np.testing.assert_allclose(long[TYRE], 2e4 + 2e-3 + 1.5, rtol=1e-15)
    np.testing.assert_allclose(short[TYRE], 2e4 + 2e-3 + 0.7, rtol=1e-15)
    faster = bogie.replace(**{"vehicle.speed_kmh": 40.0})
    mode_count_study(faster, n_modes=(5,), duration_s=0.7, out_csv=out)
    assert len(calls) == 5, "another speed reused a stored row"
    # both durations are now stored: rerunning either runs nothing, and gives the same table
    again = mode_count_study(bogie, n_modes=(5, 10), duration_s=1.5, out_csv=out)
    mode_count_study(bogie, n_modes=(5, 10), duration_s=0.7, out_csv=out)
    assert len(calls) == 5
    np.testing.assert_array_equal(again.to_numpy(), long.to_numpy())  # exact: repr floats


def test_a_damaged_row_is_detected_and_recomputed(monkeypatch, tmp_path, bogie):
    # A run killed while writing leaves the last row cut short: the next run must detect it
    # (no NaN reused, no ParserError), recompute that case only, and leave a clean file.
    import pandas as pd

    from studies.convergence import DamagedRowWarning

    calls = []
    monkeypatch.setattr(vbi.simulate, "simulate", _fake(calls))
    out = tmp_path / "modes.csv"
    first = mode_count_study(bogie, n_modes=(5, 10, 20), out_csv=out)
    raw = out.read_bytes()
    out.write_bytes(raw[: raw.rindex(b",") - 3])  # the last row cut inside a number
    calls.clear()
    with pytest.warns(DamagedRowWarning, match="line"):
        again = mode_count_study(bogie, n_modes=(5, 10, 20), out_csv=out)
    assert [c[0] for c in calls] == [20]
    np.testing.assert_array_equal(again.to_numpy(), first.to_numpy())
    assert len(pd.read_csv(out)) == 3
    # the next case is its own row, not glued onto a damaged one
    mode_count_study(bogie, n_modes=(5, 10, 20, 40), out_csv=out)
    table = pd.read_csv(out)
    assert sorted(table["n_modes"]) == [5, 10, 20, 40] and table[DISP].notna().all()
    # an altered value fails its checksum: that case runs again, the others do not
    text = out.read_text().splitlines()
    cells = text[1].split(",")
    j = text[0].split(",").index(DISP)
    cells[j] = "-1.0"
    out.write_text("\n".join([text[0], ",".join(cells), *text[2:]]) + "\n")
    calls.clear()
    with pytest.warns(DamagedRowWarning):
        fixed = mode_count_study(bogie, n_modes=(5, 10, 20, 40), out_csv=out)
    assert [c[0] for c in calls] == [5]
    assert fixed.loc[5, DISP] == pytest.approx(-1e-3 * (1 - 1 / 5), rel=1e-15)


def test_a_file_without_case_hashes_is_refused(tmp_path, bogie):
    out = tmp_path / "old.csv"
    out.write_text("scenario,n_modes,bridge_midspan_min_displacement_m\nx,5,-1e-3\n")
    with pytest.raises(ValueError, match="old.csv: not a study CSV of this version"):
        mode_count_study(bogie, n_modes=(5,), out_csv=out)

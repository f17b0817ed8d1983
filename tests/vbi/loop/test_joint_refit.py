"""The joint refit of the loop's accepted effects (issue 20): several effects fitted together
(vbi.loop.fit.joint_candidate), and the spread table's bounded grid that makes a fit's
finite-difference step from a point load affordable."""

from __future__ import annotations

import numpy as np
import pytest

from bridges.modal_model import (
    SPREAD_TABLE_MIN_SPACING_M,
    SineModeShapes,
    spread_shapes,
    spread_table,
)
from vbi.loop.driver import run_loop
from vbi.loop.effects import Candidate, Parameter, layout
from vbi.loop.fit import effect_vector, joint_candidate
from vbi.loop.synthetic import (
    STRAIN_CHANNELS,
    moving_force_scenario,
    shifted_moving_force_dataset,
    strain_line_scenario,
)
from vbi.scenario import scenario_from_dict
from vbi.track.load_spread import winkler_sine_shapes, winkler_spread


def _factor(name: str, per_passage: bool = False) -> Candidate:
    """A candidate that scales the declared axle loads (as the catalogue's axle loads do)."""
    return Candidate(
        "axle_loads",
        name,
        (Parameter("factor", 0.5, 2.0, 1.0, null=1.0, per_passage=per_passage),),
        lambda v, sc: {"vehicle.loads_N": [v["factor"] * f for f in sc.vehicle.loads_N]},
    )


def test_a_joint_candidate_applies_its_effects_in_order_on_what_the_earlier_ones_made():
    sc = scenario_from_dict(moving_force_scenario())
    spread = Candidate(
        "load_spread", "", (Parameter("length_m", 0.0, 2.0, 0.0, null=0.0),),
        lambda v, sc: {"track.load_spread_m": v["length_m"]},
    )  # fmt: skip
    joint = joint_candidate([_factor("a"), spread, _factor("b", per_passage=True)])
    # the layouts one after the other: a (shared), the spread, b per passage (3 passages)
    ent = layout(joint, 3)
    assert [(p.name, own) for p, own in ent] == [
        ("0:factor", None), ("1:length_m", None), ("2:factor", 0), ("2:factor", 1),
        ("2:factor", 2),
    ]  # fmt: skip
    ov = joint.overrides({"0:factor": 1.25, "1:length_m": 0.8, "2:factor": 1.1}, sc)
    # the second factor scales what the first left: 1.25 x 1.1 of the declared loads (exact)
    declared = np.array(sc.vehicle.loads_N)
    assert np.array(ov["vehicle.loads_N"]) == pytest.approx(1.375 * declared, rel=1e-15)
    assert ov["track.load_spread_m"] == 0.8
    # the report's parameters back to the fit vector
    params = {"factor": {"p1": 0.9, "p2": 1.2, "p3": 1.3}}
    x = effect_vector(_factor("b", per_passage=True), params, ["p1", "p2", "p3"])
    assert x.tolist() == [0.9, 1.2, 1.3]


def test_a_spread_far_shorter_than_a_millimetre_is_tabulated_on_a_bounded_grid():
    # a fit's finite-difference step from the point load (1e-4 m) asked for 2e6 grid points
    # (2.9 GB per worker, 30 s per run on Lerelva's 25 m line); the grid's spacing is now at
    # least a millimetre, and the table still gives the closed-form spread shapes
    # (vbi.track.load_spread.winkler_sine_shapes) between the grid points, 2 mm and more from
    # the supports' kinks, to round-off of the unit peak
    spans = np.repeat([0.0, 4.17], 6)
    lengths = np.full(12, 4.17)
    k = np.tile(np.arange(1, 7) * np.pi / 4.17, 2)
    shapes = SineModeShapes(spans, lengths, k)
    spread = winkler_spread(1e-4)
    table = spread_shapes(shapes, spread, 8.34)
    grid = table.s_m
    assert np.diff(grid).min() > 0.999 * SPREAD_TABLE_MIN_SPACING_M  # n rounded up
    assert grid.size < 8.34 / SPREAD_TABLE_MIN_SPACING_M + 100
    rng = np.random.default_rng(1)
    s = rng.uniform(0.0, 8.34, 4000)
    s = s[np.min(np.abs(s[:, None] - np.array([0.0, 4.17, 8.34])), axis=1) > 2e-3]
    exact, _ = winkler_sine_shapes(s, spans, lengths, k, 1e-4)
    got, _ = table.evaluate(s)
    err = np.max(np.abs(got - exact))
    assert err < 5e-12  # measured 1.1e-12


def test_spread_tables_are_kept_per_process_by_their_inputs():
    # the passages of one bridge share their spread tables (the same shapes rebuilt per run):
    # equal inputs give the kept table, bit for bit the one computed afresh; another kernel
    # length or other shapes another
    def shapes(k):
        return SineModeShapes(np.zeros(3), np.full(3, 4.17), np.arange(1, 4) * np.pi / k)

    a = spread_shapes(shapes(4.17), winkler_spread(0.9), 4.17)
    assert spread_shapes(shapes(4.17), winkler_spread(0.9), 4.17) is a
    fresh = spread_table(shapes(4.17), winkler_spread(0.9), 4.17)
    assert np.array_equal(a.values, fresh.values) and np.array_equal(a.slopes, fresh.slopes)
    assert spread_shapes(shapes(4.17), winkler_spread(0.8), 4.17) is not a
    assert spread_shapes(shapes(4.0), winkler_spread(0.9), 4.17) is not a


@pytest.mark.slow
def test_the_joint_refit_recovers_two_interacting_effects_the_greedy_sequence_biases(tmp_path):
    # declared: three independent simply supported 6 m spans, gauges in the middle one; the
    # records: the spans joined across the supports (continuity fixity 0.5) and the axle loads
    # spread by the rail (Winkler, 0.8 m), windows shifted +0.06 and -0.04 s, noise 1e-6.
    # Both effects lower the peak moment under an axle: the continuity, fitted first with the
    # point loads declared, takes some of the spread's part, and the greedy sequence holds it
    # there. Measured (2026-12-23, exponential_rk4 on both sides): greedy fixity 0.50559
    # (+1.1 %; its uncertainty 0.0055 from the first round, with the spread not yet in the
    # model; 20 times the joint fit's 2.8e-4), spread 0.80417 m, e_all 1.033 -> 0.00736,
    # above the clean-data level 0.00547; with the joint refit fixity 0.49976 (-0.05 %),
    # spread 0.80385 m (+0.5 %), the refit's e_all 0.00747 -> 0.00201, e_all after 0.00156,
    # within the clean-data level; 76 and 90 simulations (57 and 47 s with one worker at a
    # load of 6-7; the test 71 s with two)
    sc = strain_line_scenario()
    sc["simulation"]["integrator"] = "exponential_rk4"  # the exact moving-force route
    truth = {
        "bridge.kind": "span_line",
        "bridge.continuity_fixity": [0.5],
        "track.load_spread_m": 0.8,
    }
    root = shifted_moving_force_dataset(
        tmp_path / "J", (0.06, -0.04), speeds_kmh=(72.0, 60.0), seed=5, truth=truth,
        scenario=sc, channels=STRAIN_CHANNELS,
    )  # fmt: skip
    greedy = run_loop(root, workers=2, max_effects=2, joint_refit=False)
    joint = run_loop(root, workers=2, max_effects=2)
    for rep in (greedy, joint):
        assert [e.candidate.label for e in rep.effects] == ["supports[continuity]", "load_spread[]"]
    g_fix = greedy.effects[0].parameters["fixity"]
    j_fix = joint.effects[0].parameters["fixity"]
    j_len = joint.effects[1].parameters["length_m"]
    refit = joint.effects[1].refit
    # the greedy bias: above 0.5 % and outside 5 times the joint fit's uncertainty
    assert g_fix - 0.5 > max(0.0025, 5 * refit["effects"][0]["uncertainty"]["fixity"])
    assert greedy.error_after["all"] > greedy.clean_error
    # the joint refit: both within the 10 %, the fixity's bias cut to a fifth at most
    assert j_fix == pytest.approx(0.5, rel=0.10)
    assert j_len == pytest.approx(0.8, rel=0.10)
    assert abs(j_fix - 0.5) < 0.2 * (g_fix - 0.5)
    assert refit["effects"][0]["before"]["fixity"] == pytest.approx(g_fix, rel=1e-6)
    assert refit["effects"][0]["after"]["fixity"] == pytest.approx(j_fix, rel=1e-12)
    assert refit["e_all"]["after"] < 0.5 * refit["e_all"]["before"]
    assert joint.error_after["all"] < joint.clean_error


def test_a_simulation_in_the_loops_own_process_runs_with_one_blas_thread(tmp_path, monkeypatch):
    # the workers of the pool have one BLAS thread (vbi.worker_threads); a batch of one job, or
    # every job with one worker, runs in the loop's own process, with one thread as well
    # (OpenBLAS's spinning threads beside other processes: a 480-DOF eigen-problem of
    # Lerelva's span line took 11.5 s with two threads at a load of 7, 0.19 s with one)
    import vbi.loop.passages as passages
    from vbi.loop.dataset import load_dataset
    from vbi.scenario import load_scenario
    from vbi.worker_threads import blas_threads

    seen = []
    monkeypatch.setattr(
        passages, "_simulate_columns", lambda s, cols: seen.append(blas_threads()) or None
    )
    fast = moving_force_scenario()
    fast["simulation"].update(integrator="exponential_rk4", duration_s=0.6)
    root = shifted_moving_force_dataset(
        tmp_path / "ds", (0.0, 0.0), speeds_kmh=(60.0, 72.0), scenario=fast
    )
    ds = load_dataset(root)
    sim = passages.PassageSimulator(load_scenario(ds.scenario), ds, workers=1)
    sim.run([passages.Job(0), passages.Job(1)])
    assert seen == [1, 1]


@pytest.mark.parametrize(("flag", "expected"), [((), True), (("--no-joint-refit",), False)])
def test_vbi_loop_passes_the_joint_refit_choice_to_the_loop(tmp_path, monkeypatch, flag, expected):
    # the CLI's --no-joint-refit reaches run_loop(joint_refit=False); the default is the joint
    # refit. The loop itself is replaced: what is checked is the command's wiring
    import vbi.loop.driver as driver
    from vbi.cli import main

    seen = {}

    def fake_run_loop(dataset, **kwargs):
        seen.update(kwargs)
        raise ValueError("stopped by the test")

    monkeypatch.setattr(driver, "run_loop", fake_run_loop)
    root = tmp_path / "ds"
    root.mkdir()
    (root / "scenario.toml").write_text("")  # the default scenario
    (root / "dataset.toml").write_text(
        '[dataset]\nname = "w"\nscenario = "scenario.toml"\n[[channel]]\nname = "uz"\n'
        'model = "bridge_span1_midspan_displacement_m"\n[[passage]]\nfile = "p0.csv"\n'
    )
    (root / "p0.csv").write_text("time_s,uz\n" + "".join(f"{k / 100},0\n" for k in range(20)))
    code = main(["loop", str(root), "--out", str(tmp_path / "out"), *flag])
    assert code == 1  # the test's ValueError, reported as a one-line error
    assert seen["joint_refit"] is expected

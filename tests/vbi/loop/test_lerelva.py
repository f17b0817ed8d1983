"""The loop on real measurements (issue 20): the Lerelva stringer strain records.

Three passages of an NSB class 92 unit over the first 4.17 m floor panel of a 1921 truss,
three bottom-flange gauges at 1024 Hz (``../shared/datasets/lerelva_stringer``, its README).
The dataset is read as shipped (a read-only folder), with the settings its README asks for
given beside it: the arrival time is known to +-0.1 s (``time_shift_max_s = 0.3``) and the
quiet record gives the noise; the declared model runs on the fast numerics (18 modes with the
static correction, the exact moving-force route: the peak strain of 120 modes alone is 1.7 %
short of the corrected one).

What the data show and the model must say (the README's observations): the gauges read peaks
s1 > s2 > s3 and negative dips while the axles are in the adjacent panel, which six independent
simply supported panels cannot produce; a strain gauge's calibration (5 %) cannot explain a
gauge a quarter low. The loop adds the rail's load spread and then the continuity over the
cross-beams and the car loads per passage, each fitted together with the ones before (the
joint refit). The target of the issue, half the declared error on passages the fit did not see,
is not reached (strict xfail below, with the numbers), nor by a separate model of the whole
beam family (test_lerelva_beam_bound.py).

Measured (2026-12-24, three effects): the loop alone 420 s with two workers at a load of 3-4
(525 simulations). Before (2026-12-23, two effects): the module's loop 178 s with two workers
starting at a load of 1.7 (3 passed, 1 xfailed in 182 s; 437 s at a load of 7);
benchmarks/bench_loop.py --parts lerelva 279 simulations in 404 s with one worker at a load of
5-6, largest process 2.7 GB (before the spread table's bounded grid, the spread's screening
starts and one BLAS thread in the loop's own process: continuity only, 192 simulations in 400 s
with two workers at a load of 3-7, 268 s of them in two batches of a 1e-4 m spread's finite
difference, largest process 10.6 GB).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from vbi.loop.dataset import load_dataset
from vbi.loop.driver import run_loop

# beside the checkout (../shared), else the workplace's copy
DATASET = next(
    (
        root / "shared" / "datasets" / "lerelva_stringer"
        for root in (Path(__file__).resolve().parents[4], Path("/work"))
        if (root / "shared" / "datasets" / "lerelva_stringer").is_dir()
    ),
    Path("../shared/datasets/lerelva_stringer"),
)
FAST = {
    "simulation.integrator": "exponential_rk4",
    "bridge.n_modes": 18,
    "bridge.static_correction": True,
}

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(not DATASET.is_dir(), reason=f"real dataset not found at {DATASET}"),
]


@pytest.fixture(scope="module")
def report():
    ds = load_dataset(
        DATASET,
        settings={
            "time_shift_max_s": 0.3,
            "noise_record": str(DATASET / "no_train_record.csv"),
        },
    )
    # three effects: the car loads per passage come third, refitted with the spread and the
    # continuity (with two, 0.52-0.74 of the declared error was left on left-out passages)
    return run_loop(ds, workers=2, scenario_overrides=FAST, max_effects=3)


def test_the_loop_reads_registers_and_reports_the_real_records(report, tmp_path):
    from vbi.loop.report import write_report

    # the declared model against the records, in the time form after registration: measured
    # e_all 0.3606 (s1 0.291, s2 0.234, s3 0.501); deterministic given the records, 1 %
    assert report.error_before["all"] == pytest.approx(0.3606, rel=0.01)
    assert report.error_before["s3_strain"] > report.error_before["s1_strain"]
    # the starts of dataset.toml came from a first fit: the registered shifts are a few ms
    # (measured +14.2, -12.5, -15.6 ms with the three effects), far inside 0.3 s
    assert all(abs(s) < 0.02 for s in report.time_shift_s.values()), report.time_shift_s
    # the noise from the quiet record, through the 20 Hz low-pass: below a micro-strain
    assert all(0 < v < 1.5e-6 for v in report.dataset.noise_rms.values())
    files = write_report(report, tmp_path)
    assert (tmp_path / "report.md").is_file() and "findings" in files


def test_no_gauge_calibration_explains_the_structure(report):
    # a foil gauge's gain is known to 5 %: s3's 26 % deficit is left to the structure. What the
    # loop adds is the spread of the axle loads by the rail over the sleepers (0.952 m), the
    # rotational continuity over the cross-beams (0.130 with the spread refitted to 0.915 m:
    # the README's negative dips while axles are in the adjacent panel) and the car loads per
    # passage, all three refitted together: spread 1.338 m (a Winkler length (4 EI_rail /
    # k)^(1/4) of a rail on timber sleepers on a flexible stringer: about 0.7-1.4 m), fixity
    # 0.358, load factors 1.314, 1.462, 1.258 (train3, train4, train6: a common 1.34 that a
    # heavier train or a stringer 0.75 times as stiff as declared gives alike, quasi-static
    # strain cannot tell them apart, and +-7 % between passages). e_all 0.3606 -> 0.2003
    # (s1 0.291 -> 0.222, s2 0.234 -> 0.188, s3 0.501 -> 0.190); the rest is unexplained
    labels = [e.candidate.label for e in report.effects]
    assert not any(lab.startswith("sensor") for lab in labels), labels
    assert report.verdict == "unexplained"
    assert labels == ["load_spread[]", "supports[continuity]", "axle_loads[passage]"]
    length = report.effects[0].parameters["length_m"]
    assert 1.0 < length < 1.6  # measured 1.338
    fixity = report.effects[1].parameters["fixity"]
    assert 0.25 < fixity < 0.5  # measured 0.358
    factors = report.effects[2].parameters["factor"]
    assert all(1.1 < f < 1.6 for f in factors.values()), factors  # measured 1.26-1.46
    refit = report.effects[2].refit
    assert refit["effects"][0]["after"]["length_m"] == pytest.approx(length, rel=1e-12)
    assert refit["e_all"]["after"] <= refit["e_all"]["before"]  # measured 0.2426 -> 0.2063
    assert report.error_after["all"] < 0.6 * report.error_before["all"]  # measured 0.556


def test_the_three_gauges_weigh_the_train_at_three_times_its_loads(report):
    # the time integral of s1 - (s2 + s3) / 2 over a passage is (-z/EI)(1 m)(1 m)/2 sum P / v
    # for ANY beam, supports, load spread or deck dynamics (vbi.loop.character): the records
    # give 2.9-3.4 times the model's (measured by the lead's separate quasi-static model of
    # the panel: 2.86, 3.43, 2.99 for train3, train4, train6), far beyond what a unit's loads
    # can vary (the thesis's unit masses 85-106 t against 96.3 t). No parameter of the
    # declared family can move it: the mid-panel gauge does not see the beam's bending as the
    # outer two do, and the loop's verdict stays "unexplained"
    # measured against the updated model 2.172, 2.346, 2.378: times its load factors 2.855,
    # 3.429, 2.991 of the declared loads, the separate model's to 0.1 %
    ratios = {p: ch["bending"][0]["weighing_ratio"] for p, ch in report.character.items()}
    assert set(ratios) == {p.name for p in report.dataset.passages}
    factors = report.effects[2].parameters["factor"]
    declared = {p: r * factors[p] for p, r in ratios.items()}
    expected = {"train3": 2.86, "train4": 3.43, "train6": 2.99}  # the separate model
    assert declared == pytest.approx(expected, rel=0.01), declared


def test_both_hold_outs_per_passage_and_channel(report):
    held = report.held_out()
    names = [p.name for p in report.dataset.passages]
    channels = report.dataset.channel_names
    # leave one channel out: the shift fitted on the other two gauges, per passage and gauge
    assert set(held["time_shift"]) == set(names)
    for p in names:
        assert set(held["time_shift"][p]) == set(channels)
    # leave one passage out: the spread and the fixity refitted together with the car loads
    # on every two-passage subset (measured 1.355, 1.332, 1.326 m and 0.362, 0.355, 0.356
    # without train3, train4, train6; with two effects they moved more: 0.86-0.97 m and
    # 0.10-0.16) and the left-out passage's error, the declared model's beside it
    subsets = held["effects"][-1]["without_each_passage"]
    assert set(subsets) == set(names)
    for key, full, tol in (
        ("0:length_m", report.effects[0].parameters["length_m"], 0.05),
        ("1:fixity", report.effects[1].parameters["fixity"], 0.015),
    ):
        fits = [subsets[p]["parameters"][key] for p in names]
        assert max(abs(f - full) for f in fits) < tol, (key, fits)
    for p in names:
        assert set(subsets[p]["error"]) == set(channels)
        assert all("declared" in e for e in subsets[p]["error"].values())


@pytest.mark.xfail(
    strict=True,
    reason="issue 20's target, half the declared model's error on passages the fit did not "
    "see, is not reached: the spread, the continuity and the car loads fitted together without "
    "each passage leave 0.346, 0.346 and 0.275 of its declared sum of e_c^2 (train3, train4, "
    "train6; 0.25 is the target). A separate model of the whole beam family "
    "(test_lerelva_beam_bound.py: also cross-beam springs and the approach span's continuity) "
    "reaches 0.297, 0.327 and 0.254: no beam halves it; only s1 reading 1.33-1.35 times its "
    "bending would (0.15-0.20), a gain beyond a foil gauge's calibration. The three gauges "
    "weigh the train at 2.9-3.4 times its declared loads while the fitted loads are 1.26-1.46 "
    "times: the mid-panel gauge does not see the beam's bending as the outer two do",
)
def test_the_error_on_left_out_passages_is_halved(report):
    subsets = report.held_out()["effects"][-1]["without_each_passage"]
    for p, entry in subsets.items():
        errs = entry["error"]
        before = sum(e["declared"] ** 2 for e in errs.values())
        after = sum(e["with"] ** 2 for e in errs.values())
        assert after <= 0.25 * before, (p, before, after)

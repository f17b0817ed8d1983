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
cross-beams, fitted together with the spread (the joint refit). The target of the issue, half
the declared error on passages the fit did not see, is not reached (strict xfail below, with
the numbers).

Measured (2026-12-23): the module's loop 178 s with two workers starting at a load of 1.7
(3 passed, 1 xfailed in 182 s; 437 s at a load of 7); benchmarks/bench_loop.py --parts lerelva
279 simulations in 404 s with one worker at a load of 5-6, largest process 2.7 GB (before the
spread table's bounded grid, the spread's screening starts and one BLAS thread in the loop's
own process: continuity only, 192 simulations in 400 s with two workers at a load of 3-7,
268 s of them in two batches of a 1e-4 m spread's finite difference, largest process 10.6 GB).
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
    return run_loop(ds, workers=2, scenario_overrides=FAST)


def test_the_loop_reads_registers_and_reports_the_real_records(report, tmp_path):
    from vbi.loop.report import write_report

    # the declared model against the records, in the time form after registration: measured
    # e_all 0.3606 (s1 0.291, s2 0.234, s3 0.501); deterministic given the records, 1 %
    assert report.error_before["all"] == pytest.approx(0.3606, rel=0.01)
    assert report.error_before["s3_strain"] > report.error_before["s1_strain"]
    # the starts of dataset.toml came from a first fit: the registered shifts are a few ms
    # (measured +8.1, -7.0, -8.9 ms with the spread and the continuity), far inside 0.3 s
    assert all(abs(s) < 0.02 for s in report.time_shift_s.values()), report.time_shift_s
    # the noise from the quiet record, through the 20 Hz low-pass: below a micro-strain
    assert all(0 < v < 1.5e-6 for v in report.dataset.noise_rms.values())
    files = write_report(report, tmp_path)
    assert (tmp_path / "report.md").is_file() and "findings" in files


def test_no_gauge_calibration_explains_the_structure(report):
    # a foil gauge's gain is known to 5 %: s3's 26 % deficit is left to the structure. What the
    # loop adds is the spread of the axle loads by the rail over the sleepers (a Winkler
    # length of 0.915 m: (4 EI_rail / k)^(1/4) of a rail on timber sleepers is 0.7-1.0 m) and
    # the rotational continuity over the cross-beams (fixity 0.130, refitted with the spread
    # from 0.952 m and 0.129: the README's negative dips while axles are in the adjacent
    # panel); e_all 0.3606 -> 0.2657, and the rest is unexplained
    labels = [e.candidate.label for e in report.effects]
    assert not any(lab.startswith("sensor") for lab in labels), labels
    assert report.verdict == "unexplained"
    assert labels == ["load_spread[]", "supports[continuity]"]
    length = report.effects[0].parameters["length_m"]
    assert 0.6 < length < 1.2  # measured 0.915
    fixity = report.effects[1].parameters["fixity"]
    assert 0.05 < fixity < 0.4  # measured 0.130
    refit = report.effects[1].refit
    assert refit["effects"][0]["after"]["length_m"] == pytest.approx(length, rel=1e-12)
    assert refit["e_all"]["after"] <= refit["e_all"]["before"]  # measured 0.2678 -> 0.2676
    assert report.error_after["all"] < 0.8 * report.error_before["all"]  # measured 0.737


def test_the_three_gauges_weigh_the_train_at_three_times_its_loads(report):
    # the time integral of s1 - (s2 + s3) / 2 over a passage is (-z/EI)(1 m)(1 m)/2 sum P / v
    # for ANY beam, supports, load spread or deck dynamics (vbi.loop.character): the records
    # give 2.9-3.4 times the model's (measured by the lead's separate quasi-static model of
    # the panel: 2.86, 3.43, 2.99 for train3, train4, train6), far beyond what a unit's loads
    # can vary (the thesis's unit masses 85-106 t against 96.3 t). No parameter of the
    # declared family can move it: the mid-panel gauge does not see the beam's bending as the
    # outer two do, and the loop's verdict stays "unexplained"
    ratios = {p: ch["bending"][0]["weighing_ratio"] for p, ch in report.character.items()}
    assert set(ratios) == {p.name for p in report.dataset.passages}
    assert all(2.5 < r < 4.0 for r in ratios.values()), ratios


def test_both_hold_outs_per_passage_and_channel(report):
    held = report.held_out()
    names = [p.name for p in report.dataset.passages]
    channels = report.dataset.channel_names
    # leave one channel out: the shift fitted on the other two gauges, per passage and gauge
    assert set(held["time_shift"]) == set(names)
    for p in names:
        assert set(held["time_shift"][p]) == set(channels)
    # leave one passage out: the spread and the fixity refitted together on every two-passage
    # subset (measured 0.909, 0.973, 0.856 m and 0.128, 0.156, 0.101 without train3, train4,
    # train6) and the left-out passage's error, the declared model's beside it
    subsets = held["effects"][1]["without_each_passage"]
    assert set(subsets) == set(names)
    for key, full, tol in (
        ("0:length_m", report.effects[0].parameters["length_m"], 0.15),
        ("1:fixity", report.effects[1].parameters["fixity"], 0.08),
    ):
        fits = [subsets[p]["parameters"][key] for p in names]
        assert max(abs(f - full) for f in fits) < tol, (key, fits)
    for p in names:
        assert set(subsets[p]["error"]) == set(channels)
        assert all("declared" in e for e in subsets[p]["error"].values())


@pytest.mark.xfail(
    strict=True,
    reason="issue 20's target, half the declared model's error on passages the fit did not "
    "see, is not reached: the spread and the continuity fitted together without each passage "
    "leave 0.52, 0.74 and 0.45 of its declared sum of e_c^2 (train3, train4, train6; 0.25 is "
    "the target): s3's and s2's errors fall, s1's does not (the mid-panel gauge reads 15-35 % "
    "above any beam of the declared family that fits the outer two)",
)
def test_the_error_on_left_out_passages_is_halved(report):
    subsets = report.held_out()["effects"][-1]["without_each_passage"]
    for p, entry in subsets.items():
        errs = entry["error"]
        before = sum(e["declared"] ** 2 for e in errs.values())
        after = sum(e["with"] ** 2 for e in errs.values())
        assert after <= 0.25 * before, (p, before, after)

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
gauge a quarter low. The target of the issue, half the declared error on passages the fit did
not see, is not reached (strict xfail below, with the numbers).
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
    # (measured +3.6, -4.6, -7.2 ms with the continuity added), far inside the 0.3 s bound
    assert all(abs(s) < 0.02 for s in report.time_shift_s.values()), report.time_shift_s
    # the noise from the quiet record, through the 20 Hz low-pass: below a micro-strain
    assert all(0 < v < 1.5e-6 for v in report.dataset.noise_rms.values())
    files = write_report(report, tmp_path)
    assert (tmp_path / "report.md").is_file() and "findings" in files


def test_no_gauge_calibration_explains_the_structure(report):
    # a foil gauge's gain is known to 5 %: s3's 26 % deficit is left to the structure. What the
    # loop adds is the rotational continuity over the cross-beams (measured fixity 0.150; the
    # README's negative dips while axles are in the adjacent panel), and the rest is unexplained
    labels = [e.candidate.label for e in report.effects]
    assert not any(lab.startswith("sensor") for lab in labels), labels
    assert report.verdict == "unexplained"
    assert labels[0] == "supports[continuity]"
    fixity = report.effects[0].parameters["fixity"]
    assert 0.05 < fixity < 0.4  # measured 0.150
    assert report.error_after["all"] < report.error_before["all"]


def test_both_hold_outs_per_passage_and_channel(report):
    held = report.held_out()
    names = [p.name for p in report.dataset.passages]
    channels = report.dataset.channel_names
    # leave one channel out: the shift fitted on the other two gauges, per passage and gauge
    assert set(held["time_shift"]) == set(names)
    for p in names:
        assert set(held["time_shift"][p]) == set(channels)
    # leave one passage out: the shared fixity refitted on every two-passage subset (measured
    # 0.151, 0.177, 0.117 without train3, train4, train6) and the left-out passage's error
    subsets = held["effects"][0]["without_each_passage"]
    assert set(subsets) == set(names)
    fits = [subsets[p]["parameters"]["fixity"] for p in names]
    full = report.effects[0].parameters["fixity"]
    assert max(abs(f - full) for f in fits) < 0.08, fits
    for p in names:
        assert set(subsets[p]["error"]) == set(channels)


@pytest.mark.xfail(
    strict=True,
    reason="issue 20's target, half the declared model's error on passages the fit did not "
    "see, is not reached: the continuity cuts s3's error by a quarter and raises s1's (the "
    "mid-panel gauge reads 15-35 % above any beam of the declared family that fits the outer "
    "two); the best beam family of a separate quasi-static study (continuity 0.3, a 1.2 m "
    "Winkler spread, a common load factor 1.3) reaches 0.230 against the declared 0.341",
)
def test_the_error_on_left_out_passages_is_halved(report):
    subsets = report.held_out()["effects"][0]["without_each_passage"]
    for p, entry in subsets.items():
        errs = entry["error"]
        before = sum(e["without"] ** 2 for e in errs.values())
        after = sum(e["with"] ** 2 for e in errs.values())
        assert after <= 0.25 * before, (p, before, after)

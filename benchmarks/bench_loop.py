"""Benchmark of the measured-data loop (issue 15): wall time of one full loop and the number
of simulations it needed, on

- a three-passage linear-vehicle dataset (the synthetic half car of vbi.loop.synthetic with an
  out-of-round front wheel, order 3, 0.5 mm; target: under 3 minutes on 2 cores);
- the same half car with only the profile's PSD declared (the Whittle form: three profile draws
  per model evaluation) and the irregularity 1.6 times the declared level (issue 21; target:
  under 9 minutes on 2 cores, three times the known-profile one);
- the independently written half car of tests/vbi/loop/independent_half_car.py (its own
  equations, profile generator and effects; three passages at 12, 15, 18 m/s, 200 Hz, four
  channels; issue 21) with only the profile's PSD declared and the irregularity 1.6 times the
  declared level (part ``ihc_unknown``; target as ``unknown``: 9 minutes), and with the profile
  known and a 9.5 Hz car-body bending mode (part ``ihc_known``; target 3 minutes);
- a two-passage suspended monorail dataset (vbi.loop.synthetic.sms_dataset: the two-car train
  of seed 003 at 36 and 50 km/h over a 30 m girder, seven channels, with an out-of-round
  driving tyre of the lead bogie, order 3, 0.5 mm; target: under 30 minutes on 2 cores);
- the real records of ``../shared/datasets/lerelva_stringer`` (issue 20, part ``lerelva``: three
  passages of a two-car diesel unit, three strain gauges on a floor stringer, 1024 Hz) with the
  settings of its README and the fast model of benchmarks/bench_lerelva.py (18 modes, static
  correction, the exact moving-force route): the loop's wall time (target: under 10 minutes on
  2 cores) and simulations, as a ratio to a baseline measured in the same session (the
  declared model's three passages simulated one after the other in this process), and the
  static correction's cost against modes alone at equal accuracy (bench_lerelva's routes).

Prints the machine's cores, each dataset, the loop's verdict, the fitted amplitude against the
truth, the simulations, the wall time and the time per simulation.

    python benchmarks/bench_loop.py [--workers 2] [--parts linear,...,sms,lerelva]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from functools import partial
from pathlib import Path

from vbi.loop.driver import run_loop
from vbi.loop.synthetic import half_car_dataset, sms_dataset

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests" / "vbi" / "loop"))  # the independent half car


def _independent(folder: Path, *, effect: str, known: bool, **_kw) -> Path:
    """A dataset of the independent half car (tests/vbi/loop/independent_half_car.py)."""
    import independent_half_car as ihc

    return ihc.make_dataset(folder, effect=effect, profile_known=known, seed=5).folder


#: (wheel, make dataset, description, target wall time [s]) of each part
PARTS = {
    "linear": (
        "front",
        half_car_dataset,
        "half car, 3 passages (40, 50, 60 km/h), 4 channels",
        180.0,
    ),
    "unknown": (
        None,
        partial(half_car_dataset, unknown_profile=True),
        "half car, profile unknown (PSD only), 3 passages, 4 channels, irregularity x1.6",
        540.0,
    ),
    "ihc_unknown": (
        None,
        partial(_independent, effect="irregularity_level", known=False),
        "independent half car, profile unknown, 3 passages (12-18 m/s), irregularity x1.6",
        540.0,
    ),
    "ihc_known": (
        None,
        partial(_independent, effect="car_body_bending", known=True),
        "independent half car, profile known, 3 passages (12-18 m/s), body bending 9.5 Hz",
        180.0,
    ),
    "sms": (
        "car1_front_drive_rear_right",
        sms_dataset,
        "SMS train, 2 passages (36, 50 km/h), 7 channels",
        1800.0,
    ),
}


def bench(part: str, workers: int, tmp: Path) -> None:
    wheel, make, what, target = PARTS[part]
    truth = {
        "contact.wheel_out_of_round": [
            {"wheel": wheel, "order": 3, "amplitude_m": 5e-4, "phase_rad": 0.7}
        ]
    }
    if wheel is None:
        truth = {"irregularity.scale": 1.6}
    t0 = time.perf_counter()
    root = make(tmp / part, truth=truth, seed=1)
    t_make = time.perf_counter() - t0
    t1 = time.perf_counter()
    report = run_loop(root, workers=workers)
    wall = time.perf_counter() - t1
    print(f"[{part}] dataset: {what}; made in {t_make:.1f} s")
    labels = [e.candidate.label for e in report.effects]
    print(f"[{part}] verdict: {report.verdict}; effects: {labels}")
    if report.effects:
        a = report.effects[0].parameters.get("amplitude_m")
        if a is not None:
            print(f"[{part}] amplitude: {a:.4g} m (truth 5e-4, error {abs(a / 5e-4 - 1):.2%})")
        g = report.effects[0].parameters.get("factor")
        if g is not None and wheel is None:
            print(f"[{part}] level: {g:.4g} (truth 1.6, error {abs(g / 1.6 - 1):.2%})")
        f = report.effects[0].parameters.get("frequency_hz")
        if f is not None:
            z = report.effects[0].parameters.get("damping_ratio", float("nan"))
            print(f"[{part}] body bending: {f:.4g} Hz (truth 9.5), damping {z:.3g} (truth 0.02)")
    if report.resolution_db is not None:
        print(f"[{part}] stated resolution: {report.resolution_db[1]:.3g} dB of power")
    print(
        f"[{part}] error: {report.error_before['all']:.4g} -> {report.error_after['all']:.4g} "
        f"({1 - report.error_after['all'] / report.error_before['all']:.1%} lower)"
    )
    print(
        f"[{part}] simulations: {report.simulations}; loop wall time {wall:.1f} s "
        f"({wall / max(report.simulations, 1):.2f} s per simulation, all workers); "
        f"target {target:.0f} s: {'met' if wall < target else 'not met'}"
    )


def lerelva(workers: int) -> None:
    """The loop on the real Lerelva records (module docstring), with bench_lerelva's routes."""
    import bench_lerelva as bl

    if not bl.DATASET.is_dir():
        print(f"[lerelva] dataset not found at {bl.DATASET}: skipped")
        return
    bl.routes(bl.DATASET)
    ds = bl.load_dataset(bl.DATASET)
    scenario = bl.apply_overrides(bl.load_scenario(ds.scenario), bl.FAST)
    t0 = time.perf_counter()
    for p in ds.passages:
        bl.simulate(scenario=bl.apply_overrides(scenario, p.overrides))
    base = time.perf_counter() - t0
    print(f"[lerelva] baseline: the declared model's {len(ds.passages)} passages in {base:.2f} s")
    t1 = time.perf_counter()
    report = bl.loop(bl.DATASET, workers)
    wall = time.perf_counter() - t1
    print(
        f"[lerelva] loop: {wall:.0f} s wall = {wall / base:.0f} baselines; simulations "
        f"{report.simulations} = {report.simulations / len(ds.passages):.0f} passage sets "
        f"({wall / max(report.simulations, 1) * workers / (base / len(ds.passages)):.2f} "
        "baseline simulations of worker time each); target 600 s: "
        f"{'met' if wall < 600 else 'not met'}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument(
        "--parts",
        default="linear,unknown,ihc_unknown,ihc_known,sms",
        help="comma-separated: " + ", ".join([*PARTS, "lerelva"]),
    )
    args = parser.parse_args()
    parts = [p.strip() for p in args.parts.split(",") if p.strip()]
    unknown = [p for p in parts if p not in PARTS and p != "lerelva"]
    if unknown:
        raise SystemExit(f"--parts: unknown {unknown}; allowed {sorted([*PARTS, 'lerelva'])}")
    print(f"cores: {os.cpu_count()}, workers: {args.workers}")
    with tempfile.TemporaryDirectory() as tmp:
        for part in parts:
            if part == "lerelva":
                lerelva(args.workers)
                continue
            bench(part, args.workers, Path(tmp))


if __name__ == "__main__":
    main()

"""Benchmark of the real dataset (issue 20): the Lerelva stringer strain records
(``../shared/datasets/lerelva_stringer``), its simulation routes and the loop on it.

1. One passage (train3) of the declared model by three routes, CPU time as a ratio to the
   declared one (radau3 at the gauges' 1/1024 s, 120 modes, modes alone) and the peak and RMS
   strain error against a converged reference (the exact moving-force route with 600 modes and
   the static correction):

   - the declared route;
   - the exact route (``exponential_rk4``, :mod:`vbi.moving_force_route`), 120 modes alone;
   - the exact route with 18 modes and the static correction;
   - modes alone at the number that reaches the corrected run's peak error: what the static
     correction saves at equal accuracy.

2. ``vbi loop`` on the dataset as shipped, with the settings its README asks for (a 0.3 s
   arrival-time bound, the quiet record) and the fast model (18 modes, static correction,
   exact route): wall time (target: under 10 minutes on 2 cores), simulations, the verdict and
   the errors (in the fit, and per left-out passage).

    python benchmarks/bench_lerelva.py [--workers 2] [--parts routes,loop] [--dataset DIR]
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

from vbi.loop.dataset import load_dataset
from vbi.loop.driver import run_loop
from vbi.overrides import apply_overrides
from vbi.scenario import load_scenario
from vbi.simulate import simulate

# beside the checkout (../shared), else the workplace's copy (a worktree sits deeper)
DATASET = next(
    (
        root / "shared" / "datasets" / "lerelva_stringer"
        for root in (Path(__file__).resolve().parents[2], Path("/work"))
        if (root / "shared" / "datasets" / "lerelva_stringer").is_dir()
    ),
    Path(__file__).resolve().parents[2] / "shared" / "datasets" / "lerelva_stringer",
)
FAST = {
    "simulation.integrator": "exponential_rk4",
    "bridge.n_modes": 18,
    "bridge.static_correction": True,
}
COLUMNS = ["bridge_s1_strain", "bridge_s2_strain", "bridge_s3_strain"]


def _run(scenario, overrides: dict) -> tuple[np.ndarray, float]:
    sc = apply_overrides(scenario, overrides)
    t0 = time.process_time()
    data = simulate(scenario=sc).data
    return data[COLUMNS].to_numpy(), time.process_time() - t0


def _errors(y: np.ndarray, ref: np.ndarray) -> tuple[float, float]:
    peak = float(np.max(np.abs(y)) / np.max(np.abs(ref)) - 1.0)
    rms = float(np.sqrt(np.mean((y - ref) ** 2)) / np.sqrt(np.mean(ref**2)))
    return peak, rms


def routes(root: Path) -> None:
    ds = load_dataset(root)
    scenario = apply_overrides(load_scenario(ds.scenario), ds.passages[0].overrides)
    ref, t_ref = _run(scenario, {**FAST, "bridge.n_modes": 600})
    print(f"[routes] reference: exact route, 600 modes + static correction, {t_ref:.1f} s CPU")
    cases = {
        "declared: radau3 1/1024 s, 120 modes": {},
        "exact route, 120 modes": {"simulation.integrator": "exponential_rk4"},
        "exact route, 18 modes + static correction": FAST,
    }
    base = None
    for name, over in cases.items():
        y, cpu = _run(scenario, over)
        base = base or cpu
        peak, rms = _errors(y, ref)
        print(
            f"[routes] {name}: {cpu:.2f} s CPU (x{cpu / base:.3f} of the declared); peak "
            f"{peak:+.2%}, RMS error {rms:.2%}"
        )
        if "static" in name:
            target = abs(peak)
    for n in (120, 240, 480, 960):
        over = {"simulation.integrator": "exponential_rk4", "bridge.n_modes": n}
        y, cpu = _run(scenario, over)
        peak, rms = _errors(y, ref)
        print(
            f"[routes] exact route, {n} modes alone: {cpu:.2f} s CPU (x{cpu / base:.3f}); peak "
            f"{peak:+.2%}, RMS {rms:.2%}"
        )
        if abs(peak) <= target:
            print(f"[routes] modes alone reach the corrected peak error ({target:.2%}) at {n}")
            break
    else:
        print(f"[routes] modes alone do not reach the corrected peak error ({target:.2%})")


def loop(root: Path, workers: int):
    """The loop on the dataset (module docstring, part 2); returns its report."""
    ds = load_dataset(
        root,
        settings={
            "time_shift_max_s": 0.3,
            "noise_record": str((root / "no_train_record.csv").resolve()),
        },
    )
    t0 = time.perf_counter()
    # three effects, as tests/vbi/loop/test_lerelva.py: the car loads per passage come third
    report = run_loop(ds, workers=workers, scenario_overrides=FAST, log=print, max_effects=3)
    wall = time.perf_counter() - t0
    print(f"[loop] verdict: {report.verdict}; effects: {[e.parameters for e in report.effects]}")
    print(
        f"[loop] error: {report.error_before['all']:.4g} -> {report.error_after['all']:.4g}; "
        f"clean-data level {report.clean_error:.3g}"
    )
    for e in report.effects:
        if e.refit:
            print(f"[loop] joint refit at {e.candidate.label}: {e.refit}")
    for name, held in (
        report.held_out().get("effects", [{}])[-1].get("without_each_passage", {}).items()
    ):
        print(f"[loop] left out {name}: {held}")
    print(
        f"[loop] simulations: {report.simulations}; wall time {wall:.0f} s "
        f"({wall / max(report.simulations, 1):.2f} s per simulation); target 600 s: "
        f"{'met' if wall < 600 else 'not met'}"
    )
    return report


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--parts", default="routes,loop", help="comma-separated: routes, loop")
    parser.add_argument("--dataset", default=str(DATASET), help="the dataset folder")
    args = parser.parse_args()
    root = Path(args.dataset)
    print(f"cores: {os.cpu_count()}, workers: {args.workers}, dataset: {root}")
    parts = [p.strip() for p in args.parts.split(",") if p.strip()]
    if "routes" in parts:
        routes(root)
    if "loop" in parts:
        loop(root, args.workers)


if __name__ == "__main__":
    main()

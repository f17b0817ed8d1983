"""Benchmark of the sweep engine (issue 12): speed-up of a 16-case study on 2 workers against
serial, and the engine's overhead per case against calling simulate directly.

- Speed-up: the bundled moving_force beam with its 100 modes (radau3 at 1 ms) crossed at 36,
  45, 54 and 63 km/h (2.5 to 1.43 s simulated, about 2 to 4 s of wall time per case on an
  idle core) x 4 bridge damping ratios: 16 cases, long enough that the start of the workers
  does not dominate. The start-up alone (workers importing Drake, the cluster) is measured
  on 2 cases of 0.1 s. Serial, then a process pool of 2 workers (and a Dask LocalCluster of 2
  workers with ``--dask``), each into a fresh folder; the tables must be equal. Target: at
  least 1.8x on 2 cores.
- Overhead: 16 short cases (5 modes, 0.2 s simulated, about 0.1 s each) through the serial
  engine (resolve and check every case, hash, write the case files and the Parquet table)
  against :func:`vbi.simulate.simulate` called on the same scenarios in a loop.

Prints the cores, the wall times, the speed-up and the overhead per case.

    python benchmarks/bench_study.py [--dask]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import pandas as pd

from studies.sweep_cases import resolve_cases
from studies.sweep_run import run_study
from studies.sweep_spec import study_from_dict
from vbi.simulate import simulate

SPEED = {
    "scenario": "moving_force",
    "parameters": {
        "vehicle.speed_kmh": [36.0, 45.0, 54.0, 63.0],
        "bridge.damping_ratio": [0.0, 0.01, 0.02, 0.05],
    },
    "outputs": {
        "summary": [
            "bridge_midspan_min_displacement_m",
            "bridge_midspan_max_abs_acceleration_mps2",
        ]
    },
}
TINY = {
    "scenario": "moving_force",
    "set": {"bridge.n_modes": 5, "simulation.duration_s": 0.1},
    "parameters": {"vehicle.speed_kmh": [40.0, 50.0]},
    "outputs": {"summary": ["bridge_midspan_min_displacement_m"]},
}
SHORT = {
    "scenario": "moving_force",
    "set": {"bridge.n_modes": 5, "simulation.duration_s": 0.2},
    "parameters": {"vehicle.speed_kmh": [float(v) for v in range(36, 100, 4)]},
    "outputs": {"summary": ["bridge_midspan_min_displacement_m"]},
}


def _numeric(t: pd.DataFrame) -> pd.DataFrame:
    return t.drop(columns=["wall_time_s"])


def _timed(study, out: Path, **kw) -> tuple[float, pd.DataFrame]:
    t0 = time.perf_counter()
    table = run_study(study, out, quiet=True, **kw)
    return time.perf_counter() - t0, table


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--dask", action="store_true", help="also a Dask LocalCluster(2)")
    args = parser.parse_args()
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = os.cpu_count()
    print(f"cores: {os.cpu_count()} (usable by this process: {usable})")
    print("load average (1, 5, 15 min): {:.1f} {:.1f} {:.1f}".format(*os.getloadavg()))
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        study = study_from_dict(SPEED, source="speed")
        serial_s, serial = _timed(study, tmp / "serial")
        per_case = serial.wall_time_s.to_numpy()
        print(
            f"16 cases, serial: {serial_s:.1f} s (case {per_case.min():.1f} .. "
            f"{per_case.max():.1f} s)"
        )
        tiny = study_from_dict(TINY, source="tiny")
        start_p, _ = _timed(tiny, tmp / "tiny_proc", backend="processes", workers=2)
        print(f"start-up: process pool of 2 with 2 cases of 0.1 s: {start_p:.1f} s")
        if args.dask:
            start_d, _ = _timed(tiny, tmp / "tiny_dask", backend="dask", workers=2)
            print(f"start-up: Dask LocalCluster(2) with 2 cases of 0.1 s: {start_d:.1f} s")
        proc_s, proc = _timed(study, tmp / "proc", backend="processes", workers=2)
        assert _numeric(proc).equals(_numeric(serial)), "process pool table differs"
        print(
            f"16 cases, process pool of 2: {proc_s:.1f} s, speed-up {serial_s / proc_s:.2f}x "
            f"(target >= 1.8x: {'met' if serial_s / proc_s >= 1.8 else 'not met'}); mean "
            f"case {proc.wall_time_s.mean():.2f} s against {serial.wall_time_s.mean():.2f} s "
            "serial (a longer case: the cores are shared)"
        )
        if args.dask:
            dask_s, dask = _timed(study, tmp / "dask", backend="dask", workers=2)
            assert _numeric(dask).equals(_numeric(serial)), "Dask table differs"
            print(
                f"16 cases, Dask LocalCluster(2): {dask_s:.1f} s, speed-up "
                f"{serial_s / dask_s:.2f}x; mean case {dask.wall_time_s.mean():.2f} s"
            )

        short = study_from_dict(SHORT, source="short")
        scenarios = [c.scenario for c in resolve_cases(short)]
        simulate(scenario=scenarios[0])  # warm: imports and first-call costs out of both
        t0 = time.perf_counter()
        for sc in scenarios:
            simulate(scenario=sc)
        direct_s = time.perf_counter() - t0
        engine_s, _ = _timed(short, tmp / "short")
        n = len(scenarios)
        print(
            f"{n} short cases: simulate() in a loop {direct_s:.2f} s ({direct_s / n * 1e3:.0f} "
            f"ms per case), engine {engine_s:.2f} s: overhead "
            f"{(engine_s - direct_s) / n * 1e3:.0f} ms per case"
        )
    # other users' processes share the cores: a load above the core count lowers the speed-up
    print("load average at the end: {:.1f} {:.1f} {:.1f}".format(*os.getloadavg()))


if __name__ == "__main__":
    main()

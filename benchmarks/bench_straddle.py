"""Benchmark: the seed 001 straddle monorail car on case A2, and seed 000's (issue 14).

``straddle_seed001_a2``: the single-axle-bogie car (AW2, C2 driving tyres), 30 km/h over the
R = 100 m, 9 % line of prestressed concrete spans (30 analytic modes), ISO 8608 grade A
running surfaces and side faces, RK3 at a fixed 2 ms, logged at 200 Hz, for the example's
16 s (``--duration`` overrides).

``--car seed000``: ``straddle_seed000_3d_us5_40kmh``, seed 000's double-axle-bogie car in 3D
(FIALA driving tyres) at 40 km/h over six 25 m spans (36 modes), US level 5 running surface and
ISO 8608 grade A faces, RK3 at a fixed 1 ms, for the example's 15.6 s.

Prints the machine's core count and load, the continuous states, the microseconds per
whole-Diagram derivative (``CalcTimeDerivatives`` with a new time and state each call; the
minimum over ``--repeats`` repeats of ``--calls`` calls, in process CPU time and in wall
time), and the run's derivative evaluations and real-time factor (wall time over simulated
time, and the same in CPU time: the machine is shared, wall time includes other people's
load).

Run: ``python benchmarks/bench_straddle.py [--car seed001|seed000] [--duration S] [--calls 300]
[--repeats 5]``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vbi.diagram import build_coupled_model  # noqa: E402
from vbi.scenario import load_scenario  # noqa: E402
from vbi.simulate import run  # noqa: E402

EXAMPLES = {
    "seed001": ROOT / "vbi" / "examples" / "straddle_seed001_a2.toml",
    "seed000": ROOT / "vbi" / "examples" / "straddle_seed000_3d_us5_40kmh.toml",
}
EXAMPLE = EXAMPLES["seed001"]


def derivative_cost_us(model, calls: int, repeats: int) -> tuple[float, float]:
    """Minimum CPU and wall microseconds per derivative over ``repeats`` runs of ``calls``."""
    ctx = model.diagram.CreateDefaultContext()
    x0 = ctx.get_continuous_state_vector().CopyToVector()
    derivs = model.diagram.AllocateTimeDerivatives()
    rng = np.random.default_rng(0)
    cpu, wall = np.inf, np.inf
    for _ in range(repeats):
        states = x0 + 1e-6 * rng.standard_normal((calls, x0.size))
        c0, w0 = time.process_time(), time.perf_counter()
        for i in range(calls):
            ctx.SetTime(1e-3 * i)
            ctx.SetContinuousState(states[i])
            model.diagram.CalcTimeDerivatives(ctx, derivs)
        cpu = min(cpu, (time.process_time() - c0) / calls * 1e6)
        wall = min(wall, (time.perf_counter() - w0) / calls * 1e6)
    return cpu, wall


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--car", choices=tuple(EXAMPLES), default="seed001", help="which example")
    ap.add_argument("--duration", type=float, default=None, help="simulated time [s]")
    ap.add_argument("--calls", type=int, default=300)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    scenario = load_scenario(EXAMPLES[args.car])
    print(f"example {EXAMPLES[args.car].stem}")
    if args.duration is not None:
        scenario = scenario.replace(**{"simulation.duration_s": args.duration})
    print(f"cores {os.cpu_count()}, load average {os.getloadavg()[0]:.2f}")
    model = build_coupled_model(scenario)
    n = model.diagram.CreateDefaultContext().num_continuous_states()
    print(f"continuous states {n}")
    cpu, wall = derivative_cost_us(model, args.calls, args.repeats)
    print(
        f"derivative: {cpu:.0f} us CPU, {wall:.0f} us wall (min of {args.repeats} x {args.calls})"
    )
    c0, w0 = time.process_time(), time.perf_counter()
    result = run(model)
    cpu_s, wall_s = time.process_time() - c0, time.perf_counter() - w0
    t_end = float(result.data.index[-1])
    evals = result.summary.get("derivative_evaluations")
    print(
        f"simulated {t_end:.3g} s: {wall_s:.1f} s wall, {cpu_s:.1f} s CPU (incl. static solution)"
    )
    print(f"real-time factor {wall_s / t_end:.2f} wall, {cpu_s / t_end:.2f} CPU")
    if evals:
        print(f"derivative evaluations {evals}")
    for key in (
        "car_body_floor_max_abs_lateral_acceleration_mps2",
        "car_body_floor_max_abs_vertical_acceleration_mps2",
    ):
        print(f"{key} {result.summary[key]:.4g}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

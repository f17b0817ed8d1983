"""Benchmark: a 1000-frequency response PSD against one time simulation (issue 13).

For two scenarios,

``coach``
    ``coach_seed002_45kmh``: seed 002's 17-DOF coach at 45 km/h, car-body vertical
    acceleration (rigid track; the frequency route needs no bridge);
``sms``
    ``sms_straight_empty_40kmh``: the two-car suspended monorail train (80 DOFs, 32 tyres,
    vertical and alignment inputs), lead car body vertical acceleration, rigid track,

it times

- the frequency route, linearization included: the Diagram built with the irregularity
  input, its static equilibrium, the central-difference linearization (``vbi.linearize``) and
  the response PSD on 1000 frequencies evenly spaced over ``(0, V / wavelength_min]`` (so
  ``df = f_max / 1000``);
- the time route: one simulation of the scenario as it stands (bridge included, the example's
  integrator), timed over ``--sim-seconds`` of simulated time after its static equilibrium,
  and extrapolated linearly to ``1 / df``, the record length a Welch PSD needs to resolve
  ``df`` (one segment, no averaging: a real estimate needs tens of such records). The bridge
  is too short for ``1 / df`` (80-90 s of travel): the extrapolation assumes the cost per
  simulated second stays what it was on the bridge.

It prints the machine's core count and load, each figure's wall and process CPU time, and the
ratios. OpenBLAS runs single-threaded unless ``--blas-threads`` says otherwise (set before
numpy is imported): on the shared 2-core machine a threaded complex Schur decomposition of the
train's 160 x 160 state matrix took 3.4 s against 0.07 s on one thread (thread contention
under load; measured 2026-12-16).

Run: ``VBI_CACHE_DIR=/tmp/cache python benchmarks/bench_spectrum.py [--sim-seconds 3]
[--only coach|sms] [--blas-threads 1]``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

if __name__ == "__main__":  # before numpy: OpenBLAS reads it once
    _arg = sys.argv[sys.argv.index("--blas-threads") + 1] if "--blas-threads" in sys.argv else "1"
    os.environ.setdefault("OPENBLAS_NUM_THREADS", _arg)

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vbi.diagram import build_coupled_model  # noqa: E402
from vbi.linearize import linearize_scenario, response_spectrum  # noqa: E402
from vbi.scenario import load_scenario  # noqa: E402
from vbi.simulate import run  # noqa: E402

EXAMPLES = ROOT / "vbi" / "examples"
CASES = {
    "coach": ("coach_seed002_45kmh", "vehicle_body_z_acceleration_mps2", {}),
    "sms": ("sms_straight_empty_40kmh", "vehicle_car1_body_z_acceleration_mps2", {}),
}
N_FREQ = 1000


def _clock():
    return time.perf_counter(), time.process_time()


def _since(t):
    w, c = _clock()
    return w - t[0], c - t[1]


def frequency_route(name: str, column: str, changes: dict):
    sc = load_scenario(EXAMPLES / f"{name}.toml").replace(**changes)
    t = _clock()
    lin = linearize_scenario(sc, [column])
    t_lin = _since(t)
    v, lam_min = sc.vehicle.speed_mps, sc.irregularity.wavelength_min_m
    f_max = v / lam_min
    f = np.linspace(f_max / N_FREQ, f_max, N_FREQ)
    t = _clock()
    spec = response_spectrum(lin, f)
    t_psd = _since(t)
    rms = float(np.sqrt(np.trapezoid(spec.psd[:, 0], f)))
    return sc, lin, f, t_lin, t_psd, rms


def time_route(sc, sim_seconds: float):
    sc = sc.replace(**{"simulation.duration_s": sim_seconds})
    t = _clock()
    model = build_coupled_model(sc)
    t_build = _since(t)
    t = _clock()
    result = run(model)
    t_run = _since(t)
    return t_build, t_run, result.stats


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sim-seconds", type=float, default=3.0, help="simulated time timed [s]")
    ap.add_argument("--only", choices=sorted(CASES), help="one case")
    ap.add_argument("--blas-threads", default="1", help="OpenBLAS threads (default 1)")
    args = ap.parse_args()
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    print(
        f"cores: {os.cpu_count()}, load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}, "
        f"OpenBLAS threads {os.environ.get('OPENBLAS_NUM_THREADS')}"
    )
    for key in [args.only] if args.only else list(CASES):
        name, column, changes = CASES[key]
        sc, lin, f, t_lin, t_psd, rms = frequency_route(name, column, changes)
        df = f[1] - f[0]
        n, m = lin.state_space.a.shape[0], lin.state_space.b.shape[1]
        print(f"\n{key}: {name}, output {column}")
        print(f"  linearized: {n} states, {m} inputs (r, r' of {m // 2} contacts)")
        print(
            f"  frequency route: linearization {t_lin[0]:.3f} s wall ({t_lin[1]:.3f} s CPU), "
            f"PSD on {N_FREQ} frequencies (df = {df:.4g} Hz, up to {f[-1]:.4g} Hz) "
            f"{t_psd[0] * 1e3:.1f} ms wall ({t_psd[1] * 1e3:.1f} ms CPU); RMS {rms:.4g}"
        )
        total = t_lin[0] + t_psd[0], t_lin[1] + t_psd[1]
        t_build, t_run, stats = time_route(sc, args.sim_seconds)
        record = 1.0 / df
        per_s = t_run[0] / args.sim_seconds, t_run[1] / args.sim_seconds
        print(
            f"  time route: build {t_build[0]:.2f} s, {args.sim_seconds:g} s simulated in "
            f"{t_run[0]:.2f} s wall ({t_run[1]:.2f} s CPU; {stats['steps']} steps, "
            f"integrator {sc.simulation.integrator}, dt {sc.simulation.time_step_s:g} s)"
        )
        print(
            f"  one record of 1/df = {record:.4g} s: {per_s[0] * record:.1f} s wall "
            f"({per_s[1] * record:.1f} s CPU) extrapolated, plus the build"
        )
        print(
            f"  ratio (time route for 1/df) / (frequency route): "
            f"{per_s[0] * record / total[0]:.0f}x wall, {per_s[1] * record / total[1]:.0f}x CPU"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())

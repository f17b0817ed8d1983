"""Benchmark: seed 000's back-calculation, wall time per second of record (issue 14 part 6).

Synthetic records of the ``straddle_seed000_vertical`` car (bogie 1 and the floor above it) at
40 km/h over a US level-5 profile, made by scipy's ``lsim`` of the rigid-track state space (as
``tests/vbi/test_backcalc.py``), at the rates a measurement has (seed 000 sec. 6: 2000 Hz) and
a ``vbi run`` logs (200 Hz), 60 s and 600 s long. Each row: the record, the wall time of
:func:`vbi.track.backcalc.back_calculate` (best of 5; band-pass at the record's rate, eq 32 to
100 Hz, the frequency-domain solve, the profile), milliseconds per second of record, and the
core count of the machine (the FFTs run on one core).

Run: ``python benchmarks/bench_backcalc.py``.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np
from scipy.signal import lsim

# this checkout's package first (not an installed copy)
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from vbi.frequency.linear_system import rigid_track_model, state_space  # noqa: E402
from vbi.track.backcalc import BogieBounce, back_calculate  # noqa: E402
from vbi.track.irregularity import generate_profile  # noqa: E402
from vehicles.straddle_seed000_vertical import (  # noqa: E402
    StraddleSeed000Parameters,
    straddle_seed000_vertical,
)

SPEED_MPS = 40.0 / 3.6


def record(duration_s: float, rate_hz: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Time, bogie-1 and floor accelerations of the car over a US level-5 profile."""
    p = StraddleSeed000Parameters()
    model = straddle_seed000_vertical(p)
    outputs = np.vstack([np.eye(6)[2], model.sensors["floor_above_bogie1"]])
    a, b, c, d = state_space(rigid_track_model(model), outputs=outputs, quantity="acceleration")
    length = SPEED_MPS * duration_s + 40.0
    prof = generate_profile(
        "us_level_5", length_m=length, spacing_m=0.05, wavelength_min_m=0.5,
        wavelength_max_m=50.0, seed=5, start_m=-20.0,
    )  # fmt: skip
    t = np.arange(int(round(duration_s * rate_hz)) + 1) / rate_hz
    s = 12.0 - model.contact_offsets_m[None, :] + SPEED_MPS * t[:, None]
    z, slope = prof.evaluate(s)
    _, y, _ = lsim((a, b, c, d), np.hstack([z, SPEED_MPS * slope]), t)
    return t, y[:, 0], y[:, 1]


def main() -> None:
    p = StraddleSeed000Parameters()
    bogie = BogieBounce(
        p.bogie_mass_kg, p.tyre_stiffness_N_per_m, p.tyre_damping_Ns_per_m,
        p.air_spring_stiffness_N_per_m, p.vertical_damping_Ns_per_m, p.half_wheelbase_m,
    )  # fmt: skip
    print(f"cores: {os.cpu_count()} (back_calculate uses one)")
    print(f"{'record':>22s} {'samples':>9s} {'wall [s]':>9s} {'ms per s of record':>19s}")
    for duration, rate in ((60.0, 200.0), (60.0, 2000.0), (600.0, 200.0), (600.0, 2000.0)):
        t, ab, ac = record(duration, rate)
        best = np.inf
        for _ in range(5):
            t0 = time.perf_counter()
            back_calculate(
                time_s=t, bogie_acceleration_mps2=ab, floor_acceleration_mps2=ac, bogie=bogie,
                speed_mps=SPEED_MPS,
            )  # fmt: skip
            best = min(best, time.perf_counter() - t0)
        label = f"{duration:g} s at {rate:g} Hz"
        print(f"{label:>22s} {t.size:9d} {best:9.4f} {1e3 * best / duration:19.3f}")


if __name__ == "__main__":
    main()

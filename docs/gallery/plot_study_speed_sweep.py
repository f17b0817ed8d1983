"""
A parameter study: peak deflection of a beam against the speed of a moving force
================================================================================

The study engine (``studies/``; ``vbi study run`` on the command line) sweeps
``vehicle.speed_kmh`` of the bundled ``moving_force`` scenario: a constant force P = 56407.5 N
crossing the simply supported 25 m beam (EI = 3.5e10 x 1.3901 N m², 18358 kg/m, undamped,
first frequency 4.09 Hz). Each case is resolved, checked, run and stored in its own file; the
engine returns one table. Its peak mid-span deflection over the static deflection
P L³ / (48 EI) is the dynamic coefficient, drawn against the speed parameter
α = v / (2 f1 L) with Fryba's undamped modal series (1999, eq. 1.29) over a dense speed grid:
1 in the static limit, about 1 + α for small α, a maximum of 1.73 near α = 0.62 (while the
force is on the span).

Shortened: 5 speeds, 10 modes (the static deflection to 0.02 %), run serially by the exact
moving-force route (``simulation.integrator = "exponential_rk4"``, a fraction of a second per
case) instead of the example's Radau IIA with 100 modes. The study file
``studies/moving_force_speed.toml`` is the same sweep at low speeds, checked against the series
in ``tests/studies/test_sweep_physics.py``.
"""

import tempfile

import matplotlib.pyplot as plt
import numpy as np

from studies.sweep_run import run_study
from studies.sweep_spec import study_from_dict
from vbi.cli import EXAMPLES_DIR

N_MODES = 10
study = study_from_dict(
    {
        "name": "speed_sweep",
        "scenario": "moving_force",
        "design": "grid",
        "set": {
            "bridge.n_modes": N_MODES,
            "simulation.integrator": "exponential_rk4",
            "simulation.time_step_s": 1e-3,
        },
        "parameters": {"vehicle.speed_kmh": [36.0, 144.0, 252.0, 360.0, 450.0]},
        "outputs": {"summary": ["bridge_midspan_min_displacement_m"]},
    },
    base_dir=EXAMPLES_DIR,
)
table = run_study(study, tempfile.mkdtemp(), quiet=True)

L, EI, MU, P = 25.0, 3.5e10 * 1.3901, 18358.0, 56407.5
static_m = P * L**3 / (48 * EI)  # Euler-Bernoulli, point load at mid-span
f1_hz = np.pi / (2 * L**2) * np.sqrt(EI / MU)


def fryba_peak(v: float, n_terms: int = N_MODES) -> float:
    """Largest downward mid-span deflection [m] while P crosses at v [m/s] (Fryba eq. 1.29)."""
    t = np.linspace(0.0, L / v, 4000)
    n = np.arange(1, n_terms + 1)
    w = (n * np.pi / L) ** 2 * np.sqrt(EI / MU)
    om = n * np.pi * v / L
    q = (2 * P / (MU * L)) / (w**2 - om**2) * (
        np.sin(np.outer(t, om)) - (om / w) * np.sin(np.outer(t, w))
    )  # fmt: skip
    return float(np.max(q @ np.sin(n * np.pi / 2)))


v = table["vehicle.speed_kmh"].to_numpy() / 3.6
coefficient = -table["bridge_midspan_min_displacement_m"].to_numpy() / static_m
v_dense = np.linspace(2.0, 140.0, 200)
series = np.array([fryba_peak(x) for x in v_dense]) / static_m
print(f"static deflection P L^3 / (48 EI) = {1e3 * static_m:.4f} mm, f1 = {f1_hz:.3f} Hz")
for speed, c in zip(table["vehicle.speed_kmh"], coefficient, strict=True):
    alpha = speed / 3.6 / (2 * f1_hz * L)
    ref = fryba_peak(speed / 3.6) / static_m
    print(f"{speed:5.0f} km/h  alpha {alpha:.3f}  dynamic coefficient {c:.4f}  (Fryba {ref:.4f})")

fig, ax = plt.subplots(figsize=(7, 4.5), layout="constrained")
ax.plot(v_dense / (2 * f1_hz * L), series, "k", lw=0.9, label="Fryba's series (eq. 1.29)")
ax.plot(v / (2 * f1_hz * L), coefficient, "o", color="C3", label="study cases (vbi)")
ax.axhline(1.0, color="0.6", lw=0.8, ls="--", label="static, P L³ / (48 EI)")
secondary = ax.secondary_xaxis("top", functions=(lambda a: a * 7.2 * f1_hz * L,
                                                 lambda k: k / (7.2 * f1_hz * L)))  # fmt: skip
secondary.set_xlabel("speed [km/h]")
ax.set_xlabel("speed parameter α = v / (2 f1 L) [-]")
ax.set_ylabel("peak mid-span deflection / static [-]")
ax.legend(fontsize=8)
ax.grid(alpha=0.3)
plt.show()

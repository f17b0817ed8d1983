"""
Seed 002: the coach's response PSD by the frequency route
=========================================================

The bundled ``coach_seed002_45kmh`` scenario: the 17-DOF vertical coach of seed 002 (body,
bogies and wheelsets, two rails) on a random track at 45 km/h. ``compute_spectrum`` (what
``vbi spectrum`` runs) linearizes the coupled Diagram about static equilibrium on a rigid
deck, forms ``H(f) = C (i w I - A)^-1 B + D`` from the irregularity under every wheel to the
car body's acceleration, and weights it by the track PSD with the wheels' time lags and the
rails' coherence (seed 002 eq 5). No time simulation runs: a fraction of a second.

Shortened: 500 frequencies (``vbi spectrum`` takes 1000 by default).
"""

import matplotlib.pyplot as plt

from vbi.cli import EXAMPLES_DIR
from vbi.scenario import load_scenario
from vbi.spectrum_files import compute_spectrum

scenario = load_scenario(EXAMPLES_DIR / "coach_seed002_45kmh.toml")
fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
for column, label in (
    ("vehicle_body_z_acceleration_mps2", "car body"),
    ("vehicle_bogie1_z_acceleration_mps2", "front bogie"),
):
    run = compute_spectrum(scenario, column, n_freq=500)
    label = f"{label} (RMS {run.rms:.3f} {run.unit})"
    ax.semilogy(run.spectrum.f_hz, run.spectrum.psd[:, 0], label=label)
    seconds = run.seconds["linearization_s"]
    print(f"{column}: RMS {run.rms:.4f} {run.unit}, linearized in {seconds:.2f} s")
ax.set_xlabel("frequency [Hz]")
ax.set_ylabel("vertical acceleration PSD [(m/s²)²/Hz]")
ax.set_title("seed 002 coach at 45 km/h: response PSD")
ax.grid(alpha=0.3, which="both")
ax.legend()
plt.show()

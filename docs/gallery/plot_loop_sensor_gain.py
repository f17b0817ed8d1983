"""
The measured-data loop: a displacement sensor that reads 25 % high
==================================================================

A tiny synthetic dataset (``vbi.loop.synthetic``, the format of ``vbi loop``): four moving
axle forces (100 and 150 kN, two bogies 15 m apart) cross a 20 m simply supported steel beam
twice, at 72 and 60 km/h; three displacement sensors at the quarter points and mid-span. The
records hold one effect the declared model lacks: the mid-span sensor ``ub`` reads 1.25 times
the deflection (a calibration error), plus sensor noise (2e-5 m on peaks of 5-6 mm); and the
windows are cut by hand: the train arrives 0.12 s late in the first record and 0.05 s early
in the second. The loop is given only the declared model and the records (``[dataset]
time_shift_max_s = 0.5``). It registers each passage's arrival time, measures the residual,
ranks the catalogue's effects by what one Gauss-Newton step of each explains, fits the best,
keeps it only if it holds on the passage left out of its fit, and gives its verdict. Drawn:
the mid-span records with the declared model (before) and the updated one (after).

Shortened: the exact moving-force route (``simulation.integrator = "exponential_rk4"``,
sub-second runs) instead of the declared Radau IIA, 20 clean calibration draws instead of 200
(the chance threshold is coarser), one effect at most, two passages. The loop's test
``tests/vbi/loop/test_predict.py`` runs the same effect with the full settings and finds the
gain within 0.02 %; here the printed gain is the number to check against 1.25.
"""

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

from vbi.loop.driver import run_loop
from vbi.loop.synthetic import moving_force_scenario, shifted_moving_force_dataset

declared = moving_force_scenario()
declared["simulation"]["integrator"] = "exponential_rk4"  # the exact route: sub-second runs
truth = {"sensors.gain": {"bridge_b_displacement_m": 1.25}}  # what the records hold
root = Path(tempfile.mkdtemp()) / "gain_dataset"
shifted_moving_force_dataset(
    root, (0.12, -0.05), speeds_kmh=(72.0, 60.0), seed=1, truth=truth, scenario=declared
)
report = run_loop(root, workers=1, max_effects=1, calibration_draws=20)

(effect,) = report.effects
print(f"verdict: {report.verdict}")
for name, shift in report.time_shift_s.items():
    print(f"registered arrival shift of {name}: {shift:+.4f} s")
gain, delay = effect.parameters["gain"], effect.parameters["delay_s"]
print(f"effect: {effect.candidate.label}, gain {gain:.4f} (true 1.25), delay {1e3 * delay:+.3f} ms")
print(f"error of all channels: before {report.error_before['all']:.4f}, "
      f"after {report.error_after['all']:.4f}")  # fmt: skip
for ch in report.dataset.channel_names:
    print(f"  {ch}: before {report.error_before[ch]:.4f}, after {report.error_after[ch]:.4f}")

fig, axes = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True, layout="constrained")
for ax, before, after in zip(
    axes, report.before[0].residuals, report.after[0].residuals, strict=True
):
    t = before.aligned.time_s
    ax.plot(t, 1e3 * before.aligned.measured["ub"], "k", lw=0.7, label="records")
    ax.plot(t, 1e3 * before.aligned.simulated["ub"], "C0", lw=1.0, label="declared model")
    ax.plot(t, 1e3 * after.aligned.simulated["ub"], "C3--", lw=1.0, label="updated model")
    ax.set_ylabel("mid-span displacement [mm]")
    ax.set_title(f"{before.passage}", fontsize=9)
    ax.grid(alpha=0.3)
axes[0].legend(fontsize=8)
axes[-1].set_xlabel("time [s]")
fig.suptitle("sensor ub: records, declared model and the model the loop updated")
plt.show()

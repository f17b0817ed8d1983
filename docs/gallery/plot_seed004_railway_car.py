"""
Seed 004: a 10-DOF railway car, exponential RK4 beside Newmark
==============================================================

The bundled ``railway_car_seed004`` scenario: the 10-DOF car of seed 004 (car body, two
bogies, four wheelsets on Hertz contacts, Table 1) over a 32 m simply supported girder at
300 km/h, integrated with ``exponential_rk4`` at the example's 0.5 ms step. Beside it seed
004's own scheme (``integrator = "newmark"``, average acceleration, the wheel-rail forces
iterated within each step) at 0.5 ms and at 0.1 ms: the girder's deflection agrees at both
steps, the wheel-rail force only once Newmark's step resolves the stiff Hertz contact (the
printed differences).

Not shortened: the example's whole crossing (about a second for each 0.5 ms run, several for
the 0.1 ms one).
"""

import matplotlib.pyplot as plt

from vbi.cli import EXAMPLES_DIR
from vbi.scenario import load_scenario
from vbi.simulate import simulate

scenario = load_scenario(EXAMPLES_DIR / "railway_car_seed004.toml")
cases = {
    "exponential_rk4, 0.5 ms": ("exponential_rk4", 5e-4),
    "newmark, 0.5 ms": ("newmark", 5e-4),
    "newmark, 0.1 ms": ("newmark", 1e-4),
}
runs = {
    label: simulate(
        scenario=scenario.replace(
            **{"simulation.integrator": integrator, "simulation.time_step_s": step}
        )
    ).data
    for label, (integrator, step) in cases.items()
}

fig, axes = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True, layout="constrained")
for label, data in runs.items():
    axes[0].plot(data.index, 1e3 * data["bridge_span1_midspan_displacement_m"], label=label)
    axes[1].plot(data.index, 1e-3 * data["contact_wheelset1_force_N"], label=label, lw=0.9)
axes[0].set_ylabel("girder mid-span\ndeflection [mm]")
axes[1].set_ylabel("first wheelset's\nwheel-rail force [kN]")
axes[1].set_xlabel("time [s]")
axes[0].set_title("seed 004 car at 300 km/h over a 32 m girder")
for ax in axes:
    ax.grid(alpha=0.3)
axes[1].legend(fontsize=8)

reference = runs["exponential_rk4, 0.5 ms"]
force = reference["contact_wheelset1_force_N"]
deflection = reference["bridge_span1_midspan_displacement_m"]
for label in ("newmark, 0.5 ms", "newmark, 0.1 ms"):
    other = runs[label]
    df = (other["contact_wheelset1_force_N"] - force).abs().max() / (force.max() - force.min())
    dd = (other["bridge_span1_midspan_displacement_m"] - deflection).abs().max()
    print(
        f"{label}: wheel force within {100 * df:.1f} % of its range, "
        f"deflection within {100 * dd / deflection.abs().max():.4f} % of its peak"
    )
plt.show()

"""
Seed 000: a straddle monorail car over six spans on a rough track
=================================================================

The bundled ``straddle_seed000_us5_40kmh`` scenario: seed 000's straddle monorail car in the
vertical plane (car body and two double-axle bogies in bounce and pitch, rubber driving
tyres, air springs; every parameter an estimate, seed 000 Table 1 gives names only) at
40 km/h over six 25 m spans with the US level-5 vertical irregularity (seed 000 eq 7). Drawn:
the car-body floor's acceleration above the front bogie, the bogie's own, and the deflection
of the first two spans at mid-span.

Shortened: the first 3 s of the run (the example runs until the car has left the line,
about 16 s).
"""

import matplotlib.pyplot as plt

from vbi.cli import EXAMPLES_DIR
from vbi.scenario import load_scenario
from vbi.simulate import simulate

scenario = load_scenario(EXAMPLES_DIR / "straddle_seed000_us5_40kmh.toml")
result = simulate(scenario=scenario.replace(**{"simulation.duration_s": 3.0}))
data = result.data

fig, axes = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True, layout="constrained")
axes[0].plot(data.index, data["vehicle_bogie1_z_acceleration_mps2"], lw=0.7, label="front bogie")
axes[0].plot(
    data.index,
    data["vehicle_sensor_floor_above_bogie1_acceleration_mps2"],
    lw=0.9,
    label="car-body floor above it",
)
axes[0].set_ylabel("vertical acceleration [m/s²]")
axes[0].legend(fontsize=8)
for k in (1, 2):
    column = f"bridge_span{k}_midspan_displacement_m"
    axes[1].plot(data.index, 1e3 * data[column], label=f"span {k}")
axes[1].set_ylabel("mid-span deflection [mm]")
axes[1].set_xlabel("time [s]")
axes[1].legend(fontsize=8)
axes[0].set_title("seed 000 straddle car at 40 km/h, US level 5")
for ax in axes:
    ax.grid(alpha=0.3)
for key in (
    "bridge_midspan_min_displacement_m",
    "vehicle_max_abs_acceleration_mps2",
    "contact_max_force_N",
    "contact_min_force_N",
):
    print(f"{key}: {result.summary[key]:.4g}")
plt.show()

"""
Seed 001: a straddle monorail car entering a curve
==================================================

The bundled ``straddle_seed001_a2`` scenario, seed 001's case A2: the single-axle-bogie
straddle car (15 DOFs, load AW2, driving tyres C2 at 2.4 MN/m) at 30 km/h on a prestressed
concrete track beam of simply supported 25 m spans, straight - clothoid - R = 100 m arc with
9 % superelevation, ISO 8608 grade A surfaces. Drawn against the car's position: the radial
forces of the front bogie's steering tyres on the two side faces (the curve loads the
outer one) and the car-body floor's lateral acceleration.

Shortened: 2.5 s from 38 m, the end of the clothoid into the arc (the example runs 16 s from
the straight).
"""

import matplotlib.pyplot as plt

from vbi.cli import EXAMPLES_DIR
from vbi.overrides import apply_overrides, parse_overrides
from vbi.scenario import load_scenario
from vbi.simulate import simulate

scenario = load_scenario(EXAMPLES_DIR / "straddle_seed001_a2.toml")
scenario = apply_overrides(
    scenario, parse_overrides(["simulation.duration_s=2.5", "vehicle.start_m=38.0"])
)
data = simulate(scenario=scenario).data
position = scenario.vehicle.start_m + scenario.vehicle.speed_kmh / 3.6 * data.index

fig, axes = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True, layout="constrained")
for side in ("left", "right"):
    axes[0].plot(
        position,
        1e-3 * data[f"tyre_bogie1_steer1_{side}_Fz_N"],
        label=f"steering tyre, {side} face",
    )
axes[0].set_ylabel("radial tyre force [kN]")
axes[0].legend(fontsize=8)
axes[1].plot(position, data["vehicle_floor_centre_lateral_acceleration_mps2"], lw=0.8)
axes[1].set_ylabel("floor lateral\nacceleration [m/s²]")
axes[1].set_xlabel("position of the car along the line [m]")
axes[0].set_title("seed 001 case A2: clothoid into the R = 100 m arc at 30 km/h")
for ax in axes:
    ax.axvline(50.0, color="0.5", ls=":", lw=0.8)  # clothoid ends, arc begins
    ax.grid(alpha=0.3)
plt.show()

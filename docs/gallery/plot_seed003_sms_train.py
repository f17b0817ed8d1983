"""
Seed 003: the suspended monorail train on box-girder spans
==========================================================

The bundled ``sms_straight_empty_40kmh`` scenario: seed 003's empty two-car suspended
monorail train (40 DOFs per car, MultibodyPlant, rubber tyres running inside the open-bottom
steel box girder) at 40 km/h over three straight 25 m spans reduced by the paper's component
mode synthesis, on a German low-interference track. Drawn: the first car body's vertical and
lateral accelerations and the first span's mid-span deflection as the train runs on.

Shortened: the first 3 s (the train's front on the first two spans), and the fast route of
the benchmark (``hangers = "massless"``, RK3 at a fixed 4 ms, logged at 250 Hz) instead of the
example's rigid-body hangers at 2 ms, which keeps the peaks within about 1 %
(``benchmarks/bench_sms.py``).
"""

import matplotlib.pyplot as plt

from vbi.cli import EXAMPLES_DIR
from vbi.overrides import apply_overrides, parse_overrides
from vbi.scenario import load_scenario
from vbi.simulate import simulate

scenario = load_scenario(EXAMPLES_DIR / "sms_straight_empty_40kmh.toml")
scenario = apply_overrides(
    scenario,
    parse_overrides(
        [
            "simulation.duration_s=3.0",
            'vehicle.parameters.hangers="massless"',
            "simulation.time_step_s=4e-3",
            "simulation.output_rate_hz=250.0",
        ]
    ),
)
data = simulate(scenario=scenario).data

fig, axes = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True, layout="constrained")
axes[0].plot(data.index, data["vehicle_car1_body_z_acceleration_mps2"], label="vertical")
axes[0].plot(data.index, data["vehicle_car1_body_y_acceleration_mps2"], label="lateral")
axes[0].set_ylabel("car 1 body\nacceleration [m/s²]")
axes[0].legend(fontsize=8)
axes[1].plot(data.index, 1e3 * data["bridge_span1_midspan_displacement_m"])
axes[1].set_ylabel("span 1 mid-span\ndeflection [mm]")
axes[1].set_xlabel("time [s]")
axes[0].set_title("seed 003 suspended monorail train, empty, 40 km/h")
for ax in axes:
    ax.grid(alpha=0.3)
plt.show()

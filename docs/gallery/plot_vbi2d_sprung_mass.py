"""
VBI-2D: a moving sprung mass on a simply supported beam
=======================================================

The bundled ``yang_yau_1997`` scenario: a 5.75 t sprung mass on a 25 m simply supported
beam (Yang & Yau 1997), integrated with ``exponential_rk4`` (the beam's modes exact). It runs
here at three speeds with the example's 20 modes; the mid-span deflection is drawn against the
position of the mass, beside the static deflection under its weight, ``P L^3 / (48 EI)``.

Not shortened: each run is the full crossing (under a second of computing each).
"""

import matplotlib.pyplot as plt

from vbi.cli import EXAMPLES_DIR
from vbi.scenario import load_scenario
from vbi.simulate import simulate

scenario = load_scenario(EXAMPLES_DIR / "yang_yau_1997.toml")
bridge = scenario.bridge
span = bridge.spans_m[0]

fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
for speed_kmh in (36.0, 72.0, 144.0):
    result = simulate(scenario=scenario.replace(**{"vehicle.speed_kmh": speed_kmh}))
    data = result.data
    position = data["contact_wheel_position_m"]
    on_span = (position >= 0.0) & (position <= span)
    ax.plot(
        position[on_span],
        1e3 * data["bridge_span1_midspan_displacement_m"][on_span],
        label=f"{speed_kmh:g} km/h",
    )
    print(
        f"{speed_kmh:5.0f} km/h: least mid-span deflection "
        f"{1e3 * result.summary['bridge_midspan_min_displacement_m']:.3f} mm"
    )

weight = scenario.vehicle.parameters["mass_kg"] * scenario.simulation.gravity_mps2
stiffness = bridge.youngs_modulus_Pa * bridge.second_moment_m4
static = weight * span**3 / (48.0 * stiffness)
ax.axhline(-1e3 * static, color="k", ls="--", lw=0.8, label="static, P L³ / (48 EI)")
ax.set_xlabel("position of the mass on the span [m]")
ax.set_ylabel("mid-span deflection [mm]")
ax.set_title("sprung mass crossing a 25 m beam (Yang & Yau 1997)")
ax.grid(alpha=0.3)
ax.legend()
plt.show()

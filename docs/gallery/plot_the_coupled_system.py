"""
The coupled system vbi builds: a vehicle on a modal bridge, and its Drake Diagram
==================================================================================

What one run couples, drawn from the run itself. The two-axle half car of the measured-data
loop's synthetic datasets (car body in bounce and pitch on its suspensions, two axles on the
contacts; ``vbi.loop.synthetic.half_car_scenario``) crosses a 25 m simply supported beam of six
modes at 54 km/h on a smooth track. Top: the beam's deflected line (from 26 sensors along the
span) and the car's bodies at the instant its front axle passes mid-span, both displacements
magnified. Bottom: the Drake ``Diagram`` of the same scenario (``vbi.diagram_graph``): the
vehicle's forces go to the bridge, the bridge's motion under each contact comes back, the loop
that the integrator closes at every step. A run of a linear kind puts the three systems' same
equations into one fused system for speed (``vbi.systems.vertical_vbi``); inside
``vehicles.linear_kinds.composed_systems()`` they are built as the three drawn here.

Not shortened: the whole crossing, about a second of computing.
"""

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Rectangle

from vbi.diagram import build_coupled_model
from vbi.diagram_graph import plot_diagram
from vbi.loop.synthetic import half_car_scenario
from vbi.scenario import scenario_from_dict
from vbi.simulate import simulate
from vehicles.linear_kinds import composed_systems

table = half_car_scenario()
table["irregularity"] = {"kind": "none"}
table["simulation"] = {"integrator": "exponential_rk4", "time_step_s": 1e-3}
stations = np.linspace(0.0, 25.0, 26)
table["bridge"]["sensors_m"] = {f"x{k:02d}": float(s) for k, s in enumerate(stations)}
scenario = scenario_from_dict(table)
result = simulate(scenario=scenario)
data = result.data

v = scenario.vehicle
offsets = np.asarray(table["vehicle"]["parameters"]["contact_offsets_m"])  # behind the front
t_mid = (12.5 - v.start_m) / v.speed_mps  # the front axle at mid-span
row = data.iloc[int(np.argmin(np.abs(data.index.to_numpy() - t_mid)))]
w = np.array([row[f"bridge_x{k:02d}_displacement_m"] for k in range(stations.size)])
front = v.start_m + v.speed_mps * row.name
axles = front - offsets
scale = 0.5 / np.abs(w).max()  # the largest deflection drawn as 0.5 m

fig, (top, bottom) = plt.subplots(
    2, 1, figsize=(8.5, 7.0), height_ratios=[1.0, 1.1], layout="constrained"
)
top.plot(stations, scale * w, color="#34495e", lw=3, label="beam (deflection magnified)")
top.plot([-14.0, 0.0], [0.0, 0.0], color="0.6", lw=2)  # the approach
for s in (0.0, 25.0):
    top.plot([s, s - 0.6, s + 0.6, s], [0.0, -0.6, -0.6, 0.0], color="k", lw=1)
# the car's motions from its static state on the approach at t = 0 (gravity's sag removed)
rest = data.iloc[0]
axle_z = [row[c] - rest[c] for c in ("vehicle_axle_front_z_m", "vehicle_axle_rear_z_m")]
body_z = row["vehicle_body_z_m"] - rest["vehicle_body_z_m"]
pitch = row["vehicle_body_pitch_rad"] - rest["vehicle_body_pitch_rad"]
centre = 0.5 * (axles[0] + axles[1])
for x, z in zip(axles, axle_z, strict=True):
    top.plot(x, 0.35 + scale * z, "o", ms=16, mfc="#95a5a6", mec="k")
    top.plot([x, x], [0.9 + scale * z, 2.0], color="#7f8c8d", lw=1.5, ls=(0, (2, 1)))
top.add_patch(Rectangle((axles[1] - 2.0, 2.0 + scale * body_z), 14.0, 1.4, angle=0.0,
                        fc="#e8eef7", ec="#34495e", lw=1.5))  # fmt: skip
top.annotate("car body: bounce and pitch", (centre, 2.7 + scale * body_z), ha="center")
top.annotate("suspension", (axles[1] + 0.3, 1.3), fontsize=8, color="#7f8c8d")
top.annotate("contact: force to the beam,\nits motion back", (axles[0] + 0.8, 0.4),
             fontsize=8)  # fmt: skip
top.set_xlim(-14.0, 27.0)
top.set_ylim(-1.0, 4.0)
top.set_xlabel("position along the bridge [m]")
top.set_ylabel("height [m]\n(motions magnified)")
top.set_title(
    f"half car at {3.6 * v.speed_mps:.0f} km/h, t = {row.name:.2f} s: mid-span deflection "
    f"{1e3 * w[stations.size // 2]:.2f} mm, pitch {1e3 * pitch:.3f} mrad"
)
top.grid(alpha=0.3)

with composed_systems():  # the run's one fused system, built as its three parts
    model = build_coupled_model(scenario)
plot_diagram(model.diagram, ax=bottom)
bottom.set_title("the Drake Diagram of this run, as its three systems (loggers not drawn)")

print(
    f"front axle at {axles[0]:.2f} m: mid-span deflection {1e3 * w[stations.size // 2]:.3f} mm, "
    f"largest {1e3 * w.min():.3f} mm at {stations[np.argmin(w)]:.0f} m"
)

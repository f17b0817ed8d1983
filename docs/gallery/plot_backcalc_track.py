"""
Back-calculation: the track profile from a bogie's accelerations
================================================================

Seed 000's back-calculation (eqs 27-32; ``vbi backcalc`` on the command line,
``vbi.track.backcalc.back_calculate`` in Python). A known US level-5 profile is put under
seed 000's straddle car at 40 km/h (``irregularity.kind = "measured"``) on a very stiff span,
so that the running surface is the profile; the front bogie's vertical acceleration and the
car-body floor's above it are what a vehicle would log. From those two records alone the
back-calculation recovers the excitation under the front axle: a 0.5-10 Hz band-pass, eq 32
resampling to 100 Hz, the bogie's bounce equation (eq 28) solved in the frequency domain.
Drawn: the recovered profile against the true one after the same band-pass, and their
spectra. The wavelength twice the wheelbase (3.7 Hz at 40 km/h) tilts the bogie without
lifting it: the bounce equation cannot see it, and there (the grey line) the recovered
spectrum departs from the true one.

Shortened: a 16 s record (the tests use 24 s; 10 s is the shortest the 0.5 Hz band edge
allows with 3 s trimmed at each end) simulated by the exact linear route
(``simulation.integrator = "exponential_rk4"``) instead of the example's RK3. The round trips
of ``tests/vbi/test_backcalc.py`` measure a correlation of 0.997-0.999: the printed one is the
number to check.
"""

import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from scipy.signal import welch

from vbi.backcalc_scenario import bogie_from_scenario
from vbi.cli import EXAMPLES_DIR
from vbi.scenario import load_scenario
from vbi.simulate import simulate
from vbi.track.backcalc import back_calculate, band_pass, resample_eq32
from vbi.track.irregularity import generate_profile

true = generate_profile(
    "us_level_5", length_m=400.0, spacing_m=0.05, wavelength_min_m=0.5,
    wavelength_max_m=50.0, seed=5, start_m=-200.0,
)  # fmt: skip
path = true.to_csv(Path(tempfile.mkdtemp()) / "us5_profile.csv")
scenario = load_scenario(EXAMPLES_DIR / "straddle_seed000_us5_40kmh.toml").replace(
    **{
        "irregularity.kind": "measured",
        "irregularity.file": str(path),
        "bridge.spans_m": [25.0],
        "bridge.n_modes": 1,
        "bridge.youngs_modulus_Pa": 3.5e12,  # E x 100: static deflection 0.02 mm
        "simulation.integrator": "exponential_rk4",
        "simulation.time_step_s": 2e-3,
        "simulation.duration_s": 16.0,
        "vehicle.start_m": -150.0,
    }
)
data = simulate(scenario=scenario).data
bogie, front_start = bogie_from_scenario(scenario)
res = back_calculate(
    time_s=data.index.to_numpy(),
    bogie_acceleration_mps2=data["vehicle_bogie1_z_acceleration_mps2"].to_numpy(),
    floor_acceleration_mps2=data["vehicle_sensor_floor_above_bogie1_acceleration_mps2"].to_numpy(),
    bogie=bogie,
    speed_mps=scenario.vehicle.speed_mps,
    front_axle_start_m=front_start,
)

# the true profile under the front axle, band-passed and resampled like the record
t = data.index.to_numpy()
rate = (t.size - 1) / (t[-1] - t[0])
under = true.elevation(front_start + scenario.vehicle.speed_mps * t)
ref_all = resample_eq32(band_pass(under, rate), rate, res.rate_hz)
ref_t = t[0] + np.arange(ref_all.size) / res.rate_hz
keep = (ref_t >= res.time_s[0] - 1e-9) & (ref_t <= res.time_s[-1] + 1e-9)
ref = ref_all[keep]
corr = np.corrcoef(res.elevation_m, ref)[0, 1]
print(f"bogie {bogie.mass_kg:g} kg, tyres {bogie.tyre_stiffness_N_per_m:.3g} N/m")
print(f"recovered {res.time_s.size} samples at {res.rate_hz:g} Hz; notch at {res.notches_hz} Hz")
print(f"correlation with the true profile: {corr:.4f}")
print(f"RMS recovered {1e3 * res.elevation_m.std():.3f} mm, true {1e3 * ref.std():.3f} mm")

s = res.profile.s0_m + res.profile.ds_m * np.arange(res.profile.elevation_m.size)
f, p_rec = welch(res.elevation_m, fs=res.rate_hz, nperseg=512)
_, p_ref = welch(ref, fs=res.rate_hz, nperseg=512)
band = (f >= 0.5) & (f <= 10.0)
fig, axes = plt.subplots(2, 1, figsize=(7, 6), layout="constrained")
axes[0].plot(s, 1e3 * ref, "k", lw=0.8, label="true (band-passed 0.5-10 Hz)")
axes[0].plot(s, 1e3 * res.elevation_m, "C3--", lw=0.9, label="back-calculated")
axes[0].set_xlabel("distance of the front axle along the track [m]")
axes[0].set_ylabel("running-surface profile [mm]")
axes[0].legend(fontsize=8)
axes[0].set_title(f"US level 5 at 40 km/h: correlation {corr:.4f}")
axes[1].semilogy(f[band], p_ref[band], "k", lw=0.9, label="true")
axes[1].semilogy(f[band], p_rec[band], "C3--", lw=0.9, label="back-calculated")
for fn in res.notches_hz:
    axes[1].axvline(fn, color="0.6", lw=0.8)
axes[1].set_xlabel("frequency [Hz]")
axes[1].set_ylabel("PSD of the profile [m²/Hz]")
axes[1].legend(fontsize=8)
for ax in axes:
    ax.grid(alpha=0.3)
plt.show()

"""
Track irregularity: the PSD catalogue and a generated profile
=============================================================

Three spectra of the catalogue (``vbi psd``) against the spatial frequency, and one profile
drawn from the FRA class 6 spectrum between 1 m and 50 m wavelengths by the inverse FFT
(``vbi.track.irregularity.generate_profile``): what ``[irregularity] kind = "psd"`` puts under
the wheels. The sample's own one-sided periodogram lies about the spectrum it was drawn from.

Not shortened: pure numpy, a few milliseconds.
"""

import matplotlib.pyplot as plt
import numpy as np
from scipy.signal import periodogram

from vbi.track.irregularity import generate_profile
from vbi.track.psd import psd

omega = np.logspace(np.log10(2 * np.pi / 50.0), np.log10(2 * np.pi / 1.0), 200)  # [rad/m]
profile = generate_profile(
    "fra_class_6", length_m=400.0, spacing_m=0.05, wavelength_min_m=1.0,
    wavelength_max_m=50.0, seed=7,
)  # fmt: skip
spacing = profile.ds_m
z = profile.elevation_m
x = profile.s0_m + spacing * np.arange(z.size)
f_cyc, p_cyc = periodogram(z[:-1], fs=1.0 / spacing)  # per (cycle/m)
band = (f_cyc > 1 / 50.0) & (f_cyc < 1.0)

fig, axes = plt.subplots(2, 1, figsize=(7, 6.5), layout="constrained")
for name in ("fra_class_4", "fra_class_6", "german_low_interference"):
    axes[0].loglog(omega, psd(name, omega), label=name)
axes[0].loglog(
    2 * np.pi * f_cyc[band], p_cyc[band] / (2 * np.pi), ".", ms=2, color="0.5",
    label="periodogram of the sample below",
)  # fmt: skip
axes[0].set_xlabel("spatial frequency Ω [rad/m]")
axes[0].set_ylabel("one-sided PSD [m²/(rad/m)]")
axes[0].legend(fontsize=8)
axes[0].grid(alpha=0.3, which="both")
axes[1].plot(x, 1e3 * z, lw=0.6)
axes[1].set_xlim(0.0, 100.0)
axes[1].set_xlabel("distance along the track [m]")
axes[1].set_ylabel("vertical profile [mm]")
axes[1].set_title("a sample of FRA class 6, wavelengths 1-50 m (seed 7)")
axes[1].grid(alpha=0.3)
print(f"profile: {x.size} samples at {spacing:g} m, RMS {1e3 * z.std():.2f} mm")
plt.show()

"""
A finite-element line reduced by component mode synthesis, against its full FE model
====================================================================================

The library line ``seed003_mixed_line`` (``vbi bridge list``): straight 25 m, curved 20 m
(R = 100 m) and straight 25 m open-bottom steel box girders hanging from four inverted-L piers
on pinned and sliding bearings, built as a frame finite-element model. It is cut into seven
substructures (the three spans, floating, and the four piers with their bearings) and its
system modes are synthesized by seed 003's two-transformation method
(``bridges.reduction.reduce_line``, ``method = "paper"``, as ``[bridge] kind = "library"``
does) from 20 free-interface modes per substructure. The reference is the full FE model's own
eigen-solution (``method = "full"``). Drawn: the relative error of the first 20 frequencies
and the three vertical-bending modes of the running surface, CMS against FE.

Shortened: the coarse mesh (``coarse = True``) and 20 substructure modes; the scenarios use
the default mesh, 30 per substructure and 65-70 system modes. ``tests/bridges/test_line_cms.py``
measures the default mesh's frequencies below 30 Hz within 1.4e-7 of the full FE.
"""

import matplotlib.pyplot as plt
import numpy as np

from bridges.cms_result import mac
from bridges.reduction import reduce_line

N_MODES = 20
common = {"n_modes": N_MODES, "coarse": True, "cache": False}
cms = reduce_line("seed003_mixed_line", method="paper", substructure_modes=20, **common)
fe = reduce_line("seed003_mixed_line", method="full", **common)

error = np.abs(cms.frequencies_hz / fe.frequencies_hz - 1.0)
# MAC of each pair on the running surface's vertical and lateral motion
both = [np.vstack([m.vertical.values, m.lateral.values]) for m in (cms, fe)]
diagonal = np.diag(mac(*both))
print(f"max |f_CMS / f_FE - 1| over {N_MODES} modes: {error.max():.2e}")
print(f"max 1 - MAC (CMS mode i, FE mode i): {1.0 - diagonal.min():.1e}")
for i in range(6, 14):
    print(f"mode {i + 1:2d}: {fe.frequencies_hz[i]:7.3f} Hz  {fe.descriptions[i]}")

fig, axes = plt.subplots(2, 1, figsize=(7, 6.5), layout="constrained")
index = np.arange(1, N_MODES + 1)
axes[0].semilogy(index, np.maximum(error, 1e-16), "o", color="C3")
axes[0].set_xticks(index)
axes[0].set_xlabel("system mode")
axes[0].set_ylabel("|f_CMS / f_FE - 1| [-]")
axes[0].set_title(f"frequencies {fe.frequencies_hz[0]:.2f}-{fe.frequencies_hz[-1]:.2f} Hz")
s = fe.vertical.s_m
for k, i in enumerate(i for i, d in enumerate(fe.descriptions) if "vertical bending, 1" in d):
    ref = fe.vertical.values[:, i]
    shape = cms.vertical.values[:, i] * np.sign(cms.vertical.values[:, i] @ ref)
    scale = 1.0 / np.max(np.abs(ref))
    label = f"mode {i + 1}, {fe.frequencies_hz[i]:.2f} Hz: {fe.descriptions[i]}"
    axes[1].plot(s, scale * ref, "o", ms=3, color=f"C{k}", label=label)
    axes[1].plot(s, scale * shape, "-", lw=1.0, color=f"C{k}")
axes[1].set_xlabel("distance along the running surface [m] (markers: full FE; lines: CMS)")
axes[1].set_ylabel("vertical mode shape [-]")
axes[1].legend(fontsize=7)
for ax in axes:
    ax.grid(alpha=0.3)
plt.show()

"""Compiled evaluation of the bridge's stacked mode shapes at the contacts (numba).

:meth:`vbi.systems.modal_bridge.HermiteShapeTable.evaluate` interpolates the vertical, lateral
and torsional shapes of a 3D :class:`~vbi.systems.modal_bridge.ModalBridge` at every contact
once per change of the contact points. In numpy that is a gather of the interval rows of all
contacts (32 contacts x 4 coefficients x 3 directions x 65 modes), a batched matmul and a
transposed copy: about 150 us for the suspended monorail train, the largest Python cost of
its derivative. ``hermite_shapes`` is the same cubic Hermite interpolant and end tapers as
one compiled loop that writes the result in place (about 10 us); :func:`stacked_shapes` uses
it when numba is there and the table's own ``evaluate`` otherwise.

The weights are those of the numpy code (the same power basis and Hermite matrix), and the
sums over the four coefficients run in the same order, so the two agree to rounding (test:
``tests/vbi/test_tyre_kernels.py``).
"""

from __future__ import annotations

import numpy as np

from vbi.systems import tyre_kernels

_jit = tyre_kernels._jit


@_jit
def hermite_shapes(rows, grid, inner, hstep, hermite, taper, s, s_dot, n_blocks, n_modes):
    """Shapes and convective slopes ``[phi; s_dot dphi/ds]`` (2, n_blocks nc, n_modes).

    Parameters are the arrays of a :class:`~vbi.systems.modal_bridge.HermiteShapeTable`
    (``_rows``, ``s_m``, ``_inner``, ``_h``, the basis matrix, ``taper_m``) and the contacts'
    arc lengths ``s`` and rates ``s_dot`` (nc,).
    """
    nc = s.shape[0]
    bn = n_blocks * n_modes
    out = np.empty((2, n_blocks * nc, n_modes))
    w = np.empty(8)
    g0, g1 = grid[0], grid[grid.shape[0] - 1]
    for c in range(nc):
        sc, sd = s[c], s_dot[c]
        i = np.searchsorted(inner, sc, side="right")
        h = hstep[i]
        t = (sc - grid[i]) / h
        t2 = t * t
        t3 = t2 * t
        for col in range(8):
            w[col] = hermite[0, col] + t * hermite[1, col] + t2 * hermite[2, col]
            w[col] += t3 * hermite[3, col]
        r = sd / h
        for col in range(4, 8):
            w[col] *= r
        if sc < g0 or sc > g1:
            first = sc < g0
            ramp = 1.0 - ((g0 - sc) if first else (sc - g1)) / taper
            ramp = max(ramp, 0.0)
            rate = sd / taper if ramp > 0.0 else 0.0
            for col in range(8):
                w[col] = 0.0
            col = 0 if first else 2
            w[col] = ramp
            w[col + 4] = rate if first else -rate
        for b in range(n_blocks):
            row = b * nc + c
            for m in range(n_modes):
                j = b * n_modes + m
                v0 = w[0] * rows[i, j] + w[1] * rows[i, bn + j]
                v0 += w[2] * rows[i, 2 * bn + j]
                v0 += w[3] * rows[i, 3 * bn + j]
                v1 = w[4] * rows[i, j] + w[5] * rows[i, bn + j]
                v1 += w[6] * rows[i, 2 * bn + j]
                v1 += w[7] * rows[i, 3 * bn + j]
                out[0, row, m] = v0
                out[1, row, m] = v1
    return out


def stacked_shapes(table, s: np.ndarray, s_dot: np.ndarray, hermite: np.ndarray) -> np.ndarray:
    """:meth:`HermiteShapeTable.evaluate` of ``table`` at ``s`` [m] with rates ``s_dot`` [m/s],
    compiled when numba is there (``hermite``: the table's basis matrix, (4, 8)).

    Returns
    -------
    ndarray, (2, n_blocks nc, n_modes)
    """
    if not tyre_kernels.AVAILABLE:
        return table.evaluate(s, s_dot)
    return hermite_shapes(
        table._rows,
        table.s_m,
        table._inner,
        table._h,
        hermite,
        table.taper_m,
        np.ascontiguousarray(s, dtype=float),
        np.ascontiguousarray(s_dot, dtype=float),
        table.n_blocks,
        table.n_modes,
    )

"""What remains unexplained, with its character: where the residual sits (channels, times
against the axle positions, frequencies), and what no model of the declared family can
produce.

**Where** (:func:`where`): per passage and channel, the 0.25 s window of largest residual
energy, the axles on the bridge then (their positions from ``vehicle.start_m``, the speed, the
axle offsets and the registered shift), the fraction of the residual energy while no axle is
on the bridge (free vibration or a mismatch of the record's ends), and the residual PSD's
peak frequency.

**Forbidden by beam bending** (:func:`bending_check`): strain gauges on one beam measure
``eps = -z M / EI``. Under quasi-static point loads the bending moment of any beam (any
supports, continuity or end restraint) is linear in x between loads, so for three gauges at
``x1 < x2 < x3`` the combination::

    c = eps_2 - (x3 - x2) / (x3 - x1) eps_1 - (x2 - x1) / (x3 - x1) eps_3

vanishes whenever no axle is between ``x1`` and ``x3`` (Timoshenko and Gere, Mechanics of
Materials, sec. 4.4: ``dM/dx = V``, constant between point loads). No stiffness, mass,
support or load factor of the declared family can make it non-zero; a sensor gain, load
spreading over the gauges, the deck's dynamics or a gauge that does not see the beam's bending
can. For independent simply supported spans, moreover, the moment in a span with no axle on it
is zero (its own reactions carry nothing). Both are reported as RMS over the samples where
they apply, measured and model, relative to the measured strain's RMS there.

**The gauges weigh the train** (``weighing_area`` of :func:`bending_check`): with ``M'' =
-q`` the same combination is, at every instant, ``c = (-z / EI) int G(x) q(x) dx`` with ``G``
the tent of height ``(x2 - x1)(x3 - x2) / (x3 - x1)`` at ``x2``, zero outside ``[x1, x3]``
(the Green's function of the second difference). Over a whole passage from rest to rest each
axle ``P_i`` crosses the tent once at the speed ``v``, so::

    int c dt = (-z / EI) (x2 - x1)(x3 - x2) / 2 * sum_i P_i / v

whatever the supports, the continuity, the load spread (a spread keeps each axle's total) or
the deck's dynamics (its inertia load ``-m w_tt`` integrates to the change of momentum, zero
from rest to rest); a zero-phase low-pass keeps the area. The ratio of the record's area to
the model's (:func:`describe`, ``weighing_ratio``) is the factor on the axle loads the three
gauges see together: a ratio far from what the trains can carry (the loads of a unit are
known to about 10 %) says the gauges do not see the declared section's bending alike (a gain,
a fibre distance, a local effect at one gauge), which no support or load parameter can fix.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from vbi.loop.residual import PassageResidual
from vbi.scenario import Scenario

__all__ = ["axle_positions", "bending_check", "describe", "where"]

_STRAIN = re.compile(r"^bridge_(?P<name>.+)_strain$")


def axle_positions(
    offsets_m: ArrayLike,
    start_m: float,
    speed_mps: float,
    t: ArrayLike,
    shift_s: float = 0.0,
    *,
    direction: int = 1,
    length_m: float = 0.0,
) -> NDArray[np.float64]:
    """Positions [m] of the axles ``(n_t, n_axles)``: ``s = start + v (t - shift) - offset``;
    with ``direction = -1`` (``vehicle.direction``, entering at the far end of a bridge of
    length ``length_m``) ``length - s``."""
    tt = np.asarray(t, dtype=float)[:, None] - shift_s
    s = start_m + speed_mps * tt - np.asarray(offsets_m, dtype=float)[None, :]
    return s if direction >= 0 else length_m - s


def _offsets(scenario: Scenario, model: Any) -> np.ndarray | None:
    for attr in ("offsets_m", "contact_offsets_m"):
        v = getattr(model, attr, None)
        if v is not None:
            return np.asarray(v, dtype=float)
    return None


def where(
    residual: PassageResidual,
    positions: NDArray[np.float64] | None,
    bridge_length_m: float,
    *,
    window_s: float = 0.25,
) -> dict[str, dict[str, Any]]:
    """Per channel: the window of largest residual energy and the axles on the bridge then,
    the fraction of residual energy with no axle on the bridge, the residual's peak frequency.

    Parameters
    ----------
    residual : PassageResidual
    positions : ndarray (n, n_axles) or None
        Axle positions at the residual's sample times [m] (:func:`axle_positions`).
    bridge_length_m : float
        The bridge's length [m] (axles in ``[0, L]`` are on it).
    window_s : float
        Width of the moving window [s].
    """
    t = residual.aligned.time_s
    m = residual.aligned.measured.to_numpy(dtype=float)
    s = residual.aligned.simulated.to_numpy(dtype=float)
    r2 = (m - s) ** 2
    fs = residual.aligned.sample_rate_hz
    k = max(1, int(round(window_s * fs)))
    kernel = np.ones(k) / k
    on = None
    if positions is not None:
        on = np.any((positions >= 0.0) & (positions <= bridge_length_m), axis=1)
    out: dict[str, dict[str, Any]] = {}
    for j, ch in enumerate(residual.aligned.measured.columns):
        energy = np.convolve(r2[:, j], kernel, mode="same")
        i = int(np.argmax(energy))
        cr = residual.channels[ch]
        peak = float(cr.frequency_hz[1:][np.argmax(cr.psd_residual[1:])])
        row: dict[str, Any] = {
            "worst_time_s": float(t[i]),
            "worst_rms": float(math.sqrt(energy[i])),
            "residual_peak_hz": peak,
        }
        if positions is not None and on is not None:
            x = positions[i]
            row["axles_on_bridge_m"] = [
                round(float(v), 3) for v in x[(x >= 0) & (x <= bridge_length_m)]
            ]
            total = float(np.sum(r2[:, j]))
            row["fraction_off_bridge"] = float(np.sum(r2[~on, j]) / total) if total > 0 else 0.0
        out[str(ch)] = row
    return out


def bending_check(
    strain: ArrayLike,
    gauges_m: Sequence[float],
    positions: NDArray[np.float64],
    span_m: tuple[float, float] | None = None,
    dt_s: float | None = None,
) -> dict[str, float]:
    """The combinations of three gauges' strains that quasi-static beam bending forbids
    (module docstring).

    Parameters
    ----------
    strain : array_like (n, 3)
        Strains of the gauges at ``gauges_m`` (any order).
    gauges_m : sequence of 3 float
        Gauge positions [m].
    positions : ndarray (n, n_axles)
        Axle positions at the same samples [m].
    span_m : (start, end), optional
        The gauges' span, for independent simply supported spans (zero moment without an
        axle on it); None: not checked.
    dt_s : float, optional
        The sampling step [s]: the passage's ``int c dt`` (``weighing_area``, strain s) is
        returned too.

    Returns
    -------
    dict
        ``linear_rms`` (RMS of ``c`` where no axle is between the outer gauges),
        ``linear_ref_rms`` (RMS of the middle gauge there), ``linear_samples``; with
        ``span_m``: ``unloaded_rms`` (RMS over the gauges where no axle is on the span),
        ``unloaded_samples``; with ``dt_s``: ``weighing_area`` [s] (the module docstring's
        ``int c dt``, positive for downward loads seen by gauges below the neutral axis).
    """
    e = np.asarray(strain, dtype=float)
    order = np.argsort(np.asarray(gauges_m, dtype=float))
    x = np.asarray(gauges_m, dtype=float)[order]
    e = e[:, order]
    x1, x2, x3 = x
    c = e[:, 1] - (x3 - x2) / (x3 - x1) * e[:, 0] - (x2 - x1) / (x3 - x1) * e[:, 2]
    between = np.any((positions > x1) & (positions < x3), axis=1)
    free = ~between
    out = {
        "linear_rms": float(np.sqrt(np.mean(c[free] ** 2))) if free.any() else math.nan,
        "linear_ref_rms": float(np.sqrt(np.mean(e[free, 1] ** 2))) if free.any() else math.nan,
        "linear_samples": int(free.sum()),
    }
    if dt_s is not None:
        out["weighing_area"] = float(np.sum(c) * dt_s)
    if span_m is not None:
        lo, hi = span_m
        empty = ~np.any((positions >= lo) & (positions <= hi), axis=1)
        out["unloaded_rms"] = float(np.sqrt(np.mean(e[empty] ** 2))) if empty.any() else math.nan
        out["unloaded_samples"] = int(empty.sum())
    return out


def _strain_gauges(scenario: Scenario, residual: PassageResidual, columns: dict[str, str]):
    """Channels of ``bridge_<sensor>_strain`` columns with the sensor's position."""
    out = []
    for ch in residual.aligned.measured.columns:
        m = _STRAIN.match(columns.get(str(ch), ""))
        if m and m.group("name") in scenario.bridge.sensors_m:
            out.append((str(ch), float(scenario.bridge.sensors_m[m.group("name")])))
    return out


def describe(
    residual: PassageResidual,
    scenario: Scenario,
    model: Any,
    columns: dict[str, str],
    shift_s: float = 0.0,
    noise: dict[str, float] | None = None,
) -> dict[str, Any]:
    """The character of one passage's residual: :func:`where` per channel and, for three or
    more strain gauges on one span, :func:`bending_check` of the record and of the model.

    Parameters
    ----------
    residual : PassageResidual
    scenario : Scenario
        The passage's resolved scenario (its speed, start, sensors, spans).
    model : object
        The prepared vehicle (axle offsets: ``offsets_m`` or ``contact_offsets_m``).
    columns : dict
        ``{channel: model column}``.
    shift_s : float
        The registered shift [s].
    noise : dict, optional
        ``{channel: noise std}``: the forbidden combination's noise level is reported beside it.
    """
    t = residual.aligned.time_s
    offsets = _offsets(scenario, model)
    spans = list(getattr(scenario.bridge, "spans_m", ()) or ())
    length = float(sum(spans)) if spans else math.inf
    pos = None
    if offsets is not None:
        v = scenario.vehicle.speed_mps
        pos = axle_positions(
            offsets, scenario.vehicle.start_m, v, t, shift_s,
            direction=int(getattr(scenario.vehicle, "direction", 1)), length_m=length,
        )  # fmt: skip
    out: dict[str, Any] = {"where": where(residual, pos, length)}
    gauges = _strain_gauges(scenario, residual, columns)
    if pos is None or len(gauges) < 3 or not spans:
        return out
    edges = np.concatenate([[0.0], np.cumsum(spans)])
    by_span: dict[int, list[tuple[str, float]]] = {}
    for ch, x in gauges:
        k = int(np.clip(np.searchsorted(edges, x, side="right") - 1, 0, len(spans) - 1))
        by_span.setdefault(k, []).append((ch, x))
    checks = []
    independent = scenario.bridge.kind == "simply_supported"
    for k, group in by_span.items():
        if len(group) < 3:
            continue
        group = sorted(group, key=lambda g: g[1])
        trio = [group[0], group[len(group) // 2], group[-1]]
        names = [g[0] for g in trio]
        xs = [g[1] for g in trio]
        span = (float(edges[k]), float(edges[k + 1])) if independent else None
        dt = float(np.median(np.diff(t))) if len(t) > 1 else None
        meas = bending_check(residual.aligned.measured[names].to_numpy(float), xs, pos, span, dt)
        sim = bending_check(residual.aligned.simulated[names].to_numpy(float), xs, pos, span, dt)
        row = {"channels": names, "gauges_m": xs, "measured": meas, "model": sim}
        if dt is not None and sim["weighing_area"] != 0.0:
            row["weighing_ratio"] = meas["weighing_area"] / sim["weighing_area"]
        if noise:
            a = (xs[2] - xs[1]) / (xs[2] - xs[0])
            sig = [noise.get(n, 0.0) for n in names]
            row["noise_rms"] = float(math.sqrt(sig[1] ** 2 + (a * sig[0]) ** 2
                                               + ((1 - a) * sig[2]) ** 2))  # fmt: skip
        checks.append(row)
    if checks:
        out["bending"] = checks
    return out

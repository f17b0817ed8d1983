"""What the declared family can reach on the Lerelva records (issue 20), by a model written
separately from the package's: why the loop says "unexplained" and its target is xfailed.

A quasi-static numpy/scipy model of the instrumented stringer, with its own beam elements, its
own load spread and its own fit (no import from ``vbi`` or ``bridges``): the 4.0 m approach
span and the six 4.17 m panels as one Euler-Bernoulli line (E I = 2.1e11 x 8.05e-4 N m^2,
bottom fibre 0.32 m), pinned at the abutments, with

- ``c``: the rotational continuity over the five intermediate cross-beams (a spring between
  the rotations either side, as a fixity factor ``f``: ``k = 3 EI f / (L (1 - f))``);
- ``c0``: the same over the end cross-beam at x = 0 (towards the approach span);
- ``kv``: the cross-beams' vertical flexibility (a spring under each intermediate support);
- ``Ls``: the rail's spread of each axle (Hetenyi's kernel ``exp(-|x|/Ls)(cos + sin)(|x|/Ls)``);
- per passage: the arrival shift and a load factor per car (light, heavy).

Each passage's strains are the influence lines of unit loads convolved with the train,
low-passed at 20 Hz (Butterworth order 4, forward and backward) as the dataset asks, and
compared by each channel's relative RMS error with the dataset's noise removed (the loop's
time form). The shared parameters are fitted to two passages, and the third is scored with
only its own shift and car loads fitted: leave one passage out, as the loop's hold-out.

Measured (2026-12-24, the best of three starts): the family leaves 0.25-0.33 of each left-out
passage's declared sum of e_c^2 (the target is 0.25), and 0.15-0.20 only if s1 reads 1.33-1.35
times what the beam's bending gives it; fitted to all three passages, e_all 0.187-0.197 per
passage against the declared 0.32-0.38, the mid-panel gauge s1 the worst at 0.21-0.25 relative
RMS. The same combination of the three records that beam bending fixes (``s1 - (s2 + s3) / 2``,
whose time integral weighs the train whatever the supports and the spread: vbi.loop.character)
is 2.9-3.4 times the model's.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spl
from scipy.optimize import least_squares
from scipy.signal import butter, sosfiltfilt

DATASET = next(
    (
        root / "shared" / "datasets" / "lerelva_stringer"
        for root in (Path(__file__).resolve().parents[4], Path("/work"))
        if (root / "shared" / "datasets" / "lerelva_stringer").is_dir()
    ),
    Path("../shared/datasets/lerelva_stringer"),
)
pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(not DATASET.is_dir(), reason=f"real dataset not found at {DATASET}"),
]

EI, Z, PANEL, H = 2.1e11 * 8.05e-4, 0.32, 4.17, 4.17 / 40  # N m^2, m, m, element [m]
X = np.concatenate([np.arange(-4.0, 0.0, 0.1), np.arange(0.0, 6 * PANEL + H / 2, H)])
SUPPORTS = [-4.0] + [k * PANEL for k in range(7)]
LIGHT, HEAVY = 46597.5, 71490.375  # N, half tare axles (dataset.toml)
# behind the first axle [m], light car first: the README's spacings 2.5, 14.0, 2.5, 5.125,
# 2.55, 13.975, 2.5 m; heavy car first: 43.15 m less these, reversed
OFFSETS = np.array([0.0, 2.5, 16.5, 19.0, 24.125, 26.675, 40.65, 43.15])
# name, speed [m/s], first axle at t = 0 [m], light car first, gauges (x in the physical
# frame: train4 and train6 enter at the far end, heavy car first; dataset.toml mirrors them)
PASSAGES = (
    ("train3", 20.99, -48.061, True),
    ("train4", 21.7276, 25.02 + 31.426, False),
    ("train6", 16.83, 25.02 + 5.92, False),
)
GAUGES = (2.085, 1.085, 3.085)  # s1, s2, s3 [m]
NOISE = np.array([8e-07, 1.5e-06, 1.9e-06])  # dataset.toml's noise_rms
SOS = butter(4, 20.0, fs=1024.0, output="sos")


def _records():
    out = {}
    for name, *_ in PASSAGES:
        d = np.loadtxt(DATASET / f"{name}.csv", delimiter=",", skiprows=1)
        out[name] = (d[:, 0], sosfiltfilt(SOS, d[:, 1:], axis=0))
    return out


def _fixity(f: float, length: float) -> float:
    f = min(max(f, 0.0), 1.0 - 1e-9)
    return 3.0 * EI * f / (length * (1.0 - f))


def influence_lines(c0: float, c: float, log_kv: float | None) -> np.ndarray:
    """Strain at the three gauges per newton of a downward load at each node of ``X``."""
    n = X.size
    sup = [int(np.argmin(np.abs(X - s))) for s in SUPPORTS]
    right = {s: 2 * n + j for j, s in enumerate(sup[1:-1])}  # rotation right of a hinge
    ndof = 2 * n + len(right)
    rows, cols, vals = [], [], []
    for e in range(n - 1):
        h = X[e + 1] - X[e]
        ke = EI / h**3 * np.array([
            [12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
            [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h],
        ])  # fmt: skip
        dofs = [2 * e, right.get(e, 2 * e + 1), 2 * e + 2, 2 * e + 3]
        for i in range(4):
            rows += dofs
            cols += [dofs[i]] * 4
            vals += list(ke[:, i])
    k = sp.coo_matrix((vals, (rows, cols)), shape=(ndof, ndof)).tolil()
    for j, (s, r) in enumerate(right.items()):
        kc = _fixity(c0 if j == 0 else c, PANEL)
        left = 2 * s + 1
        k[left, left] += kc
        k[r, r] += kc
        k[left, r] -= kc
        k[r, left] -= kc
    fixed = [2 * sup[0], 2 * sup[1], 2 * sup[-1]]  # abutments and the end cross-beam
    for s in sup[2:-1]:
        if log_kv is None:
            fixed.append(2 * s)
        else:
            k[2 * s, 2 * s] += 10.0**log_kv
    free = np.setdiff1d(np.arange(ndof), fixed)
    f = np.zeros((ndof, n))
    f[2 * np.arange(n), np.arange(n)] = -1.0
    u = np.zeros_like(f)
    u[free] = spl.splu(k.tocsc()[free][:, free]).solve(f[free])
    lines = []
    for xs in GAUGES:  # curvature from the element's cubic: w'' (B . u)
        e = int(np.searchsorted(X, xs) - 1)
        h = X[e + 1] - X[e]
        xi = (xs - X[e]) / h
        b = np.array([(-6 + 12 * xi) / h**2, (-4 + 6 * xi) / h, (6 - 12 * xi) / h**2,
                      (-2 + 6 * xi) / h])  # fmt: skip
        lines.append(Z * (b @ u[[2 * e, right.get(e, 2 * e + 1), 2 * e + 2, 2 * e + 3]]))
    return np.array(lines)


def spread(lines: np.ndarray, ls: float) -> np.ndarray:
    """The lines under loads spread by Hetenyi's kernel of length ``ls`` [m] (0: points)."""
    if ls < 1e-3:
        return lines
    u = np.arange(-4 * ls, 4 * ls + H / 2, H)
    w = np.exp(-np.abs(u) / ls) * (np.cos(np.abs(u) / ls) + np.sin(np.abs(u) / ls))
    w /= w.sum()
    return np.stack([np.convolve(r, w, mode="same") for r in lines])


def strains(passage, t, lines, shift, light, heavy):
    """The three gauges' low-passed strains of a passage at the times ``t`` [s]."""
    _, v, start, light_first = passage
    direction = 1.0 if light_first else -1.0
    loads = np.array([LIGHT * light] * 4 + [HEAVY * heavy] * 4)
    offsets = OFFSETS
    if not light_first:
        loads, offsets = loads[::-1], OFFSETS[-1] - OFFSETS[::-1]
    out = np.zeros((t.size, 3))
    for p, o in zip(loads, offsets, strict=True):
        x = start + direction * (v * (t - shift) - o)
        out += p * np.column_stack([np.interp(x, X, r, left=0, right=0) for r in lines])
    return sosfiltfilt(SOS, out, axis=0)


def errors(model, record):
    """Per channel ``e_c^2 = (<(m - s)^2> - sigma^2) / (<m^2> - sigma^2)`` (the loop's)."""
    num = np.mean((record - model) ** 2, axis=0) - NOISE**2
    return np.maximum(num / (np.mean(record**2, axis=0) - NOISE**2), 0.0)


SHARED = {"c0": (0.0, 0.0, 0.999), "c": (0.32, 0.0, 0.999), "kv": (8.3, 6.0, 11.0),
          "ls": (0.9, 0.0, 3.0)}  # fmt: skip


def fit(records, passages, shared=None, start=None, gain=False):
    """Least squares over the shared parameters (unless given) and each passage's shift and
    car load factors; returns (shared, per passage). ``gain``: s1's reading times a shared
    factor ``g1`` (the last shared parameter), a gauge that reads ``g1`` times its bending."""
    names = list(SHARED) + (["g1"] if gain else [])
    n = 0 if shared is not None else len(names)
    s0 = start or {k: v[0] for k, v in SHARED.items()}
    cache = {}

    def lines_of(th):
        key = tuple(np.round(th, 9))
        if key not in cache:
            d = dict(zip(names, th, strict=True))
            lines = spread(influence_lines(d["c0"], d["c"], d["kv"]), d["ls"])
            cache[key] = lines * np.array([[d.get("g1", 1.0)], [1.0], [1.0]])
        return cache[key]

    def residual(q):
        th = q[:n] if shared is None else shared
        lines = lines_of(th)
        out = []
        for i, p in enumerate(passages):
            t, rec = records[p[0]]
            sh, lf_l, lf_h = q[n + 3 * i : n + 3 * i + 3]
            m = strains(p, t, lines, sh, lf_l, lf_h)
            out.append(((m - rec) / np.sqrt(np.mean(rec**2, axis=0))).ravel() / np.sqrt(t.size))
        return np.concatenate(out)

    box = {**SHARED, "g1": (1.0, 0.5, 2.0)}
    q0 = ([s0.get(k, box[k][0]) for k in names] if n else []) + [0.0, 1.0, 1.0] * len(passages)
    lo = ([box[k][1] for k in names] if n else []) + [-0.05, 0.5, 0.5] * len(passages)
    hi = ([box[k][2] for k in names] if n else []) + [0.05, 2.0, 2.0] * len(passages)
    q = least_squares(residual, q0, bounds=(lo, hi), diff_step=1e-3).x
    th = q[:n] if shared is None else np.asarray(shared)
    return th, [q[n + 3 * i : n + 3 * i + 3] for i in range(len(passages))]


def lines_for(shared, gain: bool = False) -> np.ndarray:
    """The gauges' lines of the fitted shared parameters (``fit``'s order)."""
    d = dict(zip([*SHARED, *(["g1"] if gain else [])], shared, strict=True))
    lines = spread(influence_lines(d["c0"], d["c"], d["kv"]), d["ls"])
    return lines * np.array([[d.get("g1", 1.0)], [1.0], [1.0]])


def left_out_ratios(gain: bool = False):
    """Per passage: its sum of e_c^2 with the shared parameters fitted on the other two (the
    best of three starts) over the declared model's (its shift fitted); and those fits."""
    records = _records()
    declared_lines = influence_lines(0.0, 0.0, None)
    starts = ({}, {"c": 0.13, "ls": 0.9}, {"c": 0.6, "ls": 0.5, "kv": 9.0})
    ratios, fits = {}, {}
    for k, held in enumerate(PASSAGES):
        t, rec = records[held[0]]
        # the declared model: six simply supported panels (no continuity, rigid cross-beams,
        # point loads, declared loads), its shift fitted
        best = min(
            (
                least_squares(
                    lambda s, held=held, t=t, rec=rec: (
                        strains(held, t, declared_lines, s[0], 1.0, 1.0) - rec
                    ).ravel(),
                    [s0],
                    bounds=([-0.05], [0.05]),
                )
                for s0 in (-0.01, 0.0, 0.01)
            ),
            key=lambda r: r.cost,
        )
        declared = errors(strains(held, t, declared_lines, best.x[0], 1.0, 1.0), rec).sum()
        training = [p for j, p in enumerate(PASSAGES) if j != k]
        after = np.inf
        for s in starts if not gain else starts[1:2]:
            start = {key: v[0] for key, v in SHARED.items()} | s
            shared, _ = fit(records, training, start=start, gain=gain)
            _, (q,) = fit(records, [held], shared=shared, gain=gain)
            e = errors(strains(held, t, lines_for(shared, gain), *q), rec).sum()
            if e < after:
                after, fits[held[0]] = e, shared
        ratios[held[0]] = after / declared
    print("left-out sum e_c^2 over the declared:", {k: round(v, 3) for k, v in ratios.items()})
    return ratios, fits


def test_no_beam_of_the_declared_family_halves_the_error_on_a_left_out_passage():
    ratios, _ = left_out_ratios()
    # measured 0.297, 0.327, 0.254 (train3, train4, train6; 82 s): the target, half
    # the error, is 0.25 of the sum of e_c^2: the family nearly reaches it on train6 only.
    # Fitted to all three passages, the three starts end at continuity 0.30-0.53, cross-beam
    # springs 1.3e8-7.8e8 N/m, spreads 1.0-1.2 m and car loads 1.06-1.80 times the tare
    # (e_all 0.187-0.225 per passage): local optima of a shallow valley
    assert min(ratios.values()) > 0.2, ratios
    assert sum(ratios.values()) / len(ratios) > 0.25, ratios


def test_the_family_halves_it_only_if_the_mid_panel_gauge_reads_a_third_high():
    # the same with s1's reading times a shared g1: fitted without each passage g1 is 1.353,
    # 1.351, 1.334 and every left-out passage keeps 0.15-0.20 of its declared sum of e_c^2
    # (measured 0.191, 0.197, 0.146 for train3, train4, train6; 8 s; the loop's own model at
    # its fit without the gain: 0.346, 0.346, 0.275): beyond a bonded foil gauge's calibration
    # (5 %) unless s1's gauge factor or bridge completion differ from the others' (the README:
    # not recorded). Stable over the subsets, such a gain would carry over to another train:
    # the held-back passages decide
    ratios, fits = left_out_ratios(gain=True)
    assert max(ratios.values()) < 0.25, ratios
    gains = [f[-1] for f in fits.values()]
    print("g1 fitted without each passage:", [round(float(g), 3) for g in gains])
    assert all(1.25 < g < 1.45 for g in gains), gains

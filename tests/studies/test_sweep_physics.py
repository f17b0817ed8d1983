"""A speed sweep of a moving force over the simply supported beam (the study file
studies/moving_force_speed.toml), run by the sweep engine and checked against the analytic
solution (issue 12: a physics number of the engine's table).

Beam: the bundled moving_force case (L = 25 m, EI = 3.5e10 x 1.3901 N m^2, mu = 18358 kg/m,
undamped, first frequency f1 = 4.09 Hz), P = 56407.5 N, 5 modes, radau3 at 2 ms. The force
crosses the whole span at 9, 18, 36 and 72 km/h, i.e. speed parameters
alpha = v / (2 f1 L) = 0.012, 0.024, 0.049, 0.098 (Fryba 1999, eq. 1.32).

References
----------
Fryba, L. (1999). Vibration of Solids and Structures under Moving Loads, 3rd ed.: eq. 1.29
(undamped modal series of the moving force) and sec. 1.3 (the dynamic coefficient grows from
1 as alpha grows from 0, about 1 + alpha for small alpha).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from studies.sweep_run import run_study
from studies.sweep_spec import load_study
from studies.sweep_store import read_series

STUDY = Path(__file__).resolve().parents[2] / "studies" / "moving_force_speed.toml"
L, E, I, MU, P = 25.0, 3.5e10, 1.3901, 18358.0, 56407.5
N_MODES = 5
SPEEDS_KMH = [9.0, 18.0, 36.0, 72.0]
DISP = "bridge_midspan_min_displacement_m"
COLUMN = "bridge_span1_midspan_displacement_m"
#: mid-span deflection of the static point load at mid-span, P L^3 / (48 E I) (Euler-Bernoulli)
STATIC_M = P * L**3 / (48 * E * I)
F1_HZ = np.pi / (2 * L**2) * np.sqrt(E * I / MU)


def fryba_midspan(t: np.ndarray, v: float, n_terms: int) -> np.ndarray:
    """Mid-span deflection (upward positive) of the undamped beam under P moving at v
    (Fryba 1999, eq. 1.29), first ``n_terms`` modes: the modal model's exact solution."""
    n = np.arange(1, n_terms + 1)
    w = (n * np.pi / L) ** 2 * np.sqrt(E * I / MU)
    om = n * np.pi * v / L
    q = -(2 * P / (MU * L)) / (w**2 - om**2) * (
        np.sin(np.outer(t, om)) - (om / w) * np.sin(np.outer(t, w))
    )  # fmt: skip
    return q @ np.sin(n * np.pi / 2)


def _sweep(tmp_path):
    study = load_study(STUDY)  # the study file a user runs, as it is
    assert study.keys == ("vehicle.speed_kmh",) and list(study.parameters[0].values) == SPEEDS_KMH
    assert study.scenario.bridge.n_modes == N_MODES and COLUMN in study.series
    out = tmp_path / "out"
    return out, run_study(study, out, quiet=True)


def test_the_speed_sweep_against_fryba_and_the_static_limit(tmp_path):
    # one test (one run of the study): every case against the series, then the trend
    sweep = _sweep(tmp_path)
    _every_case_follows_fryba_series(sweep)
    _static_limit_and_the_dynamic_increment(sweep)


def _every_case_follows_fryba_series(sweep) -> None:
    out, table = sweep
    assert (table.status == "done").all()
    errors, peaks = [], []
    for v_kmh, key, peak in zip(table["vehicle.speed_kmh"], table.key, table[DISP], strict=True):
        v = v_kmh / 3.6
        s = read_series(out, key)[COLUMN]
        t = s.index.to_numpy()
        assert t[-1] == pytest.approx(L / v)  # the run ends when the force leaves the span
        ref = fryba_midspan(t, v, N_MODES)
        errors.append(np.max(np.abs(s.to_numpy() - ref)) / STATIC_M)
        peaks.append(abs(peak / ref.min() - 1))
    print(f"max error of the history / static deflection: {np.array(errors)}")
    print(f"relative error of the peak: {np.array(peaks)}")
    # measured (2026-12-16) 5.3e-5 .. 1.5e-4 of the static deflection on the history (radau3
    # at 2 ms, the error grows with the speed) and 1.6e-5 .. 3.5e-5 on the peak; 3x
    assert max(errors) < 4.5e-4
    assert max(peaks) < 1e-4


def _static_limit_and_the_dynamic_increment(sweep) -> None:
    _, table = sweep
    v = table["vehicle.speed_kmh"].to_numpy() / 3.6
    alpha = v / (2 * F1_HZ * L)
    ratio = -table[DISP].to_numpy() / STATIC_M  # the dynamic coefficient
    print(f"alpha {alpha}, dynamic coefficient {ratio}")
    # Fryba sec. 1.3: above 1 and growing with alpha (monotonic for alpha < 0.1), about
    # 1 + alpha: measured increments 0.91, 0.86, 0.88, 1.01 alpha
    assert np.all(np.diff(ratio) > 0)
    assert np.all((ratio - 1 > 0.8 * alpha) & (ratio - 1 < 1.05 * alpha))
    # the static limit: the two slowest crossings extrapolated linearly to alpha = 0 give
    # P L^3 / (48 E I) within the 5-mode truncation of the static deflection
    # (sum over odd n <= 5 of 1/n^4 against pi^4 / 96: -0.11 %) and the curvature of
    # ratio(alpha): measured +0.13 % (2026-12-16); 3x
    static = ratio[0] - alpha[0] * (ratio[1] - ratio[0]) / (alpha[1] - alpha[0])
    print(f"extrapolated static deflection / (P L^3 / 48 E I) = {static:.5f}")
    assert abs(static - 1.0) < 4.5e-3

"""The mode-count and time-step studies on the sweep engine (issue 12 part 4): a study of
``bridge.n_modes`` or ``simulation.time_step_s`` run by the engine and tabulated by
:func:`studies.convergence.mode_convergence` / :func:`step_convergence` gives the very numbers
of :func:`mode_count_study` / :func:`time_step_study` (the same resolved cases).

Physics of the fast test: the mid-span peak of a force P crossing the simply supported beam
(36 km/h) with 1, 3 and 5 modes, against the modal model's exact solution with as many terms
(Fryba 1999 eq. 1.29). Near the static limit the modal mid-span deflection with the odd modes
up to N is (2 P L^3 / (pi^4 E I)) S(N), S(N) = sum over odd n <= N of 1 / n^4, so 1 mode falls
short of 5 by about 1 - S(1) / S(5) = 1.38 % and 3 modes by 0.16 %.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from studies.convergence import (
    mode_convergence,
    mode_count_study,
    step_convergence,
    time_step_study,
)
from studies.sweep_run import run_study
from studies.sweep_spec import load_study

STUDIES = Path(__file__).resolve().parents[2] / "studies"
DISP = "bridge_midspan_min_displacement_m"
L, E, I, MU, P = 25.0, 3.5e10, 1.3901, 18358.0, 56407.5


def fryba_midspan(t: np.ndarray, v: float, n_terms: int) -> np.ndarray:
    """Mid-span deflection (upward positive) of the undamped beam under P moving at v, first
    ``n_terms`` modes (Fryba 1999, eq. 1.29)."""
    n = np.arange(1, n_terms + 1)
    w = (n * np.pi / L) ** 2 * np.sqrt(E * I / MU)
    om = n * np.pi * v / L
    q = -(2 * P / (MU * L)) / (w**2 - om**2) * (
        np.sin(np.outer(t, om)) - (om / w) * np.sin(np.outer(t, w))
    )  # fmt: skip
    return q @ np.sin(n * np.pi / 2)


def test_mode_study_on_the_engine_equals_mode_count_study(tmp_path, write_study):
    fixed = (
        '"vehicle.speed_kmh" = 36.0\n"simulation.time_step_s" = 2e-3\n'
        '"simulation.output_rate_hz" = 500.0\n'
    )
    path = write_study(tmp_path, '"bridge.n_modes" = [1, 3, 5]', fixed=fixed)
    study = load_study(path)
    engine = mode_convergence(run_study(study, tmp_path / "out", quiet=True), study.summary)
    direct = mode_count_study(study.scenario, n_modes=(1, 3, 5), quantities=study.summary)
    pd.testing.assert_frame_equal(engine, direct, check_exact=True)
    v = 36.0 / 3.6
    t = np.arange(0.0, L / v + 1e-9, 2e-3)  # the 500 Hz samples of the runs
    exact = np.array([fryba_midspan(t, v, n).min() for n in (1, 3, 5)])
    expected = np.abs(exact - exact[-1]) / abs(exact[-1])
    measured = engine[f"{DISP}:rel_change"].to_numpy()
    print(f"rel. change to 5 modes: {measured}, Fryba series {expected}")
    # measured (2026-12-16) deviations 1.8e-5 (1 mode) and 1.6e-6 (3 modes) absolute
    # (radau3 at 2 ms against the series at the same samples); 3x
    np.testing.assert_allclose(measured, expected, atol=5.5e-5)
    s = np.cumsum([1.0, 3.0**-4, 5.0**-4])
    static = 1.0 - s / s[-1]  # 1.375 %, 0.158 %: the dynamic part (alpha = 0.049) lowers them
    assert np.all(measured[:2] < static[:2]) and np.all(measured[:2] > 0.8 * static[:2])


@pytest.mark.slow  # the shipped bogie study files in full, twice each: 20 runs of 3 s
def test_the_shipped_bogie_studies_on_the_engine(tmp_path):
    modes = load_study(STUDIES / "modes_bogie3d.toml")
    table = mode_convergence(run_study(modes, tmp_path / "modes", quiet=True), modes.summary)
    direct = mode_count_study(
        modes.scenario, n_modes=modes.parameters[0].values, quantities=modes.summary
    )
    pd.testing.assert_frame_equal(table, direct, check_exact=True)
    # tests/studies/test_convergence.py: 65 -> 80 modes changes the bridge peaks by < 0.15 %
    for q in modes.summary[:2]:
        assert table.loc[65, f"{q}:rel_change"] < 1.5e-3
    steps = load_study(STUDIES / "steps_bogie3d.toml")
    table = step_convergence(run_study(steps, tmp_path / "steps", quiet=True), steps.summary)
    # Kutta's RK3 is third order (Hairer, Norsett & Wanner, Solving ODEs I, sec. II.1);
    # test_convergence.py measured 3.018 and 3.036 on the two bridge peaks
    for q, tol in zip(steps.summary[:2], (0.06, 0.12), strict=True):
        assert abs(table[f"{q}:order"].iloc[-1] - 3.0) < tol
    direct = time_step_study(
        steps.scenario, steps=steps.parameters[0].values, quantities=steps.summary
    )
    pd.testing.assert_frame_equal(table, direct, check_exact=True)

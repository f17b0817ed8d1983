"""`vbi vehicle modes SCENARIO`: the natural modes of any scenario's vehicle on a rigid track.

Reference: the matrix route of :mod:`vbi.frequency.linear_system` (the coach of seed 002 on a
rigid track, its Hertz contacts linearized at the static loads, written from the matrices):
the eigenvalues of its first-order matrix give ``|lambda| / 2 pi`` and ``-Re lambda / |lambda|``
of every oscillatory mode.
"""

from pathlib import Path

import numpy as np
import pytest

from vbi.cli import main
from vbi.frequency.linear_system import rigid_track_model, state_space
from vbi.linearize import scenario_modes
from vbi.scenario import load_scenario
from vehicles.coach_seed002 import CoachParameters, coach_seed002_vertical

EXAMPLES = Path(__file__).resolve().parents[2] / "vbi" / "examples"


def test_linear_kind_modes_equal_the_matrix_route():
    table = scenario_modes(load_scenario(EXAMPLES / "coach_seed002_45kmh.toml"))
    a, _, _, _ = state_space(rigid_track_model(coach_seed002_vertical(CoachParameters())))
    lam = np.linalg.eigvals(a)
    lam = lam[(lam.imag > 0) & (np.abs(lam) / (2 * np.pi) <= 25.0)]
    lam = lam[np.argsort(np.abs(lam))]
    assert len(table) == lam.size
    # central differences of the Diagram (vbi.frequency.state_space): 4.3e-8 on the
    # eigenvalues (tests/vbi/frequency/test_frequency_linearize.py); the same bound here
    np.testing.assert_allclose(table["frequency_hz"], np.abs(lam) / (2 * np.pi), rtol=1.5e-7)
    np.testing.assert_allclose(table["damping_ratio"], -lam.real / np.abs(lam), rtol=0, atol=1.5e-7)


def test_command_prints_the_table_of_a_scenario(capsys):
    assert main(["vehicle", "modes", "coach_seed002_45kmh", "--max-frequency", "3"]) == 0
    out = capsys.readouterr().out
    assert "coach_seed002_45kmh (coach_seed002) on a rigid track" in out
    table = scenario_modes(
        load_scenario(EXAMPLES / "coach_seed002_45kmh.toml"), max_frequency_hz=3.0
    )
    for f in table["frequency_hz"]:
        assert f"{f:.3f}" in out
    with pytest.raises(SystemExit, match="--max-frequency 0: must be above 0 Hz"):
        main(["vehicle", "modes", "coach_seed002_45kmh", "--max-frequency", "0"])

"""Study files of the sweep tests: the bundled moving_force beam (L = 25 m, EI = 3.5e10 x
1.3901 N m^2, 18358 kg/m, P = 56407.5 N) with few modes and short runs."""

from __future__ import annotations

from pathlib import Path

import pytest

#: the grid of the small test study: speeds [km/h] x bridge damping ratios
GRID = '"vehicle.speed_kmh" = [36.0, 72.0]\n"bridge.damping_ratio" = [0.0, 0.02]'

BASE = """
scenario = "moving_force"
design = "{design}"

[set]
{fixed}
[outputs]
summary = ["bridge_midspan_min_displacement_m", "bridge_midspan_max_abs_acceleration_mps2"]
"""


def _write(
    folder: Path,
    parameters: str = GRID,
    *,
    design: str = "grid",
    duration: float = 0.2,
    extra: str = "",
    name: str = "study.toml",
    fixed: str | None = None,
) -> Path:
    path = Path(folder) / name
    if fixed is None:
        fixed = f'"bridge.n_modes" = 5\n"simulation.duration_s" = {duration}\n{extra}'
    text = BASE.format(design=design, fixed=fixed)
    path.write_text(text + "\n[parameters]\n" + parameters + "\n")
    return path


@pytest.fixture
def write_study():
    """``write_study(folder, parameters=GRID, *, design, duration, extra, fixed)`` -> the study
    file (``extra``: more lines of the ``[set]`` table; ``fixed``: the whole table instead)."""
    return _write

"""The three execution back-ends of the sweep engine give identical tables (issue 12 part 2).

Every back-end runs :func:`studies.sweep_run.compute_case` on the same resolved scenario, each
worker building its own Diagram, so the numbers must be equal to the last bit (the same
floating-point operations in the same order): exact equality of every numeric column and of
the stored time series. Four cases of the moving_force beam (5 modes, 0.2 s).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from studies.sweep_run import run_study
from studies.sweep_spec import load_study
from studies.sweep_store import read_series

SERIES = 'series = ["bridge_span1_midspan_displacement_m", "contact_axle1_deck_force_N"]\n'


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    folder = tmp_path_factory.mktemp("backends")
    path = folder / "study.toml"
    path.write_text(
        'scenario = "moving_force"\n[set]\n"bridge.n_modes" = 5\n"simulation.duration_s" = 0.2\n'
        '[parameters]\n"vehicle.speed_kmh" = [36.0, 72.0]\n"bridge.damping_ratio" = [0.0, 0.02]\n'
        '[outputs]\nsummary = ["bridge_midspan_min_displacement_m", '
        '"bridge_midspan_max_abs_acceleration_mps2", "contact_max_force_N"]\n' + SERIES
    )
    return load_study(path)


@pytest.fixture(scope="module")
def serial(study, tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    return out, run_study(study, out, quiet=True)


def _same(a: tuple, b: tuple) -> None:
    (out_a, ta), (out_b, tb) = a, b
    numeric = [c for c in ta.columns if c != "wall_time_s"]
    assert (ta.status == "done").all()
    pd.testing.assert_frame_equal(ta[numeric], tb[numeric], check_exact=True)
    for key in ta.key:
        sa, sb = read_series(out_a, key), read_series(out_b, key)
        assert len(sa) == 201  # 0.2 s at the 1 kHz output rate
        np.testing.assert_array_equal(sa.to_numpy(), sb.to_numpy())


def test_process_pool_equals_serial(study, serial, tmp_path):
    out = tmp_path / "processes"
    _same(serial, (out, run_study(study, out, backend="processes", workers=2, quiet=True)))


def test_dask_local_cluster_equals_serial(study, serial, tmp_path):
    pytest.importorskip("dask.distributed")
    out = tmp_path / "dask"
    _same(serial, (out, run_study(study, out, backend="dask", workers=2, quiet=True)))

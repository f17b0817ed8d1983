"""The sweep engine (issue 12 part 1): resume after a kill, corrupt case files, failed cases,
the tidy table and its xarray form.

The cases are the bundled moving_force beam with 5 modes for 0.2 s (0.1 s of wall time each).
The simulations are counted by wrapping :func:`vbi.simulate.simulate` (the serial back-end
calls it in this process).
"""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pandas as pd
import pytest

import vbi.simulate
from studies.sweep_run import run_study
from studies.sweep_spec import load_study
from studies.sweep_store import DamagedCaseWarning, case_path, read_case
from studies.sweep_table import load_table, to_xarray

DISP = "bridge_midspan_min_displacement_m"
ACC = "bridge_midspan_max_abs_acceleration_mps2"
SPEEDS_KMH = (36.0, 72.0)
DAMPING = (0.0, 0.02)


class Crash(Exception):
    """A simulated kill of the study (raised from the case callback)."""


@pytest.fixture
def counted(monkeypatch):
    """The scenarios simulated, in order."""
    calls = []
    real = vbi.simulate.simulate

    def counting(*, scenario, **kw):
        calls.append(scenario)
        return real(scenario=scenario, **kw)

    monkeypatch.setattr(vbi.simulate, "simulate", counting)
    return calls


def _numeric(table: pd.DataFrame) -> pd.DataFrame:
    return table.drop(columns=["wall_time_s"])


def test_kill_and_resume_computes_every_case_once(tmp_path, counted, write_study):
    study = load_study(write_study(tmp_path))
    reference = run_study(study, tmp_path / "uninterrupted", quiet=True)
    assert len(counted) == 4 and (reference.status == "done").all()
    counted.clear()

    seen = []

    def crash_after_two(record):
        seen.append(record["key"])
        if len(seen) == 2:
            raise Crash

    out = tmp_path / "killed"
    with pytest.raises(Crash):
        run_study(study, out, quiet=True, on_case=crash_after_two)
    assert len(counted) == 2
    partial = load_table(out)
    assert list(partial.status) == ["done", "done", "pending", "pending"]
    table = run_study(study, out, quiet=True)  # the restart
    assert len(counted) == 4  # the two finished cases were not computed again
    assert len({id(s) for s in counted}) == 4
    assert sorted(c.vehicle.speed_kmh for c in counted) == sorted(2 * list(SPEEDS_KMH))
    pd.testing.assert_frame_equal(_numeric(table), _numeric(reference))
    # a third run computes nothing and reads the same table back from the Parquet file
    again = run_study(study, out, quiet=True)
    assert len(counted) == 4
    pd.testing.assert_frame_equal(_numeric(again), _numeric(reference))
    pd.testing.assert_frame_equal(
        _numeric(pd.read_parquet(out / "results.parquet")), _numeric(reference)
    )


@pytest.mark.parametrize(
    "damage",
    ["truncate", "not_json", "wrong_key", "missing_field", "edited_value"],
)
def test_a_damaged_case_file_is_recomputed(tmp_path, counted, damage, write_study):
    study = load_study(write_study(tmp_path))
    out = tmp_path / "out"
    first = run_study(study, out, quiet=True)
    counted.clear()
    key = first.key[1]
    path = case_path(out, key)
    text = path.read_text()
    record = json.loads(text)
    if damage == "truncate":
        path.write_text(text[: len(text) // 2])  # a write cut short
    elif damage == "not_json":
        path.write_bytes(b"\x00\x01 garbage")
    elif damage == "wrong_key":
        path.write_text(case_path(out, first.key[0]).read_text())  # another case's file
    elif damage == "missing_field":
        del record["summary"]
        path.write_text(json.dumps(record))
    else:  # a number changed by hand: the checksum no longer matches
        record["summary"][DISP] *= 2.0
        path.write_text(json.dumps(record))
    with pytest.warns(DamagedCaseWarning):
        assert read_case(out, key) is None
    with pytest.warns(DamagedCaseWarning):
        table = run_study(study, out, quiet=True)
    assert len(counted) == 1 and counted[0].vehicle.speed_kmh == SPEEDS_KMH[0]
    pd.testing.assert_frame_equal(_numeric(table), _numeric(first))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # repaired: read without a warning
        assert read_case(out, key)["status"] == "done"


def test_failed_cases_are_recorded_and_the_others_finish(tmp_path, counted, write_study):
    # A limit of 1e-6 on every state (simulation.divergence_limit) is passed by the deck's
    # modal velocities in the first steps: the run stops with SimulationDiverged, naming the
    # state, while it runs. A start past the bridge end fails the run check (vbi.validation)
    # and is never simulated. The fourth case (limit 1e6, start 0) runs.
    params = '"simulation.divergence_limit" = [1e-6, 1e6]\n"vehicle.start_m" = [0.0, 30.0]'
    study = load_study(write_study(tmp_path, params))
    out = tmp_path / "out"
    table = run_study(study, out, quiet=True)
    assert list(table.status) == ["done" if i == 2 else "failed" for i in range(4)]
    assert list(table.error_type) == ["SimulationDiverged", "ScenarioError", "", "ScenarioError"]
    assert "divergence_limit = 1e-06" in table.error[0] and "vehicle.start_m" in table.error[1]
    assert table[DISP].isna().tolist() == [True, True, False, True]
    assert len(counted) == 2  # the two invalid cases were not simulated
    counted.clear()
    run_study(study, out, quiet=True)
    assert counted == []  # failed cases are kept as they are
    retried = run_study(study, out, quiet=True, retry_failed=True)
    assert len(counted) == 1 and counted[0].simulation.divergence_limit == 1e-6
    assert list(retried.status) == list(table.status)


def test_grid_table_and_xarray(tmp_path, write_study):
    study = load_study(write_study(tmp_path))
    table = run_study(study, tmp_path / "out", quiet=True)
    assert list(table.columns) == [
        "case", "vehicle.speed_kmh", "bridge.damping_ratio", DISP, ACC,
        "status", "error_type", "error", "wall_time_s", "key",
    ]  # fmt: skip
    # the grid's order: the first parameter varies slowest
    assert list(table["vehicle.speed_kmh"]) == [36.0, 36.0, 72.0, 72.0]
    assert list(table["bridge.damping_ratio"]) == [0.0, 0.02, 0.0, 0.02]
    ds = to_xarray(table, study.keys)
    assert dict(ds.sizes) == {"vehicle.speed_kmh": 2, "bridge.damping_ratio": 2}
    assert list(ds["vehicle.speed_kmh"].values) == list(SPEEDS_KMH)
    assert list(ds["bridge.damping_ratio"].values) == list(DAMPING)
    np.testing.assert_array_equal(
        ds[DISP].sel({"vehicle.speed_kmh": 72.0, "bridge.damping_ratio": 0.02}).item(),
        table[DISP].iloc[3],
    )
    # damping lowers the mid-span acceleration peak of the same crossing (a damped mode's
    # response is below the undamped one; Clough & Penzien, Dynamics of Structures, ch. 3)
    assert np.all(ds[ACC].sel({"bridge.damping_ratio": 0.02}) < ds[ACC].sel(
        {"bridge.damping_ratio": 0.0}))  # fmt: skip
    keys = set(table.key)
    assert len(keys) == 4 and all(len(k) == 64 for k in keys)


def test_zip_is_not_a_grid(tmp_path, write_study):
    params = '"vehicle.speed_kmh" = [36.0, 72.0]\n"bridge.damping_ratio" = [0.0, 0.02]'
    study = load_study(write_study(tmp_path, params, design="zip"))
    table = run_study(study, tmp_path / "out", quiet=True)
    assert len(table) == 2 and list(table["bridge.damping_ratio"]) == [0.0, 0.02]
    with pytest.raises(ValueError, match="not a full grid"):
        to_xarray(table, study.keys)
    assert not math.isnan(table[DISP].iloc[1])


def test_list_and_text_values_and_their_plot(tmp_path, write_study):
    # a list-valued key (the spans) and a text key (the integrator) swept as any other; the
    # longer span deflects more under the same force (static P L^3 / (48 E I) grows as L^3)
    from studies.sweep_plot import plot_study

    params = (
        '"bridge.spans_m" = [[20.0], [25.0]]\n"simulation.integrator" = ["radau3", "runge_kutta3"]'
    )
    study = load_study(write_study(tmp_path, params))
    out = tmp_path / "out"
    table = run_study(study, out, quiet=True)
    assert (table.status == "done").all()
    assert table["bridge.spans_m"].tolist() == [[20.0], [20.0], [25.0], [25.0]]
    short, long_ = table[DISP].iloc[0], table[DISP].iloc[2]
    assert long_ < short < 0
    with pytest.raises(ValueError, match="not a full grid"):
        to_xarray(table, study.keys)
    with pytest.raises(ValueError, match="'bridge.spans_m': its values are not numbers"):
        plot_study(table, study.keys, study.summary, out / "figures")
    swapped = ("simulation.integrator", "bridge.spans_m")
    with pytest.raises(ValueError, match="not numbers"):
        plot_study(table, swapped, study.summary, out / "figures")
    assert len(pd.read_parquet(out / "results.parquet")) == 4

"""Study files (issue 12 part 1): designs, Latin-hypercube samples, and bad files that give one
clear error naming the key, the value and what is allowed, before any simulation."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import vbi.simulate
from studies.sweep_cases import case_values, resolve_cases
from studies.sweep_run import run_study
from studies.sweep_spec import load_study
from vbi.config import ScenarioError

LHS = """
scenario = "moving_force"
design = "lhs"
samples = 8
seed = 7

[parameters."vehicle.speed_kmh"]
low = 30.0
high = 120.0

[parameters.bridge]
n_modes = {low = 3, high = 12, integer = true}

[outputs]
summary = ["bridge_midspan_min_displacement_m"]
"""


def test_lhs_is_reproducible_stratified_and_within_bounds(tmp_path):
    path = tmp_path / "lhs.toml"
    path.write_text(LHS)
    study = load_study(path)
    assert study.keys == ("vehicle.speed_kmh", "bridge.n_modes")
    a, b = case_values(study), case_values(load_study(path))
    assert a == b  # the same seed, the same cases
    path.write_text(LHS.replace("seed = 7", "seed = 8"))
    assert case_values(load_study(path)) != a
    speeds = np.array([c["vehicle.speed_kmh"] for c in a])
    modes = [c["bridge.n_modes"] for c in a]
    assert np.all((speeds >= 30.0) & (speeds <= 120.0))
    assert all(isinstance(n, int) and 3 <= n <= 12 for n in modes)
    # Latin hypercube (McKay, Beckman & Conover 1979): one sample in each of the 8 equal
    # strata of the range
    strata = np.floor((speeds - 30.0) / (90.0 / 8)).astype(int)
    assert sorted(strata) == list(range(8))


def test_random_design_is_reproducible(tmp_path):
    path = tmp_path / "r.toml"
    path.write_text(LHS.replace('design = "lhs"', 'design = "random"'))
    a = case_values(load_study(path))
    assert a == case_values(load_study(path)) and len(a) == 8
    assert all(30.0 <= c["vehicle.speed_kmh"] <= 120.0 for c in a)


def test_nested_and_quoted_keys_name_the_same_parameter(tmp_path, write_study):
    quoted = load_study(write_study(tmp_path, '"vehicle.speed_kmh" = [36.0]', name="a.toml"))
    nested = load_study(write_study(tmp_path, "vehicle.speed_kmh = [36.0]", name="b.toml"))
    assert quoted.keys == nested.keys == ("vehicle.speed_kmh",)
    assert resolve_cases(quoted)[0].key == resolve_cases(nested)[0].key


@pytest.mark.parametrize(
    ("parameters", "design", "message"),
    [
        ('"vehicle.speeed_kmh" = [36.0]', "grid", "unknown key vehicle.speeed_kmh; allowed"),
        ('"vehicle.speed_kmh" = []', "grid", "empty list"),
        ('"vehicle.speed_kmh" = 36.0', "grid", "must be a list of values"),
        (
            '"vehicle.speed_kmh" = [36.0, 72.0]\n"bridge.damping_ratio" = [0.0]',
            "zip",
            r"equal length; got vehicle.speed_kmh \(2\), bridge.damping_ratio \(1\)",
        ),
        ('"vehicle.speed_kmh" = [36.0]', "sobol", "design = 'sobol': allowed grid, zip"),
        ('"vehicle.speed_kmh" = [36.0]', "lhs", "needs 'samples'"),
        ('"vehicle.speed_kmh" = {low = 90.0, high = 30.0}', "grid", "takes a list of values"),
        ('"nonsense.key" = [1.0]', "grid", "unknown table 'nonsense'"),
    ],
)
def test_bad_study_files_name_the_key_and_what_is_allowed(
    tmp_path, write_study, parameters, design, message
):
    path = write_study(tmp_path, parameters, design=design)
    with pytest.raises(ScenarioError, match=message) as info:
        load_study(path)
    assert "study.toml" in str(info.value)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "scenario = 'moving_force'\n[parameters]\n'vehicle.speed_kmh' = [1.0]\n",
            "no \\[outputs\\]",
        ),
        ("scenario = 'no_such_example'\n", "no bundled example has that name"),
        ("scenario = 'moving_force'\nmodes = 3\n", "modes: unknown key; allowed name"),
        (
            "scenario = 'moving_force'\ndesign = 'lhs'\nsamples = 4\nseed = 1\n"
            "[parameters]\n'vehicle.speed_kmh' = {low = 90.0, high = 30.0}\n"
            "[outputs]\nsummary = ['a']\n",
            "low = 90 must be below high = 30",
        ),
        ("scenario = 'moving_force'\n[parameters\n", "not valid TOML"),
        (
            "scenario = 'moving_force'\n[parameters]\n'vehicle.speed_kmh' = [36.0]\n"
            "[outputs]\nsummary = []\n",
            "outputs.summary = \\[\\]: empty list",
        ),
    ],
)
def test_bad_study_file_text(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ScenarioError, match=message):
        load_study(path)


def test_a_bad_value_in_any_case_stops_the_study_before_the_first_simulation(
    tmp_path, write_study, monkeypatch
):
    calls = []
    monkeypatch.setattr(vbi.simulate, "simulate", lambda **kw: calls.append(kw))
    # the last case's speed is out of range (the scenario allows speed_kmh > 0)
    study = load_study(write_study(tmp_path, '"vehicle.speed_kmh" = [36.0, 72.0, 0.0]'))
    with pytest.raises(ScenarioError, match=r"case 2 \(vehicle.speed_kmh = 0.0\).*allowed > 0"):
        run_study(study, tmp_path / "out", quiet=True)
    assert calls == []
    assert not (tmp_path / "out").exists()


def test_an_output_the_scenario_lacks_is_named(tmp_path, write_study):
    path = write_study(tmp_path, '"vehicle.speed_kmh" = [36.0]')
    path.write_text(path.read_text().replace("bridge_midspan_max_abs", "bridge_midspan_maxx_abs"))
    with pytest.raises(ScenarioError, match="'bridge_midspan_maxx_abs_acceleration_mps2' is not"):
        run_study(load_study(path), tmp_path / "out", quiet=True)


@pytest.mark.parametrize(
    ("name", "cases"),
    [
        ("moving_force_speed", 4),
        ("modes_bogie3d", 6),
        ("steps_bogie3d", 4),
        ("seed001_radius_bogie", 5),
        ("seed001_tyre_stiffness_bogie", 3),
    ],
)
def test_the_shipped_study_files_are_valid(name, cases):
    # every case of the study files under studies/ resolves and passes the run check
    path = Path(__file__).resolve().parents[2] / "studies" / f"{name}.toml"
    resolved = resolve_cases(load_study(path))
    assert len(resolved) == cases and all(not c.invalid for c in resolved)
    assert len({c.key for c in resolved}) == cases


VARIABLE = """
scenario = "moving_force"
[set]
"description" = "span ${span_m} m"
"bridge.spans_m" = ["${span_m}"]
[parameters]
span_m = [20.0, 30.0]
"vehicle.speed_kmh" = [36.0]
[outputs]
summary = ["bridge_midspan_min_displacement_m"]
"""


def test_a_study_variable_fills_the_set_values_that_name_it(tmp_path):
    path = tmp_path / "v.toml"
    path.write_text(VARIABLE)
    cases = resolve_cases(load_study(path))
    assert [c.values for c in cases] == [
        {"span_m": 20.0, "vehicle.speed_kmh": 36.0},
        {"span_m": 30.0, "vehicle.speed_kmh": 36.0},
    ]
    assert [c.scenario.bridge.spans_m for c in cases] == [(20.0,), (30.0,)]
    assert cases[1].scenario.description == "span 30.0 m"
    assert cases[0].key != cases[1].key


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        (
            "span_m = [20.0, 30.0]",
            "spam_m = [20.0, 30.0]",
            r"names the study variable \$\{span_m\}",
        ),
        ('"description" = "span ${span_m} m"\n"bridge.spans_m" = ["${span_m}"]', "", "neither"),
        ('"vehicle.speed_kmh" = [36.0]', '"bridge.spans_m" = [[25.0]]', "both in"),
    ],
)
def test_bad_study_variables(tmp_path, old, new, message):
    path = tmp_path / "v.toml"
    path.write_text(VARIABLE.replace(old, new))
    with pytest.raises(ScenarioError, match=message):
        load_study(path)

"""Seed 004's time-step study on its four-car train (studies/seed004_steps_train.toml) on a
shortened run: Newmark at 300 km/h on the smooth rail, 0.15 s from the train's front at 40 m
(cars 2 and 3 over the mid-span sensors at 16 m), four of Table 3's displacement steps and
the 1/1000 m reference, and the exponential RK4 and Drake's radau3 at 1/50 m; the components
taken over the four cars."""

import tomllib
from pathlib import Path

import pytest

from studies.seed004_steps import COMPONENTS, TABLE_5_ACCURACY, limits_table, step_table
from studies.sweep_run import run_study
from studies.sweep_spec import study_from_dict

ROOT = Path(__file__).resolve().parents[2]
SPEED_KMH = 300.0
#: seed 004 Table 3 displacement steps [m] kept here (1/1000 m: the stability reference)
DX_M = (1 / 5, 1 / 20, 1 / 50, 1 / 100, 1 / 1000)
#: the exponential RK4's and radau3's step here: 1/50 m (2.4e-4 s), their largest step within
#: 20 % for the rail in the full study
EXP_DX_M = 1 / 50
#: the other integrators of the fixture, each at EXP_DX_M
OTHERS = ("exponential_rk4", "radau3")


@pytest.fixture(scope="module")
def steps(tmp_path_factory):
    # ~100 s on a loaded machine (the 1/1000 m case: 12 500 Newmark steps on 840 modes and
    # 16 wheels, ~40 s; radau3's 625 steps ~60 s)
    path = ROOT / "studies" / "seed004_steps_train.toml"
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    data["set"]["simulation.duration_s"] = 0.15
    h = [dx / (SPEED_KMH / 3.6) for dx in (*DX_M, *[EXP_DX_M] * len(OTHERS))]
    n = len(h)
    data["parameters"] = {
        "simulation.time_step_s": h,
        "simulation.integrator": ["newmark"] * len(DX_M) + list(OTHERS),
        "vehicle.speed_kmh": [SPEED_KMH] * n,
        "simulation.output_rate_hz": [1.0 / x for x in h],
        "irregularity.scale": [0.0] * n,
    }
    out = tmp_path_factory.mktemp("seed004_train") / "out"
    table = run_study(study_from_dict(data, base_dir=path.parent, source=path), out, quiet=True)
    assert (table.status == "done").all(), table[["status", "error"]]
    return step_table(out)


def _row(steps, comp, dx, integrator="newmark"):
    sel = steps[(steps.component == comp) & ((steps.displacement_step_m - dx).abs() < 1e-9)
                & (steps.integrator == integrator)]  # fmt: skip
    return sel.iloc[0]


def _newmark(steps):
    return steps[steps.integrator == "newmark"]


@pytest.mark.slow
def test_train_components_are_taken_over_its_four_cars(steps):
    # one row per case and component: the six components of seed 004, all cars in each
    assert sorted(steps.component.unique()) == sorted(COMPONENTS)
    assert len(steps) == (len(DX_M) + len(OTHERS)) * len(COMPONENTS)


@pytest.mark.slow
def test_train_accuracy_deviation_grows_from_car_body_to_bogie_to_wheelset(steps):
    # seed 004 sec. 5.1.1: at a given step the deviation grows from the car body to the bogie
    # to the wheelsets (the wheel-rail vibration weakens up the suspension), on the train
    # as on the single car (tests/studies/test_seed004_steps.py)
    for dx in DX_M[:3]:
        body, bogie, wheel = (_row(steps, c, dx).accuracy_deviation for c in
                              ("car body", "bogie", "wheelset"))  # fmt: skip
        assert body < bogie < wheel, (dx, body, bogie, wheel)


@pytest.mark.slow
def test_train_rail_needs_the_smallest_step(steps):
    # seed 004 sec. 5.1.1 and Table 5: the rail (and the slab) need the smallest steps
    limits = limits_table(_newmark(steps)).set_index("component").accuracy_limit_s
    assert limits["rail"] == limits.min(), limits.to_dict()


#: successive displacement steps kept here differ by 4 to 5 times: "within one step"
ONE_STEP = 5.0
#: the largest step computed here [s] (1/5 m at 300 km/h)
LARGEST_S = DX_M[0] / (SPEED_KMH / 3.6)


@pytest.mark.slow
@pytest.mark.parametrize(
    "comp",
    [
        "car body",  # Table 5: 5.2e-3 s, beyond the 2.4e-3 s computed: 2.4e-3 (0.14 % there)
        "bogie",  # Table 5: 4.0e-3 s, beyond 2.4e-3: measured 2.4e-3 s (3.4 % there)
        pytest.param("wheelset", marks=pytest.mark.xfail(strict=True, reason=(
            "measured 2.4e-4 s (12.6 % there, 48.5 % at 6e-4) against Table 5's 2.0e-3 s: "
            "the wheelsets ride on the rail's modes to 4.3 kHz, as on the single car"))),
        pytest.param("rail", marks=pytest.mark.xfail(strict=True, reason=(
            "measured 1.2e-4 s (13.6 %, 28 % at 2.4e-4) against Table 5's 1.0e-3 s: the "
            "rail's mid-span peak under the passing wheels is its highest modes'"))),
        "track slab",  # Table 5: 3.0e-4 s; measured 6e-4 s (4.8 %; 29 % at 2.4e-3)
        pytest.param("bridge", marks=pytest.mark.xfail(strict=True, reason=(
            "measured beyond 2.4e-3 s (1.9 % there) against Table 5's 4.0e-4 s: the "
            "girder's mid-span acceleration is its low modes'"))),
    ],
)  # fmt: skip
def test_train_largest_accurate_step_against_table_5(steps, comp):
    # seed 004 Table 5, limit of accuracy (20 %, sec. 3.4.1), within one of the steps kept
    limits = limits_table(_newmark(steps)).set_index("component")
    ours = float(limits.loc[comp, "accuracy_limit_s"])
    expected = min(TABLE_5_ACCURACY[comp], LARGEST_S)
    assert expected / ONE_STEP <= ours <= expected * ONE_STEP, (ours, expected)


@pytest.mark.slow
def test_exponential_rk4_keeps_the_rail_peak_at_a_step_where_newmark_loses_it(steps):
    # issue 23 item 7: the exponential RK4 takes the modal track and girder exactly, so at
    # 1/50 m (2.4e-4 s) its rail peak stays at the 1/1000 m Newmark run's (the converged
    # answer) where Newmark's drifts by its smoothing (w h)^2 / 4 of the rail's kHz modes
    ref = _row(steps, "rail", 1 / 1000).peak_mps2
    exp = _row(steps, "rail", EXP_DX_M, "exponential_rk4").peak_mps2 / ref - 1.0
    newmark = _row(steps, "rail", EXP_DX_M).peak_mps2 / ref - 1.0
    # measured -2.8 % (exponential RK4) against +29.8 % (Newmark; +18 % at 1.2e-4 s)
    assert abs(exp) < 0.2 * abs(newmark), (exp, newmark)


@pytest.mark.slow
def test_radau3_keeps_every_component_within_20_percent_at_twice_newmarks_rail_step(steps):
    # issue 23 item 7, Drake's radau3 (fixed steps; L-stable: it damps what it cannot
    # resolve) at 1/50 m (2.4e-4 s), the largest step the full study finds within 20 % for
    # its rail and wheelset (0.3 s: rail 9.6 % accuracy, -0.3 % against the exponential RK4's
    # 1/1000 m peak; wheelset 11.4 %, -6.5 %; at 6e-4 s rail 20.5 %, -40 %, wheelset 23.5 %,
    # -19.6 %): every component within 20 % in both deviations (the stability one against
    # the 1/1000 m Newmark run here), where Newmark at this step loses its rail peak (+29.8 %)
    for comp in COMPONENTS:
        row = _row(steps, comp, EXP_DX_M, "radau3")
        ref = _row(steps, comp, 1 / 1000).peak_mps2
        stability = row.peak_mps2 / ref - 1.0
        assert abs(row.accuracy_deviation) < 0.2 and abs(stability) < 0.2, (
            comp, row.accuracy_deviation, stability)  # fmt: skip
    newmark = _row(steps, "rail", EXP_DX_M).peak_mps2 / _row(steps, "rail", 1 / 1000).peak_mps2
    assert newmark - 1.0 > 0.2, newmark

"""Seed 004's time-step study (studies/seed004_steps_*.toml, studies.seed004_steps) on a
shortened run: one CRH3 car on the slab track at 300 km/h by Newmark, 0.15 s (the leading
wheelset from 8 m to 20.5 m on the 32 m girder, over the mid-span sensors at 16 m), five of
Table 3's displacement steps and the 1/1000 m reference."""

import math
from pathlib import Path

import numpy as np
import pytest

from studies.seed004_steps import (
    COMPONENTS,
    TABLE_4,
    TABLE_5_ACCURACY,
    fit_table,
    limits_table,
    step_table,
)
from studies.sweep_run import run_study
from studies.sweep_spec import load_study
from studies.sweep_store import read_series
from studies.sweep_table import load_table
from vbi.seed004_indicators import fitted_step_limit, second_difference

ROOT = Path(__file__).resolve().parents[2]
SPEED_KMH = 300.0
#: seed 004 Table 3 displacement steps [m] kept here, and the stability reference 1/1000 m
DX_M = (1 / 5, 1 / 10, 1 / 20, 1 / 100, 1 / 500, 1 / 1000)


def _shortened(folder: Path, study: str, dx_m) -> Path:
    """``studies/seed004_steps_<study>.toml`` at 300 km/h over ``dx_m``, 0.15 s from 8 m, run
    into ``folder``; returns the study folder."""
    steps = [dx / (SPEED_KMH / 3.6) for dx in dx_m]
    text = (ROOT / "studies" / f"seed004_steps_{study}.toml").read_text(encoding="utf-8")
    head, _, tail = text.partition("[parameters]")
    outputs = tail[tail.index("[outputs]") :]
    head = head.replace(
        '"simulation.fixed_step" = true',
        '"simulation.fixed_step" = true\n"simulation.duration_s" = 0.15\n"vehicle.start_m" = 8.0',
    )
    params = (
        "[parameters]\n"
        f'"vehicle.speed_kmh" = {[SPEED_KMH] * len(steps)!r}\n'
        f'"simulation.time_step_s" = {steps!r}\n'
        f'"simulation.output_rate_hz" = {[1.0 / h for h in steps]!r}\n\n'
    )
    path = folder / "seed004_short.toml"
    path.write_text(head + params + outputs, encoding="utf-8")
    out = folder / "out"
    table = run_study(load_study(path), out, quiet=True)
    assert (table.status == "done").all(), table[["status", "error"]]
    return out


@pytest.fixture(scope="module")
def study_dir(tmp_path_factory):
    # ~60 s on 2 cores (the 1/1000 m case: 12 500 Newmark steps)
    return _shortened(tmp_path_factory.mktemp("seed004_steps"), "speed", DX_M)


@pytest.fixture(scope="module")
def steps(study_dir):
    return step_table(study_dir)


def _deviation(steps, comp, dx):
    row = steps[(steps.component == comp) & np.isclose(steps.displacement_step_m, dx)]
    return float(row.accuracy_deviation.iloc[0]), float(row.stability_deviation.iloc[0])


@pytest.mark.slow
def test_newmark_second_difference_is_the_average_of_the_logged_accelerations(study_dir):
    # average acceleration (gamma = 1/2, beta = 1/4): eqs 34-35 give x_{k+1} - 2 x_k + x_{k-1}
    # = h^2 (a_{k-1} + 2 a_k + a_{k+1}) / 4 exactly for every coordinate and every linear
    # combination of them (a sensor on the rail, slab or girder), so the accuracy deviation of
    # seed 004 sec. 3.4.1 is the scheme's own smoothing of the peak, not an error of the log
    table = load_table(study_dir, warn=False)
    case = table.loc[table["simulation.time_step_s"].idxmax()]
    data = read_series(study_dir, case["key"])
    h = float(np.median(np.diff(np.asarray(data.index, dtype=float))))
    worst = 0.0
    for prefixes in COMPONENTS.values():
        for p in prefixes:
            x = data[p + "_m" if p + "_m" in data else p + "_displacement_m"].to_numpy()
            a = data[p + "_acceleration_mps2"].to_numpy()
            avg = 0.25 * (a[:-2] + 2.0 * a[1:-1] + a[2:])
            err = np.max(np.abs(second_difference(x, h) - avg)) / np.max(np.abs(a))
            worst = max(worst, err)
    # measured 1.1e-9 at h = 2.4 ms (the car body: round-off of x ~ 0.27 m over h^2); 3x
    assert worst < 3.3e-9


@pytest.mark.slow
def test_accuracy_deviation_grows_from_car_body_to_bogie_to_wheelset(steps):
    # seed 004 sec. 5.1.1: at a given step the deviation grows from the car body to the bogie
    # to the wheelsets (the high-frequency wheel-rail vibration weakens up the suspension)
    for dx in DX_M[:4]:
        body, bogie, wheel = (_deviation(steps, c, dx)[0] for c in COMPONENTS if c in
                              ("car body", "bogie", "wheelset"))  # fmt: skip
        assert body < bogie < wheel, (dx, body, bogie, wheel)


@pytest.mark.slow
def test_car_body_deviation_is_second_order_in_the_step(steps):
    # Newmark on a mode of omega: eta = (omega h)^2 / (4 + (omega h)^2) (vbi.seed004_indicators),
    # so eta ~ h^2 for the car body's low-frequency motion: the order between 1/20 and 1/100 m
    e1 = _deviation(steps, "car body", 1 / 20)[0]
    e2 = _deviation(steps, "car body", 1 / 100)[0]
    order = math.log(e1 / e2) / math.log(5.0)
    # measured 2.05 (2.08e-4 then 7.6e-6); the bound from the mix of the body's modes
    assert order == pytest.approx(2.0, abs=0.25)


@pytest.mark.slow
def test_car_body_within_the_papers_bounds(steps):
    # seed 004 sec. 5.1.1: below 3.6e-3 s the car body's deviation stays under 1.8 %; sec.
    # 5.1.2: its maximum acceleration is stable beyond the 0.2 m displacement step
    for dx in DX_M:
        acc, stab = _deviation(steps, "car body", dx)
        assert abs(acc) < 0.018
        assert abs(stab) < 0.2


#: successive displacement steps of Table 3 differ by 2 to 2.5 times: "within one step"
ONE_STEP = 2.5
#: the largest step computed here [s] (1/5 m at 300 km/h)
LARGEST_S = DX_M[0] / (SPEED_KMH / 3.6)


def _limits(steps):
    return limits_table(steps).set_index("component")


@pytest.mark.slow
@pytest.mark.parametrize(
    "comp",
    [
        "car body",  # Table 5: 5.2e-3 s from the fit, beyond the 2.4e-3 s computed: 2.4e-3
        "bogie",  # Table 5: 4.0e-3 s, beyond 2.4e-3: measured 1.2e-3 s (22.1 % at 2.4e-3)
        pytest.param("wheelset", marks=pytest.mark.xfail(strict=True, reason=(
            "measured 1.2e-4 s (4.5 % there, 46.7 % at 6e-4) against Table 5's 2.0e-3 s: "
            "the wheelset rides on our rail's modes to 4.3 kHz (Hertz contact on the rail "
            "modes), whose Newmark smoothing (w h)^2 / 4 reaches it"))),
        pytest.param("rail", marks=pytest.mark.xfail(strict=True, reason=(
            "measured 2.4e-5 s (0.48 %, 26 % at 1.2e-4) against Table 5's 1.0e-3 s: the "
            "rail's mid-span acceleration under the passing wheel is carried by its "
            "highest modes (to 4.3 kHz, 440 of 1232)"))),
        "track slab",  # Table 5: 3.0e-4 s; measured 6e-4 s (4.7 %; 22 % at 1.2e-3)
        pytest.param("bridge", marks=pytest.mark.xfail(strict=True, reason=(
            "measured beyond 2.4e-3 s (1.9 % there) against Table 5's 4.0e-4 s: our "
            "girder's mid-span acceleration is its low modes' (the slab on CA mortar filters "
            "the rail's high frequencies)"))),
    ],
)  # fmt: skip
def test_largest_accurate_step_against_table_5(steps, comp):
    # seed 004 Table 5, limit of accuracy (20 %, sec. 3.4.1), within one Table 3 step
    ours = float(_limits(steps).loc[comp, "accuracy_limit_s"])
    expected = min(TABLE_5_ACCURACY[comp], LARGEST_S)
    assert expected / ONE_STEP <= ours <= expected * ONE_STEP, (ours, expected)


#: seed 004 sec. 5.1.2 and Table 5, limit of stability as a displacement step [m]: car body
#: beyond 0.2 m, bogie below 0.2 m (0.1 m), wheelsets 0.1 m, rail, slab and bridge 0.02 m
STABILITY_DX_M = {"car body": 0.2, "bogie": 0.1, "wheelset": 0.1, "rail": 0.02,
                  "track slab": 0.02, "bridge": 0.02}  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize(
    "comp",
    [
        "car body",  # measured: within 20 % at every step (0.17 % at 0.2 m)
        "bogie",  # measured 0.1 m (4.6 %; 25.7 % at 0.2 m)
        pytest.param("wheelset", marks=pytest.mark.xfail(strict=True, reason=(
            "measured 0.01 m (0.5 %; 20.8 % at 0.05 m, 26 % at 0.2 m) against 0.1 m: the "
            "wheelset's peak grows with the step on our rail modes"))),
        pytest.param("rail", marks=pytest.mark.xfail(strict=True, reason=(
            "measured 0.002 m (2.0 %; 34 % at 0.01 m) against 0.02 m: our rail modes to "
            "4.3 kHz"))),
        pytest.param("track slab", marks=pytest.mark.xfail(strict=True, reason=(
            "measured stable to 0.2 m (at most 10.3 %) against 0.02 m"))),
        pytest.param("bridge", marks=pytest.mark.xfail(strict=True, reason=(
            "measured stable to 0.2 m (4.7 %) against 0.02 m: the girder's low modes"))),
    ],
)  # fmt: skip
def test_largest_stable_step_against_table_5(steps, comp):
    ours = float(_limits(steps).loc[comp, "stability_limit_s"]) * SPEED_KMH / 3.6
    expected = min(STABILITY_DX_M[comp], DX_M[0])
    assert expected / ONE_STEP <= ours <= expected * ONE_STEP, (ours, expected)


@pytest.mark.slow
def test_the_rail_needs_the_smallest_step(steps):
    # seed 004 sec. 5.1.1 and Table 5: the rail and the track slab need the smallest steps
    limits = _limits(steps).accuracy_limit_s
    assert limits["rail"] == limits.min()


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="measured: the slab's accuracy limit 6e-4 s is not the "
    "second smallest; the wheelset's is 1.2e-4 s (its contact on the rail modes)",
)
def test_the_slab_needs_the_next_smallest_step(steps):
    limits = _limits(steps).accuracy_limit_s.drop("rail")
    assert limits["track slab"] == limits.min()


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="eq 36 fitted to our deviations reaches 20 % away from "
    "Table 4's curves (beyond a factor 2): car body 0.60 s against 0.035 s, "
    "wheelset 4.1e-4 against 2.1e-3, rail 2.3e-4 against 4.4e-4, bridge 1.0e-2 "
    "against 1.7e-3 (bogie 2.3e-3 against 4.8e-3, slab 1.2e-3 against 5.0e-4)",
)
def test_fitted_step_limits_against_table_4(steps):
    fits = fit_table(steps)
    for _, f in fits.iterrows():
        paper = fitted_step_limit(*TABLE_4[f.component])
        assert paper / 2 < f.fit_limit_s < paper * 2, (f.component, f.fit_limit_s, paper)


@pytest.mark.parametrize("name", ["speed", "short_wave", "long_wave"])
def test_study_files_hold_table_3s_steps(name):
    # not slow: the study files parse and check, and their steps are Table 3's dx / v, each
    # logged (output rate 1 / step), 10 displacement steps per speed
    from studies.sweep_cases import resolve_cases

    study = load_study(ROOT / "studies" / f"seed004_steps_{name}.toml")
    cases = resolve_cases(study)
    assert not [c.invalid for c in cases if c.invalid]
    table3 = [1 / n for n in (5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000)]
    speeds = sorted({c.values["vehicle.speed_kmh"] for c in cases})
    assert speeds == ([200.0, 300.0, 400.0] if name == "speed" else [300.0])
    for c in cases:
        v = c.values["vehicle.speed_kmh"] / 3.6
        h = c.values["simulation.time_step_s"]
        assert min(abs(h * v - dx) / dx for dx in table3) < 1e-12
        assert c.values["simulation.output_rate_hz"] * h == pytest.approx(1.0, abs=1e-12)
    assert len(cases) == 10 * len(speeds)


TRAIN_STUDY = ROOT / "studies" / "seed004_steps_train.toml"


def test_train_study_file_holds_its_groups_at_table_3s_steps():
    # not slow (the file read, not its 60 cases checked): every group of
    # studies/seed004_steps_train.toml (integrator, speed, irregularity) holds Table 3's
    # dx = 1/5 ... 1/1000 m at t = dx / v, each logged (output rate 1 / t); radau3 the four
    # of 1/20 to 1/200 m (its cost: 1.6 s per step at 6e-4 s, a Jacobian of the 1720 states
    # nearly every step, 7.8 s at 2.4e-3 s; 0.07-0.2 s at 2.4e-4 s)
    import tomllib

    p = tomllib.loads(TRAIN_STUDY.read_text(encoding="utf-8"))["parameters"]
    table3 = [1 / n for n in (5, 10, 20, 50, 100, 200, 500, 1000)]
    groups: dict[tuple, list[float]] = {}
    for i, h in enumerate(p["simulation.time_step_s"]):
        speed = p["vehicle.speed_kmh"][i]
        assert p["simulation.output_rate_hz"][i] * h == pytest.approx(1.0, abs=1e-12)
        irr = p["irregularity.psd"][i] if p["irregularity.scale"][i] else "none"
        groups.setdefault((p["simulation.integrator"][i], speed, irr), []).append(h * speed / 3.6)
    assert sorted(groups) == sorted(
        [("newmark", v, "none") for v in (200.0, 300.0, 400.0)]
        + [("newmark", 300.0, "sato_short_wave"), ("newmark", 300.0, "german_low_interference")]
        + [("exponential_rk4", 300.0, "none"), ("runge_kutta3", 300.0, "none")]
        + [("radau3", 300.0, "none")]
    )
    for group, dx in groups.items():
        want = table3[2:6] if group[0] == "radau3" else table3
        np.testing.assert_allclose(sorted(dx, reverse=True), want, rtol=1e-12)


@pytest.mark.slow
def test_train_study_refuses_rk3_and_the_exponential_beyond_their_bounds():
    # ~40 s under load (60 cases checked): Drake's RK3 is refused before any run at the steps
    # whose 2 pi f h puts a track mode outside its stability region (the package's check:
    # at most 2.64e-5 s with 840 modes to 4.3 kHz), the exponential RK4 beyond its explicit
    # Hertz contact's bound (3.60e-4 s: the wheelset on 1.18e9 N/m against the rail's 19.6 kg
    # of modal mass, 1249 Hz; tests/vbi/test_contact_stability.py), every other case is valid
    from studies.sweep_cases import resolve_cases

    for c in resolve_cases(load_study(TRAIN_STUDY)):
        h, integ = c.values["simulation.time_step_s"], c.values["simulation.integrator"]
        rk3 = integ == "runge_kutta3" and h > 2.64e-5
        contact = integ == "exponential_rk4" and h > 3.6e-4
        assert bool(c.invalid) == (rk3 or contact), (c.values, c.invalid)
        if rk3:
            assert "is unstable for bridge mode" in c.invalid
        if contact:
            assert "is unstable for the contact 'car1_wheelset1'" in c.invalid


def test_a_folder_that_is_no_study_is_named(tmp_path, capsys):
    from studies.seed004_steps import main

    assert main([str(tmp_path)]) == 1
    assert "is not a study folder" in capsys.readouterr().err


#: Table 3's steps of the short-wave test: 1/50 m (2.4e-4 s) is the paper's limit
DX_SHORT_WAVE_M = (1 / 5, 1 / 20, 1 / 50, 1 / 100, 1 / 1000)


@pytest.fixture(scope="module")
def short_wave_steps(tmp_path_factory):
    # ~60 s: the Sato short-wave irregularity (seed 004 eq 3, 0.1-1 m) at 300 km/h
    folder = tmp_path_factory.mktemp("seed004_short_wave")
    return step_table(_shortened(folder, "short_wave", DX_SHORT_WAVE_M))


@pytest.mark.slow
@pytest.mark.parametrize("comp", ["wheelset", "rail", "track slab"])
def test_short_wave_limit_of_the_wheelset_rail_and_slab_is_the_papers(short_wave_steps, comp):
    # seed 004 sec. 5.2.1 (Table 6): under the short-wave irregularity "the range of the
    # integration time step for the wheel-sets, rail and track slab should be less than
    # 2.4e-4 s": measured here the largest of Table 3's steps within 20 % is 2.4e-4 s (the
    # 1/50 m step) for the wheelset (12.6 % there, 47 % at 6e-4 s) and the rail (15.5 %,
    # 86 %); the slab's is the next step, 6e-4 s (15.4 %, 59 % at 2.4e-3 s) on this 0.15 s
    # run and 2.4e-4 s on the full study's 0.6 s
    limits = limits_table(short_wave_steps).set_index("component").accuracy_limit_s
    if comp == "track slab":
        assert 2.4e-4 <= limits[comp] <= 2.4e-4 * ONE_STEP, limits[comp]
    else:
        assert limits[comp] == pytest.approx(2.4e-4, rel=1e-9), limits[comp]


def _synthetic_steps(groups):
    """A step table as :func:`step_table` makes it, each group's deviations on eq 36 with
    Table 4's parameters (Table 6's for the short wave), its peaks constant."""
    import pandas as pd

    from studies.seed004_steps import TABLE_6
    from vbi.seed004_indicators import deviation_curve

    rows = []
    for integ, irr, speed in groups:
        paper = TABLE_6 if irr == "sato_short_wave" else TABLE_4
        for dx in (1 / 5, 1 / 10, 1 / 20, 1 / 50, 1 / 100, 1 / 1000):
            h = dx / (speed / 3.6)
            for comp in COMPONENTS:
                eta = float(deviation_curve(h, *paper[comp])) / 100.0
                rows.append({"integrator": integ, "irregularity": irr, "speed_kmh": speed,
                             "time_step_s": h, "displacement_step_m": dx, "component": comp,
                             "peak_mps2": 1.0, "accuracy_deviation": eta,
                             "stability_deviation": 0.0})  # fmt: skip
    return pd.DataFrame(rows)


GROUPS = [("newmark", "none", 300.0), ("newmark", "sato_short_wave", 300.0),
          ("exponential_rk4", "none", 300.0)]  # fmt: skip


def test_fits_per_group_recover_eq_36(tmp_path):
    # not slow (0.4 s): deviations on eq 36 exactly (Table 4 smooth, Table 6 short wave): the
    # fit of each group (integrator, irregularity) recovers its step at 20 %
    # (fitted_step_limit of the paper's parameters); the per-integrator table per component
    from studies.seed004_steps import fit_groups, integrator_table

    steps = _synthetic_steps(GROUPS)
    fits = fit_groups(steps[steps.integrator == "newmark"])
    assert len(fits) == 2 * len(COMPONENTS)
    for _, f in fits.iterrows():
        # measured within 2e-6 relative (the fit's tolerance on exact data); 10x
        assert f.fit_limit_s == pytest.approx(f.paper_fit_limit_s, rel=2e-5), f.to_dict()
        assert (f.paper_a_pct == TABLE_4[f.component][0]) == (f.irregularity == "none")
    limits = limits_table(steps)
    table = integrator_table(limits)
    assert list(table.index) == list(COMPONENTS)
    assert {"newmark accuracy [s]", "exponential_rk4 stability [s]"} <= set(table.columns)


@pytest.mark.slow
def test_figures_have_a_panel_per_component(tmp_path):
    # slow: matplotlib's layout of 18 log-axis panels takes 5-20 s on a loaded machine
    from studies.seed004_steps import fit_groups, plot_steps

    steps = _synthetic_steps(GROUPS)
    files = plot_steps(steps, fit_groups(steps), tmp_path)
    assert [f.name for f in files] == [f"seed004_{w}_vs_step.png" for w in
                                       ("accuracy", "stability", "peak")]  # fmt: skip
    assert all(f.stat().st_size > 10_000 for f in files)

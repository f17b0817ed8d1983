"""The character of an unexplained residual (vbi.loop.character, issue 20 item 10): where it
sits against the axles, and the channel combinations that beam bending forbids, checked on
closed-form bending moments of point loads."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from vbi.loop.character import axle_positions, bending_check, describe, where
from vbi.loop.effects import vehicle_model
from vbi.loop.residual import passage_residual
from vbi.loop.synthetic import moving_force_scenario
from vbi.scenario import scenario_from_dict

L = 4.17  # m, the Lerelva floor panel
GAUGES = (2.085, 1.085, 3.085)  # s1, s2, s3 (any order)
OFFSETS = np.array([0.0, 2.5, 16.5, 19.0])  # m behind the first axle
P = np.array([46.6e3, 46.6e3, 71.5e3, 71.5e3])  # N


def _simply_supported_moment(x: float, a: np.ndarray) -> np.ndarray:
    """M(x) of unit loads at ``a`` (n_t, n_axles) on a simply supported span [0, L]; loads
    off the span carry nothing (Timoshenko and Gere, sec. 4.4)."""
    on = (a >= 0.0) & (a <= L)
    m = np.where(x <= a, x * (L - a) / L, a * (L - x) / L)
    return np.sum(np.where(on, m, 0.0) * P, axis=1)


def _train(t):
    return axle_positions(OFFSETS, -5.0, 20.0, t)


def test_axle_positions_from_start_speed_offsets_and_shift():
    x = axle_positions([0.0, 2.5], -10.0, 20.0, [0.0, 1.0], shift_s=0.25)
    assert x == pytest.approx(np.array([[-15.0, -17.5], [5.0, 2.5]]), abs=1e-12)
    # entering at the far end of a 25 m bridge (vehicle.direction = -1): s = 25 - that
    back = axle_positions([0.0, 2.5], -10.0, 20.0, [0.0, 1.0], 0.25, direction=-1, length_m=25)
    assert back == pytest.approx(25.0 - x, abs=1e-12)


def test_simply_supported_moments_are_allowed_and_a_gauge_gain_is_not():
    t = np.arange(0.0, 1.8, 1 / 1024)
    pos = _train(t)
    # eps = -z M / EI with the bottom fibre z = -0.32 m, EI = 1.7e8 N m^2
    eps = np.column_stack([0.32 * _simply_supported_moment(x, pos) / 1.7e8 for x in GAUGES])
    ok = bending_check(eps, GAUGES, pos, span_m=(0.0, L))
    # beam bending and independent spans both allow the closed form: zero to round-off
    assert ok["linear_samples"] > 500 and ok["unloaded_samples"] > 500
    assert ok["linear_rms"] <= 1e-12 * ok["linear_ref_rms"]  # measured 0 to 1e-17
    assert ok["unloaded_rms"] == 0.0
    # a gauge reading 10 % high (s3 at x3): c = -0.1 (x2 - x1) / (x3 - x1) eps_3 where no axle
    # is between the outer gauges (those samples hold axles in [0, x1] or [x3, L] only)
    bad = eps.copy()
    bad[:, 2] *= 1.1
    got = bending_check(bad, GAUGES, pos, span_m=(0.0, L))
    between = np.any((pos > 1.085) & (pos < 3.085), axis=1)
    expected = 0.1 * 0.5 * np.sqrt(np.mean(eps[~between, 2] ** 2))
    assert got["linear_rms"] == pytest.approx(expected, rel=1e-12)
    assert got["linear_rms"] > 0.01 * got["linear_ref_rms"]


def test_a_continuous_beam_is_allowed_by_bending_and_forbidden_for_independent_spans():
    # two equal continuous spans, one unit load at a in span 1: three-moment equation,
    # M_B = -a (L^2 - a^2) / (4 L^2); span 2 carries M(x) = M_B (2L - x) / L: linear (allowed by
    # beam bending) but non-zero with no load on it (forbidden for independent spans)
    t = np.arange(0.0, 0.3, 1 / 1024)
    a = 0.2 + 12.0 * t  # the load crosses span 1 only
    pos = a[:, None]
    mb = -a * (L**2 - a**2) / (4 * L**2)
    xs = [L + g for g in GAUGES]
    eps = np.column_stack([0.32 * mb * (2 * L - x) / L / 1.7e8 for x in xs])
    got = bending_check(eps, xs, pos, span_m=(L, 2 * L))
    assert got["linear_samples"] == t.size
    assert got["linear_rms"] <= 1e-12 * got["linear_ref_rms"]  # measured 2e-17 relative
    assert got["unloaded_samples"] == t.size
    assert got["unloaded_rms"] == pytest.approx(np.sqrt(np.mean(eps**2)), rel=1e-12)


def test_the_gauges_weigh_the_train_whatever_the_supports_and_the_load_spread():
    # int c dt = (-z / EI)(x2 - x1)(x3 - x2) / 2 sum P / v over a passage from rest to rest
    # (module docstring): the closed-form simply supported strains, the same plus any support
    # moment linear in x (a continuity or an end restraint: M_B(a) x / L, here an arbitrary
    # function of the load's place) and the loads spread over five points
    v, dt = 20.0, 1 / 4096
    t = np.arange(0.0, 1.8, dt)  # the first axle from -5 m to 31 m, the last past L
    pos = _train(t)
    z, ei = -0.32, 1.7e8

    def strains(positions, weight=1.0, restraint=0.0):
        m = [_simply_supported_moment(x, positions) * weight for x in GAUGES]
        on = (positions >= 0.0) & (positions <= L)
        mb = restraint * np.sum(np.where(on, np.sin(np.pi * positions / L), 0.0) * P, axis=1)
        return np.column_stack(
            [-z * (mi + mb * x / L) / ei for mi, x in zip(m, GAUGES, strict=True)]
        )

    closed = -z / ei * (2.085 - 1.085) * (3.085 - 2.085) / 2 * P.sum() / v
    point = bending_check(strains(pos), GAUGES, pos, dt_s=dt)["weighing_area"]
    # the rectangle rule on the tent crossings: measured 8.5e-7 relative at 1/4096 s
    assert point == pytest.approx(closed, rel=3e-6)
    restrained = bending_check(strains(pos, restraint=-0.4), GAUGES, pos, dt_s=dt)
    assert restrained["weighing_area"] == pytest.approx(point, rel=1e-12)  # measured 1e-15
    spread = sum(
        strains(pos + d, w)
        for d, w in zip((-0.6, -0.3, 0.0, 0.3, 0.6), (0.1, 0.2, 0.4, 0.2, 0.1), strict=True)
    )
    got = bending_check(spread, GAUGES, pos, dt_s=dt)["weighing_area"]
    assert got == pytest.approx(closed, rel=3e-6)


def test_where_finds_the_window_of_the_residual_and_the_axles_then():
    t = np.arange(0.0, 3.0, 1 / 512)
    model = np.sin(2 * np.pi * 1.3 * t)
    bump = 0.5 * np.exp(-(((t - 1.2) / 0.03) ** 2)) * np.sin(2 * np.pi * 40 * t)
    idx = pd.Index(t, name="time_s")
    res = passage_residual(
        pd.DataFrame({"s": model + bump}, index=idx),
        pd.DataFrame({"m": model}, index=idx),
        {"s": "m"},
    )
    pos = axle_positions([0.0, 2.5], -10.0, 20.0, t)
    w = where(res, pos, 25.0)["s"]
    assert w["worst_time_s"] == pytest.approx(1.2, abs=1 / 512)
    assert w["axles_on_bridge_m"] == pytest.approx([14.0, 11.5], abs=0.05)  # 20 m/s x 1.2 s - 10
    assert w["residual_peak_hz"] == pytest.approx(40.0, abs=2.0)  # Welch bin 2 Hz
    assert w["fraction_off_bridge"] < 1e-6  # the bump is while axles are on the bridge


def test_describe_checks_the_strain_gauges_of_one_span_in_a_passage():
    # the synthetic moving-force scenario's sensors a, b, c at 5, 10, 15 m on one 20 m simply
    # supported span, logged as strain (bridge_<sensor>_strain): a record of the closed-form
    # quasi-static strain passes both checks, a record with gauge c 20 % high fails the linear
    # one by 0.2 (x_b - x_a) / (x_c - x_a) = 0.1 of gauge c's RMS where no axle is between a, c
    sc = scenario_from_dict(moving_force_scenario())
    t = np.arange(0.0, 3.0, 1 / 1024)
    pos = axle_positions([0.0, 2.5, 15.0, 17.5], -10.0, 20.0, t)
    span = 20.0
    on = (pos >= 0) & (pos <= span)
    loads = np.array([1.0e5, 1.0e5, 1.5e5, 1.5e5])

    def strain(x):
        m = np.where(x <= pos, x * (span - pos) / span, pos * (span - x) / span)
        return 0.5 * np.sum(np.where(on, m, 0.0) * loads, axis=1) / (2.1e11 * 0.05)

    idx = pd.Index(t, name="time_s")
    good = pd.DataFrame(
        {f"e{n}": strain(x) for n, x in zip("abc", (5.0, 10.0, 15.0), strict=True)}, idx
    )
    bad = good.copy()
    bad["ec"] *= 1.2
    cols = {f"e{n}": f"bridge_{n}_strain" for n in "abc"}
    model = good.rename(columns=cols)
    for rec, expect in ((good, 0.0), (bad, 0.1)):
        res = passage_residual(rec, model, cols)
        out = describe(res, sc, vehicle_model(sc), cols)
        (check,) = out["bending"]
        assert check["channels"] == ["ea", "eb", "ec"]
        m = check["measured"]
        between = np.any((pos > 5.0) & (pos < 15.0), axis=1)
        ref = expect * float(np.sqrt(np.mean(good["ec"].to_numpy()[~between] ** 2)))
        assert m["linear_rms"] == pytest.approx(ref, rel=1e-9, abs=1e-18)
        assert m["unloaded_rms"] == 0.0 and check["model"]["linear_rms"] < 1e-18
        assert set(out["where"]) == {"ea", "eb", "ec"}
        # the weighing: the record's int c dt over the model's; gauge c 20 % high lowers it by
        # 0.2 (x_b - x_a) / (x_c - x_a) int eps_c dt
        e = good.to_numpy()
        area = np.sum(e[:, 1] - 0.5 * e[:, 0] - 0.5 * e[:, 2])
        expected = 1.0 - expect * np.sum(e[:, 2]) / area  # expect = 0.2 x 0.5
        assert check["weighing_ratio"] == pytest.approx(expected, rel=1e-9)

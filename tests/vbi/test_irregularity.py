"""Tests of the irregularity PSD catalogue, profile generation, evaluation and I/O.

Sources: seed 000 (Jiang et al. 2019) eqs 7-12 (US rail PSD, inverse FFT with random
phases); seed 004 eqs 2-3 (German low-interference, Sato); seed 001 eq 16 and ISO 8608
(road classes). Convention under test: one-sided S(Omega) [m^2/(rad/m)],
variance = int_0^inf S dOmega.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from vbi.track.irregularity import (
    Profile,
    TrackIrregularity,
    generate_profile,
    load_profile_csv,
    profile_psd,
)
from vbi.track.psd import band_variance, get_psd, psd, psd_names

TWO_PI = 2.0 * math.pi


# ----------------------------------------------------------------- catalogue by hand
def test_fra_vertical_class_5_by_hand() -> None:
    # FRA / seed 000 eq 7: S = k A_v Wc^2 / (W^2 (W^2 + Wc^2)) in cm^2/(rad/m), k = 0.25,
    # Wc = 0.8245, A_v(class 5) = 0.2095 cm^2 rad/m; 1 cm^2 = 1e-4 m^2.
    w = 0.5
    expected = 1e-4 * 0.25 * 0.2095 * 0.8245**2 / (w**2 * (w**2 + 0.8245**2))
    assert psd("fra_class_5", w) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(
    ("cls", "a_v", "a_a"),
    [
        (1, 1.2107, 3.3634),
        (2, 1.0181, 1.2107),
        (3, 0.6816, 0.4128),
        (4, 0.5376, 0.3027),
        (5, 0.2095, 0.0762),
        (6, 0.0339, 0.0339),
    ],
)
def test_fra_classes_vertical_and_alignment_by_hand(cls: int, a_v: float, a_a: float) -> None:
    # FRA classes 1-6 (Hamid & Yang 1981), same form for profile (A_v) and alignment (A_a).
    w = np.array([0.05, 1.0, 3.0])
    shape = 1e-4 * 0.25 * 0.8245**2 / (w**2 * (w**2 + 0.8245**2))
    np.testing.assert_allclose(psd(f"fra_class_{cls}", w), a_v * shape, rtol=1e-12)
    np.testing.assert_allclose(psd(f"fra_class_{cls}_alignment", w), a_a * shape, rtol=1e-12)


@pytest.mark.parametrize(("level", "a_v"), [(4, 0.5376), (5, 0.2095), (6, 0.0339)])
def test_us_levels_are_seed_000_values(level: int, a_v: float) -> None:
    # Seed 000 eq 7 with K = 0.25, Wc = 0.8245 and A_v = 0.5376 / 0.2095 / 0.0339 (levels 4-6),
    # identical to FRA classes 4-6.
    w = np.array([0.1, 0.8245, 2.0])
    expected = 1e-4 * 0.25 * a_v * 0.8245**2 / (w**2 * (w**2 + 0.8245**2))
    np.testing.assert_allclose(psd(f"us_level_{level}", w), expected, rtol=1e-12)
    np.testing.assert_array_equal(psd(f"us_level_{level}", w), psd(f"fra_class_{level}", w))


def test_german_low_and_high_interference_by_hand() -> None:
    # Seed 004 eq 2: S = A_v Wc^2 / ((W^2 + Wr^2)(W^2 + Wc^2)), A_v = 4.032e-7 m rad,
    # Wc = 0.8246, Wr = 0.0206 rad/m; high interference A_v = 1.080e-6 (same form).
    w = 0.1
    low = 4.032e-7 * 0.8246**2 / ((w**2 + 0.0206**2) * (w**2 + 0.8246**2))
    high = 1.080e-6 * 0.8246**2 / ((w**2 + 0.0206**2) * (w**2 + 0.8246**2))
    assert psd("german_low_interference", w) == pytest.approx(low, rel=1e-12)
    assert psd("german_high_interference", w) == pytest.approx(high, rel=1e-12)


def test_sato_short_wave_default_and_override() -> None:
    # Seed 004 eq 3: S = A / W^3, A in 4.15e-8 .. 5.0e-7 m rad (default: 4.15e-8).
    assert psd("sato_short_wave", 10.0) == pytest.approx(4.15e-8 / 1e3, rel=1e-12)
    assert psd("sato_short_wave", 10.0, A=5.0e-7) == pytest.approx(5.0e-7 / 1e3, rel=1e-12)
    # Override does not mutate the catalogue.
    assert get_psd("sato_short_wave").parameters["A"] == 4.15e-8


@pytest.mark.parametrize(("letter", "i"), [(c, i) for i, c in enumerate("abcdefgh")])
def test_iso8608_classes_by_hand(letter: str, i: int) -> None:
    # ISO 8608 / seed 001 eq 16: Gd(n) = Gd(n0)(n/n0)^-2, n0 = 0.1 cycle/m,
    # Gd(n0) = 16 * 4^i * 1e-6 m^3; S(W) = Gd(W / 2 pi) / (2 pi).
    gd0 = 16.0 * 4.0**i * 1e-6
    n = np.array([0.05, 0.1, 1.0])
    np.testing.assert_allclose(
        psd(f"iso8608_{letter}", TWO_PI * n), gd0 * (n / 0.1) ** -2 / TWO_PI, rtol=1e-12
    )
    # ISO 8608 Table 1 also lists Gd(W0) at W0 = 1 rad/m: 1, 4, 16, ... x 1e-6 m^3
    # (= Gd(n0) * 2 pi n0^2, rounded): the rad/m conversion must reproduce it within 1 %.
    # (the table's rounding: 2 pi n0^2 x 16 = 1.0053, measured 5.3e-3, 2026-12-16)
    assert psd(f"iso8608_{letter}", 1.0) == pytest.approx(4.0**i * 1e-6, rel=0.01)


def test_band_variance_matches_closed_forms() -> None:
    # FRA: int k A Wc^2 / (W^2 (W^2 + Wc^2)) dW = k A [-1/W - atan(W/Wc)/Wc].
    w1, w2 = TWO_PI / 100.0, TWO_PI / 1.0
    prim = lambda w: -1.0 / w - math.atan(w / 0.8245) / 0.8245  # noqa: E731
    fra = 1e-4 * 0.25 * 0.2095 * (prim(w2) - prim(w1))
    got = band_variance("fra_class_5", wavelength_min_m=1.0, wavelength_max_m=100.0)
    assert got == pytest.approx(fra, rel=1e-9)
    # ISO 8608, energy conservation S dW = Gd dn: int Gd(n0) n0^2 / n^2 dn.
    n1, n2 = 1.0 / 100.0, 1.0 / 1.0
    iso = 256e-6 * 0.1**2 * (1.0 / n1 - 1.0 / n2)
    got = band_variance("iso8608_c", wavelength_min_m=1.0, wavelength_max_m=100.0)
    assert got == pytest.approx(iso, rel=1e-9)


def test_catalogue_names_and_entry_metadata() -> None:
    names = psd_names()
    expected = (
        [f"fra_class_{i}" for i in range(1, 7)]
        + [f"fra_class_{i}_alignment" for i in range(1, 7)]
        + [
            "us_level_4",
            "us_level_5",
            "us_level_6",
            "german_low_interference",
            "german_high_interference",
            "sato_short_wave",
        ]
        + [f"iso8608_{c}" for c in "abcdefgh"]
    )
    assert set(expected) <= set(names)
    for name in names:
        entry = get_psd(name)
        lo, hi = entry.valid_band_rad_per_m
        assert 0.0 < lo < hi
        assert entry.source and entry.formula
        # A one-sided PSD is positive over its band.
        assert np.all(entry(np.geomspace(lo, hi, 5)) > 0.0)


# ------------------------------------------------------------------- fail fast
def test_unknown_psd_name_lists_allowed_names() -> None:
    with pytest.raises(ValueError, match=r"'fra_class_9'.*fra_class_5.*iso8608_c"):
        psd("fra_class_9", 1.0)
    with pytest.raises(ValueError, match="fra_class_9"):
        generate_profile(
            "fra_class_9",
            length_m=100,
            spacing_m=0.1,
            wavelength_min_m=1,
            wavelength_max_m=50,
            seed=0,
        )
    with pytest.raises(ValueError, match=r"unknown parameter 'B'.*A"):
        psd("sato_short_wave", 1.0, B=1.0)
    with pytest.raises(ValueError, match="omega"):
        psd("fra_class_5", -1.0)


GOOD = dict(length_m=100.0, spacing_m=0.1, wavelength_min_m=1.0, wavelength_max_m=50.0, seed=0)


@pytest.mark.parametrize(
    ("key", "value", "pattern"),
    [
        ("length_m", -10.0, r"length_m.*-10"),
        ("length_m", 0.0, r"length_m"),
        ("spacing_m", 0.0, r"spacing_m.*> 0"),
        ("spacing_m", float("nan"), r"spacing_m"),
        ("wavelength_min_m", 0.1, r"wavelength_min_m.*\[0\.2, 100\.0\).*0\.1"),
        ("wavelength_max_m", 200.0, r"wavelength_max_m.*\(1\.0, 100\.0\].*200"),
        ("wavelength_max_m", 0.5, r"wavelength_max_m"),
        ("seed", -1, r"seed"),
        ("seed", 1.5, r"seed"),
        ("method", "spline", r"method.*'spline'"),
        ("start_m", float("inf"), r"start_m"),
    ],
)
def test_generate_profile_rejects_bad_arguments(key: str, value: object, pattern: str) -> None:
    with pytest.raises(ValueError, match=pattern):
        generate_profile("fra_class_5", **{**GOOD, key: value})


# ------------------------------------------------------- generation: PSD and variance
@pytest.mark.parametrize(
    ("name", "lam_min", "lam_max"),
    [
        ("fra_class_5", 1.0, 100.0),
        ("german_low_interference", 1.0, 80.0),
        ("iso8608_c", 1.0, 100.0),
    ],
)
def test_generated_psd_matches_target(name: str, lam_min: float, lam_max: float) -> None:
    # Seed 000 Fig. 1/6: the PSD of the inverse-FFT sample must match the target. Welch
    # (Hann, 200 m segments) averaged over 10 seeds; inner band [2 W_min, W_max / 1.5] keeps
    # clear of the Welch main-lobe leakage at the band edges. A factor-2 (one-/two-sided)
    # error would show as 3 dB.
    acc = None
    for seed in range(10):
        prof = generate_profile(
            name,
            length_m=2000.0,
            spacing_m=0.1,
            wavelength_min_m=lam_min,
            wavelength_max_m=lam_max,
            seed=seed,
        )
        omega, s = profile_psd(prof, segment_m=200.0)
        acc = s if acc is None else acc + s
    inner = (omega >= 2.0 * TWO_PI / lam_max) & (omega <= TWO_PI / lam_min / 1.5)
    db = 10.0 * np.log10(acc[inner] / 10.0 / psd(name, omega[inner]))
    assert inner.sum() > 50
    # fixed seeds; measured (2026-12-16) max |dB| 0.33, mean 0.0086 over the three PSDs; 3x
    assert np.max(np.abs(db)) < 1.0
    assert abs(np.mean(db)) < 0.03  # no overall bias


def test_full_period_periodogram_equals_target_bin_by_bin() -> None:
    # Parseval with numpy's rfft: one-sided periodogram P_k = 2 |X_k|^2 / (N^2 dW),
    # dW = 2 pi / (N ds). With deterministic amplitudes (seed 000 eq 11) it equals S(W_k)
    # exactly at every interior band bin, for any seed.
    ds, length = 0.1, 500.0
    prof = generate_profile(
        "german_low_interference",
        length_m=length,
        spacing_m=ds,
        wavelength_min_m=1.0,
        wavelength_max_m=100.0,
        seed=7,
    )
    z = prof.elevation_m[:-1]  # one period (the last sample closes it)
    n = z.size
    d_omega = TWO_PI / (n * ds)
    omega = d_omega * np.arange(n // 2 + 1)
    per = 2.0 * np.abs(np.fft.rfft(z)) ** 2 / (n**2 * d_omega)
    interior = (omega > TWO_PI / 100.0 + d_omega) & (omega < TWO_PI / 1.0 - d_omega)
    np.testing.assert_allclose(
        per[interior], psd("german_low_interference", omega[interior]), rtol=1e-9
    )
    outside = (omega < TWO_PI / 100.0 - d_omega) | (omega > TWO_PI + d_omega)
    assert np.max(per[outside]) < 1e-20  # zero outside the band (and zero mean, bin 0)


@pytest.mark.parametrize("name", ["fra_class_5", "german_low_interference", "iso8608_c"])
def test_sample_variance_equals_band_integral(name: str) -> None:
    # sigma^2 = int_band S dW (one-sided convention); the FFT sample reproduces it up to the
    # discretisation of the band (second order in dW = 2 pi / 2000 m).
    prof = generate_profile(
        name,
        length_m=2000.0,
        spacing_m=0.1,
        wavelength_min_m=1.0,
        wavelength_max_m=100.0,
        seed=3,
    )
    target = band_variance(name, wavelength_min_m=1.0, wavelength_max_m=100.0)
    z = prof.elevation_m[:-1]
    assert abs(z.mean()) < 1e-12 * math.sqrt(target)  # zero mean over the period
    assert z.var() == pytest.approx(target, rel=1.5e-3)  # measured 4.7e-4 (2026-12-16); 3x


def test_trigonometric_method_variance_and_psd() -> None:
    # Trigonometric series: sum of sqrt(2 S dW) cos(W_j s + phi_j) has variance
    # sum S dW (midpoint rule of the band integral), up to cross terms O(1/(L dW)).
    kw = dict(length_m=1000.0, spacing_m=0.25, wavelength_min_m=1.0, wavelength_max_m=50.0)
    target = band_variance("fra_class_5", wavelength_min_m=1.0, wavelength_max_m=50.0)
    acc = None
    for seed in range(4):
        prof = generate_profile("fra_class_5", seed=seed, method="trigonometric", **kw)
        assert prof.elevation_m.var() == pytest.approx(target, rel=4e-3)  # 1.25e-3 (2026-12-16)
        omega, s = profile_psd(prof, segment_m=100.0)
        acc = s if acc is None else acc + s
    inner = (omega >= 2.0 * TWO_PI / 50.0) & (omega <= TWO_PI / 1.5)
    db = 10.0 * np.log10(acc[inner] / 4.0 / psd("fra_class_5", omega[inner]))
    assert np.max(np.abs(db)) < 1.5  # measured 0.53 (2026-12-16)


def test_profile_psd_scaling_on_white_noise() -> None:
    # White noise of variance sigma^2 at spacing ds: one-sided S_f = 2 sigma^2 ds
    # [m^2/(cycle/m)], so S_W = S_f / (2 pi) = sigma^2 ds / pi [m^2/(rad/m)].
    rng = np.random.default_rng(0)
    sigma, ds = 1e-3, 0.1
    prof = Profile(0.0, ds, sigma * rng.standard_normal(200_000))
    omega, s = profile_psd(prof, segment_m=100.0)
    assert omega[-1] == pytest.approx(math.pi / ds)  # Nyquist, W = 2 pi f
    # fixed seed: measured 2.1e-3 (2026-12-16); 3x
    assert np.mean(s[1:-1]) == pytest.approx(sigma**2 * ds / math.pi, rel=6e-3)


# ------------------------------------------------------------- reproducibility
def test_same_seed_same_profile_different_seed_different() -> None:
    a = generate_profile("fra_class_5", **GOOD)
    b = generate_profile("fra_class_5", **GOOD)
    c = generate_profile("fra_class_5", **{**GOOD, "seed": 1})
    np.testing.assert_array_equal(a.elevation_m, b.elevation_m)
    assert not np.allclose(a.elevation_m, c.elevation_m)
    # The start position shifts the profile, it does not change it.
    d = generate_profile("fra_class_5", **{**GOOD, "start_m": 25.0})
    np.testing.assert_array_equal(a.elevation_m, d.elevation_m)
    np.testing.assert_allclose(d.elevation(25.0 + a.distance_m), a.elevation_m, atol=1e-18)


def test_track_irregularity_from_psd_left_right() -> None:
    kw = dict(length_m=200.0, spacing_m=0.1, wavelength_min_m=1.0, wavelength_max_m=50.0)
    ti = TrackIrregularity.from_psd(
        "fra_class_5", lateral_psd="fra_class_5_alignment", seed=11, **kw
    )
    again = TrackIrregularity.from_psd(
        "fra_class_5", lateral_psd="fra_class_5_alignment", seed=11, **kw
    )
    np.testing.assert_array_equal(ti.vertical_left.elevation_m, again.vertical_left.elevation_m)
    # A SeedSequence seed is not consumed: passing it twice gives the same track as its int.
    ss = np.random.SeedSequence(11)
    for _ in range(2):
        via_ss = TrackIrregularity.from_psd("fra_class_5", seed=ss, **kw)
        np.testing.assert_array_equal(
            via_ss.vertical_right.elevation_m, ti.vertical_right.elevation_m
        )
    # Independent samples (derived seeds) for left and right, and for vertical and lateral.
    assert not np.allclose(ti.vertical_left.elevation_m, ti.vertical_right.elevation_m)
    assert not np.allclose(ti.lateral_left.elevation_m, ti.lateral_right.elevation_m)
    same = TrackIrregularity.from_psd("fra_class_5", seed=11, same_left_right=True, **kw)
    s = np.array([10.0, 10.0, 123.4, 123.4])
    side = np.array([0, 1, 0, 1])
    z, dz = same.vertical(s, side)
    assert z[0] == z[1] and z[2] == z[3] and dz[0] == dz[1]
    assert same.lateral_left is None and np.all(same.lateral(s, side)[0] == 0.0)
    # Side selection picks the matching rail.
    z, dz = ti.vertical(s, side)
    zl, dl = ti.vertical_left.evaluate(s)
    zr, dr = ti.vertical_right.evaluate(s)
    np.testing.assert_array_equal(z, np.where(side == 0, zl, zr))
    np.testing.assert_array_equal(dz, np.where(side == 0, dl, dr))
    with pytest.raises(ValueError, match="side"):
        ti.vertical(s, np.array([0, 1, 2, 0]))
    with pytest.raises(ValueError, match="side"):
        ti.vertical(s, np.array([0, 1]))
    zero = TrackIrregularity.zero()
    assert np.all(zero.vertical(s, side)[0] == 0.0) and np.all(zero.vertical(s, side)[1] == 0.0)


# --------------------------------------------------------------- profile evaluation
def test_profile_interpolation_slope_and_outside() -> None:
    # Piecewise-linear interpolation of z = a sin(k s): nodes exact, chord slope at a
    # segment midpoint = dz/ds there up to (k ds)^2 / 24 relative; zero outside.
    a, lam, ds = 2e-3, 10.0, 0.01
    k = TWO_PI / lam
    s_nodes = 5.0 + ds * np.arange(2001)
    prof = Profile(5.0, ds, a * np.sin(k * s_nodes))
    np.testing.assert_allclose(prof.elevation(s_nodes), a * np.sin(k * s_nodes), atol=1e-15)
    mid = s_nodes[:-1] + 0.5 * ds
    # (k ds)^2 / 24 = 1.64e-6; measured 1.64e-6 (2026-12-16); 3x
    np.testing.assert_allclose(prof.slope(mid), a * k * np.cos(k * mid), atol=a * k * 5e-6)
    z, dz = prof.evaluate(mid.reshape(40, 50))
    assert z.shape == (40, 50)
    np.testing.assert_array_equal(z.ravel(), prof.elevation(mid))
    np.testing.assert_array_equal(dz.ravel(), prof.slope(mid))
    z, dz = prof.evaluate(np.array([4.999, 25.0001, -1e3]))
    assert np.all(z == 0.0) and np.all(dz == 0.0)
    assert prof.elevation(prof.end_m) == pytest.approx(a * np.sin(k * 25.0), abs=1e-15)


def test_taper_removes_end_steps() -> None:
    # Outside the profile z = 0, so a profile ending at z != 0 is a step for the wheel; the
    # raised-cosine taper brings both ends to 0 and leaves the interior unchanged.
    prof = generate_profile("fra_class_5", **GOOD)
    tap = prof.with_taper(5.0)
    assert tap.elevation_m[0] == 0.0 and tap.elevation_m[-1] == pytest.approx(0.0, abs=1e-18)
    inner = (prof.distance_m > 5.0) & (prof.distance_m < prof.end_m - 5.0)
    np.testing.assert_array_equal(tap.elevation_m[inner], prof.elevation_m[inner])
    with pytest.raises(ValueError, match="ramp_m"):
        prof.with_taper(60.0)


def test_profile_validation() -> None:
    with pytest.raises(ValueError, match="ds_m"):
        Profile(0.0, 0.0, np.zeros(3))
    with pytest.raises(ValueError, match="elevation_m"):
        Profile(0.0, 0.1, np.zeros(1))
    with pytest.raises(ValueError, match=r"elevation_m.*index 1"):
        Profile(0.0, 0.1, np.array([0.0, np.nan, 0.0]))


# ---------------------------------------------------------------------- CSV
def test_generated_profile_csv_round_trip(tmp_path) -> None:
    prof = generate_profile("iso8608_c", **{**GOOD, "start_m": 12.5})
    path = prof.to_csv(tmp_path / "prof.csv")
    back = load_profile_csv(path)
    assert back.s0_m == pytest.approx(12.5) and back.ds_m == pytest.approx(0.1, rel=1e-12)
    assert back.n_points == prof.n_points
    np.testing.assert_allclose(back.elevation_m, prof.elevation_m, rtol=0, atol=1e-15)
    ti = TrackIrregularity.from_csv(vertical_left=path, vertical_right=path)
    assert ti.vertical_left is ti.vertical_right


def test_measured_profile_resampled_from_nonuniform_csv(tmp_path) -> None:
    # A linear ramp z = 1e-3 s is reproduced exactly by linear resampling, whatever the
    # original (non-uniform) stations; custom column names.
    rng = np.random.default_rng(5)
    d = np.cumsum(rng.uniform(0.05, 0.15, 400))
    pd.DataFrame({"chainage": d, "z": 1e-3 * d}).to_csv(tmp_path / "m.csv", index=False)
    prof = load_profile_csv(
        tmp_path / "m.csv", distance_column="chainage", elevation_column="z", spacing_m=0.1
    )
    assert prof.s0_m == d[0] and prof.ds_m == 0.1 and prof.end_m <= d[-1]
    np.testing.assert_allclose(prof.elevation_m, 1e-3 * prof.distance_m, atol=1e-15)
    np.testing.assert_allclose(prof.slope(prof.distance_m[:-1] + 0.05), 1e-3, rtol=1e-9)
    assert prof.name == "m" and "m.csv" in prof.source


def test_measured_profile_errors(tmp_path) -> None:
    bad = tmp_path / "bad.csv"
    pd.DataFrame({"distance_m": [0.0, 1.0, 0.5, 2.0], "elevation_m": [0, 1, 2, 3]}).to_csv(
        bad, index=False
    )
    with pytest.raises(
        ValueError,
        match=r"bad.csv:4:1: distance_m = 0.5 after 1 on line 3: the distance must strictly",
    ):
        load_profile_csv(bad)
    with pytest.raises(
        ValueError, match=r"bad.csv:1: no column 'x'.*the file has the columns distance_m"
    ):
        load_profile_csv(bad, distance_column="x")

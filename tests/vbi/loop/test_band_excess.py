"""The band-local gate of the Whittle form (vbi.loop.band_excess; issue 21).

Clean records are periodogram ordinates about the expected spectrum: exponential (Whittle
1953; Percival and Walden 1993, ch. 6), or ``F(2, nu)`` against a spectrum estimated from a
three-draw ensemble (``nu = 11.17``, vbi.loop.whittle.ensemble_dof), as in the loop. A mode
the model lacks multiplies a few ordinates of one channel in every passage by a factor ``a``.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from vbi.loop.band_excess import band_gate, band_scan, gumbel_exceedance
from vbi.loop.whittle import WhittleTerms

CHANNELS = ("body", "axle", "bridge_a", "bridge_u")
PASSAGE_HZ = (0.25, 0.30, 0.35)  # ordinate spacing of three passages (records of 8, 6.7, 5.7 s)
NU = 11.17  # ensemble_dof of three draws


def _record(rng, factor=1.0, band=(9.8, 10.5), channel="body", nu=NU):
    """Three passages, four channels, ordinates 0.5-20 Hz (``u`` exponential, or ``F(2, nu)``
    with the expected spectrum a mean of ``nu / 2`` exponentials); ``factor`` on the ordinates
    of ``band`` of ``channel``."""
    out = []
    for df in PASSAGE_HZ:
        f = np.arange(0.5, 20.0, df)
        chans = {}
        for c in CHANNELS:
            i = rng.exponential(size=f.size)
            s = np.ones(f.size) if math.isinf(nu) else rng.chisquare(nu, size=f.size) / nu
            if c == channel:
                i = np.where((f >= band[0]) & (f <= band[1]), factor * i, i)
            chans[c] = SimpleNamespace(whittle=WhittleTerms(f, i, s, np.zeros(f.size), 3, nu))
        out.append(SimpleNamespace(channels=chans))
    return out


def test_the_band_score_is_standard_normal_on_clean_ordinates_and_follows_a_level():
    # one window over the whole channel: z = sum (u - 1) / sqrt(N) of N exponential ordinates
    # (the score of the log-level and its Fisher information) is N(0, 1) on clean records and
    # (a - 1) sqrt(N) in the mean for a level a. Measured (400 records, N = 199): mean 0.10
    # (its sd 0.05), sd 1.02; a = 1.2: mean 2.89 (sd 1.15 / 10) against 0.2 sqrt(199) = 2.82
    rng = np.random.default_rng(3)
    n = sum(np.arange(0.5, 20.0, df).size for df in PASSAGE_HZ)
    clean = [band_scan(_record(rng, nu=math.inf), ["axle"], half_width=100.0) for _ in range(400)]
    z = np.array([b.z for b in clean])
    assert all(b.n_ordinates == n for b in clean)
    assert abs(float(np.mean(z))) < 0.2 and float(np.std(z)) == pytest.approx(1.0, abs=0.1)
    full = (0.0, 30.0)
    up = [band_scan(_record(rng, 1.2, full, "axle", math.inf), ["axle"], 100.0) for _ in range(100)]
    assert float(np.mean([b.z for b in up])) == pytest.approx(0.2 * math.sqrt(n), abs=0.35)


def test_a_strong_band_excess_is_located():
    # factor 10 on 9.8-10.5 Hz of the body channel (6-8 ordinates): the largest window over
    # all channels is the body's and centred in the band in 198 of 200 records (measured; one
    # record's exponential ordinates can hide a peak: 10 E is below 1 for E < 0.1)
    rng = np.random.default_rng(4)
    found = 0
    for _ in range(200):
        b = band_scan(_record(rng, factor=10.0))
        found += b.channel == "body" and 9.3 <= 0.5 * (b.low_hz + b.high_hz) <= 11.0
    assert found >= 192, found


def test_gumbel_exceedance_is_the_predictive_probability_of_a_new_maximum():
    # for Gumbel maxima the pivot is exact: a new maximum's probability among 8 clean ones is
    # uniform, P(p < 0.05) = 0.05 (measured 0.049 over 4000; the plug-in law with the
    # estimated parameters: 0.10). Beyond the Monte Carlo's largest replicate the plug-in law
    # takes over, continuous there.
    rng = np.random.default_rng(0)
    x = rng.gumbel(2.0, 0.5, size=(4000, 9))
    p = np.array([gumbel_exceedance(r[8], r[:8]) for r in x])
    assert float(np.mean(p < 0.05)) == pytest.approx(0.05, abs=0.012)
    clean = rng.gumbel(size=8)
    far = [gumbel_exceedance(v, clean) for v in (30.0, 40.0)]
    assert 0.0 < far[1] < far[0] < 1.0 / 40_000
    assert gumbel_exceedance(1.0, [1.0, 1.0, 1.0]) == 1.0


def test_the_gate_rarely_passes_clean_records_and_passes_a_band_excess():
    # the loop's use: 8 clean draws of the current model, four channels, quantile 0.95 and
    # the gate's share 0.2 of it (a Bonferroni share of 0.0025 a channel), F(2, nu)
    # ordinates. Measured over 400 clean records: passed in 0 (at a share of 1: in 6); a
    # factor 5 on 9.8-10.5 Hz of the body channel (6-8 ordinates; the independent half car's
    # bending has ratios 2.3-6.2 there) in 59 of 200, a factor 8 in 57 of 100, 10 in 72 of
    # 100. Here 120 and 60 records (measured 0 and 38)
    rng = np.random.default_rng(7)
    false = hit = 0
    for k in range(120):
        clean = [_record(rng) for _ in range(8)]
        false += band_gate(_record(rng), clean, CHANNELS).significant
        if k < 60:
            hit += band_gate(_record(rng, factor=8.0), clean, CHANNELS).significant
    assert false <= 3, false  # 2.5 %
    assert hit >= 26, hit  # 3 binomial sd below 38


def test_a_significant_band_starts_the_body_mode_of_the_independent_half_car(tmp_path):
    # the gate's window as a line family of kind "band_excess": the body-mode candidate of
    # the loop's catalogue starts its frequency at the window's centre, with the prior of a
    # speed-independent line (the profile-unknown bending's 9.89-10.49 Hz, centre 10.19 Hz)
    import independent_half_car as ihc

    from vbi.loop.band_excess import BandExcess, BandGate, band_family
    from vbi.loop.dataset import load_dataset
    from vbi.loop.effects import candidates
    from vbi.loop.signatures import BroadbandSignature, Signatures
    from vbi.scenario import load_scenario

    ds = load_dataset(ihc.make_dataset(tmp_path / "d", profile_known=False, seed=5).folder)
    sc = load_scenario(ds.scenario)
    gate = BandGate(
        BandExcess("carbody_front_az_mps2", 9.89, 10.49, 4.26, 8, 10.19, 5.1), 2.65, 1e-3, 4, True
    )
    speeds = {p.name: p.overrides["vehicle.speed_kmh"] / 3.6 for p in ds.passages}
    fam = band_family(gate, speeds)
    assert fam.kind == "band_excess" and fam.passages == tuple(speeds)
    assert fam.tolerance_hz == pytest.approx(0.30)
    sig = Signatures([], [fam], BroadbandSignature("none", 0.0, (), {}), [])
    body = next(
        c
        for c in candidates(sc, ds, sig, known_profile=False)
        if c.effect == "car_body_flexibility"
    )
    assert body.prior > 0.0 and "band excess at 10.19 Hz" in body.why
    assert body.parameters[0].start == pytest.approx(10.19)
    # without the band: no evidence, the mode starts at the band's default
    plain = Signatures([], [], BroadbandSignature("none", 0.0, (), {}), [])
    body = next(
        c
        for c in candidates(sc, ds, plain, known_profile=False)
        if c.effect == "car_body_flexibility"
    )
    assert body.prior == 0.0


def _with_model(record, factor, band=(9.8, 10.5), channel="body"):
    """``record`` against a model whose expected spectrum is ``factor`` times the declared
    one on ``band`` of ``channel`` (every channel and frequency with ``band=None``)."""
    out = []
    for p in record:
        chans = {}
        for c, cr in p.channels.items():
            t = cr.whittle
            on = (
                np.ones(t.frequency_hz.size, bool)
                if band is None
                else ((t.frequency_hz >= band[0]) & (t.frequency_hz <= band[1]))
            )
            s = np.where(on & (band is None or c == channel), factor * t.expected, t.expected)
            chans[c] = SimpleNamespace(
                whittle=WhittleTerms(t.frequency_hz, t.periodogram, s, t.noise, 3, t.dof)
            )
        out.append(SimpleNamespace(channels=chans))
    return out


def test_a_fit_that_holds_the_band_removes_it_and_a_level_change_does_not():
    # driver._band_evidence, the acceptance of a fit on a significant band's evidence: the
    # fitted model's band gate (the same clean draws) passes no band, and the gate's window
    # scores within the clean draws' largest |z|. A factor 8 on the body channel's 9.8-10.5
    # Hz: a model holding the factor (a mode there) removes the band; a level change of every
    # channel (x 1.3, 1.1 dB) or a factor 8 on the right band of another channel do not.
    # window_score over the gate's window is the gate's z. Measured: the gate passed 65 of 100
    # records; the mode removes the band in all 65 (at half its factor in 43, a quarter in 2),
    # the level in 0 (x 2 in 3: its other windows fall below the gate's level too), the wrong
    # channel in 0
    from vbi.loop.band_excess import window_score
    from vbi.loop.driver import _band_evidence

    rng = np.random.default_rng(11)
    obj = SimpleNamespace(form="whittle", channels=CHANNELS)
    seen = mode = level = wrong = 0
    for _ in range(100):
        cal = SimpleNamespace(residual_sets=[_record(rng) for _ in range(8)])
        rec = _record(rng, factor=8.0)
        gate = band_gate(rec, cal.residual_sets, CHANNELS)
        if not gate.significant:
            continue
        seen += 1
        e = gate.excess
        assert window_score(rec, e.channel, e.low_hz, e.high_hz) == pytest.approx(e.z, rel=1e-12)
        resolves = _band_evidence(obj, cal, gate, 0.95)
        mode += resolves(SimpleNamespace(residuals=_with_model(rec, 8.0)))[0]
        level += resolves(SimpleNamespace(residuals=_with_model(rec, 1.3, None)))[0]
        wrong += resolves(SimpleNamespace(residuals=_with_model(rec, 8.0, channel="axle")))[0]
    assert seen >= 50, seen  # 65 measured: a binomial 3 sd below
    assert mode >= seen - 2 and level == 0 and wrong == 0, (seen, mode, level, wrong)

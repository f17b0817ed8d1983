"""The independently written half car of ``independent_half_car.py`` checked against physics.

The module makes measured-style datasets for the loop's tests (issue 21) from its own numpy /
scipy model; these tests pin that model to closed forms (beam frequencies, Fryba's moving
force, the static influence line, the declared matrices' eigenvalues, the PSD of its profile
generator, the observed order of its integrator) and, in the one place where the package is
imported, to the package's own run of the declared scenario it writes.
"""

from __future__ import annotations

import math
import tomllib

import independent_half_car as ihc
import numpy as np
import pytest
from scipy import integrate, signal, stats

# the beam of every dataset: L = 25 m, EI = 2e10 N m^2, mu = 6000 kg/m
L, EI, MU = 25.0, 2.0e10, 6000.0


def _omega_closed_form(n: int) -> float:
    """Fryba 1999 eq. 1.13: omega_n = (n pi / L)^2 sqrt(EI / mu) [rad/s]."""
    return (n * math.pi / L) ** 2 * math.sqrt(EI / MU)


def test_fra_psd_is_the_catalogue_key_it_declares():
    # the declared scenario names vbi's catalogue PSD; the model's own formula must be it
    from vbi.track.psd import psd

    omega = np.geomspace(2 * np.pi / 40.0, 2 * np.pi / 1.0, 50)
    ref = psd(ihc.PSD_KEY, omega)
    np.testing.assert_allclose(ihc.fra_psd(omega), ref, rtol=1e-13)  # measured 0 (same formula)


@pytest.mark.parametrize("mode", [1, 3])
def test_beam_free_vibration_follows_closed_form_frequency_and_damping(mode):
    # Bridge alone (the vehicle 1 km before it): released from q_n = 1 mm in mode n, the
    # mid-span displacement is sin(n pi / 2) q_n(t) with the damped free response
    # q = q0 e^(-zeta w t) (cos w_d t + zeta / sqrt(1 - zeta^2) sin w_d t), w_d = w sqrt(1 -
    # zeta^2), w from Fryba eq. 1.13 (4.588 Hz for n = 1, 41.29 Hz for n = 3).
    beam = ihc.Beam(n_modes=4, damping_ratio=0.02)
    sys = ihc.CoupledModel(ihc.HalfCar(), beam, None, 10.0, -1000.0)
    y0 = np.zeros(sys.n_states)
    y0[4 + mode - 1] = 1e-3
    p = ihc.simulate_passage(
        speed_mps=10.0, start_m=-1000.0, duration_s=2.0, profile=None, beam=beam, initial_state=y0
    )
    w, z = _omega_closed_form(mode), 0.02
    wd = w * math.sqrt(1 - z * z)
    t = p.time_s
    ref = math.sin(mode * math.pi / 2) * 1e-3 * np.exp(-z * w * t)
    ref = ref * (np.cos(wd * t) + z / math.sqrt(1 - z * z) * np.sin(wd * t))
    err = np.abs(p.channels["bridge_midspan_uz_m"] - ref).max() / 1e-3
    # measured 6.6e-9 (mode 1) and 4.3e-5 (mode 3, RK4 at w h = 0.13)
    assert err < (2e-8 if mode == 1 else 1.3e-4), err


def test_moving_force_against_fryba_series():
    # Undamped beam under a constant force P moving at v from rest: each mode obeys
    # (mu L / 2)(q'' + w_n^2 q) = -P sin(W_n t), W_n = n pi v / L, so q_n = -(2 P / (mu L))
    # (sin W_n t - (W_n / w_n) sin w_n t) / (w_n^2 - W_n^2) while the force is on the span
    # (Fryba 1999, ch. 1, the moving force on an undamped beam); mid-span w = sum_n
    # sin(n pi / 2) q_n over the same modes as the model.
    beam = ihc.Beam(n_modes=6, damping_ratio=0.0)
    force, v = 1.0e5, 20.0
    t = np.arange(0.0, L / v, 1.0 / 200.0)
    got = ihc.moving_force_midspan(beam, force_N=force, speed_mps=v, time_s=t)
    ref = np.zeros_like(t)
    for n in range(1, 7):
        wn, big_w = _omega_closed_form(n), n * math.pi * v / L
        qn = -(2 * force / (MU * L)) * (np.sin(big_w * t) - big_w / wn * np.sin(wn * t))
        ref += math.sin(n * math.pi / 2) * qn / (wn**2 - big_w**2)
    err = np.abs(got - ref).max() / np.abs(ref).max()
    assert err < 1e-5, err  # measured 3.1e-6 (RK4, h = 0.5 ms: h w_6 = 0.52)


def test_slow_moving_force_follows_static_influence_line():
    # Quasi-static limit: at v = 0.5 m/s (speed parameter alpha = v / (2 f1 L) = 0.0022) the
    # mid-span deflection under a force P at a is the static influence line
    # w = -P a (3 L^2 - 4 a^2) / (48 EI) for a <= L / 2, symmetric (beam tables, e.g. Roark's
    # Formulas for Stress and Strain, 7th ed., table 8.1 case 1e), with 2 % modal damping. Six
    # modes (the static modal series (2 P L^3 / (pi^4 EI)) sum sin(n pi a / L) sin(n pi / 2) / n^4
    # truncated there is 7.2e-4 of the peak off the line), RK4 at 2 ms (h w_6 = 2.1 < 2.78).
    beam = ihc.Beam(n_modes=6, damping_ratio=0.02)
    force, v = 112815.0, 0.5
    t = np.arange(0.0, L / v, 1.0 / 10.0)
    got = ihc.moving_force_midspan(beam, force_N=force, speed_mps=v, time_s=t, steps_per_sample=50)
    a = np.minimum(v * t, L - v * t)
    ref = -force * a * (3 * L**2 - 4 * a**2) / (48 * EI)
    err = np.abs(got - ref).max() / (force * L**3 / (48 * EI))
    # measured 1.6e-3: the dynamic part, 0.75 alpha (0.72e-3 at 0.25 m/s, 3.2e-3 at 1 m/s)
    assert err < 5e-3, err


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    """A clean one-passage dataset (18 m/s, profile known, seed 3)."""
    return ihc.make_dataset(tmp_path_factory.mktemp("indep") / "clean", speeds=(18.0,), seed=3)


def _declared(made):
    with open(made.folder / "scenario.toml", "rb") as f:
        return made, tomllib.load(f)


def test_half_car_frequencies_are_those_of_the_declared_matrices(clean):
    # The model's equations (per body, module docstring) linearized on a rigid track (vehicle
    # far before the bridge) against the declared M, C, K of scenario.toml plus the contact
    # springs and dampers on the axles: the damped eigenvalues of
    # [[0, I], [-M^-1 (K + Kc), -M^-1 (C + Cc)]] (4 complex pairs: bounce and pitch near 1 Hz,
    # the axles near 7.9 Hz).
    _, sc = _declared(clean)
    par, con = sc["vehicle"]["parameters"], sc["contact"]
    m, c, k = (np.array(par[key], float) for key in ("mass", "damping", "stiffness"))
    tmap = np.array(par["contact_map"], float)
    k = k + con["stiffness_N_per_m"] * tmap.T @ tmap
    c = c + con["damping_Ns_per_m"] * tmap.T @ tmap
    a_ref = np.block(
        [[np.zeros((4, 4)), np.eye(4)], [-np.linalg.solve(m, k), -np.linalg.solve(m, c)]]
    )
    ref = np.sort_complex(np.linalg.eigvals(a_ref))

    sys = ihc.CoupledModel(ihc.HalfCar(), ihc.Beam(n_modes=4), None, 10.0, -1000.0)
    n = sys.n_states // 2
    cols = [sys.evaluate(np.zeros(1), e[:, None])[0][:, 0] for e in np.eye(2 * n)]
    acc = np.array(cols).T  # (n, 2n): linear, no constant term without a profile
    vehicle = np.r_[0:4, n : n + 4]
    a_mod = np.vstack([np.eye(2 * n)[n:][:4], acc[:4]])[:, vehicle]
    got = np.sort_complex(np.linalg.eigvals(a_mod))
    np.testing.assert_allclose(got, ref, rtol=1e-12)  # measured 2e-15
    f_hz = np.unique(np.round(np.abs(ref.imag) / (2 * np.pi), 3))
    assert f_hz.min() > 0.8 and f_hz.max() < 8.0, f_hz


def test_profile_psd_matches_its_target_within_the_chi_square_band():
    # One period of the spectral-representation sample (2 pi / dOmega = 627 m at 600 cells over
    # 1-40 m wavelengths), Welch with 51.2 m Hann segments, 50 % overlap: each ordinate is
    # S chi^2_nu / nu with nu = 2 K / (1 + 2 rho^2), rho = 0.167 the Hann overlap correlation
    # (Percival and Walden 1993, ch. 6, WOSA estimates); S(Omega) dOmega = G(n) dn, G in
    # m^2/(cycle/m).
    prof = ihc.spectral_profile(np.random.default_rng(11))
    d_omega = prof.omega[1] - prof.omega[0]
    ds = 0.05
    s = np.arange(0.0, 2 * np.pi / d_omega, ds)
    z = prof(s)[0]
    f, g = signal.welch(z, fs=1 / ds, window="hann", nperseg=1024, noverlap=512, detrend=False)
    omega, est = 2 * np.pi * f, g / (2 * np.pi)
    res = 2 * np.pi / (1024 * ds)  # one Welch bin [rad/m]
    inside = (omega > prof.omega[0] + 2 * res) & (omega < prof.omega[-1] - 2 * res)
    ratio = est[inside] / ihc.fra_psd(omega[inside])
    k_seg = (s.size - 512) // 512
    nu = 2 * k_seg / (1 + 2 * 0.167**2)
    lo, hi = stats.chi2.ppf([0.0005, 0.9995], nu) / nu
    # measured: ratios 0.869 to 1.189 over 46 bins against the band [0.44, 1.86] (nu = 43.6)
    assert np.all((ratio > lo) & (ratio < hi)), (ratio.min(), ratio.max(), lo, hi)
    # the band mean of log-ratios, measured 0.005, within 3 sigma = 3 sqrt(2 / nu / bins) = 0.095
    assert abs(np.mean(np.log(ratio))) < 3 * math.sqrt(2 / nu / ratio.size)
    # variance of one period = sum A_k^2 / 2 = midpoint rule of int S dOmega over the band
    var_ref = integrate.quad(ihc.fra_psd, prof.omega[0] - d_omega / 2, prof.omega[-1] + d_omega / 2)
    assert abs(z.var() / var_ref[0] - 1) < 4.5e-3, z.var() / var_ref[0]  # measured -1.5e-3


def test_integrator_converges_at_fourth_order():
    # Successive step halvings of a full passage (profile, both wheels crossing the span):
    # with the span entries and exits on the grid the differences fall by 2^4.
    prof = ihc.spectral_profile(np.random.default_rng(1), ramp_start_m=-12.0)
    kw = dict(speed_mps=15.0, start_m=-12.0, duration_s=2.6, profile=prof)
    runs = [ihc.simulate_passage(**kw, steps_per_sample=sps) for sps in (4, 8, 16)]
    ch = "bridge_midspan_az_mps2"
    d1 = np.abs(runs[0].channels[ch] - runs[1].channels[ch]).max()
    d2 = np.abs(runs[1].channels[ch] - runs[2].channels[ch]).max()
    order = math.log2(d1 / d2)
    assert order > 3.5, order  # measured 3.91 (differences 1.7e-3 and 1.2e-4 m/s^2)


def test_lost_contact_is_an_error():
    # 40 times the FRA class 5 profile lifts the wheels: the model has no lift-off and says so
    big = ihc.spectral_profile(np.random.default_rng(1), ramp_start_m=-12.0)
    big = ihc.Irregularity(big.omega, big.amplitude, big.phase, -12.0, 5.0, 40.0)
    with pytest.raises(RuntimeError, match="lost contact"):
        ihc.simulate_passage(speed_mps=18.0, start_m=-12.0, duration_s=2.0, profile=big)


def test_declared_scenario_is_read_and_agrees_with_the_clean_truth(clean):
    # The one place the package runs: its dataset reader and scenario validation accept the
    # folder, and its run of the declared scenario (RK3 at 1 ms, linear profile interpolation
    # at 1 cm) reproduces the clean truth (RK4 at 0.5 ms, analytic profile) channel by channel.
    from vbi.loop.dataset import check_against_model, load_dataset
    from vbi.overrides import apply_overrides
    from vbi.scenario import load_scenario, validate
    from vbi.simulate import simulate

    made = clean
    ds = load_dataset(made.folder)
    sc = load_scenario(ds.scenario)
    validate(sc)
    (passage,) = ds.passages
    res = simulate(scenario=apply_overrides(sc, passage.overrides)).data
    check_against_model(
        ds, set(res.columns), {passage.file: passage.overrides["simulation.duration_s"]}
    )
    truth = made.passages[0]
    t = res.index.to_numpy(float)
    # relative RMS differences, measured at 18 m/s: 6.9e-5, 2.1e-3, 4.6e-3, 3.5e-6 (the
    # axle: the package's piecewise-constant profile slope through the contact damper; the
    # bridge acceleration: RK3 at 1 ms, 7e-4 at 0.25 ms)
    tol = {
        "carbody_front_az_mps2": 2e-4,
        "axle_front_az_mps2": 6e-3,
        "bridge_midspan_az_mps2": 1.2e-2,
        "bridge_midspan_uz_m": 1.2e-5,
    }
    for ch, col, _ in ihc.CHANNELS:
        ref = truth.channels[ch]
        y = np.interp(truth.time_s, t, res[col].to_numpy(float))
        rel = math.sqrt(np.mean((y - ref) ** 2) / np.mean(ref**2))
        assert rel < tol[ch], (ch, rel)


def _records(made):
    """The passage files of a dataset as {channel: array} per passage."""
    out = []
    for p in made.passages:
        data = np.loadtxt(made.folder / p.file, delimiter=",", skiprows=1)
        out.append(dict(zip(("time_s", *ihc.CHANNEL_NAMES), data.T, strict=True)))
    return out


def test_records_are_the_truth_plus_the_declared_noise(clean):
    # the files hold the noise-free channels plus white noise of the declared rms (1 passage
    # of 723 samples: the sample rms within 3 sigma = 3 / sqrt(2 * 723) = 8 % of it)
    (rec,) = _records(clean)
    truth = clean.passages[0]
    np.testing.assert_allclose(rec["time_s"], truth.time_s, atol=1e-12)
    for ch, _, noise in ihc.CHANNELS:
        resid = rec[ch] - truth.channels[ch]
        assert abs(resid.std() / noise - 1) < 3 / math.sqrt(2 * resid.size), (ch, resid.std())


def test_mains_line_and_impulse_train_definitions():
    # record effects: a 50 Hz sinusoid of 0.05 m/s^2 on the car-body channel only (its
    # least-squares amplitude over 10 s at 200 Hz); half-sine pulses every 0.37 s of 0.3 m/s^2
    # peak on the bridge acceleration only, independent of speed
    t = np.arange(0.0, 10.0, 1 / 200)
    rng = np.random.default_rng(0)
    zero = {ch: np.zeros_like(t) for ch in ihc.CHANNEL_NAMES}
    mains, chans = ihc.MainsLine(), dict(zero)
    ihc._add_effect_to_records(mains, t, chans, rng)
    basis = np.column_stack([np.sin(2 * np.pi * 50 * t), np.cos(2 * np.pi * 50 * t)])
    coef = np.linalg.lstsq(basis, chans[mains.channel], rcond=None)[0]
    assert abs(np.hypot(*coef) - 0.05) < 1e-12
    assert all(not chans[ch].any() for ch in ihc.CHANNEL_NAMES if ch != mains.channel)
    train, chans = ihc.ImpulseTrain(), dict(zero)
    ihc._add_effect_to_records(train, t, chans, rng)
    y = chans[train.channel]
    starts = t[1:][(y[1:] > 0) & (y[:-1] == 0)]  # first sample of each pulse
    assert np.ptp(np.diff(starts) - train.period_s) < 1.01 / 200  # one sample of jitter
    assert starts.size == pytest.approx(10.0 / train.period_s, abs=1)
    assert 0.0 < y.max() <= train.amplitude
    assert all(not chans[ch].any() for ch in ihc.CHANNEL_NAMES if ch != train.channel)


def test_irregularity_level_scales_the_profile_driven_response(clean, tmp_path):
    # the model is linear: records(1.6 r) - records(r) = 0.6 (records(r) - records(0)) on every
    # channel, noise-free (measured 1e-14 to 3e-13 of the peak, round-off; same under the
    # Prescott, Haswell and Zen OpenBLAS kernels)
    level = ihc.make_dataset(tmp_path / "lvl", effect="irregularity_level", speeds=(18.0,), seed=3)
    truth = clean.passages[0]
    flat = ihc.simulate_passage(
        speed_mps=18.0, start_m=truth.start_m, duration_s=truth.time_s[-1], profile=None
    )
    for ch in ihc.CHANNEL_NAMES:
        lhs = level.passages[0].channels[ch] - truth.channels[ch]
        rhs = 0.6 * (truth.channels[ch] - flat.channels[ch])
        err = np.abs(lhs - rhs).max() / np.abs(rhs).max()
        assert err < 1e-11, (ch, err)


def test_out_of_round_wheel_is_a_line_at_its_order(clean, tmp_path):
    # an order-3 radius deviation of the front wheel (R = 0.5 m) excites the axle at
    # f = 3 v / (2 pi R) = 17.19 Hz at 18 m/s: after a 1 s transient a sinusoid at f explains
    # the difference to the clean record, a 5 % higher line does not
    oor = ihc.make_dataset(tmp_path / "oor", effect="out_of_round_wheel", speeds=(18.0,), seed=3)
    truth = clean.passages[0]
    t = truth.time_s
    d = oor.passages[0].channels["axle_front_az_mps2"] - truth.channels["axle_front_az_mps2"]
    late = t > 1.0

    def r2(f):
        basis = np.column_stack([np.sin(2 * np.pi * f * t), np.cos(2 * np.pi * f * t)])[late]
        resid = d[late] - basis @ np.linalg.lstsq(basis, d[late], rcond=None)[0]
        return 1 - resid.var() / d[late].var()

    f = 3 * 18.0 / (2 * np.pi * 0.5)
    assert r2(f) > 0.999, r2(f)  # measured 0.99982
    assert r2(1.05 * f) < 0.05, r2(1.05 * f)  # measured 0.010


def test_car_body_bending_mode_shape_and_frequency(clean, tmp_path):
    # Blevins (1979) table 8-1, free-free beam, first mode: zero moment and shear (second and
    # third derivatives) at both ends, orthogonal to bounce and pitch (int psi = int x psi =
    # 0), unit mean square, end value 2
    bend = ihc.CarBodyBending()
    half = bend.body_length_m / 2
    x = np.linspace(-half, half, 40001)
    psi, dx = bend.shape(x), x[1] - x[0]
    d2 = np.gradient(np.gradient(psi, dx), dx)
    d3 = np.gradient(d2, dx)
    beta = 4.730040744862704 / bend.body_length_m
    for end in (0, -1):  # measured 2.5e-7 and 3.2e-3 (finite differences of 1e-4 L)
        assert abs(d2[end]) < 1e-6 * beta**2 and abs(d3[end]) < 1e-2 * beta**3
    assert abs(np.trapezoid(psi, x)) < 1e-8 * half  # measured 1.5e-8 m (trapezoid rule)
    assert abs(np.trapezoid(x * psi, x)) < 1e-9 * half**2  # measured 7e-14 m^2
    # measured 1.2e-8 off (the shape's own 20001-point normalization)
    assert np.trapezoid(psi**2, x) / bend.body_length_m == pytest.approx(1.0, abs=4e-8)
    assert abs(psi[0]) == pytest.approx(2.0, abs=1e-6)
    # without the suspension the model's body mode is 9.5 Hz at 2 %; with it (psi = 0.387 at
    # the suspension points) the coupled mode is 9.497 Hz at 2.27 % (damped eigenvalues)
    free = ihc.HalfCar(suspension_stiffness_N_per_m=0.0, suspension_damping_Ns_per_m=0.0)
    for car, f_ref, z_ref in ((free, 9.5, 0.02), (ihc.HalfCar(), 9.4969, 0.02271)):
        sys = ihc.CoupledModel(car, ihc.Beam(n_modes=4), None, 10.0, -1000.0, bending=bend)
        n = sys.n_states // 2
        acc = np.array([sys.evaluate(np.zeros(1), e[:, None])[0][:, 0] for e in np.eye(2 * n)]).T
        ev = np.linalg.eigvals(np.vstack([np.eye(2 * n)[n:], acc]))
        ev = ev[(ev.imag > 0) & (np.abs(np.abs(ev) / (2 * np.pi) - 9.5) < 0.3)]
        assert ev.size == 1
        assert abs(ev[0]) / (2 * np.pi) == pytest.approx(f_ref, rel=1e-4)
        assert -ev[0].real / abs(ev[0]) == pytest.approx(z_ref, rel=1e-3)
    # in the records: the car-body channel's difference to the clean one peaks near the mode
    # (measured 9.23 Hz at 18 m/s: the forced response of one 3.6 s passage under a profile
    # spectrum falling as Omega^-4 peaks below the mode's 9.497 Hz)
    made = ihc.make_dataset(tmp_path / "bend", effect="car_body_bending", speeds=(18.0,), seed=3)
    ch = "carbody_front_az_mps2"
    d = made.passages[0].channels[ch] - clean.passages[0].channels[ch]
    f, pxx = signal.periodogram(d, fs=200.0, nfft=8192)
    assert f[np.argmax(pxx)] == pytest.approx(9.5, rel=0.05)


def test_profile_unknown_dataset_declares_the_catalogue_psd(tmp_path):
    # profile unknown: no profile.csv, irregularity.kind = "psd" of the catalogue key and band
    # the model drew from; the package's reader and validation accept it
    from vbi.loop.dataset import load_dataset
    from vbi.scenario import load_scenario, validate

    made = ihc.make_dataset(tmp_path / "unknown", profile_known=False, speeds=(18.0,), seed=4)
    assert not (made.folder / "profile.csv").exists()
    _, sc = _declared(made)
    irr = sc["irregularity"]
    assert (irr["kind"], irr["psd"]) == ("psd", ihc.PSD_KEY)
    band = (irr["wavelength_min_m"], irr["wavelength_max_m"])
    assert band == ihc.WAVELENGTH_BAND_M
    assert sc["vehicle"]["start_m"] == made.passages[0].start_m == -50.0
    validate(load_scenario(made.folder / "scenario.toml"))
    (passage,) = load_dataset(made.folder).passages
    assert passage.overrides["vehicle.speed_kmh"] == pytest.approx(3.6 * 18.0)
    # the truth's profile follows the declared spectrum: the variance of the draw over the
    # band (600 cells) is the band integral of fra_class_5 to the midpoint rule
    var = np.sum(made.profile.amplitude**2) / 2
    lo, hi = 2 * np.pi / band[1], 2 * np.pi / band[0]
    assert var == pytest.approx(integrate.quad(ihc.fra_psd, lo, hi)[0], rel=1.5e-3)  # -4.8e-4

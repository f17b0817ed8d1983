"""Side-face (guide-face) irregularity of the straddle contact: scenario keys and what the
guide tyres feel.

Sources: a guide tyre is a linear radial spring-damper on its face (seed 000 eq 21,
``K_G Dz + C_G Dz'``; eq 22: ``Dz_GLF = ... + z_GLe(t)``), so with the bogie held on the
centreline its force follows the face profile with the transfer ``K_G + i 2 pi f C_G`` at the
temporal frequency ``f = V / lambda`` (a spatial PSD ``S(Omega)`` [m^2/(rad/m)] is
``S(2 pi f / V) 2 pi / V`` [m^2/Hz] in time, seed 000 eq 8's ``S(f) df = S(Omega) dOmega``);
the rear guide tyre on a face sees the front one's input ``2 s_G / V`` later (eq 22).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder
from scipy.signal import welch

from vbi.config import ScenarioError
from vbi.scenario import load_scenario
from vbi.scenario_parts import build_irregularity
from vbi.systems.tyre_irregularity import TyreIrregularity
from vbi.track.geometry import Alignment, Straight
from vbi.track.irregularity import TrackIrregularity, generate_profile
from vbi.track.psd import psd as psd_fn
from vehicles.straddle_bogie import straddle_tyre_set
from vehicles.straddle_seed000 import add_seed000_car, bogie_layout
from vehicles.straddle_seed000_params import Seed000Parameters

EXAMPLE = Path(__file__).resolve().parents[2] / "vbi" / "examples"
SEED000_3D = EXAMPLE / "straddle_seed000_3d_us5_40kmh.toml"


def test_independent_faces_with_shared_running_surfaces():
    # seed 000: one running-surface profile for the left and right driving tyres (sec. 3) but
    # four face excitations z_GLe, z_GRe, z_SLe, z_SRe (eq 22): the example asks for
    # independent left and right faces
    sc = load_scenario(SEED000_3D)
    irr = build_irregularity(sc.irregularity, ".", -50.0, 250.0)
    assert irr.vertical_left is irr.vertical_right
    assert irr.lateral_left is not irr.lateral_right
    r = np.corrcoef(irr.lateral_left.elevation_m, irr.lateral_right.elevation_m)[0, 1]
    assert abs(r) < 0.1  # two independent draws over 300 m: measured -0.02
    # default (key unset): the faces follow same_left_right, as before the key existed
    same = sc.replace(**{"irregularity.lateral_same_left_right": None})
    irr = build_irregularity(same.irregularity, ".", -50.0, 250.0)
    assert irr.lateral_left is irr.lateral_right
    # its own seed: another draw of the faces, the running surfaces unchanged
    other = sc.replace(**{"irregularity.lateral_seed": 5})
    irr2 = build_irregularity(other.irregularity, ".", -50.0, 250.0)
    base = build_irregularity(sc.irregularity, ".", -50.0, 250.0)
    np.testing.assert_array_equal(irr2.vertical_left.elevation_m, base.vertical_left.elevation_m)
    assert not np.array_equal(irr2.lateral_left.elevation_m, base.lateral_left.elevation_m)


def test_face_keys_without_a_face_profile_are_errors():
    sc = load_scenario(SEED000_3D)
    with pytest.raises(ScenarioError, match=r"irregularity\.lateral_seed = 3.*lateral_psd"):
        sc.replace(
            **{
                "irregularity.lateral_psd": "",
                "irregularity.lateral_same_left_right": None,
                "irregularity.lateral_seed": 3,
            }
        )
    with pytest.raises(ScenarioError, match=r"irregularity\.lateral_same_left_right.*true or"):
        sc.replace(**{"irregularity.lateral_same_left_right": "maybe"})
    vertical = load_scenario(EXAMPLE / "straddle_seed000_us5_40kmh.toml")
    with pytest.raises(ScenarioError, match="lateral_same_left_right"):
        vertical.replace(**{"irregularity.lateral_same_left_right": False})


PICK = ("steer1_left", "steer2_left", "steer1_right", "stab1_left")


def _face_profiles():
    kw = dict(
        length_m=1000.0, spacing_m=0.05, wavelength_min_m=0.5, wavelength_max_m=5.0, start_m=-100.0
    )
    return [generate_profile("iso8608_a", seed=k, **kw) for k in (11, 12, 13)]


@pytest.fixture(scope="module")
def guide_forces():
    left, right, _ = _face_profiles()
    return _guide_forces(TrackIrregularity(lateral_left=left, lateral_right=right))


@pytest.fixture(scope="module")
def lower_face_forces():
    left, right, lower = _face_profiles()
    irr = TrackIrregularity(
        lateral_left=left, lateral_right=right, lower_lateral_left=lower, lower_lateral_right=lower
    )
    return _guide_forces(irr)


def _guide_forces(irr: TrackIrregularity):
    """Radial forces of bogie 1's :data:`PICK` tyres less their preloads, with the car carried
    along the straight at 40 km/h on its design pose (bodies held: no response), on
    independent short-wave ISO 8608 grade A faces (0.5-5 m: 2.2-22 Hz; no lift-off of the
    12 kN preload), sampled at V / ds (one profile sample per step); and the arc length of
    the front guide tyre and of the stabilizing tyre."""
    p = Seed000Parameters()
    v = 40.0 / 3.6
    al = Alignment([Straight(1200.0)], start_xyz_m=(-150.0, 0.0, 0.0))
    b = DiagramBuilder()
    # the tyres half-way between profile samples (at a sample the piecewise-linear profile's
    # slope jumps, and rounding picks either side)
    s0 = 0.025
    car = add_seed000_car(b, al, p, speed_mps=v, start_m=s0, irregularity=irr)
    ctx = b.Build().CreateDefaultContext()
    car.set_pose_on_track(ctx)
    plant = car.plant
    x0 = plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(ctx)).copy()
    chains = [car.bodies.car_body_joints, *car.bodies.bogie_joints]
    ix = np.array([c[0].position_start() for c in chains])
    fs = v / 0.05
    t = np.arange(int(80.0 * fs)) / fs
    names = car.tyre_names
    pick = [names.index(f"bogie1_{n}") for n in PICK]
    forces = np.empty((t.size, len(pick)))
    for k, tk in enumerate(t):  # evaluations of the contact, not a simulation
        x = x0.copy()
        x[ix] += v * tk
        x[plant.num_positions() + ix] = v
        forces[k] = car.contact.evaluate(x, time_s=tk, speed_mps=v, start_m=s0).Fz[pick]
    preload = np.array([p.guide_preload_N] * 3 + [p.stabilizing_preload_N])
    s_front = s0 + p.half_bogie_distance_m + p.guide_half_wheelbase_m + v * t
    s_stab = s0 + p.half_bogie_distance_m + v * t
    return p, v, fs, forces - preload, irr.lateral_left.elevation(s_front), s_front, s_stab


def _band_levels(x, fs, bands, seg_s=16.0):
    f, s = welch(x - x.mean(), fs=fs, nperseg=int(seg_s * fs))
    return f, s, np.array([s[(f >= lo) & (f < hi)].sum() for lo, hi in bands])


OCTAVES = [(2.8, 5.6), (5.6, 11.2), (11.2, 20.0)]  # inside the faces' 2.2-22 Hz


def test_guide_force_spectrum_follows_the_face_profile(guide_forces):
    p, v, fs, df, z, _, _ = guide_forces
    h2 = lambda f: p.guide_stiffness_N_per_m**2 + (2 * math.pi * f * p.guide_damping_Ns_per_m) ** 2  # noqa: E731
    # (1) bin by bin against the face profile under the tyre (same samples, same Welch):
    # S_F = |K_G + i w C_G|^2 S_z, measured within 0.005 dB per octave (the contact's
    # deflection rate is the profile's segment slope, (2 / ds) tan(w ds / 2V) rather than
    # w / V on the damping part): 0.015 dB
    f, sf, bf = _band_levels(df[:, 0], fs, OCTAVES)
    _, sz, _ = _band_levels(z, fs, OCTAVES)
    pred = np.array([(h2(f) * sz)[(f >= lo) & (f < hi)].sum() for lo, hi in OCTAVES])
    db = 10 * np.log10(bf / pred)
    assert np.max(np.abs(db)) < 0.015, db
    # (2) against the catalogue's ISO 8608 grade A at f = V / lambda (seed 001 eq 16):
    # S_F = |H|^2 S(2 pi f / V) 2 pi / V; one 890 m realization, measured -0.14, +0.11,
    # -0.36 dB per octave (its random scatter): 1.1 dB
    analytic = h2(f) * psd_fn("iso8608_a", 2 * math.pi * f / v) * 2 * math.pi / v
    ref = np.array([analytic[(f >= lo) & (f < hi)].sum() for lo, hi in OCTAVES])
    db = 10 * np.log10(bf / ref)
    assert np.max(np.abs(db)) < 1.1, db


def test_rear_guide_tyre_sees_the_front_ones_face_later_and_the_faces_are_independent(
    guide_forces,
):
    p, v, fs, df, _, _, _ = guide_forces
    lag = 2 * p.guide_half_wheelbase_m / v * fs  # eq 22: 2 s_G / V = 50 samples of 0.05 m
    n = int(round(lag))
    assert n == pytest.approx(lag, abs=1e-9)
    # measured 4e-9 N of 5 kN (the same profile samples at both tyres)
    np.testing.assert_allclose(df[n:, 1], df[:-n, 0], atol=1e-6 * np.abs(df[:, 0]).max())
    # left and right faces independent: measured correlation -0.016
    assert abs(np.corrcoef(df[:, 0], df[:, 2])[0, 1]) < 0.1


def _radial(k, c, v, profile, s):
    """``K Dz + C Dz'`` of a face tyre on ``profile`` at arc lengths ``s`` (eqs 21-22)."""
    z, slope = profile.evaluate(s)
    return k * z + c * v * slope


def test_stabilizing_tyres_follow_their_own_lower_faces(guide_forces, lower_face_forces):
    # seed 000 eq 22: z_SLe apart from z_GLe. Without lower profiles a stabilizing tyre runs on
    # its face's (guide) profile at its own arc length; with them on the lower one, and the
    # guide tyres do not change. Measured 4e-9 N of 3 kN (the same interpolation): 1e-6 of
    # the largest force
    p, v, _, df, _, s_front, s_stab = guide_forces
    _, _, _, df_low, _, _, _ = lower_face_forces
    left, _, lower = _face_profiles()
    ks, cs = p.stabilizing_stiffness_N_per_m, p.stabilizing_damping_Ns_per_m
    tol = 1e-6 * np.abs(df).max()
    np.testing.assert_allclose(df[:, 3], _radial(ks, cs, v, left, s_stab), atol=tol)
    np.testing.assert_allclose(df_low[:, 3], _radial(ks, cs, v, lower, s_stab), atol=tol)
    np.testing.assert_array_equal(df_low[:, :3], df[:, :3])
    kg, cg = p.guide_stiffness_N_per_m, p.guide_damping_Ns_per_m
    np.testing.assert_allclose(df[:, 0], _radial(kg, cg, v, left, s_front), atol=tol)


def test_one_table_lookup_holds_the_lower_faces():
    # the contact's fused lookup (one table over all tyres) gives what the per-surface calls
    # give, bit for bit, with lower-face profiles (vbi.systems.tyre_irregularity)
    left, right, lower = _face_profiles()
    irr = TrackIrregularity(lateral_left=left, lateral_right=right, lower_lateral_left=lower)
    tyres = straddle_tyre_set(bogie_layout(Seed000Parameters())).tyres
    ti = TyreIrregularity(irr, tyres)
    assert ti.fused
    stab = np.flatnonzero(tyres.lower_face)
    for s0 in np.linspace(-50.0, 850.0, 2001):  # (nt,) calls, as the contact makes them
        s = s0 + 0.37 * np.arange(tyres.n)
        fused, grouped = ti(s), ti._by_groups(s)
        np.testing.assert_array_equal(fused[0], grouped[0])
        np.testing.assert_array_equal(fused[1], grouped[1])
        assert fused[0][stab[0]] == lower.evaluate(s[stab[:1]])[0][0]
        assert fused[0][stab[1]] == 0.0  # the right lower face has no profile


def test_stabilizing_psd_key_gives_the_lower_faces_their_own_profiles():
    sc = load_scenario(SEED000_3D)
    base = build_irregularity(sc.irregularity, ".", -50.0, 250.0)
    assert not base.has_lower_faces  # default: one profile per face
    own = sc.replace(**{"irregularity.stabilizing_psd": "iso8608_a"})
    irr = build_irregularity(own.irregularity, ".", -50.0, 1950.0)  # 2 km: 40 x 50 m waves
    assert irr.has_lower_faces and irr.lower_lateral_left is not irr.lower_lateral_right
    guide = build_irregularity(sc.irregularity, ".", -50.0, 1950.0).lateral_left.elevation_m
    np.testing.assert_array_equal(irr.lateral_left.elevation_m, guide)
    r = np.corrcoef(irr.lower_lateral_left.elevation_m, irr.lateral_left.elevation_m)[0, 1]
    assert abs(r) < 0.1  # independent of the guide face above it: measured -0.03
    with pytest.raises(ScenarioError, match=r"irregularity\.stabilizing_psd = 'iso_a'.*iso8608_a"):
        sc.replace(**{"irregularity.stabilizing_psd": "iso_a"})

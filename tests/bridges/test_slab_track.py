"""Seed 004's slab track on elastic layers (bridges.slab_track): statics, cut-on and P2
frequencies, modal statics, bad input."""

import dataclasses

import numpy as np
import pytest
import scipy.linalg
import scipy.sparse.linalg as spla

from bridges.slab_track import SlabTrack, SlabTrackParameters, slab_track_modes
from vbi.config import ScenarioError
from vehicles.linear_models import RailwayCarParameters, hertz_constant

P0 = SlabTrackParameters()
EI_R = P0.rail_youngs_modulus_Pa * P0.rail_second_moment_m4
M_R = P0.rail_density_kg_per_m3 * P0.rail_area_m2
K_PAD, L_PAD = P0.fastener_stiffness_N_per_m, P0.fastener_spacing_m


def _embankment(params: SlabTrackParameters) -> SlabTrack:
    return SlabTrack.build(
        params, spans_m=[], girder_flexural_rigidity_Nm2=1.0, girder_mass_per_length_kg_per_m=1.0
    )


def _rail_deflection(track: SlabTrack, s: float, force: float) -> float:
    """Downward rail deflection [m] at ``s`` under a downward ``force`` [N] there (full FE)."""
    u = spla.spsolve(track.stiffness.tocsc(), track.load_vector(s, -force))
    return -u[track.rail_dofs[np.argmin(np.abs(track.node_s_m - s)), 0]]


def _discrete_support_deflection(pads: np.ndarray, s: float, force: float) -> float:
    """The rail on discrete springs, exactly: a simply supported Euler-Bernoulli beam one bay
    beyond the outer pads, the deflection by its closed-form influence line (Roark's Formulas,
    7th ed., table 8.1 case 1e) and the pad forces from compatibility ``(I + k G) w = g P``."""
    a0, length = pads[0] - L_PAD, pads[-1] - pads[0] + 2 * L_PAD

    def g(x, a):
        x, a = np.asarray(x) - a0, np.asarray(a) - a0
        b = length - a
        far = length - x
        inner = np.where(
            x <= a, b * x * (length**2 - b**2 - x**2), a * far * (length**2 - a**2 - far**2)
        )
        return inner / (6 * EI_R * length)

    w = np.linalg.solve(
        np.eye(pads.size) + K_PAD * g(pads[:, None], pads[None, :]), g(pads, s) * force
    )
    return float(g(s, s) * force - (K_PAD * g(s, pads)) @ w)


@pytest.mark.parametrize("where", ["over_pad", "mid_bay"])
def test_static_wheel_load_on_the_rail_matches_the_discrete_support_and_winkler(where):
    # the slab held (mortar 1e6 times stiffer): the rail alone on its fastenings, 80 m long
    params = dataclasses.replace(P0, mortar_stiffness_N_per_m2=4.8e13, embankment_m=40.0)
    track = _embankment(params)
    s = 0.0 if where == "over_pad" else L_PAD / 2
    force = 1.0e5
    fe = _rail_deflection(track, s, force)
    exact = _discrete_support_deflection(track.node_s_m[track.pad_nodes], s, force)
    # Hermite elements are exact for nodal loads; what is left is the slab's residual
    # compliance on the stiffened mortar: measured 2.27e-6 / 2.25e-6 (2026-12-23); 3x
    assert fe == pytest.approx(exact, rel=7e-6)
    # Winkler with the pads smeared, k = k_rs / l: w0 = P beta / (2 k), beta = (k / 4 EI)^(1/4)
    # (Hetenyi 1946); beta l = 0.72 here
    k = K_PAD / L_PAD
    beta = (k / (4 * EI_R)) ** 0.25
    winkler = force * beta / (2 * k)
    # the discrete-support effect: stiffer over a pad, softer mid-bay; measured -0.245 % and
    # +0.452 % (the exact discrete solution, above); asserted to 1e-4 of the Winkler value
    effect = {"over_pad": -2.45e-3, "mid_bay": 4.52e-3}[where]
    assert exact / winkler - 1 == pytest.approx(effect, abs=1e-4)


def _two_layer_cut_on_hz() -> np.ndarray:
    """Cut-on frequencies [Hz] of the uniform (zero-wavenumber) motion of the rail on the pads
    smeared (k_rs / l) on the slab on the mortar: the 2-DOF system per metre of track."""
    k, ks = K_PAD / L_PAD, P0.mortar_stiffness_N_per_m2
    lam = scipy.linalg.eigh(
        np.array([[k, -k], [-k, k + ks]]),
        np.diag([M_R, P0.slab_mass_per_length_kg_per_m]),
        eigvals_only=True,
    )
    return np.sqrt(lam) / (2 * np.pi)


@pytest.fixture(scope="module")
def embankment_modes():
    params = dataclasses.replace(P0, embankment_m=40.0, n_modes=300)
    return slab_track_modes(
        params, spans_m=[], girder_flexural_rigidity_Nm2=1.0, girder_mass_per_length_kg_per_m=1.0
    )


def test_track_and_rail_on_pad_resonances_are_the_two_layer_cut_on_frequencies(embankment_modes):
    f = embankment_modes.modal.frequencies_hz
    f_slab, f_rail = _two_layer_cut_on_hz()  # 43.70 Hz and 149.94 Hz
    # lowest mode: rail and slab together on the mortar (the free track translating);
    # measured -4.5e-6 (2026-12-23); 3x
    assert f[0] == pytest.approx(f_slab, rel=1.5e-5)
    # the rail on its pads against the slab: the first mode with rail and slab in opposite
    # phase; measured -7.3e-4 (the pads' end bays, the shortest wavenumber); 3x
    rail = embankment_modes.layers["rail"].values
    slab = embankment_modes.layers["slab"].values
    opposite = np.flatnonzero(np.einsum("im,im->m", rail, slab) < 0)
    assert f[opposite[0]] == pytest.approx(f_rail, rel=2.2e-3)


@pytest.mark.parametrize("s0", [0.0, L_PAD / 2], ids=["over_pad", "mid_bay"])
def test_p2_resonance_of_the_wheelset_on_the_track(embankment_modes, s0):
    # P2: the unsprung mass on the track (through the linearized Hertz spring at the static
    # wheel load) bouncing together. Reference: Rayleigh's quotient with the static deflection
    # shape of the full FE track, k_t = P / w0 and m_eff = u^T M u / w0^2 (an upper bound).
    car = RailwayCarParameters()
    load = 9.81 * (car.body_mass_kg + 2 * car.bogie_mass_kg + 4 * car.wheelset_mass_kg) / 4
    k_hertz = 1.5 * load ** (1 / 3) / hertz_constant(car.wheel_radius_m)  # d/dd (d / G)^1.5
    mw = car.wheelset_mass_kg
    modal, track = embankment_modes.modal, embankment_modes.track
    phi = modal.contact_vertical.evaluate(np.array([s0]))[0][0]
    n = modal.n_modes
    k = np.zeros((n + 1, n + 1))
    k[:n, :n] = np.diag(modal.modal_masses_kg * modal.omegas**2) + k_hertz * np.outer(phi, phi)
    k[:n, n] = k[n, :n] = -k_hertz * phi
    k[n, n] = k_hertz
    m = np.diag(np.append(modal.modal_masses_kg, mw))
    lam, vec = scipy.linalg.eigh(k, m)
    share = vec[n] ** 2 * mw / np.einsum("im,ij,jm->m", vec, m, vec)
    p2 = np.sqrt(lam[np.argmax(share)]) / (2 * np.pi)
    u = spla.spsolve(track.stiffness.tocsc(), track.load_vector(s0, -1.0))
    w0 = -u[track.rail_dofs[np.argmin(np.abs(track.node_s_m - s0)), 0]]
    m_eff = (u @ (track.mass @ u)) / w0**2  # measured 263 kg (rail and slab)
    k_series = 1.0 / (w0 + 1.0 / k_hertz)  # measured k_t = 5.9e7 N/m, Hertz 1.2e9 N/m
    rayleigh = np.sqrt(k_series / (mw + m_eff)) / (2 * np.pi)  # 33.55 Hz
    # measured P2 32.64 Hz, 2.7 % below Rayleigh's bound (2026-12-23); the massless track's
    # sqrt(k / m_w) would give 37.7 Hz
    assert 0.0 < rayleigh / p2 - 1.0 < 0.08


def test_modal_statics_converge_to_the_full_fe_track_on_the_girder():
    # a wheel load parked at the girder's mid-span: the modal static deflection
    # sum phi_n^2 P / (m_n omega_n^2) against the full FE solve, as modes are added
    params = dataclasses.replace(P0, n_modes=800, embankment_m=20.25)  # 1136 FE DOFs
    kw = dict(
        spans_m=[32.0], girder_flexural_rigidity_Nm2=4.485e10 * 5.49,
        girder_mass_per_length_kg_per_m=22250.0,
    )  # fmt: skip
    modes = slab_track_modes(params, **kw)
    full = _rail_deflection(modes.track, 16.0, 1.0)
    modal = modes.modal
    phi = modal.contact_vertical.evaluate(np.array([16.0]))[0][0]
    terms = phi**2 / (modal.modal_masses_kg * modal.omegas**2)
    errors = {n: abs(terms[:n].sum() / full - 1.0) for n in (100, 200, 400, 800)}
    # measured 7.4e-2, 8.8e-3, 8.6e-4, 6.6e-6 (2026-12-23; at 800 of the mesh's 1136 modes
    # the FE model itself is nearly complete). The truncated tail of a beam's point-load
    # statics sums 1 / (EI k_n^4) over k_n ~ n: error ~ N^-3; measured order 3.21 (100 to 400)
    order = np.log2(errors[100] / errors[400]) / 2
    assert order == pytest.approx(3.0, abs=0.5)
    assert errors[400] < 2.6e-3


def test_bad_track_inputs_are_named_before_anything_is_built():
    with pytest.raises(ScenarioError, match=r"track\.slab\.fastener_spacing_m = 0\.625 does not"):
        SlabTrack.build(
            dataclasses.replace(P0, embankment_m=60.0),
            spans_m=[32.0], girder_flexural_rigidity_Nm2=1.0, girder_mass_per_length_kg_per_m=1.0,
        )  # fmt: skip
    with pytest.raises(ScenarioError, match=r"track\.slab\.embankment_m = 600\.25 .*longer than"):
        SlabTrack.build(
            dataclasses.replace(P0, embankment_m=600.25),
            spans_m=[32.0], girder_flexural_rigidity_Nm2=1.0, girder_mass_per_length_kg_per_m=1.0,
        )  # fmt: skip

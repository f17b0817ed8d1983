"""Seed 002's coach at 45 km/h: spectral peaks of the car-body accelerations (Tables 2-3).

The vertical response is that of the scenario ``coach_seed002_45kmh`` (17-DOF vertical kind)
by the linearized Diagram (:mod:`vbi.linearize`, rigid track, independent rails); the lateral
one from the 9-DOF lateral model (:func:`vehicles.coach_seed002.coach_lateral`, matrix route:
the vehicle kind is vertical only, its wheelsets follow the alignment rigidly). Seed 002's
track PSD (its Figure 4, Indian main-line track) is not tabulated: the stand-in is FRA class 4
(vertical) and FRA class 4 alignment, 0.5-80 m. Peaks are the local maxima of the PSD on a
2.5 mHz grid. Seed 002 Tables 2-3 (g^2/Hz x 1e-4) are quoted below; their analytical columns
come from the paper's FE (UFBP) model, the measured ones from the coach at 45 km/h.

Ours beside the paper (measured 2026-12-16), vertical: 0.900 (paper 0.966 / measured 0.976),
1.565 (1.812 / 1.831), 2.666 (2.658), 4.251 (4.409 / 4.028), 8.533 (8.456 / 9.033),
11.995 (11.90 / 11.96) Hz; lateral: 0.611 (0.785 / 0.916), 1.555 (1.752 / 1.984),
9.336 (9.422 / 9.436) Hz, none at 13.29 / 13.356 Hz (ours 12.795 and 13.618).
"""

from pathlib import Path

import numpy as np
import pytest
from scipy.signal import find_peaks

from vbi.frequency.linear_system import frequency_response, rigid_track_model
from vbi.frequency.spectra import temporal_psd, wheel_response_psd
from vbi.linearize import linearize_scenario, response_spectrum
from vbi.scenario import load_scenario
from vehicles.coach_seed002 import (
    SPEED_MPS,
    CoachParameters,
    coach_lateral,
    coach_seed002_vertical,
)

EXAMPLES = Path(__file__).resolve().parents[3] / "vbi" / "examples"
G = 9.81
F_HZ = np.linspace(0.2, 15.0, 5921)  # 2.5 mHz
BAND_M = (0.5, 80.0)  # wavelengths: input up to V / 0.5 m = 25 Hz, past Table 3's 13.4 Hz

#: seed 002 Table 2, vertical acceleration at car cg: (Hz, g^2/Hz x 1e-4)
TABLE2_ANALYTICAL = [(0.966, 5.576), (1.812, 2.051), (2.658, 0.584), (4.409, 3.240),
                     (8.456, 2.914), (11.90, 1.179)]  # fmt: skip
TABLE2_MEASURED = [(0.976, 1.494), (1.831, 4.463), (3.051, 1.839), (4.028, 3.345),
                   (9.033, 3.418), (11.96, 0.681)]  # fmt: skip
#: seed 002 Table 3, lateral acceleration at car cg
TABLE3_ANALYTICAL = [(0.785, 2.471), (1.752, 60.0), (9.422, 50.0), (13.290, 6.237)]
TABLE3_MEASURED = [(0.916, 60.0), (1.984, 40.0), (2.899, 4.314), (9.436, 9.874),
                   (13.356, 4.261)]  # fmt: skip


@pytest.fixture(scope="module")
def vertical():
    """Car-body vertical acceleration PSD [g^2/Hz x 1e-4] on F_HZ and its peak frequencies."""
    sc = load_scenario(EXAMPLES / "coach_seed002_45kmh.toml").replace(
        **{"irregularity.wavelength_min_m": BAND_M[0], "irregularity.wavelength_max_m": BAND_M[1]}
    )
    lin = linearize_scenario(sc, ["vehicle_body_z_acceleration_mps2"])
    psd = response_spectrum(lin, F_HZ).psd[:, 0] / G**2 * 1e4
    return psd, F_HZ[find_peaks(psd)[0]]


@pytest.fixture(scope="module")
def lateral():
    model = coach_lateral(CoachParameters())
    s_r = temporal_psd(
        "fra_class_4_alignment",
        F_HZ,
        SPEED_MPS,
        wavelength_min_m=BAND_M[0],
        wavelength_max_m=BAND_M[1],
    )
    h = frequency_response(model, F_HZ, outputs=["body_y"], quantity="acceleration")
    psd = wheel_response_psd(h, F_HZ, s_r, model.input_offsets_m, SPEED_MPS)[:, 0] / G**2 * 1e4
    return psd, F_HZ[find_peaks(psd)[0]]


def _nearest(peaks: np.ndarray, f: float) -> float:
    return float(peaks[np.argmin(np.abs(peaks - f))])


@pytest.mark.parametrize(
    ("paper_hz", "tol"),
    [
        (2.658, 0.01),  # measured +0.30 %
        (4.409, 0.05),  # measured -3.6 % (ours 4.251 lies between 4.409 and measured 4.028)
        (8.456, 0.027),  # measured +0.91 %
        (11.90, 0.024),  # measured +0.80 %
    ],
)
def test_vertical_peaks_at_table2_frequencies(vertical, paper_hz, tol):
    # These peaks are set by the wheel time lags of seed 002 Table 1 (b = 2.896, 14.63 m at
    # 12.5 m/s) through the vehicle's receptances: they move with neither suspension estimate.
    _, peaks = vertical
    assert _nearest(peaks, paper_hz) == pytest.approx(paper_hz, rel=tol)


@pytest.mark.xfail(
    strict=True,
    reason="first vertical peak at 0.900 Hz vs seed 002's 0.966 Hz (measured 0.976): the "
    "car-body bounce (undamped 1.04 Hz) is heavily damped by the paper's 600 N s/cm secondary "
    "dampers (zeta about 0.56), so the PSD peak sits where the falling input PSD, the "
    "bogie-distance filter (maximum at V / 14.63 m = 0.854 Hz) and |H|^2 balance; with a flat "
    "input it is at 0.965 Hz, with FRA 4 / FRA 6 / German low-interference / US 5 at 0.900 Hz, "
    "and the secondary stiffness moves it little (0.937 Hz at 6e5 N/m, +58 %). Seed 002's "
    "track PSD (Figure 4) is needed to reproduce it.",
)
def test_first_vertical_peak_at_table2(vertical):
    _, peaks = vertical
    assert _nearest(peaks, 0.966) == pytest.approx(0.966, rel=0.02)


@pytest.mark.xfail(
    strict=True,
    reason="second vertical peak at 1.565 Hz vs seed 002's 1.812 Hz (measured 1.831): at the "
    "car-body centre the rigid body's bounce sees the two bogies through cos^2(pi f 14.63 m "
    "/ V), whose second maximum is 1.709 Hz; under a PSD falling with f the rigid model's peak "
    "lies below it. A peak above 1.709 Hz needs what the rigid model lacks (the paper's FE "
    "model: car-body flexibility).",
)
def test_second_vertical_peak_at_table2(vertical):
    _, peaks = vertical
    assert _nearest(peaks, 1.812) == pytest.approx(1.812, rel=0.02)


def test_lateral_peak_at_table3(lateral):
    # 9.422 Hz (measured 9.436): ours 9.336, -0.91 %.
    _, peaks = lateral
    assert _nearest(peaks, 9.422) == pytest.approx(9.422, rel=0.027)


@pytest.mark.xfail(
    strict=True,
    reason="lowest lateral peaks at 0.611 and 1.555 Hz vs seed 002's 0.785 and 1.752 Hz "
    "(measured 0.916, 1.984): the 9-DOF lateral model's sway modes (undamped 0.53, 0.97, "
    "1.18 Hz) rest on estimated swing-link and primary lateral stiffnesses with rigid "
    "wheel-rail lateral contact (no creep); seed 002 gives neither.",
)
def test_low_lateral_peaks_at_table3(lateral):
    _, peaks = lateral
    for f in (0.785, 1.752):
        assert _nearest(peaks, f) == pytest.approx(f, rel=0.05)


def _lagged_psd(model, f_hz, s_r, output, sides, coherence):
    """Acceleration PSD of ``output`` written out from the matrices (seed 002 eqs 5-9),
    independently of :func:`frequency_response` and :func:`wheel_response_psd`: for each
    frequency ``Z = K + T^T k_c T + i w (C + T^T c_c T) - w^2 M``, ``x_j = Z^-1 T_j k_c,j``
    per contact ``j``, ``H_j = -w^2 x_j[output]``, ``G_s = sum_{j on rail s} H_j
    exp(-i w d_j / V)``, ``S = S_r (|G_0|^2 + |G_1|^2 + 2 gamma Re(G_0^* G_1))``."""
    i = model.dof_names.index(output)
    t, kc, cc = model.input_map, model.contact_stiffness, model.contact_damping
    out = np.empty(len(f_hz))
    for n, (f, s) in enumerate(zip(f_hz, s_r, strict=True)):
        w = 2.0 * np.pi * f
        z = (model.stiffness + t.T @ np.diag(kc) @ t - w * w * model.mass
             + 1j * w * (model.damping + t.T @ np.diag(cc) @ t))  # fmt: skip
        h = -w * w * np.linalg.solve(z, t.T * (kc + 1j * w * cc))[i]
        g = [np.sum((h * np.exp(-1j * w * model.input_offsets_m / SPEED_MPS))[sides == r])
             for r in (0, 1)]  # fmt: skip
        out[n] = s * (abs(g[0]) ** 2 + abs(g[1]) ** 2 + 2 * coherence * (g[0].conj() * g[1]).real)
    return out


def test_rigid_model_response_at_the_measured_peaks(vertical, lateral):
    # The response at the measured peaks of Tables 2-3 from physics: the 17-DOF matrices
    # (vertical: the Hertz contacts linearized at the static load, independent rails, gamma =
    # 0) and the 9-DOF lateral matrices (one alignment under all wheelsets) through the lagged
    # wheel inputs written out in _lagged_psd. The vertical PSD comes from the linearized
    # Diagram (another route: vbi.linearize), the lateral one from frequency_response and
    # wheel_response_psd. Measured agreement (largest over the peaks; Haswell and Zen,
    # Prescott 4.9e-9 and 1.8e-14): vertical 7.8e-9 relative (the Diagram's central-difference
    # linearization), lateral 1.8e-14 (round-off); tolerances 3e-8 and 1e-13. A zero
    # response fails.
    s_v = temporal_psd("fra_class_4", F_HZ, SPEED_MPS, wavelength_min_m=BAND_M[0],
                       wavelength_max_m=BAND_M[1]) / G**2 * 1e4  # fmt: skip
    s_l = temporal_psd("fra_class_4_alignment", F_HZ, SPEED_MPS, wavelength_min_m=BAND_M[0],
                       wavelength_max_m=BAND_M[1]) / G**2 * 1e4  # fmt: skip
    vert = rigid_track_model(coach_seed002_vertical(CoachParameters()))
    lat = coach_lateral(CoachParameters())
    cases = (
        (vertical, TABLE2_MEASURED[1:], vert, s_v, "body_z", vert.input_sides, 0.0, 3e-8),
        (lateral, TABLE3_MEASURED, lat, s_l, "body_y", lat.input_sides, 1.0, 1e-13),
    )
    for (psd, _), table, model, s_r, output, sides, gamma, rtol in cases:
        f = np.array([row[0] for row in table])
        k = np.searchsorted(F_HZ, f)  # the grid points at or just above the measured peaks
        expected = _lagged_psd(model, F_HZ[k], s_r[k], output, sides, gamma)
        assert np.all(expected > 0.0)
        assert psd[k] == pytest.approx(expected, rel=rtol)
        # Seed 002 sec. 7-8: the rigid-body model underestimates the measured response. Ours
        # (g^2/Hz x 1e-4): vertical 0.116 / 4.463 (1.831 Hz), 0.0142 / 1.839, 0.146 / 3.345,
        # 0.00144 / 3.418, 0.00614 / 0.681; lateral 0.408 / 60, 0.00143 / 40, 0.00357 /
        # 4.314, 0.0753 / 9.874, 0.00033 / 4.261: 0.0004 to 0.044 of the measurement. The
        # first vertical peak is the exception (test below).
        ours = np.interp(f, F_HZ, psd)
        assert np.all(ours < np.array([row[1] for row in table]))


@pytest.mark.xfail(
    strict=True,
    reason="at 0.976 Hz ours is 1.93e-4 g^2/Hz against the measured 1.494e-4: the FRA class "
    "4 stand-in is rougher at 13 m wavelength than seed 002's main-line track (its Figure 4 "
    "is not tabulated)",
)
def test_first_vertical_peak_is_below_the_measurement(vertical):
    psd, _ = vertical
    assert np.interp(0.976, F_HZ, psd) < 1.494


def test_coach_example_starts_in_static_equilibrium_on_its_irregular_track():
    # Under the example's FRA 4 profile the eight wheels stand on -15 to +22 mm while a Hertz
    # contact deflects 0.07 mm: Newton now starts from the rigid-ground guess with the
    # irregularity under the wheels (vbi.motion.LinearVehicleMotion), and converges (before:
    # "residual acceleration -46 m/s^2" with wheels lifted off). At equilibrium the wheel
    # loads carry the weight: measured 7e-14 relative.
    from vbi.diagram import build_coupled_model
    from vbi.simulate import static_equilibrium

    model = build_coupled_model(load_scenario(EXAMPLES / "coach_seed002_45kmh.toml"))
    ctx = model.diagram.CreateDefaultContext()
    static_equilibrium(model, ctx)
    c = model.contact
    forces = c.wheel_forces_port.Eval(c.GetMyContextFromRoot(ctx))
    weight = model.vehicle_model.total_mass_kg * model.scenario.simulation.gravity_mps2
    assert np.all(forces > 0.0)
    assert forces.sum() == pytest.approx(weight, rel=1e-9)

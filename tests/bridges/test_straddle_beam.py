"""Straddle track beam (bridges/straddle_beam.py): section constants, spans, modes, alignment.

Sources: rectangle and thin-walled box section constants (Roark, 7th ed., Table 10.7; the
exact Saint-Venant series for the rectangle, Timoshenko & Goodier sec. 109), the static
mid-span deflection of a simply supported beam P L^3 / (48 E I) and twist T L / (4 G J) as
the modal sums' limit (Fryba 1999, ch. 1), seed 001 eq 17 and Fig. 3 (cant ramp on the
transitions, 9 % on R = 100 m).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bridges.library import bridge_names, build_bridge, get_bridge, is_straddle
from bridges.straddle_beam import StraddleBeamSection, straddle_modal_model


def _grid_moments(sec: StraddleBeamSection, d: float = 0.0025) -> tuple[float, float, float]:
    """Area and second moments of the section by a midpoint grid of ``d`` cells, aligned with
    the walls (independent of the rectangle formulas)."""
    b, h = sec.width_m, sec.depth_m
    ny, nz = round(b / d), round(h / d)
    y = (np.arange(ny) + 0.5) * d - b / 2
    z = -(np.arange(nz) + 0.5) * d  # below the top
    yy, zz = np.meshgrid(y, z)
    solid = np.ones_like(yy, dtype=bool)
    if sec.kind == "box":
        cell = (np.abs(yy) < b / 2 - sec.web_m) & (zz < -sec.top_flange_m)
        cell &= zz > -(h - sec.bottom_flange_m)
        solid &= ~cell
    da = d * d
    area = solid.sum() * da
    zc = (zz * solid).sum() * da / area
    iv = (((zz - zc) ** 2) * solid).sum() * da
    il = ((yy**2) * solid).sum() * da
    return area, iv, il


@pytest.mark.parametrize("kind", ["solid", "box"])
def test_section_constants_against_a_grid_integration(kind):
    sec = StraddleBeamSection(kind=kind)
    area, iv, il = _grid_moments(sec)
    # 2.5 mm midpoint grid: measured 1.3e-5 relative at most (I lateral); 4e-5 catches a wrong
    # formula
    assert sec.area_m2 == pytest.approx(area, rel=4e-5)
    assert sec.vertical_second_moment_m4 == pytest.approx(iv, rel=4e-5)
    assert sec.lateral_second_moment_m4 == pytest.approx(il, rel=4e-5)
    assert sec.width_m == 0.69  # seed 001 sec. 3.2


def test_torsion_constants():
    solid = StraddleBeamSection(kind="solid")
    b, h = solid.width_m, solid.depth_m
    n = np.arange(1, 200, 2)
    # Saint-Venant series (Timoshenko & Goodier): J = h b^3 / 3 (1 - 192 b / (pi^5 h) sum ...)
    exact = (
        h
        * b**3
        / 3
        * (1 - 192 * b / (math.pi**5 * h) * np.sum(np.tanh(n * math.pi * h / (2 * b)) / n**5))
    )
    # Roark's fit at b/h = 0.46: measured 8e-4
    assert solid.torsion_constant_m4 == pytest.approx(exact, rel=2.4e-3)
    box = StraddleBeamSection(kind="box")
    bm, hm = 0.69 - 0.16, 1.5 - 0.225
    bredt = 4 * (bm * hm) ** 2 / (2 * hm / 0.16 + bm / 0.25 + bm / 0.20)
    assert box.torsion_constant_m4 == pytest.approx(bredt, rel=1e-12)


def test_modal_sums_give_the_static_midspan_deflection_and_twist():
    line = get_bridge("seed001_a2_r100")
    sec = line.section
    model = straddle_modal_model(line, n_modes=1200, damping_ratio=0.0, grid_m=None)
    e, g = sec.material.youngs_modulus_Pa, sec.material.shear_modulus_Pa
    s_mid = np.array([line.pier_stations_m[3] + 12.5])  # mid-span of span 4 (on the arc)
    k = model.modal_masses_kg * (2 * np.pi * model.frequencies_hz) ** 2
    flex = {}
    for d in ("vertical", "lateral", "torsion"):
        phi, _ = getattr(model, d).evaluate(s_mid)
        flex[d] = phi[0]
    length = 25.0
    # static flexibility sum_n phi_n^2 / k_n -> L^3 / (48 E I) (bending), L / (4 G J) (twist);
    # 1200 modes over 7 spans and 3 families: measured 6e-6 (bending, its tail falls as 1/n^4)
    # and 4.1e-3 (torsion orders up to ~100, the tail falls as 1/n^2)
    v = np.sum(flex["vertical"] ** 2 / k)
    assert v == pytest.approx(length**3 / (48 * e * sec.vertical_second_moment_m4), rel=2e-5)
    t = np.sum(flex["torsion"] ** 2 / k)
    assert t == pytest.approx(length / (4 * g * sec.torsion_constant_m4), rel=0.012)
    # a twist about the centroid moves the running surface sideways by -0.75 m x theta
    tors = flex["torsion"] != 0
    np.testing.assert_allclose(flex["lateral"][tors], -0.75 * flex["torsion"][tors], rtol=1e-12)


def test_seed001_lines_cant_and_transitions():
    names = [n for n in bridge_names() if n.startswith("seed001_")]
    assert len(names) == 5 and all(is_straddle(n) for n in names)
    al = get_bridge("seed001_a2_r100").alignment()
    gamma = math.atan(0.09)  # seed 001 eq 17 with 9 %
    s = np.array([10.0, 25.0, 37.5, 50.0, 87.5, 125.0, 137.5, 150.0])
    np.testing.assert_allclose(
        al.cant(s), [0, 0, gamma / 2, gamma, gamma, gamma, gamma / 2, 0], atol=1e-12
    )  # Fig. 3: linear ramps on the 25 m transitions
    np.testing.assert_allclose(al.curvature(np.array([87.5])), 1 / 100.0, rtol=1e-12)
    with pytest.raises(ValueError, match="straddle track-beam"):
        build_bridge("seed001_a2_r100")
    with pytest.raises(ValueError, match="kind"):
        StraddleBeamSection(kind="tee")
    with pytest.raises(ValueError, match="misses the side faces"):
        StraddleBeamSection().check_face_height("steering tyre", 1.8)


def test_tabulated_shapes_equal_the_sines():
    line = get_bridge("seed001_a1_r50")
    exact = straddle_modal_model(line, n_modes=60, grid_m=None)
    table = straddle_modal_model(line, n_modes=60)  # 0.1 m grid, exact values and slopes
    s = np.random.default_rng(1).uniform(-2.0, line.length_m + 2.0, 4000)
    for d in ("vertical", "lateral", "torsion"):
        (p0, d0), (p1, d1) = getattr(exact, d).evaluate(s), getattr(table, d).evaluate(s)
        # cubic Hermite on 0.1 m, the kinks at the piers kept: measured 4.1e-8 (values, unit
        # amplitude) and 2.0e-6 of the largest slope
        assert np.abs(p1 - p0).max() < 1.2e-7
        assert np.abs(d1 - d0).max() < 6e-6 * np.abs(d0).max()

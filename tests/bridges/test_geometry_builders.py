"""Geometry builders: sections, girders (frame and shell), bearings, piers, lines, report."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
import scipy.sparse.linalg as spla

from bridges.eigen import modal_analysis
from bridges.fe.beam3d import add_beams
from bridges.fe.mesh import FEModel, chain, straight_line
from bridges.fe.sections import STEEL, rectangle
from bridges.fe.spring import add_springs, spring_forces, spring_matrices
from bridges.girder import (
    GirderPath,
    add_frame_girder,
    station_count,
    sweep_shell_mesh,
)
from bridges.library import bridge_names, build_bridge, get_bridge, is_straddle
from bridges.line import BearingSpec, LineSpec, SpanSpec, build_line
from bridges.report import TABLE_COLUMNS, classify_modes, modes_report, plot_span_modes
from bridges.sections_library import (
    MonorailTrackBeamParams,
    closed_box,
    monorail_track_beam,
    sectorial_coordinate,
    warping_constant,
)
from vbi.track.geometry import Alignment, Arc, Straight

PARAMS = MonorailTrackBeamParams()
PLATES = monorail_track_beam(PARAMS)


# ---------------------------------------------------------------------------------- sections
def test_track_beam_properties_match_sum_of_rectangles():
    # Reference: the five walls as l x t rectangles summed with the parallel-axis theorem
    # (Steiner), written out by hand here, independent of plate_segments' vectorized code.
    p = PARAMS
    zb, zt = -p.t_bottom_m / 2, p.depth_m - p.t_bottom_m - p.t_top_m / 2
    yw, ys = (p.width_m - p.t_web_m) / 2, p.slot_width_m / 2
    h_web, b_top, b_bot = zt - zb, 2 * yw, yw - ys
    rects = [  # (area, y_c, z_c, own I about horizontal axis, own I about vertical axis)
        (b_top * p.t_top_m, 0.0, zt, b_top * p.t_top_m**3 / 12, p.t_top_m * b_top**3 / 12),
        *[
            (
                h_web * p.t_web_m,
                s * yw,
                (zb + zt) / 2,
                p.t_web_m * h_web**3 / 12,
                h_web * p.t_web_m**3 / 12,
            )
            for s in (-1, 1)
        ],
        *[
            (
                b_bot * p.t_bottom_m,
                s * (yw + ys) / 2,
                zb,
                b_bot * p.t_bottom_m**3 / 12,
                p.t_bottom_m * b_bot**3 / 12,
            )
            for s in (-1, 1)
        ],
    ]
    a = sum(r[0] for r in rects)
    zc = sum(r[0] * r[2] for r in rects) / a
    iy = sum(r[3] + r[0] * (r[2] - zc) ** 2 for r in rects)
    iz = sum(r[4] + r[0] * r[1] ** 2 for r in rects)
    sec = PLATES.section()
    assert sec.area == pytest.approx(a, rel=1e-12)
    assert sec.centroid[1] == pytest.approx(zc, rel=1e-12)
    assert abs(sec.centroid[0]) < 1e-12
    assert sec.iy == pytest.approx(iy, rel=1e-12)
    assert sec.iz == pytest.approx(iz, rel=1e-12)
    # open section: St Venant J = sum l t^3 / 3 (Roark 7th ed., table 10.1 case 16 family)
    assert sec.j == pytest.approx(
        (b_top * p.t_top_m**3 + 2 * h_web * p.t_web_m**3 + 2 * b_bot * p.t_bottom_m**3) / 3,
        rel=1e-12,
    )
    # the real plates as non-overlapping solid rectangles (outer dimensions): the mid-line
    # walls' overlaps and gaps at the junctions cancel in the area (exact, measured 0), the
    # thin-wall error of Iy is O((t / h)^2): measured 4.4e-4 (2026-12-16); 3x
    web_h = p.depth_m - p.t_top_m - p.t_bottom_m
    flange = p.width_m / 2 - ys
    solid = [
        (
            p.width_m * p.t_top_m,
            p.depth_m - p.t_bottom_m - p.t_top_m / 2,
            p.width_m * p.t_top_m**3 / 12,
        ),
        *[(p.t_web_m * web_h, web_h / 2, p.t_web_m * web_h**3 / 12)] * 2,
        *[(flange * p.t_bottom_m, -p.t_bottom_m / 2, flange * p.t_bottom_m**3 / 12)] * 2,
    ]
    a_s = sum(r[0] for r in solid)
    zc_s = sum(r[0] * r[1] for r in solid) / a_s
    iy_s = sum(r[2] + r[0] * (r[1] - zc_s) ** 2 for r in solid)
    assert sec.area == pytest.approx(a_s, rel=1e-12)
    assert sec.iy == pytest.approx(iy_s, rel=1.5e-3)


def test_params_mark_estimates_and_published_thicknesses():
    for name in ("width_m", "depth_m", "slot_width_m", "drive_offset_m", "guide_height_m"):
        assert PARAMS.source(name).startswith("estimate:")
    for name in ("t_top_m", "t_bottom_m", "t_web_m"):
        assert PARAMS.source(name).startswith("published")
    assert (PARAMS.t_top_m, PARAMS.t_bottom_m, PARAMS.t_web_m) == (0.026, 0.030, 0.024)
    with pytest.raises(ValueError, match="drive_offset_m"):
        MonorailTrackBeamParams(drive_offset_m=0.05)


def test_warping_constant_of_i_and_channel_sections():
    # Reference: Trahair, Flexural-Torsional Buckling of Structures (1993), app. 3:
    # doubly symmetric I: Cw = tf b^3 h^2 / 24, S at the centroid; channel (flanges b from the
    # web centreline, h between flange centrelines): e = 3 b^2 tf / (6 b tf + h tw) behind the
    # web, Cw = tf b^3 h^2 / 12 (3 b tf + 2 h tw) / (6 b tf + h tw).
    b, h, tf, tw = 0.3, 0.8, 0.02, 0.012
    i_beam = np.array(
        [
            [-b / 2, h / 2, b / 2, h / 2, tf],
            [-b / 2, -h / 2, b / 2, -h / 2, tf],
            [0, -h / 2, 0, h / 2, tw],
        ]
    )
    cw, sc = warping_constant(i_beam)
    assert cw == pytest.approx(tf * b**3 * h**2 / 24, rel=1e-12)
    assert np.allclose(sc, 0.0, atol=1e-12)
    channel = np.array(
        [[b, h / 2, 0, h / 2, tf], [0, h / 2, 0, -h / 2, tw], [0, -h / 2, b, -h / 2, tf]]
    )
    cw, (ys, zs) = warping_constant(channel)
    e = 3 * b**2 * tf / (6 * b * tf + h * tw)
    assert ys == pytest.approx(-e, rel=1e-12) and abs(zs) < 1e-12
    assert cw == pytest.approx(
        tf * b**3 * h**2 / 12 * (3 * b * tf + 2 * h * tw) / (6 * b * tf + h * tw), rel=1e-12
    )
    # closed sections are refused; the slotted track beam has S above the top flange
    with pytest.raises(ValueError, match="open"):
        warping_constant(closed_box(1.0, 1.0, 0.02, 0.02, 0.02).segments)
    _, (_, zs) = warping_constant(PLATES.segments)
    assert zs > PLATES.vertices[:, 1].max()
    om = sectorial_coordinate(PLATES.segments, list(PLATES.bearing_points.values()))
    assert om[0] == pytest.approx(-om[1]) and abs(om[0]) > 0.1


# ---------------------------------------------------------------------------- frame girder
def _straight_path(length: float) -> GirderPath:
    return GirderPath(Alignment([Straight(length)]), 0.0, length)


def _simply_supported(model: FEModel, nodes: np.ndarray) -> None:
    for j in (0, -1):
        model.fix(nodes[j], ["uy", "uz", "rx"])
    model.fix(nodes[0], "ux")


def test_frame_span_vertical_frequency_euler_bernoulli_and_timoshenko():
    # Reference: DESIGN.md sec. 6 rung 2, f1 = (pi / L)^2 sqrt(E I / m) / (2 pi) (Euler-
    # Bernoulli); Timoshenko simply supported beam, lower root of
    # (rho^2 I / kG) w^4 - (rho A + rho I k^2 + E I rho A k^2 / (G A_s)) w^2 + E I k^4 = 0
    # (Timoshenko, Young & Weaver 1974, sec. 5.12; here rho^2 I / kG = rho I rho A / (G A_s)).
    length = 25.0
    for shear, rotary in ((False, False), (True, True)):
        model = FEModel()
        g = add_frame_girder(
            model,
            _straight_path(length),
            PLATES,
            material=STEEL,
            mesh_size_m=0.5,
            name="span1",
            added_mass_kg_per_m=PARAMS.added_mass_kg_per_m,
            shear_deformation=shear,
            rotary_inertia=rotary,
        )
        _simply_supported(model, g.nodes)
        modes = modal_analysis(model, 8)
        table = classify_modes(model, modes)
        first_vertical = table[table.description == "vertical bending"].iloc[0]
        sec, rho = PLATES.section(), g.material.rho
        m = rho * sec.area
        assert m == pytest.approx(STEEL.rho * sec.area + PARAMS.added_mass_kg_per_m)
        k = math.pi / length
        ei = STEEL.E * sec.iy
        if not shear:
            f_ref = k**2 * math.sqrt(ei / m) / (2 * math.pi)
        else:
            a4 = rho * sec.iy * m / (STEEL.G * sec.shear_area_z)
            a2 = m + rho * sec.iy * k**2 + ei * m * k**2 / (STEEL.G * sec.shear_area_z)
            w2 = (a2 - math.sqrt(a2**2 - 4 * a4 * ei * k**4)) / (2 * a4)
            f_ref = math.sqrt(w2) / (2 * math.pi)
        # 50 elements: measured 3.0e-6 for both beam theories (2026-12-16); 3x
        assert first_vertical.frequency_hz == pytest.approx(f_ref, rel=1e-5)


def test_frame_warping_element_torsion_and_lateral_torsional_coupling():
    # Reference: Vlasov (1961) ch. 5, fork-supported span, mode n, k = n pi / L:
    # uncoupled torsion w^2 = (G J k^2 + E Cw k^4) / (rho Ip + rho Cw k^2); with the shear
    # centre at e above the centroid, lateral bending (v_S) and twist couple through the
    # centroid's velocity v_C = v_S + e theta: 2x2 eigenproblem diag(E Iz k^4, G J k^2 +
    # E Cw k^4) vs [[m, m e], [m e, rho Ip + m e^2]] (warping inertia neglected there).
    length = 25.0
    sec = PLATES.section()
    cw, (_, zs) = warping_constant(PLATES.segments)
    k = math.pi / length
    for shear_centre in (False, True):
        model = FEModel()
        g = add_frame_girder(
            model,
            _straight_path(length),
            PLATES,
            material=STEEL,
            mesh_size_m=0.5,
            name="span1",
            shear_centre=shear_centre,
            shear_deformation=False,
        )
        _simply_supported(model, g.nodes)
        f = modal_analysis(model, 6).frequencies_hz
        m, rho_ip = STEEL.rho * sec.area, STEEL.rho * sec.ip
        kt = STEEL.G * sec.j * k**2 + STEEL.E * cw * k**4
        if not shear_centre:
            f_t = math.sqrt(kt / (rho_ip + STEEL.rho * cw * k**2)) / (2 * math.pi)
            assert np.min(np.abs(f - f_t)) / f_t < 1e-3  # measured 3.2e-4 (2026-12-16); 3x
        else:
            e = zs - sec.centroid[1]
            kk = np.diag([STEEL.E * sec.iz * k**4, kt])
            mm = np.array([[m, m * e], [m * e, rho_ip + m * e**2]])
            f_lt = np.sqrt(scipy.linalg.eigh(kk, mm, eigvals_only=True)[0]) / (2 * math.pi)
            # measured 1.14e-3 (2026-12-16; the warping inertia left out of the 2x2 model); 3x
            assert f[0] == pytest.approx(f_lt, rel=3.5e-3)


def test_free_frame_girder_has_six_rigid_modes():
    # Reference: a free body in 3D has exactly 6 zero-frequency modes (Bathe 2014, sec. 10.2).
    model = FEModel()
    add_frame_girder(
        model, _straight_path(25.0), PLATES, material=STEEL, mesh_size_m=2.5, name="span1"
    )
    modes = modal_analysis(model, 10)
    assert modes.n_rigid == 6 and modes.frequencies_hz[6] > 0.5


# ------------------------------------------------------------------------ curved geometry
R, CURVED_L = 100.0, 20.0


def _arc_path() -> tuple[GirderPath, np.ndarray]:
    """A left curve R = 100 m starting at the origin heading +x: centre at (0, R)."""
    return GirderPath(Alignment([Arc(CURVED_L, R)]), 0.0, CURVED_L), np.array([0.0, R])


def test_curved_frame_nodes_lie_on_the_arc():
    # Reference: the girder axis of a left curve at lateral offset y_c from the centreline is
    # the circle of radius R - y_c about the centre of curvature (exact geometry).
    path, centre = _arc_path()
    model = FEModel()
    g = add_frame_girder(model, path, PLATES, material=STEEL, mesh_size_m=0.5, name="span1")
    r = np.hypot(*(model.nodes[g.nodes, :2] - centre).T)
    assert np.abs(r - (R - g.centroid[0])).max() < 1e-9
    # stations are equally spaced in arc length, with a node at mid-span
    assert len(g.s_m) % 2 == 1 and g.s_m[len(g.s_m) // 2] == pytest.approx(CURVED_L / 2)


def test_swept_shell_mesh_on_the_arc_and_plate_area():
    # References: every section point (y, z) of a left curve lies on the circle R - y at height
    # z; the plate area of a straight girder is perimeter x length; on the arc each strip of
    # the chord mesh is an exact planar polygon: a vertical strip at radius r over n chords
    # of angle a has area n 2 r sin(a/2) dz, a horizontal one n (r2^2 - r1^2) sin(a) / 2.
    path, centre = _arc_path()
    mesh = sweep_shell_mesh(
        path, PLATES, mesh_size_m=0.25, min_elements_per_wall=2, frame_spacing_m=2.5
    )
    z0 = 0.0
    st = mesh.station_nodes
    for p, (y, z) in enumerate(mesh.section_points):
        xyz = mesh.nodes[st[:, p]]
        assert np.abs(np.hypot(*(xyz[:, :2] - centre).T) - (R - y)).max() < 1e-9
        assert np.abs(xyz[:, 2] - (z0 + z)).max() < 1e-12
    n = len(mesh.s_m) - 1
    a = CURVED_L / R / n
    expected = 0.0
    for i, j in mesh.section_edges:
        (y1, z1), (y2, z2) = mesh.section_points[i], mesh.section_points[j]
        if abs(y1 - y2) < 1e-12:
            expected += n * 2 * (R - y1) * math.sin(a / 2) * abs(z2 - z1)
        else:
            assert abs(z1 - z2) < 1e-12  # the track beam has only vertical/horizontal walls
            expected += n * abs((R - y1) ** 2 - (R - y2) ** 2) * math.sin(a) / 2
    assert mesh.plate_area() == pytest.approx(expected, rel=1e-9)
    # chords against the arc: measured 5.4e-7 (2026-12-16); 3x
    assert mesh.plate_area() == pytest.approx(PLATES.perimeter * CURVED_L, rel=2e-6)
    # straight girder: exactly perimeter x length
    straight = sweep_shell_mesh(_straight_path(25.0), PLATES, mesh_size_m=0.3)
    assert straight.plate_area() == pytest.approx(PLATES.perimeter * 25.0, rel=1e-9)
    # junctions are shared: the open chain of 5 walls has n_sec points and n_sec - 1 strips
    assert len(mesh.section_edges) == len(mesh.section_points) - 1
    # ring frames at both ends and every 2.5 m
    assert mesh.frame_stations[0] == 0 and mesh.frame_stations[-1] == n
    assert len(mesh.frame_stations) == 9


def test_mesh_size_controls_refinement():
    assert station_count(25.0, 0.2) == 126 and station_count(25.0, 1.0) == 26
    coarse = sweep_shell_mesh(_straight_path(25.0), PLATES, mesh_size_m=1.0)
    fine = sweep_shell_mesh(_straight_path(25.0), PLATES, mesh_size_m=0.2, min_elements_per_wall=2)
    assert (len(coarse.s_m), len(fine.s_m)) == (27, 127)
    assert len(fine.section_points) > 2 * len(coarse.section_points)
    edge = np.hypot(*np.diff(fine.section_points[fine.section_edges], axis=1)[:, 0].T)
    assert edge.max() <= 0.2 + 1e-12
    # running-line and bearing points are nodes of every mesh
    for mesh in (coarse, fine):
        for ln in PLATES.lines.values():
            mesh.section_point(ln.node)
        for yz in PLATES.bearing_points.values():
            mesh.section_point(yz)


# ------------------------------------------------------------------------------- bearings
def _two_cantilevers(spring: dict) -> tuple[FEModel, np.ndarray, np.ndarray, object]:
    """Cantilever A (fixed at x=0) and B (fixed at x=2L) with tips a, b joined at x=L."""
    length = 5.0
    model = FEModel()
    a_ids = model.add_nodes(straight_line((0, 0, 0), (length, 0, 0), 10))
    b_ids = model.add_nodes(straight_line((2 * length, 0, 0), (length, 0, 0), 10))
    sec = rectangle(0.3, 0.5).without_shear_deformation()
    add_beams(model, chain(a_ids), section=sec, material=STEEL, name="A")
    add_beams(model, chain(b_ids), section=sec, material=STEEL, name="B")
    model.fix(a_ids[0], "all")
    model.fix(b_ids[0], "all")
    g = add_springs(model, [[a_ids[-1], b_ids[-1]]], name="bearings", **spring)
    return model, a_ids, b_ids, g


def _static(model: FEModel, loads: dict[int, float]) -> np.ndarray:
    K, _ = model.assemble()
    free = model.free_dofs
    f = np.zeros(model.n_dofs)
    for dof, value in loads.items():
        f[dof] = value
    u = spla.spsolve(K[free][:, free].tocsc(), f[free])
    return model.expand(u)


def test_pinned_bearing_transmits_force_not_moment():
    # Reference: cantilever tip formulas (Roark table 8.1): tip force F gives deflection
    # F L^3 / (3 EI) and rotation F L^2 / (2 EI). A load P at tip a splits through a bearing
    # of stiffness k as F = P c / (2 c + 1/k), c = L^3 / (3 EI). If the bearing carried no
    # moment, B's tip rotation is exactly F L^2 / (2 EI); a rigid joint also passes moment.
    length, ei = 5.0, STEEL.E * rectangle(0.3, 0.5).iy
    c = length**3 / (3 * ei)
    P = -1.0e5
    for kind, k_vert in (("pinned", 1e11), ("elastic", 1.0 / c), ("rigid", 1e11)):
        stiff = {
            "pinned": [1e11, 1e11, 1e11, 0, 0, 0],
            "elastic": [1e11, 1e11, 1.0 / c, 0, 0, 0],
            "rigid": [1e11] * 3 + [1e13] * 3,
        }[kind]
        model, a_ids, b_ids, g = _two_cantilevers({"stiffness": stiff})
        u = _static(model, {6 * a_ids[-1] + 2: P})
        forces = spring_forces(g, u)[0]
        theta_b = u[6 * b_ids[-1] + 4]  # ry of B's tip (B points along -x)
        if kind != "rigid":
            f_ref = P * c / (2 * c + 1.0 / k_vert)
            # exact up to round-off (measured 2.6e-13, 2026-12-16); floor 1e-10
            assert forces[2] == pytest.approx(f_ref, rel=1e-10)  # k (w_a - w_b) = F
            assert np.all(forces[3:] == 0.0)
            assert abs(theta_b) == pytest.approx(abs(f_ref) * length**2 / (2 * ei), rel=1e-10)
        else:
            assert abs(forces[4]) > 1e3  # a rigid joint carries bending moment
            w_b = u[6 * b_ids[-1] + 2]
            assert abs(theta_b) < 0.5 * abs(w_b) * 3 / (2 * length)


def test_sliding_bearing_frees_its_axis_in_a_rotated_frame():
    # Axial load on A through a sliding bearing (local x = beam axis): B stays unloaded and A
    # stretches by P L / (E A). In a frame rotated by 30 deg about z, any in-plane load leaves
    # the force along the sliding axis exactly zero, while a pinned bearing carries it.
    length, area = 5.0, 0.3 * 0.5
    model, a_ids, b_ids, g = _two_cantilevers(
        {"stiffness": BearingSpec("sliding").local_stiffness()}
    )
    u = _static(model, {6 * a_ids[-1]: 1e5})
    assert np.abs(spring_forces(g, u)[0]).max() < 1e-9 * 1e5
    assert np.abs(u.reshape(-1, 6)[b_ids]).max() == 0.0
    assert u[6 * a_ids[-1]] == pytest.approx(1e5 * length / (STEEL.E * area), rel=1e-9)
    ang = math.radians(30.0)
    frame = np.array(
        [[math.cos(ang), math.sin(ang), 0], [-math.sin(ang), math.cos(ang), 0], [0, 0, 1]]
    )
    for kind in ("sliding", "pinned"):
        model, a_ids, b_ids, g = _two_cantilevers(
            {"stiffness": BearingSpec(kind).local_stiffness(), "frames": frame}
        )
        u = _static(model, {6 * a_ids[-1]: 1e5, 6 * a_ids[-1] + 1: 2e4})
        f_local = spring_forces(g, u)[0]
        if kind == "sliding":
            assert f_local[0] == 0.0 and abs(f_local[1]) > 1e3
        else:
            assert abs(f_local[0]) > 1e3


def test_offset_spring_is_objective_when_points_coincide():
    # Reference: a zero-length spring between rigidly offset points stores no energy in any
    # rigid motion of the pair (McGuire, Gallagher & Ziemian 2000, sec. 13.3).
    x1, x2, p = np.array([0.0, 0, 0]), np.array([1.0, 2, -1]), np.array([0.3, -0.4, 0.8])
    k = spring_matrices(
        1, [1e9, 2e9, 3e9, 1e7, 2e7, 3e7], frames=np.eye(3)[[1, 2, 0]], offsets=[[p - x1, p - x2]]
    )[0]
    rigid = np.zeros((12, 6))
    for node, x in ((0, x1), (1, x2)):
        for i in range(3):
            rigid[6 * node + i, i] = 1.0
            e = np.eye(3)[i]
            rigid[6 * node : 6 * node + 3, 3 + i] = np.cross(e, x)
            rigid[6 * node + 3 + i, 3 + i] = 1.0
    assert np.abs(k @ rigid).max() < 1e-6
    assert np.allclose(k, k.T) and np.linalg.eigvalsh(k).min() > -1e-3


# ------------------------------------------------------------------------------------ lines
def test_library_bridges_layouts():
    assert set(bridge_names()) >= {
        "seed003_straight_3x25",
        "seed003_curved_r100",
        "seed003_curved_r170",
        "seed003_mixed_line",
    }
    assert [s.radius_m for s in get_bridge("seed003_mixed_line").spans] == [None, 100.0, None]
    assert {s.radius_m for s in get_bridge("seed003_curved_r170").spans} == {170.0}
    assert [s.length_m for s in get_bridge("seed003_straight_3x25").spans] == [25.0] * 3
    with pytest.raises(ValueError, match="unknown bridge"):
        get_bridge("nope")


def test_line_groups_bearings_and_no_zero_modes():
    # Reference: with every pier base fixed the line is a stable structure, so no mode has
    # zero frequency; a free girder (above) has exactly six.
    line = build_bridge("seed003_mixed_line", kind="frame", coarse=True)
    names = {g.name for g in line.model.groups}
    assert names == {"span1", "span2", "span3", "pier1", "pier2", "pier3", "pier4", "bearings"}
    assert len(line.bearings) == 12  # 2 bearings x 2 ends x 3 spans
    kinds = {(b.end, b.kind) for b in line.bearings}
    assert kinds == {("start", "pinned"), ("end", "sliding")}
    modes = modal_analysis(line.model, 12)
    assert modes.n_rigid == 0 and modes.frequencies_hz[0] > 0.5
    # bearings hang the girder from the cap: girder node below the cap node
    for b in line.bearings:
        assert line.model.nodes[b.cap_node, 2] > line.model.nodes[b.girder_node, 2]
    # the curved span's axis nodes lie on its arc (centre of the R = 100 m left curve)
    g = line.girders[1]
    s_mid = 0.5 * (g.path.s_start_m + g.path.s_end_m)
    pos, th = line.alignment.position(s_mid), line.alignment.heading(s_mid)
    centre = pos[:2] + R * np.array([-math.sin(th), math.cos(th)])
    r = np.hypot(*(line.model.nodes[g.nodes, :2] - centre).T)
    assert np.abs(r - (R - g.centroid[0])).max() < 1e-9


def _rigid_field(
    model: FEModel, theta: np.ndarray, origin: np.ndarray, shift: np.ndarray
) -> np.ndarray:
    u = np.zeros((model.n_nodes, 6))
    u[:, :3] = shift + np.cross(theta, model.nodes - origin)
    u[:, 3:] = theta
    return u.ravel()


@pytest.mark.parametrize("kind", ["frame", "shell"])
def test_running_surface_operators_follow_rigid_section_motion(kind: str):
    # Reference: for a rigid rotation theta about the straight track axis, a contact point at
    # (y, z) moves vertically by theta y and laterally by -theta z (DESIGN.md sec. 3 frame);
    # a rigid translation is seen unchanged. Exact for both models.
    spec = LineSpec("one", (SpanSpec(25.0),))
    line = build_line(spec, kind=kind, coarse=True)
    ops = line.running.operators(line.n_dofs)
    z_rs = spec.running_surface_height_m
    theta = 1e-3
    u = _rigid_field(line.model, np.array([theta, 0, 0]), np.array([0, 0, z_rs]), np.zeros(3))
    for name, ln in line.running.lines.items():
        assert np.allclose(ops[f"{name}.vertical"] @ u, theta * ln.lateral_m, atol=1e-15)
        assert np.allclose(ops[f"{name}.lateral"] @ u, -theta * ln.height_m, atol=1e-15)
    assert np.allclose(ops["centre.torsion"] @ u, theta, rtol=1e-12)
    u = _rigid_field(line.model, np.zeros(3), np.zeros(3), np.array([0.0, 0.002, -0.003]))
    assert np.allclose(ops["centre.lateral"] @ u, 0.002) and np.allclose(
        ops["centre.vertical"] @ u, -0.003
    )
    sensor = line.sensors["span1_mid"]
    assert sensor.s_m == pytest.approx(line.running.s_m[sensor.station])
    assert sensor.s_m == pytest.approx(0.5 * spec.joint_gap_m + 12.5)
    assert set(line.sensor_operators()) == {
        "span1_mid.vertical",
        "span1_mid.lateral",
        "span1_mid.torsion",
    }


def test_frame_and_shell_span_mass_and_vertical_frequency_agree():
    # The two models carry the same steel (walls, smeared added mass, ring frames), so their
    # total masses agree to rounding; the first vertical bending frequency of a simply
    # supported span agrees within 0.5 % (shell: shear lag and section distortion included;
    # measured 0.15 %, 2026-12-16; 3x).
    from bridges.girder import add_shell_girder

    path = _straight_path(25.0)
    ring_s = np.arange(0.0, 25.0 + 1e-9, PARAMS.frame_spacing_m)
    frame, shell = FEModel(), FEModel()
    g = add_frame_girder(
        frame,
        path,
        PLATES,
        material=STEEL,
        mesh_size_m=0.5,
        name="span1",
        added_mass_kg_per_m=PARAMS.added_mass_kg_per_m,
        ring_frames=(ring_s, PARAMS.frame_width_m, PARAMS.frame_thickness_m),
    )
    _simply_supported(frame, g.nodes)
    gs = add_shell_girder(
        shell,
        path,
        PLATES,
        material=STEEL,
        mesh_size_m=0.5,
        name="span1",
        added_mass_kg_per_m=PARAMS.added_mass_kg_per_m,
        min_elements_per_wall=2,
        frame_spacing_m=PARAMS.frame_spacing_m,
        frame_width_m=PARAMS.frame_width_m,
        frame_thickness_m=PARAMS.frame_thickness_m,
    )
    for yz in PLATES.bearing_points.values():
        nodes = gs.line_nodes(yz)
        shell.fix(nodes[0], "translations")
        shell.fix(nodes[-1], ["uy", "uz"])
    masses = []
    for model in (frame, shell):
        _, M = model.assemble()
        r = np.zeros(model.n_dofs)
        r[0::6] = 1.0
        masses.append(r @ M @ r)
    assert masses[0] == pytest.approx(masses[1], rel=1e-9)
    f = []
    for model, extra in ((frame, {}), (shell, {"girders": {"span1": gs}})):
        modes = modal_analysis(model, 6)
        table = classify_modes(model, modes, **extra)
        f.append(table[table.description.str.startswith("vertical")].frequency_hz.iloc[0])
    assert f[1] == pytest.approx(f[0], rel=5e-3)


def test_shell_line_dofs_and_no_zero_modes():
    # Issue 3 benchmark target: the three-span line with one curved R = 100 m span has at
    # least 50,000 DOFs as a shell model at the default mesh size.
    line = build_bridge("seed003_mixed_line", kind="shell")
    assert line.n_dofs >= 50_000
    coarse = build_bridge("seed003_mixed_line", kind="shell", coarse=True)
    assert coarse.n_dofs < 10_000
    modes = modal_analysis(coarse.model, 6)
    assert modes.n_rigid == 0 and modes.frequencies_hz[0] > 0.5


# ----------------------------------------------------------------------------------- report
@pytest.mark.parametrize(
    ("width", "depth", "expected"),
    [(2.0, 0.3, "vertical bending"), (0.3, 2.0, "lateral bending")],
    ids=["Iy<<Iz", "Iy>>Iz"],
)
def test_first_mode_classification_follows_the_section(width, depth, expected):
    # Reference: a simply supported span bends first about its weaker axis; a closed box is
    # torsionally stiff, so its first mode is pure bending (vertical if Iy << Iz).
    plates = closed_box(width, depth, 0.02, 0.02, 0.02)
    sec = plates.section()
    assert (sec.iy < sec.iz) == (expected == "vertical bending")
    model = FEModel()
    g = add_frame_girder(
        model, _straight_path(25.0), plates, material=STEEL, mesh_size_m=1.0, name="span1"
    )
    _simply_supported(model, g.nodes)
    table = classify_modes(model, modal_analysis(model, 4))
    assert table.description.iloc[0] == expected
    assert table[expected.split()[0]].iloc[0] > 0.99
    assert table.half_waves.iloc[0] == 0  # unknown without a line


def test_report_table_and_figure(tmp_path):
    line = build_bridge("seed003_mixed_line", kind="frame", coarse=True)
    modes = modal_analysis(line.model, 20)
    table = classify_modes(line.model, modes, line=line)
    assert tuple(table.columns) == TABLE_COLUMNS
    assert len(table) == 20 and np.all(np.diff(table.frequency_hz) >= 0)
    shares = table[["vertical", "lateral", "torsion", "longitudinal", "distortion"]].sum(axis=1)
    assert np.allclose(shares, 1.0)
    assert set(table.group) <= {g.name for g in line.model.groups}
    assert table.description.str.contains("vertical bending").any()
    assert table.description.str.contains("pier").any()
    path = tmp_path / "modes_span2.png"
    fig = plot_span_modes(line, modes, span="span2", n_modes=4, table=table, path=path)
    assert path.exists() and path.stat().st_size > 10_000
    axes = fig.axes
    assert axes[-1].get_xlabel() == "track station s [m]"
    for ax in axes:
        assert "[" in ax.get_ylabel() and "]" in ax.get_ylabel()
    assert len(axes[0].get_lines()) >= 4


def test_warping_displacement_sign_matches_the_shell():
    # Vlasov: an open section twisting at the rate theta' warps by u = -omega theta'. Under a
    # mid-span torque on a fork-supported span, the frame model's top-corner longitudinal
    # displacement u_C + (theta x r)_x - omega theta' at the free end must equal the shell's
    # antisymmetric part (u_left - u_right) / 2 (sign and size), and the top corner's lateral
    # displacement at mid-span the shell's (shear-centre offset). Measured (2026-12-16) 0.87 % and
    # 0.63 % for this shell mesh; tolerances 3x.
    from bridges.girder import add_shell_girder

    path = _straight_path(25.0)
    left, right = PLATES.bearing_points["bearing_left"], PLATES.bearing_points["bearing_right"]
    omega = sectorial_coordinate(PLATES.segments, [left])[0]
    couple_n, arm = 1e4, 2 * PARAMS.drive_offset_m

    frame = FEModel()
    g = add_frame_girder(frame, path, PLATES, material=STEEL, mesh_size_m=0.5, name="s")
    _simply_supported(frame, g.nodes)
    mid = len(g.nodes) // 2
    u = _static(frame, {6 * g.nodes[mid] + 3: couple_n * arm}).reshape(-1, 6)
    r = np.array([0.0, left[0] - g.centroid[0], left[1] - g.centroid[1]])
    n_end = g.nodes[-1]
    u_frame = u[n_end, 0] + np.cross(u[n_end, 3:], r)[0] - omega * u[g.warping_nodes[-1], 3]
    # the section twists about the shear centre above the top flange: the top corner moves
    # laterally by -(z - z_S) theta (sign of the shear-centre offset)
    lat_frame = (u[g.nodes[mid], :3] + np.cross(u[g.nodes[mid], 3:], r))[1]

    shell = FEModel()
    gs = add_shell_girder(
        shell,
        path,
        PLATES,
        material=STEEL,
        mesh_size_m=0.25,
        name="s",
        min_elements_per_wall=2,
        frame_spacing_m=2.5,
    )
    shell.fix(gs.line_nodes(left)[0], "ux")  # one longitudinal restraint: free warping
    for yz in (left, right):
        shell.fix(gs.line_nodes(yz)[[0, -1]], ["uy", "uz"])
    j = len(gs.s_m) // 2
    loads = {
        6 * gs.line_nodes(PLATES.lines[nm].node)[j] + 2: sgn * couple_n
        for nm, sgn in (("drive_left", 1.0), ("drive_right", -1.0))
    }
    u = _static(shell, loads).reshape(-1, 6)
    u_shell = 0.5 * (u[gs.line_nodes(left)[-1], 0] - u[gs.line_nodes(right)[-1], 0])
    assert abs(u_frame) > 1e-6
    assert u_frame == pytest.approx(u_shell, rel=2.5e-2)
    assert lat_frame > 0 and lat_frame == pytest.approx(u[gs.line_nodes(left)[j], 1], rel=2e-2)


def test_spring_warping_column():
    # The attachment point of node 1 moves along local x by -omega theta' (Vlasov), so a pure
    # twist rate on the auxiliary node stretches the spring by -omega theta'.
    model = FEModel(np.zeros((3, 3)))
    g = add_springs(
        model,
        [[0, 1]],
        stiffness=[2e9, 0, 0, 0, 0, 0],
        warping_nodes=[2],
        warping_omega=[0.35],
        name="b",
    )
    assert g.connectivity.shape == (1, 3)
    u = np.zeros(18)
    u[12 + 3] = 1e-4
    assert spring_forces(g, u)[0][0] == pytest.approx(2e9 * (-0.35e-4))


@pytest.mark.parametrize("name", [n for n in bridge_names() if not is_straddle(n)])
def test_every_library_bridge_builds(name):
    # the straddle track-beam lines have analytic spans: tests/bridges/test_straddle_beam.py
    spec = get_bridge(name)
    line = build_bridge(name, kind="frame", coarse=True)
    assert line.span_names == [f"span{k + 1}" for k in range(len(spec.spans))]
    assert len(line.piers) == len(spec.spans) + 1
    assert line.running.s_m[-1] < line.alignment.total_length
    assert np.all(np.diff(line.running.s_m) > 0)
    for span, g in zip(spec.spans, line.girders, strict=True):
        assert g.path.length_m == pytest.approx(span.length_m)


def test_modes_report_of_a_named_bridge(tmp_path):
    # What `vbi bridge modes <bridge> --n N` shows: the table and the written figure.
    path = tmp_path / "single.png"
    table, fig = modes_report("seed003_single_25", n_modes=10, coarse=True, figure_path=path)
    assert len(table) == 10 and path.exists()
    assert fig.axes[0].get_ylabel().startswith("vertical displacement")

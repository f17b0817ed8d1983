"""Cross-sections of bridge girders as plate segments, with the lines where tyres run.

Section coordinates ``(y, z)``: ``y`` lateral, positive to the left looking along the track,
``z`` up (the track frame of DESIGN.md section 3). For the suspended-monorail track beam the origin
is on the symmetry axis **at the running surface** (the top face of the bottom flanges, where the
driving tyres roll), so an alignment that describes the running surface carries the section
without offset. Plates are given by their mid-surfaces (the shell model meshes them there) and
their thickness.

A :class:`PlateSection` is an ordered chain of walls (open or closed) plus named points:

* ``running lines`` (:class:`SectionLine`): the contact point of a tyre on the plate surface and
  the nearest mid-surface point (where the shell mesh has a node); driving-tyre lines lie on the
  bottom flanges, guide-tyre lines on the inner faces of the webs;
* ``bearing points``: where the girder rests on (or hangs from) its bearings.

References
----------
.. [1] V. Z. Vlasov, *Thin-Walled Elastic Beams*, 2nd ed., Israel Program for Scientific
   Translations, 1961, ch. 1-2 (sectorial coordinates, shear centre, warping constant).
.. [2] N. S. Trahair, *Flexural-Torsional Buckling of Structures*, E & FN Spon, 1993, app. 3
   (warping constants of I and channel sections).
.. [3] Seed 003 section 2.2.2: thin-walled steel box beams with an open bottom, inverted-L piers;
   its Table A1 of bridge parameters is missing from the stored copy, hence the estimates below.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from bridges.fe.sections import Section, plate_segments

__all__ = [
    "SectionLine",
    "PlateSection",
    "MonorailTrackBeamParams",
    "monorail_track_beam",
    "closed_box",
    "warping_constant",
    "sectorial_coordinate",
    "ring_frame_normals",
]


@dataclass(frozen=True)
class SectionLine:
    """A line along the girder where a tyre touches a plate.

    Attributes
    ----------
    contact : tuple of float
        Contact point ``(y, z)`` on the plate surface [m].
    node : tuple of float
        The mid-surface point nearest to the contact ``(y, z)`` [m] (a node of the shell mesh).
    direction : str
        Direction of the contact force: ``"vertical"`` (driving tyres on a horizontal flange)
        or ``"lateral"`` (guide tyres on a vertical web).
    """

    contact: tuple[float, float]
    node: tuple[float, float]
    direction: str


@dataclass(frozen=True)
class PlateSection:
    """A thin-walled section as an ordered chain of plates.

    Attributes
    ----------
    vertices : ndarray, shape (m, 2)
        Chain of wall mid-surface vertices ``(y, z)`` [m].
    thickness : ndarray, shape (m - 1,) or (m,)
        Wall thicknesses [m]: wall ``i`` joins vertex ``i`` to ``i + 1`` (for a closed chain the
        last wall joins vertex ``m - 1`` back to vertex 0).
    closed : bool
        Whether the chain closes on itself (a box) or is open (e.g. the slotted track beam).
    wall_names : tuple of str
        A name per wall (``"top"``, ``"web_left"`` ...).
    lines : mapping of str to SectionLine
        Named running lines.
    bearing_points : mapping of str to tuple
        Named bearing points ``(y, z)`` [m] on wall mid-surfaces.
    source : str
        Where the geometry comes from.
    """

    vertices: np.ndarray
    thickness: np.ndarray
    closed: bool
    wall_names: tuple[str, ...]
    lines: Mapping[str, SectionLine] = field(default_factory=dict)
    bearing_points: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    source: str = ""

    def __post_init__(self) -> None:
        v = np.asarray(self.vertices, dtype=float)
        t = np.asarray(self.thickness, dtype=float)
        n_walls = len(v) if self.closed else len(v) - 1
        if v.ndim != 2 or v.shape[1] != 2 or n_walls < 1:
            raise ValueError(f"vertices must have shape (m, 2) with m >= 2, got {v.shape}")
        if t.shape != (n_walls,) or np.any(t <= 0):
            raise ValueError(f"thickness must be {n_walls} positive values, got {t}")
        if len(self.wall_names) != n_walls:
            raise ValueError(f"wall_names needs {n_walls} names, got {len(self.wall_names)}")
        object.__setattr__(self, "vertices", v)
        object.__setattr__(self, "thickness", t)
        object.__setattr__(self, "lines", MappingProxyType(dict(self.lines)))
        object.__setattr__(self, "bearing_points", MappingProxyType(dict(self.bearing_points)))

    @property
    def n_walls(self) -> int:
        """Number of walls."""
        return len(self.thickness)

    @property
    def segments(self) -> np.ndarray:
        """Walls as rows ``(y1, z1, y2, z2, t)`` [m] for :func:`plate_segments`."""
        a = self.vertices
        b = np.roll(a, -1, axis=0) if self.closed else a[1:]
        return np.column_stack([a[: self.n_walls], b[: self.n_walls], self.thickness])

    @property
    def wall_lengths(self) -> np.ndarray:
        """Mid-surface length of every wall [m]."""
        s = self.segments
        return np.hypot(s[:, 2] - s[:, 0], s[:, 3] - s[:, 1])

    @property
    def perimeter(self) -> float:
        """Total mid-surface length of the walls [m] (plate area per metre of girder)."""
        return float(self.wall_lengths.sum())

    @property
    def area(self) -> float:
        """Steel area ``sum t l`` [m^2]."""
        return float(self.wall_lengths @ self.thickness)

    def section(self) -> Section:
        """Beam properties from :func:`bridges.fe.sections.plate_segments` (about the centroid)."""
        return plate_segments(self.segments)

    def required_points(self) -> np.ndarray:
        """Points that a mesh of the section must contain as nodes (line and bearing nodes)."""
        pts = [ln.node for ln in self.lines.values()] + list(self.bearing_points.values())
        return np.array(pts, dtype=float).reshape(-1, 2)


@dataclass(frozen=True)
class MonorailTrackBeamParams:
    """Open-bottom steel box track beam of a suspended monorail (bogies run inside).

    Top flange, two webs and two inner bottom flanges that carry the driving tyres and leave a
    central slot for the bogie's hanger; the guide tyres bear on the inner faces of the webs.
    Plate thicknesses are the published values for a 25 m steel box track beam (issue 3 item 2);
    seed 003's Table A1 with the bridge parameters is missing, so every overall dimension is an
    estimate (see :attr:`sources`).

    Attributes
    ----------
    width_m : float
        Overall (outer) width of the box [m].
    depth_m : float
        Overall (outer) depth from the underside of the bottom flanges to the top of the top
        flange [m].
    slot_width_m : float
        Clear width of the bottom slot between the flange tips [m].
    t_top_m : float
        Top flange thickness [m].
    t_bottom_m : float
        Bottom (running) flange thickness [m].
    t_web_m : float
        Web thickness [m].
    drive_offset_m : float
        Lateral distance of each driving-tyre contact line from the centreline [m].
    guide_height_m : float
        Height of the guide-tyre contact line above the running surface [m].
    added_mass_kg_per_m : float
        Non-structural and secondary-steel mass per metre [kg/m] (stiffeners, conductor rails,
        cables, coating), smeared over the plates.
    frame_width_m : float
        Width of the transverse ring frames (diaphragms) of the shell model [m].
    frame_thickness_m : float
        Thickness of the ring frames [m].
    frame_spacing_m : float
        Spacing of the intermediate ring frames [m]; frames always stand at both span ends;
        ``inf`` for end frames only.
    sources : mapping of str to str
        Source of every parameter (``"estimate: ..."`` where no published value was found).
    """

    width_m: float = 0.90
    depth_m: float = 1.40
    slot_width_m: float = 0.25
    t_top_m: float = 0.026
    t_bottom_m: float = 0.030
    t_web_m: float = 0.024
    drive_offset_m: float = 0.28
    guide_height_m: float = 0.90
    added_mass_kg_per_m: float = 150.0
    frame_width_m: float = 0.20
    frame_thickness_m: float = 0.020
    frame_spacing_m: float = 2.5
    sources: Mapping[str, str] = field(
        default_factory=lambda: MappingProxyType(
            {
                "width_m": "estimate: room for a bogie with two driving tyres side by side and "
                "guide tyres between the webs (suspended monorails of this class are "
                "0.8-1.0 m wide)",
                "depth_m": "estimate: span/depth ~ 18 for a 25 m steel box track beam, room for "
                "bogie frame and guide tyres (1.2-1.5 m)",
                "slot_width_m": "estimate: passage of the bogie-to-car hanger (0.2-0.3 m)",
                "t_top_m": "published: 26 mm top plate of a 25 m steel box track beam (issue 3)",
                "t_bottom_m": "published: 30 mm bottom plate of a 25 m steel box track beam "
                "(issue 3)",
                "t_web_m": "published: 24 mm webs of a 25 m steel box track beam (issue 3)",
                "drive_offset_m": "estimate: middle of the clear running flange between slot "
                "edge and web (seed 003 sec. 5.2 varies this distance)",
                "guide_height_m": "estimate: guide-tyre contact height above the running "
                "surface, on the upper webs; the same value as the vehicle's "
                "SMSParameters.guide_height_m (vehicles/suspended_monorail_params.py)",
                "added_mass_kg_per_m": "estimate: stiffeners, conductor rails, cables, coating "
                "(~15 % of the plate mass)",
                "frame_width_m": "estimate: external transverse stiffening frames",
                "frame_thickness_m": "estimate: external transverse stiffening frames",
                "frame_spacing_m": "estimate: usual 2-3 m spacing of transverse frames of steel "
                "box girders",
            }
        )
    )

    def __post_init__(self) -> None:
        for name in (
            "width_m",
            "depth_m",
            "slot_width_m",
            "t_top_m",
            "t_bottom_m",
            "t_web_m",
            "drive_offset_m",
            "guide_height_m",
            "frame_width_m",
            "frame_thickness_m",
            "frame_spacing_m",
        ):
            value = getattr(self, name)
            if not value > 0:
                raise ValueError(f"MonorailTrackBeamParams.{name} = {value} must be > 0")
        if self.added_mass_kg_per_m < 0:
            raise ValueError(
                f"MonorailTrackBeamParams.added_mass_kg_per_m = {self.added_mass_kg_per_m} "
                "must be >= 0"
            )
        y_web_inner = 0.5 * self.width_m - self.t_web_m
        if not 0.5 * self.slot_width_m < self.drive_offset_m < y_web_inner:
            raise ValueError(
                f"MonorailTrackBeamParams.drive_offset_m = {self.drive_offset_m} must lie on the "
                f"running flange, in ({0.5 * self.slot_width_m}, {y_web_inner}) m"
            )
        clear_height = self.depth_m - self.t_bottom_m - self.t_top_m
        if not self.guide_height_m < clear_height:
            raise ValueError(
                f"MonorailTrackBeamParams.guide_height_m = {self.guide_height_m} must be below "
                f"the underside of the top flange ({clear_height} m above the running surface)"
            )
        if self.slot_width_m >= self.width_m - 2.0 * self.t_web_m:
            raise ValueError(
                f"MonorailTrackBeamParams.slot_width_m = {self.slot_width_m} leaves no running "
                f"flange inside the webs (clear width {self.width_m - 2.0 * self.t_web_m} m)"
            )

    def source(self, name: str) -> str:
        """Source of parameter ``name`` (``"estimate: ..."`` for estimates)."""
        if name not in self.sources:
            raise KeyError(f"no source recorded for {name!r}; known {sorted(self.sources)}")
        return self.sources[name]

    @property
    def estimated(self) -> tuple[str, ...]:
        """Names of the parameters that are estimates."""
        return tuple(k for k, v in self.sources.items() if v.startswith("estimate"))


def monorail_track_beam(params: MonorailTrackBeamParams | None = None) -> PlateSection:
    """Plate model of the open-bottom suspended-monorail track beam.

    The wall chain runs from the right slot edge along the right bottom flange, up the right
    web, across the top flange, down the left web and along the left bottom flange to the left
    slot edge (five walls, an open section: no closed cell, so the St Venant torsion constant is
    the open-section ``sum l t^3 / 3`` and warping carries most of the torque, see
    :func:`warping_constant`).

    Parameters
    ----------
    params : MonorailTrackBeamParams, optional
        Dimensions (defaults: the estimates of :class:`MonorailTrackBeamParams`).

    Returns
    -------
    PlateSection
        With lines ``drive_left``, ``drive_right`` (driving tyres on the bottom flanges, contact
        on the running surface ``z = 0``), ``guide_left``, ``guide_right`` (guide tyres on the
        inner web faces at ``z = guide_height_m``) and bearing points ``bearing_left``,
        ``bearing_right`` at the top flange-web junctions.
    """
    p = MonorailTrackBeamParams() if params is None else params
    zb = -0.5 * p.t_bottom_m
    zt = p.depth_m - p.t_bottom_m - 0.5 * p.t_top_m
    yw = 0.5 * (p.width_m - p.t_web_m)
    ys = 0.5 * p.slot_width_m
    verts = np.array([[-ys, zb], [-yw, zb], [-yw, zt], [yw, zt], [yw, zb], [ys, zb]])
    thick = np.array([p.t_bottom_m, p.t_web_m, p.t_top_m, p.t_web_m, p.t_bottom_m])
    names = ("bottom_right", "web_right", "top", "web_left", "bottom_left")
    y_guide = yw - 0.5 * p.t_web_m
    lines = {
        "drive_left": SectionLine((p.drive_offset_m, 0.0), (p.drive_offset_m, zb), "vertical"),
        "drive_right": SectionLine((-p.drive_offset_m, 0.0), (-p.drive_offset_m, zb), "vertical"),
        "guide_left": SectionLine((y_guide, p.guide_height_m), (yw, p.guide_height_m), "lateral"),
        "guide_right": SectionLine(
            (-y_guide, p.guide_height_m), (-yw, p.guide_height_m), "lateral"
        ),
    }
    return PlateSection(
        vertices=verts,
        thickness=thick,
        closed=False,
        wall_names=names,
        lines=lines,
        bearing_points={"bearing_left": (yw, zt), "bearing_right": (-yw, zt)},
        source=f"open-bottom suspended-monorail track beam: {p!r}",
    )


def closed_box(
    width_m: float, depth_m: float, t_top_m: float, t_bottom_m: float, t_web_m: float
) -> PlateSection:
    """Closed rectangular box of outer ``width_m`` x ``depth_m`` [m] as four plates.

    The origin is on the symmetry axis at the top face of the bottom plate (the running surface
    of a straddle or rail track would be the top; this keeps the convention of
    :func:`monorail_track_beam`). Bearing points at the bottom plate-web junctions; no running
    lines.
    """
    if not (width_m > 2 * t_web_m > 0 and depth_m > t_top_m + t_bottom_m > 0):
        raise ValueError(
            f"closed_box needs width > 2 t_web and depth > t_top + t_bottom, got "
            f"{width_m}, {depth_m}, {t_top_m}, {t_bottom_m}, {t_web_m}"
        )
    zb = -0.5 * t_bottom_m
    zt = depth_m - t_bottom_m - 0.5 * t_top_m
    yw = 0.5 * (width_m - t_web_m)
    verts = np.array([[-yw, zb], [-yw, zt], [yw, zt], [yw, zb]])
    return PlateSection(
        vertices=verts,
        thickness=np.array([t_web_m, t_top_m, t_web_m, t_bottom_m]),
        closed=True,
        wall_names=("web_right", "top", "web_left", "bottom"),
        bearing_points={"bearing_left": (yw, zb), "bearing_right": (-yw, zb)},
        source=f"closed box {width_m} x {depth_m} m, t = {t_top_m}/{t_bottom_m}/{t_web_m} m",
    )


def _wall_graph(segments: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Joints (merged endpoints), walls split at T-junctions: points, edges, thickness."""
    pts: list[np.ndarray] = []

    def joint(p: np.ndarray) -> int:
        for k, q in enumerate(pts):
            if np.hypot(*(p - q)) <= tol:
                return k
        pts.append(p)
        return len(pts) - 1

    ends = [(joint(s[0:2]), joint(s[2:4])) for s in segments]
    xy = np.array(pts)
    edges, thick = [], []
    for (a, b), seg in zip(ends, segments, strict=True):
        d = xy[b] - xy[a]
        t = (xy - xy[a]) @ d / (d @ d)
        dist = np.abs(d[0] * (xy[:, 1] - xy[a, 1]) - d[1] * (xy[:, 0] - xy[a, 0])) / np.hypot(*d)
        inner = np.flatnonzero((dist <= tol) & (t > 1e-9) & (t < 1 - 1e-9))
        chain = [a, *inner[np.argsort(t[inner])].tolist(), b]
        for p, q in zip(chain[:-1], chain[1:], strict=True):
            edges.append((p, q))
            thick.append(seg[4])
    return xy, np.array(edges, dtype=int), np.array(thick)


def _sectorial(segments: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Joints, walls, thicknesses and the principal sectorial coordinate at the joints, plus
    the fit coefficients ``(c, alpha, beta)`` of ``omega_O``, see :func:`warping_constant`."""
    seg = np.asarray(segments, dtype=float)
    size = max(np.ptp(seg[:, [0, 2]]), np.ptp(seg[:, [1, 3]]))
    xy, edges, thick = _wall_graph(seg, 1e-9 * size)
    n = len(xy)
    if len(edges) != n - 1:
        raise ValueError(
            f"warping_constant needs an open (tree) section: {len(edges)} walls between {n} "
            "joints enclose a cell or leave parts unconnected"
        )
    omega = np.full(n, np.nan)
    omega[0] = 0.0
    adjacency: list[list[int]] = [[] for _ in range(n)]
    for a, b in edges:
        adjacency[a].append(b)
        adjacency[b].append(a)
    stack = [0]
    while stack:
        a = stack.pop()
        for b in adjacency[a]:
            if np.isnan(omega[b]):
                omega[b] = omega[a] + xy[a, 0] * xy[b, 1] - xy[b, 0] * xy[a, 1]
                stack.append(b)
    if np.any(np.isnan(omega)):
        raise ValueError("warping_constant: the walls are not connected")
    a, b = edges[:, 0], edges[:, 1]
    w = thick * np.hypot(*(xy[b] - xy[a]).T)
    fields = np.stack([np.ones(n), xy[:, 0], xy[:, 1], omega])  # (4, n)
    fa, fb = fields[:, a], fields[:, b]
    gram = (fa * w) @ fa.T / 3.0 + (fb * w) @ fb.T / 3.0
    gram += ((fa * w) @ fb.T + (fb * w) @ fa.T) / 6.0
    if np.linalg.matrix_rank(gram[:3, :3], tol=1e-12 * np.abs(gram[:3, :3]).max()) < 3:
        # all walls on one straight line: no warping, shear centre at the centroid
        area = w.sum()
        yc = (w * 0.5 * (xy[a, 0] + xy[b, 0])).sum() / area
        zc = (w * 0.5 * (xy[a, 1] + xy[b, 1])).sum() / area
        return xy, edges, np.zeros(n), np.array([0.0, 0.0, -zc, yc])
    coef = np.linalg.solve(gram[:3, :3], gram[:3, 3])  # omega_O ~ c + alpha y + beta z
    omega_s = omega - fields[:3].T @ coef
    cw = float(gram[3, 3] - gram[:3, 3] @ coef)
    return xy, edges, omega_s, np.array([cw, *coef])


def warping_constant(segments: np.ndarray) -> tuple[float, tuple[float, float]]:
    """Warping constant and shear centre of an open thin-walled section (Vlasov [1]).

    The sectorial coordinate about the origin, ``omega_O = int (y dz - z dy)``, is integrated
    along the walls from a root joint (exact on straight walls: ``y_a z_b - y_b z_a`` per wall);
    the principal sectorial coordinate about the shear centre ``S`` is the part of ``omega_O``
    orthogonal (in ``int . t ds``) to ``1, y, z``, since a change of pole adds
    ``(z_S - z_O) y - (y_S - y_O) z + const``. Hence ``C_w = int omega_S^2 t ds`` and the shear
    centre follows from the fitted coefficients. Integrals of products of the linear functions
    are exact (``l t (f_a g_a + f_b g_b) / 3 + l t (f_a g_b + f_b g_a) / 6``).

    Parameters
    ----------
    segments : ndarray, shape (n, 5)
        Walls ``(y1, z1, y2, z2, t)`` [m]; they must form a tree (no closed cell; joints at
        endpoints or T-junctions).

    Returns
    -------
    cw : float
        Warping constant [m^6].
    shear_centre : tuple of float
        ``(y_S, z_S)`` [m] in the section's coordinates.

    Raises
    ------
    ValueError
        If the walls enclose a cell (closed sections: use Bredt torsion; their warping is
        secondary) or are not connected.
    """
    _, _, _, fit = _sectorial(segments)
    cw, _, alpha, beta = fit
    return max(float(cw), 0.0), (float(beta), float(-alpha))


def sectorial_coordinate(segments: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Principal sectorial coordinate ``omega_S`` [m^2] at points on the walls.

    The warping (longitudinal) displacement of an open section twisting at the rate
    ``theta'`` is ``u = -omega_S theta'`` (Vlasov [1]; ``theta`` positive about the beam axis,
    right-handed with the section's ``y, z``).

    Parameters
    ----------
    segments : ndarray, shape (n, 5)
        Walls of an open section.
    points : ndarray, shape (p, 2)
        Points ``(y, z)`` on the wall mid-lines [m].

    Returns
    -------
    ndarray, shape (p,)
    """
    xy, edges, omega_s, _ = _sectorial(segments)
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    out = np.full(len(pts), np.nan)
    for k, p in enumerate(pts):
        for a, b in edges:
            d = xy[b] - xy[a]
            t = (p - xy[a]) @ d / (d @ d)
            foot = xy[a] + np.clip(t, 0.0, 1.0) * d
            if np.hypot(*(p - foot)) <= 1e-9 * max(1.0, np.hypot(*d)):
                out[k] = omega_s[a] + np.clip(t, 0.0, 1.0) * (omega_s[b] - omega_s[a])
                break
    if np.any(np.isnan(out)):
        raise ValueError(f"points {pts[np.isnan(out)].tolist()} do not lie on a wall")
    return out


def ring_frame_normals(
    section: PlateSection, *, side: str = "outside"
) -> tuple[np.ndarray, np.ndarray]:
    """Offset directions of a ring frame (transverse diaphragm) standing on the wall chain.

    The frame is a flat strip in the plane of the cross-section, standing on the walls on the
    ``side`` away from (``"outside"``) or towards (``"inside"``) the region enclosed by the
    chain (an open chain is closed by its chord for this purpose). A point on wall ``i`` is
    offset by ``w * wall_normals[i]``; a vertex by ``w * vertex_normals[k]``, mitred so that the
    strip keeps its width ``w`` on both walls of a corner (``(n1 + n2) / (1 + n1 . n2)``).
    Outside frames keep the bogie envelope of the track beam clear.

    Parameters
    ----------
    section : PlateSection
        The wall chain.
    side : {"outside", "inside"}
        Side of the walls the frame stands on.

    Returns
    -------
    vertex_normals : ndarray, shape (m, 2)
        Mitred offset direction of every chain vertex.
    wall_normals : ndarray, shape (n_walls, 2)
        Unit normal of every wall towards the frame side.
    """
    if side not in ("outside", "inside"):
        raise ValueError(f"side = {side!r} must be 'outside' or 'inside'")
    v = section.vertices
    y, z = v[:, 0], v[:, 1]
    signed_area = 0.5 * np.sum(y * np.roll(z, -1) - np.roll(y, -1) * z)
    # the enclosed region lies to the left of the walking direction if counter-clockwise
    sign = 1.0 if ((signed_area > 0) == (side == "inside")) else -1.0
    seg = section.segments
    d = seg[:, 2:4] - seg[:, 0:2]
    d /= np.linalg.norm(d, axis=1)[:, None]
    wall_normals = np.column_stack([-d[:, 1], d[:, 0]]) * sign
    m = len(v)
    vertex_normals = np.zeros((m, 2))
    for k in range(m):
        if section.closed:
            touching = [wall_normals[k - 1], wall_normals[k]]
        else:
            touching = [wall_normals[i] for i in (k - 1, k) if 0 <= i < section.n_walls]
        if len(touching) == 1:
            vertex_normals[k] = touching[0]
        else:
            n1, n2 = touching
            vertex_normals[k] = (n1 + n2) / (1.0 + n1 @ n2)
    return vertex_normals, wall_normals

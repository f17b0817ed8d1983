"""Straddle-type monorail track beams: prestressed concrete girders the car sits on.

A straddle monorail's track beam is a narrow, deep concrete girder: the driving tyres run on
its top (the running surface), the steering and stabilizing tyres on its two vertical side
faces. This module holds

* :class:`StraddleBeamSection`: the cross-section (solid rectangle or thin-walled box) with
  its area, bending and torsion constants, and the beam's surfaces for the tyres (running
  surface on top, side faces at ``+-width/2`` from the top down to the bottom);
* :class:`StraddleLineSpec`: a line of simply supported spans on piers laid along an
  alignment (straights, clothoid transitions with a linear cant ramp, arcs with cant: seed 001
  eq 17, Fig. 3), with the duck-typed interface of :class:`bridges.line.LineSpec`
  (``spans``, ``pier_stations_m``, ``alignment()``) so that the library, the scenario and the
  validation pass know it;
* :func:`straddle_modal_model`: the analytic modes of its spans (Euler-Bernoulli vertical and
  lateral bending ``omega_n = (n pi / L)^2 sqrt(E I / m)``, Saint-Venant torsion
  ``omega_n = (n pi / L) sqrt(G J / (rho I_p))``) as a
  :class:`~bridges.modal_model.ModalModel` with vertical, lateral and torsion shapes at the
  running surface (the reference line of the 3D deck interface): a torsion mode about the
  section's centroid moves the top laterally by ``-(h/2) theta``.

The piers are taken rigid (the spans' bearings are the supports): a simplification of the
monorail line, stated here; the principal axes of the section are taken vertical and
horizontal on the cant (the coupling of the two bending families through the cant, ``sin
gamma = 0.09`` at 9 %, is left out).

References
----------
.. [1] Seed 001, sec. 3.2 (track beam 690 mm wide; transition curves and superelevation,
   eq 17 ``tan(gamma) = V^2 / (g R)``, Fig. 3 for R = 100 m with 9 %).
.. [2] L. Fryba, *Vibration of Solids and Structures under Moving Loads*, 3rd ed., 1999,
   ch. 1 (simply supported beam modes).
.. [3] W.C. Young, R.G. Budynas, *Roark's Formulas for Stress and Strain*, 7th ed., Table
   10.7 (torsion of a solid rectangle; Bredt's formula of a closed thin-walled section).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from bridges.modal_model import ModalModel, TabulatedModeShapes
from vbi.track.geometry import Alignment, Arc, Clothoid, Straight

__all__ = [
    "CONCRETE_C50",
    "ScaledSineShapes",
    "StraddleBeamSection",
    "StraddleLineSpec",
    "StraddleSpan",
    "straddle_curve_line",
    "straddle_modal_model",
]

EST = "estimate: "


@dataclass(frozen=True)
class Concrete:
    """An isotropic concrete (SI units)."""

    youngs_modulus_Pa: float
    poisson: float
    density_kg_m3: float
    source: str

    @property
    def shear_modulus_Pa(self) -> float:
        return self.youngs_modulus_Pa / (2.0 * (1.0 + self.poisson))


#: prestressed concrete of a track beam
CONCRETE_C50 = Concrete(
    3.45e10, 0.2, 2600.0, EST + "C50 (GB 50010: E = 34.5 GPa), 2600 kg/m^3 with reinforcement"
)


@dataclass(frozen=True)
class StraddleBeamSection:
    """Cross-section of a straddle track beam [m].

    Attributes
    ----------
    width_m : float
        Width (running surface and the distance between the side faces). Seed 001: 0.69 m.
    depth_m : float
        Depth, top to bottom (estimate: 1.5 m, the depth of 22-25 m prestressed track beams).
    kind : str
        ``"solid"`` rectangle or thin-walled ``"box"``.
    web_m, top_flange_m, bottom_flange_m : float
        Wall thicknesses of the box (estimates).
    material : Concrete
    """

    width_m: float = 0.69
    depth_m: float = 1.5
    kind: str = "solid"
    web_m: float = 0.16
    top_flange_m: float = 0.25
    bottom_flange_m: float = 0.20
    material: Concrete = CONCRETE_C50
    sources: dict = field(
        default_factory=lambda: {
            "width_m": "seed 001 sec. 3.2: 690 mm",
            "depth_m": EST + "22-25 m prestressed concrete track beams are ~1.5 m deep",
            "walls": EST + "box walls 0.16 (webs), 0.25 (top), 0.20 (bottom) m",
        },
        compare=False,
    )

    def __post_init__(self) -> None:
        if self.kind not in ("solid", "box"):
            raise ValueError(f"StraddleBeamSection.kind = {self.kind!r}: use 'solid' or 'box'")
        for name in ("width_m", "depth_m", "web_m", "top_flange_m", "bottom_flange_m"):
            v = getattr(self, name)
            if not (v > 0 and math.isfinite(v)):
                raise ValueError(f"StraddleBeamSection.{name} = {v}: must be finite and > 0")
        if self.kind == "box" and (
            2 * self.web_m >= self.width_m
            or self.top_flange_m + self.bottom_flange_m >= self.depth_m
        ):
            raise ValueError(
                f"StraddleBeamSection: box walls (webs {self.web_m}, flanges "
                f"{self.top_flange_m} + {self.bottom_flange_m}) leave no cell in "
                f"{self.width_m} x {self.depth_m} m"
            )

    def _rects(self) -> list[tuple[float, float, float]]:
        """(+area, width, height) rectangles (a negative area: the cell), centred."""
        b, h = self.width_m, self.depth_m
        out = [(1.0, b, h)]
        if self.kind == "box":
            bi = b - 2 * self.web_m
            hi = h - self.top_flange_m - self.bottom_flange_m
            out.append((-1.0, bi, hi))
        return out

    def _cell_offset_m(self) -> float:
        """Height of the cell's centre above the outline's centre [m]."""
        return 0.5 * (self.bottom_flange_m - self.top_flange_m) if self.kind == "box" else 0.0

    @property
    def area_m2(self) -> float:
        return sum(s * bb * hh for s, bb, hh in self._rects())

    @property
    def centroid_below_top_m(self) -> float:
        """Depth of the centroid below the running surface [m]."""
        h = self.depth_m
        moment = 0.0
        for s, bb, hh in self._rects():
            z = 0.0 if s > 0 else self._cell_offset_m()
            moment += s * bb * hh * z
        return 0.5 * h - moment / self.area_m2

    @property
    def vertical_second_moment_m4(self) -> float:
        """``I`` about the horizontal centroidal axis (vertical bending) [m^4]."""
        zc = 0.5 * self.depth_m - self.centroid_below_top_m
        total = 0.0
        for s, bb, hh in self._rects():
            z = (0.0 if s > 0 else self._cell_offset_m()) - zc
            total += s * (bb * hh**3 / 12.0 + bb * hh * z * z)
        return total

    @property
    def lateral_second_moment_m4(self) -> float:
        """``I`` about the vertical axis (lateral bending) [m^4]."""
        return sum(s * hh * bb**3 / 12.0 for s, bb, hh in self._rects())

    @property
    def torsion_constant_m4(self) -> float:
        """Saint-Venant ``J`` [m^4]: Roark's series for a solid rectangle, Bredt's formula
        ``4 A_m^2 / sum(l / t)`` for the box (mid-line cell)."""
        b, h = sorted((self.width_m, self.depth_m))
        if self.kind == "solid":
            r = b / h
            return h * b**3 * (1.0 / 3.0 - 0.21 * r * (1.0 - r**4 / 12.0))
        bm = self.width_m - self.web_m
        hm = self.depth_m - 0.5 * (self.top_flange_m + self.bottom_flange_m)
        ds_t = 2 * hm / self.web_m + bm / self.top_flange_m + bm / self.bottom_flange_m
        return 4.0 * (bm * hm) ** 2 / ds_t

    @property
    def mass_per_length_kg_per_m(self) -> float:
        return self.material.density_kg_m3 * self.area_m2

    @property
    def polar_inertia_kg_m(self) -> float:
        """Rotational inertia per length about the centroid ``rho (I_y + I_z)`` [kg m]."""
        return self.material.density_kg_m3 * (
            self.vertical_second_moment_m4 + self.lateral_second_moment_m4
        )

    def check_face_height(self, name: str, depth_below_top_m: float) -> None:
        """``ValueError`` unless a tyre pressing ``depth_below_top_m`` below the running
        surface meets a side face (``0 < depth < depth_m``)."""
        if not 0.0 < depth_below_top_m < self.depth_m:
            raise ValueError(
                f"{name}: a tyre {depth_below_top_m:.3g} m below the running surface misses the "
                f"side faces of the {self.depth_m:g} m deep track beam (allowed: 0 to "
                f"{self.depth_m:g} m below the top)"
            )


@dataclass(frozen=True)
class StraddleSpan:
    """One simply supported span (duck type of :class:`bridges.line.SpanSpec`)."""

    length_m: float
    radius_m: float | None = None


@dataclass(frozen=True)
class StraddleLineSpec:
    """Simply supported straddle track-beam spans along an alignment.

    Attributes
    ----------
    name : str
    segments : tuple of Segment
        The running surface's alignment (:mod:`vbi.track.segments`) from the first pier.
    span_m : float
        Span length, pier to pier (equal spans; the last one ends at the alignment's end).
    section : StraddleBeamSection
    source : str
    """

    name: str
    segments: tuple
    span_m: float = 25.0
    section: StraddleBeamSection = field(default_factory=StraddleBeamSection)
    source: str = ""

    def __post_init__(self) -> None:
        if not self.segments:
            raise ValueError("StraddleLineSpec.segments: give at least one segment")
        if not self.span_m > 0:
            raise ValueError(f"StraddleLineSpec.span_m = {self.span_m}: must be > 0")

    def alignment(self) -> Alignment:
        """Running-surface centreline (with cant) from the first pier at the origin."""
        return Alignment(list(self.segments))

    @property
    def length_m(self) -> float:
        return float(sum(s.length_m for s in self.segments))

    @property
    def pier_stations_m(self) -> np.ndarray:
        """Stations of the piers [m] (span ends)."""
        n = max(1, int(round(self.length_m / self.span_m)))
        return np.linspace(0.0, self.length_m, n + 1)

    @property
    def spans(self) -> tuple[StraddleSpan, ...]:
        st = self.pier_stations_m
        al = self.alignment()
        out = []
        for a, b in zip(st[:-1], st[1:], strict=True):
            k = float(al.curvature(0.5 * (a + b)))
            out.append(StraddleSpan(float(b - a), None if abs(k) < 1e-9 else 1.0 / abs(k)))
        return tuple(out)


def straddle_curve_line(
    name: str,
    radius_m: float,
    cant_rate: float,
    *,
    straight_m: float = 50.0,
    transition_m: float = 25.0,
    arc_m: float = 100.0,
    span_m: float = 25.0,
    direction: int = 1,
    section: StraddleBeamSection | None = None,
    source: str = "",
) -> StraddleLineSpec:
    """Straight, clothoid (curvature and cant ramp), arc, clothoid, straight.

    ``cant_rate`` is the superelevation rate ``delta = tan(gamma)`` of seed 001 eq 17 (0.09
    for 9 %); the cant angle ramps linearly with the curvature along the transitions (Fig. 3).
    """
    gamma = math.atan(cant_rate)
    segs = (
        Straight(straight_m),
        Clothoid(
            length_m=transition_m,
            radius_start_m=math.inf,
            radius_end_m=radius_m,
            direction=direction,
            cant_start_rad=0.0,
            cant_end_rad=gamma,
        ),
        Arc(length_m=arc_m, radius_m=radius_m, direction=direction, cant_rad=gamma),
        Clothoid(
            length_m=transition_m,
            radius_start_m=radius_m,
            radius_end_m=math.inf,
            direction=direction,
            cant_start_rad=gamma,
            cant_end_rad=0.0,
        ),
        Straight(straight_m),
    )
    return StraddleLineSpec(name, segs, span_m, section or StraddleBeamSection(), source)


@dataclass(frozen=True)
class ScaledSineShapes:
    """``phi(s) = a sin(k (s - s0))`` on ``[s0, s0 + L]``, else 0 (one amplitude per mode)."""

    span_start_m: np.ndarray
    span_length_m: np.ndarray
    wavenumber_per_m: np.ndarray
    amplitude: np.ndarray

    @property
    def n_modes(self) -> int:
        return int(self.wavenumber_per_m.size)

    def evaluate(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x = np.asarray(s, dtype=float)[:, None] - self.span_start_m
        inside = ((x >= 0.0) & (x <= self.span_length_m)) * self.amplitude
        kx = self.wavenumber_per_m * x
        return np.sin(kx) * inside, np.cos(kx) * (self.wavenumber_per_m * inside)

    def curvature(self, s: np.ndarray) -> np.ndarray:
        """``d2 phi / ds2 = -a k^2 sin(k (s - s0))`` [1/m^2] on the span, else 0."""
        x = np.asarray(s, dtype=float)[:, None] - self.span_start_m
        inside = ((x >= 0.0) & (x <= self.span_length_m)) * self.amplitude
        return -(self.wavenumber_per_m**2) * np.sin(self.wavenumber_per_m * x) * inside


def straddle_modal_model(
    line: StraddleLineSpec,
    *,
    n_modes: int = 30,
    damping_ratio: float = 0.02,
    grid_m: float | None = 0.1,
) -> ModalModel:
    """Analytic modes of the line's simply supported spans (module docstring), the lowest
    ``n_modes``, with the modal damping ratio ``damping_ratio`` (default 2 %, an estimate for
    prestressed concrete).

    ``grid_m``: the shapes are tabulated with their exact values and slopes every ``grid_m``
    [m] (:class:`~bridges.modal_model.TabulatedModeShapes`: the three directions then share
    one compiled interpolation in :class:`~vbi.systems.modal_bridge.ModalBridge`, with the
    kinks at the piers kept by a node 1 um either side; cubic
    Hermite error ``(k h)^4 / 384`` of the shape, 2e-7 for the 10th order of a 25 m span at
    0.1 m); ``None`` keeps the closed-form sines (:class:`ScaledSineShapes`)."""
    if n_modes < 1:
        raise ValueError(f"n_modes = {n_modes}: must be >= 1")
    sec = line.section
    e, g = sec.material.youngs_modulus_Pa, sec.material.shear_modulus_Pa
    m, ip = sec.mass_per_length_kg_per_m, sec.polar_inertia_kg_m
    st = line.pier_stations_m
    starts, lengths = st[:-1], np.diff(st)
    n = np.arange(1, n_modes + 1)
    rows = []  # (omega, family, span, order)
    for fam in ("vertical", "lateral", "torsion"):
        k = n[None, :] * np.pi / lengths[:, None]
        if fam == "torsion":
            om = k * math.sqrt(g * sec.torsion_constant_m4 / ip)
        else:
            i2 = (
                sec.vertical_second_moment_m4 if fam == "vertical" else sec.lateral_second_moment_m4
            )
            om = k**2 * math.sqrt(e * i2 / m)
        for j in range(lengths.size):
            rows += [(float(om[j, o]), fam, j, o + 1) for o in range(n_modes)]
    rows.sort(key=lambda r: r[0])
    rows = rows[:n_modes]
    om = np.array([r[0] for r in rows])
    span = np.array([r[2] for r in rows])
    order = np.array([r[3] for r in rows])
    fam = np.array([r[1] for r in rows])
    kk = order * np.pi / lengths[span]
    z_top = sec.centroid_below_top_m  # the running surface above the centroid

    grid = None
    if grid_m is not None:
        if not grid_m > 0:
            raise ValueError(f"grid_m = {grid_m}: must be > 0 [m] or None")
        # a node 1 um either side of each inner pier: each with its own span's slope, so that
        # the C1 interpolation keeps the shapes' kinks at the piers (over 2 um)
        grid = np.linspace(0.0, st[-1], int(math.ceil(st[-1] / grid_m)) + 1)
        piers = st[1:-1]
        grid = grid[np.min(np.abs(grid[:, None] - piers[None, :]), axis=1, initial=1.0) > 1e-3]
        grid = np.sort(np.concatenate([grid, piers - 1e-6, piers + 1e-6]))

    def shapes(amp):
        exact = ScaledSineShapes(starts[span], lengths[span], kk, np.asarray(amp, float))
        if grid is None:
            return exact
        return TabulatedModeShapes(grid, *exact.evaluate(grid), curvatures=exact.curvature(grid))

    ones = np.ones(n_modes)
    masses = np.where(fam == "torsion", ip, m) * lengths[span] / 2.0
    return ModalModel(
        frequencies_hz=om / (2.0 * np.pi),
        modal_masses_kg=masses,
        damping_ratios=np.full(n_modes, float(damping_ratio)),
        vertical=shapes((fam == "vertical") * ones),
        # a rotation theta about the centroid moves the running surface by -(z_top) theta
        lateral=shapes((fam == "lateral") * ones - (fam == "torsion") * z_top),
        torsion=shapes((fam == "torsion") * ones),
        sensors_m={
            f"span{j + 1}_midspan": float(starts[j] + lengths[j] / 2) for j in range(lengths.size)
        },
        descriptions=tuple(
            f"span {s + 1} {f} {'bending' if f != 'torsion' else ''} {o}".replace("  ", " ")
            for f, s, o in zip(fam, span, order, strict=True)
        ),
        length_m=float(st[-1]),
        source=(
            f"analytic simply supported straddle track-beam spans ({sec.kind} "
            f"{sec.width_m:g} x {sec.depth_m:g} m prestressed concrete): {line.source}"
        ),
    )

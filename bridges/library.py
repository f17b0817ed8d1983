"""Named bridges from the papers.

Seed 003 (section 2.2.2, Figure 3) models a suspended-monorail line of straight 25 m spans and
curved 20 m spans with plan radii R = 100 m (the curve of the tyre-model and parameter studies,
run at 30 km/h) and R = 170 m (the field-test curve of section 3.2, 40 km/h), open-bottom steel
box girders simply supported on inverted-L steel piers fixed at the ground. The number of spans
of each stretch and all dimensions other than the span lengths, radii and plate thicknesses are
not in the stored copy (Table A1 is missing): the layouts below are estimates, three spans each
so that every span has a neighbour on each side in the CMS studies, and the section and pier
dimensions are the estimates of :class:`~bridges.sections_library.MonorailTrackBeamParams` and
:class:`~bridges.pier.PierParams`.

>>> from bridges.library import bridge_names, build_bridge
>>> "seed003_mixed_line" in bridge_names()
True
>>> line = build_bridge("seed003_mixed_line", kind="frame", coarse=True)
>>> line.span_names
['span1', 'span2', 'span3']
"""

from __future__ import annotations

from collections.abc import Callable

from bridges.line import BridgeLine, LineSpec, SpanSpec, build_line
from bridges.straddle_beam import StraddleLineSpec, straddle_curve_line

__all__ = ["BRIDGES", "bridge_names", "get_bridge", "build_bridge", "is_straddle"]

_SRC = "seed 003 sec. 2.2.2 (span lengths, radii); number of spans: estimate (three)"


def seed003_single_25() -> LineSpec:
    """One straight 25 m span on two piers (the unit of seed 003's straight bridge)."""
    return LineSpec(
        "seed003_single_25", (SpanSpec(25.0),), source="seed 003 sec. 2.2.2: straight 25 m span"
    )


def seed003_straight_3x25() -> LineSpec:
    """Three straight 25 m spans (seed 003 sections 3.1 and 5: the straight bridge)."""
    return LineSpec("seed003_straight_3x25", (SpanSpec(25.0),) * 3, source=_SRC)


def seed003_curved_r100() -> LineSpec:
    """Three curved 20 m spans, R = 100 m, curving left (seed 003 sections 4-5)."""
    return LineSpec("seed003_curved_r100", (SpanSpec(20.0, radius_m=100.0),) * 3, source=_SRC)


def seed003_curved_r100_10x20() -> LineSpec:
    """Ten curved 20 m spans of plan radius R = 100 m: the 200 m of line of issue 5's
    performance benchmark (the train at 30 km/h for 24 s)."""
    return LineSpec(
        "seed003_curved_r100_10x20",
        (SpanSpec(20.0, radius_m=100.0),) * 10,
        source="seed 003 sec. 2.2.2 (span length, radius); ten spans: issue 5 benchmark line",
    )


def seed003_curved_r170() -> LineSpec:
    """Three curved 20 m spans, R = 170 m, curving left (seed 003 section 3.2 field test)."""
    return LineSpec("seed003_curved_r170", (SpanSpec(20.0, radius_m=170.0),) * 3, source=_SRC)


def seed003_mixed_line() -> LineSpec:
    """Straight 25 m, curved 20 m (R = 100 m), straight 25 m: the three-span benchmark line of
    issue 3 (one curved span between two straight ones)."""
    return LineSpec(
        "seed003_mixed_line",
        (SpanSpec(25.0), SpanSpec(20.0, radius_m=100.0), SpanSpec(25.0)),
        source="seed 003 sec. 2.2.2 spans; layout: issue 3 benchmark (estimate)",
    )


_SRC001 = (
    "seed 001 Tables 3-4 (radius, superelevation rate); straights, 25 m transitions, 75 m arc "
    "and 25 m simply supported spans: estimate"
)


def _seed001(name: str, radius_m: float, cant_rate: float) -> StraddleLineSpec:
    return straddle_curve_line(
        name, radius_m, cant_rate, straight_m=25.0, transition_m=25.0, arc_m=75.0, source=_SRC001
    )


def seed001_a1_r50() -> StraddleLineSpec:
    """Seed 001 case A1: straddle track beam, R = 50 m with 9 % superelevation."""
    return _seed001("seed001_a1_r50", 50.0, 0.09)


def seed001_a2_r100() -> StraddleLineSpec:
    """Seed 001 case A2 (= B3): R = 100 m with 9 % (Fig. 3)."""
    return _seed001("seed001_a2_r100", 100.0, 0.09)


def seed001_a3_r200() -> StraddleLineSpec:
    """Seed 001 case A3: R = 200 m with 9 %."""
    return _seed001("seed001_a3_r200", 200.0, 0.09)


def seed001_b1_r100_3pct() -> StraddleLineSpec:
    """Seed 001 case B1: R = 100 m with 3 %."""
    return _seed001("seed001_b1_r100_3pct", 100.0, 0.03)


def seed001_b2_r100_6pct() -> StraddleLineSpec:
    """Seed 001 case B2: R = 100 m with 6 %."""
    return _seed001("seed001_b2_r100_6pct", 100.0, 0.06)


#: Factories of the named bridges.
BRIDGES: dict[str, Callable[[], LineSpec]] = {
    f.__name__: f
    for f in (
        seed003_single_25,
        seed003_straight_3x25,
        seed003_curved_r100,
        seed003_curved_r100_10x20,
        seed003_curved_r170,
        seed003_mixed_line,
        seed001_a1_r50,
        seed001_a2_r100,
        seed001_a3_r200,
        seed001_b1_r100_3pct,
        seed001_b2_r100_6pct,
    )
}


def bridge_names() -> list[str]:
    """Names of the library bridges."""
    return sorted(BRIDGES)


def is_straddle(name: str) -> bool:
    """Whether the named bridge is a straddle track-beam line (analytic spans,
    :func:`bridges.straddle_beam.straddle_modal_model`) rather than an FE line."""
    return isinstance(get_bridge(name), StraddleLineSpec)


def get_bridge(name: str) -> LineSpec | StraddleLineSpec:
    """The :class:`~bridges.line.LineSpec` (or straddle line) of a named bridge."""
    if name not in BRIDGES:
        raise ValueError(f"unknown bridge {name!r}; known {bridge_names()}")
    return BRIDGES[name]()


def build_bridge(name: str, **kwargs: object) -> BridgeLine:
    """Build a named bridge; keyword arguments go to :func:`bridges.line.build_line`."""
    if is_straddle(name):
        raise ValueError(
            f"bridge {name!r} is a straddle track-beam line with analytic spans: use "
            "bridges.straddle_beam.straddle_modal_model(get_bridge(name)), not an FE build"
        )
    return build_line(get_bridge(name), **kwargs)  # type: ignore[arg-type]

"""Seeded road generators: a Swedish-like county road and a multi-lane one-way highway.

Horizontal alignment is the classic tangent - clothoid - arc - clothoid - tangent sequence, so
heading and curvature are continuous everywhere; clothoid parameters ``A`` lie in
``R/3 <= A <= R`` (the usual design rule, e.g. Trafikverket VGU). Vertical alignment is constant
grades joined by parabolic vertical curves, so the grade is continuous and never exceeds the stated
maximum. Superelevation ramps linearly along the clothoids to ``e = min(e_max, e_0 / R)`` on the
arc, banked into the bend (the crown crossfall of straights is not modelled). Every random number
comes from one ``numpy.random.Generator``, drawn in a fixed order, so a seed gives the same road
bit for bit.
"""

from __future__ import annotations

import math

import numpy as np

from roadtrain.errors import RoadtrainValidationError
from roadtrain.quantities import check_positive
from roadtrain.road.lanes import Lane, LaneKind, LaneSection, Marking, MarkingType
from roadtrain.road.profile import CubicProfile
from roadtrain.road.reference_line import ReferenceLine
from roadtrain.road.road import Road
from roadtrain.road.segments import Arc, Clothoid, Continuity, Line, Segment

__all__ = ["county_road", "highway", "two_way_section"]

Seed = int | np.random.Generator


def two_way_section(lane_width: float) -> LaneSection:
    """One lane each way of ``lane_width`` [m]: lane 1 (left, oncoming) and lane -1 (right),
    solid 0.1 m edge lines and a broken 0.1 m centre line (a two-lane rural road)."""
    edge = Marking(type=MarkingType.SOLID, width=0.1)
    return LaneSection(
        s=0.0,
        left=(Lane.constant(1, lane_width, marking=edge),),
        right=(Lane.constant(-1, lane_width, marking=edge),),
        centre_marking=Marking(type=MarkingType.BROKEN, width=0.1),
    )


def _truncate(seg: Segment, length: float) -> Segment:
    """The first ``length`` [m] of a segment (line, arc or clothoid)."""
    if isinstance(seg, Clothoid):
        k_end = seg.curvature_start + seg.sharpness * length
        return Clothoid(
            length=length,
            curvature_start=seg.curvature_start,
            curvature_end=k_end,
            continuity=seg.continuity,
        )
    if isinstance(seg, Arc):
        return Arc(length=length, curvature=seg.curvature, continuity=seg.continuity)
    return Line(length=length, continuity=seg.continuity)


def _horizontal(
    rng: np.random.Generator,
    length: float,
    *,
    radius: tuple[float, float],
    tangent: tuple[float, float],
    turn: tuple[float, float],
) -> list[Segment]:
    """Random tangent-clothoid-arc-clothoid alignment of at least ``length`` [m], then trimmed."""
    g2 = Continuity.CURVATURE
    segs: list[Segment] = [Line(length=float(rng.uniform(*tangent)))]
    total = segs[0].length
    while total < length:
        r = float(math.exp(rng.uniform(math.log(radius[0]), math.log(radius[1]))))
        k = r**-1 * (1.0 if rng.random() < 0.5 else -1.0)
        a = r * float(rng.uniform(1.0 / 3.0, 2.0 / 3.0))  # clothoid parameter A [m]
        l_cl = a * a / r
        l_arc = r * float(rng.uniform(*turn))
        l_tan = float(rng.uniform(*tangent))
        segs += [
            Clothoid(length=l_cl, curvature_start=0.0, curvature_end=k, continuity=g2),
            Arc(length=l_arc, curvature=k, continuity=g2),
            Clothoid(length=l_cl, curvature_start=k, curvature_end=0.0, continuity=g2),
            Line(length=l_tan, continuity=g2),
        ]
        total += 2.0 * l_cl + l_arc + l_tan
    out: list[Segment] = []
    acc = 0.0
    for seg in segs:
        if acc + seg.length >= length - 1e-9:
            rest = length - acc
            if rest > 1e-6:
                out.append(_truncate(seg, rest))
            break
        out.append(seg)
        acc += seg.length
    return out


def _superelevation(segs: list[Segment], e0: float, e_max: float) -> CubicProfile:
    """Banking [rad] into the bends: linear along clothoids, constant on arcs, zero on tangents."""
    records: list[tuple[float, float, float, float, float]] = []
    s = 0.0

    def bank(k: float) -> float:
        # Left bend (k > 0) banks down to the left: negative roll in ISO 8855.
        return -math.copysign(math.atan(min(e_max, e0 * abs(k))), k) if k != 0.0 else 0.0

    for seg in segs:
        if isinstance(seg, Clothoid):
            b0, b1 = bank(seg.curvature_start), bank(seg.curvature_end)
            records.append((s, b0, (b1 - b0) / seg.length, 0.0, 0.0))
        elif isinstance(seg, Arc):
            records.append((s, bank(seg.curvature), 0.0, 0.0, 0.0))
        else:
            records.append((s, 0.0, 0.0, 0.0, 0.0))
        s += seg.length
    return CubicProfile.from_records(records, unit="rad")


def _vertical(
    rng: np.random.Generator,
    length: float,
    *,
    max_grade: float,
    tangent: tuple[float, float],
    curve_radius: tuple[float, float],
) -> CubicProfile:
    """Grades in ``[-max_grade, max_grade]`` joined by parabolic vertical curves; z(0) = 0."""
    records: list[tuple[float, float, float, float, float]] = []
    s, z = 0.0, 0.0
    g = float(rng.uniform(-max_grade, max_grade))
    while s < length:
        l_t = float(rng.uniform(*tangent))
        records.append((s, z, g, 0.0, 0.0))
        s, z = s + l_t, z + g * l_t
        g_next = float(rng.uniform(-max_grade, max_grade))
        r_v = float(rng.uniform(*curve_radius))
        l_v = max(r_v * abs(g_next - g), 1.0)
        c = (g_next - g) / (2.0 * l_v)
        records.append((s, z, g, c, 0.0))
        s, z = s + l_v, z + g * l_v + c * l_v * l_v
        g = g_next
    return CubicProfile.from_records(records)


def _alignment(
    seed: Seed,
    length: float,
    lane_width: float,
    radius: tuple[float, float],
    max_grade: float,
    more_positive: tuple[tuple[str, float], ...],
    *,
    tangent: tuple[float, float],
    turn: tuple[float, float],
    grade_tangent: tuple[float, float],
    curve_radius: tuple[float, float],
) -> tuple[list[Segment], CubicProfile]:
    """The checked inputs and the random plan view and elevation of a generated road: the
    horizontal segments (:func:`_horizontal`, radii in ``radius`` [m], tangents ``tangent``
    [m], turns ``turn`` [rad]) and the vertical profile (:func:`_vertical`, tangents
    ``grade_tangent`` [m], crest/sag radii ``curve_radius`` [m]), drawn in that order from
    ``seed``; ``more_positive`` are further ``(name, value)`` that must be > 0."""
    min_radius, max_radius = radius
    for name, val in (("length", length), ("lane_width", lane_width), ("min_radius", min_radius)):
        check_positive(name, val)
    for name, val in more_positive:
        check_positive(name, val)
    check_positive("max_grade", max_grade)
    if max_radius < min_radius:
        raise RoadtrainValidationError("max_radius", max_radius, "must be >= min_radius")
    rng = np.random.default_rng(seed)
    segs = _horizontal(rng, length, radius=radius, tangent=tangent, turn=turn)
    elevation = _vertical(
        rng, length, max_grade=max_grade, tangent=grade_tangent, curve_radius=curve_radius
    )
    return segs, elevation


def county_road(
    seed: Seed,
    *,
    length: float = 5000.0,
    lane_width: float = 3.25,
    min_radius: float = 150.0,
    max_radius: float = 1200.0,
    max_grade: float = 0.06,
) -> Road:
    """A two-lane rural road, one lane each way, curvy and hilly like a Swedish county road.

    Parameters
    ----------
    seed
        Seed or generator for every random choice (the same seed gives the same road).
    length
        Road length [m].
    lane_width
        Width of each lane [m] (3.25 m: a 6.5 m carriageway, VGU road class for ~80 km/h).
    min_radius, max_radius
        Range of horizontal radii [m], drawn log-uniformly.
    max_grade
        Largest longitudinal grade [-] (0.06 is 6 %).

    Returns
    -------
    Road
        Lane 1 (left, oncoming) and lane -1 (right, ours), solid edge lines, broken centre line.
    """
    segs, elevation = _alignment(
        seed, length, lane_width, (min_radius, max_radius), max_grade, (),
        tangent=(40.0, 300.0), turn=(0.1, 1.0),
        grade_tangent=(100.0, 500.0), curve_radius=(2000.0, 6000.0),
    )  # fmt: skip
    return Road(
        reference_line=ReferenceLine.chain(segs),
        lane_sections=(two_way_section(lane_width),),
        elevation=elevation,
        superelevation=_superelevation(segs, e0=7.5, e_max=0.05),
        name="county road",
    )


def highway(
    n_lanes: int = 3,
    seed: Seed = 0,
    *,
    length: float = 5000.0,
    lane_width: float = 3.5,
    shoulder_width: float = 2.5,
    min_radius: float = 1000.0,
    max_radius: float = 4000.0,
    max_grade: float = 0.03,
) -> Road:
    """A one-way motorway carriageway with ``n_lanes`` lanes and long-radius curves.

    The reference line is the left (median) edge of the carriageway; lanes ``-1 .. -n_lanes``
    run towards increasing s, ``-1`` the fast (leftmost) lane, with a hard shoulder
    ``-(n_lanes + 1)`` outside. On- and off-ramps are not generated.

    Parameters
    ----------
    n_lanes
        Number of driving lanes, 2 to 4.
    seed
        Seed or generator for every random choice.
    length
        Road length [m].
    lane_width, shoulder_width
        Widths [m] (3.5 m lanes as on Swedish motorways).
    min_radius, max_radius
        Range of horizontal radii [m].
    max_grade
        Largest longitudinal grade [-].
    """
    if isinstance(n_lanes, bool) or not isinstance(n_lanes, int) or not 2 <= n_lanes <= 4:
        raise RoadtrainValidationError("n_lanes", n_lanes, "must be an integer from 2 to 4")
    segs, elevation = _alignment(
        seed, length, lane_width, (min_radius, max_radius), max_grade,
        (("shoulder_width", shoulder_width),),
        tangent=(200.0, 1000.0), turn=(0.05, 0.4),
        grade_tangent=(300.0, 1000.0), curve_radius=(10000.0, 30000.0),
    )  # fmt: skip
    broken = Marking(type=MarkingType.BROKEN, width=0.15)
    solid = Marking(type=MarkingType.SOLID, width=0.3)
    lanes = [
        Lane.constant(-(i + 1), lane_width, marking=solid if i == n_lanes - 1 else broken)
        for i in range(n_lanes)
    ]
    lanes.append(Lane.constant(-(n_lanes + 1), shoulder_width, kind=LaneKind.SHOULDER))
    section = LaneSection(s=0.0, right=tuple(lanes), centre_marking=solid)
    return Road(
        reference_line=ReferenceLine.chain(segs),
        lane_sections=(section,),
        elevation=elevation,
        superelevation=_superelevation(segs, e0=40.0, e_max=0.04),
        name=f"highway {n_lanes} lanes",
    )

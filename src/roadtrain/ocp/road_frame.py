"""The road as the optimal-control problem sees it: functions of the station s.

The vehicle model knows no road (DESIGN.md section 2), so the spatial transformation lives here.
A :class:`RoadFrame` turns a :class:`~roadtrain.road.Road` into numbers the CasADi functions take
as parameters: local polynomials of the plan view and lane borders around each node station and
cubics of curvature and grade over each interval. (CasADi's B-spline interpolants work too, but
each call costs ~10 us, and the path constraints need hundreds per node.) :func:`project` finds
the Frenet offset of a point symbolically (tangent guess and Newton steps), which is how every
axle and body corner is kept in the lane.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from roadtrain.errors import RoadtrainValidationError
from roadtrain.road import Arc, Clothoid, Line, ReferenceLine, Road
from roadtrain.road.generators import two_way_section

__all__ = ["RoadFrame", "project", "polynomial", "thesis_curve"]


def thesis_curve(
    *,
    radius: float = 150.0,
    lead: float = 50.0,
    clothoid: float = 50.0,
    arc: float = 100.0,
    trail: float = 50.0,
    lane_width: float = 3.5,
) -> Road:
    """The cornering road of thesis fig. 5.2: straight, clothoid, arc to the left, clothoid,
    straight (300 m by default), two lanes, one each way.

    Parameters
    ----------
    radius
        Radius of the arc [m] (150 m: the curve's minimum radius in thesis fig. 5.2).
    lead, clothoid, arc, trail
        Lengths of the straight before, each clothoid, the arc and the straight after [m].
    lane_width
        Width of each lane [m].
    """
    for name, value in (("radius", radius), ("clothoid", clothoid), ("arc", arc)):
        if not value > 0.0:
            raise RoadtrainValidationError(name, value, "must be > 0")
    k = 1.0 / radius
    segments = [
        Line(length=lead),
        Clothoid(length=clothoid, curvature_start=0.0, curvature_end=k),
        Arc(length=arc, curvature=k),
        Clothoid(length=clothoid, curvature_start=k, curvature_end=0.0),
        Line(length=trail),
    ]
    return Road(
        reference_line=ReferenceLine.chain(segments),
        lane_sections=(two_way_section(lane_width),),
        name=f"thesis fig. 5.2 curve R{radius:g}",
    )


#: Window of station, relative to the node, over which the plan view is fitted [m] (an A-double
#: is about 32 m long; its body reaches ~3 m ahead of the front axle).
WINDOW = (-45.0, 10.0)
#: Degree of the local plan-view polynomials (1 mm on the thesis curve and county roads).
DEGREE = 6
#: Scale of the polynomial argument [m] (keeps the coefficients well conditioned).
SIGMA_SCALE = 20.0
#: Degree of the per-interval curvature and grade polynomials.
INTERVAL_DEGREE = 3


class RoadFrame:
    """Station-indexed road data for the optimal-control problems.

    The problems never look the road up symbolically: at each node station ``s_k`` the plan view
    around it is fitted by polynomials in ``sigma = s - s_k`` in the node's own tangent frame
    (:meth:`node_coefficients`), and curvature and grade over each interval by cubics
    (:meth:`interval_coefficients`). The coefficients enter the CasADi functions as parameters,
    so one compiled function serves every node, every road and every MPC step. Beyond the road's
    ends the line continues straight.

    Parameters
    ----------
    road
        The road.
    lane_id
        The lane driven (``-1``: the right lane of right-hand traffic, running towards
        increasing s).
    """

    def __init__(self, road: Road, lane_id: int = -1) -> None:
        if not isinstance(road, Road):
            raise RoadtrainValidationError("road", type(road).__name__, "must be a roadtrain Road")
        self.road = road
        self.lane_id = int(lane_id)
        probe = np.linspace(0.0, road.length, 11)
        if not np.all(np.isfinite(road.lane_border_offset(lane_id, probe))) or lane_id == 0:
            raise RoadtrainValidationError("lane_id", lane_id, "the road has no such lane")
        self.length = float(road.length)
        self.n_node_coefficients = 6 * (DEGREE + 1)
        self.n_interval_coefficients = 2 * (INTERVAL_DEGREE + 1)

    # --- numbers ----------------------------------------------------------------------------
    def evaluate(self, s: np.ndarray) -> tuple[np.ndarray, ...]:
        """``x, y, heading, curvature`` at ``s``, continued straight beyond the ends."""
        s = np.asarray(s, dtype=float)
        line = self.road.reference_line
        sc = np.clip(s, 0.0, self.length)
        x, y, h, k = line.evaluate(sc)
        beyond = s - sc
        x = x + beyond * np.cos(h)
        y = y + beyond * np.sin(h)
        k = np.where(beyond != 0.0, 0.0, k)
        return x, y, h, k

    def lane_borders(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Right and left border offsets [m] of the driven lane at stations ``s``."""
        sc = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        inner_id = self.lane_id - (1 if self.lane_id > 0 else -1)
        a = self.road.lane_border_offset(inner_id, sc)
        b = self.road.lane_border_offset(self.lane_id, sc)
        return np.minimum(a, b), np.maximum(a, b)

    def lane_centre(self, s: np.ndarray) -> np.ndarray:
        """Lateral offset of the lane centre [m] at ``s``."""
        right, left = self.lane_borders(s)
        return 0.5 * (right + left)

    def curvature(self, s: np.ndarray) -> np.ndarray:
        """Curvature [1/m] at ``s`` (0 beyond the ends)."""
        return self.evaluate(s)[3]

    def grade_angle(self, s: np.ndarray) -> np.ndarray:
        """Grade angle [rad] at ``s`` (positive uphill)."""
        sc = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        return np.arctan(self.road.grade(sc))

    def node_coefficients(self, stations: np.ndarray) -> np.ndarray:
        """Local plan-view polynomials at each node, ``(len(stations), 6 (DEGREE + 1))``.

        Rows: coefficients (ascending powers of ``sigma / SIGMA_SCALE``) of ``x, y`` of the line
        in the tangent frame of the node, of the heading relative to the node's, of the
        curvature, and of the right and left lane borders.
        """
        stations = np.atleast_1d(np.asarray(stations, dtype=float))
        sigma = np.linspace(WINDOW[0], WINDOW[1], 111)
        u = sigma / SIGMA_SCALE
        out = np.empty((len(stations), self.n_node_coefficients))
        fit = np.polynomial.polynomial.polyfit
        for i, sk in enumerate(stations):
            x, y, h, k = self.evaluate(sk + sigma)
            x0, y0, h0, _ = self.evaluate(np.array([sk]))
            c, s = np.cos(h0[0]), np.sin(h0[0])
            xl = c * (x - x0[0]) + s * (y - y0[0])
            yl = -s * (x - x0[0]) + c * (y - y0[0])
            right, left = self.lane_borders(sk + sigma)
            rows = [xl, yl, h - h0[0], k, right, left]
            out[i] = np.concatenate([fit(u, r, DEGREE) for r in rows])
        return out

    def interval_coefficients(self, starts: np.ndarray, ds: float) -> np.ndarray:
        """Cubics in ``sigma / ds`` of curvature and grade angle over each interval,
        ``(len(starts), 2 (INTERVAL_DEGREE + 1))``."""
        starts = np.atleast_1d(np.asarray(starts, dtype=float))
        u = np.linspace(0.0, 1.0, 9)
        out = np.empty((len(starts), self.n_interval_coefficients))
        fit = np.polynomial.polynomial.polyfit
        for i, sk in enumerate(starts):
            s = sk + u * ds
            out[i] = np.concatenate(
                [
                    fit(u, self.curvature(s), INTERVAL_DEGREE),
                    fit(u, self.grade_angle(s), INTERVAL_DEGREE),
                ]
            )
        return out


def polynomial(coefficients: Any, u: Any) -> Any:
    """``sum_i c_i u^i`` by Horner's rule (numbers or CasADi)."""
    n = coefficients.shape[0]
    acc = coefficients[n - 1]
    for i in range(n - 2, -1, -1):
        acc = acc * u + coefficients[i]
    return acc


def polynomial_derivative(coefficients: Any, u: Any) -> Any:
    """``d/du sum_i c_i u^i``."""
    n = coefficients.shape[0]
    acc = (n - 1) * coefficients[n - 1]
    for i in range(n - 2, 0, -1):
        acc = acc * u + i * coefficients[i]
    return acc


def project(cp: Any, px: Any, py: Any, iterations: int = 2) -> tuple[Any, Any]:
    """Station offset ``sigma`` [m] and lateral offset ``d`` [m] of the point ``(px, py)`` given
    in the node's tangent frame, on the line described by the node polynomials ``cp`` (CasADi).

    Tangent guess ``sigma = px``, then Newton steps ``sigma += (P - R) . R' / |R'|^2``.
    """
    import casadi as ca

    m = DEGREE + 1
    cx, cy = cp[0:m], cp[m : 2 * m]
    sigma = px
    for _ in range(iterations):
        u = sigma / SIGMA_SCALE
        ex = px - polynomial(cx, u)
        ey = py - polynomial(cy, u)
        tx = polynomial_derivative(cx, u) / SIGMA_SCALE
        ty = polynomial_derivative(cy, u) / SIGMA_SCALE
        sigma = sigma + (ex * tx + ey * ty) / (tx * tx + ty * ty)
    u = sigma / SIGMA_SCALE
    ex = px - polynomial(cx, u)
    ey = py - polynomial(cy, u)
    tx = polynomial_derivative(cx, u)
    ty = polynomial_derivative(cy, u)
    d = (-ex * ty + ey * tx) / ca.sqrt(tx * tx + ty * ty)
    return sigma, d


def node_lane(cp: Any, sigma: Any) -> tuple[Any, Any]:
    """Right and left lane borders [m] at ``sigma`` from the node polynomials (CasADi)."""
    m = DEGREE + 1
    u = sigma / SIGMA_SCALE
    return polynomial(cp[4 * m : 5 * m], u), polynomial(cp[5 * m : 6 * m], u)


def interval_road(cd: Any, u: Any) -> tuple[Any, Any]:
    """Curvature [1/m] and grade angle [rad] at ``u = sigma / ds`` from interval cubics."""
    m = INTERVAL_DEGREE + 1
    return polynomial(cd[0:m], u), polynomial(cd[m : 2 * m], u)

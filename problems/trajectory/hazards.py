"""Hazardous areas (Eqs. 6, 55-56): elliptical and rectangular zones, signed distance, penalty.

Eq. (6) is written for circles (collision radius R_c, avoidance radius R_a); the paper's zones are
ellipses and rectangles. Ours (SPEC-trajectory.md): with ``s`` the signed distance from the UAV to a
zone's boundary (``s <= 0`` inside), the avoidance term is Eq. (6) applied to the boundary distance
with ``R_c = 0`` and ``R_a = m`` (the margin, default 500 m):

    O(s) = ((m^2 - s^2) / s^2)^2   for 0 < s <= m,      O(s) = 0   for s > m.

The barrier is singular at the boundary and meaningless inside (it falls back to 0 at s = -m), so
below a floor ``s_f`` it continues as its second-order Taylor expansion at ``s_f``: finite, smooth
(C2), and growing quadratically with depth. For the metaheuristics ``s_f`` is small (5 m: O(s_f)
= 1e8, the "large finite penalty" of a collision); a gradient solver uses its safety distance
s_min as the floor and gets ``s >= s_min`` as a hard constraint as well.

Signed distances:
- rectangle: exact, ``|| max(q, 0) || + min(max(q_x, q_y), 0)`` with ``q = |p - c| - half``; the
  outside norm may be smoothed (``eps``) so its derivative exists inside the zone.
- ellipse: the first-order distance ``k0 (k0 - 1) / k1`` with ``k0 = ||q / r||`` and
  ``k1 = ||q / r^2||`` (``q = p - c``, ``r`` the semi-axes): its sign is exact (inside iff k0 < 1),
  it is exact along both axes at any distance, smooth everywhere but at the centre, and for the
  paper's ellipses (axis ratio 1.2) within 2.1 % of the Euclidean distance from 200 m inside to
  700 m outside (at most 11 m; tests/test_trajectory_hazards.py measures it).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from problems.trajectory.namespace import NUMPY

#: Regularises the ellipse norms at the centre, where the distance becomes -min(semi-axes)
#: (numerically invisible elsewhere).
_TINY = 1e-9


@dataclasses.dataclass(frozen=True)
class Ellipse:
    """An elliptical zone: centre (m) and semi-axes along x ("horizontal radius") and y (m)."""

    centre: tuple[float, float]
    semi_x: float
    semi_y: float

    def contains(self, x: float, y: float) -> bool:
        return ((x - self.centre[0]) / self.semi_x) ** 2 + ((y - self.centre[1]) / self.semi_y) ** 2 < 1


@dataclasses.dataclass(frozen=True)
class Rectangle:
    """An axis-aligned rectangular zone given, as in the paper, by its lower-right (south-east) corner.

    The paper's rectangles have sides 1000 m along x and 2000 m along y.
    """

    lower_right: tuple[float, float]
    width: float = 1000.0
    height: float = 2000.0

    @property
    def centre(self) -> tuple[float, float]:
        return (self.lower_right[0] - self.width / 2, self.lower_right[1] + self.height / 2)

    @property
    def half(self) -> tuple[float, float]:
        return (self.width / 2, self.height / 2)

    def contains(self, x: float, y: float) -> bool:
        (cx, cy), (hx, hy) = self.centre, self.half
        return abs(x - cx) < hx and abs(y - cy) < hy


def ellipse_distance(xp, px, py, cx, cy, ax, ay):
    """First-order signed distance to the ellipse boundary: ``k0 (k0 - 1) / k1`` (m, < 0 inside)."""
    qx, qy = (px - cx) / ax, (py - cy) / ay
    k0 = xp.sqrt(qx * qx + qy * qy + _TINY**2)
    k1 = xp.sqrt((qx / ax) ** 2 + (qy / ay) ** 2 + (_TINY / xp.fmin(ax, ay)) ** 2)
    return k0 * (k0 - 1.0) / k1


def rectangle_distance(xp, px, py, cx, cy, hx, hy, eps: float = 0.0):
    """Signed distance to an axis-aligned rectangle (centre, half sides); the outside norm smoothed by eps."""
    qx, qy = xp.fabs(px - cx) - hx, xp.fabs(py - cy) - hy
    ox, oy = xp.fmax(qx, 0.0), xp.fmax(qy, 0.0)
    outside = xp.sqrt(ox * ox + oy * oy + eps * eps) - eps
    return outside + xp.fmin(xp.fmax(qx, qy), 0.0)


def avoidance_expansion(margin: float, floor: float) -> tuple[float, float, float, float]:
    """``(m, f, slope, curvature)``: the margin, the floor, and O's first and second derivatives at the floor
    (of the squared barrier g^2, g = (m / s)^2 - 1), which continue it below the floor."""
    m, f = float(margin), float(floor)
    gf, g1, g2 = (m / f) ** 2 - 1.0, -2.0 * m * m / f**3, 6.0 * m * m / f**4
    return m, f, 2.0 * gf * g1, 2.0 * g1 * g1 + 2.0 * gf * g2


def avoidance(xp, s, margin: float, floor: float):
    """Eqs. (6)/(56) on the boundary distance ``s``, continued below ``floor`` by its Taylor expansion."""
    m, f, slope, curvature = avoidance_expansion(margin, floor)
    clipped = xp.fmin(xp.fmax(s, f), m)
    g = (m / clipped) ** 2 - 1.0
    below = xp.fmin(s - f, 0.0)
    return g * g + slope * below + 0.5 * curvature * below * below


@dataclasses.dataclass(frozen=True)
class HazardField:
    """The zones of a scenario, with their parameters laid out as arrays (one entry per zone)."""

    ellipses: tuple[Ellipse, ...] = ()
    rectangles: tuple[Rectangle, ...] = ()

    def __len__(self) -> int:
        return len(self.ellipses) + len(self.rectangles)

    @property
    def ellipse_parameters(self) -> np.ndarray:
        """(4, Ze): centre x, centre y, semi-axis x, semi-axis y."""
        return np.array([[e.centre[0], e.centre[1], e.semi_x, e.semi_y] for e in self.ellipses]).reshape(-1, 4).T

    @property
    def rectangle_parameters(self) -> np.ndarray:
        """(4, Zr): centre x, centre y, half width, half height."""
        return np.array([[*r.centre, *r.half] for r in self.rectangles]).reshape(-1, 4).T

    def within(self, points, reach, margin: float) -> "HazardField":
        """The zones that some point of ``points`` (R, 2), moving at most ``reach`` (R,), could come
        within ``margin`` of (by the approximate distance for ellipses).

        Bounds: an ellipse's first-order distance is at least (lo/hi)^2 (|q| - hi) for |q| >= hi
        (lo, hi its semi-axes, q the offset from its centre), so a zone with every
        |q| - reach >= hi + margin (hi/lo)^2 is out of reach; a rectangle with every
        |q| - reach >= its half diagonal + margin likewise.
        """
        points, reach = np.atleast_2d(np.asarray(points, dtype=float)), np.asarray(reach, dtype=float)

        def near(centre, radius):
            gap = np.hypot(points[:, 0] - centre[0], points[:, 1] - centre[1]) - reach
            return bool(np.any(gap < radius))

        ellipses = tuple(e for e in self.ellipses if near(e.centre, max(e.semi_x, e.semi_y) + margin * (
            max(e.semi_x, e.semi_y) / min(e.semi_x, e.semi_y)) ** 2))
        rectangles = tuple(r for r in self.rectangles if near(r.centre, float(np.hypot(*r.half)) + margin))
        return HazardField(ellipses, rectangles)

    def distances(self, points) -> np.ndarray:
        """Signed distances ``(..., Z)`` from ``points`` ``(..., 2)`` to every zone (ellipses first)."""
        points = np.asarray(points, dtype=float)
        px, py = points[..., 0:1], points[..., 1:2]
        parts = []
        if self.ellipses:
            parts.append(ellipse_distance(NUMPY, px, py, *self.ellipse_parameters))
        if self.rectangles:
            parts.append(rectangle_distance(NUMPY, px, py, *self.rectangle_parameters))
        return np.concatenate(parts, axis=-1) if parts else np.zeros(points.shape[:-1] + (0,))

    def clearance(self, points) -> np.ndarray:
        """Signed distance to the nearest zone ``(...)``, negative inside; +inf with no zones."""
        d = self.distances(points)
        return d.min(axis=-1) if d.shape[-1] else np.full(d.shape[:-1], np.inf)

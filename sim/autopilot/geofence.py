"""The stand-in's geofence and rally points: uploaded items as shapes in local NED,
breach tests and ArduPilot's Dijkstra path around the exclusion zones.

Items come from the FENCE mission type (sim.autopilot.mission_server):
MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION / _INCLUSION (param1 radius, x/y lat/lon
degE7) and MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION / _INCLUSION (param1
the polygon's vertex count, one item per vertex, consecutive), the RETURN_POINT
is kept and unused; RALLY items (MAV_CMD_NAV_RALLY_POINT) are points.

* A breach is being inside any exclusion zone, or outside an inclusion zone
  (both stacks intersect inclusion zones by default: PX4 navigator/geofence.cpp
  isInsidePolygonOrCircle; ArduPilot AC_PolyFence_loader::breached). Zones are
  2-D: no altitude limits (neither stack gives exclusion zones a height).
* `path_around` is ArduPilot's OA Dijkstra (libraries/AC_Avoidance/AP_OADijkstra.cpp):
  each exclusion circle becomes six points at 30, 90, ... 330 degrees from north,
  (radius + OA_MARGIN_MAX) / cos(30 deg) from its centre so the hexagon's edges
  clear the circle; exclusion polygon vertices are pushed out by the margin
  along their bisector; a visibility graph joins every pair of points whose
  segment meets no zone (a circle when the segment passes within its radius),
  and the shortest path runs over it (Dijkstra). Inclusion zones are not
  routed around (we never upload any).
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field

MAV_CMD_NAV_FENCE_RETURN_POINT = 5000
MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION = 5001
MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION = 5002
MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION = 5003
MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION = 5004
MAV_CMD_NAV_RALLY_POINT = 5100
FENCE_COMMANDS = frozenset({MAV_CMD_NAV_FENCE_RETURN_POINT, MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION,
                            MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION, MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION,
                            MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION})
HEXAGON_DEG = (30.0, 90.0, 150.0, 210.0, 270.0, 330.0)     # AP_OADijkstra unit_offsets

Point = tuple[float, float]


@dataclass(frozen=True)
class Circle:
    north_m: float
    east_m: float
    radius_m: float
    exclusion: bool = True


@dataclass(frozen=True)
class Polygon:
    vertices: tuple[Point, ...]
    exclusion: bool = True


@dataclass
class Geofence:
    circles: list[Circle] = field(default_factory=list)
    polygons: list[Polygon] = field(default_factory=list)
    version: int = 0

    @classmethod
    def from_items(cls, items, to_ned, version: int = 0) -> Geofence:
        """`items` as stored (MAVLink MISSION_ITEM_INT-like objects: command, param1, x, y);
        `to_ned(lat_deg, lon_deg) -> (north, east)`. Items must already be valid
        (sim.autopilot.mission_server checks them)."""
        fence = cls(version=version)
        k = 0
        while k < len(items):
            item = items[k]
            north, east = to_ned(item.x * 1e-7, item.y * 1e-7)
            if item.command in (MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION, MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION):
                fence.circles.append(Circle(north, east, float(item.param1),
                                            item.command == MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION))
            elif item.command in (MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
                                  MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION):
                count = max(1, int(item.param1))
                vertices = tuple(to_ned(v.x * 1e-7, v.y * 1e-7) for v in items[k:k + count])
                fence.polygons.append(Polygon(vertices, item.command == MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION))
                k += count
                continue
            k += 1
        return fence

    @property
    def empty(self) -> bool:
        return not self.circles and not self.polygons

    def breach_m(self, north: float, east: float) -> float:
        """How far inside a zone it may not be (or outside one it must be in), m; 0 = no breach."""
        worst = 0.0
        for c in self.circles:
            d = math.hypot(north - c.north_m, east - c.east_m)
            worst = max(worst, c.radius_m - d if c.exclusion else d - c.radius_m)
        for p in self.polygons:
            inside = _inside(p.vertices, (north, east))
            if inside == p.exclusion:
                worst = max(worst, _edge_distance(p.vertices, (north, east)))
        return worst

    def path_around(self, start: Point, goal: Point, margin_m: float) -> list[Point]:
        """The waypoints from `start` to `goal` around every exclusion zone (goal included),
        or a straight [goal] when nothing is in the way or no way round exists."""
        if not self._blocked(start, goal):
            return [goal]
        nodes = [start, goal] + self._corner_points(margin_m)
        best = {0: 0.0}
        came: dict[int, int] = {}
        heap = [(0.0, 0)]
        while heap:
            cost, i = heapq.heappop(heap)
            if i == 1:
                break
            if cost > best.get(i, math.inf):
                continue
            for j in range(1, len(nodes)):
                if j == i or self._blocked(nodes[i], nodes[j]):
                    continue
                new = cost + math.dist(nodes[i], nodes[j])
                if new < best.get(j, math.inf):
                    best[j], came[j] = new, i
                    heapq.heappush(heap, (new, j))
        if 1 not in came:
            return [goal]                # no way round: ArduPilot reports an OA error and flies direct
        path, k = [], 1
        while k != 0:
            path.append(nodes[k])
            k = came[k]
        return path[::-1]

    # ---- geometry ---------------------------------------------------------
    def _corner_points(self, margin_m: float) -> list[Point]:
        points = []
        scale = 1.0 / math.cos(math.radians(30.0))
        for c in self.circles:
            if c.exclusion:
                r = (c.radius_m + margin_m) * scale
                points += [(c.north_m + r * math.cos(math.radians(a)), c.east_m + r * math.sin(math.radians(a)))
                           for a in HEXAGON_DEG]
        for p in self.polygons:
            if p.exclusion:
                points += _pushed_out(p.vertices, margin_m)
        return points

    def _blocked(self, a: Point, b: Point) -> bool:
        for c in self.circles:
            if c.exclusion and _segment_point_distance(a, b, (c.north_m, c.east_m)) <= c.radius_m:
                return True
        for p in self.polygons:
            if p.exclusion and _segment_crosses_polygon(a, b, p.vertices):
                return True
        return False


def _segment_point_distance(a: Point, b: Point, p: Point) -> float:
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / length2))
    return math.hypot(ax + t * dx - p[0], ay + t * dy - p[1])


def _inside(vertices: tuple[Point, ...], p: Point) -> bool:
    inside = False
    n = len(vertices)
    for i in range(n):
        (x1, y1), (x2, y2) = vertices[i], vertices[(i + 1) % n]
        if (y1 > p[1]) != (y2 > p[1]) and p[0] < (x2 - x1) * (p[1] - y1) / (y2 - y1) + x1:
            inside = not inside
    return inside


def _edge_distance(vertices: tuple[Point, ...], p: Point) -> float:
    n = len(vertices)
    return min(_segment_point_distance(vertices[i], vertices[(i + 1) % n], p) for i in range(n))


def _cross(o: Point, a: Point, b: Point) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _segments_cross(a: Point, b: Point, c: Point, d: Point) -> bool:
    return (_cross(a, b, c) * _cross(a, b, d) < 0) and (_cross(c, d, a) * _cross(c, d, b) < 0)


def _segment_crosses_polygon(a: Point, b: Point, vertices: tuple[Point, ...]) -> bool:
    n = len(vertices)
    if any(_segments_cross(a, b, vertices[i], vertices[(i + 1) % n]) for i in range(n)):
        return True
    mid = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)
    return _inside(vertices, mid)


def _pushed_out(vertices: tuple[Point, ...], margin_m: float) -> list[Point]:
    """Each vertex moved `margin_m` outward along the bisector of its two edges."""
    out = []
    n = len(vertices)
    for j in range(n):
        v = vertices[j]
        before, after = vertices[j - 1], vertices[(j + 1) % n]
        u1 = _unit((before[0] - v[0], before[1] - v[1]))
        u2 = _unit((after[0] - v[0], after[1] - v[1]))
        bis = _unit((u1[0] + u2[0], u1[1] + u2[1])) if (u1[0] + u2[0], u1[1] + u2[1]) != (0.0, 0.0) else (-u1[1], u1[0])
        candidate = (v[0] - bis[0] * margin_m, v[1] - bis[1] * margin_m)
        if _inside(vertices, candidate):
            candidate = (v[0] + bis[0] * margin_m, v[1] + bis[1] * margin_m)
        out.append(candidate)
    return out


def _unit(v: Point) -> Point:
    length = math.hypot(*v)
    return (v[0] / length, v[1] / length) if length else (0.0, 0.0)

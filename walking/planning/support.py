"""Support polygons: foot rectangles, their convex hull, and per-plane ZMP boxes."""

import math

import numpy as np

from walking.planning.footsteps import Footstep


def foot_corners(foot: Footstep, length: float, width: float, scale: float = 1.0) -> np.ndarray:
    """Corners of a foot's sole, of shape (4, 2) [m], counter-clockwise.

    Args:
        foot: Footstep (centre and yaw of the sole).
        length: Sole length along the foot's x axis [m].
        width: Sole width [m].
        scale: Shrink factor (the paper keeps the ZMP inside 0.9 of the foot).
    """
    a, b = 0.5 * scale * length, 0.5 * scale * width
    local = np.array([[a, b], [-a, b], [-a, -b], [a, -b]])
    c, s = np.cos(foot.yaw), np.sin(foot.yaw)
    return local @ np.array([[c, s], [-s, c]]) + foot.position


def inner_box(foot: Footstep, length: float, width: float, scale: float = 1.0) -> np.ndarray:
    """The axis-aligned box inside a (rotated) foot, of shape (2, 2) [m].

    Row 0 is the lower corner (x, y), row 1 the upper. The box keeps the foot's
    aspect ratio and is the largest such box inside the rotated rectangle, so the
    two per-plane ZMP constraints of eq. (12) never admit a point off the foot.
    """
    a, b = 0.5 * scale * length, 0.5 * scale * width
    c, s = abs(np.cos(foot.yaw)), abs(np.sin(foot.yaw))
    t = min(a / (a * c + b * s), b / (a * s + b * c))
    half = np.array([t * a, t * b])
    return np.array([foot.position - half, foot.position + half])


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Convex hull of 2D points, of shape (k, 2), counter-clockwise (monotone chain).

    On floats: ``np.unique(points, axis=0)``'s rows (sorted, duplicates dropped)
    and the chain's cross products, bit for bit numpy's (points with a zero or NaN
    coordinate, where numpy chooses between rows of signed zeros or sorts NaN its
    own way, take numpy's unique)."""
    rows = np.asarray(points, dtype=float).reshape(-1, 2).tolist()
    if any(x == 0.0 or y == 0.0 or x != x or y != y for x, y in rows):
        pts = np.unique(np.asarray(points, dtype=float), axis=0).tolist()
    else:
        pts = sorted(set(map(tuple, rows)))
    if len(pts) <= 2:
        return np.array(pts, dtype=float).reshape(-1, 2)

    def half(sequence: list) -> list:
        chain: list = []
        for px, py in sequence:
            while len(chain) >= 2:
                (ax, ay), (bx, by) = chain[-2], chain[-1]
                if not (bx - ax) * (py - ay) - (by - ay) * (px - ax) <= 0:
                    break
                chain.pop()
            chain.append((px, py))
        return chain

    lower, upper = half(pts), half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])


def distance_outside(point: np.ndarray, hull: np.ndarray) -> float:
    """Distance [m] from a point to a convex polygon (k, 2); 0 when inside.

    On floats: the polygons are a few corners, where numpy's per-call overhead
    is most of the cost."""
    px, py = np.asarray(point, dtype=float)[:2].tolist()
    corners = np.asarray(hull, dtype=float).tolist()
    edges = [(bx - ax, by - ay)
             for (ax, ay), (bx, by) in zip(corners, corners[1:] + corners[:1], strict=True)]
    if all(ex * (py - ay) - ey * (px - ax) >= 0
           for (ax, ay), (ex, ey) in zip(corners, edges, strict=True)):
        return 0.0
    best = math.inf
    for (ax, ay), (ex, ey) in zip(corners, edges, strict=True):
        rx, ry = px - ax, py - ay
        t = min(max((rx * ex + ry * ey) / (ex * ex + ey * ey), 0.0), 1.0)
        dx, dy = px - (ax + t * ex), py - (ay + t * ey)
        best = min(best, math.sqrt(dx * dx + dy * dy))
    return best

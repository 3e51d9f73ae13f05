"""Tests of the support geometry: foot corners, inner ZMP boxes, convex hull, distance."""

import math

import numpy as np
import pytest
import scipy.spatial

from walking.planning.footsteps import Footstep, Side
from walking.planning.support import convex_hull, distance_outside, foot_corners, inner_box

UNIT_SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def _signed_area(polygon):
    x, y = polygon[:, 0], polygon[:, 1]
    return 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)


@pytest.mark.parametrize("seed", range(5))
def test_convex_hull_contains_all_points_with_vertices_among_them(seed):
    rng = np.random.default_rng(seed)
    points = rng.normal(size=(40, 2))
    hull = convex_hull(points)
    assert all(distance_outside(p, hull) == 0.0 for p in points)
    assert all(any(np.array_equal(v, p) for p in points) for v in hull)
    assert _signed_area(hull) > 0  # counter-clockwise
    edges = np.roll(hull, -1, axis=0) - hull
    following = np.roll(edges, -1, axis=0)
    turns = edges[:, 0] * following[:, 1] - edges[:, 1] * following[:, 0]
    assert np.all(turns > 0)  # strictly convex
    expected = points[scipy.spatial.ConvexHull(points).vertices]
    assert {tuple(v) for v in hull} == {tuple(v) for v in expected}


def test_convex_hull_drops_interior_and_collinear_points():
    points = np.vstack([UNIT_SQUARE, [[0.5, 0.5], [0.5, 0.0], [1.0, 0.25], [0.0, 0.0]]])
    hull = convex_hull(points)
    assert {tuple(v) for v in hull} == {tuple(v) for v in UNIT_SQUARE}
    assert len(convex_hull(np.array([[1.0, 2.0], [1.0, 2.0]]))) == 1


@pytest.mark.parametrize(("point", "expected"), [
    ((0.5, 0.5), 0.0), ((1.0, 0.5), 0.0), ((1.0, 1.0), 0.0), ((0.0, 0.0), 0.0),
    ((2.0, 0.5), 1.0), ((0.5, -0.25), 0.25), ((-0.3, 0.9), 0.3),
    ((2.0, 2.0), math.sqrt(2.0)), ((-3.0, -4.0), 5.0),
])
def test_distance_outside_unit_square(point, expected):
    assert distance_outside(np.array(point), UNIT_SQUARE) == pytest.approx(expected, abs=1e-15)


def test_foot_corners_are_counter_clockwise_and_sized():
    foot = Footstep(0.3, -0.1, 0.0, Side.RIGHT)
    corners = foot_corners(foot, 0.1, 0.05)
    np.testing.assert_allclose(corners.min(axis=0), [0.25, -0.125])
    np.testing.assert_allclose(corners.max(axis=0), [0.35, -0.075])
    assert _signed_area(corners) == pytest.approx(0.1 * 0.05)
    rotated = foot_corners(Footstep(0.3, -0.1, 0.7, Side.RIGHT), 0.1, 0.05, scale=0.9)
    assert _signed_area(rotated) == pytest.approx(0.81 * 0.1 * 0.05)
    np.testing.assert_allclose(rotated.mean(axis=0), [0.3, -0.1], atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(rotated[0] - rotated[1]), 0.09)


def test_inner_box_of_unrotated_foot_is_the_scaled_sole():
    foot = Footstep(0.2, 0.1, 0.0, Side.LEFT)
    np.testing.assert_allclose(inner_box(foot, 0.1, 0.05, 0.9),
                               [[0.2 - 0.045, 0.1 - 0.0225], [0.2 + 0.045, 0.1 + 0.0225]])
    np.testing.assert_allclose(inner_box(Footstep(0.2, 0.1, math.pi, Side.LEFT), 0.1, 0.05),
                               [[0.15, 0.075], [0.25, 0.125]])


@pytest.mark.parametrize("yaw", [0.2, 0.7, math.pi / 2, 2.5, -1.0])
def test_inner_box_of_rotated_foot_lies_inside_the_foot(yaw):
    foot = Footstep(-0.1, 0.4, yaw, Side.LEFT)
    for scale in (1.0, 0.9):
        lower, upper = inner_box(foot, 0.1, 0.05, scale)
        assert np.all(lower < upper)
        sole = foot_corners(foot, 0.1, 0.05, scale)
        corners = [lower, upper, [lower[0], upper[1]], [upper[0], lower[1]]]
        assert all(distance_outside(np.array(c), sole) == pytest.approx(0.0, abs=1e-15)
                   for c in corners)
        if scale < 1.0:  # strictly inside the true sole: exactly zero
            assert all(distance_outside(np.array(c), foot_corners(foot, 0.1, 0.05)) == 0.0
                       for c in corners)
        # largest such box: grown by 1 % it leaves the (scaled) sole
        centre, half = 0.5 * (lower + upper), 0.5 * (upper - lower)
        grown = [centre + 1.01 * half * s for s in ([1, 1], [-1, 1], [-1, -1], [1, -1])]
        assert max(distance_outside(c, sole) for c in grown) > 0.0
        np.testing.assert_allclose(half[0] / half[1], 2.0)  # keeps the sole's aspect ratio


def _numpy_convex_hull(points):
    """The monotone chain on numpy rows (np.unique's, numpy's cross products)."""
    pts = np.unique(np.asarray(points, dtype=float), axis=0)
    if len(pts) <= 2:
        return pts

    def half(sequence):
        chain = []
        for p in sequence:
            while len(chain) >= 2:
                u, v = chain[-1] - chain[-2], p - chain[-2]
                if not float(u[0] * v[1] - u[1] * v[0]) <= 0:
                    break
                chain.pop()
            chain.append(p)
        return chain

    lower, upper = half(pts), half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])


@pytest.mark.parametrize("seed", range(20))
def test_convex_hull_is_numpys_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    feet = [Footstep(*rng.normal(scale=0.2, size=2), rng.uniform(-np.pi, np.pi),
                     Side.LEFT) for _ in range(4)]
    corners = np.vstack([foot_corners(f, 0.2, 0.1) for f in feet])
    for points in (rng.normal(size=(rng.integers(1, 30), 2)), corners, corners[:8],
                   np.round(rng.normal(size=(30, 2)), 1),  # duplicates, collinear rows
                   np.vstack([UNIT_SQUARE, -0.0 * UNIT_SQUARE, UNIT_SQUARE[:2]]),
                   np.vstack([corners, [[np.nan, 0.3], [0.1, np.nan]]])):
        hull, expected = convex_hull(points), _numpy_convex_hull(points)
        assert hull.shape == expected.shape
        assert hull.tobytes() == expected.tobytes()  # NaN too, bit for bit

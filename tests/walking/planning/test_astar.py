"""Tests of the A* body path (Sect. 4.1)."""

import heapq
import math

import numpy as np
import pytest

from walking.exceptions import NoPathFound
from walking.planning.astar import plan_path
from walking.planning.grid_map import OccupancyGrid

C = 0.1


def _grid(nx: int, ny: int, occupied_cells=()) -> OccupancyGrid:
    """A grid of nx x ny cells of side C with exactly the given cells occupied."""
    grid = OccupancyGrid((0.0, 0.0, nx * C, ny * C), cell_size=C, inflation=1.0)
    for i, j in occupied_cells:
        grid.add_box(grid.center_of(i, j), (C, C))
    return grid


def _moves(grid: OccupancyGrid, cell):
    """The legal 8-connected moves (no corner cutting), written independently of A*."""
    i, j = cell
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            if (di, dj) == (0, 0) or not grid.is_free(i + di, j + dj):
                continue
            if di and dj and not (grid.is_free(i + di, j) and grid.is_free(i, j + dj)):
                continue
            yield (i + di, j + dj), C * math.hypot(di, dj)


def _dijkstra_cost(grid: OccupancyGrid, start, goal) -> float:
    best = {start: 0.0}
    queue = [(0.0, start)]
    while queue:
        cost, cell = heapq.heappop(queue)
        if cell == goal:
            return cost
        if cost > best[cell]:
            continue
        for neighbour, step in _moves(grid, cell):
            if cost + step < best.get(neighbour, math.inf):
                best[neighbour] = cost + step
                heapq.heappush(queue, (cost + step, neighbour))
    return math.inf


def _check_path(grid: OccupancyGrid, result) -> None:
    """Cells are free, legal moves in sequence, and the cost is their length."""
    length = 0.0
    for a, b in zip(result.cells, result.cells[1:], strict=False):
        step = dict(_moves(grid, a)).get(b)
        assert step is not None, f"illegal move {a} -> {b}"
        length += step
    np.testing.assert_allclose(result.cost, length)
    assert all(grid.is_free(*cell) for cell in result.expanded)


def test_empty_grid_straight_line():
    grid = _grid(10, 10)
    result = plan_path(grid, (0.02, 0.04), (0.97, 0.06))
    assert result.cells == [(i, 0) for i in range(10)]
    np.testing.assert_allclose(result.cost, 9 * C)
    np.testing.assert_allclose(result.waypoints[0], (0.02, 0.04))
    np.testing.assert_allclose(result.waypoints[-1], (0.97, 0.06))
    np.testing.assert_allclose(result.waypoints[1:-1], [[C * (i + 0.5), 0.05] for i in range(1, 9)])
    assert result.waypoints.shape == (10, 2)


def test_empty_grid_diagonal():
    result = plan_path(_grid(10, 10), (0.05, 0.05), (0.95, 0.95))
    np.testing.assert_allclose(result.cost, 9 * math.sqrt(2) * C)


def test_start_and_goal_in_the_same_cell():
    result = plan_path(_grid(3, 3), (0.11, 0.12), (0.18, 0.19))
    assert result.cells == [(1, 1)]
    assert result.cost == 0.0
    np.testing.assert_allclose(result.waypoints, [[0.11, 0.12], [0.18, 0.19]])


def test_wall_with_a_gap_has_the_hand_computed_cost():
    # Column i = 5 is a wall except its top cell (5, 9); the gap can only be entered straight.
    grid = _grid(10, 10, [(5, j) for j in range(9)])
    result = plan_path(grid, grid.center_of(0, 0), grid.center_of(9, 0))
    # (0,0)->(4,9): 4 diagonal + 5 straight; (4,9)->(6,9): 2; (6,9)->(9,0): 3 diagonal + 6 straight.
    np.testing.assert_allclose(result.cost, C * (7 * math.sqrt(2) + 13))
    assert (5, 9) in result.cells
    _check_path(grid, result)


def test_no_corner_cutting():
    grid = _grid(3, 3, [(1, 0)])
    result = plan_path(grid, grid.center_of(0, 0), grid.center_of(1, 1))
    assert result.cells == [(0, 0), (0, 1), (1, 1)]
    np.testing.assert_allclose(result.cost, 2 * C)


@pytest.mark.parametrize("seed", range(15))
def test_cost_matches_dijkstra_on_random_grids(seed):
    rng = np.random.default_rng(seed)
    nx, ny = 12, 9
    blocked = rng.random((nx, ny)) < 0.3
    occupied = [tuple(cell) for cell in np.argwhere(blocked)]
    free = [tuple(cell) for cell in np.argwhere(~blocked)]
    start, goal = (free[k] for k in rng.choice(len(free), size=2, replace=False))
    grid = _grid(nx, ny, occupied)
    expected = _dijkstra_cost(grid, start, goal)
    if math.isinf(expected):
        with pytest.raises(NoPathFound, match="unreachable"):
            plan_path(grid, grid.center_of(*start), grid.center_of(*goal))
        return
    result = plan_path(grid, grid.center_of(*start), grid.center_of(*goal))
    np.testing.assert_allclose(result.cost, expected)
    assert result.cells[0] == start and result.cells[-1] == goal
    _check_path(grid, result)


def test_inflated_obstacles_are_avoided():
    grid = OccupancyGrid((0.0, 0.0, 2.0, 2.0))
    grid.add_disk((1.0, 1.0), 0.4)
    result = plan_path(grid, (0.2, 1.0), (1.8, 1.0))
    assert not any(grid.occupied[cell] for cell in result.cells)
    assert not any(grid.occupied[cell] for cell in result.expanded)
    assert all(np.linalg.norm(grid.center_of(*cell) - 1.0) > 0.44 for cell in result.cells)


@pytest.mark.parametrize(
    ("start", "goal", "message"),
    [
        ((-0.1, 0.5), (0.9, 0.5), r"start \(-0\.1, 0\.5\) is outside the grid"),
        ((0.1, 0.5), (0.9, 1.5), r"goal \(0\.9, 1\.5\) is outside the grid"),
        ((0.55, 0.55), (0.9, 0.5), r"start \(0\.55, 0\.55\) lies inside an \(inflated\) obstacle"),
        ((0.1, 0.5), (0.55, 0.45), r"goal \(0\.55, 0\.45\) lies inside an \(inflated\) obstacle"),
    ],
)
def test_bad_start_or_goal_raises(start, goal, message):
    grid = OccupancyGrid((0.0, 0.0, 1.0, 1.0))
    grid.add_box((0.5, 0.5), (0.2, 0.2))
    with pytest.raises(NoPathFound, match=message):
        plan_path(grid, start, goal)


def test_enclosed_goal_is_unreachable():
    ring = [(i, j) for i in range(3, 8) for j in range(3, 8) if i in (3, 7) or j in (3, 7)]
    grid = _grid(10, 10, ring)
    with pytest.raises(NoPathFound, match=r"goal \(0\.55, 0\.55\) is unreachable"):
        plan_path(grid, (0.05, 0.05), (0.55, 0.55))

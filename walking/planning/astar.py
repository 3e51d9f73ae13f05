"""A* body path over the free cells of an occupancy grid (Sect. 4.1).

The search is 8-connected: straight moves cost one cell side, diagonal moves
``sqrt(2)`` sides, and a diagonal move is allowed only when both cells it passes
between are free (no cutting the corner of an occupied cell). The heuristic is
the Euclidean distance between cell centres and the goal cell's centre, which
never overestimates the remaining cost, so the returned path is optimal.
"""

import heapq
import itertools
import math
from dataclasses import dataclass

import numpy as np

from walking.exceptions import NoPathFound
from walking.planning.grid_map import OccupancyGrid

Cell = tuple[int, int]

_MOVES = tuple((di, dj) for di in (-1, 0, 1) for dj in (-1, 0, 1) if (di, dj) != (0, 0))


@dataclass(frozen=True)
class PathResult:
    """A collision-free body path found by A*.

    Attributes:
        waypoints: Array of shape (n, 2): x [m], y [m]. The exact start point, the
            centres of the cells between the start and goal cells, then the exact
            goal point (two points when start and goal share a cell).
        cells: The ``(i, j)`` cells of the path, start cell first, goal cell last.
        cost: Length of the path [m] along the cell centres.
        expanded: Every cell A* expanded (took off the open list).
    """

    waypoints: np.ndarray
    cells: list[Cell]
    cost: float
    expanded: frozenset[Cell]


def plan_path(grid: OccupancyGrid, start_xy: np.ndarray, goal_xy: np.ndarray) -> PathResult:
    """Finds the shortest 8-connected path over free cells from start to goal.

    Args:
        grid: The occupancy grid, obstacles already inflated.
        start_xy: Start point of shape (2,): x [m], y [m].
        goal_xy: Goal point of shape (2,): x [m], y [m].

    Returns:
        The optimal path; see :class:`PathResult`.

    Raises:
        NoPathFound: The start or the goal lies outside the grid or in an
            (inflated) obstacle, or the goal cannot be reached.
    """
    start_point, start = _endpoint(grid, start_xy, "start")
    goal_point, goal = _endpoint(grid, goal_xy, "goal")
    c = grid.cell_size

    def heuristic(cell: Cell) -> float:
        return c * math.hypot(cell[0] - goal[0], cell[1] - goal[1])

    tie = itertools.count()
    open_list = [(heuristic(start), next(tie), start)]
    cost_to = {start: 0.0}
    parent: dict[Cell, Cell] = {}
    expanded: set[Cell] = set()
    while open_list:
        _, _, cell = heapq.heappop(open_list)
        if cell in expanded:
            continue
        expanded.add(cell)
        if cell == goal:
            break
        for neighbour, step in _successors(grid, cell):
            new_cost = cost_to[cell] + c * step
            if neighbour not in expanded and new_cost < cost_to.get(neighbour, math.inf):
                cost_to[neighbour] = new_cost
                parent[neighbour] = cell
                heapq.heappush(open_list, (new_cost + heuristic(neighbour), next(tie), neighbour))
    else:
        raise NoPathFound(f"goal {goal_point} is unreachable from start {start_point}: "
                          "no free 8-connected path")

    cells = [goal]
    while cells[-1] != start:
        cells.append(parent[cells[-1]])
    cells.reverse()
    inner = [grid.center_of(*cell) for cell in cells[1:-1]]
    waypoints = np.array([start_point, *inner, goal_point])
    return PathResult(waypoints=waypoints, cells=cells, cost=cost_to[goal],
                      expanded=frozenset(expanded))


def _endpoint(grid: OccupancyGrid, xy: np.ndarray, name: str) -> tuple[tuple[float, float], Cell]:
    """The start or goal point and its cell, checked to be on the grid and free."""
    point = tuple(float(v) for v in np.asarray(xy, dtype=float).reshape(2))
    if not grid.contains(point):
        raise NoPathFound(f"{name} {point} is outside the grid {grid.bounds}")
    cell = grid.cell_of(point)
    if not grid.is_free(*cell):
        raise NoPathFound(f"{name} {point} lies inside an (inflated) obstacle, cell {cell}")
    return point, cell


def _successors(grid: OccupancyGrid, cell: Cell):
    """Yields ``(neighbour, move length in cells)`` for the legal moves out of a cell."""
    i, j = cell
    for di, dj in _MOVES:
        if not grid.is_free(i + di, j + dj):
            continue
        if di and dj:
            if not (grid.is_free(i + di, j) and grid.is_free(i, j + dj)):
                continue
            yield (i + di, j + dj), math.sqrt(2.0)
        else:
            yield (i + di, j + dj), 1.0

"""Tests of the occupancy grid (Sect. 4.1)."""

import math

import numpy as np
import pytest

from walking.exceptions import ModelDefinitionError
from walking.planning.grid_map import OccupancyGrid


def _cells(grid: OccupancyGrid) -> set[tuple[int, int]]:
    return {(int(i), int(j)) for i, j in np.argwhere(grid.occupied)}


def test_shape_and_read_only_occupancy():
    grid = OccupancyGrid((0.0, 0.0, 1.0, 0.5))
    assert grid.shape == (10, 5)
    assert not grid.occupied.any()
    with pytest.raises(ValueError):
        grid.occupied[0, 0] = True


def test_box_inflated_by_default_scale_marks_overlapped_cells():
    grid = OccupancyGrid((0.0, 0.0, 1.0, 1.0))
    grid.add_box((0.5, 0.5), (0.2, 0.2))  # inflated to [0.39, 0.61]^2
    assert _cells(grid) == {(i, j) for i in range(3, 7) for j in range(3, 7)}


def test_box_without_inflation_does_not_mark_cells_it_only_touches():
    grid = OccupancyGrid((0.0, 0.0, 1.0, 1.0), inflation=1.0)
    grid.add_box((0.5, 0.5), (0.2, 0.2))  # exactly [0.4, 0.6]^2
    assert _cells(grid) == {(i, j) for i in (4, 5) for j in (4, 5)}


def test_disk_inflated_marks_cells_its_area_overlaps():
    grid = OccupancyGrid((0.0, 0.0, 1.0, 1.0))
    grid.add_disk((0.5, 0.5), 0.1)  # radius 0.11: reaches the side cells, not the corners
    expected = ({(i, j) for i in (4, 5) for j in range(3, 7)}
                | {(i, j) for i in (3, 6) for j in (4, 5)})
    assert _cells(grid) == expected


def test_disk_without_inflation():
    grid = OccupancyGrid((0.0, 0.0, 1.0, 1.0), inflation=1.0)
    grid.add_disk((0.5, 0.5), 0.1)
    assert _cells(grid) == {(i, j) for i in (4, 5) for j in (4, 5)}


def test_cell_of_and_center_of_round_trip():
    grid = OccupancyGrid((-1.0, 0.5, 0.3, 1.4), cell_size=0.1)
    nx, ny = grid.shape
    for i in range(nx):
        for j in range(ny):
            assert grid.cell_of(grid.center_of(i, j)) == (i, j)
    points = np.random.default_rng(0).uniform([-1.0, 0.5], [0.3, 1.4], size=(200, 2))
    for point in points:
        np.testing.assert_array_less(np.abs(grid.center_of(*grid.cell_of(point)) - point),
                                     0.05 + 1e-12)
    assert grid.cell_of((0.3, 1.4)) == (nx - 1, ny - 1)


def test_cell_of_outside_raises():
    grid = OccupancyGrid((0.0, 0.0, 1.0, 1.0))
    assert not grid.contains((1.01, 0.5))
    with pytest.raises(ModelDefinitionError, match="outside"):
        grid.cell_of((1.01, 0.5))


def test_is_free():
    grid = OccupancyGrid((0.0, 0.0, 1.0, 1.0), inflation=1.0)
    grid.add_box((0.55, 0.55), (0.1, 0.1))
    assert not grid.is_free(5, 5)
    assert grid.is_free(4, 5)
    assert not grid.is_free(-1, 0)
    assert not grid.is_free(0, 10)


def test_footprint_overlaps_rotated_foot():
    grid = OccupancyGrid((0.0, 0.0, 1.0, 1.0), inflation=1.0)
    grid.add_box((0.55, 0.55), (0.1, 0.1))  # only cell (5, 5): [0.5, 0.6]^2
    # Along the anti-diagonal, 0.042 m from the cell's corner:
    # bounding boxes overlap, shapes do not.
    assert not grid.footprint_overlaps((0.47, 0.47), -math.pi / 4, 0.2, 0.02)
    assert grid.footprint_overlaps((0.495, 0.495), -math.pi / 4, 0.2, 0.02)  # 0.007 m
    assert grid.footprint_overlaps((0.4, 0.55), 0.0, 0.22, 0.05)
    assert not grid.footprint_overlaps((0.3, 0.55), 0.0, 0.2, 0.05)
    assert not grid.footprint_overlaps((0.55, 0.2), math.pi / 2, 0.2, 0.1)


def test_footprint_partly_outside_counts_as_overlap():
    grid = OccupancyGrid((0.0, 0.0, 1.0, 1.0))
    assert grid.footprint_overlaps((0.05, 0.5), 0.0, 0.2, 0.1)
    assert not grid.footprint_overlaps((0.15, 0.5), 0.0, 0.2, 0.1)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"bounds": (0, 0, 1, 1), "cell_size": 0.0},
        {"bounds": (0, 0, 0, 1)},
        {"bounds": (0, 0, 1, 1), "inflation": 0.9},
    ],
)
def test_bad_grid_arguments_raise(kwargs):
    with pytest.raises(ModelDefinitionError):
        OccupancyGrid(**kwargs)


def test_negative_obstacle_sizes_raise():
    grid = OccupancyGrid((0.0, 0.0, 1.0, 1.0))
    with pytest.raises(ModelDefinitionError):
        grid.add_box((0.5, 0.5), (-0.1, 0.1))
    with pytest.raises(ModelDefinitionError):
        grid.add_disk((0.5, 0.5), -0.1)

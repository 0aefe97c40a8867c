"""RegularGrid.sample of one point (read on Python floats) gives the bits of the array
read, inside the grid, on its edges and beyond them."""

import numpy as np

from fungus_world.radio.grid import RegularGrid


def test_one_point_reads_equal_the_array_read():
    rng = np.random.default_rng(3)
    grid = RegularGrid(rng.normal(0.0, 8.0, (41, 57)), x0=2.5, y0=-1.0, dx=5.0, dy=4.0)
    inside = rng.uniform(-30.0, 320.0, (3000, 2))
    on_nodes = np.column_stack(
        [2.5 + 5.0 * rng.integers(0, 57, 300), -1.0 + 4.0 * rng.integers(0, 41, 300)]
    )
    edges = np.array([[2.5, -1.0], [282.5, 159.0], [-0.0, 0.0], [1e9, -1e9], [282.5 - 1e-12, 3.0]])
    points = np.concatenate([inside, on_nodes, edges])
    together = grid.sample(points[:, 0], points[:, 1])
    for shape in [(1,), (1, 1)]:
        one = np.array(
            [grid.sample(p[0].reshape(shape), p[1].reshape(shape)).reshape(-1)[0] for p in points]
        )
        assert one.view(np.int64).tolist() == together.view(np.int64).tolist()
    assert grid.sample(np.array([2.5]), np.array([-1.0])).shape == (1,)

"""Coverage and its gradient where the geometry sits exactly on pixel lines (issue 19).

Each case is a polygon built on purpose with a vertex, an edge or a chord on a pixel row, column or
corner. Its yardstick is shapely's exact coverage (tests/render/reference.py), independent of
wai_font.render, moved one coordinate at a time by +-h: forward and backward differences per pixel.
Where the exact coverage has a kink the two differ, and what wai_font.render promises there
(wai_font/render/coverage.py, "the cell rule") is the derivative from the right or below, for every
pixel and every coordinate at once, in float32 as in float64. So each case checks:

- the coverage is exact;
- the Jacobian column of each vertex coordinate is its forward difference, pixel by pixel;
- the gradient of a loss (random pixel weights) lies between the loss's forward and backward
  difference, coordinate by coordinate (a one-sided derivative, or a subgradient where they differ);
- a vertex that slides along a straight edge, which does not change the shape, gets exactly 0.

Every case also runs with its contours reversed (the shape's winding is then -1).
"""

from __future__ import annotations

import numpy as np
import pytest
import torch

from tests.render.reference import exact_coverage
from tests.render.shapes import polygon
from wai_font.render import rasterize_contours

SIZE = 10
STEP = 1e-6
"""Finite-difference step (px). Shapely's areas are exact to ~1e-15, so the differences to ~1e-9."""

# name -> (polygons as vertex lists, [(polygon, vertex, axis) that slide along a straight edge])
CASES = {
    "vertex on a row": ([[(2.3, 1.6), (7.7, 5.0), (3.1, 8.4)]], []),
    "vertex on a column": ([[(2.3, 1.6), (6.0, 4.3), (3.1, 8.4)]], []),
    "vertex on a corner": ([[(2.3, 1.6), (6.0, 5.0), (3.1, 8.4)]], []),
    "reflex vertex on a corner": ([[(1.3, 1.2), (8.6, 1.7), (5.0, 4.0), (8.4, 8.6), (1.6, 8.3)]], []),
    "apex touching a row from below": ([[(5.3, 2.0), (8.6, 8.4), (1.7, 7.9)]], []),
    "apex touching a column from the left": ([[(1.4, 1.8), (7.0, 4.6), (1.9, 8.2)]], []),
    "acute corner on a corner": ([[(5.0, 4.0), (9.3, 4.6), (9.1, 5.9)]], []),
    "chord through pixel corners": ([[(1.5, 1.5), (8.5, 8.5), (1.2, 8.1)]], []),
    "chord from a corner through corners": ([[(2.0, 2.0), (8.0, 8.0), (1.2, 8.1)]], []),
    "horizontal edge on a row": ([[(2.3, 2.0), (7.6, 2.0), (7.6, 6.7), (2.3, 6.7)]], []),
    "vertical edge on a column": ([[(3.0, 1.4), (7.6, 1.4), (7.6, 6.7), (3.0, 6.7)]], []),
    "square on the grid": ([[(2.0, 2.0), (7.0, 2.0), (7.0, 6.0), (2.0, 6.0)]], []),
    "grid edges meeting a diagonal at corners": ([[(2.0, 2.0), (6.0, 2.0), (8.5, 5.5), (6.0, 8.0), (2.0, 8.0)]], []),
    "grid edges meeting shallow and steep diagonals": (
        [[(1.0, 3.0), (4.0, 3.0), (9.0, 4.0), (9.0, 9.0), (8.0, 4.0), (1.0, 9.0)]],
        [],
    ),
    "vertex sliding along a stem at whole y": (
        [[(2.4, 1.3), (7.6, 1.3), (7.6, 8.6), (2.4, 8.6), (2.4, 5.0)]],
        [(0, 4, 1)],
    ),
    "vertex sliding along a baseline at whole x": (
        [[(2.3, 2.2), (7.6, 2.2), (7.6, 7.0), (5.0, 7.0), (2.3, 7.0)]],
        [(0, 3, 0)],
    ),
    "vertex sliding on a pixel corner along a grid edge": (
        [[(2.0, 2.0), (5.0, 2.0), (8.0, 2.0), (8.0, 7.0), (2.0, 7.0)]],
        [(0, 1, 0)],
    ),
    "edges on the canvas border": ([[(0.0, 0.0), (5.5, 0.0), (5.5, 10.0), (0.0, 10.0)]], []),
    "edges left of and on the canvas border": ([[(-2.0, 3.0), (4.0, 3.0), (4.0, 7.0), (-2.0, 7.0)]], []),
    "hole with its edges on the grid": (
        [[(1.0, 1.0), (9.0, 1.0), (9.0, 9.0), (1.0, 9.0)], [(3.0, 3.0), (3.0, 7.0), (7.0, 7.0), (7.0, 3.0)]],
        [],
    ),
}


def shape_contours(polygons: list[list[tuple[float, float]]], reverse: bool) -> list[np.ndarray]:
    return [np.asarray(p[::-1] if reverse else p, dtype=np.float64) for p in polygons]


def as_cubics(vertices: torch.Tensor) -> torch.Tensor:
    """The rasterizer's contour of a polygon, differentiable in its vertices (as tests.render.shapes.polygon)."""
    following = vertices.roll(-1, dims=0)
    return torch.stack([vertices, vertices + (following - vertices) / 3, vertices + 2 * (following - vertices) / 3], 1).reshape(-1, 2)


def exact(vertex_sets: list[np.ndarray]) -> np.ndarray:
    return exact_coverage([polygon([tuple(v) for v in p]) for p in vertex_sets], SIZE, SIZE)


@pytest.fixture(scope="module")
def one_sided_images():
    """Per (case, reversed): exact coverage and per-coordinate forward and backward difference images."""
    cache = {}

    def compute(name: str, reverse: bool):
        if (name, reverse) not in cache:
            vertex_sets = shape_contours(CASES[name][0], reverse)
            base = exact(vertex_sets)
            forward, backward = [], []
            for index, vertices in enumerate(vertex_sets):
                for vertex in range(len(vertices)):
                    for axis in range(2):
                        images = []
                        for sign in (1.0, -1.0):
                            moved = [v.copy() for v in vertex_sets]
                            moved[index][vertex, axis] += sign * STEP
                            images.append(exact(moved))
                        forward.append((images[0] - base) / STEP)
                        backward.append((base - images[1]) / STEP)
            cache[name, reverse] = base, np.stack(forward), np.stack(backward)
        return cache[name, reverse]

    return compute


def jacobian_columns(render, flat: torch.Tensor) -> list[torch.Tensor]:
    """``d render / d flat[k]`` for every coordinate k, by forward-mode autograd (one pass each)."""
    from torch.autograd import forward_ad

    columns = []
    for coordinate in range(flat.numel()):
        tangent = torch.zeros_like(flat)
        tangent.view(-1)[coordinate] = 1
        with forward_ad.dual_level():
            columns.append(forward_ad.unpack_dual(render(forward_ad.make_dual(flat, tangent))).tangent)
    return columns


def coordinate_index(vertex_sets: list[np.ndarray], index: int, vertex: int, axis: int) -> int:
    return 2 * (sum(len(v) for v in vertex_sets[:index]) + vertex) + axis


@pytest.mark.parametrize("reverse", [False, True], ids=["as drawn", "reversed"])
@pytest.mark.parametrize("dtype", [torch.float64, torch.float32], ids=["float64", "float32"])
@pytest.mark.parametrize("name", list(CASES))
def test_gradient_on_pixel_lines_is_the_one_sided_derivative(one_sided_images, name, dtype, reverse) -> None:
    polygons, sliding = CASES[name]
    vertex_sets = shape_contours(polygons, reverse)
    base, forward, backward = one_sided_images(name, reverse)
    sizes = [len(v) for v in vertex_sets]
    flat = torch.tensor(np.concatenate(vertex_sets), dtype=dtype)

    def render(points: torch.Tensor) -> torch.Tensor:
        return rasterize_contours([as_cubics(p) for p in points.split(sizes)], SIZE, SIZE)

    atol = 1e-9 if dtype == torch.float64 else 1e-5
    image = render(flat)
    np.testing.assert_allclose(image.double().numpy(), base, atol=atol, rtol=0)

    # Pixel by pixel: the Jacobian column of every coordinate is its forward difference.
    jacobian = np.stack([column.double().numpy() for column in jacobian_columns(render, flat)])
    tolerance = 1e-5 if dtype == torch.float64 else 1e-4
    np.testing.assert_allclose(jacobian, forward, atol=tolerance, rtol=0, err_msg=name)

    # A loss: its gradient lies within the one-sided differences, coordinate by coordinate.
    weights = np.random.default_rng(len(name)).uniform(-1, 1, size=(SIZE, SIZE))
    loss_forward = (forward * weights).sum(axis=(1, 2))
    loss_backward = (backward * weights).sum(axis=(1, 2))
    leaf = flat.clone().requires_grad_(True)
    (render(leaf) * torch.tensor(weights, dtype=dtype)).sum().backward()
    gradient = leaf.grad.reshape(-1).double().numpy()
    low, high = np.minimum(loss_forward, loss_backward), np.maximum(loss_forward, loss_backward)
    slack = tolerance * 10
    assert ((gradient >= low - slack) & (gradient <= high + slack)).all(), (name, gradient, low, high)

    # Sliding along a straight edge: the shape does not change, the gradient is exactly 0.
    for index, vertex, axis in sliding:
        if reverse:
            vertex = len(vertex_sets[index]) - 1 - vertex
        coordinate = coordinate_index(vertex_sets, index, vertex, axis)
        assert loss_forward[coordinate] == pytest.approx(0, abs=1e-9)
        assert loss_backward[coordinate] == pytest.approx(0, abs=1e-9)
        assert gradient[coordinate] == 0.0, (name, gradient[coordinate])


def test_the_cases_have_kinks_that_a_central_difference_would_average() -> None:
    """The check is not vacuous: on an edge lying on a pixel line the two one-sided differences differ."""
    vertex_sets = shape_contours(CASES["horizontal edge on a row"][0], reverse=False)
    base = exact(vertex_sets)
    up, down = [v.copy() for v in vertex_sets], [v.copy() for v in vertex_sets]
    up[0][0, 1] -= STEP
    down[0][0, 1] += STEP
    # Moving the corner (2.3, 2.0) down takes area from row 2; moving it up adds area to row 1.
    forward, backward = (exact(down) - base) / STEP, (base - exact(up)) / STEP
    assert forward[1].sum() == pytest.approx(0, abs=1e-9) and backward[1].sum() < -0.1
    assert forward[2].sum() < -0.1 and backward[2].sum() == pytest.approx(0, abs=1e-9)


def test_sliding_stem_points_of_a_subdivided_stem_get_zero_in_both_precisions() -> None:
    """A stem cut into cubics at whole y (as subdivision leaves a framed glyph): sliding gives 0."""
    stem = [(2.4, 1.0), (7.6, 1.0), (7.6, 9.0), (2.4, 9.0), (2.4, 7.0), (2.4, 5.0), (2.4, 3.0)]
    for dtype in (torch.float32, torch.float64):
        leaf = torch.tensor(stem, dtype=dtype, requires_grad=True)
        weights = torch.rand(SIZE, SIZE, generator=torch.Generator().manual_seed(3), dtype=torch.float64).to(dtype)
        (rasterize_contours([as_cubics(leaf)], SIZE, SIZE) * weights).sum().backward()
        assert leaf.grad[4:, 1].abs().max() == 0, (dtype, leaf.grad[4:, 1])
        assert leaf.grad[4:, 0].abs().min() > 0.1  # moving them sideways does change the shape

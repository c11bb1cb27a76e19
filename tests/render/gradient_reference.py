"""The yardstick for the rasterizer's gradients: finite differences of exact coverage, on real glyphs.

The quantity checked is the one the optimiser relies on: the gradient of a pixel loss with respect to
every control point. The loss is ``sum((image - target)^2)`` against a slightly scaled and shifted copy
of the glyph, so that every edge pixel has something to pull towards.

"Exact coverage" of a curve is computed as the exact box-filter coverage of an inscribed polygon with
``REFERENCE_CHORDS`` uniform chords per cubic (within about 1e-4 px of the curve for a 360 px glyph).
Exact polygon areas come from :mod:`wai_font.render.coverage`, whose area arithmetic is exact for
polygons and is itself checked against shapely's areas (``test_coverage``, ``test_accuracy``); the
polygon's vertices are plain Bernstein evaluations, none of the production flattening's choices
(adaptive counts, the area-bias shift) take part. Central differences with ``h = 1e-3`` px in float64.

Glyphs whose straight edges fall exactly on pixel grid lines (Quicksand's baseline and cap height land
on rows 480 and 120 of the optimiser's frame) make the exact image non-differentiable there: moving
such an edge down fills the row below, moving it up empties the row above, and a central difference
averages the two one-sided derivatives, which no rasterizer's autograd reproduces. The check therefore
moves the glyph off the grid by a fixed sub-pixel offset (:data:`OFF_GRID_PX`).
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from torch import Tensor

from wai_font.render.coverage import accumulate_differences, cut_at_cells, fill_rows
from wai_font.render.flatten import contour_segments

REFERENCE_CHORDS = 256
"""Uniform chords per cubic of the reference polygon."""
FD_STEP_PX = 1e-3
"""Central-difference step in canvas pixels."""
OFF_GRID_PX = (0.31, 0.37)
"""Sub-pixel offset that moves grid-aligned edges off the grid lines (see the module docstring)."""


def polygon_coverage(shapes: Sequence[Sequence[Tensor]], size: int, chords: int = REFERENCE_CHORDS) -> Tensor:
    """Exact coverage ``(B, size, size)`` of each shape's inscribed polygon with ``chords`` chords per cubic."""
    t = torch.arange(chords, dtype=torch.float64) / chords
    weights = torch.stack([(1 - t) ** 3, 3 * t * (1 - t) ** 2, 3 * t * t * (1 - t), t**3], dim=-1)
    starts, ends, image = [], [], []
    for index, contours in enumerate(shapes):
        for contour in contours:
            vertices = torch.einsum("nk,skd->snd", weights, contour_segments(contour)).reshape(-1, 2)
            starts.append(vertices)
            ends.append(vertices.roll(-1, dims=0))
            image.append(torch.full((len(vertices),), index))
    pieces = cut_at_cells(torch.cat(starts), torch.cat(ends), size, size)
    image_of_piece = torch.cat(image)[pieces.chord]
    differences = accumulate_differences(
        pieces.starts, pieces.ends, image_of_piece, len(shapes), size, size, cells=pieces.cells
    )
    return fill_rows(differences, "nonzero")


def target_image(contours: Sequence[Tensor], size: int) -> Tensor:
    """The glyph scaled by 1.5 % about its mean point and moved by (0.7, -0.4) px, exactly covered."""
    centre = torch.cat(list(contours)).mean(dim=0)
    shift = torch.tensor([0.7, -0.4], dtype=torch.float64)
    with torch.no_grad():
        return polygon_coverage([[(c - centre) * 1.015 + centre + shift for c in contours]], size)[0]


def pixel_loss(images: Tensor, target: Tensor) -> Tensor:
    """``sum((image - target)^2)`` per image: ``(B, H, W)`` -> ``(B,)``; ``(H, W)`` -> ``()``."""
    return ((images - target) ** 2).sum(dim=(-2, -1))


def finite_difference_gradient(
    contours: Sequence[Tensor], target: Tensor, coordinates: Sequence[int] | None = None, chunk: int = 16
) -> Tensor:
    """Central differences of the exact-coverage loss for the flat coordinates named (all when None).

    Shape:
        contours each ``(3k, 2)`` float64 -> ``(len(coordinates),)``.
    """
    size = target.shape[-1]
    sizes = [c.numel() for c in contours]
    flat = torch.cat([c.reshape(-1) for c in contours])
    chosen = list(range(len(flat))) if coordinates is None else list(coordinates)
    gradient = torch.empty(len(chosen), dtype=torch.float64)
    for first in range(0, len(chosen), chunk):
        block = chosen[first : first + chunk]
        shapes = []
        for coordinate in block:
            for sign in (1.0, -1.0):
                moved = flat.clone()
                moved[coordinate] += sign * FD_STEP_PX
                shapes.append([part.view(-1, 2) for part in moved.split(sizes)])
        with torch.no_grad():
            losses = pixel_loss(polygon_coverage(shapes, size), target)
        gradient[first : first + len(block)] = (losses[0::2] - losses[1::2]) / (2 * FD_STEP_PX)
    return gradient


def agreement(gradient: Tensor, reference: Tensor) -> tuple[float, float]:
    """Cosine similarity and relative error ``|g - ref| / |ref|`` of two gradient vectors."""
    cosine = float(gradient @ reference / (gradient.norm() * reference.norm()))
    return cosine, float((gradient - reference).norm() / reference.norm())

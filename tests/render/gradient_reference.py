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

Glyphs whose straight edges fall exactly on pixel grid lines (the optimiser's frame puts the baseline
and cap height on rows 480 and 120, and a wide glyph's sides on columns 88 and 512) make the exact
image non-differentiable there: moving such an edge down fills the row below, moving it up empties the
row above. A central difference averages the two one-sided derivatives, which is not the derivative
from either side. Two checks follow from that: off the grid (the glyph moved by :data:`OFF_GRID_PX`)
the gradient is compared with central differences; as framed, each coordinate is compared with its
forward and backward differences (:func:`one_sided_differences`), and must lie between them or on one
of them (:func:`one_sided_agreement`).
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


def reference_vertices(contour: Tensor, chords: int = REFERENCE_CHORDS) -> Tensor:
    """The reference polygon's vertices, ``chords`` per cubic at ``t = m / chords``: ``(k, chords, 2)``."""
    t = torch.arange(chords, dtype=contour.dtype) / chords
    # Bernstein weights of C1, C2, P3 on their differences from P0: a vertex on an axis-parallel
    # segment keeps the segment's coordinate exactly (a pixel line stays a pixel line).
    weights = torch.stack([3 * t * (1 - t) ** 2, 3 * t * t * (1 - t), t**3], dim=-1)
    segments = contour_segments(contour)
    offsets = segments[:, 1:] - segments[:, :1]
    return segments[:, None, 0] + torch.einsum("nk,skd->snd", weights, offsets)


def chord_winding(starts: Tensor, ends: Tensor, height: int, width: int) -> Tensor:
    """Integrated winding ``(height, width)`` of a set of chords (a closed polygon, or several)."""
    pieces = cut_at_cells(starts, ends, height, width)
    image = torch.zeros(len(pieces.chord), dtype=torch.long)
    differences = accumulate_differences(pieces.starts, pieces.ends, image, 1, height, width, cells=pieces.cells)
    return differences.cumsum(dim=-1)[0, :, :-1]


def polygon_coverage(shapes: Sequence[Sequence[Tensor]], size: int, chords: int = REFERENCE_CHORDS) -> Tensor:
    """Exact coverage ``(B, size, size)`` of each shape's inscribed polygon with ``chords`` chords per cubic."""
    starts, ends, image = [], [], []
    for index, contours in enumerate(shapes):
        for contour in contours:
            vertices = reference_vertices(contour, chords).reshape(-1, 2)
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


def one_sided_differences(
    contours: Sequence[Tensor], target: Tensor, coordinates: Sequence[int] | None = None, chunk: int = 32
) -> tuple[Tensor, Tensor]:
    """Forward and backward differences ``(L(p + h e) - L(p)) / h`` and ``(L(p) - L(p - h e)) / h``.

    Their mean is :func:`finite_difference_gradient`, computed locally: a control point moves only the
    reference polygon's chords of its one or two segments, so the winding changes by that of the closed
    loop "moved chain, then the old chain backwards", which is zero outside the loop's bounding box.
    Each difference renders that loop on its box and adds it to the glyph's winding there (exact: the
    winding is a sum over chords), ``chunk`` loops per render. Some 20 times faster than rendering the
    glyph twice per coordinate, and equal to it (``test_framed_gradients``).

    Shape:
        contours each ``(3k, 2)`` float64 -> two ``(len(coordinates),)`` tensors.
    """
    size = target.shape[-1]
    contours = [c.detach() for c in contours]
    polygons = [reference_vertices(c) for c in contours]
    every = torch.cat([p.reshape(-1, 2) for p in polygons])
    ends = torch.cat([p.reshape(-1, 2).roll(-1, dims=0) for p in polygons])
    with torch.no_grad():
        winding = chord_winding(every, ends, size, size)
    offsets = [0]
    for c in contours:
        offsets.append(offsets[-1] + c.numel())
    chosen = list(range(offsets[-1])) if coordinates is None else list(coordinates)
    loops = []
    for coordinate in chosen:
        index = max(i for i in range(len(contours)) if offsets[i] <= coordinate)
        contour, polygon = contours[index], polygons[index]
        point, axis = divmod(coordinate - offsets[index], 2)
        k = len(contour) // 3
        segment = point // 3
        # An on-curve point moves the segment ending there and the one starting there; a handle its own.
        order = [(segment - 1) % k, segment] if point % 3 == 0 else [segment]
        for sign in (1.0, -1.0):
            moved = contour.clone()
            moved[point, axis] += sign * FD_STEP_PX
            moved_polygon = reference_vertices(moved)
            if len(set(order)) == k:  # the whole contour moves: the loop is new minus old, both closed
                new, old = moved_polygon.reshape(-1, 2), polygon.reshape(-1, 2)
                loops.append((torch.cat([new, old.roll(-1, dims=0)]), torch.cat([new.roll(-1, dims=0), old])))
            else:
                after = polygon[(order[-1] + 1) % k, :1]
                new = torch.cat([moved_polygon[order].reshape(-1, 2), after])
                old = torch.cat([polygon[order].reshape(-1, 2), after]).flip(0)
                loops.append((torch.cat([new[:-1], old[:-1]]), torch.cat([new[1:], old[1:]])))
    changes = torch.cat(
        [_loss_changes(loops[first : first + chunk], winding, target) for first in range(0, len(loops), chunk)]
    )
    return changes[0::2] / FD_STEP_PX, -changes[1::2] / FD_STEP_PX


def _loss_changes(loops: list[tuple[Tensor, Tensor]], winding: Tensor, target: Tensor) -> Tensor:
    """Change of the pixel loss when each closed loop of chords (starts, ends) is added to the winding.

    Each loop is rendered on its bounding box (clipped to the canvas, one pixel of margin), all of them
    in one batch on a canvas as large as the largest box; each box's pixels are then the loop's winding.
    """
    size = winding.shape[-1]
    boxes = []
    for starts, stops in loops:
        points = torch.cat([starts, stops])
        low = (torch.floor(points.min(dim=0).values) - 1).clamp(0, size).to(torch.long).tolist()
        high = (torch.floor(points.max(dim=0).values) + 2).clamp(0, size).to(torch.long).tolist()
        boxes.append((low, high))
    height = max(1, max(high[1] - low[1] for low, high in boxes))
    width = max(1, max(high[0] - low[0] for low, high in boxes))
    starts = torch.cat([s - torch.tensor(low, dtype=s.dtype) for (s, _), (low, _) in zip(loops, boxes)])
    stops = torch.cat([e - torch.tensor(low, dtype=e.dtype) for (_, e), (low, _) in zip(loops, boxes)])
    image = torch.repeat_interleave(torch.arange(len(loops)), torch.tensor([len(s) for s, _ in loops]))
    with torch.no_grad():
        pieces = cut_at_cells(starts, stops, height, width)
        differences = accumulate_differences(
            pieces.starts, pieces.ends, image[pieces.chord], len(loops), height, width, cells=pieces.cells
        )
        change = differences.cumsum(dim=-1)[..., :-1]
    result = torch.zeros(len(loops), dtype=torch.float64)
    for slot, (low, high) in enumerate(boxes):
        if high[0] <= low[0] or high[1] <= low[1]:
            continue
        box = (slice(low[1], high[1]), slice(low[0], high[0]))
        before = winding[box]
        after = before + change[slot, : high[1] - low[1], : high[0] - low[0]]
        loss = (after.abs().clamp(max=1) - target[box]) ** 2 - (before.abs().clamp(max=1) - target[box]) ** 2
        result[slot] = loss.sum()
    return result


ONE_SIDED_TOLERANCE = 0.02
"""A coordinate is within its one-sided differences up to this fraction of their larger magnitude..."""
ONE_SIDED_FLOOR = 1e-3
"""...plus this fraction of the root mean square of all the one-sided differences (so that coordinates
whose differences are 0 or nearly so are held to the gradient's own scale, not to 2 % of nothing)."""


def one_sided_agreement(gradient: Tensor, forward: Tensor, backward: Tensor) -> tuple[float, float, Tensor]:
    """How well a gradient respects the one-sided differences, coordinate by coordinate.

    A coordinate is valid when it lies between its forward and backward difference (a one-sided
    derivative or a subgradient), within :data:`ONE_SIDED_TOLERANCE` of their larger magnitude plus
    :data:`ONE_SIDED_FLOOR` of their RMS. Returns the fraction of valid coordinates, the cosine between
    the gradient and its nearest valid value (each coordinate clipped to its interval), and the
    indices of the coordinates outside.
    """
    low, high = torch.minimum(forward, backward), torch.maximum(forward, backward)
    scale = torch.cat([forward, backward]).pow(2).mean().sqrt()
    slack = ONE_SIDED_TOLERANCE * torch.maximum(forward.abs(), backward.abs()) + ONE_SIDED_FLOOR * scale
    inside = (gradient >= low - slack) & (gradient <= high + slack)
    nearest = torch.minimum(torch.maximum(gradient, low), high)
    cosine = float(gradient @ nearest / (gradient.norm() * nearest.norm()))
    return float(inside.double().mean()), cosine, torch.nonzero(~inside)[:, 0]


def agreement(gradient: Tensor, reference: Tensor) -> tuple[float, float]:
    """Cosine similarity and relative error ``|g - ref| / |ref|`` of two gradient vectors."""
    cosine = float(gradient @ reference / (gradient.norm() * reference.norm()))
    return cosine, float((gradient - reference).norm() / reference.norm())

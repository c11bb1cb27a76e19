"""Differentiable rasterizer: filled closed cubic contours to exact box-filter coverage, in pure PyTorch.

This replaces DiffVG, which the paper uses and which has no wheel on any registry. Instead of
estimating each pixel's covered area with a few samples, it computes the area exactly, the way
FreeType and font-rs do, and keeps every step differentiable with respect to the control points::

    cubic contours --flatten (adaptive, Bernstein weights)--> chords            render.flatten
    chords --cut at grid lines--> pieces, one pixel cell each                   render.coverage
    pieces --index_add of signed areas, cumsum along rows--> integrated winding render.coverage
    winding --fill rule--> coverage in [0, 1]

Several glyphs render in one call (:func:`rasterize_batch`): their pieces share one accumulation
buffer, each glyph at its own offset, so a batch costs one pass of each kernel. There is no Python
loop over pixels, chords or pieces, only over contours while gathering their segments.

Frame: pixel units, x to the right, y down; pixel ``(i, j)`` covers ``[j, j+1) x [i, i+1)``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import torch
from torch import Tensor

from wai_font.render.coverage import FillRule, accumulate_differences, cut_at_cells, fill_rows
from wai_font.render.flatten import (
    FLATNESS_TOLERANCE_PX,
    MAX_CHORDS_PER_SEGMENT,
    WEIGHT_TOLERANCE,
    chord_counts,
    contour_segments,
    flatten_segments,
    min_chords_for_weights,
)

if TYPE_CHECKING:
    from wai_font.geometry import Outline


def _check_contour(contour: Tensor, shape_index: int, contour_index: int) -> None:
    where = f"contour {contour_index} of shape {shape_index}"
    if not isinstance(contour, Tensor):
        raise ValueError(f"{where} must be a torch.Tensor, got {type(contour).__name__}")
    if contour.ndim != 2 or contour.shape[1] != 2 or contour.shape[0] % 3 != 0:
        raise ValueError(f"{where} must have shape (3k, 2) for k cubic segments, got {tuple(contour.shape)}")
    if not contour.is_floating_point():
        raise ValueError(f"{where} must be a floating-point tensor, got {contour.dtype}")


def rasterize_batch(
    shapes: Sequence[Sequence[Tensor]], height: int, width: int, fill_rule: FillRule = "nonzero"
) -> Tensor:
    """Coverage images of several filled shapes in one pass; shape ``b`` is the union of its contours.

    Every contour is a closed loop of cubic segments ``[p0, c1, c2, p1, ..., c1, c2]`` in canvas pixels
    (the last segment ends at ``p0``). All contours must share one dtype and device, which the result
    takes; with no contour at all the result is zeros of the default dtype on the CPU. Gradients flow
    back to every contour tensor. ``fill_rule`` decides which winding numbers are inside.

    Shape:
        shapes: ``B`` sequences of contours, each ``(3k, 2)`` (k may differ) -> ``(B, height, width)``.
    """
    if height < 1 or width < 1:
        raise ValueError(f"height and width must be at least 1, got {height} x {width}")
    segment_blocks: list[Tensor] = []
    image_of_block: list[int] = []
    for shape_index, contours in enumerate(shapes):
        for contour_index, contour in enumerate(contours):
            _check_contour(contour, shape_index, contour_index)
            if contour.shape[0] > 0:
                segment_blocks.append(contour_segments(contour))
                image_of_block.append(shape_index)
    if not segment_blocks:
        return fill_rows(torch.zeros(len(shapes), height, width + 1), fill_rule)
    reference = segment_blocks[0]
    for block in segment_blocks:
        if block.dtype != reference.dtype or block.device != reference.device:
            raise ValueError(
                f"all contours must share one dtype and device, got {reference.dtype} on {reference.device} "
                f"and {block.dtype} on {block.device}"
            )

    segments = torch.cat(segment_blocks)
    sizes = [len(block) for block in segment_blocks]
    image_of_segment = torch.repeat_interleave(torch.tensor(image_of_block), torch.tensor(sizes))
    # Each contour is a cycle of segments: the one after its last is its first.
    offsets = [sum(sizes[:b]) for b in range(len(sizes))]
    following = torch.cat([torch.arange(size).roll(-1) + offset for size, offset in zip(sizes, offsets)])
    image_of_segment, following = image_of_segment.to(segments.device), following.to(segments.device)
    min_chords = min_chords_for_weights(WEIGHT_TOLERANCE)
    counts = chord_counts(segments, FLATNESS_TOLERANCE_PX, min_chords, MAX_CHORDS_PER_SEGMENT)
    chord_starts, chord_ends, segment_of_chord = flatten_segments(segments, counts, following)
    pieces = cut_at_cells(chord_starts, chord_ends, height, width)
    piece_image = image_of_segment[segment_of_chord][pieces.chord]
    differences = accumulate_differences(
        pieces.starts, pieces.ends, piece_image, len(shapes), height, width, cells=pieces.cells
    )
    return fill_rows(differences, fill_rule)


def rasterize_contours(
    contours: Sequence[Tensor], height: int, width: int, fill_rule: FillRule = "nonzero"
) -> Tensor:
    """Coverage in ``[0, 1]`` of one filled shape made of closed cubic contours (exact box filter).

    ``contours`` are ``(3k, 2)`` tensors ``[p0, c1, c2, p1, c1, c2, p2, ...]`` in pixel units, x to the
    right and y down; pixel ``(i, j)`` covers ``[j, j+1) x [i, i+1)``. Geometry off the canvas is
    clipped exactly. Gradients flow back to the contour tensors.

    Shape:
        contours: each ``(3k, 2)`` -> ``(height, width)``.
    """
    return rasterize_batch([contours], height, width, fill_rule)[0]


def rasterize_outlines(
    outlines: Sequence[Outline], height: int, width: int, fill_rule: FillRule = "nonzero"
) -> Tensor:
    """Coverage of several :class:`~wai_font.geometry.Outline` values (canvas frame) in one pass.

    Shape:
        ``B`` outlines -> ``(B, height, width)``.
    """
    return rasterize_batch([outline.contours() for outline in outlines], height, width, fill_rule)

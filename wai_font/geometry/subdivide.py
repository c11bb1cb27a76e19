"""Subdivision: more control points for the optimiser, the same curve.

Word-As-Image optimises a fixed number of control points per letter. A font's ``I`` may be four line
segments, far too few to bend into a shape, so before optimising each glyph is subdivided the way the
paper describes: split the longest segment at ``t = 0.5``, and repeat until the glyph has its target
number of control points. De Casteljau's split replaces one cubic by two whose union is exactly the
original curve, so the glyph's shape does not change at all.

Counting and rounding. A closed contour of ``k`` segments has ``3k`` control points and each split adds
exactly 3, so only multiples of 3 are reachable. A target that is not one rounds *down* to the nearest
multiple of 3 (the table's 100 becomes 99, 35 becomes 33): the count never exceeds the target (the
official implementation splits every long segment at once and can overshoot by up to 2x). A target at or
below the current count leaves the outline unchanged; subdivision never removes points.

Which segment is longest is decided with Gravesen's arc-length estimate, the mean of the chord and the
control-polygon length (exact for lines, within a few percent for font curves, and cheap). Ties go to
the earlier contour, then the earlier original segment, then the earlier parameter, so the result does
not depend on floating-point noise in a heap.

Every piece of an original segment is that segment restricted to a dyadic interval ``[a, b]``. Its
control points are blossom values of the original cubic, ``B(a,a,a), B(a,a,b), B(a,b,b), B(b,b,b)``,
i.e. fixed linear combinations of the original four control points. The new points are computed as
such combinations of the input tensor, so they keep its dtype and device and gradients flow back to
the original points.

:func:`target_point_count` gives the per-letter targets of the paper's implementation, and a target from
outline length for every other character (digits, accented letters, CJK).
"""

from __future__ import annotations

import heapq

import numpy as np
import torch

from wai_font.fontio.segments import cubic_segments
from wai_font.fontio.varying import SplitPlan, plan_matrix, planned_structure
from wai_font.geometry.outline import Outline

_LETTER_TARGETS = {
    **dict.fromkeys("ABEFGHPQYZ", 120),
    **dict.fromkeys("CDKMNOUVW", 100),
    **dict.fromkeys("RX", 130),
    "S": 110,
    "T": 90,
    **dict.fromkeys("JL", 80),
    "I": 35,
}
"""Control points per Latin capital in the official implementation; a lowercase letter uses its capital's."""

POINTS_PER_CANVAS_PIXEL = 1.0 / 16.0
"""Control points per pixel of outline length on the canvas (one per 16 px), for characters outside the table.

Calibrated on the 26 capitals of Quicksand and Cantarell placed by
:func:`~wai_font.geometry.frame.fit_frame` (outline lengths 760 to 2,590 px): the table's targets divided
by outline length have a median of 0.064 points per pixel (range 0.039 for W to 0.098 for Y), so a glyph
outside the table gets as many points per unit of outline as a typical capital of the table."""


def gravesen_length(controls: np.ndarray) -> np.ndarray:
    """Arc-length estimate of cubics: mean of chord length and control-polygon length.

    Shape:
        controls: ``(..., 4, 2)``; returns ``(...)``.
    """
    chord = np.linalg.norm(controls[..., 3, :] - controls[..., 0, :], axis=-1)
    polygon = np.linalg.norm(np.diff(controls, axis=-2), axis=-1).sum(axis=-1)
    return (chord + polygon) / 2.0


def outline_length(outline: Outline) -> float:
    """Estimated total arc length of an outline's contours, in the outline's own units."""
    contours = outline.to_numpy()
    return float(sum(gravesen_length(cubic_segments(c)).sum() for c in contours))


def split_plan(outline: Outline, target_points: int) -> SplitPlan:
    """Where :func:`subdivide` cuts ``outline`` to reach ``target_points``: per contour, per segment, piece starts.

    The plan alone decides the result, so it can cut another drawing of the same structure (the masters of
    a variable font) the same way (:func:`wai_font.fontio.varying.apply_split_plan`).
    """
    splits = target_points // 3 - outline.num_points // 3
    contours = outline.to_numpy()
    starts: list[list[list[float]]] = [[[0.0] for _ in range(k)] for k in outline.segments]
    # Heap of pieces keyed by (-length, contour, segment, start): the longest first, ties in outline order.
    heap: list[tuple[float, int, int, float, float, np.ndarray]] = []
    for c, contour in enumerate(contours):
        controls = cubic_segments(contour)
        for s, length in enumerate(gravesen_length(controls)):
            heap.append((-float(length), c, s, 0.0, 1.0, controls[s]))
    heapq.heapify(heap)
    for _ in range(splits):
        _, c, s, a, b, piece = heapq.heappop(heap)
        middle = (a + b) / 2.0
        left, right = _halves(piece)
        starts[c][s].append(middle)
        heapq.heappush(heap, (-float(gravesen_length(left)), c, s, a, middle, left))
        heapq.heappush(heap, (-float(gravesen_length(right)), c, s, middle, b, right))
    return tuple(tuple(tuple(sorted(segment)) for segment in contour) for contour in starts)


def _halves(controls: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """De Casteljau at t = 0.5: the two halves of a cubic, each ``(4, 2)``."""
    p01, p12, p23 = (controls[:-1] + controls[1:]) / 2.0
    p012, p123 = (p01 + p12) / 2.0, (p12 + p23) / 2.0
    mid = (p012 + p123) / 2.0
    return np.stack([controls[0], p01, p012, mid]), np.stack([mid, p123, p23, controls[3]])


def subdivide(outline: Outline, target_points: int) -> Outline:
    """Split the longest segments at t = 0.5 until the outline has ``3 * (target_points // 3)`` points.

    The curve is unchanged (each piece is an exact restriction of an original segment); an outline
    that already has that many points or more is returned as is. Differentiable in ``outline.points``.

    Shape:
        outline.points: ``(N, 2)``; returns an outline with ``max(N, 3 * (target_points // 3))`` points.
    """
    plan = split_plan(outline, target_points)
    if all(len(pieces) == 1 for contour in plan for pieces in contour):
        return outline
    index, weight = plan_matrix(outline.segments, plan)
    points = outline.points
    index_t = torch.as_tensor(index, device=points.device)
    weight_t = torch.as_tensor(weight, dtype=points.dtype, device=points.device)
    new_points = (weight_t[..., None] * points[index_t]).sum(dim=1)
    return Outline(points=new_points, segments=tuple(planned_structure(plan)))


def target_point_count(char: str | None, outline: Outline) -> int:
    """How many control points a glyph is optimised with.

    A Latin letter ``A``-``Z`` or ``a``-``z`` gets the paper's per-letter count (lowercase as its
    capital). Any other character, or ``None``, gets :data:`POINTS_PER_CANVAS_PIXEL` times the outline's
    length, as a multiple of 3 and never below the current count. The outline must be on the canvas
    (after :func:`~wai_font.geometry.frame.fit_frame`): lengths are measured in canvas pixels.
    """
    if char is not None and len(char) == 1 and char.isascii() and char.isalpha():
        return _LETTER_TARGETS[char.upper()]
    by_length = 3 * round(POINTS_PER_CANVAS_PIXEL * outline_length(outline) / 3)
    return max(by_length, outline.num_points)

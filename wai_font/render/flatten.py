"""Flattening: closed cubic contours become short straight chords, differentiably.

A cubic segment ``B(t) = (1-t)^3 P0 + 3t(1-t)^2 C1 + 3t^2(1-t) C2 + t^3 P3`` is replaced by ``n``
chords whose vertices sit at ``t_j = j / n``. The parameters are picked without gradient, but every
vertex is a combination of the four control points with constant weights, so gradients reach each
control point through those weights.

How many chords. On a parameter interval of length ``h`` a chord stays within ``h^2 / 8 * max|B''|`` of
the arc (the error bound of linear interpolation), and ``B''(t) = 6 [(1-t) D0 + t D1]`` with the second
differences ``D0 = P0 - 2 C1 + C2`` and ``D1 = C1 - 2 C2 + P3``. So with ``M = max(|D0|, |D1|)``::

    n = ceil(sqrt(0.75 * M / tolerance))

chords keep the polyline within ``tolerance`` pixels of the curve (still so once the vertices are
moved to cancel the area bias, see :func:`flatten_segments`). The count follows the bend,
not a fixed number: a long, gently curved stem needs a handful of chords, a tight bowl many, and a fixed
16 chords per cubic is measurably wrong on long segments. Splitting chords at pixel cells is the next
stage's job (:mod:`.coverage`).

How many chords for the gradient. The shape alone would let a straight segment be one chord however
long it is, but the *gradient* needs more. Moving control point ``k`` by ``delta`` moves the curve by
``b_k(t) delta`` (its Bernstein weight), and the rasterizer's gradient is the loss's sensitivity
integrated against that displacement along the boundary. The polyline moves its vertices by
``b_k(t_j) delta`` and interpolates linearly in between, so it carries the piecewise-linear
interpolant of ``b_k``, whose error is at most ``h^2 / 8 * max|b_k''| = 1.5 h^2`` (``max|b_k''| = 12``
for the two handles). One chord puts a handle's whole influence at the segment's two ends: on a
straight stem the handle's gradient along the normal came out about half the true value, and sliding
an end point along a line gave a false gradient at corners (relative gradient error 0.2 to 0.5 on real
glyphs). So every segment gets at least :func:`min_chords_for_weights` chords, the fewest whose error
bound is within ``WEIGHT_TOLERANCE`` (6 chords: gradient error 0.2 to 0.4 %, measured against finite
differences of exact coverage; docs/rasterizer.md).

Contour layout: a closed contour of ``k`` segments is a ``(3k, 2)`` tensor
``[p0, c1, c2, p1, c1, c2, p2, ..., c1, c2]`` whose last segment ends at ``p0``.
"""

from __future__ import annotations

import math

import torch
from torch import Tensor

FLATNESS_TOLERANCE_PX = 0.01
"""Largest distance, in pixels, between a chord and the cubic it replaces."""

WEIGHT_TOLERANCE = 0.05
"""Largest error of the chords' linear interpolation of a control point's Bernstein weight (see above)."""

MAX_CHORDS_PER_SEGMENT = 1024
"""Cap on the chords of one segment, so that a runaway control point cannot exhaust memory."""


def contour_segments(contour: Tensor) -> Tensor:
    """The cubic segments of one closed contour, each as its four control points.

    Shape:
        contour ``(3k, 2)`` -> ``(k, 4, 2)`` holding ``[P0, C1, C2, P3]`` per segment.
    """
    on_curve = contour[0::3]
    return torch.stack([on_curve, contour[1::3], contour[2::3], on_curve.roll(-1, dims=0)], dim=1)


def min_chords_for_weights(weight_tolerance: float) -> int:
    """Fewest uniform chords per cubic for which the bound ``1.5 h^2`` (``h = 1 / n``) on the error of
    linearly interpolating every Bernstein weight is at most ``weight_tolerance``: ``ceil(sqrt(1.5 / tol))``."""
    if not weight_tolerance > 0:
        raise ValueError(f"weight_tolerance must be positive, got {weight_tolerance}")
    return math.ceil(math.sqrt(1.5 / weight_tolerance))


def chord_counts(segments: Tensor, tolerance: float, min_chords: int, max_chords: int) -> Tensor:
    """Number of uniform-parameter chords per segment: within ``tolerance`` pixels of the curve, and at
    least ``min_chords`` so that gradients see how each control point's influence spreads along it.

    Computed without gradient: the count is a discrete choice, not part of the differentiable map.
    Non-finite control points get ``max_chords`` (their image is garbage either way, but bounded).

    Shape:
        segments ``(S, 4, 2)`` -> ``(S,)`` int64, each in ``[min(min_chords, max_chords), max_chords]``.
    """
    with torch.no_grad():
        p0, c1, c2, p3 = segments.unbind(dim=1)
        bend = torch.maximum((p0 - 2 * c1 + c2).norm(dim=-1), (c1 - 2 * c2 + p3).norm(dim=-1))
        counts = torch.ceil(torch.sqrt(0.75 * bend / tolerance))
        counts = torch.nan_to_num(counts, nan=max_chords, posinf=max_chords)
        return counts.clamp(max(1, min(min_chords, max_chords)), max_chords).to(torch.long)


def flatten_segments(segments: Tensor, counts: Tensor, following: Tensor) -> tuple[Tensor, Tensor, Tensor]:
    """Closed polylines for closed contours: segment ``s`` becomes ``counts[s]`` chords, the first and
    last of them split in three.

    ``following[s]`` is the segment after ``s`` in its contour (the first one after the last). Chord
    vertices sit at uniform parameters ``t_j = j / n`` (with ``n = counts[s]``), plus ``h/4`` and
    ``h/2`` and ``1 - h/2`` and ``1 - h/4`` (see below), moved towards the curve's bulge by
    ``-(h^2 / 12) B''(t_j)`` (``h = 1 / n``): an inscribed chord cuts off ``(2/3) * deviation * length``
    of area on every bend, and this shift makes each chord's mean offset from the arc zero (exactly,
    for a cubic, whose ``B''`` is linear), so areas come out unbiased at the same chord count.

    Joints (the on-curve points) are not moved: they are vertices exactly. A moved joint would stick
    out past the curve, and on-curve points are where fonts put a curve's extremes (and the frame puts
    a wide glyph's on whole pixels, x = 88 and 512): a joint moved off such a line cuts a sliver into
    the next pixel column, about ``sqrt(shift * radius)`` long where the curve only touches the line,
    and on Font Awesome's heart it put 10 % into that point's gradient. A moved corner would also
    move along one of its edges, so that sliding a handle along a straight segment changed the shape.
    The chord at a joint would then keep half the inscribed bias. So the first and the last uniform
    chord of each segment are split at a quarter and a half of their parameter length, and the new
    vertices are moved by 1/8 (at a quarter from the joint) and -1/3 (at a half) of the full shift:
    the first quarter chord is then unbiased, the next two keep -1/6 and +1/12 of a uniform chord's
    mean offset from the arc (-1/24 and +1/24 of its area bias), and each segment's area is
    unbiased. Moving the vertex next to the joint by 1.5 times its shift instead, with no split,
    leaves +-1/4 of the area bias on whole chords: on a ring of radius 5 px the largest pixel error
    was 3.3e-3 that way and is 1.1e-3 with the split, as with joints moved. The split costs 5 % more
    pieces on a framed capital, its time unchanged within noise (docs/rasterizer.md). A segment of one chord (only with fewer than
    :func:`min_chords_for_weights` allowed: its bend is under the flatness tolerance) stays one chord
    between its two joints. The weights act on the differences from ``P0``, so a joint is ``P0``
    itself and a segment parallel to an axis keeps that coordinate exactly.

    Shape:
        segments ``(S, 4, 2)``, counts ``(S,)``, following ``(S,)`` -> chord starts ``(N, 2)``, chord
        ends ``(N, 2)`` and the segment of each chord ``(N,)`` int64: ``counts[s] + 4`` chords for
        each segment of at least two.
    """
    device, dtype = segments.device, segments.dtype
    # Each segment's first and last of its n uniform chords are split at a quarter and a half of
    # their length (see the docstring): n + 4 chords; a one-chord segment stays one.
    refined = torch.where(counts >= 2, counts + 4, counts)
    num_chords = int(refined.sum())
    segment_of_chord = torch.repeat_interleave(
        torch.arange(len(counts), device=device), refined, output_size=num_chords
    )
    first_chord = torch.cumsum(refined, dim=0) - refined
    index = torch.arange(num_chords, device=device)
    rank = index - first_chord[segment_of_chord]
    count = refined[segment_of_chord]
    uniform = counts[segment_of_chord]
    n = uniform.to(dtype)
    # Vertex positions in quarters of a uniform chord: 0, 1, 2, 4, 8, ..., 4(n - 1), 4n - 2, 4n - 1.
    quarter = torch.where(rank <= 2, rank, 4 * (rank - 2))
    quarter = torch.where(rank == count - 2, 4 * uniform - 2, quarter)
    quarter = torch.where(rank == count - 1, 4 * uniform - 1, quarter)
    quarter = torch.where(uniform == 1, rank, quarter)
    t = quarter.to(dtype) / (4 * n)
    s = 1 - t
    # B''(t) = 6 [(1-t) D0 + t D1] in control-point weights, times h^2 / 12, times the vertex's share
    # (see the docstring): 0 at a joint, 1/8 at a quarter chord from it, -1/3 at a half, 1 elsewhere.
    end_distance = torch.minimum(rank, count - rank)
    share = torch.where(end_distance == 1, 0.125, torch.where(end_distance == 2, -1 / 3, 1.0))
    shift = (0.5 / (n * n)) * torch.where(rank == 0, 0.0, share)
    # Affine weights on the differences from P0: a joint is exactly P0 and a segment parallel to an
    # axis keeps its coordinate across it exactly, with no rounding of weights that sum to 1.
    weights = torch.stack(
        [
            3 * t * s * s - shift * (3 * t - 2),
            3 * t * t * s - shift * (1 - 3 * t),
            t * t * t - shift * t,
        ],
        dim=-1,
    )
    start = segments[:, 0]
    offsets = segments[:, 1:] - start[:, None]
    vertices = start[segment_of_chord] + torch.einsum("nk,nkd->nd", weights, offsets[segment_of_chord])

    # A chord ends where the next one starts; a segment's last chord at the following segment's first.
    last = rank == count - 1
    next_vertex = torch.where(last, first_chord[following][segment_of_chord], index + 1)
    return vertices, vertices[next_vertex], segment_of_chord

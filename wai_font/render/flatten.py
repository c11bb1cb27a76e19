"""Flattening: closed cubic contours become short straight chords, differentiably.

A cubic segment ``B(t) = (1-t)^3 P0 + 3t(1-t)^2 C1 + 3t^2(1-t) C2 + t^3 P3`` is replaced by ``n``
chords whose vertices sit at ``t_j = j / n``. The parameters are picked without gradient, but every
vertex is a combination of the four control points with constant weights, so gradients reach each
control point through those weights.

How many chords. On a parameter interval of length ``h`` a chord stays within ``h^2 / 8 * max|B''|`` of
the arc (the error bound of linear interpolation), and ``B''(t) = 6 [(1-t) D0 + t D1]`` with the second
differences ``D0 = P0 - 2 C1 + C2`` and ``D1 = C1 - 2 C2 + P3``. So with ``M = max(|D0|, |D1|)``::

    n = ceil(sqrt(0.75 * M / tolerance))

chords keep the polyline within ``tolerance`` pixels of the curve (and within 2/3 of it once the
vertices are moved to cancel the area bias, see :func:`flatten_segments`). The count follows the bend,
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
    """Closed polylines for closed contours: segment ``s`` becomes ``counts[s]`` chords.

    ``following[s]`` is the segment after ``s`` in its contour (the first one after the last). Chord
    vertices sit at uniform parameters ``t_j = j / n``, moved towards the curve's bulge by
    ``-(h^2 / 12) B''(t_j)`` (``h = 1 / n``): an inscribed chord cuts off ``(2/3) * deviation * length``
    of area on every bend, and this shift makes each chord's mean offset from the arc zero (exactly,
    for a cubic, whose ``B''`` is linear), so areas come out unbiased at the same chord count. Where two
    segments meet, the vertex takes the mean of both segments' shifts, so the polyline stays closed.

    Shape:
        segments ``(S, 4, 2)``, counts ``(S,)``, following ``(S,)`` -> chord starts ``(N, 2)``, chord
        ends ``(N, 2)`` and the segment of each chord ``(N,)`` int64, with ``N = counts.sum()``.
    """
    device, dtype = segments.device, segments.dtype
    num_chords = int(counts.sum())
    segment_of_chord = torch.repeat_interleave(
        torch.arange(len(counts), device=device), counts, output_size=num_chords
    )
    first_chord = torch.cumsum(counts, dim=0) - counts
    index = torch.arange(num_chords, device=device)
    rank = index - first_chord[segment_of_chord]
    n = counts[segment_of_chord].to(dtype)
    t = rank.to(dtype) / n
    s = 1 - t
    at_joint = rank == 0
    # B''(t) = 6 [(1-t) D0 + t D1] in control-point weights, times h^2 / 12; halved at joints.
    shift = (0.5 / (n * n)) * torch.where(at_joint, 0.5, 1.0)
    weights = torch.stack(
        [
            s * s * s - shift * s,
            3 * t * s * s - shift * (3 * t - 2),
            3 * t * t * s - shift * (1 - 3 * t),
            t * t * t - shift * t,
        ],
        dim=-1,
    )
    vertices = torch.einsum("nk,nkd->nd", weights, segments[segment_of_chord])

    # The other half of a joint's shift comes from the segment that ends there (its D1 = C1 - 2 C2 + P3).
    previous = torch.empty_like(following)
    previous[following] = torch.arange(len(following), device=device)
    before = segments[previous]
    h_before = 1 / counts[previous].to(dtype)
    joint_shift = -0.25 * (h_before * h_before)[:, None] * (before[:, 1] - 2 * before[:, 2] + before[:, 3])
    vertices = vertices + torch.where(at_joint[:, None], joint_shift[segment_of_chord], 0)

    # A chord ends where the next one starts; a segment's last chord at the following segment's first.
    last = rank == counts[segment_of_chord] - 1
    next_vertex = torch.where(last, first_chord[following][segment_of_chord], index + 1)
    return vertices, vertices[next_vertex], segment_of_chord

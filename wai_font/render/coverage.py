"""Exact box-filter coverage of a closed polygon, accumulated per pixel cell (as FreeType and font-rs do).

Pixel ``(i, j)`` covers ``[j, j+1) x [i, i+1)``, x to the right, y down. Think of the signed winding
number ``w(x, y)`` of the polygon; the box-filtered image is its integral over each pixel. Walking a
row from left to right, ``w`` changes only where an edge crosses, so the integral can be built from
the edges alone:

1. Split every chord where it crosses a grid line, so each *piece* lies inside one cell
   (:func:`cut_at_cells`).
2. A piece from ``(x0, y0)`` to ``(x1, y1)`` in cell ``(i, j)`` changes the winding of everything to
   its right by ``dy = y1 - y0`` over a height ``dy`` of the row. Within its own cell only the part
   right of the piece is affected: the trapezoid area ``dy * (j + 1 - (x0 + x1) / 2)``. So the piece adds
   that *area* at column ``j`` and the rest, ``dy - area``, at column ``j + 1``
   (:func:`accumulate_differences`).
3. A prefix sum along each row turns these differences into the integrated winding of every pixel
   (:func:`fill_rows`).

Every step is a sum of polynomials in the piece end points, which are themselves differentiable
functions of the chords: gradients are exact (``index_add``'s backward is a gather, ``cumsum``'s a
reversed ``cumsum``). Geometry off the canvas is handled exactly: pieces above, below or right of the
canvas are dropped; pieces left of ``x = 0`` keep their cover, since they change the winding of the
whole row, and are moved onto the line ``x = 0``.

Points on grid lines (the cell rule). The coverage is a piecewise polynomial of the vertices, and
autograd differentiates whichever piece of it the cutting picked; where a vertex lies exactly on a
grid line the choice must be one that a nearby shape really has, the same for every chord and every
pixel. The rule: a point belongs to the cell ``(floor(x), floor(y))``, as if the whole shape were
moved by an infinitesimal amount right and down. A chord is cut at exactly the grid lines between
its end points' cells (a chord that ends on a line reaches into the next cell with a piece of length
0), each piece's cell is counted from its chord's first cell and the cuts before it (never read back
from rounded coordinates), and a cut point lies exactly on its line. Then every pixel's integrated
winding, under any one coordinate's increase, stays the polynomial that autograd differentiates: the
gradient is the one-sided derivative of moving that coordinate right or down, for every coordinate
at once. Where the coverage is differentiable (a vertex on a line or on a pixel corner, a chord
through a corner) that is the derivative; where it is not (an edge lying along a grid line) it is
the valid derivative from the right or below. A point sliding along a straight edge changes no
piece's cell and gets exactly zero.

The fill rule maps the integrated winding ``a`` of a pixel to coverage (:func:`apply_fill_rule`).
``nonzero``: ``min(|a|, 1)``. ``evenodd``: the triangle wave ``|a - 2 round(a / 2)|`` (0 at even, 1
at odd integers). Both are exact wherever a pixel sees a single winding value besides 0, which is every
pixel of a normal glyph; where edges of overlapping contours share one pixel the pixel mixes
windings (say 0 and 2) and the formulas, which see only their average, are an approximation there.
Their derivative at the kinks follows the cell rule too (:func:`fill_rule_slope`): an empty pixel
that an edge on its border would enter under the increase takes the shape's sign, a full one passes
the gradient (it can only empty), so that a glyph's coverage is the linear function of its winding
that it is near any simple shape, instead of whichever side rounding picked.
"""

from __future__ import annotations

from typing import Literal, NamedTuple

import torch
from torch import Tensor

FillRule = Literal["nonzero", "evenodd"]
"""``nonzero``: inside where the winding number is not 0 (fonts); ``evenodd``: where it is odd."""


class Pieces(NamedTuple):
    """Chords cut at grid lines (:func:`cut_at_cells`); ``P`` pieces, each inside one cell.

    Shape:
        starts, ends ``(P, 2)``; chord ``(P,)`` int64 (the chord each came from); cells ``(P, 2)`` int64,
        the ``(column, row)`` of the cell each lies in, ``-1`` left of or above the canvas and ``width``
        or ``height`` right of or below it.
    """

    starts: Tensor
    ends: Tensor
    chord: Tensor
    cells: Tensor


def point_cells(points: Tensor, height: int, width: int) -> Tensor:
    """The cell ``(floor(x), floor(y))`` of each point, clamped to ``[-1, width] x [-1, height]``.

    A point on a grid line belongs to the cell right of or below it (the cell rule, module docstring).

    Shape:
        points ``(N, 2)`` -> ``(N, 2)`` int64.
    """
    with torch.no_grad():
        cells = torch.floor(torch.nan_to_num(points))
        column = cells[:, 0].clamp(-1, width)
        row = cells[:, 1].clamp(-1, height)
        return torch.stack([column, row], dim=1).to(torch.long)


def cut_at_cells(starts: Tensor, ends: Tensor, height: int, width: int) -> Pieces:
    """Cut chords at the grid lines ``x = 0..width`` and ``y = 0..height`` so each piece lies in one cell.

    A chord is cut at the lines between the cells of its end points (:func:`point_cells`), so a chord
    that ends or starts on a line has a piece of length 0 in the cell beyond it: ``m`` lines crossed
    make ``m + 1`` pieces. Lines are only cut where the result can matter: a chord wholly above or below
    the canvas is not cut at vertical lines and one wholly right of it not at horizontal lines (those
    pieces are dropped later anyway, and their cells are not meaningful). A cut point's coordinate
    across its line is the line itself; the other one is a differentiable function of the chord, so
    the cut points slide along the grid lines under a perturbation, as the true cell-clipped geometry
    does. Pieces start and end exactly at their chord's end points.

    Shape:
        starts, ends ``(C, 2)`` -> :class:`Pieces` with ``P = C + number of crossings``; the pieces of a
        chord are contiguous and ordered from its start to its end.
    """
    device, dtype = starts.device, starts.dtype
    num_chords = starts.shape[0]
    chord_ids = torch.arange(num_chords, device=device)
    with torch.no_grad():
        first_cell = point_cells(starts, height, width)
        last_cell = point_cells(ends, height, width)
        low = torch.minimum(first_cell, last_cell)
        high = torch.maximum(first_cell, last_cell)
        step = torch.sign(last_cell - first_cell)
        count_x, count_y = (high - low).unbind(dim=1)
        count_x = torch.where((high[:, 1] < 0) | (low[:, 1] >= height), 0, count_x)
        count_y = torch.where(low[:, 0] >= width, 0, count_y)
        count = count_x + count_y
        num_crossings = int(count.sum())
        chord_of_crossing = torch.repeat_interleave(chord_ids, count, output_size=num_crossings)
        first_crossing = torch.cumsum(count, 0) - count
        rank = torch.arange(num_crossings, device=device) - first_crossing[chord_of_crossing]
        crossing_count_x = count_x[chord_of_crossing]
        is_x = rank < crossing_count_x
        # The lines between the cells: low + 1 .. high on each axis.
        first_line = low[chord_of_crossing] + 1
        line = torch.where(is_x, first_line[:, 0] + rank, first_line[:, 1] + rank - crossing_count_x).to(dtype)
        across = torch.stack([is_x, ~is_x], dim=1)
        crossing_step = torch.where(across, step[chord_of_crossing], 0)
    axis = (~is_x).to(torch.long)[:, None]
    origin = starts[chord_of_crossing].gather(1, axis)[:, 0]
    span = (ends - starts)[chord_of_crossing].gather(1, axis)[:, 0]
    # The chord's end points lie in different cells on `axis`, so the span is never 0 here; and a
    # line at an end point gives exactly u = 0 or 1.
    u_cross = (line - origin) / span
    cut_points = torch.lerp(starts[chord_of_crossing], ends[chord_of_crossing], u_cross[:, None])
    cut_points = torch.where(across, line[:, None], cut_points)

    # One sort orders every chord's cuts: the key keeps chords apart (chord c owns [2c, 2c + 1]) and
    # sorts by parameter inside a chord; float64 keeps the parameter's resolution for any chord count.
    # Ties (a chord through a pixel corner) keep the x cut first; either order is a real nearby shape.
    with torch.no_grad():
        key = torch.cat([chord_ids, chord_of_crossing, chord_ids]).to(torch.float64) * 2
        zeros = torch.zeros(num_chords, device=device, dtype=torch.float64)
        key += torch.cat([zeros, u_cross.detach().to(torch.float64).clamp(0, 1), zeros + 1])
        order = torch.sort(key, stable=True).indices
        no_step = torch.zeros(num_chords, 2, device=device, dtype=torch.long)
        # Cells walked so far along the sorted points (cut points step one cell over their line).
        walked = torch.cat([no_step, crossing_step, no_step])[order].cumsum(0)
    points = torch.cat([starts, cut_points, ends])[order]

    pieces_per_chord = count + 1
    num_pieces = num_chords + num_crossings
    chord_of_piece = torch.repeat_interleave(chord_ids, pieces_per_chord, output_size=num_pieces)
    # Chord c's sorted points sit at [first + 2c, first + 2c + count + 1]: piece p starts at p + c.
    position = torch.arange(num_pieces, device=device) + chord_of_piece
    with torch.no_grad():
        chord_start = (first_crossing + 2 * chord_ids)[chord_of_piece]
        cells = first_cell[chord_of_piece] + walked[position] - walked[chord_start]
    return Pieces(points[position], points[position + 1], chord_of_piece, cells)


def split_at_cells(starts: Tensor, ends: Tensor, height: int, width: int) -> tuple[Tensor, Tensor, Tensor]:
    """:func:`cut_at_cells` without the cells: piece starts ``(P, 2)``, piece ends ``(P, 2)``, chord ``(P,)``.

    Pass the cells to :func:`accumulate_differences` where points may lie on grid lines.
    """
    pieces = cut_at_cells(starts, ends, height, width)
    return pieces.starts, pieces.ends, pieces.chord


def accumulate_differences(
    piece_starts: Tensor,
    piece_ends: Tensor,
    piece_image: Tensor,
    num_images: int,
    height: int,
    width: int,
    cells: Tensor | None = None,
) -> Tensor:
    """Per-row winding differences from pieces that each lie in one cell; their row prefix sum is the winding.

    ``cells`` are the pieces' cells from :func:`cut_at_cells`; without them each piece's cell is read
    from its midpoint, which is the same wherever no piece lies on a grid line (the gradient needs the
    counted cells there, see the module docstring). Column ``width`` is spill-over (the cover of pieces
    in the last column) and is never summed into a pixel. The sign follows the contour direction (a
    contour running down the left side of a shape, y down, gives positive winding); fill rules use its
    magnitude.

    Shape:
        piece_starts, piece_ends ``(P, 2)``, piece_image ``(P,)`` int64 in ``[0, num_images)``, cells
        ``(P, 2)`` int64 (column, row) -> ``(num_images, height, width + 1)``.
    """
    with torch.no_grad():
        if cells is None:
            cells = point_cells((piece_starts + piece_ends) / 2, height, width)
        column, row = cells.unbind(dim=1)
        on_canvas = (row >= 0) & (row < height) & (column < width)
        column = column.clamp(min=0)
        stride = width + 1
        index = torch.where(on_canvas, (piece_image * height + row) * stride + column, 0)
    left = column.to(piece_starts.dtype)
    x0 = piece_starts[:, 0].clamp(min=0) - left
    x1 = piece_ends[:, 0].clamp(min=0) - left
    cover = torch.where(on_canvas, piece_ends[:, 1] - piece_starts[:, 1], 0)
    area = cover * (1 - (x0 + x1) / 2)
    buffer = torch.zeros(num_images * height * stride, device=piece_starts.device, dtype=piece_starts.dtype)
    buffer = buffer.index_add(0, torch.cat([index, index + 1]), torch.cat([area, cover - area]))
    return buffer.view(num_images, height, stride)


def winding_tolerance(dtype: torch.dtype) -> float:
    """How far rounding can move an integrated winding off a whole number: ``4 sqrt(eps)`` of ``dtype``
    (1.4e-3 in float32, 6e-8 in float64), far above the rounding of a row's prefix sum."""
    return 4 * torch.finfo(dtype).eps ** 0.5


def fill_rule_slope(winding: Tensor, fill_rule: FillRule) -> Tensor:
    """``d coverage / d winding`` of :func:`apply_fill_rule`, with the cell rule's choice at its kinks.

    Away from whole windings it is the plain derivative. At a whole winding (to within
    :func:`winding_tolerance`) it is the slope towards the next smaller magnitude, and at 0 the slope
    towards the sign of the shape (the sign of its strongest winding, per image over the last two
    dimensions): under the cell rule a pixel at winding 0 that an edge touches is entered by that
    edge, with the shape's sign, and a full one (winding 1) is left. For a glyph, whose winding is
    0 or 1 everywhere, the coverage is then the same linear function of the winding on either side
    of every kink, as it is for every nearby glyph.

    Shape:
        winding ``(...)`` -> ``(...)``.
    """
    if fill_rule not in ("nonzero", "evenodd"):
        raise ValueError(f"fill_rule must be 'nonzero' or 'evenodd', got {fill_rule!r}")
    tolerance = winding_tolerance(winding.dtype)
    with torch.no_grad():
        per_image = winding.ndim >= 2
        images = winding.reshape(-1, winding.shape[-2] * winding.shape[-1]) if per_image else winding.reshape(1, -1)
        low, high = images.amin(dim=1), images.amax(dim=1)  # (aminmax over a dim is 20x slower on CPU)
        # Nudging every winding towards the shape's sign gives the 0s (to rounding) that sign.
        nudge = torch.where(high >= -low, tolerance, -tolerance).to(winding.dtype)
        nudge = nudge.view(winding.shape[:-2] + (1, 1)) if per_image else nudge.view(())
        slope = torch.add(winding, nudge).sign_()
        if fill_rule == "nonzero":
            # (Comparisons cost more than the arithmetic: only shapes that overlap themselves need them.)
            if bool((torch.maximum(high, -low) > 1 + tolerance).any()):
                slope.masked_fill_(winding.abs() > 1 + tolerance, 0)
            return slope
        # The unit interval below the magnitude (the one above it at 0): its slope is +-1.
        interval = (torch.ceil(winding.abs() - tolerance) - 1).clamp(min=0)
        return slope.mul_(1 - 2 * torch.remainder(interval, 2))


def _coverage_values(winding: Tensor, fill_rule: FillRule) -> Tensor:
    magnitude = winding.abs()
    match fill_rule:
        case "nonzero":
            return magnitude.clamp(max=1)
        case "evenodd":
            return (magnitude - 2 * torch.round(magnitude / 2)).abs()
        case _:
            raise ValueError(f"fill_rule must be 'nonzero' or 'evenodd', got {fill_rule!r}")


class _FillRule(torch.autograd.Function):
    """The fill rule with :func:`fill_rule_slope` as its derivative (both directions of autograd)."""

    @staticmethod
    def forward(winding: Tensor, fill_rule: FillRule) -> Tensor:
        return _coverage_values(winding, fill_rule)

    @staticmethod
    def setup_context(ctx, inputs, output) -> None:
        winding, fill_rule = inputs
        ctx.save_for_backward(winding)
        ctx.save_for_forward(winding)
        ctx.fill_rule = fill_rule

    @staticmethod
    def backward(ctx, grad: Tensor) -> tuple[Tensor, None]:
        (winding,) = ctx.saved_tensors
        return grad * fill_rule_slope(winding, ctx.fill_rule), None

    @staticmethod
    def jvp(ctx, tangent: Tensor, _) -> Tensor:
        (winding,) = ctx.saved_tensors
        return tangent * fill_rule_slope(winding, ctx.fill_rule)


def apply_fill_rule(winding: Tensor, fill_rule: FillRule) -> Tensor:
    """Coverage in ``[0, 1]`` from integrated winding (see the module docstring for the approximation).

    Its gradient at the kinks (whole windings) is :func:`fill_rule_slope`.

    Shape:
        winding ``(...)`` -> ``(...)``.
    """
    if fill_rule not in ("nonzero", "evenodd"):
        raise ValueError(f"fill_rule must be 'nonzero' or 'evenodd', got {fill_rule!r}")
    return _FillRule.apply(winding, fill_rule)


class _FillRows(torch.autograd.Function):
    """Prefix sum along rows, drop the spill-over column, fill rule: one node, so that its backward is
    the fill rule's slope and a reverse prefix sum (``total - cumsum + x``), without flipping the
    buffer twice and padding the sliced gradient as the three separate nodes would."""

    @staticmethod
    def forward(ctx, differences: Tensor, fill_rule: FillRule) -> Tensor:
        winding = differences.cumsum(dim=-1)
        ctx.save_for_backward(winding)
        ctx.save_for_forward(winding)
        ctx.fill_rule = fill_rule
        return _coverage_values(winding[..., :-1], fill_rule)

    @staticmethod
    def backward(ctx, grad: Tensor) -> tuple[Tensor, None]:
        # The spill-over column has no coverage, so its gradient is 0 and its slope does not matter;
        # taking the slope of the whole (contiguous) buffer is faster than of its strided part.
        (winding,) = ctx.saved_tensors
        padded = torch.nn.functional.pad(grad, (0, 1)).mul_(fill_rule_slope(winding, ctx.fill_rule))
        reverse = padded.cumsum(dim=-1)
        torch.sub(padded.sum(dim=-1, keepdim=True), reverse, out=reverse)
        return reverse.add_(padded), None

    @staticmethod
    def jvp(ctx, tangent: Tensor, _) -> Tensor:
        (winding,) = ctx.saved_tensors
        return (tangent.cumsum(dim=-1) * fill_rule_slope(winding, ctx.fill_rule))[..., :-1]


def fill_rows(differences: Tensor, fill_rule: FillRule) -> Tensor:
    """Coverage from per-row winding differences: prefix sum along rows, then the fill rule.

    Its gradient at the fill rule's kinks is :func:`fill_rule_slope`.

    Shape:
        differences ``(B, H, W + 1)`` -> ``(B, H, W)``.
    """
    if fill_rule not in ("nonzero", "evenodd"):
        raise ValueError(f"fill_rule must be 'nonzero' or 'evenodd', got {fill_rule!r}")
    return _FillRows.apply(differences, fill_rule)

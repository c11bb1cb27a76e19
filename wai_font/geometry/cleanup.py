"""Outline cleanup before writing: on-curve points at extrema, no degenerate segments, whole straight lines.

Type designers expect two things of every outline they open (and font validators such as fontforge's
``validate`` and fontbakery's outline checks flag the rest):

* **Points at extrema.** Wherever the curve reaches its leftmost, rightmost, highest or lowest point
  locally, an on-curve point sits there, so the handles there are horizontal or vertical. Hinting,
  bounding boxes and later editing all rely on it. The optimiser moves control points freely, so the
  extrema of a warped bowl drift into the middle of its segments. :func:`split_at_extrema` puts them
  back by splitting each cubic where its derivative changes sign, with exact de Casteljau
  subdivision: the curve itself does not move at all, only points are added. An extremum within a
  sliver of an existing point is not split; :func:`level_extremum_handles` turns the handle there
  exactly level instead (a move of a unit or two), or quadratic conversion and rounding keep a hair
  of bulge past the point that FontForge's validation flags as a missing extremum.
* **No degenerate segments.** Adam can pull the four points of a segment onto one spot, and an SVG
  editor can leave a zero-length closing segment. Such a segment draws nothing but shows up as a
  stacked point, trips ``outline_short_segments`` and breaks tangent continuity at the join.
  :func:`drop_degenerate_segments` removes them, and contours that collapsed to nothing.

* **One line per straight run.** Subdivision cuts a stem into several collinear pieces so the
  optimiser has points to move; where the stem stayed straight, those joints are collinear points,
  which fontbakery's ``outline_colinear_vectors`` flags and a designer deletes by hand.
  :func:`merge_collinear_lines` joins such runs back into one line.

All work on font-unit ``(3k, 2)`` closed contours (see :mod:`wai_font.geometry.outline`), in float64,
and are idempotent. :func:`clean_outline` runs them in the right order (drop, merge, split) on the
final outline, just before it is written; the optimiser itself never sees the change.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import shapely

from wai_font.fontio.segments import LINE_TOLERANCE, cubic_segments, flatten_contour, is_line
from wai_font.geometry.contours import contour_signed_area

_FLAT_AXIS = 1e-9
"""Control points spanning less than this on an axis (font units) make the segment flat on it: a
horizontal or vertical line has no extremum to add, and its derivative's roots are pure noise."""
_END_PARAM = 1e-6
"""Roots nearer an end than this are that end, found again with rounding error: never split there."""
_PASSES = 8
"""Passes of collapsed-segment removal at most; each removes at least every other collapsed segment of
a run, so real outlines settle in two and only a run of 2**8 specks could need more."""
_MAX_EXTREMA = 4
"""A cubic has at most two extrema per axis, so no segment needs more than this many rounds of splits."""
SNAP_DEGREES = 10.0
"""A handle within this angle of horizontal (vertical) is turned level at an extremum beside it."""
SNAP_MAX_MOVE = 4.0
"""...when that moves the handle by at most this many font units."""


def _split_cubic(controls: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    """De Casteljau split of one cubic at ``t``: the two halves trace exactly the original curve.

    Shape:
        controls: ``(4, 2)``; returns two ``(4, 2)``.
    """
    p01, p12, p23 = (controls[i] + t * (controls[i + 1] - controls[i]) for i in range(3))
    p012, p123 = p01 + t * (p12 - p01), p12 + t * (p23 - p12)
    middle = p012 + t * (p123 - p012)
    return np.stack([controls[0], p01, p012, middle]), np.stack([middle, p123, p23, controls[3]])


def _extremum_roots(controls: np.ndarray) -> list[tuple[float, int]]:
    """``(t, axis)`` for every parameter where x or y reaches a local extremum (any ``t``, unsorted).

    ``B'(t) / 3 = a t^2 + b t + c`` per axis; an extremum is a root where the sign changes, so a
    double root (the curve only pauses, as at an inflection along a horizontal tangent) is skipped, and
    so is an axis the segment is flat on.

    Shape:
        controls: ``(4, 2)``.
    """
    d0, d1, d2 = controls[1] - controls[0], controls[2] - controls[1], controls[3] - controls[2]
    a, b, c = d0 - 2.0 * d1 + d2, 2.0 * (d1 - d0), d0
    span = controls.max(axis=0) - controls.min(axis=0)
    roots: list[tuple[float, int]] = []
    for axis in range(2):
        if span[axis] < _FLAT_AXIS:
            continue
        scale = max(abs(a[axis]), abs(b[axis]), abs(c[axis]))
        qa, qb, qc = a[axis] / scale, b[axis] / scale, c[axis] / scale
        if abs(qa) < 1e-12:
            if abs(qb) > 1e-12:
                roots.append((float(-qc / qb), axis))
            continue
        discriminant = qb * qb - 4.0 * qa * qc
        if discriminant <= 1e-12:
            continue
        root = np.sqrt(discriminant)
        roots += [(float((-qb + root) / (2.0 * qa)), axis), (float((-qb - root) / (2.0 * qa)), axis)]
    return roots


def _extremum_params(controls: np.ndarray, min_fraction: float) -> list[float]:
    """Parameters in ``(min_fraction, 1 - min_fraction)`` where x or y reaches a local extremum
    (:func:`_extremum_roots`), and those nearer an end that leveling cannot take (see below).

    Roots closer than ``min_fraction`` to one already kept are merged into it: the on-curve point
    lands within a sliver of both extrema, which beats a sliver segment between them.

    Shape:
        controls: ``(4, 2)``.
    """
    roots = _extremum_roots(controls)
    kept: list[float] = []
    margin = max(min_fraction, _END_PARAM)

    def wanted(t: float, axis: int) -> bool:
        # Near an end, a root is split only where leveling the handle there would move it too far.
        if t <= margin:
            return t > _END_PARAM and not _levelable(controls[0], controls[1], axis)
        if t >= 1.0 - margin:
            return t < 1.0 - _END_PARAM and not _levelable(controls[3], controls[2], axis)
        return True

    for t in sorted(r for r, axis in roots if wanted(r, axis)):
        if not kept or t - kept[-1] >= min_fraction:
            kept.append(t)
    return kept


def _levelable(point: np.ndarray, handle: np.ndarray, axis: int) -> bool:
    """Whether turning ``handle`` level on ``axis`` (its coordinate set to ``point``'s) is a small move:
    within :data:`SNAP_DEGREES` of level and at most :data:`SNAP_MAX_MOVE` units."""
    across, along = abs(float(handle[axis] - point[axis])), abs(float(handle[1 - axis] - point[1 - axis]))
    return across <= SNAP_MAX_MOVE and across <= math.tan(math.radians(SNAP_DEGREES)) * along


def _split_segment(controls: np.ndarray, params: Sequence[float]) -> list[np.ndarray]:
    """One cubic split at increasing ``params`` (of the original curve) into ``len(params) + 1`` cubics."""
    pieces = []
    rest, done = controls, 0.0
    for t in params:
        head, rest = _split_cubic(rest, (t - done) / (1.0 - done))
        pieces.append(head)
        done = t
    return pieces + [rest]


def _split_until_monotone(controls: np.ndarray, min_fraction: float, rounds: int = _MAX_EXTREMA) -> list[np.ndarray]:
    """Split a cubic at its extrema, then its pieces at theirs, until none is left to split.

    A root skipped for being near an end of the whole segment can lie farther than ``min_fraction``
    from the ends of a shorter piece; splitting to this fixed point is what makes
    :func:`split_at_extrema` give the same contour when run again.

    Shape:
        controls: ``(4, 2)``; returns a list of ``(4, 2)``.
    """
    # A segment the writers draw as a line (fontio.segments.is_line) stays whole: splitting it at the
    # wobble of a nearly straight stem would only leave collinear points on it.
    params = [] if is_line(*controls) else _extremum_params(controls, min_fraction)
    if not params or rounds == 0:
        return [controls]
    return [
        piece
        for part in _split_segment(controls, params)
        for piece in _split_until_monotone(part, min_fraction, rounds - 1)
    ]


def split_at_extrema(contours: Sequence[np.ndarray], *, min_fraction: float = 0.05) -> list[np.ndarray]:
    """Contours with an on-curve point added at every interior x and y extremum of every segment.

    Each cubic is split exactly (de Casteljau) at the roots of its derivative, per axis, that lie in
    ``(min_fraction, 1 - min_fraction)``. A root nearer an end is left for
    :func:`level_extremum_handles` when the handle there is within a small move of level (the existing
    on-curve point is already at the extremum to within a fraction of the segment, and splitting
    there would leave a sliver segment of a unit or less, which designers and fontbakery like less);
    where leveling would move the handle further, it is split too. A segment within :data:`wai_font.fontio.segments.LINE_TOLERANCE` of its
    chord is written as a line, so it stays one segment whatever its wobble.

    Args:
        contours: closed cubic contours in any frame.
        min_fraction: how close (in the segment's parameter) to an end a root may be and still be skipped.

    Shape:
        each contour: ``(3k, 2)``; returns contours ``(3k', 2)`` with ``k' >= k``, same start point.
    """
    if not 0.0 <= min_fraction < 0.5:
        raise ValueError(f"min_fraction must be in [0, 0.5), got {min_fraction}")
    result = []
    for contour in contours:
        contour = np.asarray(contour, dtype=np.float64)
        rows = []
        for controls in cubic_segments(contour):
            for piece in _split_until_monotone(controls, min_fraction):
                rows.append(piece[:3])
        result.append(np.concatenate(rows, axis=0) if rows else contour.copy())
    return result


def level_extremum_handles(contours: Sequence[np.ndarray], *, min_fraction: float = 0.05) -> list[np.ndarray]:
    """Contours whose handles are turned exactly level where an extremum sits within ``min_fraction``
    of an on-curve point (see :func:`_level_handles`); run after :func:`split_at_extrema`.

    Shape:
        each contour: ``(3k, 2)``; returns contours of the same shapes.
    """
    return [_level_handles(np.asarray(c, dtype=np.float64), min_fraction) if len(c) else np.asarray(c).copy()
            for c in contours]


def _level_handles(contour: np.ndarray, min_fraction: float) -> np.ndarray:
    """Handles turned exactly level where an extremum sits within ``min_fraction`` of an on-curve point.

    :func:`split_at_extrema` leaves such an extremum unsplit, but the curve still bulges past the
    point by a hair, and quadratic conversion and rounding keep that bulge: FontForge's validation
    flags the glyph for missing extrema. Turning the handle on that side level (its coordinate on the
    extremum's axis set to the point's) puts the extremum exactly on the point; the other handle of a
    smooth point turns with it, so the point stays smooth. Only a handle within :data:`SNAP_DEGREES`
    of level that moves by at most :data:`SNAP_MAX_MOVE` units is turned; lines are left alone.

    Shape:
        contour: ``(3k, 2)``; returns a new ``(3k, 2)``.
    """
    points = contour.copy()
    count = len(points)
    for segment_index, controls in enumerate(cubic_segments(contour)):
        if is_line(*controls):
            continue
        start = 3 * segment_index
        for axis in range(2):
            for at_start in (True, False):
                if not _extremum_near_end(controls, axis, at_start, min_fraction):
                    continue
                point = start if at_start else (start + 3) % count
                handle = start + 1 if at_start else start + 2
                other = (point - 1) % count if at_start else (point + 1) % count
                offset = points[handle] - points[point]
                if offset[axis] == 0.0 or not _levelable(points[point], points[handle], axis):
                    continue
                other_offset = points[other] - points[point]
                smooth = float(np.cross(offset, other_offset)) ** 2 <= (
                    math.sin(math.radians(SNAP_DEGREES)) ** 2 * float(offset @ offset) * float(other_offset @ other_offset))
                points[handle, axis] = points[point, axis]
                if smooth and float(offset @ other_offset) < 0 and abs(other_offset[axis]) <= SNAP_MAX_MOVE:
                    points[other, axis] = points[point, axis]
    return points


def _extremum_near_end(controls: np.ndarray, axis: int, at_start: bool, min_fraction: float) -> bool:
    """Whether the cubic's coordinate on ``axis`` turns within ``min_fraction`` of the chosen end."""
    window = (lambda t: 0.0 < t <= min_fraction) if at_start else (lambda t: 1.0 - min_fraction <= t < 1.0)
    return any(window(t) for t, root_axis in _extremum_roots(controls) if root_axis == axis)


def _collapsed(controls: np.ndarray, tolerance: float) -> np.ndarray:
    """Per segment, whether all four points lie within ``tolerance`` of each other.

    Shape:
        controls: ``(k, 4, 2)``; returns ``(k,)`` bool.
    """
    spread = np.linalg.norm(controls[:, :, None, :] - controls[:, None, :, :], axis=-1).max(axis=(1, 2))
    return spread <= tolerance


def _without_collapsed(contour: np.ndarray, tolerance: float) -> np.ndarray:
    """One contour with collapsed segments removed, each removal handing its end to its predecessor.

    One pass around the contour, from a segment that is not collapsed, keeps a stack of the segments
    kept so far, each with its *anchor*: where its end was when it was kept. A collapsed segment is
    removed only if that moves the end of the segment before it no farther than ``tolerance`` from its
    anchor, so removals never add up to a drift: a curve sampled finer than ``tolerance`` loses every
    other point instead of collapsing into one long segment. A removal can make its predecessor
    collapsed in turn, which is then removed on the same terms. Each segment is pushed and popped at
    most once: the cost is linear in the segment count.

    Shape:
        contour: ``(3k, 2)``; returns ``(3k', 2)`` with ``k' <= k``, the kept segments in their order.
    """
    triples = contour.reshape(-1, 3, 2)
    count = len(triples)
    original = _collapsed(cubic_segments(contour), tolerance)
    if not original.any():
        return contour

    def collapsed(index: int, end: np.ndarray) -> bool:
        points = [*triples[index].tolist(), end.tolist()]
        return all(math.dist(a, b) <= tolerance for n, a in enumerate(points) for b in points[n + 1:])

    first = int(np.argmin(original))  # the first segment that is not collapsed (0 when all are)
    kept: list[tuple[int, np.ndarray]] = [(first, triples[(first + 1) % count][0])]
    for step in range(1, count):
        index = (first + step) % count
        end = triples[(index + 1) % count][0]
        if not (original[index] and math.dist(end, kept[-1][1]) <= tolerance):
            kept.append((index, end))
            continue
        # Removed: the top of the stack now ends at `end`, which may collapse it as well.
        while len(kept) > 1 and collapsed(kept[-1][0], end) and math.dist(end, kept[-2][1]) <= tolerance:
            kept.pop()
    return triples[sorted(index for index, _ in kept)].reshape(-1, 2)


def _has_ink(contour: np.ndarray, tolerance: float) -> bool:
    """Whether a contour fills more than a strip ``tolerance`` wide along its longer side.

    The signed area decides almost every contour at once. A self-intersecting one (a bow-tie, a
    figure eight) has lobes of opposite sign that cancel, yet each lobe is ink under the nonzero
    rule, so a contour that fails the quick test is measured again lobe by lobe (shapely's
    ``make_valid`` splits it at its crossings).
    """
    extent = float((contour.max(axis=0) - contour.min(axis=0)).max())
    if abs(contour_signed_area(contour)) > tolerance * extent:
        return True
    lobes = shapely.make_valid(shapely.Polygon(flatten_contour(contour)))
    return float(lobes.area) > tolerance * extent


def drop_degenerate_segments(contours: Sequence[np.ndarray], *, tolerance: float = 0.5) -> list[np.ndarray]:
    """Contours without segments that collapsed to a point, and without contours that collapsed entirely.

    A segment is degenerate when all four of its points lie within ``tolerance`` of each other. It is
    removed and the previous segment ends where it ended instead, as long as that moves the previous
    segment's end at most ``tolerance`` from where it was (a chain of removals never drifts further).
    A removal that collapses the previous segment removes it too, on the same terms; the work is
    linear in the number of segments. A contour
    is dropped when fewer than two segments are left or the ink it fills (each lobe of a
    self-intersecting contour counted) is below a strip ``tolerance`` wide along its longer side.

    Args:
        contours: closed cubic contours, in font units (``tolerance`` is in the same units).
        tolerance: the largest distance between the points of a segment that still counts as one spot.

    Shape:
        each contour: ``(3k, 2)``; returns the surviving contours, each ``(3k', 2)`` with ``k' <= k``.
    """
    if tolerance < 0.0:
        raise ValueError(f"tolerance must be >= 0, got {tolerance}")
    result = []
    for contour in contours:
        contour = np.asarray(contour, dtype=np.float64)
        # A segment kept in one pass (its removal would have drifted the joint) may go in the next, with
        # its neighbour's end as the new anchor; passes stop when nothing changes, at most _PASSES.
        for _ in range(_PASSES):
            if len(contour) < 3:
                break
            before, contour = len(contour), _without_collapsed(contour, tolerance)
            if len(contour) == before:
                break
        if len(contour) < 6 or not _has_ink(contour, tolerance):
            continue
        result.append(contour)
    return result


def _lines(p0: np.ndarray, c1: np.ndarray, c2: np.ndarray, p1: np.ndarray, tolerance: float) -> np.ndarray:
    """:func:`wai_font.fontio.segments.is_line` for many cubics at once, with the same arithmetic.

    Shape:
        each argument: ``(n, 2)``; returns ``(n,)`` bool.
    """
    chord = p1 - p0
    length = np.hypot(chord[:, 0], chord[:, 1])
    ok = np.ones(len(p0), dtype=bool)
    point = length == 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        for handle in (c1, c2):
            offset = handle - p0
            along = (offset[:, 0] * chord[:, 0] + offset[:, 1] * chord[:, 1]) / length
            across = np.abs(chord[:, 0] * offset[:, 1] - chord[:, 1] * offset[:, 0]) / length
            on_chord = (along >= -tolerance) & (along <= length + tolerance) & (across <= tolerance)
            ok &= np.where(point, np.hypot(offset[:, 0], offset[:, 1]) <= tolerance, on_chord)
    return ok


class _Sleeve:
    """The directions a straight run from ``start`` may still take so every joint stays within tolerance.

    A joint at distance ``d > tolerance`` from the start lies within ``tolerance`` of the chord exactly
    when the chord's direction is within ``asin(tolerance / d)`` of the joint's own direction; the run
    keeps the intersection of those angular intervals (measured from the first such joint, so they
    never wrap), one joint at a time. That is what makes merging a run linear in its length instead of
    re-testing every joint against every new chord. A joint must also project onto the chord; the
    sleeve asks that no joint be farther from the start than the end plus ``tolerance``, which is that
    test or slightly stricter, so a run is never merged where the joint-by-joint test would refuse it.
    """

    def __init__(self, start: np.ndarray, tolerance: float) -> None:
        self.start, self.tolerance = start, tolerance
        self.reference: np.ndarray | None = None
        self.low, self.high, self.farthest = -math.pi, math.pi, 0.0

    @staticmethod
    def _angle(reference: np.ndarray, vector: np.ndarray) -> float:
        """Signed angle from ``reference`` to ``vector``, in ``(-pi, pi]``."""
        return math.atan2(reference[0] * vector[1] - reference[1] * vector[0],
                          reference[0] * vector[0] + reference[1] * vector[1])

    def admits(self, joint: np.ndarray, end: np.ndarray) -> bool:
        """Whether the run may extend to ``end`` with ``joint`` (its previous end) inside it; if so, keep it."""
        offset = joint - self.start
        distance = math.hypot(offset[0], offset[1])
        low, high, reference = self.low, self.high, self.reference
        if distance > self.tolerance:
            if reference is None:
                reference = offset
            centre = self._angle(reference, offset)
            half = math.asin(self.tolerance / distance)
            low, high = max(low, centre - half), min(high, centre + half)
        farthest = max(self.farthest, distance)
        chord = end - self.start
        length = math.hypot(chord[0], chord[1])
        if low > high or farthest > length + self.tolerance:
            return False
        if reference is not None and not low <= self._angle(reference, chord) <= high:
            return False
        self.low, self.high, self.reference, self.farthest = low, high, reference, farthest
        return True


def merge_collinear_lines(contours: Sequence[np.ndarray], *, tolerance: float = LINE_TOLERANCE) -> list[np.ndarray]:
    """Contours whose runs of consecutive collinear line segments are each one line segment.

    A run is kept together while every segment in it is a line (:func:`wai_font.fontio.segments.is_line`)
    and every joint inside it lies within ``tolerance`` of the straight line from the run's start to
    its end, so merging moves no ink by more than ``tolerance``. The merged line has its handles at
    1/3 and 2/3, as a line read from a font does. A contour whose start point is inside a run starts
    at the run's start instead; every other on-curve point keeps its place. The work is linear in the
    number of segments (see :class:`_Sleeve`).

    Shape:
        each contour: ``(3k, 2)``; returns contours ``(3k', 2)`` with ``k' <= k``.
    """
    result = []
    for contour in contours:
        contour = np.asarray(contour, dtype=np.float64)
        count = len(contour) // 3
        controls = cubic_segments(contour)
        lines = _lines(*np.moveaxis(controls, 1, 0), tolerance)
        before = np.roll(controls, 1, axis=0)
        # A joint stays (a corner or a curve) unless both its segments are lines along one chord.
        through = lines & np.roll(lines, 1) & _lines(before[:, 0], controls[:, 0], controls[:, 0], controls[:, 3], tolerance)
        keep = np.flatnonzero(~through)
        if count < 3 or not keep.size or through.sum() == 0:
            result.append(contour.copy())
            continue
        # Start at a joint that stays, so no run wraps around the start.
        order = np.roll(np.arange(count), -int(keep[0]))
        ordered, ordered_lines = controls[order], lines[order]
        rows, i = [], 0
        while i < count:
            j = i
            if ordered_lines[i]:
                sleeve = _Sleeve(ordered[i][0], tolerance)
                while j + 1 < count and ordered_lines[j + 1] and sleeve.admits(ordered[j][3], ordered[j + 1][3]):
                    j += 1
            start, end = ordered[i][0], ordered[j][3]
            if j == i:
                rows.append(ordered[i][:3])
            else:
                rows.append(np.stack([start, start + (end - start) / 3.0, start + 2.0 * (end - start) / 3.0]))
            i = j + 1
        result.append(np.concatenate(rows, axis=0))
    return result


def clean_outline(contours: Sequence[np.ndarray]) -> list[np.ndarray]:
    """Everything designers expect of a written outline: drop collapsed segments, merge straight runs,
    then add on-curve points at extrema and level the handles beside the extrema left unsplit (that
    order: merging first keeps lines whole, splitting last never touches lines).

    Shape:
        each contour: ``(3k, 2)`` in font units; returns the cleaned contours.
    """
    return level_extremum_handles(split_at_extrema(merge_collinear_lines(drop_degenerate_segments(contours))))

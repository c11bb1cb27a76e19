"""An on-curve point at every extremum that quadratic conversion and rounding leave inside a spline.

The cleanup (:mod:`wai_font.geometry.cleanup`) gives every cubic an on-curve point at each of its
extrema, but a cubic can be monotone and still pause: where its x (or y) barely moves for a stretch
(an inflection along a near-vertical stem, as an optimised ``r`` has), the quadratics cu2qu fits
within its tolerance overshoot by a fraction of a unit, and rounding the off-curve points to integers
can do the same anywhere. Each such quadratic then has a local extremum with no point, which
FontForge's validation flags (0x20, "missing points at extrema") on a spline longer than 1/32 of
the em, though the base glyph passes.

:class:`ExtremaQuadraticPen` sits between ``Cu2QuPen`` and ``TTGlyphPen``. It checks every quadratic
of a run as the glyph will store it: off-curve points rounded to integers, implied on-curve points at
their midpoints. A run whose quadratics all stay within their ends' range on both axes passes through
untouched. Otherwise the run is written as single quadratics with explicit, rounded on-curve points,
and each quadratic still overshooting has its control point moved onto its ends' range where that is
a unit or less, or is split exactly (de Casteljau) at its extremum, the halves' handles there set
level with the new point, so they stay so once rounded.
"""

from __future__ import annotations

from fontTools.pens.filterPen import FilterPen

Point = tuple[float, float]

CLAMP_UNITS = 1.0
"""A control point at most this far (font units) past its ends' range is moved onto it instead of
splitting the quadratic: the curve moves by half as much, and no sliver segment is added."""
_MAX_PASSES = 4
"""Rounds of splitting per run at most: a quadratic has one extremum per axis, and each split and its
rounding settle in two."""


def _rounded(point: Point) -> Point:
    return (float(round(point[0])), float(round(point[1])))


def _overshoot_axis(start: Point, control: Point, end: Point) -> int | None:
    """The axis on which the quadratic reaches a local extremum strictly between its ends, if any."""
    for axis in (0, 1):
        low, high = min(start[axis], end[axis]), max(start[axis], end[axis])
        if control[axis] < low or control[axis] > high:
            return axis
    return None


def _clamped(start: Point, control: Point, end: Point, axis: int) -> tuple[Point, Point]:
    """The quadratic with its control point moved onto its ends' range on ``axis`` (the curve moves by
    at most half that)."""
    low, high = min(start[axis], end[axis]), max(start[axis], end[axis])
    value = min(max(control[axis], low), high)
    return ((value, control[1]) if axis == 0 else (control[0], value)), end


def _without_extremum(start: Point, control: Point, end: Point, axis: int) -> list[tuple[Point, Point]]:
    """The quadratic with no extremum inside on ``axis``: its control clamped to its ends' range where
    that moves it by at most :data:`CLAMP_UNITS`, else split in two at the extremum (clamped after all
    where the new point would round onto an end)."""
    low, high = min(start[axis], end[axis]), max(start[axis], end[axis])
    if max(low - control[axis], control[axis] - high) <= CLAMP_UNITS:
        return [_clamped(start, control, end, axis)]
    halves = _split_at_extremum(start, control, end, axis)
    if halves[0][1] in (start, end):
        return [_clamped(start, control, end, axis)]
    return halves


def _split_at_extremum(start: Point, control: Point, end: Point, axis: int) -> list[tuple[Point, Point]]:
    """The quadratic as two, split at its extremum on ``axis``: ``[(control, end), ...]``, rounded."""
    denominator = start[axis] - 2.0 * control[axis] + end[axis]
    t = (start[axis] - control[axis]) / denominator
    left = (start[0] + t * (control[0] - start[0]), start[1] + t * (control[1] - start[1]))
    right = (control[0] + t * (end[0] - control[0]), control[1] + t * (end[1] - control[1]))
    middle = (left[0] + t * (right[0] - left[0]), left[1] + t * (right[1] - left[1]))
    middle = _rounded(middle)
    # The tangent at the extremum is level: both handles share the new point's coordinate on the axis.
    left = _rounded((middle[0], left[1]) if axis == 0 else (left[0], middle[1]))
    right = _rounded((middle[0], right[1]) if axis == 0 else (right[0], middle[1]))
    return [(left, middle), (right, _rounded(end))]


def split_overshooting_run(start: Point, points: tuple[Point, ...]) -> list[tuple[Point, Point]] | None:
    """A quadratic run (``qCurveTo`` off-curve points, then its on-curve end) from ``start`` as single
    quadratics without an extremum inside any, or None when the stored run has none already.

    Returns ``[(control, end), ...]`` in integer font units.
    """
    start = _rounded(start)
    controls = [_rounded(point) for point in points[:-1]]
    end = _rounded(points[-1])
    pieces: list[tuple[Point, Point]] = []
    for index, control in enumerate(controls):
        if index + 1 < len(controls):
            following = controls[index + 1]
            piece_end = ((control[0] + following[0]) / 2.0, (control[1] + following[1]) / 2.0)
        else:
            piece_end = end
        pieces.append((control, piece_end))
    origins = [start] + [piece_end for _, piece_end in pieces[:-1]]
    if all(_overshoot_axis(origin, control, piece_end) is None
           for origin, (control, piece_end) in zip(origins, pieces, strict=True)):
        return None
    pieces = [(control, _rounded(piece_end)) for control, piece_end in pieces]
    for _ in range(_MAX_PASSES):
        split: list[tuple[Point, Point]] = []
        origin, changed = start, False
        for control, piece_end in pieces:
            axis = _overshoot_axis(origin, control, piece_end)
            if axis is None:
                split.append((control, piece_end))
            else:
                split += _without_extremum(origin, control, piece_end, axis)
                changed = True
            origin = piece_end
        pieces = split
        if not changed:
            break
    return pieces


class ExtremaQuadraticPen(FilterPen):
    """Passes a glyph on, each quadratic run that would store an extremum inside a spline split there
    (see the module docstring). Lines, moves and runs without one pass through unchanged."""

    def __init__(self, out_pen) -> None:
        super().__init__(out_pen)
        self._current: Point | None = None

    def moveTo(self, point: Point) -> None:
        self._current = point
        self._outPen.moveTo(point)

    def lineTo(self, point: Point) -> None:
        self._current = point
        self._outPen.lineTo(point)

    def qCurveTo(self, *points: Point) -> None:
        if self._current is None or points[-1] is None:
            self._outPen.qCurveTo(*points)
        else:
            pieces = split_overshooting_run(self._current, points)
            if pieces is None:
                self._outPen.qCurveTo(*points)
            else:
                for control, end in pieces:
                    self._outPen.qCurveTo(control, end)
        self._current = points[-1]

    def curveTo(self, *points: Point) -> None:
        self._current = points[-1]
        self._outPen.curveTo(*points)

    def closePath(self) -> None:
        self._current = None
        self._outPen.closePath()

    def endPath(self) -> None:
        self._current = None
        self._outPen.endPath()

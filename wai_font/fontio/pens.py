"""Pens that turn any font's outlines into closed cubic contours, and keep masters compatible.

Every reader draws a glyph through fontTools pens (composites flattened by
``DecomposingRecordingPen(glyphs, reverseFlipped=True)``, see :mod:`wai_font.fontio.glyphs`) into
:class:`CubicContourPen`, a ``BasePen``: BasePen splits TrueType quadratic runs at their implied
on-curve points and raises each quadratic to the exact cubic (``c1 = p0 + 2/3 (q - p0)``,
``c2 = p1 + 2/3 (q - p1)``); lines become cubics with handles at 1/3 and 2/3, so the optimiser sees one
uniform segment type. Zero-length segments are dropped and open contours left out (they fill nothing).
The pen counts points as they come and refuses an outline past :data:`MAX_OUTLINE_POINTS`, so a
hostile glyph costs no more than a real one.

A glyph of a variable font (or designspace) is drawn once per master, and its masters must stay
point-compatible: whether a segment has zero length can differ from master to master. So
:class:`MasterContourPen` keeps every segment, and :func:`compatible_contours` drops, in every master,
exactly the segments the default master's drawing drops, after refusing masters whose contours differ.
The binary and designspace readers both read their masters this way.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence

import numpy as np
from fontTools.pens.basePen import BasePen

from wai_font.errors import GlyphError
from wai_font.fontio.location import location_label
from wai_font.fontio.types import AxisLocation, FontSource

log = logging.getLogger(__name__)


MAX_OUTLINE_POINTS = 65_535
"""The most points (on- and off-curve, as the source stores them) one glyph outline may have: what a
TrueType glyph can hold (16-bit point indices). Beyond it an outline is refused as soon as the reader
has counted that many, which also bounds what cleanup and the writers spend on it."""


class OutlineTooLargeError(Exception):
    """Raised by :class:`CubicContourPen` past :data:`MAX_OUTLINE_POINTS`; readers name the file."""


class CubicContourPen(BasePen):
    """Collects closed cubic contours; BasePen hands quadratics over already raised to cubics.

    Raises:
        OutlineTooLargeError: once more than :data:`MAX_OUTLINE_POINTS` points were drawn into it.
    """

    def __init__(self) -> None:
        super().__init__(glyphSet=None)
        self.contours: list[np.ndarray] = []
        self._segments: list[tuple[tuple[float, float], ...]] = []
        self._start: tuple[float, float] | None = None
        self._points = 0

    def _count(self, points: int) -> None:
        self._points += points
        if self._points > MAX_OUTLINE_POINTS:
            raise OutlineTooLargeError(
                f"has more than {MAX_OUTLINE_POINTS} outline points (the most a glyph can hold, MAX_OUTLINE_POINTS)"
            )

    def moveTo(self, pt):
        self._count(1)
        super().moveTo(pt)

    def lineTo(self, pt):
        self._count(1)
        super().lineTo(pt)

    def curveTo(self, *points):
        self._count(len(points))
        super().curveTo(*points)

    def qCurveTo(self, *points):
        self._count(len(points))
        super().qCurveTo(*points)

    def _moveTo(self, pt):
        self._segments = []
        self._start = pt

    def _lineTo(self, pt):
        p0 = self._getCurrentPoint()
        c1 = (p0[0] + (pt[0] - p0[0]) / 3.0, p0[1] + (pt[1] - p0[1]) / 3.0)
        c2 = (p0[0] + 2.0 * (pt[0] - p0[0]) / 3.0, p0[1] + 2.0 * (pt[1] - p0[1]) / 3.0)
        self._segments.append((p0, c1, c2, pt))

    def _curveToOne(self, pt1, pt2, pt3):
        self._segments.append((self._getCurrentPoint(), pt1, pt2, pt3))

    def _closePath(self):
        current = self._getCurrentPoint()
        if self._start is not None and current is not None and tuple(current) != tuple(self._start):
            self._lineTo(self._start)
        # A segment whose four points coincide (a zero-length closing line) carries no outline.
        segments = [seg for seg in self._segments if len({tuple(p) for p in seg}) > 1]
        if segments:
            points = [point for seg in segments for point in seg[:3]]
            self.contours.append(np.asarray(points, dtype=np.float64).reshape(-1, 2))
        self._segments = []
        self._start = None

    def _endPath(self):
        # An open contour fills nothing in a font; it is dropped rather than silently closed.
        if self._segments:
            log.warning("dropping an open contour of %d segments", len(self._segments))
        self._segments = []
        self._start = None


class MasterContourPen(CubicContourPen):
    """A :class:`CubicContourPen` that keeps every segment of each contour, the closing one included.

    The reader drops zero-length segments as it goes; a master cannot, since the same segment may
    have a length in another master. ``raw`` holds each closed contour's segments, the zero-length
    ones too, and :func:`compatible_contours` drops what the default master says to drop.
    """

    def __init__(self) -> None:
        super().__init__()
        self.raw: list[list[tuple[tuple[float, float], ...]]] = []

    def _closePath(self):
        if self._start is not None:
            # Always a closing segment, of zero length where the contour is already closed.
            self._lineTo(self._start)
            self.raw.append(self._segments)
        self._segments = []
        self._start = None


def compatible_contours(
    font: FontSource, name: str, locations: Sequence[AxisLocation], raws: Sequence[list[list[tuple]]]
) -> list[tuple[np.ndarray, ...]]:
    """Each master's contours, with the segments the default master drops dropped from all of them."""
    shape = [len(contour) for contour in raws[0]]
    for location, raw in zip(locations[1:], raws[1:]):
        other = [len(contour) for contour in raw]
        if other != shape:
            raise GlyphError(
                f"Glyph {name!r} in {font.path.name}: its masters are not point-compatible (the default has "
                f"{len(shape)} contours of {shape} segments, the master at {location_label(location)} (normalised) "
                f"{len(other)} of {other}); fix the font so every master has the same points."
            )
    # The reader's rule, on the default master: a segment whose four points coincide carries no outline.
    keep = [[len({tuple(point) for point in segment}) > 1 for segment in contour] for contour in raws[0]]
    masters = []
    for raw in raws:
        contours = []
        for contour, mask in zip(raw, keep):
            points = [point for segment, kept in zip(contour, mask) if kept for point in segment[:3]]
            if points:
                contours.append(np.asarray(points, dtype=np.float64).reshape(-1, 2))
        masters.append(tuple(contours))
    return masters

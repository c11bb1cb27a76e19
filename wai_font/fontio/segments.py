"""Segments of closed cubic contours as the writers see them: lines, direction, flattening.

Every writer (:mod:`wai_font.fontio.binary.writer`, :mod:`wai_font.fontio.ufo.writer`,
:mod:`wai_font.fontio.designspace.writer`) receives the optimiser's outline as closed cubic contours,
``(3k, 2)`` arrays ``[p0, c1, c2, p1, c1, c2, ...]``. The decisions about them that must come out the
same in every output format live here:

* **Lines stay lines.** The reader raises every straight segment to a cubic with handles on its
  chord, and the optimiser keeps moving them. A segment that is still straight when the outline is
  written (:func:`is_line`: both handles within :data:`LINE_TOLERANCE` of the chord and projecting
  onto it) is written as a line: an ``L`` point in a UFO, ``lineTo`` in the path that becomes TrueType
  on-curve points or a CFF ``rlineto``. A straight stem drawn as a curve has an off-curve point on it,
  which designers see as a mistake and hinting cannot snap.
* **Direction from nesting.** :func:`orient_contours` turns outer contours and holes to the format's
  convention by how many other contours contain each one, never trusting the input direction (the
  optimiser's y-down canvas reverses every contour); :func:`reversals` says which contours that
  reverses, so the writers of varying outlines can decide on the default master and apply it to all.
* **Whole font units.** The UFO and designspace writers store integer points (:func:`storable`), and
  refuse a coordinate no font can hold (:data:`MAX_COORDINATE`) rather than let it wrap around.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import shapely

from wai_font.errors import GlyphError

LINE_TOLERANCE = 0.5
"""A cubic whose handles lie within this many font units of its chord (and project onto it, to within
the same distance) is written as a line; the curve moves by at most 0.75 of this."""
_SAMPLES_PER_SEGMENT = 8
"""Points per cubic when a contour is flattened for area and containment tests."""


def cubic_segments(contour: np.ndarray) -> np.ndarray:
    """Shape: (3k, 2) contour -> (k, 4, 2) cubic segments ``[p0, c1, c2, p1]``."""
    starts = contour[0::3]
    return np.stack([starts, contour[1::3], contour[2::3], np.roll(starts, -1, axis=0)], axis=1)


def is_line(p0: np.ndarray, c1: np.ndarray, c2: np.ndarray, p1: np.ndarray, tolerance: float = LINE_TOLERANCE) -> bool:
    """Whether the cubic ``p0 c1 c2 p1`` is straight: both handles within ``tolerance`` of the chord.

    Handles must also project onto the chord (to within ``tolerance`` past its ends): a handle beyond
    an end makes the curve double back, which a line cannot show. A zero-length chord is a line only
    when the handles sit on it too.

    Shape:
        each point: ``(2,)``.
    """
    chord = p1 - p0
    length = float(np.hypot(chord[0], chord[1]))
    if length == 0.0:
        return bool(np.hypot(*(c1 - p0)) <= tolerance and np.hypot(*(c2 - p0)) <= tolerance)
    for handle in (c1, c2):
        offset = handle - p0
        along = float(offset @ chord) / length
        across = abs(float(chord[0] * offset[1] - chord[1] * offset[0])) / length
        if not (-tolerance <= along <= length + tolerance and across <= tolerance):
            return False
    return True


def flatten_contour(contour: np.ndarray, steps_per_segment: int = _SAMPLES_PER_SEGMENT) -> np.ndarray:
    """The closed polygon through ``steps_per_segment`` evenly spaced parameters of each segment.

    Shape:
        contour: ``(3k, 2)``; returns ``(k * steps_per_segment, 2)``, closed implicitly.
    """
    t = np.linspace(0.0, 1.0, steps_per_segment, endpoint=False)[None, :, None]
    p0, c1, c2, p1 = (part[:, None, :] for part in np.moveaxis(cubic_segments(contour), 1, 0))
    u = 1.0 - t
    points = u**3 * p0 + 3 * u**2 * t * c1 + 3 * u * t**2 * c2 + t**3 * p1
    return points.reshape(-1, 2)


def polygon_signed_area(polygon: np.ndarray) -> float:
    """Shoelace area of a closed polygon, positive when counter-clockwise (y up). Shape: polygon (n, 2)."""
    x, y = polygon[:, 0], polygon[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def reversed_contour(contour: np.ndarray) -> np.ndarray:
    """The same closed contour traversed backwards, still starting at ``p0``. Shape: (3k, 2) -> (3k, 2)."""
    backwards = cubic_segments(contour)[::-1, ::-1]
    return backwards[:, :3].reshape(-1, 2).copy()


def reversals(contours: Sequence[np.ndarray], outer_clockwise: bool) -> list[bool]:
    """Which contours :func:`orient_contours` reverses: the decision alone, so that a writer can apply the
    default master's decision to every master of a variable glyph.

    A contour's depth is the number of other contours that contain most of its points; even depth is
    an outer, odd a hole; outers must run ``outer_clockwise`` (y up), holes the other way.

    Shape: each contour (3k, 2).
    """
    flat = [flatten_contour(contour) for contour in contours]
    polygons = [shapely.Polygon(points).buffer(0) for points in flat]
    flips = []
    for index in range(len(contours)):
        depth = sum(
            1
            for other, polygon in enumerate(polygons)
            if other != index and np.mean(shapely.contains_xy(polygon, flat[index][:, 0], flat[index][:, 1])) > 0.5
        )
        want_clockwise = outer_clockwise if depth % 2 == 0 else not outer_clockwise
        is_clockwise = polygon_signed_area(flat[index]) < 0
        flips.append(is_clockwise != want_clockwise)
    return flips


def orient_contours(contours: Sequence[np.ndarray], outer_clockwise: bool) -> list[np.ndarray]:
    """Contours turned so outers run ``outer_clockwise`` (y up) and holes the other way (:func:`reversals`).

    Order and starting points are kept.

    Shape: each contour (3k, 2).
    """
    return [reversed_contour(contour) if flip else contour
            for contour, flip in zip(contours, reversals(contours, outer_clockwise))]


MAX_COORDINATE = 32767
"""Largest coordinate magnitude a point may have: what the int16 glyf/CFF data compiled from a UFO holds."""


def storable(points_font: np.ndarray, glyph: str) -> np.ndarray:
    """``points_font`` rounded to whole font units, after refusing what no font can store.

    Raises:
        GlyphError: a coordinate is NaN, infinite or beyond +-32767 font units, where rounding to an
            integer would wrap around (1e300 becomes -9223372036854775808) instead of failing.
    """
    if not np.all(np.isfinite(points_font)):
        raise GlyphError(f"The alternate {glyph!r} has a coordinate that is not a finite number (NaN or infinity); "
                         "fix its outline, nothing was written.")
    rounded = np.rint(points_font)
    peak = float(np.abs(rounded).max(initial=0.0))
    if peak > MAX_COORDINATE:
        raise GlyphError(f"The alternate {glyph!r} has a coordinate of {peak:g} font units, beyond the "
                         f"+-{MAX_COORDINATE} a font can hold; draw it within the glyph's em, nothing was written.")
    return rounded

"""The alternate's outline as the font will store it, checked once more after rounding.

Overlap removal leaves a union that crosses nowhere, in floats. The font stores integers (and, in
glyf, quadratics), and where an optimised outline is sharper than a unit (a spike's tip, a curl that
folds onto itself) rounding makes the two sides of the tip cross, or stacks several points on one spot:
FontForge's validation then flags the glyph as self-intersecting (0x4) though its base is clean.

:func:`settled_path` forms the stored outline (cu2qu and :class:`ExtremaQuadraticPen` for glyf, then
rounding to integers), and while it crosses itself or has a segment of no length: cuts each needle's
hooked tip (two short consecutive segments that cross, made one line), removes the overlaps of *that*
outline with skia, drops the slivers and specks the union cuts off and the small loops it leaves
touching the rest at one point, then forms it again; a few rounds settle every outline seen (an outline still crossing after them is returned
as it is, with the writers' usual result). What the writers then draw from it is the same integer
outline.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable

import numpy as np
import pathops
import shapely
from fontTools.pens.cu2quPen import Cu2QuPen
from fontTools.pens.roundingPen import RoundingPen

from wai_font.fontio.binary.extrema import ExtremaQuadraticPen

SETTLE_ROUNDS = 3
"""Rounds of overlap removal on the stored outline at most."""
_SAMPLES = 24
"""Points per curve segment when the stored outline is checked for crossings."""


def stored_path(path: pathops.Path, quadratic_tolerance: float | None) -> pathops.Path:
    """The outline as a font stores it: integer points; quadratics within ``quadratic_tolerance`` font
    units (glyf) with a point at every extremum inside a spline, or cubics (CFF) when it is None."""
    stored = pathops.Path()
    pen = RoundingPen(stored.getPen())
    if quadratic_tolerance is not None:
        pen = Cu2QuPen(ExtremaQuadraticPen(pen), quadratic_tolerance, reverse_direction=False, all_quadratic=True)
    path.draw(pen)
    return stored


def _polylines(path: pathops.Path) -> tuple[list[np.ndarray], bool]:
    """Each contour flattened to a closed polyline, and whether any segment has no length."""
    rings: list[np.ndarray] = []
    points: list[np.ndarray] = []
    degenerate = False
    current = np.zeros(2)
    t = np.linspace(0.0, 1.0, _SAMPLES + 1)[1:, None]
    for verb, coordinates in path.segments:
        if verb == "moveTo":
            current = np.asarray(coordinates[0], dtype=np.float64)
            points = [current[None, :]]
        elif verb in ("closePath", "endPath"):
            ring = np.concatenate(points)
            if len(ring) > 1 and np.array_equal(ring[0], ring[-1]):
                ring = ring[:-1]
            rings.append(ring)
        else:
            controls = [np.asarray(p, dtype=np.float64) for p in coordinates]
            if all(np.array_equal(p, current) for p in controls):
                degenerate = True
                continue
            if verb == "lineTo":
                drawn = controls[0][None, :]
            elif verb == "curveTo":
                c1, c2, end = controls
                drawn = ((1 - t) ** 3 * current + 3 * (1 - t) ** 2 * t * c1 + 3 * (1 - t) * t * t * c2 + t ** 3 * end)
            else:  # qCurveTo: off-curve points with implied on-curve points between them
                offs, end = controls[:-1], controls[-1]
                ends = [(a + b) / 2.0 for a, b in itertools.pairwise(offs)] + [end]
                pieces, start = [], current
                for off, stop in zip(offs, ends, strict=True):
                    pieces.append((1 - t) ** 2 * start + 2 * (1 - t) * t * off + t * t * stop)
                    start = stop
                drawn = np.concatenate(pieces)
            points.append(drawn)
            current = controls[-1]
    return rings, degenerate


def crosses(path: pathops.Path) -> bool:
    """Whether the outline has a segment of no length, a contour crossing (or touching) itself, or two
    contours that cross or touch."""
    rings, degenerate = _polylines(path)
    if degenerate:
        return True
    lines = []
    for ring in rings:
        if len(ring) < 3:
            return True
        line = shapely.LinearRing(ring)
        if not line.is_simple:
            return True
        lines.append(line)
    tree = shapely.STRtree(lines)
    left, right = tree.query(lines, predicate="intersects")
    return bool((left != right).any())


def _pieces(contour: pathops.Path) -> list[tuple[str, tuple[np.ndarray, ...]]]:
    """One contour as single segments ``(verb, (start, ..., end))``: quadratic runs split at their implied
    on-curve points."""
    pieces: list[tuple[str, tuple[np.ndarray, ...]]] = []
    current = np.zeros(2)
    for verb, coordinates in contour.segments:
        points = [np.asarray(p, dtype=np.float64) for p in coordinates]
        if verb == "moveTo":
            current = points[0]
        elif verb == "qCurveTo":
            offs, end = points[:-1], points[-1]
            ends = [(a + b) / 2.0 for a, b in itertools.pairwise(offs)] + [end]
            for off, stop in zip(offs, ends, strict=True):
                pieces.append(("qCurveTo", (current, off, stop)))
                current = stop
        elif verb in ("lineTo", "curveTo"):
            pieces.append((verb, (current, *points)))
            current = points[-1]
    return pieces


def _drawn(piece: tuple[str, tuple[np.ndarray, ...]]) -> np.ndarray:
    verb, points = piece
    t = np.linspace(0.0, 1.0, _SAMPLES + 1)[:, None]
    if verb == "lineTo":
        return np.stack(points)
    if verb == "qCurveTo":
        start, off, end = points
        return (1 - t) ** 2 * start + 2 * (1 - t) * t * off + t * t * end
    start, c1, c2, end = points
    return (1 - t) ** 3 * start + 3 * (1 - t) ** 2 * t * c1 + 3 * (1 - t) * t * t * c2 + t ** 3 * end


def _hooked(first: np.ndarray, second: np.ndarray) -> bool:
    """Whether two consecutive drawn segments meet anywhere but at the point they share."""
    met = shapely.LineString(first).intersection(shapely.LineString(second))
    return not met.difference(shapely.Point(first[-1]).buffer(1e-6)).is_empty


def _without_hooks(path: pathops.Path, hook_units: float) -> pathops.Path:
    """``path`` with each needle's hooked tip cut: where two consecutive segments, each shorter than
    ``hook_units``, cross each other, both become one line between their outer ends (integers)."""
    result = pathops.Path()
    pen = result.getPen()
    for contour in path.contours:
        pieces = _pieces(contour)
        index, kept = 0, []
        while index < len(pieces):
            piece = pieces[index]
            following = pieces[(index + 1) % len(pieces)] if len(pieces) > 2 else None
            if following is not None and index + 1 < len(pieces) and all(
                    np.linalg.norm(p[1][-1] - p[1][0]) < hook_units for p in (piece, following)) and _hooked(
                    _drawn(piece), _drawn(following)):
                kept.append(("lineTo", (piece[1][0], np.round(following[1][-1]))))
                index += 2
                continue
            kept.append(piece)
            index += 1
        if not kept:
            continue
        pen.moveTo(tuple(np.round(kept[0][1][0])))
        for verb, points in kept:
            rounded = [tuple(np.round(p)) for p in points[1:]]
            if verb == "lineTo":
                pen.lineTo(rounded[0])
            elif verb == "qCurveTo":
                pen.qCurveTo(*rounded)
            else:
                pen.curveTo(*rounded)
        pen.closePath()
    return result


def _without_touching_specks(path: pathops.Path, area_fraction: float) -> pathops.Path:
    """``path`` without each contour that touches another one and holds under ``area_fraction`` of the
    outline's area: the loop a spike's crossing leaves hanging at one point of the rest."""
    contours = list(path.contours)
    if len(contours) < 2:
        return path
    rings = [_polylines(contour)[0] for contour in contours]
    lines = [shapely.LinearRing(r[0]) if r and len(r[0]) >= 3 else None for r in rings]
    total = sum(abs(contour.area) for contour in contours)
    kept = pathops.Path()
    for index, contour in enumerate(contours):
        touches = lines[index] is not None and any(
            other is not None and other_index != index and lines[index].intersects(other)
            for other_index, other in enumerate(lines))
        if touches and abs(contour.area) < area_fraction * total:
            continue
        kept.addPath(contour)
    return kept if list(kept.contours) else path


TOUCHING_SPECK_AREA = 0.01
"""A contour touching another one is dropped when it holds under this fraction of the outline's area."""
HOOK_EM = 0.05
"""Consecutive segments shorter than this (em) that cross each other are a needle's hooked tip."""


def settled_path(path: pathops.Path, quadratic_tolerance: float | None,
                 without_specks: Callable[[pathops.Path], pathops.Path], units_per_em: int) -> pathops.Path:
    """The stored form of ``path`` (:func:`stored_path`) once it no longer crosses itself (see the module
    docstring); ``without_specks`` drops what a union cuts off that holds no ink."""
    stored = stored_path(path, quadratic_tolerance)
    for _ in range(SETTLE_ROUNDS):
        if not crosses(stored):
            return stored
        stored = _without_hooks(stored, HOOK_EM * units_per_em)
        try:
            union = pathops.simplify(stored, clockwise=stored.clockwise)
        except pathops.PathOpsError:
            return stored
        stored = stored_path(_without_touching_specks(without_specks(union), TOUCHING_SPECK_AREA),
                             quadratic_tolerance)
    return stored

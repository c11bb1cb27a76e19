"""Alternates that vary: the split plan, the displacement carried onto every master, drawings per master.

Before optimising, a glyph is subdivided (:func:`wai_font.geometry.subdivide`): the longest segments are
split at ``t = 0.5`` until the glyph has its target number of points. Which segments are split depends
on the drawing, so it is decided once, on the drawing the optimiser looks at, and recorded as a
:data:`SplitPlan`: per contour, per original segment, the sorted parameters where its pieces start
(``(0.0,)`` for a segment left whole, ``(0.0, 0.5)`` for one split in two).

Applying a plan is linear in the control points: the piece of a cubic on ``[a, b]`` has the blossoms
``B(a,a,a), B(a,a,b), B(a,b,b), B(b,b,b)`` as control points, fixed combinations of the segment's four.
So the plan applied to the masters of a variable font (which are point-compatible) gives subdivided
masters that are point-compatible too, and their differences are the base glyph's own variation carried
onto the subdivided structure. That is how an optimised alternate varies: the optimiser moves the
subdivided drawing at one location by a displacement ``d``; the alternate at master ``k`` is
``plan(base_k) + (w_k / w) d`` (:func:`carry_displacement`), ``w_k`` the base's stroke weight at the
master and ``w`` where the optimiser looked (:func:`stroke_weight`). Stroke weight, width and optical
size follow the base, the concept's shape rides on top. The scale is why the alternate keeps its ink
relative to the base at every master: the ink a displacement adds is about its normal part times the
outline's length, the same in every master, so an unscaled ``d`` that gives a Regular 6 % more ink gives
a Thin with half the stems 12 % more (measured on Inter's B: 15 % off at wght 100 unscaled; see
docs/method.md, section 6). A build's SVG keeps the plan and the location in its metadata, so
``wai-font add`` varies an SVG whose points still have the plan's structure (:func:`from_svg_record`);
an editor's drawing per master (``--outline-master``) varies as drawn (:func:`from_master_drawings`).
This module is numpy only: ``wai-font add`` uses it without torch.

Shape:
    contours: each ``(3k, 2)``, k cubic segments ``[p0, c1, c2, p1, ...]`` closed implicitly.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from wai_font.errors import GlyphError, OutlineFileError
from wai_font.fontio.segments import flatten_contour, polygon_signed_area
from wai_font.fontio.types import AxisLocation, MasterOutline, VaryingOutline

SplitPlan = tuple[tuple[tuple[float, ...], ...], ...]
"""Per contour, per original segment, the sorted start parameters of its pieces (the first is 0.0)."""


def blossom_weights(u: np.ndarray, v: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Weights of the four control points in the blossom ``B(u, v, w)`` of a cubic.

    Shape:
        u, v, w: ``(m,)``; returns ``(m, 4)``.
    """
    nu, nv, nw = 1.0 - u, 1.0 - v, 1.0 - w
    return np.stack(
        [nu * nv * nw, u * nv * nw + nu * v * nw + nu * nv * w, u * v * nw + u * nv * w + nu * v * w, u * v * w],
        axis=-1,
    )


def plan_matrix(segments: Sequence[int], plan: SplitPlan) -> tuple[np.ndarray, np.ndarray]:
    """The plan as a gather-and-weigh: new point ``i`` is ``sum_j weights[i, j] * points[index[i, j]]``.

    ``segments`` are the contours' segment counts before the split; ``points`` all contours' control
    points stacked. Three rows per piece (its start point and two handles: its end is the next piece's
    start), pieces in outline order.

    Shape:
        returns ``index`` ``(n, 4)`` int64 and ``weights`` ``(n, 4)`` float64, n the new point count.
    """
    if [len(contour) for contour in plan] != list(segments):
        raise ValueError(f"the split plan covers {[len(c) for c in plan]} segments, the outline has {list(segments)}")
    rows: list[np.ndarray] = []
    weights: list[np.ndarray] = []
    offset = 0
    for k, contour_plan in zip(segments, plan):
        starts = 3 * np.arange(k)[:, None]
        local = (starts + np.arange(4)[None, :]) % (3 * k) + offset
        for s, pieces in enumerate(contour_plan):
            a = np.asarray(pieces, dtype=np.float64)
            b = np.append(a[1:], 1.0)
            piece = np.stack([blossom_weights(a, a, a), blossom_weights(a, a, b), blossom_weights(a, b, b)], axis=1)
            weights.append(piece.reshape(-1, 4))
            rows.append(np.repeat(local[s][None, :], 3 * len(a), axis=0))
        offset += 3 * k
    return np.concatenate(rows), np.concatenate(weights)


def apply_split_plan(contours: Sequence[np.ndarray], plan: SplitPlan) -> list[np.ndarray]:
    """The contours cut as ``plan`` says: the same curves, more segments."""
    segments = [len(c) // 3 for c in contours]
    index, weights = plan_matrix(segments, plan)
    points = np.concatenate([np.asarray(c, dtype=np.float64) for c in contours])
    new_points = (weights[..., None] * points[index]).sum(axis=1)
    sizes = [3 * sum(len(pieces) for pieces in contour_plan) for contour_plan in plan]
    return np.split(new_points, np.cumsum(sizes)[:-1])


def plan_fits(contours: Sequence[np.ndarray], plan: SplitPlan) -> bool:
    """Whether ``plan`` was made for an outline with these contours' structure."""
    return [len(c) // 3 for c in contours] == [len(contour) for contour in plan]


def planned_structure(plan: SplitPlan) -> list[int]:
    """Segments per contour after the split: the structure an optimised outline made with ``plan`` has."""
    return [sum(len(pieces) for pieces in contour_plan) for contour_plan in plan]


def stroke_weight(contours: Sequence[np.ndarray]) -> float:
    """A glyph's mean stroke weight in font units: twice its ink area over its outline length.

    A stroke of weight w and length l has area w·l and an outline about 2·l long, so 2·area/length is w
    for strokes of any shape; overlaps count twice, alike in every master.
    """
    polygons = [flatten_contour(np.asarray(c, dtype=np.float64)) for c in contours]
    area = abs(sum(polygon_signed_area(p) for p in polygons))
    length = sum(float(np.linalg.norm(np.roll(p, -1, axis=0) - p, axis=1).sum()) for p in polygons)
    return 2.0 * area / length if length > 0 else 0.0


def carry_displacement(base: VaryingOutline, located: Sequence[np.ndarray], optimised: Sequence[np.ndarray],
                       plan: SplitPlan, glyph: str) -> VaryingOutline:
    """The optimised outline at every master: ``plan(base_k) + (w_k / w) (optimised - plan(located))``.

    ``located`` is the base glyph where the optimiser looked at it (the default, or ``--location``),
    ``optimised`` the optimiser's outline there, in the subdivided structure; ``w_k`` and ``w`` are the
    base's stroke weights at master k and at ``located`` (see the module docstring). Each master keeps
    the base's advance at that master.

    Raises:
        GlyphError: ``optimised`` does not have the structure ``plan`` gives (an edited drawing).
    """
    subdivided = apply_split_plan(located, plan)
    if [c.shape for c in subdivided] != [np.shape(c) for c in optimised]:
        raise GlyphError(f"the outline of {glyph!r} does not have the points its split plan gives "
                         f"({planned_structure(plan)} segments per contour); it cannot vary like the base")
    displacement = [np.asarray(o, dtype=np.float64) - s for o, s in zip(optimised, subdivided)]
    weight = stroke_weight(located)
    masters = tuple(
        MasterOutline(location=m.location, advance=m.advance,
                      contours=tuple(p + scale * d for p, d in zip(apply_split_plan(m.contours, plan), displacement)))
        for m in base.masters
        for scale in [stroke_weight(m.contours) / weight if weight > 0 else 1.0])
    return VaryingOutline(masters=masters)


def interpolate_masters(varying: VaryingOutline, location: AxisLocation) -> MasterOutline:
    """The outline and advance at ``location`` (normalised), interpolated from the masters as fonts do.

    fontTools' :class:`~fontTools.varLib.models.VariationModel` over the masters' locations: exact at
    every master, piecewise linear between them, as gvar, CFF2 and a designspace's instances are.
    """
    from fontTools.varLib.models import VariationModel

    if len(varying.masters) == 1 or not location:
        return varying.masters[0] if not location else replace(varying.masters[0], location=location)
    model = VariationModel([dict(m.location) for m in varying.masters])
    sizes = [len(c) for c in varying.default.contours]
    values = [np.concatenate([*m.contours, [[m.advance, 0.0]]]) for m in varying.masters]
    flat = model.interpolateFromMasters(dict(location), values)
    contours = tuple(np.split(flat[:-1], np.cumsum(sizes)[:-1]))
    return MasterOutline(location=location, contours=contours, advance=float(flat[-1, 0]))


def from_svg_record(base: VaryingOutline, contours: Sequence[np.ndarray], record: dict | None,
                    glyph: str, units_per_em: int = 1000) -> VaryingOutline | None:
    """The SVG's outline at every master, when its record relates it to ``base``; else None (it stays static).

    The record (:func:`wai_font.fontio.svg.read_svg_record`) holds the split plan and the normalised
    location the build optimised at; it applies when the SVG still has the plan's points (the drawing was
    not re-drawn with other points since) and the plan fits the base. A source's build also records the
    base's masters as it read them (:func:`base_masters_record`): where ``base`` is another drawing of
    those masters (a variable TTF compiled from the source, its quadratics cut elsewhere), the plan and
    the displacement are carried over those, which :func:`same_masters` checks, each master keeping
    ``base``'s advance there.
    """
    if len(base.masters) < 2 or not record:
        return None
    try:
        plan = tuple(tuple(tuple(float(t) for t in pieces) for pieces in contour) for contour in record["split_plan"])
        location = tuple(sorted((str(tag), float(value)) for tag, value in record.get("location", [])))
    except (KeyError, TypeError, ValueError):
        return None
    if [len(c) // 3 for c in contours] != planned_structure(plan):
        return None
    recorded = recorded_base(record)
    # Another drawing of the masters the build read (the variable TTF fontmake compiled from the source:
    # quadratics, reversed, cut elsewhere, which a plan may still "fit" by its segment counts): the build's
    # own masters carry the plan, where they trace the same curves.
    other_drawing = recorded is not None and not _same_points(base, recorded) and same_masters(base, recorded,
                                                                                               units_per_em)
    if not other_drawing:
        if not plan_fits(base.default.contours, plan):
            return None
        return carry_displacement(base, interpolate_masters(base, location).contours, contours, plan, glyph)
    carried = carry_displacement(recorded, interpolate_masters(recorded, location).contours, contours, plan, glyph)
    advances = {_place(m.location): m.advance for m in base.masters}
    return VaryingOutline(masters=tuple(replace(m, advance=advances[_place(m.location)]) for m in carried.masters))


BASE_MASTERS_KEY = "base_masters"
"""The record's key for the base glyph at every master as the build read it (a source's masters)."""


def base_masters_record(base: VaryingOutline) -> list[dict]:
    """The base glyph's masters as a record keeps them (JSON): each master's location, advance and contours,
    to two decimals, so an SVG of a source's build varies in a font compiled from that source too."""
    return [{"location": [[tag, value] for tag, value in master.location], "advance": round(master.advance, 2),
             "contours": [[round(float(v), 2) for v in np.asarray(c, dtype=np.float64).reshape(-1)]
                          for c in master.contours]}
            for master in base.masters]


def recorded_base(record: dict) -> VaryingOutline | None:
    """The base's masters a record keeps (:func:`base_masters_record`), the default first; None without them."""
    try:
        masters = tuple(
            MasterOutline(location=tuple(sorted((str(tag), float(value)) for tag, value in entry["location"])),
                          advance=float(entry["advance"]),
                          contours=tuple(np.asarray(c, dtype=np.float64).reshape(-1, 2) for c in entry["contours"]))
            for entry in record[BASE_MASTERS_KEY])
    except (KeyError, TypeError, ValueError):
        return None
    if len(masters) < 2 or masters[0].location or any(len(c) % 3 or not len(c) for m in masters for c in m.contours):
        return None
    return VaryingOutline(masters=masters)


def _same_points(font: VaryingOutline, recorded: VaryingOutline) -> bool:
    """Whether ``font``'s masters are ``recorded``'s point for point (the record keeps two decimals)."""
    if len(font.masters) != len(recorded.masters):
        return False
    for mine, theirs in zip(font.masters, recorded.masters):
        if _place(mine.location) != _place(theirs.location) or len(mine.contours) != len(theirs.contours):
            return False
        if any(np.shape(a) != np.shape(b) or not np.allclose(a, b, atol=0.01) for a, b in zip(mine.contours, theirs.contours)):
            return False
    return True


def _place(location: AxisLocation) -> tuple[tuple[str, int], ...]:
    """A normalised location as F2Dot14 steps (zeros left out): two locations a font cannot tell apart are equal."""
    return tuple(sorted((tag, round(value * 16384)) for tag, value in location if round(value * 16384)))


def same_masters(font: VaryingOutline, recorded: VaryingOutline, units_per_em: int) -> bool:
    """Whether ``font``'s masters are ``recorded``'s: at the same locations, each tracing the same curves within
    what a compiler's quadratic conversion and rounding move them (:func:`outlines_coincide`)."""
    mine = {_place(m.location): m for m in font.masters}
    theirs = {_place(m.location): m for m in recorded.masters}
    if mine.keys() != theirs.keys():
        return False
    tolerance = 1.0 + 0.002 * units_per_em  # ufo2ft converts to quadratics within 0.001 em, then rounds
    return all(outlines_coincide(mine[place].contours, theirs[place].contours, tolerance) for place in mine)


def outlines_coincide(first: Sequence[np.ndarray], second: Sequence[np.ndarray], tolerance: float) -> bool:
    """Whether two drawings trace the same curves, however their segments are cut or directed: as many
    contours, and every point of each within ``tolerance`` font units of the other's outline."""
    if len(first) != len(second):
        return False
    polygons = [[flatten_contour(np.asarray(c, dtype=np.float64), 24) for c in drawing] for drawing in (first, second)]
    return (_farthest(polygons[0], polygons[1]) <= tolerance and _farthest(polygons[1], polygons[0]) <= tolerance)


def _farthest(points: Sequence[np.ndarray], polygons: Sequence[np.ndarray]) -> float:
    """The largest distance from a point of ``points`` to the nearest edge of ``polygons`` (closed)."""
    starts = np.concatenate(polygons)
    edges = np.concatenate([np.roll(p, -1, axis=0) - p for p in polygons])
    lengths = np.maximum((edges**2).sum(axis=1), 1e-12)
    worst = 0.0
    for chunk in np.array_split(np.concatenate(points), max(1, len(starts) * sum(map(len, points)) // 2_000_000)):
        offsets = chunk[:, None, :] - starts[None, :, :]
        t = np.clip((offsets * edges[None]).sum(axis=2) / lengths[None], 0.0, 1.0)
        nearest = np.sqrt(((offsets - t[..., None] * edges[None]) ** 2).sum(axis=2)).min(axis=1)
        worst = max(worst, float(nearest.max()))
    return worst


def from_master_drawings(base: VaryingOutline, default: Sequence[np.ndarray],
                         drawings: Sequence[tuple[AxisLocation, Sequence[np.ndarray], str]], glyph: str) -> VaryingOutline:
    """An alternate drawn at several masters: the default drawing plus ``(location, contours, file)`` each.

    Each master keeps the base's advance at its location. The drawings must be point-compatible with the
    default one (same contours, same segments each), or the font could not interpolate them.

    Raises:
        OutlineFileError: a drawing has other contours or segments than the default drawing, or two
            drawings are for the same location.
    """
    shapes = [np.shape(c) for c in default]
    masters = [MasterOutline(location=(), contours=tuple(np.asarray(c, dtype=np.float64) for c in default),
                             advance=base.default.advance)]
    for location, contours, source in drawings:
        if [np.shape(c) for c in contours] != shapes:
            raise OutlineFileError(
                f"The outline file {source} for {glyph!r} is not point-compatible with the "
                f"default drawing ({[len(c) // 3 for c in contours]} vs {[s[0] // 3 for s in shapes]} segments per "
                "contour); draw every master with the same points, in the same order")
        if any(m.location == location for m in masters):
            raise OutlineFileError(f"The outline file {source} for {glyph!r} is for a location another drawing "
                                   "already has (the default, or an earlier --outline-master); give one per location.")
        masters.append(MasterOutline(location=location, advance=interpolate_masters(base, location).advance,
                                     contours=tuple(np.asarray(c, dtype=np.float64) for c in contours)))
    return VaryingOutline(masters=tuple(masters))


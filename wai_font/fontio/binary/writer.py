"""Writing alternates into a new binary font (TTF or OTF, or WOFF/WOFF2 of it), the input's outlines kept.

A binary font stays binary: round-tripping it through a UFO loses hinting, kerning written as feature
code and more. :func:`write_binary_alternates` (the binary format's writer, reached through
:func:`wai_font.fontio.writing.write_alternates`) works on a fresh copy of the input file's bytes (one
face of a ``.ttc``/``.otc`` collection; a ``.woff``/``.woff2`` unwrapped) and, for each base glyph,
appends an alternate glyph at the end of the glyph order. It reads as its steps, in order: the request
checked against the font (glyph names, counts, coordinates, masters), the copy loaded (and given the
morph axis, :mod:`wai_font.fontio.binary.morph`), ``post`` names, the glyphs and their metrics, the
variation data, empty tables and Graphite, GSUB, GPOS, the family name, compile, save.

**Nothing of an existing glyph changes.** fontTools recomputes every glyph's stored bounding box on
save by default, but a TrueType rasterizer places a glyph by its ``hmtx`` left side bearing measured
from the *stored* ``xMin``; where a font's stored box was stale (DejaVu Sans: 10 glyphs, Font Awesome:
65), the recomputed box moved the glyph on screen. So the font is saved with ``recalcBBoxes=False``,
every existing glyph's ``glyf`` record is put back as the input's own bytes before saving (drawing a
glyph expands it, and fontTools would re-encode it), and only the new glyph's box is computed here,
together with the aggregates it can widen: ``head`` and CFF ``FontBBox``, ``hhea``/``vhea`` extents and
side bearings, ``maxp`` point and contour maxima. Everything else of the font is left as stored.

1. **Direction from geometry.** The new contours may come in any direction (the optimiser's y-down
   canvas reverses them). Each contour's nesting depth is counted by containment; even depth is an
   outer contour, odd a hole. Outers go clockwise for TrueType and counter-clockwise for CFF, holes
   the other way.
2. **Overlaps removed** with skia-pathops (the engine behind ``fontTools.ttLib.removeOverlaps``,
   called directly because that function strips the hints of every CFF glyph once one changes). The
   union's slivers and specks (the loop where an optimised spike crosses itself, cut off at its tip)
   are dropped: FontForge's validation calls them self-intersecting once rounded. Where the outline
   as stored (integers, quadratics) still crosses itself, its overlaps are removed again
   (:mod:`wai_font.fontio.binary.stored`).
3. **Outlines.** glyf cannot hold cubics: ``Cu2QuPen`` at 0.001 em (fontmake's tolerance) gives
   quadratics, and where one of them, as stored, has an extremum inside, it gets a point there
   (:mod:`wai_font.fontio.binary.extrema`); the stored box is the control box of the points, TrueType's convention. CFF charstrings
   store ``advance - nominalWidthX`` (nothing when the advance is the ``defaultWidthX``) of the private
   dict they use: a CID-keyed CFF (the CJK OTFs) or a CFF2 font gives the alternate the base glyph's
   ``FDSelect`` entry and that font dict's private dict, and a CID-keyed alternate takes the next free
   CID (its glyph name is ``cidNNNNN``: a CID font's charset holds numbers, not names).
4. **Metrics.** hmtx gets the base's advance and the new ``xMin``. ``vmtx`` gets the base's advance
   height and the top bearing that puts the alternate's vertical origin where the base's is: the base's
   ``VORG`` entry, or without VORG the origin HarfBuzz gives the base (its top phantom point, which a
   composite with USE_MY_METRICS takes from its component), so vertical text places both alike. ``hdmx`` gets the alternate's linear device advance at each size
   (it has no instructions, so rasterizers round its scaled advance), ``LTSH`` 1 (linear from the first
   pixel size), ``VDMX`` each size's extremes widened to the alternate's scaled extent. In a variable
   font every alternate takes the base's HVAR advance mapping, so its advance follows the base along
   every axis. A static alternate (plain contours) also gets the base's phantom-point deltas in gvar
   and keeps one outline, with a warning. A varying one (a
   :class:`~wai_font.fontio.types.VaryingOutline`, the outline at each master) is written by
   :mod:`wai_font.fontio.binary.variation` instead of steps 1 to 3: direction decided on the default master
   for all, overlaps kept, quadratics compatible across masters, gvar deltas (variable TTF) or CFF2
   blends, and rows of its own side bearings where HVAR maps them.
5. GSUB (:mod:`wai_font.fontio.binary.features`), GPOS/GDEF/kern (:mod:`wai_font.fontio.binary.kerning`),
   the family name (:mod:`wai_font.fontio.naming`); ``post`` format 3 becomes 2 so shapers see the
   glyph names; DSIG, invalid after any edit, is dropped.
6. **Graphite** tables (``Silf``, ``Glat``, ``Gloc``, ``Feat``, ``Sill``; SIL's Scheherazade) are kept
   byte for byte, never parsed (Awami Nastaliq's compressed ``Glat``/``Silf`` are beyond fontTools): Graphite renderers shape the existing text exactly as before, and a glyph past the
   end of ``Gloc`` simply has no Graphite attributes. They never substitute the alternate, which only
   the OpenType tables reach, and the report says so in a warning. A font laid out by Graphite alone
   (no GSUB: Awami Nastaliq) is refused, since no reader would see its alternates.

Nothing is written until every check has passed and the whole font has compiled; the file then
appears atomically (:mod:`wai_font.fontio.output`). ``dry_run=True`` runs all of it, the compile
included, and writes nothing: the pre-flight a build runs before hours of optimisation. The output's
extension must match the outlines (:func:`wai_font.fontio.output.check_output_kind`); ``.woff`` and
``.woff2`` wrap the same font for the web (fontTools' ``flavor``). fontTools stamps ``head.modified``
from ``SOURCE_DATE_EPOCH`` when it is set, so identical inputs give identical bytes.
"""

from __future__ import annotations

import io
import logging
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pathops
import shapely
import uharfbuzz as hb
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.cu2quPen import Cu2QuPen
from fontTools.pens.t2CharStringPen import T2CharStringPen
from fontTools.pens.ttGlyphPen import TTGlyphPen
from fontTools.ttLib import TTFont
from fontTools.ttLib.tables._g_l_y_f import Glyph
from fontTools.ttLib.tables import otTables as ot
from fontTools.ttLib.tables.TupleVariation import TupleVariation

from wai_font.errors import GlyphError, InputFontError, OutputError
from wai_font.fontio.binary.extrema import ExtremaQuadraticPen
from wai_font.fontio.binary.features import FeatureMerge, add_alternate_features
from wai_font.fontio.binary.inspect import earlier_concepts, written_by_wai_font
from wai_font.fontio.binary.kerning import inherit_positioning
from wai_font.fontio.binary.morph import add_morph_axis
from wai_font.fontio.binary.reader import GRAPHITE_TABLES, decompile_tables
from wai_font.fontio.binary.stored import settled_path
from wai_font.fontio.binary.variation import (
    WrittenMasters,
    check_varying_outline,
    glyf_variations,
    side_bearing_indices,
    varying_cff2_charstring,
    varying_glyf_glyph,
)
from wai_font.fontio.naming import alternate_glyph_name, candidate_glyph_name, concept_suffix, output_family, rename_binary
from wai_font.fontio.output import atomic_write_bytes, check_output_path
from wai_font.fontio.segments import cubic_segments, flatten_contour, is_line, orient_contours
from wai_font.fontio.types import FontSource, OutputKind, VaryingOutline, WriteReport
from wai_font.fontio.writing import static_or_varying

log = logging.getLogger(__name__)

MAX_GLYPHS = 65535
"""An OpenType font holds at most this many glyphs (glyph IDs are 16-bit)."""
CU2QU_MAX_ERR_EM = 0.001
"""Cubic-to-quadratic tolerance in em, fontmake's default."""


def _skia_path(contours: Sequence[np.ndarray]) -> pathops.Path:
    """The contours as a skia path: straight segments as lines (:func:`is_line`), the rest as cubics."""
    path = pathops.Path()
    pen = path.getPen()
    for contour in contours:
        segments = cubic_segments(contour)
        pen.moveTo(tuple(segments[0, 0]))
        for p0, c1, c2, p1 in segments:
            if is_line(p0, c1, c2, p1):
                pen.lineTo(tuple(p1))
            else:
                pen.curveTo(tuple(c1), tuple(c2), tuple(p1))
        pen.closePath()
    return path


MAX_SELF_CROSSINGS = 5000
"""Overlap removal is skipped (overlaps kept, with a warning) for an outline crossing itself more often:
skia's cost grows with the crossings (a 1,001-point star polygon, about 400,000 crossings: 7 s; twice
the points: over a minute), while a real alternate crosses itself a few dozen times at most."""


def _crossings_exceed(contours: Sequence[np.ndarray], limit: int) -> bool:
    """Whether the flattened contours cross each other (or themselves) more than ``limit`` times.

    Counted in blocks with shapely's tree, so a tangle stops the count early instead of costing its
    full number of crossings.
    """
    pieces = []
    for contour in contours:
        polygon = flatten_contour(np.asarray(contour, dtype=np.float64), 4)
        pieces.append(np.stack([polygon, np.roll(polygon, -1, axis=0)], axis=1))
    lines = shapely.linestrings(np.concatenate(pieces))
    tree = shapely.STRtree(lines)
    count = 0
    for start in range(0, len(lines), 256):
        left, right = tree.query(lines[start : start + 256], predicate="crosses")
        count += int((right > left + start).sum())
        if count > limit:
            return True
    return False


def _without_overlaps(path: pathops.Path, glyph_name: str, warnings: list[str]) -> pathops.Path:
    """Union of the path's contours, keeping its direction convention."""
    try:
        return pathops.simplify(path, clockwise=path.clockwise)
    except pathops.PathOpsError:
        pass
    # skia fails on some float paths whose control points nearly coincide; integers avoid that.
    rounded = pathops.Path()
    for verb, points in path:
        rounded.add(verb, *((round(x), round(y)) for x, y in points))
    try:
        return pathops.simplify(rounded, clockwise=rounded.clockwise)
    except pathops.PathOpsError:
        warnings.append(f"Overlaps in {glyph_name} could not be removed; it keeps overlapping contours.")
        return path


SLIVER_WIDTH = 0.5
"""A contour of the union thinner than this on average (area over its longer side, font units) holds no
ink: overlap removal leaves one where an outline's spike crosses itself at its tip, and rounded to
integers it collapses onto a point that FontForge's validation calls self-intersecting."""
SPECK_EM = 0.01
"""A contour of the union whose longer side is under this fraction of the em (10 units of 1000) is a
speck: the loop where an optimised outline crosses itself, cut off by overlap removal, touching the
rest at one point (FontForge: self-intersecting). It is dropped; no glyph of a text face draws a
separate shape that small (a period is several times larger)."""


def _without_specks(path: pathops.Path, units_per_em: int) -> pathops.Path:
    """The path without the contours that hold no ink (:data:`SLIVER_WIDTH`) and the specks
    (:data:`SPECK_EM`); all of it if every contour is one."""
    kept = pathops.Path()
    for contour in path.contours:
        x_min, y_min, x_max, y_max = contour.bounds
        longer = max(x_max - x_min, y_max - y_min)
        if longer >= SPECK_EM * units_per_em and abs(contour.area) >= SLIVER_WIDTH * longer:
            kept.addPath(contour)
    return kept if list(kept.contours) else path


INT16_RANGE = (-32768, 32767)
"""Coordinates, bounding boxes and side bearings of a binary font are 16-bit signed font units."""
MAX_CID = 65535
"""A CFF charset stores CIDs as 16-bit numbers."""


def _validated(base: str, contours: Sequence[np.ndarray]) -> list[np.ndarray]:
    arrays = [np.asarray(contour, dtype=np.float64) for contour in contours]
    if not arrays:
        raise GlyphError(f"The new outline for {base!r} has no contours; give at least one closed contour.")
    low, high = INT16_RANGE
    for array in arrays:
        if array.ndim != 2 or array.shape[1] != 2 or array.shape[0] < 3 or array.shape[0] % 3:
            raise GlyphError(
                f"The new outline for {base!r} has a contour of shape {array.shape}; each must be (3k, 2) cubic points."
            )
        with np.errstate(invalid="ignore"):
            bad = ~np.isfinite(array) | (np.round(array) < low) | (np.round(array) > high)
        if bad.any():
            value = array[np.unravel_index(int(np.argmax(bad)), array.shape)]
            raise GlyphError(
                f"The new outline for {base!r} has a coordinate a font cannot store ({value!r}); a binary font holds "
                f"finite coordinates from {low} to {high} font units, so fix or redraw the outline."
            )
    return arrays


MAX_POST2_NAMES = 65535 - 258
"""post format 2 indexes names with 16 bits after the 258 standard Macintosh names: a font with more
glyphs keeps format 3 (no names stored), as it came."""
MAX_TRUETYPE_POINTS = 65535
"""A TrueType glyph's point indices are 16-bit."""


def _add_glyf_glyph(ttfont: TTFont, name: str, path: pathops.Path) -> tuple[int, int, int, int]:
    """Add the quadratic glyph; returns its stored box, the control box of its points."""
    tt_pen = TTGlyphPen(None)
    pen = Cu2QuPen(ExtremaQuadraticPen(tt_pen), CU2QU_MAX_ERR_EM * ttfont["head"].unitsPerEm, reverse_direction=False,
                   all_quadratic=True)
    path.draw(pen)
    glyph = tt_pen.glyph()
    if glyph.numberOfContours > 0 and len(glyph.coordinates) > MAX_TRUETYPE_POINTS:
        raise GlyphError(f"{name} needs {len(glyph.coordinates)} TrueType points once its curves are quadratic, and a "
                         f"glyph holds at most {MAX_TRUETYPE_POINTS}; simplify the outline (e.g. --simplify 0.002).")
    return _store_glyf_glyph(ttfont, name, glyph)


def _store_glyf_glyph(ttfont: TTFont, name: str, glyph: Glyph) -> tuple[int, int, int, int]:
    """Put the new glyph in glyf and widen maxp; returns its stored box, the control box of its points."""
    glyf = ttfont["glyf"]
    glyf[name] = glyph
    glyph.recalcBounds(glyf)
    maxp = ttfont["maxp"]
    if maxp.tableVersion == 0x00010000 and glyph.numberOfContours > 0:
        points, contours = glyph.getMaxpValues()
        maxp.maxPoints = max(maxp.maxPoints, points)
        maxp.maxContours = max(maxp.maxContours, contours)
    return int(glyph.xMin), int(glyph.yMin), int(glyph.xMax), int(glyph.yMax)


def _free_cids(charset: Sequence[str], count: int) -> list[int]:
    used = {int(name[3:]) for name in charset if name.startswith("cid") and name[3:].isdigit()}
    fresh = [cid for cid in range(max(used, default=0) + 1, MAX_CID + 1)][:count]
    if len(fresh) < count:
        fresh += [cid for cid in range(1, MAX_CID + 1) if cid not in used][: count - len(fresh)]
    return fresh


def _cff_private(ttfont: TTFont, base: str):
    """The CFF (or CFF2) object, its top dict, the base's font dict index and that font dict's private dict."""
    cff = ttfont["CFF2" if "CFF2" in ttfont else "CFF "].cff
    top = cff.topDictIndex[0]
    fd_select = getattr(top, "FDSelect", None)
    fd_index = fd_select[ttfont.getGlyphID(base)] if fd_select is not None else 0
    private = top.FDArray[fd_index].Private if hasattr(top, "FDArray") else top.Private
    return cff, top, fd_index, private


def _add_cff_glyph(ttfont: TTFont, base: str, name: str, path: pathops.Path) -> tuple[int, int, int, int]:
    """Add the charstring in the base's font dict; returns its bounds (CFF's convention: the curves')."""
    is_cff2 = "CFF2" in ttfont
    cff, top, fd_index, private = _cff_private(ttfont, base)
    if is_cff2:
        width = None
    else:
        advance = ttfont["hmtx"][base][0]
        width = None if advance == private.defaultWidthX else advance - private.nominalWidthX
    pen = T2CharStringPen(width, None, CFF2=is_cff2)
    path.draw(pen)
    char_string = pen.getCharString(private=private, globalSubrs=cff.GlobalSubrs)
    return _store_charstring(ttfont, top, fd_index, name, char_string)


def _store_charstring(ttfont: TTFont, top, fd_index: int, name: str, char_string) -> tuple[int, int, int, int]:
    """Append the charstring in font dict ``fd_index``; returns its bounds at the default location."""
    is_cff2 = "CFF2" in ttfont
    char_strings = top.CharStrings
    fd_select = getattr(top, "FDSelect", None)
    if char_strings.charStringsAreIndexed:
        char_strings.charStringsIndex.append(char_string)
        char_strings.charStrings[name] = len(char_strings.charStringsIndex) - 1
    else:
        char_strings.charStrings[name] = char_string
    top.charset.append(name)
    if fd_select is not None:
        fd_select.append(fd_index)
    if hasattr(top, "ROS"):
        top.CIDCount = max(getattr(top, "CIDCount", 0), int(name[3:]) + 1)
    bounds_pen = BoundsPen(None)
    char_string.draw(bounds_pen)
    if bounds_pen.bounds is None:
        return 0, 0, 0, 0
    x_min, y_min, x_max, y_max = bounds_pen.bounds
    box = (math.floor(x_min), math.floor(y_min), math.ceil(x_max), math.ceil(y_max))
    if not is_cff2 and hasattr(top, "FontBBox"):
        old = top.FontBBox
        top.FontBBox = [min(old[0], box[0]), min(old[1], box[1]), max(old[2], box[2]), max(old[3], box[3])]
    return box


def _sfnt_bytes(font: FontSource) -> bytes:
    """The input face as sfnt bytes HarfBuzz reads: the file itself, or a WOFF/WOFF2 unwrapped."""
    data = font.path.read_bytes()
    if data[:4] not in (b"wOFF", b"wOF2"):
        return data
    unwrapped = TTFont(io.BytesIO(data), recalcBBoxes=False, recalcTimestamp=False)
    unwrapped.flavor = None
    buffer = io.BytesIO()
    unwrapped.save(buffer)
    return buffer.getvalue()


def _vertical_origins(font: FontSource, bases: Sequence[str]) -> dict[str, float]:
    """Each base's vertical origin (its y in font units) where the font has no VORG, as HarfBuzz places it.

    Without VORG a shaper puts the origin at the top phantom point: the glyph's top plus its vmtx top
    bearing, except that a composite whose component carries USE_MY_METRICS takes that component's
    metrics (Droid Sans Fallback's 熊: 130, where its own box and bearing say 221). Asking HarfBuzz
    covers every such rule.
    """
    face = hb.Face(_sfnt_bytes(font), font.face or 0)
    shaper_font = hb.Font(face)
    order = font.ttfont.getGlyphOrder()
    ids = {name: index for index, name in enumerate(order)}
    origins: dict[str, float] = {}
    for base in bases:
        origin = shaper_font.get_glyph_v_origin(ids[base])
        if origin is not None:
            origins[base] = float(origin[1])
    return origins


def _widen_aggregates(ttfont: TTFont, advance: int, box: tuple[int, int, int, int]) -> None:
    """Let head and hhea cover the new glyph; the values the existing glyphs set stay."""
    x_min, y_min, x_max, y_max = box
    head = ttfont["head"]
    head.xMin, head.yMin = min(head.xMin, x_min), min(head.yMin, y_min)
    head.xMax, head.yMax = max(head.xMax, x_max), max(head.yMax, y_max)
    hhea = ttfont["hhea"]
    hhea.advanceWidthMax = max(hhea.advanceWidthMax, advance)
    hhea.minLeftSideBearing = min(hhea.minLeftSideBearing, x_min)
    hhea.minRightSideBearing = min(hhea.minRightSideBearing, advance - x_max)
    hhea.xMaxExtent = max(hhea.xMaxExtent, x_max)


def _device_advance(advance: int, ppem: int, units_per_em: int) -> int:
    # An uninstructed glyph's advance scales linearly and rounds to whole pixels.
    return min(255, math.floor(advance * ppem / units_per_em + 0.5))


def _fill_other_metrics(ttfont: TTFont, base: str, name: str, box: tuple[int, int, int, int],
                        origins: Mapping[str, float]) -> None:
    """vmtx, VORG, hdmx, LTSH and VDMX entries, which fontTools refuses to compile without (or which
    would clip the alternate); ``origins``: the bases' vertical origins where the font has no VORG."""
    units_per_em = ttfont["head"].unitsPerEm
    x_min, y_min, x_max, y_max = box
    if "vmtx" in ttfont:
        height, top_bearing = ttfont["vmtx"][base]
        if "VORG" in ttfont:
            vorg = ttfont["VORG"]
            origin = vorg.VOriginRecords.get(base, vorg.defaultVertOriginY)
        else:
            origin = origins[base]
        new_bearing = int(round(origin - y_max))
        ttfont["vmtx"][name] = (height, new_bearing)
        if "vhea" in ttfont:
            vhea = ttfont["vhea"]
            vhea.advanceHeightMax = max(vhea.advanceHeightMax, height)
            vhea.minTopSideBearing = min(vhea.minTopSideBearing, new_bearing)
            vhea.minBottomSideBearing = min(vhea.minBottomSideBearing, height - new_bearing - (y_max - y_min))
            vhea.yMaxExtent = max(vhea.yMaxExtent, new_bearing + (y_max - y_min))
    if "VORG" in ttfont:
        records = ttfont["VORG"].VOriginRecords
        if base in records:
            records[name] = records[base]
    if "hdmx" in ttfont:
        hdmx = ttfont["hdmx"]
        advance = ttfont["hmtx"][base][0]
        # fontTools reads each size as a read-only mapping over the old glyph order.
        hdmx.hdmx = {
            ppem: {**{glyph: widths[glyph] for glyph in widths}, name: _device_advance(advance, ppem, units_per_em)}
            for ppem, widths in hdmx.hdmx.items()
        }
    if "LTSH" in ttfont:
        # An unhinted glyph scales linearly from the first pixel size.
        ttfont["LTSH"].yPels[name] = 1
    if "VDMX" in ttfont:
        for group in ttfont["VDMX"].groups:
            for ppem, (top, bottom) in list(group.items()):
                group[ppem] = (
                    max(top, math.ceil(y_max * ppem / units_per_em)),
                    min(bottom, math.floor(y_min * ppem / units_per_em)),
                )


def _explicit_map(ttfont: TTFont, var_map: ot.VarIdxMap | None, existing: list[str]) -> ot.VarIdxMap:
    if var_map is not None:
        return var_map
    # Without a map, glyph ID n uses delta set (0, n): the new glyph would fall past the data.
    fresh = ot.VarIdxMap()
    fresh.mapping = {glyph: index for index, glyph in enumerate(existing)}
    return fresh


def _follow_base_metrics(
    ttfont: TTFont, pairs: Mapping[str, str], existing: list[str], varying: Mapping[str, WrittenMasters]
) -> None:
    """Variable font: each alternate's advance varies like its base's.

    A static alternate (not in ``varying``, keyed by alternate name) keeps one outline: gvar moves
    only its phantom points, as the base's do. A varying one gets gvar tuples from its masters
    (:func:`wai_font.fontio.binary.variation.glyf_variations`) and, where HVAR has side-bearing maps, rows
    of its masters' own side bearings (:func:`wai_font.fontio.binary.variation.side_bearing_indices`).
    """
    axis_tags = [axis.axisTag for axis in ttfont["fvar"].axes]
    if "gvar" in ttfont:
        variations = ttfont["gvar"].variations
        glyf = ttfont["glyf"]
        for base, alt in pairs.items():
            if alt in varying:
                variations[alt] = glyf_variations(axis_tags, varying[alt])
                continue
            point_count = len(glyf[alt].getCoordinates(glyf)[0])
            variations[alt] = [
                TupleVariation(
                    dict(variation.axes),
                    [(0, 0)] * point_count + [delta if delta is not None else (0, 0) for delta in variation.coordinates[-4:]],
                )
                for variation in variations.get(base, [])
            ]
    for tag, advance_map, side_maps in (("HVAR", "AdvWidthMap", ("LsbMap", "RsbMap")), ("VVAR", "AdvHeightMap", ("TsbMap", "BsbMap"))):
        if tag not in ttfont:
            continue
        table = ttfont[tag].table
        mapping = _explicit_map(ttfont, getattr(table, advance_map, None), existing)
        setattr(table, advance_map, mapping)
        has_sides = any(getattr(table, side, None) is not None for side in side_maps)
        bearings = ({alt: side_bearing_indices(table.VarStore, axis_tags, written) for alt, written in varying.items()}
                    if tag == "HVAR" and has_sides else {})
        for side in side_maps:
            side_map = getattr(table, side, None)
            if side_map is not None:
                for base, alt in pairs.items():
                    if alt in bearings:
                        side_map.mapping[alt] = bearings[alt][0 if side == "LsbMap" else 1]
                    else:
                        # The leading side never moves (static outline, or vertical metrics of a
                        # varying one); the trailing one moves with the advance.
                        side_map.mapping[alt] = 0xFFFFFFFF if side in ("LsbMap", "TsbMap") else mapping.mapping[base]
        for base, alt in pairs.items():
            mapping.mapping[alt] = mapping.mapping[base]


def _load_copy(font: FontSource) -> tuple[TTFont, dict[str, bytes]]:
    """A fresh, fully decompiled copy of the input face, and each existing glyf record's own bytes."""
    try:
        data = font.path.read_bytes()
    except OSError as error:
        raise InputFontError(f"Cannot read {font.path} again: {error.strerror}; check that it still exists.") from error
    number = -1 if font.face is None else font.face
    ttfont = TTFont(io.BytesIO(data), fontNumber=number, recalcBBoxes=False)
    glyf_bytes: dict[str, bytes] = {}
    if "glyf" in ttfont:
        # Before any other table is read: gvar's decompiler expands every glyph it counts points of. The
    # Graphite tables and DSIG stay stored bytes (decompile_tables).
        glyf_bytes = {name: glyph.data for name, glyph in ttfont["glyf"].glyphs.items() if hasattr(glyph, "data")}
    decompile_tables(ttfont)
    return ttfont, glyf_bytes


def _restore_glyf_records(ttfont: TTFont, glyf_bytes: Mapping[str, bytes]) -> None:
    glyphs = ttfont["glyf"].glyphs
    for name, data in glyf_bytes.items():
        glyphs[name] = Glyph(data)


def _check_metrics(ttfont: TTFont, name: str, box: tuple[int, int, int, int], warnings: list[str]) -> None:
    if "OS/2" not in ttfont:
        return
    os2 = ttfont["OS/2"]
    if box[3] > os2.usWinAscent or box[1] < -os2.usWinDescent:
        warnings.append(
            f"{name} reaches outside the font's Windows ascent/descent ({os2.usWinAscent}/{os2.usWinDescent}); "
            "Windows clips it there."
        )


def _add_static_glyph(
    ttfont: TTFont, base: str, name: str, contours: list[np.ndarray], outer_clockwise: bool, warnings: list[str]
) -> tuple[int, int, int, int]:
    """Add the alternate with one outline: oriented, its overlaps removed; returns its stored box."""
    path = _skia_path(orient_contours(contours, outer_clockwise))
    if _crossings_exceed(contours, MAX_SELF_CROSSINGS):
        warnings.append(f"{name} crosses itself more than {MAX_SELF_CROSSINGS} times; its overlaps are kept "
                        "(fonts draw them filled), not removed.")
    else:
        units_per_em = ttfont["head"].unitsPerEm
        path = _without_specks(_without_overlaps(path, name, warnings), units_per_em)
        path = settled_path(path, CU2QU_MAX_ERR_EM * units_per_em if "glyf" in ttfont else None,
                            lambda union: _without_specks(union, units_per_em), units_per_em)
    if "glyf" in ttfont:
        return _add_glyf_glyph(ttfont, name, path)
    return _add_cff_glyph(ttfont, base, name, path)


def _alternate_names(font: FontSource, ttfont: TTFont, ranks: Sequence[Sequence[str]], concept: str,
                     known: set[str]) -> list[dict[str, str]]:
    """Base -> glyph name for each rank of candidates: ``B.bear`` first, then ``B.bear.2``, ``B.bear.3``."""
    if "CFF " in ttfont and hasattr(ttfont["CFF "].cff.topDictIndex[0], "ROS"):
        cids = iter(_free_cids(ttfont.getGlyphOrder(), sum(len(bases) for bases in ranks)))
        return [{base: f"cid{next(cids):05d}" for base in bases} for bases in ranks]
    suffix = concept_suffix(concept)
    first = {base: alternate_glyph_name(base, suffix) for base in ranks[0]}
    names = [first] + [{base: candidate_glyph_name(first[base], rank) for base in bases}
                       for rank, bases in enumerate(ranks[1:], start=2)]
    for name in (name for rank in names for name in rank.values()):
        if name in known:
            raise GlyphError(
                f"{font.path.name} already has a glyph {name!r}; use another concept or start from the original font."
            )
    return names


def _add_varying_glyph(
    ttfont: TTFont, base: str, name: str, outline: VaryingOutline
) -> tuple[tuple[int, int, int, int], WrittenMasters]:
    """Add the alternate that varies (glyf points or CFF2 blends); returns its default box and its masters."""
    if "glyf" in ttfont:
        max_error = CU2QU_MAX_ERR_EM * ttfont["head"].unitsPerEm
        glyph, written = varying_glyf_glyph(outline, max_error, name, MAX_TRUETYPE_POINTS)
        return _store_glyf_glyph(ttfont, name, glyph), written
    cff, top, fd_index, private = _cff_private(ttfont, base)
    store = getattr(top, "VarStore", None)
    if store is None:
        raise GlyphError(f"The CFF2 outlines of this font have no variation store, so {name} cannot vary; "
                         "give one outline (its default master).")
    axis_tags = [axis.axisTag for axis in ttfont["fvar"].axes]
    char_string, written = varying_cff2_charstring(outline, axis_tags, store.otVarStore, private, cff.GlobalSubrs)
    return _store_charstring(ttfont, top, fd_index, name, char_string), written


_HOW_TO_VARY = ("An outline varies when it is the SVG `wai-font build` wrote (it keeps the split plan) or comes "
                "with a drawing per master.")


OUTPUT_KINDS: dict[str, dict[str, OutputKind]] = {
    "ttf": {".ttf": "ttf", ".woff": "woff", ".woff2": "woff2"},
    "otf": {".otf": "otf", ".woff": "woff", ".woff2": "woff2"},
}
"""Input outline format -> output extension -> kind: TrueType stays TrueType and CFF stays CFF, either
also as a web font of the same outlines."""


def refuse_output(font: FontSource, output: Path, extensions: str) -> str | None:
    """The sentence for a binary font asked for as a .ttf, .otf or .ufo its outlines are not: nothing is converted."""
    if output.suffix.lower() not in (".ttf", ".otf", ".ufo"):
        return None
    outlines = "TrueType (glyf)" if font.format == "ttf" else font.flavor
    return (f"Output {output} cannot hold the {outlines} outlines of {Path(font.path).name}: wai-font keeps binary "
            f"fonts binary and does not convert outline formats; name the output {extensions}.")


def write_binary_alternates(
    font: FontSource,
    concept: str,
    alternates: Mapping[str, Sequence[np.ndarray] | VaryingOutline],
    output: Path,
    kind: OutputKind,
    *,
    family_name: str | None = None,
    keep_family: bool = False,
    force: bool = False,
    dry_run: bool = False,
    morph_axis: bool = False,
    more: Mapping[str, Sequence[Sequence[np.ndarray] | VaryingOutline]] | None = None,
) -> WriteReport:
    """Write a new binary font holding the alternates (and candidates), in the steps the module docstring lists.

    The binary format's writer in the registry: :func:`wai_font.fontio.writing.write_alternates` has
    checked the output kind (``kind``) and the morph axis, made one-master outlines static and left out
    empty entries of ``more``. Arguments and errors as there; each step below refuses before anything
    is written, and the file appears only once the whole font has compiled.
    """
    more = more or {}
    _refuse_graphite_only(font)
    check_output_path(font.path, output, force)
    new_family = _new_family(font, concept, family_name, keep_family)
    ranks, varying, contours = _ranked_outlines(font, alternates, more, morph_axis)
    ttfont, glyf_bytes = _load_copy(font)
    if morph_axis:
        add_morph_axis(ttfont)
    existing = _checked_against_font(font, ttfont, alternates, ranks, varying, more)
    rank_names = _alternate_names(font, ttfont, [list(rank) for rank in ranks], concept, set(existing))
    new_names = [name for rank in rank_names for name in rank.values()]

    warnings: list[str] = []
    _store_glyph_names(ttfont, font, existing, new_names, warnings)
    ttfont.setGlyphOrder(existing + new_names)
    written = _add_glyphs(ttfont, font, rank_names, varying, contours, warnings)
    _follow_axes(ttfont, font, rank_names, existing, new_names, written, warnings)
    _drop_empty_tables(ttfont, font, warnings)
    _warn_about_graphite(ttfont, font, warnings)
    merge = _add_features(ttfont, font, concept, rank_names, more, warnings)
    _inherit_positioning(ttfont, rank_names, warnings)
    _finish_tables(ttfont, new_family, glyf_bytes)
    data = compiled_bytes(ttfont, kind, output)
    _save(output, data, dry_run, new_names)
    return WriteReport(
        output=str(output),
        feature_tag=merge.feature_tag,
        alternates=dict(rank_names[0]),
        salt_index=dict(merge.salt_index),
        warnings=tuple(warnings),
        candidates=dict(merge.candidate_salt_index),
    )


def _refuse_graphite_only(font: FontSource) -> None:
    """Step: refuse a font laid out by Graphite alone, where no reader would see an alternate.

    Raises:
        InputFontError: the font has Graphite tables and no GSUB (SIL's Awami Nastaliq).
    """
    ttfont = font.ttfont
    if ttfont is not None and "Silf" in ttfont and "GSUB" not in ttfont:
        raise InputFontError(
            f"{font.path.name} is laid out by Graphite alone (Silf, no GSUB): Graphite renderers never apply the "
            "ssNN or salt wai-font adds and OpenType shapers do not lay its text out as designed, so no reader "
            "would see an alternate; use a build of the font with OpenType layout (GSUB)."
        )


def _new_family(font: FontSource, concept: str, family_name: str | None, keep_family: bool) -> str | None:
    """Step: the family the output is renamed to (:func:`output_family`), or None; the input's markers say
    whether wai-font wrote it already."""
    return output_family(font.family, concept, family_name=family_name, keep_family=keep_family,
                         written_by_wai_font=font.ttfont is not None and written_by_wai_font(font.ttfont),
                         earlier_concepts=earlier_concepts(font.ttfont) if font.ttfont is not None else ())


def _ranked_outlines(
    font: FontSource,
    alternates: Mapping[str, Sequence[np.ndarray] | VaryingOutline],
    more: Mapping[str, Sequence[Sequence[np.ndarray] | VaryingOutline]],
    morph_axis: bool,
) -> tuple[list[Mapping[str, Sequence[np.ndarray] | VaryingOutline]], list[dict[str, VaryingOutline]],
           list[dict[str, list[np.ndarray]]]]:
    """Step: the outlines by rank, each rank's varying ones, and each rank's static ones checked (:func:`_validated`).

    Rank 1 is the alternates; rank k + 1 holds each base's k-th further candidate.

    Raises:
        GlyphError: no alternates; candidates for a base without an alternate; a candidate of several
            masters for a static font; a static outline a font cannot store.
    """
    if not alternates:
        raise GlyphError("No alternates were given; name at least one glyph.")
    for base in more:
        if base not in alternates:
            raise GlyphError(f"Candidates were given for {base!r} but no alternate; give its alternate first.")
    # Rank 1 is the alternate; rank k + 1 holds each base's k-th further candidate.
    ranks = [alternates] + [{base: static_or_varying(font, {base: outlines[k]}, morph_axis)[base]
                             for base, outlines in more.items() if len(outlines) > k}
                            for k in range(max((len(outlines) for outlines in more.values()), default=0))]
    varying = [{base: outline for base, outline in rank.items() if isinstance(outline, VaryingOutline)} for rank in ranks]
    contours = [{base: _validated(base, outline) for base, outline in rank.items() if base not in moving}
                for rank, moving in zip(ranks, varying)]
    return ranks, varying, contours


def _checked_against_font(
    font: FontSource,
    ttfont: TTFont,
    alternates: Mapping[str, object],
    ranks: Sequence[Mapping[str, object]],
    varying: Sequence[Mapping[str, VaryingOutline]],
    more: Mapping[str, object],
) -> list[str]:
    """Step: the copy's glyph order, once the request fits the font.

    Raises:
        GlyphError: a varying outline whose masters a font cannot store or that does not fit the font's
            masters (:func:`check_varying_outline`); a base glyph the font lacks.
        InputFontError: the new glyphs would take the font past :data:`MAX_GLYPHS`.
    """
    existing = list(ttfont.getGlyphOrder())
    known = set(existing)
    axis_tags = [axis.axisTag for axis in ttfont["fvar"].axes] if "fvar" in ttfont else []
    for base, outline in (item for moving in varying for item in moving.items()):
        for master in outline.masters:
            _validated(base, master.contours)
        check_varying_outline(font.path.name, base, outline, axis_tags)
    for base in alternates:
        if base not in known:
            raise GlyphError(f"{font.path.name} has no glyph {base!r}; run `wai-font inspect {font.path}` to see the font.")
    added = sum(len(rank) for rank in ranks)
    if len(existing) + added > MAX_GLYPHS:
        raise InputFontError(
            f"{font.path.name} has {len(existing)} glyphs and OpenType allows {MAX_GLYPHS}; "
            f"{added} new glyphs do not fit, use a subset of the font" + (" or fewer candidates." if more else ".")
        )
    return existing


def _store_glyph_names(ttfont: TTFont, font: FontSource, existing: Sequence[str], new_names: Sequence[str],
                       warnings: list[str]) -> None:
    """Step: ``post`` format 3 (no glyph names) becomes format 2, so shapers and tools see the names, where they fit."""
    # CFF keeps names in its charset (and OTS rejects post 2 beside it); glyf and CFF2 need post 2.
    if ttfont["post"].formatType == 3.0 and "CFF " not in ttfont and len(existing) + len(new_names) > MAX_POST2_NAMES:
        warnings.append(f"{font.path.name} stores no glyph names (post format 3) and has too many glyphs for "
                        "format 2; the alternates are reached by glyph id, and tools show them as glyphNNNNN.")
    if ttfont["post"].formatType == 3.0 and "CFF " not in ttfont and len(existing) + len(new_names) <= MAX_POST2_NAMES:
        post = ttfont["post"]
        post.formatType = 2.0
        post.extraNames = []
        post.mapping = {}


def _add_glyphs(
    ttfont: TTFont,
    font: FontSource,
    rank_names: Sequence[Mapping[str, str]],
    varying: Sequence[Mapping[str, VaryingOutline]],
    contours: Sequence[Mapping[str, list[np.ndarray]]],
    warnings: list[str],
) -> dict[str, WrittenMasters]:
    """Step: every new glyph in the glyph order's order: its outline (static or varying), the base's advance,
    its side bearing, and the aggregates and other metrics it widens. Returns the varying ones' masters."""
    outer_clockwise = "glyf" in ttfont
    written: dict[str, WrittenMasters] = {}
    bases = list(dict.fromkeys(base for pairs in rank_names for base in pairs))
    origins = _vertical_origins(font, bases) if "vmtx" in ttfont and "VORG" not in ttfont else {}
    for pairs, moving, fixed in zip(rank_names, varying, contours):
        for base, name in pairs.items():
            if base in moving:
                box, written[name] = _add_varying_glyph(ttfont, base, name, moving[base])
            else:
                box = _add_static_glyph(ttfont, base, name, fixed[base], outer_clockwise, warnings)
            advance = ttfont["hmtx"][base][0]
            ttfont["hmtx"][name] = (advance, box[0])
            _widen_aggregates(ttfont, advance, box)
            _fill_other_metrics(ttfont, base, name, box, origins)
            _check_metrics(ttfont, name, box, warnings)
    return written


def _follow_axes(
    ttfont: TTFont,
    font: FontSource,
    rank_names: Sequence[Mapping[str, str]],
    existing: list[str],
    new_names: Sequence[str],
    written: Mapping[str, WrittenMasters],
    warnings: list[str],
) -> None:
    """Step, variable fonts only: each alternate's advance varies like its base's (:func:`_follow_base_metrics`),
    and the report names the alternates whose outlines stay the same at every axis position."""
    if "fvar" not in ttfont:
        return
    for pairs in rank_names:
        _follow_base_metrics(ttfont, pairs, existing, written)
    static = [name for name in new_names if name not in written]
    if len(static) == len(new_names):
        warnings.append(
            f"{font.path.name} is a variable font: the alternates' outlines stay the same at every axis position; "
            f"only their advances follow the base glyphs. {_HOW_TO_VARY}"
        )
    elif static:
        warnings.append(
            f"{font.path.name} is a variable font: {', '.join(static)} stay the same at every axis position; "
            f"only their advances follow the base glyphs. {_HOW_TO_VARY}"
        )


def _drop_empty_tables(ttfont: TTFont, font: FontSource, warnings: list[str]) -> None:
    """Step: leave out the tables the input stores with no bytes, which browsers reject."""
    # A zero-length table holds nothing, and OTS (every browser) rejects the whole font for it (Nanum
    # Gothic's empty VTT source table TSI3): dropping it loses nothing and makes the font load.
    # On the bytes as read; loca is skipped, as a WOFF2 stores it inside glyf (its directory says length 0).
    empty = sorted(tag for tag in ttfont.reader.keys() if tag != "loca" and len(ttfont.reader[tag]) == 0)
    for tag in empty:
        del ttfont[tag]
    if empty:
        warnings.append(f"{font.path.name} has empty tables ({', '.join(empty)}) that browsers reject; the new font "
                        "leaves them out.")


def _warn_about_graphite(ttfont: TTFont, font: FontSource, warnings: list[str]) -> None:
    """Step: say that Graphite renderers, which keep the font's own rules, never show the alternates."""
    graphite = [tag for tag in GRAPHITE_TABLES if tag in ttfont]
    if graphite:
        warnings.append(
            f"{font.path.name} also shapes with Graphite ({', '.join(graphite)}): Graphite renderers keep the "
            "font's own Graphite rules and never show the alternates; OpenType shapers do."
        )


def _add_features(
    ttfont: TTFont,
    font: FontSource,
    concept: str,
    rank_names: Sequence[Mapping[str, str]],
    more: Mapping[str, object],
    warnings: list[str],
) -> FeatureMerge:
    """Step: the stylistic set, salt and aalt that reach the alternates and their candidates, merged into GSUB
    (:func:`add_alternate_features`), with what HarfBuzz makes of them."""
    more_names = {base: [pairs[base] for pairs in rank_names[1:] if base in pairs] for base in more}
    merge = add_alternate_features(ttfont, rank_names[0], concept, more=more_names)
    warnings.extend(getattr(merge, "warnings", ()))
    if merge.feature_tag is None:
        warnings.append(
            f"All twenty stylistic sets (ss01-ss20) are taken in {font.path.name}; the alternates are reachable "
            "through salt only."
        )
    return merge


def _inherit_positioning(ttfont: TTFont, rank_names: Sequence[Mapping[str, str]], warnings: list[str]) -> None:
    """Step: each new glyph kerns, takes marks and has the GDEF classes of its base (:func:`inherit_positioning`)."""
    for pairs in rank_names:  # each call appends its glyphs after those of the calls before, as they are ordered
        warnings.extend(inherit_positioning(ttfont, pairs))


def _finish_tables(ttfont: TTFont, new_family: str | None, glyf_bytes: Mapping[str, bytes]) -> None:
    """Step: the family renamed, DSIG (invalid after any edit) dropped, every existing glyf record put back as read."""
    if new_family is not None:
        rename_binary(ttfont, new_family)
    if "DSIG" in ttfont:
        del ttfont["DSIG"]
    if "glyf" in ttfont:
        _restore_glyf_records(ttfont, glyf_bytes)


def compiled_bytes(ttfont: TTFont, kind: OutputKind, output: Path) -> bytes:
    """Step: the whole font compiled in memory, wrapped as WOFF/WOFF2 when the output's extension says so.

    Raises:
        OutputError: fontTools cannot compile it (a wai-font bug); nothing is written.
    """
    # A WOFF/WOFF2 input is read unwrapped; the output's extension alone says whether to wrap it.
    ttfont.flavor = kind if kind in ("woff", "woff2") else None
    buffer = io.BytesIO()
    try:
        ttfont.save(buffer)
    except Exception as error:  # a compile failure is a bug; say where, write nothing
        raise OutputError(f"Could not compile the new font for {output}: {error}; nothing was written.") from error
    return buffer.getvalue()


def _save(output: Path, data: bytes, dry_run: bool, new_names: Sequence[str]) -> None:
    """Step: the file appears atomically (:func:`atomic_write_bytes`); a dry run writes nothing."""
    if dry_run:
        log.debug("dry run: %s would be written with %s", output, ", ".join(new_names))
    else:
        atomic_write_bytes(output, data)
        log.debug("wrote %s with %s", output, ", ".join(new_names))

"""Variation in a binary font: a glyph's masters read from gvar or CFF2, alternates written to vary like them.

A variable font stores one outline (the *default master*) and, per glyph, deltas that move its points
towards other *masters*: places in the design space, in normalised coordinates (each axis -1..1, 0 at
its default, after ``avar``), where the designer drew the glyph. TrueType keeps the deltas in ``gvar``
(one TupleVariation per region, its peak is the master's location); CFF2 keeps them inside each
charstring (``blend`` operators whose deltas belong to the regions of one ``VarData`` of the CFF2
variation store, picked by ``vsindex``). Between masters a renderer interpolates, so an outline varies
only if every master has the same points: the masters are *point-compatible*.

Reading (:func:`read_glyph_masters`): the glyph is drawn at the default and at the peak of every
region its variations use, through the reader's decomposing path, so each master comes out in the
same closed-cubic form as :func:`wai_font.fontio.glyphs.read_glyph` (the default master *is* that
outline). The reader drops zero-length segments; whether a segment has zero length can differ from
master to master, so the choice is made once, on the default master, and applied to all of them
(:class:`~wai_font.fontio.pens.MasterContourPen`, :func:`~wai_font.fontio.pens.compatible_contours`).
The axes a ``--location`` is normalised against are ``fvar``'s and ``avar``'s (:func:`binary_axes`;
the arithmetic is :mod:`wai_font.fontio.location`'s).

Writing (:func:`varying_glyf_glyph`, :func:`glyf_variations`, :func:`varying_cff2_charstring`,
:func:`side_bearing_indices`): every decision the static writer takes from geometry is taken once, on
the default master, and applied to every master alike, so no step can give one master other points:

* direction: each contour's outer/hole role is decided on the default master by nesting
  (:func:`wai_font.fontio.segments.reversals`), and the same contours are reversed in every master;
* overlaps are kept (removing them would give each master its own structure); a TrueType glyph says so
  with the ``OVERLAP_SIMPLE`` flag on its first point, as fontmake does;
* a segment becomes a line only where it is straight in every master, and curves become quadratics
  with the multi-master form of cu2qu (``curves_to_quadratic``), which gives every master the same
  number of off-curve points;
* every master's points are rounded to font units, and the deltas are the ``VariationModel`` of the
  masters' locations applied to the rounded points (``gvar`` tuples, or CFF2 ``blend`` arguments over a
  ``VarData`` that holds exactly the model's regions, reused when the store has one).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from fontTools.cffLib import maxStackLimit
from fontTools.cffLib.specializer import commandsToProgram, specializeCommands
from fontTools.cu2qu import curves_to_quadratic
from fontTools.cu2qu.errors import Error as Cu2QuError
from fontTools.misc.fixedTools import floatToFixedToFloat
from fontTools.misc.psCharStrings import T2CharString
from fontTools.misc.roundTools import otRound
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.recordingPen import DecomposingRecordingPen
from fontTools.ttLib import TTFont
from fontTools.ttLib.tables import otTables as ot
from fontTools.ttLib.tables import ttProgram
from fontTools.ttLib.tables._g_l_y_f import Glyph, GlyphCoordinates, flagOnCurve, flagOverlapSimple
from fontTools.ttLib.tables.TupleVariation import TupleVariation
from fontTools.varLib.models import VariationModel

from wai_font.errors import GlyphError, InputFontError, WaiFontError
from wai_font.fontio.glyphs import read_glyph
from wai_font.fontio.location import location_label
from wai_font.fontio.pens import MasterContourPen, OutlineTooLargeError, compatible_contours
from wai_font.fontio.segments import cubic_segments, is_line, reversals, reversed_contour
from wai_font.fontio.types import Axis, AxisLocation, FontSource, MasterOutline, VaryingOutline

F2DOT14_STEP = 1.0 / 16384
"""Normalised coordinates are stored as F2Dot14: two locations closer than this are the same."""
MAX_VAR_DATA_ITEMS = 0xFFFF
"""An ItemVariationStore's VarData holds at most this many delta rows (16-bit inner indices)."""


# Axes ----------------------------------------------------------------------------------------------


def binary_axes(font: FontSource) -> tuple[list[Axis], dict[str, dict[float, float]]]:
    """The font's ``fvar`` axes (user coordinates) and ``avar`` maps (normalised -> normalised); none when static."""
    ttfont = font.ttfont
    if ttfont is None or "fvar" not in ttfont:
        return [], {}
    axes = [(axis.axisTag, axis.minValue, axis.defaultValue, axis.maxValue) for axis in ttfont["fvar"].axes]
    maps = dict(ttfont["avar"].segments) if "avar" in ttfont else {}
    return axes, maps


# Reading -------------------------------------------------------------------------------------------


def _glyph_variation_locations(ttfont: TTFont, name: str) -> list[AxisLocation]:
    """The peaks of the regions the glyph's variations use (a glyf composite: all its components')."""
    peaks: list[AxisLocation] = []
    if "glyf" in ttfont:
        variations = ttfont["gvar"].variations if "gvar" in ttfont else {}
        glyf = ttfont["glyf"]
        pending, seen = [name], set()
        while pending:
            glyph_name = pending.pop()
            if glyph_name in seen:
                continue
            seen.add(glyph_name)
            for variation in variations.get(glyph_name, []):
                peaks.append(tuple(sorted((tag, peak) for tag, (_, peak, _) in variation.axes.items() if peak != 0)))
            glyph = glyf[glyph_name]
            if glyph.isComposite():
                pending.extend(component.glyphName for component in glyph.components)
        return peaks
    if "CFF2" not in ttfont:
        return peaks  # CFF (version 1) charstrings cannot vary
    top = ttfont["CFF2"].cff.topDictIndex[0]
    store = getattr(top, "VarStore", None)
    if store is None:
        return peaks
    store = store.otVarStore
    char_string = top.CharStrings[name]
    char_string.decompile()
    vsindex = getattr(char_string.private, "vsindex", 0) or 0
    program = char_string.program
    for index, token in enumerate(program):
        if token == "vsindex" and index > 0:
            vsindex = int(program[index - 1])
    if not 0 <= vsindex < len(store.VarData):
        return peaks
    tags = [axis.axisTag for axis in ttfont["fvar"].axes]
    for region_index in store.VarData[vsindex].VarRegionIndex:
        region = store.VarRegionList.Region[region_index]
        peaks.append(tuple(sorted(
            (tag, axis.PeakCoord) for tag, axis in zip(tags, region.VarRegionAxis) if axis.PeakCoord != 0)))
    return peaks


def read_glyph_masters(font: FontSource, name: str) -> VaryingOutline:
    """Glyph ``name`` at each of its masters, point-compatible, the default master first.

    A static font (or a glyph that does not vary) gives one master, the default. A variable TTF gives
    the default and the peak of every ``gvar`` tuple of the glyph (a composite: of every glyph it
    uses); a CFF2 font the peaks of the regions of the ``VarData`` its charstring's ``vsindex`` picks.
    Each master is drawn with its components decomposed, as :func:`read_glyph` draws the default,
    and has the advance the font gives the glyph there (``HVAR``, else the phantom points). The binary
    format's :attr:`~wai_font.fontio.registry.FormatHandler.glyph_masters`.

    Raises:
        GlyphError: what :func:`read_glyph` raises, and masters that are not point-compatible.
        InputFontError: a master's outline data is damaged.
    """
    default = read_glyph(font, name)
    default_master = MasterOutline(location=(), contours=default.contours, advance=float(default.advance))
    ttfont = font.ttfont
    if ttfont is None or "fvar" not in ttfont:
        return VaryingOutline(masters=(default_master,))
    others = sorted({peak for peak in _glyph_variation_locations(ttfont, name) if peak})
    if not others:
        return VaryingOutline(masters=(default_master,))
    locations: list[AxisLocation] = [(), *others]
    raws, advances = [], []
    try:
        for location in locations:
            glyphs = ttfont.getGlyphSet(location=dict(location), normalized=True) if location else ttfont.getGlyphSet()
            pen = MasterContourPen()
            decomposer = DecomposingRecordingPen(glyphs, reverseFlipped=True)
            glyphs[name].draw(decomposer)
            decomposer.replay(pen)
            raws.append(pen.raw)
            advances.append(float(glyphs[name].width))
    except OutlineTooLargeError as error:
        raise GlyphError(f"Glyph {name!r} in {font.path.name} {error}; choose a simpler glyph.") from error
    except WaiFontError:
        raise
    except Exception as error:  # fontTools raises many kinds for damaged variation data
        raise InputFontError(
            f"Glyph {name!r} in {font.path.name} cannot be read at every master: its variation data is damaged "
            f"({type(error).__name__}: {error}); fix or regenerate the font."
        ) from error
    masters = compatible_contours(font, name, locations, raws)
    for location, contours in zip(locations, masters):
        if not all(np.isfinite(contour).all() for contour in contours):
            raise InputFontError(
                f"Glyph {name!r} in {font.path.name} has a coordinate that is not a finite number at "
                f"{location_label(location)}; fix the font."
            )
    return VaryingOutline(masters=(default_master, *(
        MasterOutline(location=location, contours=contours, advance=advance)
        for location, contours, advance in zip(locations[1:], masters[1:], advances[1:])
    )))


# Writing -------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class WrittenMasters:
    """A varying alternate as written: what gvar and HVAR need after its glyph is stored."""

    locations: tuple[AxisLocation, ...]
    """Each master's location, the default first."""
    points: tuple[np.ndarray, ...]
    """glyf: each master's rounded TrueType points, ``(n, 2)``; CFF2: each master's rounded cubic points."""
    boxes: tuple[tuple[float, float, float, float], ...]
    """Each master's bounding box as the format stores it (glyf: the points', CFF2: the curves')."""
    advances: tuple[int, ...]
    """Each master's advance width, rounded."""


def check_varying_outline(font_name: str, base: str, outline: VaryingOutline, axis_tags: Sequence[str]) -> None:
    """Refuse a varying outline the font cannot hold: the checks :class:`VaryingOutline` promises.

    Raises:
        GlyphError: the first master is not at the default, a location names an axis the font lacks or
            lies outside -1..1, two masters share a location, or the masters' contours differ in shape.
    """
    masters = outline.masters
    if any(value != 0 for _, value in masters[0].location):
        raise GlyphError(f"The new outline for {base!r} starts with the master at {location_label(masters[0].location)}; "
                         "the first master must be the default (location ()).")
    known = set(axis_tags)
    seen: set[AxisLocation] = set()
    shape = [np.shape(contour) for contour in masters[0].contours]
    for master in masters:
        for tag, value in master.location:
            if tag not in known or not -1.0 <= value <= 1.0:
                raise GlyphError(
                    f"The new outline for {base!r} has a master at {location_label(master.location)}, outside "
                    f"{font_name}'s design space (axes {', '.join(axis_tags)}, each -1..1 normalised); give masters "
                    "at the font's own locations (read_glyph_masters)."
                )
        place = tuple(sorted((tag, value) for tag, value in master.location if value != 0))
        if place in seen:
            raise GlyphError(f"The new outline for {base!r} has two masters at {location_label(master.location)}; "
                             "give each location once.")
        seen.add(place)
        other = [np.shape(contour) for contour in master.contours]
        if other != shape:
            raise GlyphError(
                f"The new outline for {base!r}: its masters are not point-compatible (the default has contours "
                f"{[s[0] // 3 for s in shape]} segments long, the master at {location_label(master.location)} "
                f"{[s[0] // 3 for s in other]}); every master needs the same contours and segments."
            )


def _oriented_masters(outline: VaryingOutline, outer_clockwise: bool) -> list[list[np.ndarray]]:
    """Every master's contours, each reversed where the default master's same contour is reversed."""
    default = [np.asarray(contour, dtype=np.float64) for contour in outline.default.contours]
    flips = reversals(default, outer_clockwise)
    return [
        [reversed_contour(np.asarray(contour, dtype=np.float64)) if flip else np.asarray(contour, dtype=np.float64)
         for contour, flip in zip(master.contours, flips)]
        for master in outline.masters
    ]


def _round(points: np.ndarray) -> np.ndarray:
    # Half up, as fontTools' otRound rounds every coordinate it compiles.
    return np.floor(points + 0.5)


def _line_everywhere(segments: np.ndarray, index: int) -> bool:
    """Whether segment ``index`` is straight in every master. Shape: segments (masters, k, 4, 2)."""
    return all(is_line(*master[index]) for master in segments)


def varying_glyf_glyph(
    outline: VaryingOutline, max_error: float, glyph_name: str, max_points: int
) -> tuple[Glyph, WrittenMasters]:
    """The TrueType glyph of the default master and every master's rounded points, all alike in structure.

    Outer contours run clockwise, holes counter-clockwise (decided on the default master); segments
    straight in every master are lines, the rest quadratics within ``max_error`` font units of every
    master's cubic; overlaps are kept and flagged (``OVERLAP_SIMPLE``).

    Raises:
        GlyphError: the quadratic outline needs more than ``max_points`` points, or cu2qu finds no
            common quadratic for a segment.
    """
    masters = _oriented_masters(outline, outer_clockwise=True)
    count = len(masters)
    points: list[list[tuple[float, float]]] = [[] for _ in range(count)]
    on_curve: list[bool] = []
    end_points: list[int] = []
    for contour_index in range(len(masters[0])):
        segments = np.stack([cubic_segments(master[contour_index]) for master in masters])
        for index in range(segments.shape[1]):
            if _line_everywhere(segments, index):
                for master_points, master in zip(points, segments):
                    master_points.append(tuple(master[index, 0]))
                on_curve.append(True)
                continue
            try:
                splines = curves_to_quadratic([master[index].tolist() for master in segments], [max_error] * count,
                                              all_quadratic=True)
            except Cu2QuError as error:
                raise GlyphError(f"{glyph_name} has a curve no quadratic spline follows in every master ({error}); "
                                 "smooth the outline.") from error
            for master_points, spline in zip(points, splines):
                master_points.extend(spline[:-1])
            on_curve.extend([True] + [False] * (len(splines[0]) - 2))
        end_points.append(len(on_curve) - 1)
    if len(on_curve) > max_points:
        raise GlyphError(f"{glyph_name} needs {len(on_curve)} TrueType points once its curves are quadratic, and a "
                         f"glyph holds at most {max_points}; simplify the outline (e.g. --simplify 0.002).")
    rounded = [_round(np.asarray(master, dtype=np.float64)) for master in points]
    glyph = Glyph()
    glyph.numberOfContours = len(end_points)
    glyph.endPtsOfContours = end_points
    glyph.coordinates = GlyphCoordinates(rounded[0].astype(int).tolist())
    flags = bytearray(flagOnCurve if on else 0 for on in on_curve)
    # The contours may overlap (they are not merged, see the module docstring); rasterizers that
    # anti-alias per contour need to know, and fontmake sets the same bit for the same reason.
    flags[0] |= flagOverlapSimple
    glyph.flags = flags
    glyph.program = ttProgram.Program()
    glyph.program.fromBytecode(b"")
    boxes = tuple((float(p[:, 0].min()), float(p[:, 1].min()), float(p[:, 0].max()), float(p[:, 1].max()))
                  for p in rounded)
    written = WrittenMasters(
        locations=tuple(master.location for master in outline.masters),
        points=tuple(rounded),
        boxes=boxes,
        advances=tuple(otRound(master.advance) for master in outline.masters),
    )
    return glyph, written


def _model(axis_tags: Sequence[str], locations: Sequence[AxisLocation]) -> VariationModel:
    places = [{tag: value for tag, value in location if value != 0} for location in locations]
    return VariationModel(places, axisOrder=list(axis_tags))


def glyf_variations(axis_tags: Sequence[str], written: WrittenMasters) -> list[TupleVariation]:
    """gvar tuples that move the default master's points (and phantom points) to every other master.

    The phantom points carry the advance: the left one stays at the origin, the right one at each
    master's advance; the vertical ones do not move.
    """
    model = _model(axis_tags, written.locations)
    values = [
        np.vstack([points, [[0.0, 0.0], [float(advance), 0.0], [0.0, 0.0], [0.0, 0.0]]])
        for points, advance in zip(written.points, written.advances)
    ]
    deltas = model.getDeltas(values, round=_round)
    variations = []
    for support, delta in zip(model.supports[1:], deltas[1:]):
        if not delta.any():
            continue
        variations.append(TupleVariation(dict(support), [tuple(map(int, point)) for point in delta]))
    return variations


def _region_axes(axis_tags: Sequence[str], support: Mapping[str, tuple[float, float, float]]) -> list[tuple[float, float, float]]:
    return [tuple(floatToFixedToFloat(value, 14) for value in support.get(tag, (0.0, 0.0, 0.0))) for tag in axis_tags]


def _region_indices(store: ot.VarStore, axis_tags: Sequence[str], supports: Sequence[Mapping]) -> list[int]:
    """The store's region index for each support, appending the regions it lacks."""
    regions = store.VarRegionList
    existing = [[(axis.StartCoord, axis.PeakCoord, axis.EndCoord) for axis in region.VarRegionAxis]
                for region in regions.Region]
    indices = []
    for support in supports:
        wanted = _region_axes(axis_tags, support)
        for index, axes in enumerate(existing):
            if len(axes) == len(wanted) and all(
                abs(a - b) < F2DOT14_STEP / 2 for have, want in zip(axes, wanted) for a, b in zip(have, want)
            ):
                indices.append(index)
                break
        else:
            region = ot.VarRegion()
            region.VarRegionAxis = []
            for start, peak, end in wanted:
                axis = ot.VarRegionAxis()
                axis.StartCoord, axis.PeakCoord, axis.EndCoord = start, peak, end
                region.VarRegionAxis.append(axis)
            regions.Region.append(region)
            existing.append(wanted)
            indices.append(len(regions.Region) - 1)
    regions.RegionCount = len(regions.Region)
    regions.RegionAxisCount = len(axis_tags)
    return indices


def _var_data(store: ot.VarStore, regions: Sequence[int], rows: int) -> int:
    """Index of a VarData over exactly ``regions`` (any order) with room for ``rows`` more rows; appended if none."""
    for index, data in enumerate(store.VarData):
        if sorted(data.VarRegionIndex) == sorted(regions) and len(data.Item) + rows <= MAX_VAR_DATA_ITEMS:
            return index
    data = ot.VarData()
    data.VarRegionIndex = list(regions)
    data.VarRegionCount = len(regions)
    data.Item = []
    data.ItemCount = 0
    data.NumShorts = 0
    store.VarData.append(data)
    store.VarDataCount = len(store.VarData)
    return len(store.VarData) - 1


def _in_data_order(data: ot.VarData, regions: Sequence[int], deltas: Sequence) -> list:
    """``deltas`` (one per region of ``regions``) reordered to the VarData's own region order."""
    position = {region: index for index, region in enumerate(regions)}
    return [deltas[position[region]] for region in data.VarRegionIndex]


def side_bearing_indices(
    store: ot.VarStore, axis_tags: Sequence[str], written: WrittenMasters
) -> tuple[int, int]:
    """Variation indices (``outer << 16 | inner``) of the alternate's left and right side bearings.

    The bearings are the masters' own (``xMin``, ``advance - xMax``), stored as two rows of a VarData
    of ``store`` (an HVAR's) over the masters' regions.
    """
    model = _model(axis_tags, written.locations)
    regions = _region_indices(store, axis_tags, model.supports[1:])
    outer = _var_data(store, regions, 2)
    data = store.VarData[outer]
    indices = []
    for values in ([box[0] for box in written.boxes],
                   [advance - box[2] for advance, box in zip(written.advances, written.boxes)]):
        deltas = model.getDeltas([float(value) for value in values], round=otRound)
        data.Item.append(_in_data_order(data, regions, deltas[1:]))
        indices.append((outer << 16) | (len(data.Item) - 1))
    data.ItemCount = len(data.Item)
    data.calculateNumShorts()
    return indices[0], indices[1]


def _curve_box(contours: Sequence[np.ndarray]) -> tuple[float, float, float, float]:
    pen = BoundsPen(None)
    for contour in contours:
        segments = cubic_segments(contour)
        pen.moveTo(tuple(segments[0, 0]))
        for _, c1, c2, p1 in segments:
            pen.curveTo(tuple(c1), tuple(c2), tuple(p1))
        pen.closePath()
    return pen.bounds if pen.bounds is not None else (0.0, 0.0, 0.0, 0.0)


def varying_cff2_charstring(
    outline: VaryingOutline, axis_tags: Sequence[str], store: ot.VarStore, private, global_subrs
) -> tuple[T2CharString, WrittenMasters]:
    """A CFF2 charstring whose coordinates blend from the default master to every other one.

    Outer contours run counter-clockwise (CFF's convention, decided on the default master). The
    blends use a VarData of the CFF2 variation store ``store`` over the masters' regions (``vsindex``
    picks it; one that holds the same regions is reused, else the regions and a VarData are added).
    """
    masters = _oriented_masters(outline, outer_clockwise=False)
    rounded = [[_round(contour) for contour in master] for master in masters]
    model = _model(axis_tags, [master.location for master in outline.masters])
    regions = _region_indices(store, axis_tags, model.supports[1:])
    vsindex = _var_data(store, regions, 0)
    data = store.VarData[vsindex]
    # One operator per segment, its arguments per master: relative moves in rounded font units.
    operators: list[str] = []
    arguments: list[list[np.ndarray]] = []
    current = [np.zeros(2) for _ in rounded]
    for contour_index in range(len(rounded[0])):
        segments = np.stack([cubic_segments(master[contour_index]) for master in rounded])
        operators.append("rmoveto")
        arguments.append([segment[0, 0] - start for segment, start in zip(segments, current)])
        count = segments.shape[1]
        # The next contour's move starts from the last point drawn (a charstring does not return to
        # the start when it closes a contour).
        current = [master[0, 0] for master in segments]
        for index in range(count):
            straight = _line_everywhere(segments, index)
            if straight and index == count - 1:
                break  # the contour closes with this line anyway
            if straight:
                operators.append("rlineto")
                arguments.append([master[index, 3] - master[index, 0] for master in segments])
            else:
                operators.append("rrcurveto")
                arguments.append([np.diff(master[index], axis=0).reshape(-1) for master in segments])
            current = [master[index, 3] for master in segments]
    sizes = [len(args[0]) for args in arguments]
    flat = [np.concatenate([args[m] for args in arguments]) for m in range(len(rounded))]
    deltas = model.getDeltas(flat, round=_round)
    ordered = _in_data_order(data, regions, deltas[1:])
    commands = []
    offset = 0
    for operator, size in zip(operators, sizes):
        values = []
        for position in range(offset, offset + size):
            default = int(deltas[0][position])
            region_deltas = [int(delta[position]) for delta in ordered]
            values.append([default, *region_deltas, 1] if any(region_deltas) else default)
        commands.append((operator, values))
        offset += size
    commands = specializeCommands(commands, generalizeFirst=False, maxstack=maxStackLimit)
    program = [vsindex, "vsindex", *commandsToProgram(commands)]
    char_string = T2CharString(program=program, private=private, globalSubrs=global_subrs)
    written = WrittenMasters(
        locations=tuple(master.location for master in outline.masters),
        points=tuple(np.concatenate(master) for master in rounded),
        boxes=tuple(_curve_box(master) for master in rounded),
        advances=tuple(otRound(master.advance) for master in outline.masters),
    )
    return char_string, written

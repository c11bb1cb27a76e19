"""Reading a designspace: the document and its master UFOs opened as one font, a glyph read at every master.

:func:`open_designspace` parses the ``.designspace`` (fontTools.designspaceLib), refuses what wai-font
cannot vary along (no axes or sources, a discrete axis, no source at the default location, a default
that is a layer) and opens each master's UFO once (:func:`wai_font.fontio.ufo.reader.open_ufo`), however
many sources name it. The result is a :class:`~wai_font.fontio.types.FontSource` of format
``designspace``: its ``ufo`` is the default master (the source at every axis's default), so everything
that reads one glyph (names, cmap, outlines, metrics) reads the default drawing, and its ``designspace``
holds every master (:class:`~wai_font.fontio.designspace.masters.DesignspaceMasters`, with each
master's normalised location and the axes' ``avar``-style maps, :func:`designspace_axes`).

:func:`designspace_glyph_masters` returns one glyph at every master that has it, default first: a sparse
master (or layer source) without the glyph is left out, as varLib leaves it out, so the glyph varies
through the others there. Masters whose outlines are not point-compatible (the same contours with the
same number of segments) are refused, since then nothing can vary. Each master is drawn in its own layer
through :class:`~wai_font.fontio.pens.MasterContourPen`, and the segments the default master drops are
dropped in all (:func:`~wai_font.fontio.pens.compatible_contours`), as for a variable binary font.
"""

from __future__ import annotations

import errno
import logging
import math
import os
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
from fontTools.designspaceLib import DesignSpaceDocument, DiscreteAxisDescriptor, SourceDescriptor
from fontTools.misc.fixedTools import floatToFixedToFloat
from fontTools.pens.recordingPen import DecomposingRecordingPen
from fontTools.varLib.models import normalizeValue

from wai_font.errors import GlyphError, InputFontError
from wai_font.fontio.designspace.masters import (
    DesignspaceMaster,
    DesignspaceMasters,
    describe_segments,
    masters_of,
)
from wai_font.fontio.glyphs import read_glyph
from wai_font.fontio.pens import MasterContourPen, compatible_contours
from wai_font.fontio.types import Axis, AxisLocation, FontSource, MasterOutline, VaryingOutline
from wai_font.fontio.ufo.includes import one_line, project_root
from wai_font.fontio.ufo.reader import load_layer, open_ufo


def error_reason(error: BaseException) -> str:
    """:func:`~wai_font.fontio.ufo.includes.one_line` without a closing full stop; the error's type when it says nothing."""
    return one_line(str(error).rstrip().rstrip(".") or type(error).__name__)


def read_document(path: Path) -> DesignSpaceDocument:
    """The document at ``path``, parsed by designspaceLib.

    Raises:
        InputFontError: it does not parse, on one line.
    """
    # designspaceLib logs a value it cannot read with a format that itself fails ("--- Logging error ---"
    # and a traceback on stderr); what it would say, the checks below say on one line.
    reader_log = logging.getLogger("fontTools.designspaceLib")
    level = reader_log.level
    reader_log.setLevel(logging.CRITICAL)
    try:
        return DesignSpaceDocument.fromfile(os.fspath(path))
    except Exception as error:  # designspaceLib: DesignSpaceDocumentError, ElementTree.ParseError, ValueError, ...
        raise InputFontError(
            f"{path} cannot be read as a designspace: {error_reason(error)}; fix the file or export it again."
        ) from error
    finally:
        reader_log.setLevel(level)


def source_location(document: DesignSpaceDocument, source) -> AxisLocation:
    """A source's normalised location as gvar and CFF2 regions store it (F2Dot14), zeros left out."""
    tags = {axis.name: axis.tag for axis in document.axes}
    normalised = document.normalizeLocation(source.getFullDesignLocation(document))
    values = ((tags[name], floatToFixedToFloat(value, 14)) for name, value in normalised.items())
    return tuple(sorted((tag, value) for tag, value in values if value != 0.0))


def source_user_location(document: DesignSpaceDocument, source) -> tuple[tuple[str, float], ...]:
    """A source's user location, every axis by tag in document order (the axes' ``map`` undone)."""
    user = document.map_backward(source.getFullDesignLocation(document))
    return tuple((axis.tag, float(user[axis.name])) for axis in document.axes)


def avar_maps(document: DesignSpaceDocument) -> dict[str, dict[float, float]]:
    """Each mapped axis's ``map`` as normalised user -> normalised design coordinates, as varLib writes avar."""
    maps = {}
    for axis in document.axes:
        if not axis.map:
            continue
        user = (axis.minimum, axis.default, axis.maximum)
        design = tuple(axis.map_forward(value) for value in user)
        mapping = {-1.0: -1.0, 0.0: 0.0, 1.0: 1.0}
        mapping.update({normalizeValue(u, user): normalizeValue(d, design) for u, d in axis.map})
        maps[axis.tag] = dict(sorted(mapping.items()))
    return maps


def _default_location_text(document: DesignSpaceDocument) -> str:
    return ", ".join(f"{axis.tag}={axis.default:g}" for axis in document.axes)


def open_designspace(path: Path, include_root: Path | None = None) -> FontSource:
    """Open a ``.designspace`` and its master UFOs as one font (format ``designspace``, the default master's UFO).

    Raises:
        InputFontError: the document does not parse, has no axes or sources, has a discrete axis, has
            no source at the default location (or one that is a layer), names a UFO that is missing or
            does not open, or a layer the UFO lacks.
    """
    path = Path(path)
    if path.is_dir():
        raise InputFontError(f"{path} is a folder; a .designspace is an XML file naming UFO masters.")
    document = read_document(path)
    _check_document(path, document)
    default = _default_source(path, document)
    root = include_root if include_root is not None else project_root(path.absolute().parent)
    masters = _opened_masters(path, document, default, root)
    _check_rules(path, document, masters[0].font)
    default_font = masters[0].font
    return FontSource(
        path=path,
        format="designspace",
        flavor="designspace",
        is_variable=True,
        family=default_font.family,
        style=default_font.style,
        metrics=default_font.metrics,
        ttfont=None,
        ufo=default_font.ufo,
        include_root=root,
        designspace=DesignspaceMasters(
            tuple(masters),
            tuple((axis.tag, float(axis.minimum), float(axis.default), float(axis.maximum)) for axis in document.axes),
            avar_maps(document),
        ),
    )


NEWEST_FORMAT = (5, 1)
"""The newest designspace format designspaceLib documents; a newer one may mean what wai-font cannot read."""


def _check_document(path: Path, document: DesignSpaceDocument) -> None:
    """Refuse, on one line, what varLib would refuse when the designspace is compiled.

    Axes of finite values with minimum <= default <= maximum and an ascending ``map``; every source and
    instance located on the document's axes only, inside their ranges, and one source only at the default
    (varLib's ``load_designspace`` checks the same before it builds a font); a format no newer than
    designspaceLib's.
    """
    if document.formatTuple > NEWEST_FORMAT:
        raise InputFontError(
            f"{path} is designspace format {document.formatVersion}; wai-font (fontTools.designspaceLib) reads formats "
            f"up to {'.'.join(map(str, NEWEST_FORMAT))}: save it in an older format."
        )
    _check_axes(path, document)
    _check_locations(path, document)


def _check_axes(path: Path, document: DesignSpaceDocument) -> None:
    """Step: continuous axes of finite values, minimum <= default <= maximum, a finite ascending map."""
    for axis in document.axes:
        if isinstance(axis, DiscreteAxisDescriptor):
            continue
        values = (axis.minimum, axis.default, axis.maximum)
        if not all(math.isfinite(v) for v in values) or not axis.minimum <= axis.default <= axis.maximum:
            raise InputFontError(
                f"{path}: axis {axis.name!r} has minimum {axis.minimum:g}, default {axis.default:g} and maximum "
                f"{axis.maximum:g}; an axis needs finite values with minimum <= default <= maximum."
            )
        for label in axis.axisLabels:
            values = (label.userValue, label.userMinimum, label.userMaximum, label.linkedUserValue)
            if not all(v is None or (isinstance(v, (int, float)) and math.isfinite(v)) for v in values):
                raise InputFontError(
                    f"{path}: axis {axis.name!r} has the label {label.name!r} at a value that is not a finite "
                    "number; fix its <label>."
                )
        pairs = sorted(axis.map)
        if not all(math.isfinite(u) and math.isfinite(d) for u, d in pairs):
            raise InputFontError(f"{path}: axis {axis.name!r} maps to a value that is not a finite number; fix its <map>.")
        if any(b[1] < a[1] for a, b in zip(pairs, pairs[1:])):
            raise InputFontError(
                f"{path}: axis {axis.name!r} maps its input values to outputs in descending order somewhere; "
                "a <map> must keep the order of the values (varLib refuses it)."
            )


def _check_locations(path: Path, document: DesignSpaceDocument) -> None:
    """Step: sources and instances on the document's axes only, inside their ranges; one source at the default."""
    axes = {axis.name: axis for axis in document.axes}
    # designspaceLib drops a dimension on an undefined axis with a log line; the file still says it.
    root = ElementTree.parse(path).getroot()
    for source in [*root.iterfind("sources/source"), *root.iterfind("instances/instance")]:
        for dimension in source.iterfind("location/dimension"):
            if dimension.get("name") not in axes:
                label = source.get("name") or source.get("filename") or "(unnamed)"
                raise InputFontError(
                    f"{path}: {source.tag} {label!r} lies on the axis {dimension.get('name')!r}, which the document "
                    "does not define; add the axis or remove that dimension."
                )
    at_default = []
    for source in [*document.sources, *document.instances]:
        kind = "source" if isinstance(source, SourceDescriptor) else "instance"
        label = source.name or source.filename or "(unnamed)"
        location = source.getFullDesignLocation(document)
        for name, value in location.items():
            axis = axes[name]
            if not isinstance(value, (int, float)):  # designspaceLib keeps what float() refused
                raise InputFontError(
                    f"{path}: {kind} {label!r} lies at {name}={str(value)[:40]!r}, which is not a number; fix its "
                    "<dimension>."
                )
            user = axis.map_backward(value) if not isinstance(axis, DiscreteAxisDescriptor) else value
            if not isinstance(axis, DiscreteAxisDescriptor) and not (
                math.isfinite(user) and axis.minimum <= user <= axis.maximum
            ):
                raise InputFontError(
                    f"{path}: {kind} {label!r} lies at {name}={user:g}, outside the axis's range "
                    f"{axis.minimum:g} to {axis.maximum:g}; move the {kind} or widen the axis."
                )
        if kind == "source" and source.layerName is None and all(
            location[axis.name] == axis.map_forward(axis.default) for axis in document.axes
            if not isinstance(axis, DiscreteAxisDescriptor)
        ):
            at_default.append(label)
    if len(at_default) > 1:
        raise InputFontError(
            f"{path}: the sources {', '.join(map(repr, at_default))} all lie at the default location; keep one "
            "master there (varLib refuses more than one)."
        )


def _check_rules(path: Path, document: DesignSpaceDocument, default: FontSource) -> None:
    """Refuse a rule whose condition names no axis or whose substitution names a glyph the default master lacks."""
    axes = {axis.name for axis in document.axes}
    glyphs = set(default.ufo.keys())
    for rule in document.rules:
        for conditions in rule.conditionSets:
            for condition in conditions:
                if condition["name"] not in axes:
                    raise InputFontError(
                        f"{path}: rule {rule.name!r} has a condition on the axis {condition['name']!r}, which the "
                        "document does not define; fix the rule."
                    )
                bounds = (condition.get("minimum"), condition.get("maximum"))
                if not all(b is None or (isinstance(b, (int, float)) and math.isfinite(b)) for b in bounds):
                    raise InputFontError(
                        f"{path}: rule {rule.name!r} has a condition on {condition['name']!r} with a bound that is "
                        "not a finite number; fix the rule."
                    )
        missing = sorted({glyph for pair in rule.subs for glyph in pair if glyph not in glyphs})
        if missing:
            raise InputFontError(
                f"{path}: rule {rule.name!r} substitutes {', '.join(missing[:5])}, which the default master does not "
                "have; add the glyph or fix the rule (varLib refuses it)."
            )


def _default_source(path: Path, document: DesignSpaceDocument) -> SourceDescriptor:
    """The document's default source, once the document is one wai-font can vary along.

    Raises:
        InputFontError: no axes, a discrete axis, no sources, no source at the default location, or a
            default that is a layer.
    """
    if not document.axes:
        raise InputFontError(f"{path} defines no axes; add the <axes> its masters vary along.")
    discrete = [axis.tag for axis in document.axes if isinstance(axis, DiscreteAxisDescriptor)]
    if discrete:
        raise InputFontError(
            f"{path} has the discrete axis {discrete[0]}; wai-font reads continuous axes only, split the "
            "document per discrete value (fontTools.designspaceLib.split) and give one of them."
        )
    if not document.sources:
        raise InputFontError(f"{path} names no sources; add its master UFOs as <source> elements.")
    default = document.findDefault()
    if default is None:
        raise InputFontError(
            f"{path} has no source at the default location ({_default_location_text(document)}); add a master "
            "there or set the axes' defaults to a master's location."
        )
    if default.layerName is not None:
        raise InputFontError(
            f"{path}: the default source {default.name or default.filename!r} is the layer {default.layerName!r}; "
            "the default master must be a UFO's default layer."
        )
    return default


def _opened_masters(path: Path, document: DesignSpaceDocument, default: SourceDescriptor,
                    root: Path) -> list[DesignspaceMaster]:
    """Every source as a master, the default first, each UFO opened once however many sources name it.

    Raises:
        InputFontError: a source names no UFO, one that does not exist or is no ``.ufo``, one that does not
            open, or a layer its UFO lacks.
    """
    opened: dict[str, FontSource] = {}
    masters: list[DesignspaceMaster] = []
    for source in sorted(document.sources, key=lambda s: s is not default):
        # designspaceLib names an unnamed source "temp_master.N"; its file says more to the user.
        named = source.name and not source.name.startswith("temp_master.")
        label = source.name if named else source.filename or source.name or "(unnamed)"
        if not source.path:
            raise InputFontError(f"{path}: source {label!r} names no UFO file; give it a filename attribute.")
        ufo_path = Path(source.path)
        shown = source.filename or ufo_path.name
        if len(shown) > 200:
            shown = f"{shown[:60]}... ({len(shown):,} characters)"
        try:
            os.stat(ufo_path)
        except OSError as error:
            if error.errno == errno.ENAMETOOLONG:
                raise InputFontError(
                    f"{path}: source {label!r} names {shown}, a name too long for this system; fix the filename."
                ) from None
        if not ufo_path.exists():
            raise InputFontError(
                f"{path}: source {label!r} names {shown}, which does not exist; put the UFO there or fix the filename."
            )
        if ufo_path.suffix.lower() != ".ufo":
            raise InputFontError(f"{path}: source {label!r} is {shown}, not a .ufo; designspace masters must be UFOs.")
        key = os.path.realpath(ufo_path)
        if key not in opened:
            opened[key] = open_ufo(ufo_path, None, root)
        font = opened[key]
        if source.layerName is not None and source.layerName not in font.ufo.layers:
            raise InputFontError(
                f"{path}: source {label!r} names the layer {source.layerName!r}, which {shown} does not have; "
                "fix the layer name."
            )
        if source.layerName is not None:
            load_layer(font, source.layerName)
        masters.append(DesignspaceMaster(label, source_location(document, source), font, source.layerName,
                                         source_user_location(document, source)))
    return masters


def designspace_axes(font: FontSource) -> tuple[list[Axis], dict[str, dict[float, float]]]:
    """The designspace's axes in user coordinates and each mapped axis's avar-style map, for ``--location``."""
    masters = masters_of(font)
    return list(masters.axes), {tag: dict(mapping) for tag, mapping in masters.maps.items()}


def _master_raw(master: DesignspaceMaster, name: str, document: Path) -> list[list[tuple]]:
    """Every segment of ``name`` at one master (zero-length ones kept), components looked up in its layer."""
    layer = master.glyphs()
    pen = MasterContourPen()
    try:
        decomposer = DecomposingRecordingPen(layer, reverseFlipped=True)
        layer[name].draw(decomposer)
        decomposer.replay(pen)
    except Exception as error:  # a component the layer lacks, damaged points: fontTools raises many kinds
        where = f"the layer {master.layer!r} of {master.font.path.name}" if master.layer else master.font.path.name
        raise GlyphError(
            f"Glyph {name!r} in master {master.name!r} of {document.name} ({where}) cannot be drawn "
            f"({type(error).__name__}: {error_reason(error)}); fix that master."
        ) from error
    if not all(np.isfinite(point).all() for contour in pen.raw for segment in contour for point in segment):
        raise InputFontError(
            f"Glyph {name!r} in master {master.name!r} of {document.name} has a coordinate that is not a finite "
            "number; fix that master."
        )
    return pen.raw


def glyph_masters_having(font: FontSource, name: str) -> tuple[DesignspaceMaster, ...]:
    """The masters of a designspace that draw glyph ``name``, default first (a sparse master may not).

    Raises:
        GlyphError: the default master lacks it.
    """
    masters = masters_of(font)
    if name not in masters.default.glyphs():
        document = Path(font.path)
        raise GlyphError(f"{document.name} has no glyph {name!r}; run `wai-font inspect {document}` to see the font.")
    return tuple(master for master in masters.masters if name in master.glyphs())


def designspace_glyph_masters(font: FontSource, name: str) -> VaryingOutline:
    """Glyph ``name`` at every master of a designspace that has it, default first, point-compatible.

    A sparse master (or layer source) without the glyph is left out: varLib interpolates the glyph
    through the other masters there, and so does an alternate of it.

    Raises:
        GlyphError: the default master lacks the glyph or cannot draw it; the masters' outlines differ
            in contours or segments.
    """
    having = glyph_masters_having(font, name)
    document = Path(font.path)
    # The default master as read_glyph reads it: components, emptiness and size checked once.
    read_glyph(having[0].font, name)
    raws = [_master_raw(master, name, document) for master in having]
    reference = [len(contour) for contour in raws[0]]
    for master, raw in zip(having[1:], raws[1:]):
        shape = [len(contour) for contour in raw]
        if shape != reference:
            raise GlyphError(
                f"Glyph {name!r} is not point-compatible across the masters of {document.name}: master "
                f"{master.name!r} has {describe_segments(shape)}, the default master {describe_segments(reference)}; make the "
                "masters compatible (fontmake cannot interpolate them either)."
            )
    locations = [master.location for master in having]
    contours = compatible_contours(font, name, locations, raws)
    outlines = [MasterOutline(master.location, drawn, float(master.glyphs()[name].width))
                for master, drawn in zip(having, contours)]
    return VaryingOutline(tuple(outlines))


def document_master_paths(path: Path) -> tuple[Path, tuple[Path, ...]]:
    """A written designspace's default master UFO and every master UFO (layer sources' UFOs once), by path.

    Raises:
        InputFontError: the document does not parse or has no default source.
    """
    document = read_document(path)
    default = document.findDefault()
    if default is None or not default.path:
        raise InputFontError(f"{path} has no source at the default location; add a master there.")
    paths = tuple(dict.fromkeys(Path(source.path) for source in document.sources if source.path and source.layerName is None))
    return Path(default.path), paths


def open_designspace_source(path: Path, face: int | None, include_root: Path | None = None) -> FontSource:
    """The designspace at ``path`` (:func:`open_designspace`); a designspace is no collection, so ``face`` must be None.

    Raises:
        InputFontError: ``face`` given, or what :func:`open_designspace` refuses.
    """
    if face is not None:
        raise InputFontError(f"{path} is a designspace, not a collection; leave out --face.")
    return open_designspace(path, include_root)

"""Designspace sources: a ``.designspace`` document and its UFO masters, read and written.

A foundry keeps a variable family as one ``.designspace`` (fontTools.designspaceLib) naming its axes,
its masters (each a UFO, or one layer of a UFO: a *layer source*, often a sparse intermediate master)
and its instances; ``fontmake -m Family.designspace -o variable`` interpolates the masters into the
variable font. wai-font opens such a document as one :class:`~wai_font.fontio.reader.FontSource` of
format ``designspace``: its ``ufo`` is the default master (the source at every axis's default), so
everything that reads one glyph (names, cmap, outlines, metrics) reads the default drawing, and its
``designspace`` field holds every master (:class:`DesignspaceMasters`).

Locations. A source sits at a *design* location (after the axis ``map``); the compiled font's
normalised coordinate of that source is the design value scaled to -1..0..1 between the mapped
minimum, default and maximum (``DesignSpaceDocument.normalizeLocation``), which is what ``avar``
gives for it in the built font. Each master's location is that, rounded to F2Dot14 as gvar and CFF2
regions store it, in the :data:`~wai_font.fontio.types.AxisLocation` form (sorted by tag, zeros left
out). :func:`designspace_glyph_masters` returns one glyph at every master, default first, refusing a
sparse master without the glyph and masters whose outlines are not point-compatible (the same contours
with the same number of segments), since then nothing can vary.

Writing (:func:`write_designspace_alternates`): every master UFO gets the alternate, drawn from its own
master of a :class:`~wai_font.fontio.types.VaryingOutline` (a plain contour list is the same drawing in
every master, with a warning that it does not vary). Each UFO goes through
:func:`wai_font.fontio.ufo_writer.ufo_with_alternates` (kerning, glyph order, lib record, feature
writers, family rename), so a master is what ``wai-font add`` writes into a single UFO; the wai-font
record and feature writers are the default master's in every master, and each master's own
``features.fea`` is kept byte for byte (fontmake compiles the features of the default master only).
Then the alternate is drawn again in every master *compatibly*: contour direction decided once from
the default master's nesting and applied to all, a segment written as a line only where it is straight
in every master and dropped only where it is empty in every master, so point types and counts agree
and fontmake's compatible quadratic conversion and varLib see matching masters.

The new document goes next to the output with its UFOs named ``<output stem>-<style>.ufo``, paths in it
relative, the instances kept (renamed with the family); the UFOs and the document are saved into a
temporary folder beside the output and then moved into place, the document last, so a failure leaves
no half-written family and the input document and masters are never touched.
"""

from __future__ import annotations

import copy
import os
import shutil
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import ufoLib2
from fontTools.designspaceLib import DesignSpaceDocument, DiscreteAxisDescriptor
from fontTools.misc.fixedTools import floatToFixedToFloat
from fontTools.varLib.models import normalizeValue
from fontTools.pens.recordingPen import DecomposingRecordingPen
from fontTools.ufoLib.errors import UFOLibError

from wai_font.errors import GlyphError, InputFontError, OutputError
from wai_font.fontio.naming import default_output_path, output_family, postscript_family, postscript_name, postscript_part
from wai_font.fontio.output import check_output_kind, check_output_path
from wai_font.fontio.policy import ALTERNATES_LIB_KEY, FEATURE_WRITERS_KEY
from wai_font.fontio.reader import FontSource, open_font, read_glyph
from wai_font.fontio.segments import is_line, reversals, reversed_contour
from wai_font.fontio.types import AxisLocation, FontInfo, MasterOutline, VaryingOutline, WriteReport
from wai_font.fontio.variation import Axis, _compatible_contours, _MasterContourPen
from wai_font.fontio.ufo_writer import (_storable, fill_alternate, include_root, inspect_ufo, one_line, ufo_with_alternates,
                                      wai_records)

AlternateOutline = Sequence[np.ndarray] | VaryingOutline
"""What the writer takes per base glyph: one drawing for every master, or one per master."""


@dataclass(frozen=True)
class DesignspaceMaster:
    """One source of a designspace: where it sits and where its glyphs are."""

    name: str
    """The source's name in the document (``master.Black``), or its UFO's file name when it has none."""
    location: AxisLocation
    """Normalised location, ``()`` for the default master."""
    font: FontSource
    """The source's UFO, opened (shared by every source of the same file)."""
    layer: str | None
    """The UFO layer holding this master's glyphs, or None for the UFO's default layer."""

    def glyphs(self) -> ufoLib2.objects.Layer:
        """The layer this master draws from."""
        layers = self.font.ufo.layers
        return layers[self.layer] if self.layer is not None else layers.defaultLayer


@dataclass(frozen=True)
class DesignspaceMasters:
    """A designspace's masters, opened: ``masters[0]`` is the default source, the others follow in document order."""

    masters: tuple[DesignspaceMaster, ...]
    axes: tuple[Axis, ...]
    """``(tag, minimum, default, maximum)`` in user coordinates, in document order."""
    maps: Mapping[str, Mapping[float, float]]
    """Per mapped axis, its ``map`` as the built font's ``avar`` holds it (normalised user -> normalised design)."""

    @property
    def tags(self) -> tuple[str, ...]:
        return tuple(axis[0] for axis in self.axes)

    @property
    def default(self) -> DesignspaceMaster:
        return self.masters[0]


def _one_line(error: BaseException) -> str:
    """:func:`~wai_font.fontio.ufo_writer.one_line` without a closing full stop; the error's type when it says nothing."""
    return one_line(str(error).rstrip().rstrip(".") or type(error).__name__)


def _read_document(path: Path) -> DesignSpaceDocument:
    try:
        return DesignSpaceDocument.fromfile(os.fspath(path))
    except Exception as error:  # designspaceLib: DesignSpaceDocumentError, ElementTree.ParseError, ValueError, ...
        raise InputFontError(
            f"{path} cannot be read as a designspace: {_one_line(error)}; fix the file or export it again."
        ) from error


def _location(document: DesignSpaceDocument, source) -> AxisLocation:
    """A source's normalised location as gvar and CFF2 regions store it (F2Dot14), zeros left out."""
    tags = {axis.name: axis.tag for axis in document.axes}
    normalised = document.normalizeLocation(source.getFullDesignLocation(document))
    values = ((tags[name], floatToFixedToFloat(value, 14)) for name, value in normalised.items())
    return tuple(sorted((tag, value) for tag, value in values if value != 0.0))


def _avar_maps(document: DesignSpaceDocument) -> dict[str, dict[float, float]]:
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


def open_designspace(path: Path) -> FontSource:
    """Open a ``.designspace`` and its master UFOs as one font (format ``designspace``, the default master's UFO).

    Raises:
        InputFontError: the document does not parse, has no axes or sources, has a discrete axis, has
            no source at the default location (or one that is a layer), names a UFO that is missing or
            does not open, or a layer the UFO lacks.
    """
    path = Path(path)
    if path.is_dir():
        raise InputFontError(f"{path} is a folder; a .designspace is an XML file naming UFO masters.")
    document = _read_document(path)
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
        if not ufo_path.exists():
            raise InputFontError(
                f"{path}: source {label!r} names {shown}, which does not exist; put the UFO there or fix the filename."
            )
        if ufo_path.suffix.lower() != ".ufo":
            raise InputFontError(f"{path}: source {label!r} is {shown}, not a .ufo; designspace masters must be UFOs.")
        key = os.path.realpath(ufo_path)
        if key not in opened:
            opened[key] = open_font(ufo_path)
        font = opened[key]
        if source.layerName is not None and source.layerName not in font.ufo.layers:
            raise InputFontError(
                f"{path}: source {label!r} names the layer {source.layerName!r}, which {shown} does not have; "
                "fix the layer name."
            )
        masters.append(DesignspaceMaster(label, _location(document, source), font, source.layerName))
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
        designspace=DesignspaceMasters(
            tuple(masters),
            tuple((axis.tag, float(axis.minimum), float(axis.default), float(axis.maximum)) for axis in document.axes),
            _avar_maps(document),
        ),
    )


def _masters_of(font: FontSource) -> DesignspaceMasters:
    if font.designspace is None:
        raise ValueError(f"{font.path} was not opened as a designspace")
    return font.designspace


def designspace_axes(font: FontSource) -> tuple[list[Axis], dict[str, dict[float, float]]]:
    """The designspace's axes in user coordinates and each mapped axis's avar-style map, for ``--location``."""
    masters = _masters_of(font)
    return list(masters.axes), {tag: dict(mapping) for tag, mapping in masters.maps.items()}


def _shown_location(location: AxisLocation) -> str:
    return ", ".join(f"{tag}={value:g}" for tag, value in location) or "the default location"


def _master_raw(master: DesignspaceMaster, name: str, document: Path) -> list[list[tuple]]:
    """Every segment of ``name`` at one master (zero-length ones kept), components looked up in its layer."""
    layer = master.glyphs()
    pen = _MasterContourPen()
    try:
        decomposer = DecomposingRecordingPen(layer, reverseFlipped=True)
        layer[name].draw(decomposer)
        decomposer.replay(pen)
    except Exception as error:  # a component the layer lacks, damaged points: fontTools raises many kinds
        where = f"the layer {master.layer!r} of {master.font.path.name}" if master.layer else master.font.path.name
        raise GlyphError(
            f"Glyph {name!r} in master {master.name!r} of {document.name} ({where}) cannot be drawn "
            f"({type(error).__name__}: {_one_line(error)}); fix that master."
        ) from error
    if not all(np.isfinite(point).all() for contour in pen.raw for segment in contour for point in segment):
        raise InputFontError(
            f"Glyph {name!r} in master {master.name!r} of {document.name} has a coordinate that is not a finite "
            "number; fix that master."
        )
    return pen.raw


def _describe(shape: Sequence[int]) -> str:
    """``3 contours of 12, 8, 8 segments`` for a list of segment counts."""
    counts = ", ".join(str(length) for length in shape)
    return f"{len(shape)} contour{'s' if len(shape) != 1 else ''} of {counts} segments"


def designspace_glyph_masters(font: FontSource, name: str) -> VaryingOutline:
    """Glyph ``name`` at every master of a designspace, default first, point-compatible.

    Raises:
        GlyphError: the default master lacks the glyph or cannot draw it; a sparse master (or layer
            source) lacks it; the masters' outlines differ in contours or segments.
    """
    masters = _masters_of(font)
    document = Path(font.path)
    for master in masters.masters:
        if name not in master.glyphs():
            where = f"the layer {master.layer!r} of {master.font.path.name}" if master.layer else master.font.path.name
            if master is masters.default:
                raise GlyphError(
                    f"{document.name} has no glyph {name!r}; run `wai-font inspect {document}` to see the font."
                )
            raise GlyphError(
                f"Master {master.name!r} of {document.name} ({where}, {_shown_location(master.location)}) has no "
                f"glyph {name!r}; add {name} to that master or choose a glyph every master has."
            )
    # The default master as read_glyph reads it: components, emptiness and size checked once.
    read_glyph(masters.default.font, name)
    raws = [_master_raw(master, name, document) for master in masters.masters]
    reference = [len(contour) for contour in raws[0]]
    for master, raw in zip(masters.masters[1:], raws[1:]):
        shape = [len(contour) for contour in raw]
        if shape != reference:
            raise GlyphError(
                f"Glyph {name!r} is not point-compatible across the masters of {document.name}: master "
                f"{master.name!r} has {_describe(shape)}, the default master {_describe(reference)}; make the "
                "masters compatible (fontmake cannot interpolate them either)."
            )
    locations = [master.location for master in masters.masters]
    contours = _compatible_contours(font, name, locations, raws)
    outlines = [MasterOutline(master.location, drawn, float(master.glyphs()[name].width))
                for master, drawn in zip(masters.masters, contours)]
    return VaryingOutline(tuple(outlines))


def inspect_designspace(font: FontSource) -> FontInfo:
    """What ``wai-font inspect`` shows for a designspace: its default master's features and alternates, its axes."""
    masters = _masters_of(font)
    info = inspect_ufo(masters.default.font)
    return replace(info, path=str(font.path), format="designspace", flavor="designspace", family=font.family,
                   style=font.style, is_variable=True, axes=masters.tags)


def _per_master(masters: DesignspaceMasters, base: str, value: AlternateOutline, document: Path,
                warnings: list[str]) -> list[list[np.ndarray]]:
    """The alternate's contours at each master, in the masters' order."""
    if not isinstance(value, VaryingOutline):
        contours = [np.asarray(c, dtype=np.float64) for c in value]
        if len(masters.masters) > 1:
            warnings.append(
                f"The alternate for {base!r} is the same drawing in every master of {document.name}, so it does not "
                f"follow {', '.join(masters.tags)} like the other glyphs; give it an outline per master to make it vary."
            )
        return [contours for _ in masters.masters]
    by_location = {outline.location: outline for outline in value.masters}
    found = []
    for master in masters.masters:
        outline = by_location.get(master.location)
        if outline is None:
            raise GlyphError(
                f"The alternate for {base!r} has no outline for master {master.name!r} of {document.name} "
                f"({_shown_location(master.location)}); give one outline per master."
            )
        found.append([np.asarray(c, dtype=np.float64) for c in outline.contours])
    reference = [len(c) // 3 for c in found[0]]
    for master, contours in zip(masters.masters[1:], found[1:]):
        shape = [len(c) // 3 for c in contours]
        if shape != reference:
            raise GlyphError(
                f"The alternate for {base!r} is not point-compatible across the masters of {document.name}: master "
                f"{master.name!r} has {_describe(shape)}, the default {_describe(reference)}; nothing was written."
            )
    return found


def compatible_points(masters: Sequence[Sequence[np.ndarray]], name: str) -> list[list[list[tuple[int, int, str | None]]]]:
    """UFO points of one outline at every master, with the same structure in each.

    Per master, per contour, ``(x, y, segment type)`` with integer coordinates. The direction of each
    contour is decided from the first (default) master's nesting (outers counter-clockwise) and applied
    to all; a segment is a ``line`` only where it is straight in every master and left out only where
    it is empty in every master; each contour starts at its last on-curve point, as ``wai-font add``
    writes a single UFO.

    Raises:
        GlyphError: a coordinate no font can store (not finite, beyond +-32767).

    Shape:
        each contour: ``(3k, 2)``, the same k in every master.
    """
    kept = [index for index, contour in enumerate(masters[0]) if len(contour) >= 3]
    default = [np.asarray(masters[0][index], dtype=np.float64) for index in kept]
    flips = reversals(default, outer_clockwise=False)
    rounded = [
        [_storable(reversed_contour(np.asarray(contours[index], dtype=np.float64)) if flip
                   else np.asarray(contours[index], dtype=np.float64), name).astype(np.int64)
         for index, flip in zip(kept, flips)]
        for contours in masters
    ]
    result: list[list[list[tuple[int, int, str | None]]]] = [[] for _ in masters]
    for position in range(len(kept)):
        drawn = [master[position] for master in rounded]
        k = len(drawn[0]) // 3
        points: list[list[tuple[int, int, str | None]]] = [[] for _ in masters]
        for i in range(k):
            pieces = [(d[3 * i], d[3 * i + 1], d[3 * i + 2], d[(3 * i + 3) % (3 * k)]) for d in drawn]
            if all(np.all(p0 == p1) and np.all(c1 == p0) and np.all(c2 == p0) for p0, c1, c2, p1 in pieces):
                continue
            straight = all(is_line(*piece) for piece in pieces)
            for out, (_, c1, c2, p1) in zip(points, pieces):
                if straight:
                    out.append((int(p1[0]), int(p1[1]), "line"))
                else:
                    out += [(int(c1[0]), int(c1[1]), None), (int(c2[0]), int(c2[1]), None),
                            (int(p1[0]), int(p1[1]), "curve")]
        if len(points[0]) < 2:
            continue
        for out, contour in zip(result, points):
            out.append(contour[-1:] + contour[:-1])
    return result


def _draw_points(glyph, contours: Sequence[Sequence[tuple[int, int, str | None]]]) -> None:
    glyph.clearContours()
    pen = glyph.getPointPen()
    for contour in contours:
        pen.beginPath()
        for x, y, segment in contour:
            pen.addPoint((x, y), segmentType=segment)
        pen.endPath()


def _output_names(masters: DesignspaceMasters, output: Path) -> dict[str, Path]:
    """Input UFO (real path) -> the new UFO beside the output: ``<output stem>-<style>.ufo``."""
    names: dict[str, Path] = {}
    used: set[str] = set()
    for master in masters.masters:
        key = os.path.realpath(master.font.path)
        if key in names:
            continue
        stem = Path(master.font.path).stem
        style = stem.rsplit("-", 1)[1] if "-" in stem else stem
        candidate = f"{output.stem}-{style}"
        number = 2
        while candidate.lower() in used:
            candidate, number = f"{output.stem}-{style}{number}", number + 1
        used.add(candidate.lower())
        names[key] = output.with_name(candidate + ".ufo")
    return names


def _renamed(text: str | None, old: str, new: str) -> str | None:
    if text is None:
        return None
    return text.replace(old, new, 1) if old in text else text


def _new_document(path: Path, masters: DesignspaceMasters, files: Mapping[str, Path], scratch: Path,
                  old_family: str, new_family: str | None) -> DesignSpaceDocument:
    """The input document re-read, its sources pointing at the new UFOs in ``scratch``, renamed with the family."""
    document = _read_document(path)
    for source in document.sources:
        target = files[os.path.realpath(source.path)]
        source.path, source.filename = os.fspath(scratch / target.name), target.name
        if new_family is not None:
            source.familyName = _renamed(source.familyName, old_family, new_family)
    ps_family = postscript_family(new_family, old_family) if new_family is not None else None
    old_ps_family = postscript_part(old_family).replace("-", "")
    for instance in document.instances:
        instance.path = None
        if new_family is None:
            continue
        old_ps = instance.postScriptFontName
        instance.familyName = _renamed(instance.familyName, old_family, new_family) or new_family
        instance.styleMapFamilyName = _renamed(instance.styleMapFamilyName, old_family, new_family)
        instance.localisedFamilyName = {
            language: _renamed(name, old_family, new_family) for language, name in instance.localisedFamilyName.items()
        }
        style = old_ps.split("-", 1)[1] if old_ps and "-" in old_ps else postscript_part(instance.styleName or "Regular")
        instance.postScriptFontName = postscript_name(ps_family, style, old_ps or "")
        if instance.filename and old_ps and Path(instance.filename).stem == old_ps:
            instance.filename = Path(instance.filename).with_name(instance.postScriptFontName + ".ufo").as_posix()
        elif instance.filename and old_ps_family and old_ps_family in instance.filename:
            instance.filename = instance.filename.replace(old_ps_family, ps_family, 1)
    return document


def _swap_in(scratch: Path, targets: Sequence[Path]) -> None:
    """Move ``scratch/<name>`` onto each target (the document last), restoring every target if one move fails."""
    moved: list[tuple[Path, Path | None]] = []
    try:
        for target in targets:
            backup = None
            if target.exists():
                backup = scratch / f"{target.name}.previous"
                os.replace(target, backup)
            try:
                os.replace(scratch / target.name, target)
            except OSError:
                if backup is not None:
                    os.replace(backup, target)
                raise
            moved.append((target, backup))
    except OSError as error:
        for placed, backup in reversed(moved):
            shutil.rmtree(placed) if placed.is_dir() else placed.unlink()
            if backup is not None:
                os.replace(backup, placed)
        raise OutputError(f"Cannot write {target}: {error.strerror}; nothing was written, choose another path.") from error


def write_designspace_alternates(
    font: FontSource,
    concept: str,
    alternates: Mapping[str, AlternateOutline],
    output: Path | str | None,
    *,
    family_name: str | None = None,
    keep_family: bool = False,
    force: bool = False,
    dry_run: bool = False,
) -> WriteReport:
    """Write a new designspace beside ``output`` whose every master UFO holds the alternates for ``concept``.

    Args:
        font: an opened designspace (:func:`open_designspace`).
        concept: the concept, shown as the stylistic set's name.
        alternates: base glyph -> its alternate: a :class:`VaryingOutline` with an outline at every
            master's location (point-compatible), or one list of contours used in every master (with a
            warning that it does not vary).
        output: the new ``.designspace``; None for ``<Family>.designspace`` beside the input. Its UFOs
            are written next to it as ``<output stem>-<style>.ufo``.
        family_name, keep_family: the new family, as :func:`wai_font.fontio.naming.output_family`.
        force: replace an existing document and UFOs of those names.
        dry_run: run every check and build every UFO in memory, but write nothing.

    Shape:
        each contour: ``(3k, 2)``, k cubic segments closed implicitly.

    Raises:
        GlyphError: a base glyph is missing from a master, an alternate lacks a master, its masters are
            not compatible, or a point cannot be stored.
        OutputError: the output is not a ``.designspace``, is or holds an input, or exists (it or one of
            its UFOs) without ``force``; saving failed.
    """
    masters = _masters_of(font)
    path = Path(font.path)
    previous = [r for r in wai_records(font.ufo, masters.default.font.path) if r["name"] in font.ufo]
    new_family = output_family(font.family, concept, family_name=family_name, keep_family=keep_family,
                               written_by_wai_font=bool(previous))
    out = Path(output) if output is not None else default_output_path(font, concept, family_name)
    check_output_kind(font, out)
    inputs = [path] + [Path(m.font.path) for m in masters.masters]
    files = _output_names(masters, out)
    for target in [out, *files.values()]:
        for source in inputs:
            check_output_path(source, target, force)
    if not alternates:
        raise GlyphError("No alternates were given; name at least one glyph.")
    for base in alternates:
        designspace_glyph_masters(font, base)
    warnings: list[str] = []
    outlines = {base: _per_master(masters, base, value, path, warnings) for base, value in alternates.items()}
    points = {base: compatible_points(per_master, base) for base, per_master in outlines.items()}

    built: dict[str, ufoLib2.Font] = {}
    report: WriteReport | None = None
    for index, master in enumerate(masters.masters):
        key = os.path.realpath(master.font.path)
        if key in built or master.layer is not None:
            continue
        target = files[key]
        ufo, master_report = ufo_with_alternates(
            master.font, concept, {base: per_master[index] for base, per_master in outlines.items()}, target,
            family_name=family_name, keep_family=keep_family,
            inline_includes=include_root(target) != include_root(Path(master.font.path)),
        )
        built[key] = ufo
        if report is None:
            report = master_report
    for master in masters.masters:
        key = os.path.realpath(master.font.path)
        if key not in built:
            # A UFO only layer sources use: its default layer is no master and gets no alternate.
            built[key] = copy.deepcopy(master.font.ufo)
    default_ufo = built[os.path.realpath(masters.default.font.path)]
    for index, master in enumerate(masters.masters):
        ufo = built[os.path.realpath(master.font.path)]
        layer = ufo.layers[master.layer] if master.layer is not None else ufo.layers.defaultLayer
        for base, name in report.alternates.items():
            if name not in layer:
                fill_alternate(layer.newGlyph(name), layer[base], [])
            _draw_points(layer[name], points[base][index])
    for ufo in built.values():
        # One record and one list of feature writers for the family: the default master's.
        ufo.lib[ALTERNATES_LIB_KEY] = [dict(record) for record in default_ufo.lib[ALTERNATES_LIB_KEY]]
        ufo.lib[FEATURE_WRITERS_KEY] = [dict(writer) for writer in default_ufo.lib[FEATURE_WRITERS_KEY]]

    if not dry_run:
        _write_family(path, masters, files, built, out, font.family, new_family)
    return replace(report, output=str(out), warnings=report.warnings + tuple(warnings))


def _write_family(path: Path, masters: DesignspaceMasters, files: Mapping[str, Path], built: Mapping[str, ufoLib2.Font],
                  out: Path, old_family: str, new_family: str | None) -> None:
    """Save the UFOs and the document into a scratch folder beside ``out``, then move them into place."""
    try:
        scratch = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.", suffix=".tmp"))
    except OSError as error:
        raise OutputError(f"Cannot write in {out.parent}: {error.strerror}; choose another output folder.") from error
    try:
        for key, ufo in built.items():
            try:
                ufo.save(scratch / files[key].name, overwrite=True)
            except (UFOLibError, OSError) as error:
                raise OutputError(f"ufoLib could not save {files[key]}: {_one_line(error)}; nothing was written.") from error
        document = _new_document(path, masters, files, scratch, old_family, new_family)
        try:
            document.write(scratch / out.name)
        except OSError as error:
            raise OutputError(f"Cannot write {out}: {error.strerror}; nothing was written.") from error
        _swap_in(scratch, [*(files[key] for key in built), out])
    finally:
        shutil.rmtree(scratch, ignore_errors=True)

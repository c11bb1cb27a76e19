"""Writing a designspace: every master UFO gets the alternate, drawn compatibly, beside a new document.

:func:`write_designspace_alternates` gives every master UFO the alternate, drawn from its own master of a
:class:`~wai_font.fontio.types.VaryingOutline` (a plain contour list is the same drawing in every master,
with a warning that it does not vary). Each UFO goes through
:func:`wai_font.fontio.ufo.writer.ufo_with_alternates` (kerning, glyph order, lib record, feature
writers, family rename), so a master is what ``wai-font add`` writes into a single UFO; the wai-font
record and feature writers are the default master's in every master, and each master's own
``features.fea`` is kept byte for byte but for its include paths, rewritten to resolve from the
output's folder (copies of included files that cannot be reached so go into ``<output stem>-features/``,
:func:`wai_font.fontio.ufo.includes.relocate_includes`). Where fontmake compiles each master's own
features (they differ), a master whose features substitute nothing keeps its lib without wai-font's
writer (:func:`_own_features`), so varLib merges the GSUBs as for the input; the forms the document's
``<rules>`` swap in for a base are recorded with its alternate (:func:`_record_rule_forms`). A sparse
master or layer without the base gets no alternate either: varLib interpolates it there, as the base.
A dry run compiles the new family in memory and refuses one that no longer compiles (:func:`_check_compiles`).
Then the alternate is drawn again in every master *compatibly* (:func:`compatible_points`): contour
direction decided once from the default master's nesting and applied to all, a segment written as a
line only where it is straight in every master and dropped only where it is empty in every master, so
point types and counts agree and fontmake's compatible quadratic conversion and varLib see matching
masters.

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
from dataclasses import replace
from pathlib import Path

import numpy as np
import ufoLib2
from fontTools.designspaceLib import DesignSpaceDocument
from fontTools.feaLib.lexer import Lexer

from wai_font.errors import GlyphError, OutputError
from wai_font.fontio.designspace.masters import (
    DesignspaceMaster,
    DesignspaceMasters,
    describe_segments,
    masters_of,
    shown_location,
)
from wai_font.fontio.designspace.reader import (
    designspace_glyph_masters,
    error_reason,
    glyph_masters_having,
    read_document,
)
from wai_font.fontio.naming import default_output_path, output_family, postscript_family, postscript_name, postscript_part
from wai_font.fontio.output import check_output_kind, check_output_path, temporary_prefix
from wai_font.fontio.policy import ALTERNATES_LIB_KEY, FEATURE_WRITERS_KEY
from wai_font.fontio.segments import is_line, reversals, reversed_contour, storable
from wai_font.fontio.types import FontSource, OutputKind, VaryingOutline, WriteReport
from wai_font.fontio.ufo.features import defines_gsub
from wai_font.fontio.ufo.includes import include_base, read_features, relocate_includes
from wai_font.fontio.ufo.records import wai_records
from wai_font.fontio.ufo.writer import (
    IncludeMove,
    feature_copies_folder,
    fill_alternate,
    own_glyph,
    save_changes,
    shared_copy,
    ufo_with_alternates,
)

OUTPUT_KINDS: dict[str, dict[str, OutputKind]] = {"designspace": {".designspace": "designspace"}}
"""A designspace is written as a designspace, beside its new master UFOs (fontmake builds the font from it)."""


def refuse_output(font: FontSource, output: Path, extensions: str) -> str | None:
    """The sentence for any output but a ``.designspace``: how a designspace is written, and what builds from it."""
    return (f"Output {output}: a designspace is written as a new .designspace with its master UFOs; name the "
            "output .designspace (fontmake -m builds the variable font from it).")


AlternateOutline = Sequence[np.ndarray] | VaryingOutline
"""What the writer takes per base glyph: one drawing for every master, or one per master."""


def _per_master(masters: DesignspaceMasters, base: str, value: AlternateOutline, document: Path,
                warnings: list[str], having: Sequence[DesignspaceMaster]) -> list[list[np.ndarray] | None]:
    """The alternate's contours at each master, in the masters' order; None at a sparse master without
    the base (``having``: the masters with it), where the alternate is left out too."""
    present = {id(master) for master in having}
    if not isinstance(value, VaryingOutline):
        contours = [np.asarray(c, dtype=np.float64) for c in value]
        if len(having) > 1:
            warnings.append(
                f"The alternate for {base!r} is the same drawing in every master of {document.name}, so it does not "
                f"follow {', '.join(masters.tags)} like the other glyphs; give it an outline per master to make it vary."
            )
        return [contours if id(master) in present else None for master in masters.masters]
    by_location = {outline.location: outline for outline in value.masters}
    found = []
    for master in having:
        outline = by_location.get(master.location)
        if outline is None:
            raise GlyphError(
                f"The alternate for {base!r} has no outline for master {master.name!r} of {document.name} "
                f"({shown_location(master.location)}); give one outline per master."
            )
        found.append([np.asarray(c, dtype=np.float64) for c in outline.contours])
    reference = [len(c) // 3 for c in found[0]]
    for master, contours in zip(having[1:], found[1:]):
        shape = [len(c) // 3 for c in contours]
        if shape != reference:
            raise GlyphError(
                f"The alternate for {base!r} is not point-compatible across the masters of {document.name}: master "
                f"{master.name!r} has {describe_segments(shape)}, the default {describe_segments(reference)}; nothing was written."
            )
    drawn = dict(zip((id(master) for master in having), found))
    return [drawn.get(id(master)) for master in masters.masters]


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
        [storable(reversed_contour(np.asarray(contours[index], dtype=np.float64)) if flip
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


def draw_points(glyph, contours: Sequence[Sequence[tuple[int, int, str | None]]]) -> None:
    """Replace a UFO glyph's contours (ufoLib2 or defcon) with one master's :func:`compatible_points`."""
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
    document = read_document(path)
    for source in document.sources:
        target = files[os.path.realpath(source.path)]
        source.path, source.filename = os.fspath(scratch / target.name), target.name
        if new_family is not None:
            source.familyName = _renamed(source.familyName, old_family, new_family)
    ps_family = postscript_family(new_family, old_family) if new_family is not None else None
    old_ps_family = postscript_part(old_family).replace("-", "")
    if new_family is not None:
        _rename_variable_fonts(document, old_family, new_family, old_ps_family, ps_family)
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


def _rename_variable_fonts(document: DesignSpaceDocument, old_family: str, new_family: str, old_ps_family: str,
                           ps_family: str) -> None:
    """Designspace 5 ``<variable-font>`` elements renamed with the family: the file fontmake writes
    (``RobotoMono[wght].ttf`` -> ``RobotoMonoBear[wght].ttf``), the name, and the family in its
    ``public.fontInfo`` lib, so the new family is not built under the original's file name."""
    for variable in document.variableFonts:
        for attribute in ("name", "filename"):
            value = getattr(variable, attribute)
            if value and old_ps_family and old_ps_family in value:
                setattr(variable, attribute, value.replace(old_ps_family, ps_family, 1))
        info = variable.lib.get("public.fontInfo")
        if isinstance(info, dict):
            for key in ("familyName", "styleMapFamilyName", "openTypeNamePreferredFamilyName"):
                if isinstance(info.get(key), str):
                    info[key] = _renamed(info[key], old_family, new_family)
            if isinstance(info.get("postscriptFontName"), str) and old_ps_family:
                info["postscriptFontName"] = info["postscriptFontName"].replace(old_ps_family, ps_family, 1)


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
        font: an opened designspace (:func:`wai_font.fontio.designspace.reader.open_designspace`).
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
    masters = masters_of(font)
    path = Path(font.path)
    previous = [r for r in wai_records(font.ufo, masters.default.font.path) if r["name"] in font.ufo]
    new_family = output_family(font.family, concept, family_name=family_name, keep_family=keep_family,
                               written_by_wai_font=bool(previous),
                               earlier_concepts=tuple(dict.fromkeys(r["concept"] for r in previous)))
    out = Path(output) if output is not None else default_output_path(font, concept, family_name)
    files = checked_outputs(font, masters, out, force)
    warnings: list[str] = []
    outlines, points = _master_outlines(font, masters, alternates, warnings)
    move = IncludeMove(include_base(out), feature_copies_folder(out), {})
    built, report = _master_ufos(masters, files, concept, outlines, family_name, keep_family, move)
    if move.copies:
        for source in [Path(font.path)] + [Path(m.font.path) for m in masters.masters]:
            check_output_path(source, move.folder, force)
    _draw_compatibly(masters, built, report, points)
    _record_rule_forms(path, font, built[os.path.realpath(masters.default.font.path)], report)
    _share_default_records(masters, built)
    if dry_run:
        _check_compiles(path, masters, built)
    else:
        write_family(path, masters, files, built, out, font.family, new_family, move)
    return replace(report, output=str(out), warnings=report.warnings + tuple(warnings))


def checked_outputs(font: FontSource, masters: DesignspaceMasters, out: Path, force: bool) -> dict[str, Path]:
    """Step: the new UFO of each master's UFO (:func:`_output_names`), once the document and every UFO may be written.

    Raises:
        OutputError: ``out`` is not a ``.designspace`` (:func:`check_output_kind`), or it or one of its UFOs
            is, holds or lies inside an input, or exists without ``force`` (:func:`check_output_path`).
    """
    check_output_kind(font, out)
    inputs = [Path(font.path)] + [Path(m.font.path) for m in masters.masters]
    files = _output_names(masters, out)
    for target in [out, *files.values()]:
        for source in inputs:
            check_output_path(source, target, force)
    return files


def _master_outlines(
    font: FontSource, masters: DesignspaceMasters, alternates: Mapping[str, AlternateOutline], warnings: list[str]
) -> tuple[dict[str, list[list[np.ndarray]]], dict[str, list[list[list[tuple[int, int, str | None]]]]]]:
    """Step: each alternate's contours at every master (:func:`_per_master`) and its compatible UFO points there
    (:func:`compatible_points`), once every master can take it.

    Raises:
        GlyphError: no alternates; a base glyph a master lacks or whose masters differ
            (:func:`designspace_glyph_masters`); an alternate without an outline for a master, not
            compatible across them, or with a point no font can store.
    """
    if not alternates:
        raise GlyphError("No alternates were given; name at least one glyph.")
    for base in alternates:
        designspace_glyph_masters(font, base)
    path = Path(font.path)
    outlines = {base: _per_master(masters, base, value, path, warnings, glyph_masters_having(font, base))
                for base, value in alternates.items()}
    points = {}
    for base, per_master in outlines.items():
        drawn = iter(compatible_points([c for c in per_master if c is not None], base))
        points[base] = [next(drawn) if contours is not None else None for contours in per_master]
    return outlines, points


def _master_ufos(
    masters: DesignspaceMasters,
    files: Mapping[str, Path],
    concept: str,
    outlines: Mapping[str, Sequence[Sequence[np.ndarray]]],
    family_name: str | None,
    keep_family: bool,
    move: IncludeMove,
) -> tuple[dict[str, ufoLib2.Font], WriteReport]:
    """Step: the new UFO of every master's UFO, by its real path, and the default master's report.

    A UFO some master draws from its default layer is what ``wai-font add`` writes into it
    (:func:`ufo_with_alternates`, its include paths rewritten to resolve from the output's folder, copies
    of included files it needs added to ``move``); a UFO only layer sources use is copied as it is (its
    default layer is no master and gets no alternate), include paths rewritten too.
    """
    built: dict[str, ufoLib2.Font] = {}
    report: WriteReport | None = None
    layers: dict[str, set[str]] = {}  # per UFO, the layers its layer sources draw from
    for master in masters.masters:
        if master.layer is not None:
            layers.setdefault(os.path.realpath(master.font.path), set()).add(master.layer)
    for index, master in enumerate(masters.masters):
        key = os.path.realpath(master.font.path)
        if key in built or master.layer is not None:
            continue
        target = files[key]
        ufo, master_report = ufo_with_alternates(
            master.font, concept,
            {base: per_master[index] for base, per_master in outlines.items() if per_master[index] is not None}, target,
            family_name=family_name, keep_family=keep_family, move_includes=move, keep_layers=layers.get(key, ()),
        )
        built[key] = ufo
        if report is None:
            report = master_report
    for master in masters.masters:
        key = os.path.realpath(master.font.path)
        if key not in built:
            # A UFO only layer sources use: its default layer is no master and gets no alternate.
            built[key] = shared_copy(master.font.ufo, layers.get(key, ()))
            features = read_features(master.font.ufo.features.text or "", master.font.ufo.keys(),
                                     Path(master.font.path), master.font.include_root)
            built[key].features.text = relocate_includes(features, move.base, move.folder, move.copies)
    return built, report


def _draw_compatibly(
    masters: DesignspaceMasters,
    built: Mapping[str, ufoLib2.Font],
    report: WriteReport,
    points: Mapping[str, Sequence[Sequence[Sequence[tuple[int, int, str | None]]]]],
) -> None:
    """Step: every alternate drawn again in every master's layer from its compatible points (a layer source's
    glyph made first, with its base's advance and anchors)."""
    for index, master in enumerate(masters.masters):
        ufo = built[os.path.realpath(master.font.path)]
        layer = ufo.layers[master.layer] if master.layer is not None else ufo.layers.defaultLayer
        for base, name in report.alternates.items():
            if points[base][index] is None:
                continue  # a sparse master without the base: varLib interpolates the alternate there too
            if name not in layer:
                fill_alternate(layer.newGlyph(name), layer[base], [])
            draw_points(own_glyph(layer, master.glyphs(), name), points[base][index])


def _own_features(masters: DesignspaceMasters) -> set[str]:
    """The UFOs (real paths) that fontmake compiles features for one by one and whose features substitute
    nothing: there wai-font's features stay out, so the master's GSUB stays absent as in the input.

    ufo2ft compiles the default master's features once for the whole family when every master's
    features (includes followed, comments and whitespace left out) are the same tokens, or only the
    default has any; otherwise each master's own, and varLib merges their GSUBs, which must then have
    the same features: a sparse master that has none (it is skipped by the merge) must not get only
    wai-font's. The includes are followed as :func:`read_features` checks them, never by ufo2ft's lexer.
    """
    fonts = {os.path.realpath(m.font.path): m.font for m in masters.masters if m.layer is None}
    default_key = os.path.realpath(masters.default.font.path)
    features = {key: read_features(font.ufo.features.text or "", font.ufo.keys(), Path(font.path), font.include_root)
                for key, font in fonts.items()}
    tokens = {key: [(kind, token) for kind, token, _ in Lexer(read.inlined, "features.fea") if kind != Lexer.COMMENT]
              for key, read in features.items()}
    others = [found for key, found in tokens.items() if key != default_key]
    if all(found == tokens[default_key] for found in others) or not any(others):
        return set()
    return {key for key, read in features.items() if key != default_key and not defines_gsub(read.tree)}


def _record_rule_forms(path: Path, font: FontSource, default_ufo: ufoLib2.Font, report: WriteReport) -> None:
    """Step: each new record gets the forms the document's ``<rules>`` swap in for its base (``dollar`` ->
    ``dollar.rvrn`` at wght >= 600), so the feature writer maps them to the alternate as well; a form a
    character maps to is text of its own and is left alone."""
    encoded = set(font.character_map().values())
    forms: dict[str, list[str]] = {}
    for rule in read_document(path).rules:
        for base, form in rule.subs:
            wanted = base in report.alternates and form not in encoded and form in default_ufo
            if wanted and form not in forms.setdefault(base, []):
                forms[base].append(form)
    for record in default_ufo.lib[ALTERNATES_LIB_KEY]:
        if record["name"] in report.alternates.values() and forms.get(record["base"]):
            record["forms"] = " ".join(forms[record["base"]])


def _share_default_records(masters: DesignspaceMasters, built: Mapping[str, ufoLib2.Font]) -> None:
    """Step: every UFO of the family gets the default master's wai-font record and feature writers, but for
    a master compiled on its own features without a GSUB (:func:`_own_features`): that one keeps its lib
    as it was, its alternate glyphs only interpolated."""
    default_ufo = built[os.path.realpath(masters.default.font.path)]
    fonts = {os.path.realpath(m.font.path): m.font for m in masters.masters}
    apart = _own_features(masters)
    for key, ufo in built.items():
        if key in apart:
            original = fonts[key].ufo.lib
            for lib_key in (ALTERNATES_LIB_KEY, FEATURE_WRITERS_KEY):
                if lib_key in original:
                    ufo.lib[lib_key] = copy.deepcopy(original[lib_key])
                else:
                    ufo.lib.pop(lib_key, None)
            continue
        # One record and one list of feature writers for the family: the default master's.
        ufo.lib[ALTERNATES_LIB_KEY] = [dict(record) for record in default_ufo.lib[ALTERNATES_LIB_KEY]]
        ufo.lib[FEATURE_WRITERS_KEY] = [dict(writer) for writer in default_ufo.lib[FEATURE_WRITERS_KEY]]


def _compile_family(path: Path, masters: DesignspaceMasters, fonts: Mapping[str, ufoLib2.Font]) -> str | None:
    """Compile the document at ``path`` with ``fonts`` (real input path -> UFO) as its masters, in memory, as
    ``fontmake -m ... -o variable`` does (features inlined, so includes resolve wherever the UFOs will go):
    None when it compiles, else ufo2ft's reason on one line."""
    import ufo2ft
    from ufoLib2.objects import Features

    document = read_document(path)
    originals = {os.path.realpath(m.font.path): m.font for m in masters.masters}
    inlined: dict[str, ufoLib2.Font] = {}
    for key, ufo in fonts.items():
        source = originals[key]
        features = read_features(source.ufo.features.text or "", source.ufo.keys(), Path(source.path),
                                 source.include_root)
        inlined[key] = copy.copy(ufo)
        inlined[key].features = Features(features.inlined)
    for source in document.sources:
        source.font = inlined[os.path.realpath(source.path)]
    try:
        ufo2ft.compileVariableTTF(document, optimizeGvar=False)
    except Exception as error:  # ufo2ft, feaLib and varLib raise many kinds; each means it does not compile
        return error_reason(error)
    return None


def _check_compiles(path: Path, masters: DesignspaceMasters, built: Mapping[str, ufoLib2.Font]) -> None:
    """Step (dry run): the new family compiles as fontmake compiles it wherever the input family does.

    Raises:
        OutputError: the new masters do not compile into a variable font although the input's do.
    """
    failure = _compile_family(path, masters, built)
    if failure is None:
        return
    if _compile_family(path, masters, {os.path.realpath(m.font.path): m.font.ufo for m in masters.masters}) is not None:
        return  # the input does not compile either: nothing wai-font changed
    raise OutputError(
        f"The new masters of {path.name} would not compile into a variable font ({failure}) although the input's "
        "do: this is a wai-font bug, please report it; nothing was written."
    )


def write_family(path: Path, masters: DesignspaceMasters, files: Mapping[str, Path], built: Mapping[str, ufoLib2.Font],
                  out: Path, old_family: str, new_family: str | None, move: IncludeMove) -> None:
    """Save the UFOs, the copied feature files and the document into a scratch folder beside ``out``, then
    move them into place."""
    try:
        scratch = Path(tempfile.mkdtemp(dir=out.parent, prefix=temporary_prefix(out), suffix=".tmp"))
    except OSError as error:
        raise OutputError(f"Cannot write in {out.parent}: {error.strerror}; choose another output folder.") from error
    try:
        originals = {os.path.realpath(m.font.path): m.font for m in masters.masters}
        for key, ufo in built.items():
            save_changes(ufo, originals[key], scratch / files[key].name, files[key])
        copied = []
        if move.copies:
            real = Path(os.path.realpath(move.folder))
            try:
                for copy_path, text in move.copies.items():
                    target = scratch / move.folder.name / os.path.relpath(copy_path, real)
                    target.parent.mkdir(parents=True, exist_ok=True)
                    target.write_text(text, encoding="utf-8")
            except OSError as error:
                raise OutputError(f"Cannot write {move.folder}: {error.strerror}; nothing was written.") from error
            copied.append(move.folder)
        document = _new_document(path, masters, files, scratch, old_family, new_family)
        try:
            document.write(scratch / out.name)
        except OSError as error:
            raise OutputError(f"Cannot write {out}: {error.strerror}; nothing was written.") from error
        _swap_in(scratch, [*copied, *(files[key] for key in built), out])
    finally:
        shutil.rmtree(scratch, ignore_errors=True)

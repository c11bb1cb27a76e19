"""Choosing a candidate and removing a concept in a binary font wai-font wrote.

**Choose** (:func:`choose_binary`) touches GSUB alone, on a copy whose other tables stay the file's
bytes: the concept's stylistic set maps the base (and any form FeatureVariations put in its place) to
the chosen glyph, and every ``salt`` and ``aalt`` list holding the base's candidates holds them in the new
order, at the same places (after a designer's own alternates, or the base itself where the designer's
salt leaves it alone). Glyph names, outlines, the marker and everything else stay.

**Remove** (:func:`remove_binary`) undoes :func:`wai_font.fontio.binary.writer.write_binary_alternates`
for some alternates, step by step:

* every table keyed by glyph loses the glyphs (glyf, hmtx, vmtx, VORG, hdmx, LTSH, gvar, CFF/CFF2
  charstrings, charset and FDSelect, post names, HVAR/VVAR maps; an explicit map wai-font made where
  the font had none, now the identity again, is dropped), each existing glyf record written as read;
* GPOS, GDEF, ``kern`` and the contextual rules of GSUB and GPOS lose every entry naming them (the
  inverse of :mod:`wai_font.fontio.binary.kerning`);
* GSUB: the substitutions to them go; a lookup left empty is deleted (lookup indices remapped), a
  feature left without lookups is deleted (feature indices remapped), a default language system or
  script that held only those features goes, and GSUB itself when nothing is left; a lookup of single
  substitutions that the run turned into alternate lists (its marker names them) is single again;
* the marker record is rewritten without them, or with the last of the concept deleted together with
  the set's name and the family rename (:func:`wai_font.fontio.naming.unrename_binary`);
* an aggregate a removed glyph set (head's box, hhea's extremes, maxp's point and contour maxima, the
  CFF FontBBox) is measured again over the glyphs that remain.

What cannot come back: ``head.modified`` (stamped on save, as every write does), a ``DSIG`` or empty
table the add dropped, ``post`` format 3 (the add stored names), ``VDMX`` rows and ``vhea`` extremes
widened for the alternate, and the delta rows a varying alternate put in HVAR's or CFF2's store (unreferenced now); the ``MRPH`` axis of a
``--morph-axis`` build stays.
"""

from __future__ import annotations

import copy
import io
import logging
import math
from collections.abc import Collection, Iterable, Mapping, Sequence

from fontTools.otlLib import builder as otl
from fontTools.pens.boundsPen import BoundsPen
from fontTools.ttLib import TTFont
from fontTools.ttLib.tables import otTables as ot
from fontTools.ttLib.tables._g_l_y_f import Glyph

from wai_font.errors import InputFontError
from wai_font.fontio.binary.features import (
    lookup_subtables,
    marker_single_lookups,
    marker_text,
    markers_by_name_id,
    retype_lookup,
)
from wai_font.fontio.binary.inspect import earlier_concepts
from wai_font.fontio.binary.kerning import MARK_ATTACHMENT_ARRAYS
from wai_font.fontio.binary.reader import decompile_tables
from wai_font.fontio.binary.writer import compiled_bytes
from wai_font.fontio.editing import CandidateGroup
from wai_font.fontio.naming import family_without_concept, unrename_binary
from wai_font.fontio.output import atomic_write_bytes, check_output_kind
from wai_font.fontio.types import FontSource

log = logging.getLogger(__name__)

_SINGLE, _MULTIPLE, _ALTERNATE, _LIGATURE, _CONTEXT, _CHAINED, _EXTENSION = 1, 2, 3, 4, 5, 6, 7
_SEQUENCES = ("Backtrack", "Input", "LookAhead")
_RULE_SETS = ("PosRuleSet", "SubRuleSet", "ChainPosRuleSet", "ChainSubRuleSet")
_CLASS_DEFS = ("ClassDef", "BacktrackClassDef", "InputClassDef", "LookAheadClassDef")
_COVERAGE_LISTS = ("Coverage", "BacktrackCoverage", "InputCoverage", "LookAheadCoverage")


def _read_copy(font: FontSource) -> TTFont:
    try:
        data = font.path.read_bytes()
    except OSError as error:
        raise InputFontError(f"Cannot read {font.path} again: {error.strerror}; check that it still exists.") from error
    number = -1 if font.face is None else font.face
    return TTFont(io.BytesIO(data), fontNumber=number, recalcBBoxes=False, recalcTimestamp=False)


def _save(ttfont: TTFont, font: FontSource, output) -> None:
    """Compile (:func:`compiled_bytes`, wrapped as the output's extension says) and write atomically."""
    atomic_write_bytes(output, compiled_bytes(ttfont, check_output_kind(font, output), output))
    log.debug("wrote %s", output)


def choose_binary(font: FontSource, group: CandidateGroup, chosen: str, output) -> None:
    """Write ``output``: ``font`` with ``chosen`` first among ``group``'s candidates in its set, salt and aalt."""
    ttfont = _read_copy(font)
    members = set(group.names)
    gsub = ttfont["GSUB"].table
    for lookup in gsub.LookupList.Lookup:
        for lookup_type, subtable in lookup_subtables(lookup):
            if lookup_type == _SINGLE:
                for key, value in list(subtable.mapping.items()):
                    if value in members:
                        subtable.mapping[key] = chosen
            elif lookup_type == _ALTERNATE:
                for listed in subtable.alternates.values():
                    places = [index for index, glyph in enumerate(listed) if glyph in members]
                    if chosen in listed:
                        order = [chosen] + [listed[index] for index in places if listed[index] != chosen]
                        for index, glyph in zip(places, order):
                            listed[index] = glyph
    _save(ttfont, font, output)


def remove_binary(font: FontSource, concept: str, names: Sequence[str], whole: bool, output, *,
                  force: bool = False) -> str | None:
    """Write ``output``: ``font`` without the glyphs ``names`` and, with ``whole``, without ``concept``.

    Returns the family given back, or None when the names stay. ``force`` is for formats that write more than
    the one output, which :func:`wai_font.fontio.editing.edit_output` checked.
    """
    ttfont = TTFont(io.BytesIO(_read_bytes(font)), fontNumber=-1 if font.face is None else font.face,
                    recalcBBoxes=False)
    glyf_bytes = {}
    if "glyf" in ttfont:
        glyf_bytes = {name: glyph.data for name, glyph in ttfont["glyf"].glyphs.items() if hasattr(glyph, "data")}
    decompile_tables(ttfont)
    removed = set(names)
    extents = _extents(ttfont, names)
    concepts = earlier_concepts(ttfont)
    _strip_gdef(ttfont, removed)
    if "GPOS" in ttfont:
        _strip_layout(ttfont["GPOS"].table, removed, positioning=True)
    if "kern" in ttfont:
        _strip_kern(ttfont["kern"], removed)
    name_ids: set[int] = set()
    markers, singles = markers_by_name_id(ttfont), marker_single_lookups(ttfont)
    was_single = {index for name_id, (marked, listed, _) in markers.items()
                  if marked == concept and removed & set(listed) for index in singles.get(name_id, ())}
    if "GSUB" in ttfont:
        name_ids = _strip_gsub(ttfont, removed, was_single)
    _strip_glyph_tables(ttfont, removed)
    family = _rewrite_markers(ttfont, font, concept, removed, whole, name_ids, concepts)
    _measure_again(ttfont, extents)
    if "glyf" in ttfont:
        glyphs = ttfont["glyf"].glyphs
        for name, data in glyf_bytes.items():
            if name in glyphs:
                glyphs[name] = Glyph(data)
    _save(ttfont, font, output)
    return family


def _read_bytes(font: FontSource) -> bytes:
    try:
        return font.path.read_bytes()
    except OSError as error:
        raise InputFontError(f"Cannot read {font.path} again: {error.strerror}; check that it still exists.") from error


# --- layout: the inverse of kerning.py and features.py ------------------------------------------------------


def _coverage_without(coverage: ot.Coverage | None, removed: Collection[str]) -> tuple[ot.Coverage | None, list[int]]:
    """A fresh coverage without ``removed``, and the indices of the entries kept (for parallel arrays)."""
    if coverage is None:
        return None, []
    kept = [index for index, glyph in enumerate(coverage.glyphs) if glyph not in removed]
    if len(kept) == len(coverage.glyphs):
        return coverage, kept
    fresh = ot.Coverage()
    fresh.glyphs = [coverage.glyphs[index] for index in kept]
    return fresh, kept


def _classes_without(class_def: ot.ClassDef | None, removed: Collection[str]) -> ot.ClassDef | None:
    if class_def is None or not any(glyph in class_def.classDefs for glyph in removed):
        return class_def
    fresh = ot.ClassDef()
    fresh.classDefs = {glyph: value for glyph, value in class_def.classDefs.items() if glyph not in removed}
    return fresh


def _parallel(subtable, coverage_field: str, records: list, removed: Collection[str]) -> list:
    """Set the subtable's coverage without ``removed``; returns ``records`` (parallel to it) kept alike."""
    fresh, kept = _coverage_without(getattr(subtable, coverage_field), removed)
    if fresh is getattr(subtable, coverage_field):
        return records
    setattr(subtable, coverage_field, fresh)
    return [records[index] for index in kept]


def _strip_marks(subtable, removed, coverage: str, array: str, records: str) -> None:
    container = getattr(subtable, array)
    setattr(container, records, _parallel(subtable, coverage, getattr(container, records), removed))


def _names(rule) -> Iterable[str]:
    for field in _SEQUENCES:
        yield from getattr(rule, field, None) or []


def _strip_contextual(subtable, removed: Collection[str]) -> None:
    if subtable.Format == 1:
        set_field = next(field for field in _RULE_SETS if hasattr(subtable, field))
        rule_field = set_field[: -len("Set")]
        rule_sets = _parallel(subtable, "Coverage", getattr(subtable, set_field), removed)
        setattr(subtable, set_field, rule_sets)
        for rule_set in rule_sets:
            rules = getattr(rule_set, rule_field, None) if rule_set is not None else None
            if rules and any(glyph in removed for rule in rules for glyph in _names(rule)):
                setattr(rule_set, rule_field, [rule for rule in rules if not any(g in removed for g in _names(rule))])
    elif subtable.Format == 2:
        subtable.Coverage, _ = _coverage_without(subtable.Coverage, removed)
        for field in _CLASS_DEFS:
            if hasattr(subtable, field):
                setattr(subtable, field, _classes_without(getattr(subtable, field), removed))
    elif subtable.Format == 3:
        for field in _COVERAGE_LISTS:
            coverages = getattr(subtable, field, None)
            if isinstance(coverages, list):
                setattr(subtable, field, [_coverage_without(coverage, removed)[0] for coverage in coverages])


def _strip_positioning(lookup_type: int, subtable, removed: Collection[str]) -> None:
    match lookup_type:
        case 1 if subtable.Format == 1:
            subtable.Coverage, _ = _coverage_without(subtable.Coverage, removed)
        case 1:
            subtable.Value = _parallel(subtable, "Coverage", subtable.Value, removed)
        case 2 if subtable.Format == 1:
            subtable.PairSet = _parallel(subtable, "Coverage", subtable.PairSet, removed)
            for pair_set in subtable.PairSet:
                if any(record.SecondGlyph in removed for record in pair_set.PairValueRecord):
                    pair_set.PairValueRecord = [r for r in pair_set.PairValueRecord if r.SecondGlyph not in removed]
        case 2:
            subtable.Coverage, _ = _coverage_without(subtable.Coverage, removed)
            subtable.ClassDef1 = _classes_without(subtable.ClassDef1, removed)
            subtable.ClassDef2 = _classes_without(subtable.ClassDef2, removed)
        case 3:
            subtable.EntryExitRecord = _parallel(subtable, "Coverage", subtable.EntryExitRecord, removed)
        case 4 | 5 | 6:
            for fields in MARK_ATTACHMENT_ARRAYS[lookup_type]:
                _strip_marks(subtable, removed, *fields)
        case 7 | 8:
            _strip_contextual(subtable, removed)
        case _:
            pass


def _opened(lookup: ot.Lookup, extension: int) -> list[tuple[int, object]]:
    return [(subtable.ExtensionLookupType, subtable.ExtSubTable) if lookup.LookupType == extension
            else (lookup.LookupType, subtable) for subtable in lookup.SubTable]


def _strip_layout(table, removed: Collection[str], *, positioning: bool) -> None:
    """GPOS (``positioning``) or the contextual rules of GSUB: every entry naming a removed glyph goes."""
    if table.LookupList is None:
        return
    for lookup in table.LookupList.Lookup:
        for lookup_type, subtable in _opened(lookup, 9 if positioning else _EXTENSION):
            if positioning:
                _strip_positioning(lookup_type, subtable, removed)
            elif lookup_type in (_CONTEXT, _CHAINED):
                _strip_contextual(subtable, removed)


def _strip_gdef(ttfont: TTFont, removed: Collection[str]) -> None:
    if "GDEF" not in ttfont:
        return
    gdef = ttfont["GDEF"].table
    gdef.GlyphClassDef = _classes_without(gdef.GlyphClassDef, removed)
    gdef.MarkAttachClassDef = _classes_without(gdef.MarkAttachClassDef, removed)
    mark_sets = getattr(gdef, "MarkGlyphSetsDef", None)
    if mark_sets is not None:
        mark_sets.Coverage = [_coverage_without(coverage, removed)[0] for coverage in mark_sets.Coverage]


def _strip_kern(kern, removed: Collection[str]) -> None:
    for subtable in kern.kernTables:
        table = getattr(subtable, "kernTable", None)
        if table is not None and any(left in removed or right in removed for left, right in table):
            subtable.kernTable = {pair: value for pair, value in table.items()
                                  if pair[0] not in removed and pair[1] not in removed}


def _strip_substitution(lookup_type: int, subtable, removed: Collection[str]) -> bool:
    """Drop what names a removed glyph from one substitution subtable; whether anything went."""
    if lookup_type == _SINGLE:
        gone = [key for key, value in subtable.mapping.items() if key in removed or value in removed]
        for key in gone:
            del subtable.mapping[key]
        return bool(gone)
    if lookup_type == _ALTERNATE:
        changed = False
        for key, listed in list(subtable.alternates.items()):
            kept = [glyph for glyph in listed if glyph not in removed]
            if len(kept) == len(listed) and key not in removed:
                continue
            changed = True
            # A list that is only the base itself was wai-font's padding (salt 1 left the base alone).
            if key in removed or not kept or all(glyph == key for glyph in kept):
                del subtable.alternates[key]
            else:
                subtable.alternates[key] = kept
        return changed
    if lookup_type in (_CONTEXT, _CHAINED):
        _strip_contextual(subtable, removed)
    return False


def _is_empty(lookup_type: int, subtable) -> bool:
    if lookup_type == _SINGLE:
        return not subtable.mapping
    if lookup_type == _ALTERNATE:
        return not subtable.alternates
    return False


def _single_again(lookup: ot.Lookup) -> None:
    """A lookup of one-glyph alternate lists back as the single substitutions wai-font turned it from."""
    retype_lookup(lookup, _SINGLE, lambda alternate: otl.buildSingleSubstSubtable(
        {glyph: listed[0] for glyph, listed in alternate.alternates.items()}))


def _strip_gsub(ttfont: TTFont, removed: Collection[str], was_single: Collection[int]) -> set[int]:
    """Take the removed glyphs out of GSUB and delete what is left empty; returns the name IDs of deleted sets.

    ``was_single``: the lookups the marker says were single substitutions before the run (turned back once
    every list is one glyph again)."""
    gsub = ttfont["GSUB"].table
    if gsub.LookupList is None:
        return set()
    emptied: set[int] = set()
    touched: set[int] = set()
    for index, lookup in enumerate(gsub.LookupList.Lookup):
        opened = _opened(lookup, _EXTENSION)
        changed = [_strip_substitution(lookup_type, subtable, removed) for lookup_type, subtable in opened]
        if any(changed):
            touched.add(index)
            if all(_is_empty(lookup_type, subtable) for lookup_type, subtable in opened):
                emptied.add(index)
    for index in sorted((touched & set(was_single)) - emptied):
        lookup = gsub.LookupList.Lookup[index]
        opened = _opened(lookup, _EXTENSION)
        if opened and all(
                lookup_type == _ALTERNATE and all(len(listed) == 1 for listed in subtable.alternates.values())
                for lookup_type, subtable in opened):
            _single_again(lookup)
    lost = _delete_lookups(gsub, emptied) if emptied else set()
    return _delete_empty_features(gsub, ttfont, lost)


def _delete_lookups(gsub, emptied: set[int]) -> set[int]:
    """Delete the lookups ``emptied`` and remap every lookup index; returns the ids of the features that lost one."""
    remap = {}
    kept = []
    for index, lookup in enumerate(gsub.LookupList.Lookup):
        if index not in emptied:
            remap[index] = len(kept)
            kept.append(lookup)
    gsub.LookupList.Lookup = kept
    features = [record.Feature for record in gsub.FeatureList.FeatureRecord]
    variations = getattr(gsub, "FeatureVariations", None)
    for record in variations.FeatureVariationRecord if variations else ():
        features += [substitution.Feature for substitution in record.FeatureTableSubstitution.SubstitutionRecord]
    lost = set()
    for feature in features:
        if any(index in emptied for index in feature.LookupListIndex):
            lost.add(id(feature))
        feature.LookupListIndex = [remap[index] for index in feature.LookupListIndex if index in remap]
    for lookup in kept:
        for lookup_type, subtable in _opened(lookup, _EXTENSION):
            for field in ("SubstLookupRecord", "ChainSubstLookupRecord"):
                for rule in _rules_with(subtable, field):
                    for record in getattr(rule, field):
                        record.LookupListIndex = remap.get(record.LookupListIndex, record.LookupListIndex)
    return lost


def _rules_with(subtable, field: str) -> list:
    """The rules (or the subtable itself, format 3) of a contextual subtable that hold ``field`` records."""
    if hasattr(subtable, field):
        return [subtable]
    found = []
    for set_field in ("SubRuleSet", "SubClassSet", "ChainSubRuleSet", "ChainSubClassSet"):
        for rule_set in getattr(subtable, set_field, None) or []:
            for rule_field in ("SubRule", "SubClassRule", "ChainSubRule", "ChainSubClassRule"):
                found += [rule for rule in getattr(rule_set, rule_field, None) or [] if hasattr(rule, field)]
    return found


def _delete_empty_features(gsub, ttfont: TTFont, lost: set[int]) -> set[int]:
    """Delete the features left without lookups by the deletion (``lost``: their ids), and the language systems and
    scripts left with none of their features; a feature, language system or script empty before stays."""
    records = gsub.FeatureList.FeatureRecord
    gone = {index for index, record in enumerate(records)
            if id(record.Feature) in lost and not record.Feature.LookupListIndex}
    name_ids = {getattr(records[index].Feature.FeatureParams, "UINameID", None) for index in gone} - {None}
    if gone:
        remap = {}
        kept = []
        for index, record in enumerate(records):
            if index not in gone:
                remap[index] = len(kept)
                kept.append(record)
        gsub.FeatureList.FeatureRecord = kept
        scripts = gsub.ScriptList.ScriptRecord
        emptied_scripts = set()
        for script in scripts:
            langsys = [script.Script.DefaultLangSys] + [record.LangSys for record in script.Script.LangSysRecord]
            for system in (system for system in langsys if system is not None):
                lost_one = any(index in gone for index in system.FeatureIndex)
                system.FeatureIndex = [remap[index] for index in system.FeatureIndex if index in remap]
                if system.ReqFeatureIndex != 0xFFFF:
                    system.ReqFeatureIndex = remap.get(system.ReqFeatureIndex, 0xFFFF)
                if lost_one and not system.FeatureIndex and system is script.Script.DefaultLangSys:
                    script.Script.DefaultLangSys = None  # wai-font gave it (give_default_langsys)
                    emptied_scripts.add(id(script))
        # A script left with no language system was added for the bases' text (reach_base_scripts).
        gsub.ScriptList.ScriptRecord = [s for s in scripts if id(s) not in emptied_scripts or s.Script.LangSysRecord]
        variations = getattr(gsub, "FeatureVariations", None)
        for record in variations.FeatureVariationRecord if variations else ():
            substitutions = record.FeatureTableSubstitution.SubstitutionRecord
            record.FeatureTableSubstitution.SubstitutionRecord = [s for s in substitutions if s.FeatureIndex not in gone]
            for substitution in record.FeatureTableSubstitution.SubstitutionRecord:
                substitution.FeatureIndex = remap[substitution.FeatureIndex]
    if gone and not gsub.ScriptList.ScriptRecord and not gsub.FeatureList.FeatureRecord and not gsub.LookupList.Lookup:
        del ttfont["GSUB"]  # wai-font made it (ensure_gsub)
    return name_ids


# --- glyph tables ----------------------------------------------------------------------------------------------


def _strip_glyph_tables(ttfont: TTFont, removed: Collection[str]) -> None:
    order = [name for name in ttfont.getGlyphOrder() if name not in removed]
    if "glyf" in ttfont:
        glyf = ttfont["glyf"]
        for name in removed:
            if name in glyf.glyphs:
                del glyf[name]
    for tag in ("hmtx", "vmtx"):
        if tag in ttfont:
            for name in removed:
                ttfont[tag].metrics.pop(name, None)
    if "VORG" in ttfont:
        for name in removed:
            ttfont["VORG"].VOriginRecords.pop(name, None)
    if "hdmx" in ttfont:
        hdmx = ttfont["hdmx"]
        hdmx.hdmx = {ppem: {g: w for g, w in ((g, widths[g]) for g in widths) if g not in removed}
                     for ppem, widths in hdmx.hdmx.items()}
    if "LTSH" in ttfont:
        for name in removed:
            ttfont["LTSH"].yPels.pop(name, None)
    if "gvar" in ttfont:
        for name in removed:
            ttfont["gvar"].variations.pop(name, None)
    for tag in ("CFF ", "CFF2"):
        if tag in ttfont:
            _strip_cff(ttfont[tag].cff, ttfont.getGlyphOrder(), removed)
    if "post" in ttfont and hasattr(ttfont["post"], "extraNames"):
        ttfont["post"].extraNames = [name for name in ttfont["post"].extraNames if name not in removed]
    for tag, field in (("HVAR", "AdvWidthMap"), ("VVAR", "AdvHeightMap")):
        if tag in ttfont:
            _strip_metrics_maps(ttfont[tag].table, field, order, removed)
    ttfont.setGlyphOrder(order)


def _strip_cff(cff, old_order: Sequence[str], removed: Collection[str]) -> None:
    for font_name in cff.fontNames:
        top = cff[font_name]
        char_strings = top.CharStrings
        if char_strings.charStringsAreIndexed:
            index = char_strings.charStringsIndex
            kept = [position for position, glyph in enumerate(top.charset) if glyph not in removed]
            items = [index[position] for position in kept]
            index.items = items
            for attribute in ("file", "offsets"):
                if hasattr(index, attribute):
                    delattr(index, attribute)
            char_strings.charStrings = {top.charset[position]: new for new, position in enumerate(kept)}
        else:
            char_strings.charStrings = {g: v for g, v in char_strings.charStrings.items() if g not in removed}
        if hasattr(top, "FDSelect"):
            select = top.FDSelect
            select.gidArray = [fd for fd, glyph in zip(select.gidArray, old_order) if glyph not in removed]
        top.charset = [glyph for glyph in top.charset if glyph not in removed]
        top.numGlyphs = len(top.charset)


def _strip_metrics_maps(table, advance_field: str, order: Sequence[str], removed: Collection[str]) -> None:
    for field in (advance_field, "LsbMap", "RsbMap", "TsbMap", "BsbMap", "VOrgMap"):
        mapping = getattr(table, field, None)
        if mapping is not None:
            for name in removed:
                mapping.mapping.pop(name, None)
    advance = getattr(table, advance_field, None)
    if advance is not None and advance.mapping == {name: index for index, name in enumerate(order)}:
        # The identity wai-font wrote out where the font had no map (implicit: glyph n, delta set n).
        setattr(table, advance_field, None)


# --- names -------------------------------------------------------------------------------------------------


def _referenced_name_ids(ttfont: TTFont) -> set[int]:
    """Name IDs something other than a wai-font marker points at (feature names, fvar, STAT)."""
    found: set[int] = set()
    for tag in ("GSUB", "GPOS"):
        if tag in ttfont and ttfont[tag].table.FeatureList is not None:
            for record in ttfont[tag].table.FeatureList.FeatureRecord:
                params = record.Feature.FeatureParams
                for field in ("UINameID", "FeatUILabelNameID", "FeatUITooltipTextNameID", "SampleTextNameID"):
                    if getattr(params, field, None):
                        found.add(getattr(params, field))
    if "fvar" in ttfont:
        fvar = ttfont["fvar"]
        found |= {axis.axisNameID for axis in fvar.axes}
        found |= {i.subfamilyNameID for i in fvar.instances} | {i.postscriptNameID for i in fvar.instances}
    if "STAT" in ttfont:
        stat = ttfont["STAT"].table
        found.add(getattr(stat, "ElidedFallbackNameID", None))
        for axis in stat.DesignAxisRecord.Axis if stat.DesignAxisRecord else ():
            found.add(axis.AxisNameID)
        for value in stat.AxisValueArray.AxisValue if stat.AxisValueArray else ():
            found.add(value.ValueNameID)
    return found


def _rewrite_markers(ttfont: TTFont, font: FontSource, concept: str, removed: Collection[str], whole: bool,
                     set_name_ids: set[int], concepts: Sequence[str]) -> str | None:
    """The markers without the removed glyphs; with ``whole`` the set's name and the family rename go too."""
    name_table = ttfont["name"]
    singles = marker_single_lookups(ttfont)
    for name_id, (marked, names, version) in markers_by_name_id(ttfont).items():
        if marked != concept or not any(name in removed for name in names):
            continue
        kept = [name for name in names if name not in removed]
        if kept:
            for record in name_table.names:
                if record.nameID == name_id:
                    record.string = marker_text(concept, kept, version, singles.get(name_id, ()))
        else:
            name_table.removeNames(nameID=name_id)
    if not whole:
        return None
    referenced = _referenced_name_ids(ttfont)
    for name_id in set_name_ids - referenced:
        name_table.removeNames(nameID=name_id)
    restored = family_without_concept(font.family, concepts, concept)
    if restored is not None:
        unrename_binary(ttfont, font.family, restored, to_original=len(set(concepts)) == 1)
    return restored


# --- aggregates ------------------------------------------------------------------------------------------------


def _box(ttfont: TTFont, name: str) -> tuple[int, int, int, int] | None:
    if "glyf" in ttfont:
        glyph = ttfont["glyf"][name]
        if glyph.numberOfContours == 0:
            return None
        return int(glyph.xMin), int(glyph.yMin), int(glyph.xMax), int(glyph.yMax)
    top = ttfont["CFF2" if "CFF2" in ttfont else "CFF "].cff.topDictIndex[0]
    pen = BoundsPen(None)
    top.CharStrings[name].draw(pen)
    if pen.bounds is None:
        return None
    x_min, y_min, x_max, y_max = pen.bounds
    return math.floor(x_min), math.floor(y_min), math.ceil(x_max), math.ceil(y_max)


def _extents(ttfont: TTFont, names: Sequence[str]) -> dict[str, set[int]]:
    """What the removed glyphs contribute to each aggregate (field -> their values)."""
    found: dict[str, set[int]] = {}
    for name in names:
        box = _box(ttfont, name)
        if box is None:
            continue
        x_min, y_min, x_max, y_max = box
        advance, lsb = ttfont["hmtx"][name]
        for field, value in (("xMin", x_min), ("yMin", y_min), ("xMax", x_max), ("yMax", y_max),
                             ("minLeftSideBearing", lsb), ("minRightSideBearing", advance - lsb - (x_max - x_min)),
                             ("xMaxExtent", lsb + (x_max - x_min))):
            found.setdefault(field, set()).add(value)
        if "glyf" in ttfont:
            points, contours = ttfont["glyf"][name].getMaxpValues()
            found.setdefault("maxPoints", set()).add(points)
            found.setdefault("maxContours", set()).add(contours)
    return found


def _measure_again(ttfont: TTFont, extents: Mapping[str, set[int]]) -> None:
    """Each aggregate a removed glyph reached, measured again over the glyphs left (the input's own values
    where the font's were measured; a value that was stale before the add comes back measured)."""
    head = ttfont["head"]
    boxes = None
    for field in ("xMin", "yMin", "xMax", "yMax"):
        if getattr(head, field) in extents.get(field, ()):
            boxes = boxes if boxes is not None else [b for b in (_box(ttfont, n) for n in ttfont.getGlyphOrder()) if b]
            column = ("xMin", "yMin", "xMax", "yMax").index(field)
            values = [box[column] for box in boxes]
            setattr(head, field, (min if field.endswith("Min") else max)(values))
    if "CFF " in ttfont and boxes is not None:
        top = ttfont["CFF "].cff.topDictIndex[0]
        if hasattr(top, "FontBBox"):
            top.FontBBox = [head.xMin, head.yMin, head.xMax, head.yMax]
    hhea = ttfont["hhea"]
    fields = ("minLeftSideBearing", "minRightSideBearing", "xMaxExtent")
    if any(getattr(hhea, field) in extents.get(field, ()) for field in fields):
        scratch = copy.copy(hhea)
        scratch.recalc(ttfont)
        for field in fields:
            if getattr(hhea, field) in extents.get(field, ()):
                setattr(hhea, field, getattr(scratch, field))
    maxp = ttfont["maxp"]
    if maxp.tableVersion == 0x00010000 and any(
            getattr(maxp, field) in extents.get(field, ()) for field in ("maxPoints", "maxContours")):
        scratch = copy.copy(maxp)
        scratch.recalc(ttfont)
        for field in ("maxPoints", "maxContours"):
            if getattr(maxp, field) in extents.get(field, ()):
                setattr(maxp, field, getattr(scratch, field))

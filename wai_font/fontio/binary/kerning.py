"""Giving each alternate its base glyph's positioning: kerning, marks and GDEF classes.

A new glyph kerns like nothing and takes no marks until GPOS says otherwise (Quicksand: 16 of the 16
kerned pairs with B came out wrong, and accents lost their offsets). So wherever the base glyph
appears in positioning data, the alternate is added beside it with the same values:

* SinglePos and PairPos format 1: the base's records (values, pair sets) are copied; pair records
  whose second glyph is the base are duplicated for the alternate.
* PairPos format 2: the alternate joins the base's class on both sides.
* CursivePos, MarkBasePos, MarkLigPos, MarkMarkPos: the base's anchors are copied.
* GDEF: glyph class, mark attachment class and mark glyph sets.
* Legacy ``kern`` format 0 pairs, only where the font has no GPOS ``kern`` feature. That table is for
  software that kerns character glyphs only (Windows GDI, PowerPoint), and fontbakery's
  ``kern_table`` check fails a font whose ``kern`` pairs name a glyph that no ``cmap`` maps, which an
  alternate never is. Where GPOS has ``kern``, every OpenType shaper (HarfBuzz, DirectWrite, CoreText)
  kerns from GPOS and ignores the legacy table, so it is left as it was and the check still passes.
  Where it has not (Gentium), HarfBuzz kerns from the legacy table, so the alternate's pairs are added
  there, and the returned warning says that fontbakery's check will flag them.

Extension lookups (GPOS type 9) are opened. Alternates are appended at the end of the glyph order, so
appending them at the end of a coverage keeps it sorted by glyph ID and the parallel record arrays
aligned. Coverages and class definitions are replaced by copies before editing, because fontTools
may share one object between subtables whose record arrays differ.

Not handled: contextual positioning (types 7 and 8) that names the base glyph; such rules do not
fire for the alternate.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping

from fontTools.ttLib import TTFont
from fontTools.ttLib.tables import otTables as ot

_EXTENSION_POS = 9


def _with_glyphs(coverage: ot.Coverage, added: list[str]) -> ot.Coverage:
    fresh = ot.Coverage()
    fresh.glyphs = list(coverage.glyphs) + added
    return fresh


def _copied_classes(class_def: ot.ClassDef | None, pairs: Mapping[str, str]) -> ot.ClassDef | None:
    if class_def is None or not any(base in class_def.classDefs for base in pairs):
        return class_def
    fresh = ot.ClassDef()
    fresh.classDefs = dict(class_def.classDefs)
    for base, alt in pairs.items():
        if base in class_def.classDefs:
            fresh.classDefs[alt] = class_def.classDefs[base]
    return fresh


def _extend_parallel(coverage: ot.Coverage, records: list, pairs: Mapping[str, str]) -> ot.Coverage:
    """Append a copy of each base's record (the array parallel to ``coverage``) for its alternate."""
    position = {glyph: index for index, glyph in enumerate(coverage.glyphs)}
    added = [alt for base, alt in pairs.items() if base in position]
    if not added:
        return coverage
    for base, alt in pairs.items():
        if base in position:
            records.append(copy.deepcopy(records[position[base]]))
    return _with_glyphs(coverage, added)


def _single_pos(subtable, pairs: Mapping[str, str]) -> None:
    if subtable.Format == 1:
        added = [alt for base, alt in pairs.items() if base in subtable.Coverage.glyphs]
        if added:
            subtable.Coverage = _with_glyphs(subtable.Coverage, added)
    else:
        subtable.Coverage = _extend_parallel(subtable.Coverage, subtable.Value, pairs)


def _pair_pos(subtable, pairs: Mapping[str, str]) -> None:
    if subtable.Format == 1:
        for pair_set in subtable.PairSet:
            seconds = {record.SecondGlyph: record for record in pair_set.PairValueRecord}
            for base, alt in pairs.items():
                if base in seconds:
                    duplicate = copy.deepcopy(seconds[base])
                    duplicate.SecondGlyph = alt
                    pair_set.PairValueRecord.append(duplicate)
        # After the second-glyph pass, so the alternate's own pairs include alternate + alternate.
        subtable.Coverage = _extend_parallel(subtable.Coverage, subtable.PairSet, pairs)
    else:
        added = [alt for base, alt in pairs.items() if base in subtable.Coverage.glyphs]
        if added:
            subtable.Coverage = _with_glyphs(subtable.Coverage, added)
        subtable.ClassDef1 = _copied_classes(subtable.ClassDef1, pairs)
        subtable.ClassDef2 = _copied_classes(subtable.ClassDef2, pairs)


def _mark_records(subtable, pairs: Mapping[str, str], coverage: str, array: str, records: str) -> None:
    container = getattr(subtable, array)
    setattr(subtable, coverage, _extend_parallel(getattr(subtable, coverage), getattr(container, records), pairs))


def _positioning_subtable(lookup_type: int, subtable, pairs: Mapping[str, str]) -> None:
    match lookup_type:
        case 1:
            _single_pos(subtable, pairs)
        case 2:
            _pair_pos(subtable, pairs)
        case 3:
            subtable.Coverage = _extend_parallel(subtable.Coverage, subtable.EntryExitRecord, pairs)
        case 4:
            _mark_records(subtable, pairs, "MarkCoverage", "MarkArray", "MarkRecord")
            _mark_records(subtable, pairs, "BaseCoverage", "BaseArray", "BaseRecord")
        case 5:
            _mark_records(subtable, pairs, "MarkCoverage", "MarkArray", "MarkRecord")
            _mark_records(subtable, pairs, "LigatureCoverage", "LigatureArray", "LigatureAttach")
        case 6:
            _mark_records(subtable, pairs, "Mark1Coverage", "Mark1Array", "MarkRecord")
            _mark_records(subtable, pairs, "Mark2Coverage", "Mark2Array", "Mark2Record")
        case _:
            pass


def _inherit_gpos(gpos: ot.GPOS, pairs: Mapping[str, str]) -> None:
    if gpos.LookupList is None:
        return
    for lookup in gpos.LookupList.Lookup:
        for subtable in lookup.SubTable:
            if lookup.LookupType == _EXTENSION_POS:
                _positioning_subtable(subtable.ExtensionLookupType, subtable.ExtSubTable, pairs)
            else:
                _positioning_subtable(lookup.LookupType, subtable, pairs)


def _inherit_gdef(gdef: ot.GDEF, pairs: Mapping[str, str]) -> None:
    gdef.GlyphClassDef = _copied_classes(gdef.GlyphClassDef, pairs)
    gdef.MarkAttachClassDef = _copied_classes(gdef.MarkAttachClassDef, pairs)
    mark_sets = getattr(gdef, "MarkGlyphSetsDef", None)
    if mark_sets is not None:
        mark_sets.Coverage = [
            _with_glyphs(coverage, [alt for base, alt in pairs.items() if base in coverage.glyphs])
            for coverage in mark_sets.Coverage
        ]


def _inherit_legacy_kern(kern, pairs: Mapping[str, str]) -> list[str]:
    """Copy the bases' format 0 pairs to the alternates; returns the alternates that got pairs."""
    added: set[str] = set()
    for subtable in kern.kernTables:
        table = getattr(subtable, "kernTable", None)
        if table is None:
            continue
        for (left, right), value in list(table.items()):
            new_left, new_right = pairs.get(left), pairs.get(right)
            if new_left is not None:
                table[(new_left, right)] = value
            if new_right is not None:
                table[(left, new_right)] = value
            if new_left is not None and new_right is not None:
                table[(new_left, new_right)] = value
            added.update(glyph for glyph in (new_left, new_right) if glyph is not None)
    return [alt for alt in pairs.values() if alt in added]


def has_gpos_kerning(ttfont: TTFont) -> bool:
    """Whether GPOS has a ``kern`` feature, so that shapers ignore a legacy ``kern`` table."""
    if "GPOS" not in ttfont or ttfont["GPOS"].table.FeatureList is None:
        return False
    return any(record.FeatureTag == "kern" for record in ttfont["GPOS"].table.FeatureList.FeatureRecord)


def inherit_positioning(ttfont: TTFont, pairs: Mapping[str, str]) -> list[str]:
    """Give each alternate (``pairs``: base -> alternate) its base's GPOS, GDEF and ``kern`` data.

    The alternates must already be in the glyph order, after every other glyph, in the order of
    ``pairs``. Returns warnings for the user (a legacy ``kern`` table that now names alternates).
    """
    warnings: list[str] = []
    if "GDEF" in ttfont:
        _inherit_gdef(ttfont["GDEF"].table, pairs)
    if "GPOS" in ttfont:
        _inherit_gpos(ttfont["GPOS"].table, pairs)
    if "kern" in ttfont and not has_gpos_kerning(ttfont):
        added = _inherit_legacy_kern(ttfont["kern"], pairs)
        if added:
            warnings.append(
                f"The font kerns only through its legacy 'kern' table, so {', '.join(added)} now appear there "
                "(HarfBuzz kerns them like their bases); fontbakery's kern_table check flags kern pairs of glyphs "
                "that no cmap maps."
            )
    return warnings

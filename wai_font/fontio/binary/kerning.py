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

* Contextual and chained contextual rules, of GPOS (types 7 and 8) and GSUB (types 5 and 6), through
  extension lookups (:func:`inherit_contexts`): wherever a rule names the base (as its first glyph, in
  its input, backtrack or lookahead), it names the alternate too. Class formats put the alternate in
  the base's class of each class definition, coverage formats add it to each coverage holding the
  base, and glyph formats get a copy of each rule with the alternate in the base's place (every
  combination of places, up to :data:`MAX_RULE_VARIANTS` copies of one rule), right after the rule, and
  a copy of the base's rule set for the alternate. So a Tamil anusvara after ``katamil.bear`` loses its
  advance as after ``katamil``, and a reh after an alternate beh takes its offset. The GSUB rules matter
  where a designer's ``salt`` list that now holds the alternate runs before them.
"""

from __future__ import annotations

import copy
import itertools
from collections.abc import Mapping, Sequence

from fontTools.ttLib import TTFont
from fontTools.ttLib.tables import otTables as ot

_EXTENSION_POS = 9
_EXTENSION_SUBST = 7
_CONTEXT_TYPES = {"GPOS": (7, 8, _EXTENSION_POS), "GSUB": (5, 6, _EXTENSION_SUBST)}
"""Table -> (contextual type, chained contextual type, extension type)."""
MAX_RULE_VARIANTS = 64
"""A glyph-format rule naming bases in more places than this many copies cover gets one copy per place,
and one with every place taken by its alternate, instead of every combination."""
_RULE_SETS = ("PosRuleSet", "SubRuleSet", "ChainPosRuleSet", "ChainSubRuleSet")
_SEQUENCES = ("Backtrack", "Input", "LookAhead")
_CLASS_DEFS = ("ClassDef", "BacktrackClassDef", "InputClassDef", "LookAheadClassDef")
_COVERAGE_LISTS = ("Coverage", "BacktrackCoverage", "InputCoverage", "LookAheadCoverage")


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


MARK_ATTACHMENT_ARRAYS: dict[int, tuple[tuple[str, str, str], tuple[str, str, str]]] = {
    4: (("MarkCoverage", "MarkArray", "MarkRecord"), ("BaseCoverage", "BaseArray", "BaseRecord")),
    5: (("MarkCoverage", "MarkArray", "MarkRecord"), ("LigatureCoverage", "LigatureArray", "LigatureAttach")),
    6: (("Mark1Coverage", "Mark1Array", "MarkRecord"), ("Mark2Coverage", "Mark2Array", "Mark2Record")),
}
"""GPOS mark-to-base, mark-to-ligature and mark-to-mark (lookup types 4-6): the (coverage, array, records)
attribute names of each side, whose records run parallel to the coverage."""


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
        case 4 | 5 | 6:
            for fields in MARK_ATTACHMENT_ARRAYS[lookup_type]:
                _mark_records(subtable, pairs, *fields)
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


def _rule_variants(rule, pairs: Mapping[str, str]) -> list:
    """Copies of a glyph-format rule with alternates in the bases' places (the rule itself not included)."""
    places = [(field, index) for field in _SEQUENCES for index, glyph in enumerate(getattr(rule, field, None) or [])
              if glyph in pairs]
    if not places:
        return []
    if 2 ** len(places) - 1 <= MAX_RULE_VARIANTS:
        choices: Sequence[Sequence[tuple[str, int]]] = [
            combination for size in range(1, len(places) + 1) for combination in itertools.combinations(places, size)]
    else:
        choices = [[place] for place in places] + [places]
    variants = []
    for chosen in choices:
        variant = copy.deepcopy(rule)
        for field, index in chosen:
            sequence = getattr(variant, field)
            sequence[index] = pairs[sequence[index]]
        variants.append(variant)
    return variants


def _glyph_rules(subtable, pairs: Mapping[str, str]) -> None:
    """Format 1: each rule naming a base gets its variants after it; the alternate gets the base's rule set."""
    set_field = next(field for field in _RULE_SETS if hasattr(subtable, field))
    rule_field = set_field[: -len("Set")]
    rule_sets = getattr(subtable, set_field)
    for rule_set in rule_sets:
        rules = getattr(rule_set, rule_field, None) if rule_set is not None else None
        if rules:
            setattr(rule_set, rule_field, [kept for rule in rules for kept in (rule, *_rule_variants(rule, pairs))])
    subtable.Coverage = _extend_parallel(subtable.Coverage, rule_sets, pairs)


def _contextual_subtable(subtable, pairs: Mapping[str, str]) -> None:
    """Name each alternate wherever a contextual or chained contextual subtable names its base."""
    if subtable.Format == 1:
        _glyph_rules(subtable, pairs)
    elif subtable.Format == 2:
        added = [alt for base, alt in pairs.items() if base in subtable.Coverage.glyphs]
        if added:
            subtable.Coverage = _with_glyphs(subtable.Coverage, added)
        for field in _CLASS_DEFS:
            if hasattr(subtable, field):
                setattr(subtable, field, _copied_classes(getattr(subtable, field), pairs))
    elif subtable.Format == 3:
        for field in _COVERAGE_LISTS:
            coverages = getattr(subtable, field, None)
            if isinstance(coverages, list):
                setattr(subtable, field, [
                    _with_glyphs(coverage, [alt for base, alt in pairs.items() if base in coverage.glyphs])
                    for coverage in coverages])


def inherit_contexts(ttfont: TTFont, tag: str, pairs: Mapping[str, str]) -> None:
    """In GPOS or GSUB (``tag``), every contextual and chained contextual rule that names a base names its
    alternate too (``pairs``: base -> alternate, already at the end of the glyph order, in this order)."""
    if tag not in ttfont or ttfont[tag].table.LookupList is None:
        return
    context, chained, extension = _CONTEXT_TYPES[tag]
    for lookup in ttfont[tag].table.LookupList.Lookup:
        for subtable in lookup.SubTable:
            lookup_type, actual = ((subtable.ExtensionLookupType, subtable.ExtSubTable)
                                   if lookup.LookupType == extension else (lookup.LookupType, subtable))
            if lookup_type in (context, chained):
                _contextual_subtable(actual, pairs)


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
    """Give each alternate (``pairs``: base -> alternate) its base's GPOS, GDEF and ``kern`` data, and its
    place in the contextual rules of GPOS and GSUB.

    The alternates must already be in the glyph order, after every other glyph, in the order of
    ``pairs``. Returns warnings for the user (a legacy ``kern`` table that now names alternates).
    """
    warnings: list[str] = []
    if "GDEF" in ttfont:
        _inherit_gdef(ttfont["GDEF"].table, pairs)
    if "GPOS" in ttfont:
        _inherit_gpos(ttfont["GPOS"].table, pairs)
    inherit_contexts(ttfont, "GPOS", pairs)
    inherit_contexts(ttfont, "GSUB", pairs)
    if "kern" in ttfont and not has_gpos_kerning(ttfont):
        added = _inherit_legacy_kern(ttfont["kern"], pairs)
        if added:
            warnings.append(
                f"The font kerns only through its legacy 'kern' table, so {', '.join(added)} now appear there "
                "(HarfBuzz kerns them like their bases); fontbakery's kern_table check flags kern pairs of glyphs "
                "that no cmap maps."
            )
    return warnings

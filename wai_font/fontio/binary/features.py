"""Merging the alternates' GSUB features into what a binary font already has.

The font's own features must shape exactly as before, so nothing is recompiled: feaLib would rebuild
the whole GSUB (Quicksand loses ``liga``, ``frac`` and ``locl``) and, with ``tables=["GSUB"]``, drop the
stylistic set's name. Instead new lookups are appended with ``fontTools.otlLib`` and wired in by hand:

* **ssNN.** The first stylistic set no feature of the font uses (a designer's ``ss01`` is never
  reused), holding one single-substitution lookup for every alternate of this run, and named with
  ``FeatureParamsStylisticSet`` pointing at a new name record (ID >= 256) whose text is the concept.
* **salt.** A type-3 (alternate) lookup per base glyph holding all of its alternates. If a lookup of
  the font's ``salt`` already covers the base (the designer's, or wai-font's from an earlier run), the
  new alternate is appended to that list instead: two salt lookups for one glyph would make the
  second unreachable, since the first already replaced the base. So a second run gives ``salt=2``.
  A designer's salt made of single substitutions (Roboto's ``g``) is turned into the same lookup as
  alternate substitutions, each list holding the designer's glyph first: ``salt=1`` still gives the
  designer's glyph for every glyph it covers, and ours comes at index 2. A base the designer's salt
  leaves alone gets the list ``[base, alternate]`` (salt=2), so text with salt on is unchanged; only
  in a font whose salt is none or wai-font's own is a new base's alternate salt=1. ``aalt`` is
  extended the same way, so glyph palettes show the alternate; a base the font's ``aalt`` does not
  cover gets ``[base, alternate]``, so text with ``aalt`` on (value 1) is unchanged too. Further
  candidates of a base (``--candidates``: ``B.bear.2``, ``B.bear.3``, best first) follow its alternate
  in the same lists, so they are the next salt values.
* **Feature variations.** Where a variable font's FeatureVariations swap a base for another form at
  some locations (:func:`variation_forms`), the set and salt map that form to the alternate too.
* Every new feature is added to **every** LangSys of every script: a feature only under ``DFLT`` passes
  OTS yet does nothing for Latin text. A script without a default LangSys gets an empty one first
  (:func:`give_default_langsys`), so text without a language tag, or of a language the font does not
  list, reaches the alternate too. ``DFLT`` is never added: where text of a base's script would select
  no script at all (no GSUB, only ``math``, only ``telu``), that script is added instead
  (:func:`reach_base_scripts`), and default shaping of every other text keeps its shaper.
  ``sortFeatureList`` restores tag order and remaps every feature index afterwards.
* **marker.** A name record (ID >= 256) ``wai-font alternates for "bear": B.bear g.bear; made by wai-font
  0.1.0`` says which glyphs this run added, and which version, so :mod:`wai_font.fontio.binary.inspect` tells them from a designer's ``.alt`` glyphs.
  Where the run turned a designer's single substitutions into alternate lists, ``; single lookups 7`` names
  those lookups, so ``wai-font remove`` gives them back as they were (:mod:`wai_font.fontio.binary.editing`).

What the merge reports is what HarfBuzz does, not what the tables seem to say (:class:`GsubShaper`):
the stylistic set and the salt index are those with which shaping the base's character without a
language tag (as most text comes) gives the alternate; one reached only in some languages is named in
a warning with them. The same shaping, with default features only, finds bases the font always replaces before any ssNN runs (an Arabic letter whose
``init``/``medi``/``fina`` forms stand in for it in joined text, a glyph ``ccmp`` decomposes): their
alternate is never shown, and a warning names the forms to give as glyphs instead. A font whose
text is not laid out with GSUB gets a warning too: an AAT font (``morx``: CoreText and HarfBuzz apply
it and ignore GSUB in horizontal text), and a ``MATH`` font, whose math layout picks glyphs from MATH.
"""

from __future__ import annotations

import copy
import io
import json
import re
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field

import uharfbuzz as hb
from fontTools.otlLib import builder as otl
from fontTools.ttLib import TTFont, newTable
from fontTools.ttLib.tables import otTables as ot
from fontTools.ttLib.tables._c_m_a_p import CmapSubtable
from fontTools.unicodedata import ot_tags_from_script
from fontTools.unicodedata import script as unicode_script
from fontTools.varLib.featureVars import sortFeatureList

from wai_font import __version__
from wai_font.fontio.policy import first_free_set, free_sets

_ALTERNATE_SUBST = 3
_SINGLE_SUBST = 1
_EXTENSION_SUBST = 7
_MARK_CLASS = 3
_TATWEEL = 0x0640
_PUA_B = 0x100000
"""Supplementary Private Use Area-B: where the shaping copy maps unencoded bases, to shape them alone."""
_JOINING_SCRIPTS = frozenset({"Arab", "Syrc", "Mong", "Nkoo", "Phag", "Mand", "Mani", "Adlm", "Rohg", "Sogd", "Chrs", "Ougr"})
"""Scripts whose letters take positional forms when they join (HarfBuzz's script tags)."""
MAX_SALT_TRIED = 8
"""Values of ``salt`` tried when looking for the languages that alone reach an alternate."""
MARKER_PREFIX = "wai-font alternates for "
_MARKER_RE = re.compile(r'^wai-font alternates for ("(?:[^"\\]|\\.)*"): ([^\s;]+(?: [^\s;]+)*)(?:; made by wai-font ([^\s;]+))?'
                        r'(?:; single lookups (\d+(?: \d+)*))?$')
"""A marker; the version part is absent in fonts written before wai-font recorded it, the single lookups part
where the run turned none of the font's lookups into alternate lists."""


@dataclass(frozen=True)
class FeatureMerge:
    """What :func:`add_alternate_features` wired in."""

    feature_tag: str | None
    """The stylistic set used, or None when all twenty were taken."""
    salt_index: dict[str, int]
    """Base glyph -> 1-based value of ``salt`` that HarfBuzz shapes to its new alternate; a base that
    no value reaches is left out (and named in ``warnings``)."""
    warnings: tuple[str, ...] = field(default=())
    """One line each: bases the font always replaces, alternates a shaper does not reach, AAT/MATH fonts."""
    candidate_salt_index: dict[str, dict[str, int | None]] = field(default_factory=dict)
    """Base glyph -> each further candidate (``more``) -> the ``salt`` value HarfBuzz shapes the base to it with."""


def font_feature_tags(ttfont: TTFont) -> set[str]:
    """Every feature tag in the font's GSUB and GPOS."""
    tags: set[str] = set()
    for table_tag in ("GSUB", "GPOS"):
        if table_tag in ttfont and ttfont[table_tag].table.FeatureList is not None:
            tags.update(record.FeatureTag for record in ttfont[table_tag].table.FeatureList.FeatureRecord)
    return tags


def free_stylistic_sets(ttfont: TTFont) -> tuple[str, ...]:
    """``ss01``..``ss20`` that no GSUB or GPOS feature of the font uses, in order."""
    return free_sets(font_feature_tags(ttfont))


def lookup_subtables(lookup: ot.Lookup) -> Iterator[tuple[int, object]]:
    """``(lookup type, subtable)`` pairs with Extension wrappers opened."""
    for subtable in lookup.SubTable:
        if lookup.LookupType == _EXTENSION_SUBST:
            yield subtable.ExtensionLookupType, subtable.ExtSubTable
        else:
            yield lookup.LookupType, subtable


def features_with_tag(gsub: ot.GSUB, tag: str) -> list[ot.FeatureRecord]:
    """The GSUB feature records with ``tag`` (one font may have several, per language)."""
    return [record for record in gsub.FeatureList.FeatureRecord if record.FeatureTag == tag]


def _covering_subtable(gsub: ot.GSUB, record: ot.FeatureRecord, base: str) -> tuple[int, int, object] | None:
    """``(lookup index, type, subtable)`` of the single or alternate substitution ``record`` applies to ``base``.

    Lookups run in LookupList order whatever order a feature lists them in, and within a lookup the
    first subtable covering a glyph is the one that acts on it.
    """
    for index in sorted(record.Feature.LookupListIndex):
        for lookup_type, subtable in lookup_subtables(gsub.LookupList.Lookup[index]):
            if (lookup_type == _SINGLE_SUBST and base in subtable.mapping) or (
                lookup_type == _ALTERNATE_SUBST and base in subtable.alternates
            ):
                return index, lookup_type, subtable
    return None


def alternate_list(gsub: ot.GSUB, record: ot.FeatureRecord, base: str) -> list[str] | None:
    """The alternates list that ``record`` applies to ``base``; None when a single substitution acts first."""
    found = _covering_subtable(gsub, record, base)
    if found is None or found[1] != _ALTERNATE_SUBST:
        return None
    return found[2].alternates[base]


def single_substitutions(gsub: ot.GSUB, record: ot.FeatureRecord) -> dict[str, str]:
    """All ``base -> replacement`` pairs of the single-substitution lookups of ``record``."""
    mapping: dict[str, str] = {}
    for index in record.Feature.LookupListIndex:
        for lookup_type, subtable in lookup_subtables(gsub.LookupList.Lookup[index]):
            if lookup_type == _SINGLE_SUBST:
                for base, replacement in subtable.mapping.items():
                    mapping.setdefault(base, replacement)
    return mapping


def variation_forms(gsub: ot.GSUB, alternates: Mapping[str, str], encoded: set[str]) -> dict[str, str]:
    """``form -> alternate`` for each form a FeatureVariations substitution puts in a base's place.

    A variable font may swap a glyph for another at some locations (``rvrn``, say a simpler dollar sign
    at heavy weights, or any feature's lookups replaced by FeatureVariations); the shaper applies that
    before the stylistic set, which then sees the form, not the base. Mapping the form to the base's
    alternate too keeps the alternate reachable at every location. Only forms no character maps to:
    an encoded glyph (a ``D`` standing in for ``B``) is text of its own and must not change.
    """
    variations = getattr(gsub, "FeatureVariations", None)
    forms: dict[str, str] = {}
    for record in variations.FeatureVariationRecord if variations else ():
        for substitution in record.FeatureTableSubstitution.SubstitutionRecord:
            for index in substitution.Feature.LookupListIndex:
                for lookup_type, subtable in lookup_subtables(gsub.LookupList.Lookup[index]):
                    if lookup_type == _SINGLE_SUBST:
                        for base, form in subtable.mapping.items():
                            if base in alternates and form not in alternates and form not in encoded:
                                forms.setdefault(form, alternates[base])
    return forms


def _new_langsys() -> ot.LangSys:
    langsys = ot.LangSys()
    langsys.LookupOrder = None
    langsys.ReqFeatureIndex = 0xFFFF
    langsys.FeatureIndex = []
    return langsys


def _script_record(tag: str) -> ot.ScriptRecord:
    record = ot.ScriptRecord()
    record.ScriptTag = tag
    record.Script = ot.Script()
    record.Script.DefaultLangSys = _new_langsys()
    record.Script.LangSysRecord = []
    return record


def ensure_gsub(ttfont: TTFont) -> ot.GSUB:
    """The font's GSUB, created empty (no scripts, features or lookups) when missing, its lists made present.

    No script is added here: :func:`reach_base_scripts` adds only the scripts the bases' text needs.
    """
    if "GSUB" not in ttfont:
        table = newTable("GSUB")
        table.table = ot.GSUB()
        table.table.Version = 0x00010000
        table.table.ScriptList = table.table.FeatureList = table.table.LookupList = None
        ttfont["GSUB"] = table
    gsub = ttfont["GSUB"].table
    if gsub.ScriptList is None:
        gsub.ScriptList = ot.ScriptList()
        gsub.ScriptList.ScriptRecord = []
    if gsub.FeatureList is None:
        gsub.FeatureList = ot.FeatureList()
        gsub.FeatureList.FeatureRecord = []
    if gsub.LookupList is None:
        gsub.LookupList = ot.LookupList()
        gsub.LookupList.Lookup = []
    return gsub


_FALLBACK_SCRIPTS = ("DFLT", "dflt", "latn")
"""The script tags a shaper falls back to, in order, for text of a script the font does not list."""
_NEUTRAL_SCRIPTS = frozenset({"Zyyy", "Zinh", "Zzzz"})
"""Common, inherited and unknown: such characters take the script of the text around them."""
_NEW_TAG_SCRIPTS = frozenset({"Mymr"})
"""Scripts whose shaper, for a font listing none of their tags, is the one the newest tag selects (HarfBuzz
shapes Myanmar with its Myanmar shaper unless the script found is ``mymr``, ``DFLT`` or ``latn``). For the
Indic scripts the reverse holds: listing none is the old specification (``deva``), not ``dev2``."""


def _script_tag(script: str) -> str:
    """The OpenType tag whose script record, added where the font lists none of the script's tags, keeps its
    text shaped by the same shaper as before."""
    tags = ot_tags_from_script(script)
    return tags[0] if script in _NEW_TAG_SCRIPTS else tags[-1]


def _text_scripts(ttfont: TTFont, glyphs: set[str] | None = None, neutral_as: str | None = None) -> list[str]:
    """The Unicode scripts (ISO 15924) of the characters mapped to ``glyphs`` (every character when None),
    in code point order; common, inherited and unknown characters count as ``neutral_as`` (None: left out)."""
    found: dict[str, None] = {}
    for code, glyph in sorted((ttfont.getBestCmap() or {}).items()):
        if glyphs is None or glyph in glyphs:
            script = unicode_script(chr(code))
            script = neutral_as if script in _NEUTRAL_SCRIPTS else script
            if script is not None:
                found.setdefault(script, None)
    return list(found)


def reach_base_scripts(ttfont: TTFont, gsub: ot.GSUB, bases: Sequence[str]) -> list[str]:
    """Add a script record for each script of the bases' characters that text of it selects none of; returns
    the tags added.

    The script list keeps its meaning for all other text: ``DFLT`` (and ``latn``, the last fallback) is
    never added as a stand-in, since a shaper then lays out every script the font does not list with
    its default shaper (Ramabhadra, which lists only ``telu``, would lose the dotted circle of a
    Devanagari mark). A base's own script is added, under the tag that keeps its shaper (``latn`` for
    a character of no script of its own, such as Font Awesome's private-use icons: alone, its text
    selects ``DFLT``, ``dflt`` or ``latn``). Where ``latn`` is new and would become every unlisted
    script's fallback, each other script of the font's characters that the font does not list gets its
    own (empty) record too, which keeps its shaper as it was. The new records hold no features of the font: only wai-font's
    own join them, so default shaping is the same.
    """
    records = gsub.ScriptList.ScriptRecord
    listed = {str(record.ScriptTag) for record in records}
    if listed & set(_FALLBACK_SCRIPTS):
        return []  # text of every unlisted script falls back to a script the new features join
    # A character of no script of its own (a digit, a private-use icon) standing alone selects DFLT,
    # dflt or latn: latn is the one that may be added.
    needed = [script for script in _text_scripts(ttfont, set(bases), neutral_as="Latn")
              if not listed & set(ot_tags_from_script(script))]
    added = [_script_tag(script) for script in needed]
    if "latn" in added:
        added += [_script_tag(script) for script in _text_scripts(ttfont)
                  if script not in needed and not listed & set(ot_tags_from_script(script))]
    # A script OpenType has no tag of its own for is left to the fallback; DFLT and dflt are never added.
    added = list(dict.fromkeys(tag for tag in added if tag not in listed and tag not in ("DFLT", "dflt")))
    records.extend(_script_record(tag) for tag in added)
    records.sort(key=lambda record: record.ScriptTag)
    return added


def give_default_langsys(gsub: ot.GSUB) -> None:
    """Give each script without a default language system an empty one, which the new features then join.

    Text of a language the script does not list (or with no language at all, most web pages) takes the
    default language system: in a font whose scripts list only ``JAN`` (a Noto Sans JP web subset), a
    feature added to the listed languages would be reached with ``lang=ja`` only. An empty default
    holds none of the font's features, so default shaping of that text is unchanged.
    """
    for record in gsub.ScriptList.ScriptRecord:
        if record.Script.DefaultLangSys is None:
            record.Script.DefaultLangSys = _new_langsys()


def _all_langsys(gsub: ot.GSUB) -> Iterator[ot.LangSys]:
    for script_record in gsub.ScriptList.ScriptRecord:
        script = script_record.Script
        if script.DefaultLangSys is not None:
            yield script.DefaultLangSys
        for langsys_record in script.LangSysRecord:
            yield langsys_record.LangSys


def _append_lookup(gsub: ot.GSUB, lookup: ot.Lookup) -> int:
    gsub.LookupList.Lookup.append(lookup)
    return len(gsub.LookupList.Lookup) - 1


def _append_feature(gsub: ot.GSUB, tag: str, lookup_indices: list[int], params=None) -> int:
    record = ot.FeatureRecord()
    record.FeatureTag = tag
    record.Feature = ot.Feature()
    record.Feature.FeatureParams = params
    record.Feature.LookupListIndex = list(lookup_indices)
    gsub.FeatureList.FeatureRecord.append(record)
    return len(gsub.FeatureList.FeatureRecord) - 1


def _add_stylistic_set(ttfont: TTFont, gsub: ot.GSUB, tag: str, alternates: Mapping[str, str], concept: str) -> None:
    lookup_index = _append_lookup(gsub, otl.buildLookup([otl.buildSingleSubstSubtable(dict(alternates))]))
    params = ot.FeatureParamsStylisticSet()
    params.Version = 0
    params.UINameID = ttfont["name"].addMultilingualName({"en": concept}, ttFont=ttfont, minNameID=256, mac=False)
    feature_index = _append_feature(gsub, tag, [lookup_index], params)
    for langsys in _all_langsys(gsub):
        langsys.FeatureIndex.append(feature_index)


def _to_alternate_lookup(lookup: ot.Lookup) -> None:
    """Turn a single-substitution lookup into the same substitutions as one-glyph alternate lists.

    ``sub g by g.alt`` and ``sub g from [g.alt]`` are the same for feature value 1, so the lookup does
    for the font exactly what it did, and a list can now take a second alternate.
    """

    def alternate_of(single) -> ot.AlternateSubst:
        alternate = ot.AlternateSubst()
        alternate.Format = 1
        alternate.alternates = {glyph: [replacement] for glyph, replacement in single.mapping.items()}
        return alternate

    retype_lookup(lookup, _ALTERNATE_SUBST, alternate_of)


def retype_lookup(lookup: ot.Lookup, lookup_type: int, convert: Callable[[object], object]) -> None:
    """Give ``lookup`` every subtable ``convert`` makes of its own, as lookups of ``lookup_type``.

    An extension lookup (type 7) stays one: each wrapper keeps its place and takes the new subtable.
    """
    converted = []
    for subtable in lookup.SubTable:
        if lookup.LookupType == _EXTENSION_SUBST:
            subtable.ExtSubTable = convert(subtable.ExtSubTable)
            subtable.ExtensionLookupType = lookup_type
            converted.append(subtable)
        else:
            converted.append(convert(subtable))
    lookup.SubTable = converted
    if lookup.LookupType != _EXTENSION_SUBST:
        lookup.LookupType = lookup_type


def _extend_alternates(gsub: ot.GSUB, tag: str, base: str, alts: Sequence[str], extended: set[int],
                       new_lookup: int, converted: set[int]) -> int:
    """Give every ``tag`` record a way to reach ``alts`` (in order): its list for ``base``, else ``new_lookup``.

    Returns the 1-based position the first of ``alts`` takes in the first list it joined (1 when it joined none).
    """
    position = None
    for record in features_with_tag(gsub, tag):
        found = _covering_subtable(gsub, record, base)
        if found is not None and found[1] == _SINGLE_SUBST:
            # A lookup appended after it would never see the base, which this one already replaced.
            _to_alternate_lookup(gsub.LookupList.Lookup[found[0]])
            converted.add(found[0])
        alternates = alternate_list(gsub, record, base)
        if alternates is None:
            record.Feature.LookupListIndex.append(new_lookup)
            continue
        if id(alternates) not in extended:
            # One list object can be shared by several records (salt and aalt often share a lookup).
            alternates.extend(alts)
            extended.add(id(alternates))
        position = position or alternates.index(alts[0]) + 1
    return position or 1


def _langsys_without(gsub: ot.GSUB, tag: str) -> list[ot.LangSys]:
    records = gsub.FeatureList.FeatureRecord
    return [
        langsys
        for langsys in _all_langsys(gsub)
        if not any(records[index].FeatureTag == tag for index in langsys.FeatureIndex)
    ]


def _has_designer_salt(gsub: ot.GSUB, ours: set[str]) -> bool:
    """Whether a ``salt`` lookup of the font puts a glyph no wai-font run added (not in ``ours``) in some place.

    wai-font writes single and alternate substitutions only, so a salt of any other kind (EB Garamond's
    is a ligature substitution) is the designer's.
    """
    for record in features_with_tag(gsub, "salt"):
        for index in record.Feature.LookupListIndex:
            for lookup_type, subtable in lookup_subtables(gsub.LookupList.Lookup[index]):
                if lookup_type not in (_SINGLE_SUBST, _ALTERNATE_SUBST):
                    return True
                if lookup_type == _SINGLE_SUBST and any(glyph not in ours for glyph in subtable.mapping.values()):
                    return True
                if lookup_type == _ALTERNATE_SUBST and any(
                        glyph not in ours and glyph != base
                        for base, listed in subtable.alternates.items() for glyph in listed):
                    return True
    return False


def _add_salt(gsub: ot.GSUB, alternates: Mapping[str, Sequence[str]], designer_salt: bool) -> list[int]:
    """Reach each base's ``alternates`` (the alternate, then its further candidates) through salt and aalt.

    With ``designer_salt`` (the font's own salt, :func:`_has_designer_salt`), a base that salt leaves
    alone is listed before its alternates, so text with salt on (value 1) is unchanged and ours is 2.
    """
    lacking = _langsys_without(gsub, "salt")
    extended: set[int] = set()
    converted: set[int] = set()
    fresh_lookups: list[int] = []
    for base, alts in alternates.items():
        salt_lookup = len(gsub.LookupList.Lookup)
        position = _extend_alternates(gsub, "salt", base, alts, extended, salt_lookup, converted)
        if designer_salt:
            position = max(position, 2)
        # When existing salt lists took the alternate everywhere, the fresh lookup would be dead weight.
        if lacking or any(salt_lookup in record.Feature.LookupListIndex for record in gsub.FeatureList.FeatureRecord):
            # Where the designer's list is absent, the base stands in for its entries, so one salt value
            # gives our alternate in every language; a base replaced by itself shows no change.
            padded = [base] * (position - 1) + list(alts)
            _append_lookup(gsub, otl.buildLookup([otl.buildAlternateSubstSubtable({base: padded})]))
            fresh_lookups.append(salt_lookup)
        aalt_lookup = len(gsub.LookupList.Lookup)
        _extend_alternates(gsub, "aalt", base, alts, extended, aalt_lookup, converted)
        if any(aalt_lookup in record.Feature.LookupListIndex for record in gsub.FeatureList.FeatureRecord):
            # A base the font's aalt left alone stays itself at aalt=1 (text with aalt on is unchanged);
            # palettes list the alternates after it.
            _append_lookup(gsub, otl.buildLookup([otl.buildAlternateSubstSubtable({base: [base, *alts]})]))
    if lacking:
        feature_index = _append_feature(gsub, "salt", fresh_lookups)
        for langsys in lacking:
            langsys.FeatureIndex.append(feature_index)
    return sorted(converted)


def _shaping_blob(ttfont: TTFont, extra: Mapping[int, str]) -> bytes:
    """A font of just what substitution reads (cmap, GDEF, GSUB, morx), with ``extra`` code points mapped too."""
    scratch = TTFont(recalcBBoxes=False, recalcTimestamp=False)
    scratch.setGlyphOrder(list(ttfont.getGlyphOrder()))
    # Copies: saving stamps checksums and counts into head and maxp.
    scratch["head"] = copy.deepcopy(ttfont["head"])
    scratch["maxp"] = copy.deepcopy(ttfont["maxp"])
    mapping = dict(ttfont.getBestCmap() or {})
    mapping.update(extra)
    cmap = newTable("cmap")
    cmap.tableVersion = 0
    cmap.tables = []
    for format_, encoding, codes in ((4, 1, {c: g for c, g in mapping.items() if c <= 0xFFFF}), (12, 10, mapping)):
        subtable = CmapSubtable.newSubtable(format_)
        subtable.platformID, subtable.platEncID, subtable.language = 3, encoding, 0
        subtable.cmap = codes
        cmap.tables.append(subtable)
    scratch["cmap"] = cmap
    # HarfBuzz lays out horizontal text with morx whenever a font has one, GSUB or not.
    for tag in ("GDEF", "GSUB", "morx"):
        if tag in ttfont:
            scratch[tag] = ttfont[tag]
    buffer = io.BytesIO()
    scratch.save(buffer)
    return buffer.getvalue()


@dataclass(frozen=True)
class BaseFate:
    """What default shaping does to a base glyph's character."""

    shown: bool
    """The base glyph is in the output for some context and language."""
    shown_joined: bool
    """For a letter of a joining script, the base is in the output of some joined run too (elsewhere: ``shown``)."""
    forms: tuple[str, ...]
    """Glyphs that stand where the base's character was, other than the base itself (marks last)."""


class GsubShaper:
    """HarfBuzz on a font's cmap, GDEF and GSUB, shaping a base glyph the way text would bring it.

    An encoded base is shaped from its character, alone and, in a joining script, in runs of itself
    and between tatweels; an unencoded one (``a.sc``, ``uni0628.init``) from a private code point
    mapped to it, in the default script. Every language the font's GSUB lists for the text's script is
    tried, and a feature reaches an alternate when any of them gives it.
    """

    def __init__(self, ttfont: TTFont, bases: Sequence[str]) -> None:
        self._order = ttfont.getGlyphOrder()
        cmap = ttfont.getBestCmap() or {}
        self._has_tatweel = _TATWEEL in cmap
        lowest: dict[str, int] = {}
        for code in sorted(cmap, reverse=True):
            lowest[cmap[code]] = code
        self._encoded = {base for base in bases if base in lowest}
        unencoded = [base for base in bases if base not in lowest]
        extra = {_PUA_B + index: base for index, base in enumerate(unencoded)}
        self._code = {base: lowest[base] for base in self._encoded} | {base: code for code, base in extra.items()}
        gdef = ttfont["GDEF"].table if "GDEF" in ttfont else None
        classes = gdef.GlyphClassDef.classDefs if gdef is not None and gdef.GlyphClassDef else {}
        self._marks = {name for name, glyph_class in classes.items() if glyph_class == _MARK_CLASS}
        self._languages: dict[str, list[str | None]] = {}
        gsub = ttfont["GSUB"].table if "GSUB" in ttfont else None
        for record in gsub.ScriptList.ScriptRecord if gsub is not None and gsub.ScriptList else ():
            languages = self._languages.setdefault(hb.ot_tag_to_script(str(record.ScriptTag)) or "DFLT", [None])
            languages += [str(lang.LangSysTag) for lang in record.Script.LangSysRecord if lang.LangSysTag not in languages]
        self._font = hb.Font(hb.Face(_shaping_blob(ttfont, extra)))

    def _buffer(self, codes: Sequence[int], language: str | None) -> hb.Buffer:
        buffer = hb.Buffer()
        buffer.add_codepoints(list(codes))
        buffer.guess_segment_properties()
        # Without a language HarfBuzz takes the process locale's; "und" is the default LangSys everywhere.
        buffer.language = "und"
        if language is not None:
            buffer.set_language_from_ot_tag(language)
        return buffer

    def _contexts(self, base: str) -> tuple[list[list[int]], list[list[int]], str | None]:
        code = self._code[base]
        script = self._buffer([code], None).script
        joined: list[list[int]] = []
        if base in self._encoded and script in _JOINING_SCRIPTS:
            joined = [[code, code], [code, code, code]]
            if self._has_tatweel:
                joined += [[_TATWEEL, code], [code, _TATWEEL], [_TATWEEL, code, _TATWEEL]]
        return [[code]], joined, script

    def _runs(self, contexts: list[list[int]], script: str | None, features: Mapping[str, int | bool], every_language=True):
        """``(codes, glyph names with their clusters)`` for each context in each language (or the default one)."""
        languages = self._languages.get(script or "") or self._languages.get("DFLT") or [None]
        languages = languages if every_language else [None]
        for codes in contexts:
            for language in languages:
                yield codes, self._shaped(codes, language, features)

    def fate(self, base: str) -> BaseFate | None:
        """What default shaping does to ``base``; None for an unencoded base, which text never brings alone."""
        if base not in self._encoded:
            return None
        alone, joined, script = self._contexts(base)
        forms: list[str] = []

        def shown_in(contexts: list[list[int]]) -> bool:
            shown = False
            for codes, glyphs in self._runs(contexts, script, {}):
                for name, cluster in glyphs:
                    if name == base:
                        shown = True
                    elif codes[cluster] != _TATWEEL and name not in forms:
                        forms.append(name)
            return shown

        shown_alone = shown_in(alone)
        shown_joined = shown_in(joined) if joined else shown_alone
        ordered = [name for name in forms if name not in self._marks] + [name for name in forms if name in self._marks]
        return BaseFate(shown=shown_alone or shown_joined, shown_joined=shown_joined, forms=tuple(ordered))

    def reaches(self, base: str, alt: str, features: Mapping[str, int | bool], every_language: bool = True) -> bool:
        """Whether shaping ``base`` with ``features`` gives ``alt`` in some context and language."""
        alone, joined, script = self._contexts(base)
        runs = self._runs(alone + joined, script, features, every_language)
        return any(any(name == alt for name, _ in glyphs) for _, glyphs in runs)

    def salt_index(self, gsub: ot.GSUB, base: str, alt: str) -> int | None:
        """The first value of ``salt`` HarfBuzz shapes ``base`` to ``alt`` with, without a language tag, or None.

        Without a language tag is how most text comes (a web page without ``lang``); a designer's salt
        may be absent from some languages, or list other alternates there.
        """
        longest = 1
        for record in features_with_tag(gsub, "salt"):
            for index in record.Feature.LookupListIndex:
                for lookup_type, subtable in lookup_subtables(gsub.LookupList.Lookup[index]):
                    if lookup_type == _ALTERNATE_SUBST and base in subtable.alternates:
                        longest = max(longest, len(subtable.alternates[base]))
        for value in range(1, longest + 1):
            if self.reaches(base, alt, {"salt": value}, every_language=False):
                return value
        return None

    def languages_reaching(self, base: str, alt: str, features: Mapping[str, int | bool]) -> list[str]:
        """The language systems of the base's script in which ``features`` shape ``base`` to ``alt``."""
        alone, joined, script = self._contexts(base)
        languages = self._languages.get(script or "") or self._languages.get("DFLT") or [None]
        return [language for language in languages if language is not None and any(
            name == alt for codes in alone + joined for name, _ in self._shaped(codes, language, features))]

    def _shaped(self, codes: Sequence[int], language: str | None, features: Mapping[str, int | bool]) -> list[tuple[str, int]]:
        buffer = self._buffer(codes, language)
        hb.shape(self._font, buffer, dict(features))
        return [(self._order[info.codepoint], info.cluster) for info in buffer.glyph_infos]


def marker_text(concept: str, names: Sequence[str], version: str | None = __version__, single: Sequence[int] = ()) -> str:
    """The name record that says which glyphs one wai-font run added, and which version (ASCII, whatever the concept).

    ``single``: the font's salt and aalt lookups of single substitutions the run turned into alternate
    lists (:func:`_to_alternate_lookup`), by index, which ``wai-font remove`` turns back.
    """
    made_by = f"; made by wai-font {version}" if version else ""
    was_single = f"; single lookups {' '.join(map(str, single))}" if single else ""
    return f"{MARKER_PREFIX}{json.dumps(concept)}: {' '.join(names)}{made_by}{was_single}"


def marker_single_lookups(ttfont: TTFont) -> dict[int, tuple[int, ...]]:
    """Name ID of each marker -> the lookups of single substitutions its run turned into alternate lists."""
    found: dict[int, tuple[int, ...]] = {}
    for record in ttfont["name"].names if "name" in ttfont else ():
        if record.nameID >= 256 and record.nameID not in found:
            match = _MARKER_RE.match(record.toUnicode(errors="replace"))
            if match:
                found[record.nameID] = tuple(int(index) for index in (match.group(4) or "").split())
    return found


def markers_by_name_id(ttfont: TTFont) -> dict[int, tuple[str, tuple[str, ...], str | None]]:
    """Name ID -> ``(concept, alternate glyph names, wai-font version or None)`` of every marker record."""
    found: dict[int, tuple[str, tuple[str, ...], str | None]] = {}
    if "name" not in ttfont:
        return found
    for record in ttfont["name"].names:
        if record.nameID < 256 or record.nameID in found:
            continue
        match = _MARKER_RE.match(record.toUnicode(errors="replace"))
        if match:
            found[record.nameID] = (json.loads(match.group(1)), tuple(match.group(2).split()), match.group(3))
    return found


def read_marker_records(ttfont: TTFont) -> list[tuple[str, tuple[str, ...], str | None]]:
    """``(concept, alternate glyph names, wai-font version or None)`` of every marker record, in name-ID order."""
    found = markers_by_name_id(ttfont)
    return [found[name_id] for name_id in sorted(found)]


def read_markers(ttfont: TTFont) -> list[tuple[str, tuple[str, ...]]]:
    """``(concept, alternate glyph names)`` of every wai-font marker record in the font, in name-ID order."""
    return [(concept, names) for concept, names, _ in read_marker_records(ttfont)]


def _font_name(ttfont: TTFont) -> str:
    return str(ttfont["name"].getDebugName(4) or ttfont["name"].getDebugName(1) or "The font")


def _layout_warnings(ttfont: TTFont) -> list[str]:
    name = _font_name(ttfont)
    warnings = []
    if "morx" in ttfont:
        warnings.append(
            f"{name} is laid out with AAT (morx): CoreText and HarfBuzz apply its morx and ignore GSUB in horizontal "
            "text, so no shaper reaches the new ssNN or salt; use an OpenType (GSUB) build of the font."
        )
    if "MATH" in ttfont:
        warnings.append(
            f"{name} is a math font (MATH table): math layout (MathML, LaTeX, equation editors) picks glyphs from MATH "
            "and never applies ssNN or salt, so the alternates show only in ordinary text."
        )
    return warnings


def _fate_warning(ttfont: TTFont, base: str, fate: BaseFate) -> str | None:
    forms = list(fate.forms)
    listing = ", ".join(forms) or "nothing"
    space = (ttfont.getBestCmap() or {}).get(0x20)
    if not fate.shown and forms in ([], [space]):
        # HarfBuzz draws default-ignorable characters (soft hyphen, ZWJ) as an invisible space.
        return f"{base} is never shown in {_font_name(ttfont)}: its character is invisible in text, so its alternate is never seen."
    if not fate.shown:
        return (
            f"{base} is never shown in {_font_name(ttfont)}: its character is shaped to {listing} before any "
            f"stylistic set, so its alternate is never seen; give those forms as the glyphs instead "
            f"(--glyphs {','.join(forms)})."
        )
    if not fate.shown_joined:
        return (
            f"{base} is shown in {_font_name(ttfont)} only where its letter stands alone: joined text uses "
            f"{listing}, which its alternate does not replace; give those forms as glyphs too "
            f"(--glyphs {','.join([base, *forms])})."
        )
    return None


def _reach_warnings(
    ttfont: TTFont, alternates: Mapping[str, str], more: Mapping[str, Sequence[str]], tag: str | None,
    fates: Mapping[str, BaseFate | None], shaper: GsubShaper
) -> tuple[dict[str, int], dict[str, dict[str, int | None]], list[str]]:
    gsub = ttfont["GSUB"].table
    salt_index: dict[str, int] = {}
    candidate_index: dict[str, dict[str, int | None]] = {}
    warnings: list[str] = []
    for base, alt, first in [(b, a, True) for b, a in alternates.items()] + [(b, a, False) for b in more for a in more[b]]:
        index = shaper.salt_index(gsub, base, alt)
        if first and index is not None:
            salt_index[base] = index
        if not first:
            candidate_index.setdefault(base, {})[alt] = index
        fate = fates[base]
        if fate is not None and not fate.shown:
            continue  # its own warning says why nothing reaches it
        missing = [] if index is not None else ["salt"]
        if first and tag is not None and not shaper.reaches(base, alt, {tag: True}, every_language=False):
            missing.append(tag)
        for feature in missing:
            values: list[int | bool] = [True] if feature == tag else list(range(1, MAX_SALT_TRIED + 1))
            languages = list(dict.fromkeys(language for value in values
                                           for language in shaper.languages_reaching(base, alt, {feature: value})))
            if languages:
                warnings.append(
                    f"HarfBuzz reaches {alt} through {feature} in {_font_name(ttfont)} only in text tagged with "
                    f"the language{'s' if len(languages) > 1 else ''} {', '.join(repr(lang) for lang in languages)}: "
                    "an earlier lookup of the font acts on it first elsewhere."
                )
            else:
                warnings.append(
                    f"HarfBuzz does not reach {alt} through {feature} in {_font_name(ttfont)}: "
                    "an earlier lookup of the font acts on it first."
                )
    return salt_index, candidate_index, warnings


def add_alternate_features(ttfont: TTFont, alternates: Mapping[str, str], concept: str,
                           more: Mapping[str, Sequence[str]] | None = None) -> FeatureMerge:
    """Reach ``alternates`` (base -> alternate glyph) through a free ssNN named ``concept`` and salt.

    All alternates of one call share the stylistic set. With all twenty sets taken, only salt
    (and aalt) reach them and ``feature_tag`` is None. ``more`` gives a base further candidates
    (``--candidates``, best first): salt and aalt list them right after its alternate, so the
    alternate is ``salt`` N and its candidates N+1, N+2, ...; the set shows the alternate only. The
    glyphs must already be in the font's glyph order. What HarfBuzz does with the merged GSUB decides
    ``salt_index`` (of the alternates) and ``warnings`` (candidates salt does not reach included).
    """
    more = {base: list(names) for base, names in (more or {}).items() if names}
    tag = first_free_set(font_feature_tags(ttfont))
    gsub = ensure_gsub(ttfont)
    reach_base_scripts(ttfont, gsub, list(alternates))
    give_default_langsys(gsub)
    forms = variation_forms(gsub, alternates, set((ttfont.getBestCmap() or {}).values()))
    reached = {**alternates, **forms}
    if tag is not None:
        _add_stylistic_set(ttfont, gsub, tag, reached, concept)
    base_of = {alt: base for base, alt in alternates.items()}
    ours = {name for _, names, _ in read_marker_records(ttfont) for name in names}
    converted = _add_salt(gsub, {glyph: [alt, *more.get(base_of[alt], ())] for glyph, alt in reached.items()},
                          _has_designer_salt(gsub, ours))
    sortFeatureList(gsub)
    written = [name for base, alt in alternates.items() for name in (alt, *more.get(base, ()))]
    ttfont["name"].addMultilingualName(
        {"en": marker_text(concept, written, single=converted)}, ttFont=ttfont, minNameID=256, mac=False
    )
    shaper = GsubShaper(ttfont, list(alternates))
    fates = {base: shaper.fate(base) for base in alternates}
    warnings = _layout_warnings(ttfont)
    warnings += [line for base, fate in fates.items() if fate is not None and (line := _fate_warning(ttfont, base, fate))]
    salt_index, candidate_index, reach = _reach_warnings(ttfont, alternates, more, tag, fates, shaper)
    # In an AAT font nothing reaches GSUB, which its own warning already says.
    return FeatureMerge(feature_tag=tag, salt_index=salt_index, warnings=tuple(warnings + ([] if "morx" in ttfont else reach)),
                        candidate_salt_index=candidate_index)

"""The GSUB features of a UFO's wai-font alternates, written when the UFO is compiled.

A UFO's ``features.fea`` is the designer's text, so wai-font never edits it. What a run added is a
record in the UFO lib (:data:`wai_font.fontio.policy.ALTERNATES_LIB_KEY`: base, alternate, concept,
stylistic set, in the order added), and ufo2ft turns the record into features at compile time through
wai-font's feature writer (:mod:`wai_font.ufo2ft.features`), which the UFO lib declares under ufo2ft's
``featureWriters`` key. The features it writes, after the designer's (:func:`alternate_feature_blocks`),
are what the feature file would say::

    feature ss02 { featureNames { name "bear"; }; sub B by B.bear; } ss02;
    feature salt { sub B from [B.bear B.cat]; } salt;      # one block: one alternate list per base
    feature aalt { feature salt; } aalt;                    # only when the designer has an aalt

**The designer's own salt stays as it was** (:func:`designer_salt`), as in a binary font
(:mod:`wai_font.fontio.binary.features`). The designer's lookups come first, so where the designer's
salt gives B two alternates, ``salt=1`` and ``2`` still give them, and our list is padded with B itself
(``sub B from [B B B.bear];``): ``salt=3`` gives the bear, since the designer's lookup leaves B alone at
a value it has no alternate for. Where the designer's salt leaves B alone, the list is ``[B B.bear]``,
so text with salt on shapes as before and the bear is ``salt=2``. A designer's single substitution of B
in salt replaces it at every value: no salt value reaches ours then (the stylistic set still does), and
the write says so.

A record's ``forms`` (forms a designspace rule swaps in for the base at some locations, as Roboto Flex's
``dollar.rvrn`` at heavy weights: the rule runs before any stylistic set) are mapped to the alternate
too, in the set and in salt, so the alternate is reached wherever the rule applies.

ufo2ft *skips* a declared writer it cannot import, and the font would silently lose its stylistic set,
so wai-font's own compile path refuses such a UFO first (:func:`check_feature_writers`).
"""

from __future__ import annotations

import re
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass, field

from fontTools.feaLib import ast

from wai_font.errors import InputFontError, OutputError
from wai_font.extras import INSTALL_COMPILE
from wai_font.fontio.policy import (
    ALTERNATES_LIB_KEY,
    FEATURE_WRITER,
    FEATURE_WRITERS_KEY,
    aalt_takes_alternates,
    is_wai_writer,
    salt_lists,
)


def fea_string(text: str) -> str:
    """``text`` as a quoted feature-file name string for the Windows platform.

    The feature-file spec reserves ``"`` and ``\\`` and reads ``\\XXXX`` as a UTF-16 code unit, so those
    two and anything outside printable ASCII are written as escapes (as glyphsLib does).
    """
    out = []
    for char in text:
        if char in '"\\' or not (0x20 <= ord(char) < 0x7F):
            data = char.encode("utf-16-be")
            out += [f"\\{int.from_bytes(data[i:i + 2], 'big'):04x}" for i in range(0, len(data), 2)]
        else:
            out.append(char)
    return '"' + "".join(out) + '"'


class _SetName(ast.FeatureNameStatement):
    """A stylistic set's name, written with :func:`fea_string` whatever fontTools' own escaping does."""

    def __init__(self, concept: str) -> None:
        super().__init__("name", 3, 1, 0x409, concept)

    def asFea(self, indent: str = "") -> str:
        return f"name {fea_string(self.string)};"


@dataclass(frozen=True)
class DesignerSalt:
    """What the designer's own ``salt`` does to the glyphs it covers: what our salt values depend on."""

    present: bool = False
    """Whether the feature file has a salt feature at all (of any rule kind, in any language)."""
    values: Mapping[str, int] = field(default_factory=dict)
    """Glyph -> how many salt values the designer's plain alternate substitutions give it."""
    fixed: frozenset[str] = frozenset()
    """Glyphs a designer's plain single substitution in salt replaces at every value."""


def designer_salt(feature_file: ast.FeatureFile, ours: Collection[str] = ()) -> DesignerSalt:
    """The designer's salt in a parsed feature file (includes followed), with the lookups it references.

    Only substitutions without context decide a glyph's values: a contextual or ligature rule replaces a
    base in some text only, and counts just for ``present``. A rule that puts in one of ``ours`` (the
    alternates of earlier runs, from a ``.alternates.fea`` file the designer included) is wai-font's, not
    the designer's.
    """
    lookups = {s.name: s for s in _walk(feature_file.statements) if isinstance(s, ast.LookupBlock)}
    salts = [s for s in feature_file.statements if isinstance(s, ast.FeatureBlock) and s.name == "salt"]
    values: dict[str, int] = {}
    fixed: set[str] = set()
    seen: set[str] = set()
    present = False
    pending = [statement for block in salts for statement in block.statements]
    while pending:
        statement = pending.pop()
        if isinstance(statement, _SUBSTITUTIONS):
            if _puts_in(statement) & set(ours):
                continue
            present = True
        if isinstance(statement, ast.LookupReferenceStatement) and statement.lookup.name not in seen:
            seen.add(statement.lookup.name)
            pending += lookups.get(statement.lookup.name, statement.lookup).statements
        elif isinstance(statement, ast.Block):
            pending += statement.statements
        elif isinstance(statement, ast.AlternateSubstStatement) and not (statement.prefix or statement.suffix):
            count = len(statement.replacement.glyphSet())
            for glyph in _glyphs(statement.glyph):
                values[glyph] = max(values.get(glyph, 0), count)
        elif (isinstance(statement, ast.SingleSubstStatement)
              and not (statement.prefix or statement.suffix or statement.forceChain)):
            for glyphs in statement.glyphs:
                fixed.update(_glyphs(glyphs))
    return DesignerSalt(present=present, values=values, fixed=frozenset(fixed))


def _puts_in(statement: ast.Statement) -> set[str]:
    """The glyphs a plain single or alternate substitution puts in (none for other kinds)."""
    if isinstance(statement, ast.AlternateSubstStatement):
        return set(_glyphs(statement.replacement))
    if isinstance(statement, ast.SingleSubstStatement):
        return {glyph for replacement in statement.replacements for glyph in _glyphs(replacement)}
    return set()


def salt_values(records: Sequence[Mapping[str, str]], designer: DesignerSalt) -> dict[str, int | None]:
    """Alternate name -> the value of ``salt`` that shapes its base to it (None: none does).

    Shape:
        the records' alternates in salt order per base, after the designer's values for that base.
    """
    values: dict[str, int | None] = {}
    for base, names in salt_lists(records).items():
        offset = _salt_offset(base, designer)
        for position, name in enumerate(names, start=1):
            values[name] = None if base in designer.fixed else offset + position
    return values


def padded_salt_list(glyph: str, alternates: Sequence[str], designer: DesignerSalt) -> list[str] | None:
    """The alternate list our salt rule gives ``glyph``: the glyph itself once per salt value that comes before
    ours (so those values still reach what they did), then ``alternates``; None where the designer's salt
    replaces the glyph at every value (no rule of ours could be reached)."""
    if glyph in designer.fixed:
        return None
    return [glyph] * _salt_offset(glyph, designer) + list(alternates)


def _salt_offset(glyph: str, designer: DesignerSalt) -> int:
    """How many salt values come before ours for ``glyph``: the designer's, or 1 (the glyph itself) where
    the designer's salt leaves it alone, so text with salt on shapes as before."""
    return designer.values.get(glyph) or (1 if designer.present else 0)


def _glyphs(expression: object) -> tuple[str, ...]:
    """The glyph names of a feaLib glyph expression (a name, a class, a class name)."""
    glyph_set = getattr(expression, "glyphSet", None)
    return tuple(glyph_set()) if glyph_set else ()


def _walk(statements: Sequence[ast.Statement]) -> list[ast.Statement]:
    """Every statement, those inside blocks too."""
    found: list[ast.Statement] = []
    pending = list(statements)
    while pending:
        statement = pending.pop()
        found.append(statement)
        if isinstance(statement, ast.Block):
            pending += statement.statements
    return found


def record_tags(records: Sequence[Mapping[str, str]]) -> set[str]:
    """The stylistic sets the records use (an empty ``feature``: reached by salt only)."""
    return {record["feature"] for record in records if record["feature"]}


def alternate_feature_blocks(records: Sequence[Mapping[str, str]], existing: Collection[str],
                             source: str, designer: DesignerSalt = DesignerSalt()) -> list[ast.FeatureBlock]:
    """The ssNN, salt and (where the font has one) aalt blocks for ``records``, as feaLib statements.

    Args:
        records: the alternates in the order added (``base``, ``name``, ``concept``, ``feature``),
            only those whose glyphs the font being compiled has.
        existing: the feature tags the designer's feature file defines.
        source: names the UFO in an error.
        designer: the designer's own salt (:func:`designer_salt`); our lists come after its values.

    Raises:
        InputFontError: a record's stylistic set is also one the designer's features define (added to
            features.fea after wai-font took it), or one set is named after two concepts.
    """
    sets: dict[str, tuple[str, list[Mapping[str, str]]]] = {}
    for record in records:
        tag = record["feature"]
        if not tag:
            continue
        if tag in existing:
            raise InputFontError(
                f"{source}: features.fea defines {tag}, which the wai-font record gives to {record['concept']!r} "
                f"({record['name']}); rename the designer's {tag}, or drop {record['name']} from the lib key "
                f"{ALTERNATES_LIB_KEY!r}."
            )
        concept, members = sets.setdefault(tag, (record["concept"], []))
        if concept != record["concept"]:
            raise InputFontError(f"{source}: the wai-font record names {tag} after both {concept!r} and "
                                 f"{record['concept']!r}; give each concept its own stylistic set.")
        members.append(record)
    blocks = []
    for tag, (concept, members) in sets.items():
        block = ast.FeatureBlock(tag)
        names = ast.NestedBlock(tag, "featureNames")
        names.statements.append(_SetName(concept))
        block.statements.append(names)
        block.statements += [ast.SingleSubstStatement([ast.GlyphName(glyph)], [ast.GlyphName(r["name"])], [], [], False)
                             for r in members for glyph in (r["base"], *_forms(r, records))]
        blocks.append(block)
    if records:
        salt = ast.FeatureBlock("salt")
        lists = salt_lists(records)
        for record in records:
            for form in _forms(record, records):
                lists.setdefault(form, []).append(record["name"])
        padded = {base: padded_salt_list(base, alts, designer) for base, alts in lists.items()}
        salt.statements += [ast.AlternateSubstStatement([], ast.GlyphName(base), [], ast.GlyphClass(alts))
                            for base, alts in padded.items() if alts is not None]
        if salt.statements:
            blocks.append(salt)
        if aalt_takes_alternates(existing):
            aalt = ast.FeatureBlock("aalt")
            aalt.statements.append(ast.FeatureReferenceStatement("salt"))
            blocks.append(aalt)
    return blocks


_SUBSTITUTIONS = (ast.SingleSubstStatement, ast.MultipleSubstStatement, ast.AlternateSubstStatement,
                  ast.LigatureSubstStatement, ast.ChainContextSubstStatement, ast.ReverseChainSingleSubstStatement)


def defines_gsub(feature_file: ast.FeatureFile) -> bool:
    """Whether a parsed feature file substitutes anything (so a font compiled from it alone has a GSUB)."""
    pending = list(feature_file.statements)
    while pending:
        statement = pending.pop()
        if isinstance(statement, _SUBSTITUTIONS):
            return True
        if isinstance(statement, ast.Block):
            pending += statement.statements
    return False


_NAME_ID_25 = re.compile(r'(\bnameid\s+25\b(?:\s+(?:0x[0-9A-Fa-f]+|\d+)){0,3}\s+")([^"]*)(")')


def renamed_variations_prefix(text: str, old_ps_family: str, new_ps_family: str) -> str:
    """``text`` with each ``nameid 25`` (the variations PostScript name prefix) renamed with the family.

    The old PostScript family in it becomes the new one; a prefix of its own (Source Code's
    ``SourceCodeUpright``) gets what the family gained (``SourceCodeUprightBear``). Nothing else changes.
    """
    gained = new_ps_family.removeprefix(old_ps_family)

    def renamed(match: re.Match) -> str:
        value = match.group(2)
        value = value.replace(old_ps_family, new_ps_family, 1) if old_ps_family and old_ps_family in value else value + gained
        return match.group(1) + value[:63] + match.group(3)

    return _NAME_ID_25.sub(renamed, text)


def _forms(record: Mapping[str, str], records: Sequence[Mapping[str, str]]) -> list[str]:
    """The rule forms a record maps to its alternate: none that is itself a base or alternate of the records."""
    taken = {r["base"] for r in records} | {r["name"] for r in records}
    return [form for form in record.get("forms", "").split() if form not in taken]


def reached_by_features(feature_file: ast.FeatureFile, records: Sequence[Mapping[str, str]]) -> bool:
    """Whether the feature file substitutes every record's alternate in its stylistic set and in salt already:
    the designer included the file :func:`wai_font.fontio.ufo.builds.write_alternates_features` wrote (for a
    build with no feature writers), so the writer must not add the lookups again."""
    if not records:
        return False
    outputs: dict[str, set[str]] = {}
    for statement in feature_file.statements:
        if isinstance(statement, ast.FeatureBlock):
            outputs.setdefault(statement.name, set()).update(_substituted(statement))
    return all(record["name"] in outputs.get("salt", set())
               and (not record["feature"] or record["name"] in outputs.get(record["feature"], set()))
               for record in records)


def _substituted(block: ast.Block) -> set[str]:
    """The glyph names single and alternate substitutions of a block (and its lookups) put in."""
    found: set[str] = set()
    pending = list(block.statements)
    while pending:
        statement = pending.pop()
        if isinstance(statement, ast.SingleSubstStatement):
            for replacement in statement.replacements:
                found.update(replacement.glyphSet())
        elif isinstance(statement, ast.AlternateSubstStatement):
            found.update(statement.replacement.glyphSet())
        elif isinstance(statement, ast.Block):
            pending += statement.statements
    return found


def feature_file_tags(feature_file: ast.FeatureFile) -> set[str]:
    """The feature tags a parsed feature file defines at its top level."""
    return {statement.name for statement in feature_file.statements if isinstance(statement, ast.FeatureBlock)}


def check_feature_writers(ufo: object, source: str) -> None:
    """Refuse to compile a UFO with wai-font alternates whose lib would lose their features.

    ufo2ft loads the writers the lib declares and skips, with a logged error, one it cannot import;
    the font would then compile without its stylistic set and salt. So: a UFO with a record must
    declare wai-font's writer, and every declared writer must load.

    Raises:
        OutputError: the writer is not declared, or a declared writer does not load (naming it).
    """
    from ufo2ft.featureWriters import loadFeatureWriters

    lib = ufo.lib  # type: ignore[attr-defined]
    if not lib.get(ALTERNATES_LIB_KEY):
        return
    declared = lib.get(FEATURE_WRITERS_KEY)
    spec = f"{FEATURE_WRITER['module']}::{FEATURE_WRITER['class']}"
    if not isinstance(declared, list) or not any(is_wai_writer(entry) for entry in declared):
        raise OutputError(
            f"{source} has wai-font alternates but its lib key {FEATURE_WRITERS_KEY!r} does not name {spec}, so "
            "ufo2ft would compile them without their stylistic set and salt; run `wai-font add` on it again, "
            "or add that writer to the key."
        )
    try:
        loadFeatureWriters(ufo, ignoreErrors=False)
    except Exception as error:  # an import error, a wrong class or option: all leave features out
        raise OutputError(
            f"{source}: a feature writer its lib declares does not load ({type(error).__name__}: {error}); ufo2ft "
            f"would skip it and drop the alternates' features. Install wai-font where the font is compiled "
            f"({INSTALL_COMPILE}) so {spec} imports."
        ) from error

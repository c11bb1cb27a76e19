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

A record's ``forms`` (forms a designspace rule swaps in for the base at some locations, as Roboto Flex's
``dollar.rvrn`` at heavy weights: the rule runs before any stylistic set) are mapped to the alternate
too, in the set and in salt, so the alternate is reached wherever the rule applies.

ufo2ft *skips* a declared writer it cannot import, and the font would silently lose its stylistic set,
so wai-font's own compile path refuses such a UFO first (:func:`check_feature_writers`).
"""

from __future__ import annotations

import re
from collections.abc import Collection, Mapping, Sequence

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


def record_tags(records: Sequence[Mapping[str, str]]) -> set[str]:
    """The stylistic sets the records use (an empty ``feature``: reached by salt only)."""
    return {record["feature"] for record in records if record["feature"]}


def alternate_feature_blocks(records: Sequence[Mapping[str, str]], existing: Collection[str],
                             source: str) -> list[ast.FeatureBlock]:
    """The ssNN, salt and (where the font has one) aalt blocks for ``records``, as feaLib statements.

    Args:
        records: the alternates in the order added (``base``, ``name``, ``concept``, ``feature``),
            only those whose glyphs the font being compiled has.
        existing: the feature tags the designer's feature file defines.
        source: names the UFO in an error.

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
        salt.statements += [ast.AlternateSubstStatement([], ast.GlyphName(base), [], ast.GlyphClass(list(alts)))
                            for base, alts in lists.items()]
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

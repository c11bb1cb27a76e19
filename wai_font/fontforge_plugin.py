"""wai-font inside FontForge: a plugin with two menu items under Tools > wai-font.

FontForge is the design application a Linux user has. It discovers Python plugins through the
``fontforge_plugin`` entry point group (pyproject.toml names this module), imports the module and
calls its :func:`fontforge_plugin_init`, which registers the menu items with
``fontforge.registerMenuItem`` in the font window:

* **Import alternate SVG...** reads a wai-font SVG (what ``wai-font build`` writes, or a designer's
  redraw of it) into the open font as the alternate of a glyph: glyph ``B.bear`` with the base's
  advance, kerning, anchors and classes (:func:`inherit_positioning`), the outline read and cleaned exactly as ``wai-font add`` reads it, a stylistic set named
  after the concept (the first one the font does not use) and ``salt``; the font's ``aalt`` is rebuilt
  when it has one. The font is changed in FontForge, as any edit is; saving it is the designer's call.
* **Run wai-font add...** runs the ``wai-font add`` command on the file the open font was read from
  and opens what it wrote: the binary writer's full treatment (contextual rules too, names, the
  marker record ``wai-font inspect`` reads), for a font file rather than a FontForge project.

The menu callbacks only ask for paths and names; the work is done by :func:`import_alternate` and
:func:`run_wai_font_add`, which take a FontForge font object and paths, so they run the same headless
(``fontforge -lang=py -script``) as in the application. FontForge's Python must be able to import
wai-font: install it into a virtual environment of FontForge's Python and start FontForge with that
environment's ``site-packages`` on ``PYTHONPATH`` and its ``bin`` on ``PATH`` (docs/toolchain.md,
"FontForge": Debian's system Python refuses ``pip install``, PEP 668).

Outlines reach FontForge through the pen protocol: :func:`wai_font.fontio.ufo.writer.draw_alternate`
draws the contours as the UFO writer stores them (integer points, straight segments as lines) into
FontForge's glyph pen, through fontTools' cu2qu pen on a quadratic (TrueType) layer. The features come
from the same OpenType policy as every other writer (:mod:`wai_font.fontio.policy`,
:func:`wai_font.fontio.ufo.features.alternate_feature_blocks`), as feature-file text FontForge merges.
"""

from __future__ import annotations

import logging
import shutil
import subprocess
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from wai_font.errors import GlyphError, InputFontError, OutputError, WaiFontError
from wai_font.extras import INSTALL_COMPILE
from wai_font.fontio.naming import alternate_glyph_name, concept_suffix
from wai_font.fontio.policy import first_free_set
from wai_font.fontio.svg import read_glyph_svg
from wai_font.fontio.ufo.features import DesignerSalt, alternate_feature_blocks
from wai_font.fontio.ufo.writer import draw_alternate
from wai_font.geometry import clean_outline

log = logging.getLogger(__name__)

MENU = "wai-font"
"""The submenu of FontForge's Tools menu that holds the items."""
READABLE = (".ttf", ".otf", ".ttc", ".otc", ".woff", ".woff2", ".ufo")
"""Files `wai-font add` reads, of those FontForge opens."""
CU2QU_ERROR_EM = 0.001
"""Cubic-to-quadratic tolerance on a TrueType layer, in em: the binary writer's and ufo2ft's."""
DEFAULT_SCRIPTS = (("DFLT", "dflt"), ("latn", "dflt"))
"""Language systems for a font whose lookups name none."""
CONTEXTUAL_KINDS = ("gsub_context", "gsub_contextchain", "gpos_context", "gpos_contextchain")
"""FontForge's lookup types whose rules its Python cannot edit."""


@dataclass(frozen=True)
class ImportedAlternate:
    """What :func:`import_alternate` added to a FontForge font."""

    name: str
    """The new glyph (``B.bear``)."""
    feature_tag: str | None
    """The stylistic set that reaches it, None when all twenty were taken (salt only)."""
    salt_index: int | None
    """The value of ``salt`` that gives it: 1 for the first alternate of its base in a font whose salt is
    none or wai-font's, after the font's own values otherwise; None where the font's own salt replaces the
    base at every value."""
    warnings: tuple[str, ...] = ()


def import_alternate(font, svg: Path, glyph: str, concept: str) -> ImportedAlternate:
    """Add the alternate that ``svg`` draws for ``glyph`` to the FontForge ``font``, with its features.

    Args:
        font: a ``fontforge.font``.
        svg: a wai-font glyph SVG (font units below the hhea ascender, as ``wai-font build`` writes it).
        glyph: the base, by glyph name or as one character (``B``).
        concept: the concept; it names the glyph suffix and the stylistic set.

    Raises:
        GlyphError: the font has no such glyph, or already has the alternate.
        OutlineFileError: the SVG cannot be read or draws nothing (as in ``wai-font add``).
    """
    base = _resolve_glyph(font, glyph)
    name = alternate_glyph_name(base, concept_suffix(concept))
    if name in font:
        raise GlyphError(f"{_label(font)} already has a glyph {name!r}; use another concept or remove it first.")
    contours = clean_outline(read_glyph_svg(Path(svg), _hhea_ascender(font)))
    existing = _feature_tags(font)
    tag = first_free_set(existing)
    salt_alternates = _salt_alternates(font, base)
    designer = _designer_salt(font, base)

    new = font.createChar(-1, name)
    _draw(font, new, contours, name)
    new.width = font[base].width  # after drawing: a new glyph pen resets the glyph, advance included
    new.correctDirection()
    # cu2qu's implied points fall between units; the binary writer rounds too (FontForge flags 0x80000 otherwise).
    new.round()
    positioning_warnings = inherit_positioning(font, base, name)

    record = {"base": base, "name": name, "concept": concept, "feature": tag or ""}
    blocks = [_named_salt(block) for block in alternate_feature_blocks([record], existing, _label(font), designer)]
    warnings = list(positioning_warnings)
    salt: int | None
    if salt_alternates is not None:
        # One alternate list per base, so salt=2 reaches the second concept: extend the existing one.
        subtable, alternates = salt_alternates
        font[base].removePosSub(subtable)
        font[base].addPosSub(subtable, (*alternates, name))
        blocks = [block for block in blocks if block.name != "salt"]
        salt = len(alternates) + 1
    elif base in designer.fixed:
        salt = None
        warnings.append(f"The font's own salt replaces {base} at every value, so no salt value gives {name}"
                        f"{'; it is reached by ' + tag if tag else ''}.")
    else:
        # After the font's own salt (which leaves the base alone) the base stands in once: salt=1 shapes as before.
        salt = 2 if designer.present else 1
    # FontForge rebuilds aalt from every feature; the block the policy writes for files is not needed.
    blocks = [block for block in blocks if block.name != "aalt"]
    _merge_features(font, blocks)
    if "aalt" in existing:
        font.buildOrReplaceAALTFeatures()
    if tag is None:
        warnings.append(f"All twenty stylistic sets of {_label(font)} are taken; {concept!r} is reachable through salt only.")
    log.debug("imported %s into %s (%s, salt %s)", name, _label(font), tag, salt)
    return ImportedAlternate(name=name, feature_tag=tag, salt_index=salt, warnings=tuple(warnings))


def inherit_positioning(font, base: str, name: str) -> list[str]:
    """Give the alternate ``name`` the positioning of ``base`` in the FontForge ``font``, as ``wai-font add`` does.

    Wherever the base is positioned, the alternate is added beside it with the same values
    (:mod:`wai_font.fontio.binary.kerning` does the same to a binary font's GPOS and GDEF):

    * kerning pairs and single positionings of the base's own (``getPosSub``), and pairs of every
      glyph whose second glyph is the base;
    * kerning classes: the alternate joins each class, first or second, that holds the base;
    * anchors (mark to base, ligature, mark to mark, cursive) are copied, as is the GDEF glyph class;
    * mark classes (GDEF mark attachment classes) that hold the base take the alternate too.

    FontForge's Python cannot read or edit the rules of contextual lookups, so where one names the base
    (found in the feature file FontForge writes for it) the alternate stays out of it, and a warning says
    which lookups and that ``Run wai-font add`` gives the full treatment.

    Returns:
        The warnings, one line each.
    """
    source = font[base]
    new = font[name]
    for entry in source.getPosSub("*"):
        subtable, kind, *values = entry
        if kind in ("Pair", "Position"):
            new.addPosSub(subtable, *values)
    for glyph in font.glyphs():
        for entry in glyph.getPosSub("*"):
            subtable, kind, *values = entry
            if kind == "Pair" and values[0] == base:
                glyph.addPosSub(subtable, name, *values[1:])
    for lookup in font.gpos_lookups:
        for subtable in font.getLookupSubtables(lookup):
            if font.isKerningClass(subtable):
                _join_kerning_classes(font, subtable, base, name)
    new.anchorPoints = source.anchorPoints
    new.glyphclass = source.glyphclass
    if font.markClasses:
        font.markClasses = tuple((label, (*glyphs, name) if base in glyphs else glyphs)
                                 for label, glyphs in font.markClasses)
    contextual = _contextual_lookups_naming(font, base)
    if not contextual:
        return []
    return [(f"{_label(font)}: the contextual lookups {', '.join(contextual)} name {base} and FontForge's Python cannot "
             f"edit their rules, so {name} is not in them; Run wai-font add gives an alternate every rule its base has.")]


def _join_kerning_classes(font, subtable: str, base: str, name: str) -> None:
    """Put ``name`` into each class of the kerning class ``subtable`` that holds ``base``."""
    firsts, seconds, offsets = font.getKerningClass(subtable)

    def joined(classes):
        return tuple((*members, name) if members and base in members else (members or ()) for members in classes)

    if any(members and base in members for members in (*firsts, *seconds)):
        font.alterKerningClass(subtable, joined(firsts), joined(seconds), offsets)


def _contextual_lookups_naming(font, base: str) -> list[str]:
    """The contextual lookups (GSUB and GPOS) whose rules, as FontForge writes them in feature syntax, name ``base``."""
    from fontTools.feaLib.lexer import Lexer

    found = []
    with tempfile.TemporaryDirectory(prefix="wai-font-") as folder:
        for lookup in (*font.gsub_lookups, *font.gpos_lookups):
            if font.getLookupInfo(lookup)[0] not in CONTEXTUAL_KINDS:
                continue
            path = Path(folder) / "lookup.fea"
            font.generateFeatureFile(str(path), lookup)
            names = {value for kind, value, _ in Lexer(path.read_text(encoding="utf-8"), str(path))
                     if kind == Lexer.NAME}
            if base in names or f"\\{base}" in names:
                found.append(lookup)
    return found


def wai_font_add_command(font, glyphs: Sequence[str], concept: str, outlines: Sequence[Path], output: Path, *,
                         keep_family: bool = False, executable: str | None = None) -> list[str]:
    """The ``wai-font add`` command line for the file FontForge read ``font`` from.

    Raises:
        InputFontError: the font has no file wai-font reads (a FontForge project, a new font), or it
            has unsaved changes (``wai-font add`` reads the file on disk, not FontForge's copy).
        OutputError: ``wai-font`` is not installed where FontForge looks for programs.
    """
    path = Path(font.path) if font.path else None
    if path is None or path.suffix.lower() not in READABLE:
        raise InputFontError(f"{_label(font)} is not a font file wai-font reads ({', '.join(READABLE)}); generate it "
                             "as one (File > Generate Fonts) and open that, or use Import alternate SVG.")
    if font.changed:
        raise InputFontError(f"{path.name} has changes FontForge has not saved, and wai-font add reads the file; "
                             "generate the font to that file first, or use Import alternate SVG.")
    program = executable or shutil.which("wai-font")
    if program is None:
        raise OutputError("The wai-font command is not on PATH; start FontForge with the bin folder of the environment "
                          f"wai-font is installed in on PATH ({INSTALL_COMPILE}; docs/toolchain.md, FontForge).")
    command = [program, "add", str(path), "--concept", concept]
    for glyph, outline in zip(glyphs, outlines, strict=True):
        command += ["--glyph", glyph, "--outline", str(outline)]
    command += ["-o", str(output)]
    if keep_family:
        command.append("--keep-family")
    return command


def run_wai_font_add(font, glyphs: Sequence[str], concept: str, outlines: Sequence[Path], output: Path, *,
                     keep_family: bool = False, executable: str | None = None) -> str:
    """Run ``wai-font add`` on ``font``'s file (see :func:`wai_font_add_command`): its summary lines.

    Raises:
        OutputError: the command failed; the message is its own one ``error:`` line.
        InputFontError: from :func:`wai_font_add_command`.
    """
    command = wai_font_add_command(font, glyphs, concept, outlines, output, keep_family=keep_family,
                                   executable=executable)
    done = subprocess.run(command, capture_output=True, text=True, timeout=600, check=False)
    if done.returncode != 0:
        lines = [line for line in done.stderr.splitlines() if line.strip()]
        raise OutputError(lines[-1].removeprefix("error: ") if lines else f"wai-font add exited with {done.returncode}.")
    return done.stdout.strip()


def _label(font) -> str:
    return Path(font.path).name if font.path else (font.fontname or "the font")


def _resolve_glyph(font, glyph: str) -> str:
    if glyph in font:
        return glyph
    if len(glyph) == 1:
        found = next((g.glyphname for g in font.glyphs() if g.unicode == ord(glyph)), None)
        if found is not None:
            return found
    raise GlyphError(f"{_label(font)} has no glyph {glyph!r}; give a glyph name from the font view or one character.")


def _hhea_ascender(font) -> float:
    """The hhea ascender: the baseline's y in a wai-font SVG. FontForge may keep it as an offset from the font's top."""
    if not font.hhea_ascent_add:
        return float(font.hhea_ascent)
    tops = [g.boundingBox()[3] for g in font.glyphs() if g.isWorthOutputting()]
    return float(font.hhea_ascent + max(tops, default=font.ascent))


def _draw(font, glyph, contours, name: str) -> None:
    from fontTools.pens.cu2quPen import Cu2QuPen
    from fontTools.pens.pointPen import PointToSegmentPen

    pen = glyph.glyphPen()
    if font.layers[glyph.activeLayer].is_quadratic:
        pen = Cu2QuPen(pen, CU2QU_ERROR_EM * font.em, reverse_direction=False)
    draw_alternate(contours, PointToSegmentPen(pen), name)


def _lookup_features(font) -> list[tuple[str, tuple[tuple[str, tuple[str, ...]], ...]]]:
    """(feature tag, its (script, languages) pairs) of every lookup of the font."""
    found = []
    for lookup in (*font.gsub_lookups, *font.gpos_lookups):
        for tag, scripts in font.getLookupInfo(lookup)[2]:
            found.append((tag, scripts))
    return found


def _feature_tags(font) -> set[str]:
    return {tag for tag, _ in _lookup_features(font)}


def _language_systems(font) -> list[tuple[str, str]]:
    systems: dict[tuple[str, str], None] = {}
    for _, scripts in _lookup_features(font):
        for script, languages in scripts:
            for language in languages:
                systems[(script.strip(), language.strip())] = None
    ordered = sorted(systems, key=lambda s: (s[0] != "DFLT", s[0], s[1] != "dflt", s[1]))
    return ordered or list(DEFAULT_SCRIPTS)


def _salt_alternates(font, base: str) -> tuple[str, tuple[str, ...]] | None:
    """The alternate subtable of a ``salt`` lookup that covers ``base``, and its alternates there."""
    salt_lookups = set(_salt_lookups(font))
    for entry in font[base].getPosSub("*"):
        subtable, kind, *alternates = entry
        if kind == "AltSubs" and font.getLookupOfSubtable(subtable) in salt_lookups:
            return subtable, tuple(alternates)
    return None


WAI_SALT_LOOKUP = "wai_font_salt"
"""The name of the salt lookup an import merges (FontForge keeps it), which tells it from the font's own."""


def _salt_lookups(font) -> list[str]:
    return [lookup for lookup in font.gsub_lookups if any(tag == "salt" for tag, _ in font.getLookupInfo(lookup)[2])]


def _designer_salt(font, base: str) -> DesignerSalt:
    """The font's own salt, as far as the new alternate's salt value depends on it (wai-font's lookups left out)."""
    own = {lookup for lookup in _salt_lookups(font) if not lookup.startswith(WAI_SALT_LOOKUP)}
    fixed = any(kind == "Substitution" and font.getLookupOfSubtable(subtable) in own
                for subtable, kind, *_ in font[base].getPosSub("*"))
    return DesignerSalt(present=bool(own), fixed=frozenset([base]) if fixed else frozenset())


def _named_salt(block):
    """Our salt block with its rules in a lookup named :data:`WAI_SALT_LOOKUP`; other blocks as they are."""
    from fontTools.feaLib import ast

    if block.name != "salt":
        return block
    lookup = ast.LookupBlock(WAI_SALT_LOOKUP)
    lookup.statements = list(block.statements)
    named = ast.FeatureBlock("salt")
    named.statements = [lookup]
    return named


def _merge_features(font, blocks) -> None:
    if not blocks:
        return
    lines = [f"languagesystem {script} {language};" for script, language in _language_systems(font)]
    text = "\n".join([*lines, *(block.asFea() for block in blocks)]) + "\n"
    with tempfile.TemporaryDirectory(prefix="wai-font-") as folder:
        path = Path(folder) / "alternates.fea"
        path.write_text(text, encoding="utf-8")
        font.mergeFeature(str(path))


def _ask_outline(fontforge, glyph_name: str | None):
    svg = fontforge.openFilename("A wai-font SVG (wai-font build --preview-dir writes them)", "", "*.svg")
    if not svg:
        return None
    # build names its SVGs <font>.<base>.<suffix>.svg: offer the base and the concept they carry.
    parts = Path(svg).name.split(".")
    glyph = fontforge.askString(MENU, "Base glyph (name or character):", glyph_name or (parts[-3] if len(parts) >= 3 else ""))
    if not glyph:
        return None
    concept = fontforge.askString(MENU, "Concept (names the glyph suffix and the stylistic set):",
                                  parts[-2] if len(parts) >= 3 else "")
    if not concept:
        return None
    return Path(svg), glyph, concept


def _selected_glyph(font) -> str | None:
    return next((g.glyphname for g in font.selection.byGlyphs), None)


def _import_menu(data, font) -> None:
    import fontforge

    asked = _ask_outline(fontforge, _selected_glyph(font))
    if asked is None:
        return
    svg, glyph, concept = asked
    try:
        done = import_alternate(font, svg, glyph, concept)
    except (WaiFontError, OSError) as error:  # one line in a dialog, never a traceback (FontForge raises OSError)
        fontforge.postError(MENU, str(error))
        return
    reached = " and ".join(part for part in (done.feature_tag, done.salt_index and f"salt={done.salt_index}")
                           if part) or "no feature"
    fontforge.postNotice(MENU, "\n".join([f"Added {done.name}, reached by {reached}.", *done.warnings]))


def _add_menu(data, font) -> None:
    import fontforge

    asked = _ask_outline(fontforge, _selected_glyph(font))
    if asked is None:
        return
    svg, glyph, concept = asked
    source = Path(font.path) if font.path else Path("font.ttf")
    suggested = source.with_name(f"{source.stem}-{concept_suffix(concept)}{source.suffix}")
    output = fontforge.saveFilename("Write the font with the alternate to", str(suggested))
    if not output:
        return
    try:
        summary = run_wai_font_add(font, [glyph], concept, [svg], Path(output))
    except (WaiFontError, subprocess.TimeoutExpired) as error:  # the command's own error line, or why it did not run
        fontforge.postError(MENU, str(error))
        return
    fontforge.open(output)
    fontforge.postNotice(MENU, summary)


def _has_file(data, font) -> bool:
    return bool(font.path) and Path(font.path).suffix.lower() in READABLE


def fontforge_plugin_init(**kwargs) -> None:
    """FontForge's plugin entry: registers Tools > wai-font > Import alternate SVG... and Run wai-font add...."""
    import fontforge

    fontforge.registerMenuItem(_import_menu, None, None, "Font", None, MENU, "Import alternate SVG...")
    fontforge.registerMenuItem(_add_menu, _has_file, None, "Font", None, MENU, "Run wai-font add...")

"""Writing alternates into a new font: the checks every format shares, then the font's own writer.

:func:`write_alternates` is the one call that writes: it refuses, before anything is read again or
written, what no format could do with the request (an output extension the input cannot be written as,
:func:`~wai_font.fontio.output.check_output_kind`; a morph axis on a font that cannot take one,
:func:`~wai_font.fontio.morph.check_morphable`; an outline of several masters for a static font,
:func:`static_or_varying`; further candidates for a format that holds one alternate per glyph), then
hands the request to the writer the font's format registered
(:attr:`FormatHandler.write_alternates <wai_font.fontio.registry.FormatHandler.write_alternates>`):

* a TTF or OTF input (also one face of a collection, or a WOFF/WOFF2) gives a binary font with the same
  outline format, as ``.ttf``/``.otf`` or as ``.woff``/``.woff2`` (:mod:`wai_font.fontio.binary.writer`);
* a UFO gives a ``.ufo``, or a ``.ttf``/``.otf`` compiled from it (:mod:`wai_font.fontio.ufo.writer`);
* a designspace gives a new ``.designspace`` beside its master UFOs (:mod:`wai_font.fontio.designspace.writer`);
* a Glyphs source gives a Glyphs source of the same form, the additions spliced into its text
  (:mod:`wai_font.fontio.glyphsapp.writer`).

Every writer renames the family once (:func:`wai_font.fontio.naming.output_family`), follows the
OpenType policy of :mod:`wai_font.fontio.policy`, never touches its input, and writes its output
atomically (:mod:`wai_font.fontio.output`) only after everything has been checked and compiled.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from wai_font.errors import GlyphError, OutputError
from wai_font.fontio.morph import check_morphable
from wai_font.fontio.output import check_output_kind
from wai_font.fontio.registry import format_of
from wai_font.fontio.types import FontSource, VaryingOutline, WriteReport


def write_alternates(
    font: FontSource,
    concept: str,
    alternates: Mapping[str, Sequence[np.ndarray] | VaryingOutline],
    output: str | Path,
    *,
    family_name: str | None = None,
    keep_family: bool = False,
    force: bool = False,
    dry_run: bool = False,
    morph_axis: bool = False,
    more: Mapping[str, Sequence[Sequence[np.ndarray] | VaryingOutline]] | None = None,
) -> WriteReport:
    """Write a new font holding one alternate per base glyph, reached by a free ssNN and salt.

    ``alternates`` maps base glyph names to closed cubic contours in font units (y up, any
    direction), each of shape (3k, 2), or, in a variable font, to a
    :class:`~wai_font.fontio.types.VaryingOutline` (the outline at each master, point-compatible):
    that alternate varies along the axes like the rest of the font (:mod:`wai_font.fontio.binary.variation`);
    one of one master is a static outline. ``morph_axis`` first gives the font the private ``MRPH``
    axis (:func:`wai_font.fontio.binary.morph.add_morph_axis`; a static TrueType font becomes variable), so
    masters may sit along it (:func:`wai_font.fontio.morph.with_morph`). TTF and OTF inputs (also one face of a collection, or a
    WOFF/WOFF2) give a binary font with the same outline format, as ``.ttf``/``.otf`` or as
    ``.woff``/``.woff2``; a UFO input is handed to
    :func:`wai_font.fontio.ufo.writer.write_ufo_alternates` (``.ufo``, or ``.ttf``/``.otf`` compiled), a
    designspace to :func:`wai_font.fontio.designspace.writer.write_designspace_alternates`.
    With ``dry_run`` every check and the whole compile run, and nothing is written: the returned
    report says what a real write would give. ``more`` gives bases further candidates, best first
    (``wai-font build --candidates``), binary outputs only: written as ``B.bear.2``, ``B.bear.3``
    (:func:`~wai_font.fontio.naming.candidate_glyph_name`), after the alternates in the glyph order,
    and reached as the salt values after the alternate's
    (:func:`~wai_font.fontio.binary.features.add_alternate_features`).

    The family is renamed once (:func:`wai_font.fontio.naming.output_family`): to ``family_name`` when
    given, else to family + concept unless wai-font wrote the input already; ``keep_family`` leaves
    every name record and CFF name as the input has them (only the set's name and the marker are added).

    Raises:
        OutputError: the output's extension does not fit the input (:func:`check_output_kind`), it is
            the input, or it exists without ``force``; checked before anything is read or written.
        GlyphError: a base glyph is missing, an alternate's name is taken, an outline is not closed
            cubic contours of coordinates a font can store, or a varying outline is given for a static
            font or does not fit the font's masters
            (:func:`wai_font.fontio.binary.variation.check_varying_outline`).
    """
    output = Path(output)
    kind = check_output_kind(font, output)
    if morph_axis:
        check_morphable(font)
    alternates = static_or_varying(font, alternates, morph_axis)
    more = {base: outlines for base, outlines in (more or {}).items() if outlines}
    handler = format_of(font)
    if more and not handler.writes_candidates:
        raise OutputError(f"Further candidates are written into binary fonts only, not into {font.path.name}'s "
                          f"{font.format} output; write one alternate per glyph.")
    return handler.write_alternates(font, concept, alternates, output, kind, family_name=family_name,
                                    keep_family=keep_family, force=force, dry_run=dry_run, morph_axis=morph_axis,
                                    more=more)


def static_or_varying(
    font: FontSource, alternates: Mapping[str, Sequence[np.ndarray] | VaryingOutline], morph_axis: bool
) -> dict[str, Sequence[np.ndarray] | VaryingOutline]:
    """A one-master :class:`VaryingOutline` is a static outline; one of several masters needs a variable font
    (or the morph axis, which makes one)."""
    plain: dict[str, Sequence[np.ndarray] | VaryingOutline] = {}
    for base, outline in alternates.items():
        if isinstance(outline, VaryingOutline) and len(outline.masters) == 1:
            plain[base] = outline.masters[0].contours
        elif isinstance(outline, VaryingOutline) and not (font.is_variable or morph_axis):
            raise GlyphError(
                f"The new outline for {base!r} varies over {len(outline.masters)} masters, but {font.path.name} is not "
                "a variable font; give one outline (its default master)."
            )
        else:
            plain[base] = outline
    return plain

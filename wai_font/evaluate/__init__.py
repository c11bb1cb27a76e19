"""Measures of a glyph illustration, as the paper's user study asked them: legibility and font style.

:func:`evaluate_font` scores glyphs of an opened font with the shipped letter classifier: every
wai-font alternate it finds (:func:`wai_font.fontio.inspect_font`), or the glyphs named. Each score
compares the glyph with its letter (the base glyph's character: ``B`` for ``B.bear``) and with the
font's own base glyph (see :mod:`wai_font.evaluate.scores`); a plain letter is the control, its style
score is 1 by construction. The images are framed as the optimiser frames glyphs
(:mod:`wai_font.evaluate.glyph_image`), the network is :mod:`wai_font.evaluate.model`.
"""

from __future__ import annotations

from collections.abc import Sequence

from wai_font.errors import GlyphError
from wai_font.evaluate.glyph_image import glyph_images
from wai_font.evaluate.model import LETTERS
from wai_font.evaluate.scores import GlyphScore, load_classifier, score_images
from wai_font.fontio import FontSource, inspect_font, read_glyph, resolve_glyph

__all__ = ["GlyphScore", "LETTERS", "evaluate_font", "load_classifier"]


def _targets(font: FontSource, specs: Sequence[str] | None) -> list[tuple[str, str]]:
    """(glyph, base glyph) pairs to score: the named glyphs, else every wai-font alternate."""
    alternates = {alt.name: alt.base for alt in inspect_font(font).alternates}
    if specs:
        names = [resolve_glyph(font, spec) for spec in specs]
        return [(name, alternates.get(name, name)) for name in names]
    if not alternates:
        raise GlyphError(
            f"{font.path.name} has no wai-font alternates to evaluate; add some with `wai-font build` or "
            f"`wai-font add`, or name glyphs with --glyphs A,B,c."
        )
    return list(alternates.items())


def _letter_of(font: FontSource, glyph: str, base: str) -> str:
    codes = sorted(code for code, name in font.character_map().items() if name == base)
    letters = [chr(code) for code in codes if chr(code) in LETTERS]
    if not letters:
        what = f"{glyph!r} (an alternate of {base!r})" if glyph != base else repr(glyph)
        raise GlyphError(
            f"{what} in {font.path.name} is not one of the letters the classifier knows (A-Z a-z); "
            "evaluate only Latin letters and their alternates."
        )
    return letters[0]


def evaluate_font(font: FontSource, specs: Sequence[str] | None = None) -> list[GlyphScore]:
    """Legibility and style scores of ``specs`` (characters or glyph names), else of every alternate.

    Raises:
        GlyphError: no alternates and no ``specs``; a glyph that is missing, has no outline, or is not
            an A-Z a-z letter or an alternate of one.
    """
    targets = _targets(font, specs)
    letters = [_letter_of(font, glyph, base) for glyph, base in targets]
    outlines = {name: read_glyph(font, name).contours for pair in targets for name in pair}
    images = glyph_images([(outlines[glyph], font.metrics) for glyph, _ in targets])
    sources = glyph_images([(outlines[base], font.metrics) for _, base in targets])
    return score_images([glyph for glyph, _ in targets], letters, images, sources, font.family)

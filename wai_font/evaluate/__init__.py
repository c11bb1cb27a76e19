"""Measures of a glyph illustration, as the paper's user study asked them: legibility and font style.

:func:`evaluate_font` scores glyphs of an opened font with the shipped letter classifier: every
wai-font alternate it finds (:func:`wai_font.fontio.inspect_font`), or the glyphs named. Each score
compares the glyph with its letter (the base glyph's character: ``B`` for ``B.bear``) and with the
font's own base glyph (see :mod:`wai_font.evaluate.scores`); a plain letter is the control, its style
score is 1 by construction. The images are framed as the optimiser frames glyphs
(:mod:`wai_font.evaluate.glyph_image`), the network is :mod:`wai_font.evaluate.model`.
:func:`score_alternates` is what ``wai-font build`` calls on the font it wrote, for its report and the
proof's caption (:func:`score_caption`). The scores measure a result; nothing optimises them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from wai_font.errors import GlyphError
from wai_font.evaluate.glyph_image import glyph_images
from wai_font.evaluate.model import LETTERS
from wai_font.evaluate.scores import GlyphScore, load_classifier, score_images
from wai_font.fontio import FontSource, inspect_font, read_glyph, resolve_glyph

__all__ = ["GlyphScore", "LETTERS", "evaluate_font", "load_classifier", "score_alternates", "score_caption"]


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


def _letter(font: FontSource, base: str) -> str | None:
    """The classifier letter the font maps to ``base``, or None when it maps none (``a.sc``, ``zero``)."""
    codes = sorted(code for code, name in font.character_map().items() if name == base)
    return next((chr(code) for code in codes if chr(code) in LETTERS), None)


def _letter_of(font: FontSource, glyph: str, base: str) -> str:
    letter = _letter(font, base)
    if letter is None:
        what = f"{glyph!r} (an alternate of {base!r})" if glyph != base else repr(glyph)
        raise GlyphError(
            f"{what} in {font.path.name} is not one of the letters the classifier knows (A-Z a-z); "
            "evaluate only Latin letters and their alternates."
        )
    return letter


def evaluate_font(font: FontSource, specs: Sequence[str] | None = None) -> list[GlyphScore]:
    """Legibility and style scores of ``specs`` (characters or glyph names), else of every alternate.

    Raises:
        GlyphError: no alternates and no ``specs``; a glyph that is missing, has no outline, or is not
            an A-Z a-z letter or an alternate of one.
    """
    targets = _targets(font, specs)
    return _score(font, targets, [_letter_of(font, glyph, base) for glyph, base in targets], font.family)


def score_alternates(font: FontSource, alternates: Mapping[str, str],
                     family: str | None = None) -> dict[str, GlyphScore | None]:
    """Scores of a written font's alternates, given as base -> alternate (``{"B": "B.bear"}``), by base.

    What a build reports: a base the classifier has no letter for (not A-Z a-z) scores None instead of
    failing, since the font itself is fine. ``family`` is the source family left out of the style
    distractors (the input's: the written font may be named ``Roboto Bear``); default the font's own.
    """
    letters = {base: _letter(font, base) for base in alternates}
    known = [(alternates[base], base) for base, letter in letters.items() if letter is not None]
    scores = _score(font, known, [letters[base] for _, base in known], family or font.family) if known else []
    by_base = {base: score for (_, base), score in zip(known, scores)}
    return {base: by_base.get(base) for base in alternates}


def score_caption(score: GlyphScore) -> str:
    """One line for a proof: ``B.bear: legibility 0.97, 4-way 0.99, style 0.62``."""
    return (f"{score.glyph}: legibility {score.legibility:.2f}, 4-way {score.legibility_4way:.2f}, "
            f"style {score.style_4way:.2f}")


def _score(font: FontSource, targets: Sequence[tuple[str, str]], letters: Sequence[str],
           family: str) -> list[GlyphScore]:
    outlines = {name: read_glyph(font, name).contours for pair in targets for name in pair}
    images = glyph_images([(outlines[glyph], font.metrics) for glyph, _ in targets])
    sources = glyph_images([(outlines[base], font.metrics) for _, base in targets])
    return score_images([glyph for glyph, _ in targets], list(letters), images, sources, family)

"""Describing a font: what ``wai-font inspect`` shows, asked of the font's format.

:func:`inspect_font` gives a :class:`~wai_font.fontio.types.FontInfo`: format, names, glyph count, axes,
the features the font has, the stylistic sets still free, and the alternates earlier wai-font runs
added (each with the stylistic set and ``salt`` value HarfBuzz reaches it with). How those are found
depends on the format (:func:`wai_font.fontio.registry.format_of`): a binary font by the marker name
records its runs wrote (:mod:`wai_font.fontio.binary.inspect`), a UFO by its lib record
(:mod:`wai_font.fontio.ufo.inspect`), a designspace by its default master's. Every format then groups
the alternates by concept the same way (:func:`group_concepts`).
"""

from __future__ import annotations

from wai_font.fontio.registry import format_of
from wai_font.fontio.types import FontInfo, FontSource, WaiAlternate, WaiConcept


def inspect_font(font: FontSource) -> FontInfo:
    """Format, names, glyph count, features, free stylistic sets and earlier wai-font alternates."""
    return format_of(font).inspect(font)


def group_concepts(alternates: tuple[WaiAlternate, ...]) -> tuple[WaiConcept, ...]:
    """The alternates grouped by concept, stylistic set and version, in the order they were added.

    A further candidate (``B.bear.2``, reached by salt only) belongs to its alternate's concept and set:
    one concept with N candidates, its alternates first, then the candidates by rank.
    """
    roots = {(alt.base, alt.concept): alt for alt in alternates if alt.candidate == 1}
    groups: dict[tuple[str, str | None, str | None], list[WaiAlternate]] = {}
    for alt in alternates:
        root = roots.get((alt.base, alt.concept), alt)
        groups.setdefault((alt.concept, root.feature_tag, root.version), []).append(alt)
    return tuple(WaiConcept(concept, tag, version, tuple(sorted(alts, key=lambda alt: alt.candidate)),
                            max(alt.candidate for alt in alts))
                 for (concept, tag, version), alts in groups.items())

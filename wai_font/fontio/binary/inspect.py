"""What ``wai-font inspect`` reports about a binary font, including alternates earlier runs added.

wai-font alternates are recognised by the marker each run writes (see :mod:`wai_font.fontio.binary.features`):
a name record (ID >= 256) ``wai-font alternates for "bear": B.bear g.bear; made by wai-font 0.1.0``.
Only glyphs a marker names, that are still in the font, count; the version is None for markers written
before it was recorded. The marker is the only sign: structure cannot tell wai-font's glyphs from a
designer's. DejaVu Serif's salt lists ``g -> g.alt``, Scheherazade's lists ``uni06DD.alt`` and
``uni06DD.altB``, unencoded glyphs reached by no other feature, exactly as a salt-only run of ours; and
Heebo's own ``ss06``, whose UI name is "ss06", maps ``C -> C.ss06``, exactly as a run for the concept
"ss06" would. So a font without a marker has no wai-font alternates and is renamed on its first run (a
font compiled from a UFO gets the markers from the UFO's own record, see :mod:`wai_font.fontio.ufo.compile`).

The stylistic set and salt index reported are what HarfBuzz does with the font
(:class:`wai_font.fontio.binary.features.GsubShaper`): the ``ssNN`` that shapes the base to the
alternate, and the first ``salt`` value that does (``"salt" N`` in CSS and design apps), or None.
:attr:`FontInfo.concepts` groups the alternates by concept (:func:`wai_font.fontio.inspect.group_concepts`):
one entry per concept (and set and version), with its glyphs.
"""

from __future__ import annotations

from wai_font.fontio.binary.features import (
    GsubShaper,
    font_feature_tags,
    free_stylistic_sets,
    read_marker_records,
    single_substitutions,
)
from wai_font.fontio.inspect import group_concepts
from wai_font.fontio.naming import candidate_root
from wai_font.fontio.policy import STYLISTIC_SETS
from wai_font.fontio.types import FontInfo, FontSource, WaiAlternate


def _stylistic_sets_of(ttfont, gsub) -> dict[str, list[tuple[str, str]]]:
    """Alternate glyph -> ``(ssNN tag, UI name)`` of each stylistic set substituting it."""
    found: dict[str, list[tuple[str, str]]] = {}
    for record in gsub.FeatureList.FeatureRecord:
        if record.FeatureTag not in STYLISTIC_SETS:
            continue
        name_id = getattr(record.Feature.FeatureParams, "UINameID", 0)
        entry = (str(record.FeatureTag), str(ttfont["name"].getDebugName(name_id) or "") if name_id else "")
        for alt in single_substitutions(gsub, record).values():
            if entry not in found.setdefault(alt, []):
                found[alt].append(entry)
    return found


def _marked(ttfont) -> list[tuple[str, str, str, str | None, int]]:
    """``(base, alternate, concept, version, candidate)`` for each glyph a wai-font marker names and the font
    still has; ``candidate`` is 1 for the alternate, 2 on for its further candidates."""
    glyphs = set(ttfont.getGlyphOrder())
    found: list[tuple[str, str, str, str | None, int]] = []
    for concept, names, version in read_marker_records(ttfont):
        for alt in names:
            root = candidate_root(alt, names)
            base = root.rpartition(".")[0]  # B.bear.2 is a candidate of B, like B.bear
            if alt in glyphs and base in glyphs and all(alt != entry[1] for entry in found):
                found.append((base, alt, concept, version, int(alt.rpartition(".")[2]) if root != alt else 1))
    return found


def written_by_wai_font(ttfont) -> bool:
    """Whether an earlier wai-font run wrote this binary font: it holds a wai-font marker record.

    A font wai-font wrote is named already (``Quicksand Bear``): the next concept goes in without a
    second rename. A designer's stylistic sets, whatever they are called, never count.
    """
    return bool(read_marker_records(ttfont))


def earlier_concepts(ttfont) -> tuple[str, ...]:
    """The concepts earlier wai-font runs added to a binary font, in the order they were added (its marker records)."""
    return tuple(dict.fromkeys(concept for concept, _, _ in read_marker_records(ttfont)))


def wai_alternates(font: FontSource) -> tuple[WaiAlternate, ...]:
    """Alternates added by earlier wai-font runs, in the order the runs added them."""
    ttfont = font.ttfont
    if ttfont is None or "GSUB" not in ttfont or ttfont["GSUB"].table.FeatureList is None:
        return ()
    gsub = ttfont["GSUB"].table
    found = _marked(ttfont)
    if not found:
        return ()
    shaper = GsubShaper(ttfont, sorted({base for base, *_ in found}))
    sets = _stylistic_sets_of(ttfont, gsub)
    alternates = []
    for base, alt, concept, version, candidate in found:
        # The set named after this concept first; then any other set that substitutes the alternate.
        candidates = sorted(sets.get(alt, []), key=lambda entry: entry[1] != concept)
        tag = next((tag for tag, _ in candidates if shaper.reaches(base, alt, {tag: True}, every_language=False)), None)
        alternates.append(WaiAlternate(base, alt, concept, tag, shaper.salt_index(gsub, base, alt), version, candidate))
    return tuple(alternates)


def inspect_binary(font: FontSource) -> FontInfo:
    """A binary font's format, names, glyph count, axes, features, free stylistic sets and earlier wai-font
    alternates: the binary format's :attr:`~wai_font.fontio.registry.FormatHandler.inspect`."""
    ttfont = font.ttfont
    axes = tuple(axis.axisTag for axis in ttfont["fvar"].axes) if "fvar" in ttfont else ()
    alternates = wai_alternates(font)
    return FontInfo(
        path=str(font.path),
        format=font.format,
        flavor=font.flavor,
        family=font.family,
        style=font.style,
        glyph_count=len(ttfont.getGlyphOrder()),
        is_variable=font.is_variable,
        axes=axes,
        features=tuple(sorted(font_feature_tags(ttfont))),
        free_stylistic_sets=free_stylistic_sets(ttfont),
        alternates=alternates,
        concepts=group_concepts(alternates),
    )

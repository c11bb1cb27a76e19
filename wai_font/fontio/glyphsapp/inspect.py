"""What ``wai-font inspect`` reports about a Glyphs source: its features, axes and the alternates its record lists.

The features are the file's own feature entries (wai-font's set and ``salt`` are real entries there),
``kern`` when it has kerning and ``mark`` when its anchors pair up, which glyphsLib and ufo2ft turn into
features; the alternates are the record's (:mod:`wai_font.fontio.glyphsapp.records`) whose glyphs the
source still has, with the salt value HarfBuzz gives them: the record's order after the font's own salt values.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from wai_font.fontio.glyphsapp.reader import glyphs_masters
from wai_font.fontio.glyphsapp.records import glyphs_designer_salt, glyphs_records
from wai_font.fontio.inspect import group_concepts
from wai_font.fontio.policy import free_sets
from wai_font.fontio.types import FontInfo, FontSource, WaiAlternate

if TYPE_CHECKING:
    from glyphsLib.classes import GSFont
from wai_font.fontio.ufo.features import record_tags, salt_values


def inspect_glyphs(font: FontSource) -> FontInfo:
    """Describe a Glyphs source: format, axes, features, free stylistic sets and the alternates wai-font added."""
    masters = glyphs_masters(font)
    gsfont = masters.source
    names = {glyph.name for glyph in gsfont.glyphs}
    records = [r for r in glyphs_records(font) if r["name"] in names]
    tags = {feature.name for feature in gsfont.features} | record_tags(records) | ({"salt"} if records else set())
    if any(master_kerning for master_kerning in (gsfont.kerning or {}).values()):
        tags.add("kern")
    if _has_mark_anchors(gsfont):
        tags.add("mark")
    values = salt_values(records, glyphs_designer_salt(gsfont))
    found = tuple(
        WaiAlternate(base=r["base"], name=r["name"], concept=r["concept"], feature_tag=r["feature"] or None,
                     salt_index=values[r["name"]], version=r.get("version"))
        for r in records
    )
    return FontInfo(
        path=str(font.path), format=font.format, flavor=font.flavor, family=font.family, style=font.style,
        glyph_count=len(names), is_variable=font.is_variable, axes=masters.tags if font.is_variable else (),
        features=tuple(sorted(tags)), free_stylistic_sets=free_sets(tags), alternates=found,
        concepts=group_concepts(found),
    )


def _has_mark_anchors(gsfont: GSFont) -> bool:
    anchors = {anchor.name for glyph in gsfont.glyphs for layer in glyph.layers for anchor in layer.anchors}
    return any(name.startswith("_") and name[1:] in anchors for name in anchors)

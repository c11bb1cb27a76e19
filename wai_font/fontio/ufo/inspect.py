"""What ``wai-font inspect`` reports about a UFO source: its features and the alternates its record lists.

A UFO's features are those its features.fea defines (includes inlined,
:func:`wai_font.fontio.ufo.includes.read_features`), those wai-font's record gives to its stylistic sets,
``salt`` once it has alternates, ``kern`` when it has kerning and ``mark`` when its anchors pair up
(``top`` and ``_top``), which ufo2ft's writers turn into features. The alternates are the record's
(:func:`wai_font.fontio.ufo.records.wai_records`) whose glyphs the UFO still has, with the salt index
the record's order gives them after the designer's own salt values (:func:`wai_font.fontio.ufo.features.salt_values`).
"""

from __future__ import annotations

from pathlib import Path

import ufoLib2

from wai_font.fontio.inspect import group_concepts
from wai_font.fontio.policy import free_sets
from wai_font.fontio.types import FontInfo, FontSource, WaiAlternate
from wai_font.fontio.ufo.features import designer_salt, feature_file_tags, record_tags, salt_values
from wai_font.fontio.ufo.includes import read_features
from wai_font.fontio.ufo.records import wai_records

def inspect_ufo(font: FontSource) -> FontInfo:
    """Describe a UFO source: its features, free stylistic sets and the alternates wai-font added."""
    ufo = font.ufo
    features = read_features(ufo.features.text or "", ufo.keys(), Path(font.path), font.include_root)
    records = [r for r in wai_records(ufo, Path(font.path)) if r["name"] in ufo]
    tags = feature_file_tags(features.tree) | record_tags(records) | ({"salt"} if records else set())
    if ufo.kerning:
        tags.add("kern")
    if _has_mark_anchors(ufo):
        tags.add("mark")
    values = salt_values(records, designer_salt(features.tree, ours=[r["name"] for r in records]))
    found = tuple(
        WaiAlternate(
            base=r["base"],
            name=r["name"],
            concept=r["concept"],
            feature_tag=r["feature"] or None,
            salt_index=values[r["name"]],
            version=r.get("version"),
        )
        for r in records
    )
    return FontInfo(
        path=str(font.path),
        format="ufo",
        flavor="UFO",
        family=font.family,
        style=font.style,
        glyph_count=len(ufo),
        is_variable=False,
        axes=(),
        features=tuple(sorted(tags)),
        free_stylistic_sets=free_sets(tags),
        alternates=found,
        concepts=group_concepts(found),
    )


def _has_mark_anchors(ufo: ufoLib2.Font) -> bool:
    names = {a.name for glyph in ufo for a in glyph.anchors if a.name}
    return any(n.startswith("_") and n[1:] in names for n in names)

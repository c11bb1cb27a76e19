"""The ufo2ft feature writer for wai-font alternates (see :mod:`wai_font.fontio.ufo.features`).

Which alternates: those the UFO lib records (``org.waifont.alternates``) and those
:class:`wai_font.ufo2ft.alternates.AlternatesFilter` added to the glyph set (each carries its record
in its glyph lib), the lib's first; an alternate or base the compiled glyph set lacks (a skipped
export glyph) is left out. For a designspace (``fontmake -m``) the default source's record counts.

Where the features already substitute every recorded alternate in its set and in salt (the designer
included the ``.alternates.fea`` that ``wai-font add`` writes for builds with no feature writers,
:mod:`wai_font.fontio.ufo.builds`), the writer adds nothing.

The writer runs once per compile even when it is declared twice: in the UFO lib and again on the
command line (``fontmake --feature-writer wai_font.ufo2ft.features::AlternatesFeatureWriter
--feature-writer ...``, where ``...`` brings in the lib's list). Naming it on the command line is what
makes a compile without wai-font installed fail loudly: fontmake refuses a ``--feature-writer`` it
cannot import, while ufo2ft only logs one the UFO lib declares and compiles without it
(docs/toolchain.md).
"""

from __future__ import annotations

import weakref
from pathlib import Path

from ufo2ft.featureWriters import BaseFeatureWriter

from wai_font.fontio.policy import ALTERNATE_GLYPH_LIB_KEY, STYLISTIC_SETS
from wai_font.fontio.ufo.features import (
    alternate_feature_blocks,
    designer_salt,
    feature_file_tags,
    reached_by_features,
)
from wai_font.fontio.ufo.records import wai_records

# The feature files this writer already added to: one compile's features are written once.
_WRITTEN: weakref.WeakSet = weakref.WeakSet()


class AlternatesFeatureWriter(BaseFeatureWriter):
    """Writes ``ssNN`` (with its name), ``salt`` and ``aalt`` for the recorded wai-font alternates."""

    tableTag = "GSUB"
    features = frozenset(["salt", "aalt", *STYLISTIC_SETS])
    # Added after the designer's features whatever they define: their own salt values stay, ours follow them.
    mode = "append"
    _SUPPORTED_MODES = frozenset(["append"])

    def _write(self) -> bool:
        if self.context.feaFile in _WRITTEN:
            return False
        font = self.context.font
        if self.context.isVariable:
            font = font.findDefault().font
        glyphs = self.getOrderedGlyphSet()
        path = Path(getattr(font, "path", None) or "the UFO")
        records = [r for r in wai_records(font, path) if r["name"] in glyphs]
        known = {r["name"] for r in records}
        for name, glyph in glyphs.items():
            carried = getattr(glyph, "lib", {}).get(ALTERNATE_GLYPH_LIB_KEY)
            if name not in known and isinstance(carried, dict):
                records.append({"base": carried["base"], "name": name, "concept": carried["concept"],
                                "feature": carried["feature"]})
        records = [dict(r, forms=" ".join(f for f in r.get("forms", "").split() if f in glyphs))
                   for r in records if r["base"] in glyphs]
        if not records or reached_by_features(self.context.feaFile, records):
            return False  # nothing to reach, or the designer included wai-font's feature file already
        blocks = alternate_feature_blocks(records, feature_file_tags(self.context.feaFile), path.name,
                                          designer_salt(self.context.feaFile, ours=[r["name"] for r in records]))
        self._insert(feaFile=self.context.feaFile, features=blocks)
        _WRITTEN.add(self.context.feaFile)
        return True

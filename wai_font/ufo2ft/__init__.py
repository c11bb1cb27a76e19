"""wai-font as a plugin of the font toolchain: a ufo2ft feature writer and a ufo2ft filter.

Foundries compile fonts with fontmake (ufo2ft underneath) in CI, with no GPU and no torch, so the
compile half of wai-font is pure and fast: it never runs the optimiser.

* :class:`wai_font.ufo2ft.features.AlternatesFeatureWriter` writes the stylistic sets (named after
  their concepts), ``salt`` and ``aalt`` of the alternates the UFO lib records, at compile time; the
  designer's features.fea is left as it is. ``wai-font add`` declares it in the UFO lib, and
  ``fontmake --feature-writer "wai_font.ufo2ft.features::AlternatesFeatureWriter" --feature-writer ...``
  runs it on any UFO carrying the record.
* :class:`wai_font.ufo2ft.alternates.AlternatesFilter` puts alternates into the glyph set at compile
  time from a folder of the SVGs and JSON reports ``wai-font build`` writes, for pipelines that keep
  generated glyphs out of the sources: ``fontmake --filter
  "wai_font.ufo2ft.alternates::AlternatesFilter(alternates='alternates')"``, or in the UFO lib
  ``{"namespace": "wai_font.ufo2ft", "name": "alternates", "kwargs": {"alternates": "alternates"}}``.

Both work on ufoLib2 and defcon fonts alike; they read the font through the attributes the two share.
"""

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
The filter path compiles to the same font as the UFO ``wai-font add`` writes: the alternate joins its
base's kerning groups and pairs, glyph order, production name and category in both.

ufo2ft skips, with a logged error, a writer or filter the UFO lib declares but that does not import, so
a build machine without wai-font would compile the alternates without their features. Naming the
writer on fontmake's command line as well makes that a loud failure (fontmake refuses a
``--feature-writer`` it cannot import); the writer still runs once. docs/toolchain.md has the fontmake
and gftools builder recipes.
"""

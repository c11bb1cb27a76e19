"""Glyphs sources: ``.glyphs`` files (Glyphs 2 and Glyphs 3 formats) and ``.glyphspackage`` folders.

Most Google Fonts families keep their sources in Glyphs, and ``fontmake -g`` and ``gftools builder``
build them through glyphsLib. wai-font reads them through glyphsLib too, as the designspace fontmake
would build (its masters, axes and brace layers are a designspace's masters, so the designspace code
reads a glyph at each of them), and writes the alternate back into the Glyphs source as a designer
adds one in Glyphs, keeping every byte it does not touch. The modules:

* :mod:`~wai_font.fontio.glyphsapp.reader`: the source parsed and converted, a glyph at every master;
* :mod:`~wai_font.fontio.glyphsapp.plist`: the file's text as spans, for splicing;
* :mod:`~wai_font.fontio.glyphsapp.writer`: the new source with the alternate glyph, features and record;
* :mod:`~wai_font.fontio.glyphsapp.records`: the record of the alternates added, in ``userData``;
* :mod:`~wai_font.fontio.glyphsapp.inspect`: what ``wai-font inspect`` shows of a Glyphs source.

The package is not called ``glyphs``: :mod:`wai_font.fontio.glyphs` reads one glyph of any format.
Importing it registers the format (:func:`wai_font.fontio.registry.register_format`).
"""

from __future__ import annotations

from wai_font.fontio.glyphsapp.inspect import inspect_glyphs
from wai_font.fontio.glyphsapp.reader import (
    glyphs_axes,
    glyphs_glyph_masters,
    open_glyphs_source,
)
from wai_font.fontio.glyphsapp.writer import (
    OUTPUT_KINDS,
    refuse_output,
    write_glyphs_alternates,
)
from wai_font.fontio.registry import FormatHandler, register_format, source_writer


GLYPHS = FormatHandler(
    name="glyphs",
    formats=("glyphs", "glyphspackage"),
    extensions=(".glyphs", ".glyphspackage"),
    open=open_glyphs_source,
    inspect=inspect_glyphs,
    glyph_masters=glyphs_glyph_masters,
    axes=glyphs_axes,
    write_alternates=source_writer(write_glyphs_alternates),
    output_kinds=OUTPUT_KINDS,
    refuse_output=refuse_output,
)
"""The Glyphs format as the registry knows it."""

register_format(GLYPHS)

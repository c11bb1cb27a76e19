"""Binary fonts: TTF, OTF (CFF or CFF2), WOFF/WOFF2 and collections, read and written as binary.

A binary font stays binary: wai-font adds its alternates to a copy of the font's own tables and keeps
everything else as stored, hinting and feature code included. The modules, each one step of that:

* :mod:`~wai_font.fontio.binary.reader`: opening and checking the file (one face of a collection);
* :mod:`~wai_font.fontio.binary.variation`: a glyph's masters in gvar/CFF2, and alternates that vary
  like them (gvar tuples, CFF2 blends, HVAR rows);
* :mod:`~wai_font.fontio.binary.writer`: the new font, step by step, written atomically;
* :mod:`~wai_font.fontio.binary.features`: the ssNN, salt and aalt merged into GSUB, and what HarfBuzz
  makes of them; :mod:`~wai_font.fontio.binary.kerning`: GPOS, GDEF and kern inherited from the base;
* :mod:`~wai_font.fontio.binary.morph`: the MRPH axis added to the tables;
* :mod:`~wai_font.fontio.binary.inspect`: the alternates earlier runs added, found by their markers;
* :mod:`~wai_font.fontio.binary.editing`: a candidate chosen, a concept's alternates removed again;
* :mod:`~wai_font.fontio.binary.sanitize`: OTS's verdict, as a browser would give it.

Importing this package registers the format (:func:`wai_font.fontio.registry.register_format`).
"""

from __future__ import annotations

from wai_font.fontio.binary.editing import choose_binary, remove_binary
from wai_font.fontio.binary.inspect import inspect_binary
from wai_font.fontio.binary.reader import EXTENSIONS, open_binary
from wai_font.fontio.binary.variation import binary_axes, read_glyph_masters
from wai_font.fontio.binary.writer import OUTPUT_KINDS, refuse_output, write_binary_alternates
from wai_font.fontio.registry import FormatHandler, register_format

BINARY = FormatHandler(
    name="binary",
    formats=("ttf", "otf"),
    extensions=EXTENSIONS,
    open=open_binary,
    inspect=inspect_binary,
    glyph_masters=read_glyph_masters,
    axes=binary_axes,
    write_alternates=write_binary_alternates,
    output_kinds=OUTPUT_KINDS,
    writes_candidates=True,
    refuse_output=refuse_output,
    choose=choose_binary,
    remove=remove_binary,
)
"""The binary format as the registry knows it."""

register_format(BINARY)

"""UFO sources: read, written with alternates the way a designer adds them, compiled as fontmake does.

A UFO is the designer's source, so wai-font edits a copy of it and keeps features.fea byte for byte;
what it adds is recorded in the lib and becomes features when ufo2ft compiles the UFO. The modules:

* :mod:`~wai_font.fontio.ufo.reader`: opening and checking the folder;
* :mod:`~wai_font.fontio.ufo.writer`: the new UFO (glyph, kerning, lib keys, family), saved or compiled;
* :mod:`~wai_font.fontio.ufo.records`: the lib record of the alternates added;
* :mod:`~wai_font.fontio.ufo.features`: the ssNN, salt and aalt the record becomes at compile time;
* :mod:`~wai_font.fontio.ufo.includes`: ``include()`` statements resolved inside the project root, inlined to
  compile, rewritten (or copied) when a source is written elsewhere;
* :mod:`~wai_font.fontio.ufo.compile`: the UFO compiled in memory by ufo2ft;
* :mod:`~wai_font.fontio.ufo.inspect`: what ``wai-font inspect`` shows of a UFO;
* :mod:`~wai_font.fontio.ufo.editing`: a concept's alternates removed again (``wai-font remove``).

A UFO has one master and no axes. Importing this package registers the format
(:func:`wai_font.fontio.registry.register_format`).
"""

from __future__ import annotations

from wai_font.fontio.glyphs import static_masters
from wai_font.fontio.location import no_axes
from wai_font.fontio.registry import FormatHandler, register_format, source_writer
from wai_font.fontio.ufo.editing import remove_ufo
from wai_font.fontio.ufo.inspect import inspect_ufo
from wai_font.fontio.ufo.reader import open_ufo
from wai_font.fontio.ufo.writer import OUTPUT_KINDS, write_ufo_alternates


UFO = FormatHandler(
    name="ufo",
    formats=("ufo",),
    extensions=(".ufo",),
    open=open_ufo,
    inspect=inspect_ufo,
    glyph_masters=static_masters,
    axes=no_axes,
    write_alternates=source_writer(write_ufo_alternates),
    output_kinds=OUTPUT_KINDS,
    remove=remove_ufo,
)
"""The UFO format as the registry knows it."""

register_format(UFO)

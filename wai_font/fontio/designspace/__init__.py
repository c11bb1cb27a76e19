"""Designspace sources: a ``.designspace`` document and its UFO masters, read and written as one family.

A designspace varies along its axes like a variable font, but each master is a UFO a designer edits, so
wai-font reads a glyph at every master and writes the alternate into every master UFO, compatibly, as
``wai-font add`` writes into a single UFO (:mod:`wai_font.fontio.ufo`). The modules:

* :mod:`~wai_font.fontio.designspace.masters`: the masters, their locations and the axes;
* :mod:`~wai_font.fontio.designspace.reader`: the document and its UFOs opened as one font, a glyph at
  every master;
* :mod:`~wai_font.fontio.designspace.writer`: the new family, every master drawn compatibly;
* :mod:`~wai_font.fontio.designspace.inspect`: what ``wai-font inspect`` shows of a designspace.

Importing this package registers the format (:func:`wai_font.fontio.registry.register_format`).
"""

from __future__ import annotations

from wai_font.fontio.designspace.editing import remove_designspace
from wai_font.fontio.designspace.inspect import inspect_designspace
from wai_font.fontio.designspace.reader import designspace_axes, designspace_glyph_masters, open_designspace_source
from wai_font.fontio.designspace.writer import (
    OUTPUT_KINDS,
    refuse_output,
    write_designspace_alternates,
)
from wai_font.fontio.registry import FormatHandler, register_format, source_writer


DESIGNSPACE = FormatHandler(
    name="designspace",
    formats=("designspace",),
    extensions=(".designspace",),
    open=open_designspace_source,
    inspect=inspect_designspace,
    glyph_masters=designspace_glyph_masters,
    axes=designspace_axes,
    write_alternates=source_writer(write_designspace_alternates),
    output_kinds=OUTPUT_KINDS,
    refuse_output=refuse_output,
    remove=remove_designspace,
)
"""The designspace format as the registry knows it."""

register_format(DESIGNSPACE)

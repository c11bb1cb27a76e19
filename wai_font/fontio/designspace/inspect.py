"""What ``wai-font inspect`` reports about a designspace: its default master's features and alternates, its axes.

The alternates and features of a designspace are those of its default master's UFO
(:func:`wai_font.fontio.ufo.inspect.inspect_ufo`): every master gets the same record and the same
feature writers (:mod:`wai_font.fontio.designspace.writer`), and fontmake compiles the default master's
features only. The report then names the document, its family and style, and the axes it varies along.
"""

from __future__ import annotations

from dataclasses import replace

from wai_font.fontio.designspace.masters import masters_of
from wai_font.fontio.types import FontInfo, FontSource
from wai_font.fontio.ufo.inspect import inspect_ufo

def inspect_designspace(font: FontSource) -> FontInfo:
    """What ``wai-font inspect`` shows for a designspace: its default master's features and alternates, its axes."""
    masters = masters_of(font)
    info = inspect_ufo(masters.default.font)
    return replace(info, path=str(font.path), format="designspace", flavor="designspace", family=font.family,
                   style=font.style, is_variable=True, axes=masters.tags)

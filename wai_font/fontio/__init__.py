"""fontio: fonts in and out.

Read a TTF, OTF (CFF or CFF2), variable TTF or UFO and get glyph outlines as closed cubic contours in
font units (:func:`open_font`, :func:`resolve_glyph`, :func:`read_glyph`), a variable font's glyph at
each of its masters (:func:`read_glyph_masters`; places given by :func:`parse_location` and
:func:`normalize_location`); write alternates, static or varying, for some glyphs into a new font,
reachable through a named stylistic set and ``salt``, with kerning and marks inherited and the family
renamed (:func:`write_alternates`); and describe a font, including
alternates earlier runs added (:func:`inspect_font`). The output's extension says what is written
(:func:`check_output_kind`): a binary font keeps its outlines (.ttf or .otf, or .woff/.woff2 of it);
a UFO gives a .ufo or a .ttf/.otf compiled from it.
"""

from wai_font.fontio.binary_writer import write_alternates
from wai_font.fontio.inspect import inspect_font
from wai_font.fontio.naming import (
    alternate_glyph_name,
    concept_suffix,
    default_output_path,
    family_with_concept,
    rename_binary,
)
from wai_font.fontio.output import OutputKind, atomic_write_bytes, atomic_write_dir, check_output_kind, check_output_path
from wai_font.fontio.reader import FontSource, open_font, read_glyph, resolve_glyph
from wai_font.fontio.types import (
    AxisLocation,
    CubicGlyph,
    FontFormat,
    FontInfo,
    FontMetrics,
    MasterOutline,
    VaryingOutline,
    WaiAlternate,
    WriteReport,
)
from wai_font.fontio.variation import normalize_location, parse_location, read_glyph_masters

__all__ = [
    "AxisLocation",
    "CubicGlyph",
    "FontFormat",
    "FontInfo",
    "FontMetrics",
    "FontSource",
    "MasterOutline",
    "OutputKind",
    "VaryingOutline",
    "WaiAlternate",
    "WriteReport",
    "alternate_glyph_name",
    "atomic_write_bytes",
    "atomic_write_dir",
    "check_output_kind",
    "check_output_path",
    "concept_suffix",
    "default_output_path",
    "family_with_concept",
    "inspect_font",
    "normalize_location",
    "open_font",
    "parse_location",
    "read_glyph",
    "read_glyph_masters",
    "rename_binary",
    "resolve_glyph",
    "write_alternates",
]

"""fontio: fonts in and out.

Read a TTF, OTF (CFF or CFF2), variable TTF, UFO or designspace and get glyph outlines as closed cubic
contours in font units (:func:`open_font`, :func:`resolve_glyph`, :func:`read_glyph`), a variable font's
glyph at each of its masters (:func:`read_glyph_masters`; places given by :func:`parse_location` and
:func:`normalize_location`); write alternates, static or varying, for some glyphs into a new font,
reachable through a named stylistic set and ``salt``, with kerning and marks inherited and the family
renamed (:func:`write_alternates`; ``--morph-axis`` fonts checked by :func:`check_morphable`, their
masters made by :func:`with_morph`); and describe a font, including alternates earlier runs added
(:func:`inspect_font`). The output's extension says what is written (:func:`check_output_kind`): a
binary font keeps its outlines (.ttf or .otf, or .woff/.woff2 of it); a UFO gives a .ufo or a .ttf/.otf
compiled from it; a designspace gives a .designspace with its master UFOs; a Glyphs source (.glyphs, Glyphs 2
or 3, or .glyphspackage) gives a Glyphs source of the same form.

The package is a core that knows no format, and one subpackage per format: :mod:`.binary`,
:mod:`.ufo`, :mod:`.designspace`, :mod:`.glyphsapp`. Each registers a :class:`~wai_font.fontio.registry.FormatHandler`
when imported, which importing this package does; the functions here ask the registry which format's
code to run. Core modules never import a format; a format imports the core and the formats below it
(glyphsapp -> designspace -> ufo -> binary).
"""

# Importing a format registers it; in this order, which is the order messages list their extensions.
from wai_font.fontio import binary  # noqa: F401
from wai_font.fontio import ufo  # noqa: F401
from wai_font.fontio import designspace  # noqa: F401
from wai_font.fontio import glyphsapp  # noqa: F401
from wai_font.fontio.glyphs import read_glyph, read_glyph_masters, resolve_glyph
from wai_font.fontio.inspect import inspect_font
from wai_font.fontio.location import normalize_location, parse_location
from wai_font.fontio.morph import check_morphable, with_morph
from wai_font.fontio.naming import (
    alternate_glyph_name,
    concept_suffix,
    default_output_path,
    family_with_concept,
    rename_binary,
)
from wai_font.fontio.opening import open_font
from wai_font.fontio.output import atomic_write_bytes, atomic_write_dir, check_output_kind, check_output_path
from wai_font.fontio.types import (
    AxisLocation,
    CubicGlyph,
    FontFormat,
    FontInfo,
    FontMetrics,
    FontSource,
    MasterOutline,
    OutputKind,
    VaryingOutline,
    WaiAlternate,
    WriteReport,
)
from wai_font.fontio.writing import write_alternates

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
    "check_morphable",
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
    "with_morph",
    "write_alternates",
]

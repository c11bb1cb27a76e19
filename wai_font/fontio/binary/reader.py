"""Opening a binary font: TTF, OTF (CFF or CFF2), their WOFF/WOFF2 wrappers and one face of a collection.

:func:`open_binary` reads the file's bytes once and checks everything a later stage relies on, so that a
truncated or foreign file fails here with one sentence (:func:`wai_font.fontio.opening.not_a_font`)
rather than deep inside the writer:

* a ``.ttc``/``.otc`` collection (``ttcf``) needs ``--face`` when it has several faces, and the error lists
  them (:func:`collection_faces`); a single font has no face but 0;
* every table is decompiled at once (:func:`decompile_tables`, glyf records excepted), the required tables
  are there, and the outlines are glyf, CFF or CFF2 (the font's :attr:`~wai_font.fontio.types.FontSource.format`
  is ``ttf`` or ``otf`` by its outlines, whatever the extension says);
* the last glyph is drawn (forcing the outline data to be parsed), GSUB/GPOS indices point inside their
  lists and ``name`` records decode (:class:`FontDataError`);
* the vertical metrics are read and ``unitsPerEm`` checked
  (:data:`~wai_font.fontio.opening.UNITS_PER_EM_RANGE`); a font without OS/2 cap and x heights gets
  the heights of its H and x.

Glyphs are then read by :mod:`wai_font.fontio.glyphs` from the font's glyph set, as any format's.
"""

from __future__ import annotations

import io
from pathlib import Path

from fontTools.pens.recordingPen import DecomposingRecordingPen
from fontTools.ttLib import TTFont
from fontTools.ttLib.tables.DefaultTable import DefaultTable

from wai_font.errors import InputFontError
from wai_font.fontio.glyphs import component_problem
from wai_font.fontio.opening import UNITS_PER_EM_RANGE, not_a_font
from wai_font.fontio.types import FontMetrics, FontSource

EXTENSIONS = (".ttf", ".otf", ".ttc", ".otc", ".woff", ".woff2")
"""What a binary font's file may be called: single fonts, collections (``.ttc``, ``.otc``) and web fonts."""


class FontDataError(ValueError):
    """A table value that makes the font unusable; the message says which and why, without the path."""


def _layout_index_problem(ttfont: TTFont, tag: str) -> str | None:
    """A LangSys feature index or feature lookup index of GSUB/GPOS ``tag`` past its list's end, or None."""
    table = ttfont[tag].table
    features = table.FeatureList.FeatureRecord if table.FeatureList else []
    lookups = table.LookupList.LookupCount if table.LookupList else 0
    scripts = table.ScriptList.ScriptRecord if table.ScriptList else []
    for script in scripts:
        systems = [("default", script.Script.DefaultLangSys)] + [
            (record.LangSysTag, record.LangSys) for record in script.Script.LangSysRecord]
        for language, system in systems:
            if system is None:
                continue
            required = [] if system.ReqFeatureIndex == 0xFFFF else [system.ReqFeatureIndex]
            for index in list(system.FeatureIndex) + required:
                if not 0 <= index < len(features):
                    return (f"{tag} script {script.ScriptTag!r} language {language!r} uses feature {index} "
                            f"of {len(features)}")
    for record in features:
        for index in record.Feature.LookupListIndex:
            if not 0 <= index < lookups:
                return f"{tag} feature {record.FeatureTag!r} uses lookup {index} of {lookups}"
    return None


def _check_font_data(ttfont: TTFont) -> None:
    """Cross-references the writers follow: ``name`` records decode, layout indices point inside their lists.

    Raises:
        FontDataError: a name record whose bytes are not text in its encoding (a lone UTF-16
            surrogate), or a GSUB/GPOS LangSys or feature index past the end of its list.
    """
    for tag in ("GSUB", "GPOS"):
        problem = _layout_index_problem(ttfont, tag) if tag in ttfont else None
        if problem is not None:
            raise FontDataError(problem)
    for record in ttfont["name"].names:
        try:
            record.toUnicode()
        except (UnicodeDecodeError, LookupError) as error:
            raise FontDataError(
                f"name record {record.nameID} (platform {record.platformID}, encoding {record.platEncID}) "
                f"is not valid {record.getEncoding() or 'text in its encoding'}"
            ) from error


def _binary_metrics(ttfont: TTFont) -> FontMetrics:
    """Vertical metrics of a binary font, validated where they are read.

    Raises:
        FontDataError: ``unitsPerEm`` outside :data:`UNITS_PER_EM_RANGE`.
    """
    units_per_em = int(ttfont["head"].unitsPerEm)
    low, high = UNITS_PER_EM_RANGE
    if not low <= units_per_em <= high:
        raise FontDataError(f"head.unitsPerEm is {units_per_em}, outside {low}..{high}")
    hhea = ttfont["hhea"]
    os2 = ttfont["OS/2"] if "OS/2" in ttfont else None
    glyphset = ttfont.getGlyphSet()
    cmap = ttfont.getBestCmap() or {}

    def glyph_top(char: str, fallback: float) -> int:
        from fontTools.pens.boundsPen import BoundsPen

        name = cmap.get(ord(char))
        if name is None or name not in glyphset:
            return int(round(fallback))
        pen = BoundsPen(glyphset)
        # A damaged H or x only costs the guess; reading that glyph later says what is wrong with it.
        try:
            if component_problem(glyphset, name) is not None:
                return int(round(fallback))
            glyphset[name].draw(pen)
        except Exception:  # fontTools raises many kinds for damaged outline data
            return int(round(fallback))
        return int(round(pen.bounds[3])) if pen.bounds else int(round(fallback))

    cap = getattr(os2, "sCapHeight", 0) if os2 is not None and os2.version >= 2 else 0
    x_height = getattr(os2, "sxHeight", 0) if os2 is not None and os2.version >= 2 else 0
    return FontMetrics(
        units_per_em=units_per_em,
        ascender=int(hhea.ascent),
        descender=int(hhea.descent),
        cap_height=int(cap) or glyph_top("H", 0.7 * units_per_em),
        x_height=int(x_height) or glyph_top("x", 0.5 * units_per_em),
        win_ascent=int(os2.usWinAscent) if os2 is not None else int(hhea.ascent),
        win_descent=int(os2.usWinDescent) if os2 is not None else -int(hhea.descent),
    )


def _name(ttfont: TTFont, preferred: int, fallback: int) -> str:
    table = ttfont["name"]
    return str(table.getDebugName(preferred) or table.getDebugName(fallback) or "")


GRAPHITE_TABLES = ("Silf", "Glat", "Gloc", "Feat", "Sill")
"""SIL Graphite's tables: kept as stored bytes (see :mod:`wai_font.fontio.binary.writer`)."""
STORED_AS_BYTES = ("DSIG", *GRAPHITE_TABLES)
"""Tables no writer reads, held as their stored bytes and never parsed: the digital signature, which
the writer drops (any edit invalidates it; Accanthis ADF Std's has a version fontTools refuses), and the
Graphite tables, kept byte for byte (Awami Nastaliq's Silf is compressed in a way fontTools cannot
unpack, and fontTools' Graphite compilers need an entry for every glyph)."""


def decompile_tables(ttfont: TTFont) -> None:
    """Decompile every table now, except that glyf records stay packed until a glyph is drawn and the
    tables of :data:`STORED_AS_BYTES` stay bytes.

    Tables parsed lazily after a writer grows the glyph order would be read against the wrong glyph
    count. Expanding every glyf record, on the other hand, costs 10 s on a 45,000-glyph CJK font, and
    a record is only ever needed when its glyph is drawn; the writers keep the others' bytes as stored.
    """
    for tag in STORED_AS_BYTES:
        if tag in ttfont and ttfont.reader is not None and tag in ttfont.reader and not ttfont.isLoaded(tag):
            raw = DefaultTable(tag)
            raw.data = ttfont.reader[tag]
            ttfont[tag] = raw
    for tag in ttfont.keys():
        table = ttfont[tag]
        if tag != "glyf" and hasattr(table, "ensureDecompiled"):
            table.ensureDecompiled(recurse=True)
    ttfont.lazy = False


def _read_bytes(path: Path) -> bytes:
    try:
        return path.read_bytes()
    except OSError as error:
        raise InputFontError(f"Cannot read {path}: {error.strerror}; check the path and its permissions.") from error


def collection_faces(path: Path, data: bytes) -> list[str]:
    """The full name (name ID 4) of each face of a ``.ttc``/``.otc`` collection, in index order."""
    from fontTools.ttLib import TTCollection

    try:
        collection = TTCollection(io.BytesIO(data), lazy=True)
        return [_name(face, 4, 1) or f"face {index}" for index, face in enumerate(collection.fonts)]
    except Exception as error:  # fontTools raises many kinds for damaged data
        raise not_a_font(path, "truncated or not a font collection") from error


def _chosen_face(path: Path, data: bytes, face: int | None) -> int:
    faces = collection_faces(path, data)
    listing = "; ".join(f"{index}: {name}" for index, name in enumerate(faces))
    if face is None:
        if len(faces) == 1:
            return 0
        raise InputFontError(
            f"{path} is a collection of {len(faces)} fonts ({listing}); choose one with --face N."
        )
    if not 0 <= face < len(faces):
        raise InputFontError(f"{path} has no face {face}; its faces are {listing}. Choose one with --face N.")
    return face


def _open_binary(path: Path, face: int | None) -> FontSource:
    data = _read_bytes(path)
    if data[:4] == b"ttcf":
        face = _chosen_face(path, data, face)
    elif face not in (None, 0):
        raise InputFontError(f"{path} is a single font, not a collection, so it has no face {face}; leave out --face.")
    else:
        face = None
    try:
        ttfont = TTFont(io.BytesIO(data), fontNumber=-1 if face is None else face)
        # Decompiling every table here turns a truncated or corrupt file into one clear error now.
        decompile_tables(ttfont)
    except Exception as error:  # fontTools raises many kinds for damaged data
        raise not_a_font(path, "truncated or not an OpenType font") from error
    missing = [tag for tag in ("head", "hhea", "hmtx", "maxp", "cmap", "name", "post") if tag not in ttfont]
    if missing:
        raise not_a_font(path, f"missing tables {', '.join(missing)}")
    if "glyf" in ttfont:
        flavor, font_format = "glyf", "ttf"
    elif "CFF " in ttfont:
        flavor, font_format = "CFF", "otf"
    elif "CFF2" in ttfont:
        flavor, font_format = "CFF2", "otf"
    else:
        raise not_a_font(path, "no glyf, CFF or CFF2 outlines")
    try:
        # Drawing one glyph forces the outline data itself to be parsed, which lazy tables defer.
        glyphset = ttfont.getGlyphSet()
        for name in ttfont.getGlyphOrder()[-1:]:
            glyphset[name].draw(DecomposingRecordingPen(glyphset))
        _check_font_data(ttfont)
        metrics = _binary_metrics(ttfont)
    except Exception as error:
        raise not_a_font(path, str(error) if isinstance(error, FontDataError) else "its outlines cannot be read") from error
    return FontSource(
        path=path,
        format=font_format,
        flavor=flavor,
        is_variable="fvar" in ttfont,
        family=_name(ttfont, 16, 1),
        style=_name(ttfont, 17, 2),
        metrics=metrics,
        ttfont=ttfont,
        ufo=None,
        face=face,
    )


def open_binary(path: Path, face: int | None, include_root: Path | None = None) -> FontSource:
    """The binary font at ``path`` (``face``: which font of a collection), checked as the module docstring says.

    ``include_root`` is for sources (feature-file includes); a binary font has none and ignores it.

    Raises:
        InputFontError: a folder, an unreadable or damaged file, a face the file does not have, missing
            tables, no outlines wai-font reads, or metrics and tables no writer can use.
    """
    if path.is_dir():
        raise not_a_font(path, "it is a folder")
    return _open_binary(path, face)

"""The bytes a proof or specimen renders: a binary font's own, a source compiled as its build would be.

HarfBuzz, FreeType and a browser read compiled fonts only, so a UFO or designspace output is proofed as
what it compiles to (:func:`compile_ufo_for_preview`), in memory: a UFO as the TTF the UFO writer
compiles (:func:`wai_font.fontio.ufo.compile.compile_ufo`, as fontmake would), a designspace as the
variable TTF ``fontmake -m ... -o variable`` would build (``ufo2ft.compileVariableTTF``), a Glyphs source
(``.glyphs``, ``.glyphspackage``) as ``fontmake -g`` builds it: converted by glyphsLib, then the first
variable TTF of its designspace (the TTF of its one master when it has one). :func:`is_source` says which
outputs those are.
"""

from __future__ import annotations

import io
from pathlib import Path

from wai_font.errors import InputFontError


GLYPHS_SUFFIXES = (".glyphs", ".glyphspackage")


def is_source(font_path: Path) -> bool:
    """A UFO folder, a designspace or a Glyphs source: proofed as what it compiles to (:func:`compile_ufo_for_preview`)."""
    return Path(font_path).is_dir() or Path(font_path).suffix.lower() in (".designspace", *GLYPHS_SUFFIXES)


def _compile_glyphs(path: Path) -> bytes:
    """A Glyphs source as ``fontmake -g`` builds it: its first variable TTF, or its one master's TTF."""
    import glyphsLib
    import ufo2ft
    import ufoLib2

    document = glyphsLib.to_designspace(glyphsLib.GSFont(str(path)), ufo_module=ufoLib2)
    buffer = io.BytesIO()
    if len(document.sources) == 1:
        ufo2ft.compileTTF(document.sources[0].font).save(buffer)
    else:
        next(iter(ufo2ft.compileVariableTTFs(document).values())).save(buffer)
    return buffer.getvalue()


def compile_ufo_for_preview(ufo_path: Path) -> bytes:
    """A UFO is proofed as the TTF the UFO writer compiles from it (ufo2ft, as fontmake would), in memory; a
    designspace as the variable TTF ``fontmake -m ... -o variable`` would build (``ufo2ft.compileVariableTTF``).

    Raises:
        InputFontError: the source does not compile.
    """
    import ufoLib2

    from wai_font.fontio.ufo.compile import compile_ufo

    try:
        if Path(ufo_path).suffix.lower() in GLYPHS_SUFFIXES:
            return _compile_glyphs(Path(ufo_path))
        if Path(ufo_path).suffix.lower() == ".designspace":
            import ufo2ft
            from fontTools.designspaceLib import DesignSpaceDocument

            buffer = io.BytesIO()
            document = DesignSpaceDocument.fromfile(ufo_path)
            document.loadSourceFonts(ufoLib2.Font.open)
            ufo2ft.compileVariableTTF(document).save(buffer)
            return buffer.getvalue()
        return compile_ufo(ufoLib2.Font.open(ufo_path), "ttf", ufo_path)
    except Exception as error:
        cause = error.__cause__ or error
        raise InputFontError(f"Cannot compile the UFO {ufo_path} for the proof: {cause}.") from error

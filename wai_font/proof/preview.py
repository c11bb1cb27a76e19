"""The bytes a proof or specimen renders: a binary font's own, a source compiled as its build would be.

HarfBuzz, FreeType and a browser read compiled fonts only, so a UFO or designspace output is proofed as
what it compiles to (:func:`compile_ufo_for_preview`), in memory: a UFO as the TTF the UFO writer
compiles (:func:`wai_font.fontio.ufo.compile.compile_ufo`, as fontmake would), a designspace as the
variable TTF ``fontmake -m ... -o variable`` would build (``ufo2ft.compileVariableTTF``).
:func:`is_source` says which outputs those are.
"""

from __future__ import annotations

import io
from pathlib import Path

from wai_font.errors import InputFontError


def is_source(font_path: Path) -> bool:
    """A UFO folder or a designspace: proofed as what it compiles to (:func:`compile_ufo_for_preview`)."""
    return Path(font_path).is_dir() or Path(font_path).suffix.lower() == ".designspace"


def compile_ufo_for_preview(ufo_path: Path) -> bytes:
    """A UFO is proofed as the TTF the UFO writer compiles from it (ufo2ft, as fontmake would), in memory; a
    designspace as the variable TTF ``fontmake -m ... -o variable`` would build (``ufo2ft.compileVariableTTF``).

    Raises:
        InputFontError: the source does not compile.
    """
    import ufoLib2

    from wai_font.fontio.ufo.compile import compile_ufo

    try:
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

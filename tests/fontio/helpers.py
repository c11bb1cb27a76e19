"""Checks of written fonts with real clients: OTS, HarfBuzz, FreeType.

Shared by the fontio tests. Each helper looks at a font file the way a user's software would: the
sanitizer browsers run, the shaper apps use, the rasterizer that draws it.
"""

from __future__ import annotations

import string
import subprocess
import sys
from pathlib import Path

import numpy as np
import uharfbuzz as hb

PARTNERS = [c for c in string.printable if c.isprintable() and not c.isspace()] + [" "]
"""Printable ASCII characters to kern against."""
COMBINING_MARKS = ("\u0301", "\u0307", "\u0323")
"""Acute above, dot above, dot below: marks that attach to base glyphs through GPOS."""
LANGUAGES = ("en", "tr", "nl", "de", "ro")


def ots_passes(path: Path, tmp_dir: Path) -> tuple[bool, str]:
    """Whether the OpenType Sanitizer (as in Chrome and Firefox) accepts the font, and its output."""
    result = subprocess.run(
        [sys.executable, "-m", "ots", str(path), str(tmp_dir / f"{Path(path).name}.sanitized")],
        capture_output=True,
        text=True,
        check=False,
    )
    return result.returncode == 0, result.stdout + result.stderr


def _font(path: Path, variations: dict[str, float] | None = None) -> hb.Font:
    font = hb.Font(hb.Face(Path(path).read_bytes()))
    if variations:
        font.set_variations(variations)
    return font


def shape(
    path: Path,
    text: str,
    features: dict[str, bool | int] | None = None,
    language: str | None = None,
    variations: dict[str, float] | None = None,
) -> list[tuple[str, int, int, int]]:
    """HarfBuzz glyph names and positions: ``(name, x_advance, x_offset, y_offset)`` per glyph."""
    font = _font(path, variations)
    buffer = hb.Buffer()
    buffer.add_str(text)
    buffer.guess_segment_properties()
    if language is not None:
        buffer.language = language
    hb.shape(font, buffer, features or {})
    return [
        (font.glyph_to_string(info.codepoint), pos.x_advance, pos.x_offset, pos.y_offset)
        for info, pos in zip(buffer.glyph_infos, buffer.glyph_positions)
    ]


def shape_names(path: Path, text: str, features: dict[str, bool | int] | None = None, **kwargs) -> list[str]:
    """Just the glyph names HarfBuzz picks."""
    return [glyph[0] for glyph in shape(path, text, features, **kwargs)]


def kerning_mismatches(original: Path, output: Path, base_char: str, features: dict[str, bool | int]) -> list[str]:
    """Texts where the output with ``features`` positions glyphs differently from the original without.

    Shapes base+c and c+base for all printable ASCII c and base + combining marks.
    """
    texts = [base_char + c for c in PARTNERS] + [c + base_char for c in PARTNERS]
    texts += [base_char + mark for mark in COMBINING_MARKS]
    mismatches = []
    for text in texts:
        before = [glyph[1:] for glyph in shape(original, text)]
        after = [glyph[1:] for glyph in shape(output, text, features)]
        if before != after:
            mismatches.append(text)
    return mismatches


def freetype_render(path: Path, glyph_name: str) -> tuple[int, int, int]:
    """FreeType loads the glyph by index and renders it: ``(width, rows, ink sum)`` of the bitmap."""
    import freetype

    face = freetype.Face(str(path))
    face.set_char_size(48 * 64)
    names = {face.get_glyph_name(index).decode(): index for index in range(face.num_glyphs)}
    face.load_glyph(names[glyph_name], freetype.FT_LOAD_DEFAULT)
    face.glyph.render(freetype.FT_RENDER_MODE_NORMAL)
    bitmap = face.glyph.bitmap
    ink = int(np.asarray(bitmap.buffer, dtype=np.int64).sum())
    return bitmap.width, bitmap.rows, ink


def warped(contours, units_per_em: int, amplitude: float = 0.03) -> list[np.ndarray]:
    """A smooth, real deformation of an outline (a stand-in for the optimiser)."""
    result = []
    for contour in contours:
        x, y = contour[:, 0], contour[:, 1]
        dx = amplitude * units_per_em * np.sin(2 * np.pi * y / units_per_em)
        dy = amplitude * units_per_em * np.sin(2 * np.pi * x / units_per_em)
        result.append(np.stack([x + dx, y + dy], axis=1))
    return result


def freetype_coverage(path: Path, glyph_name: str, *coordinates: float, size: int = 96) -> np.ndarray:
    """FreeType's coverage (0..1) of the glyph at these design coordinates (fvar order), unhinted, placed
    by its bearing on a fixed ``3 size`` square canvas, so two glyphs' bitmaps compare pixel by pixel."""
    import freetype
    from fontTools.ttLib import TTFont

    face = freetype.Face(str(path))
    face.set_char_size(size * 64)
    if coordinates:
        face.set_var_design_coords(coordinates)
    face.load_glyph(TTFont(path).getGlyphID(glyph_name), freetype.FT_LOAD_NO_HINTING | freetype.FT_LOAD_RENDER)
    bitmap = face.glyph.bitmap
    canvas = np.zeros((3 * size, 3 * size), dtype=np.float64)
    rows = np.asarray(bitmap.buffer, dtype=np.float64).reshape(bitmap.rows, bitmap.pitch)[:, :bitmap.width] / 255.0
    top, left = size * 2 - face.glyph.bitmap_top, size // 2 + face.glyph.bitmap_left
    canvas[top:top + bitmap.rows, left:left + bitmap.width] = rows
    return canvas

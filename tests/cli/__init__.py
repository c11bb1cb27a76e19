"""Tests of the ``wai-font`` command line, through click's CliRunner and the installed script.

:func:`write_outline_svg` makes the input a designer would bring to ``wai-font add``: a real glyph of
the font, clearly warped, saved as a glyph SVG.
"""

from __future__ import annotations

from pathlib import Path

from wai_font.fontio import open_font, read_glyph, resolve_glyph
from wai_font.fontio.svg import glyph_svg

from tests.fontio.helpers import warped


def write_outline_svg(font_path: Path, glyph: str, path: Path, amplitude: float = 0.04,
                      master: tuple[tuple[str, float], ...] | None = None) -> Path:
    """Save ``glyph`` of ``font_path``, warped by ``amplitude`` em, as an SVG in the font's glyph frame;
    ``master``: the glyph at that master (normalised location) of a variable font instead of the default."""
    font = open_font(font_path)
    outline = read_glyph(font, resolve_glyph(font, glyph))
    drawn = outline.contours
    if master is not None:
        from wai_font.fontio import read_glyph_masters

        drawn = next(m.contours for m in read_glyph_masters(font, outline.name).masters if m.location == master)
    contours = warped(drawn, font.metrics.units_per_em, amplitude=amplitude)
    metrics = font.metrics
    path.write_text(
        glyph_svg(contours, ascender=metrics.ascender, descender=metrics.descender, advance=outline.advance, name=glyph)
    )
    return path

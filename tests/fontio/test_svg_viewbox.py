"""SVG files whose viewBox scales the drawing: read as a browser draws them, at the file's own size.

An editor may save the glyph frame at another scale: the document scale changed (viewBox and path
numbers scaled, width/height kept), the size given in millimetres, no width/height at all, a page
cropped narrower than the glyph frame (``preserveAspectRatio``'s default ``xMidYMid meet`` centres it),
or stretched with ``none``. Each reads back the outline :func:`glyph_svg` exported, and ``wai-font add``
writes the same glyph from the scaled file as from the original.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from fontTools.pens.recordingPen import RecordingPen
from fontTools.ttLib import TTFont

from tests.fontio.helpers import warped
from wai_font.errors import OutlineFileError
from wai_font.fontio import open_font, read_glyph
from wai_font.fontio.svg import glyph_svg, read_glyph_svg
from wai_font_cli.main import cli

TOLERANCE = 0.05
"""Font units: glyph_svg writes two decimals, so a file saved at half scale reads back within 0.02."""


@pytest.fixture(scope="module")
def glyph(quicksand):
    """Quicksand's B, warped, with the frame it is exported in: (contours, ascender, descender, advance)."""
    font = open_font(quicksand)
    outline = read_glyph(font, "B")
    contours = warped(outline.contours, font.metrics.units_per_em)
    return contours, font.metrics.ascender, font.metrics.descender, outline.advance


def scaled_export(glyph, sx: float, sy: float, dx: float = 0.0, dy: float = 0.0) -> str:
    """The glyph's SVG with every user-space number scaled by (sx, sy) and shifted by (dx, dy), viewBox included."""
    contours, ascender, descender, advance = glyph
    height = ascender - descender
    # glyph_svg writes y as ascender - y: so with the ascender 0, its y is minus the font's frame y.
    moved = [np.stack([c[:, 0] * sx + dx, (c[:, 1] - ascender) * sy - dy], axis=1) for c in contours]
    text = glyph_svg(moved, ascender=0, descender=-height * sy, advance=advance * sx, name="B")
    return text.replace('viewBox="0 0', f'viewBox="{dx:g} {dy:g}', 1)


def with_size(text: str, size: str | None, extra: str = "") -> str:
    """``text`` with its width/height replaced by ``size`` (None: removed), and ``extra`` attributes."""
    text = re.sub(r' width="[^"]*" height="[^"]*"', "" if size is None else f" {size}", text, count=1)
    return text.replace("<svg ", f"<svg {extra} ", 1) if extra else text


def read(tmp_path: Path, text: str, ascender: float, name: str = "g.svg") -> list[np.ndarray]:
    path = tmp_path / name
    path.write_text(text)
    return list(read_glyph_svg(path, ascender))


def assert_same(found: list[np.ndarray], expected: list[np.ndarray]) -> None:
    assert len(found) == len(expected)
    for got, want in zip(found, expected):
        assert got.shape == want.shape
        assert np.abs(got - want).max() < TOLERANCE


def frame(glyph) -> str:
    _, ascender, descender, advance = glyph
    return f'width="{advance:g}" height="{ascender - descender:g}"'


def test_own_export_reads_back(glyph, tmp_path):
    contours, ascender, descender, advance = glyph
    text = glyph_svg(contours, ascender=ascender, descender=descender, advance=advance, name="B")
    assert_same(read(tmp_path, text, ascender), contours)


@pytest.mark.parametrize("scale", [0.5, 2.5, 10.0])
def test_document_scale_changed(glyph, tmp_path, scale):
    # viewBox and path data at another scale, the page (width/height) still the glyph frame.
    text = with_size(scaled_export(glyph, scale, scale), frame(glyph))
    assert_same(read(tmp_path, text, glyph[1]), glyph[0])


def test_size_in_millimetres_and_viewbox_origin(glyph, tmp_path):
    _, ascender, descender, advance = glyph
    size = f'width="{advance * 25.4 / 96:.6f}mm" height="{(ascender - descender) * 25.4 / 96:.6f}mm"'
    text = with_size(scaled_export(glyph, 3.0, 3.0, dx=-40.0, dy=125.0), size)
    assert_same(read(tmp_path, text, ascender), glyph[0])


def test_no_width_and_height_the_viewbox_is_the_page(glyph, tmp_path):
    # Without a size the viewBox is drawn 1:1, its origin at the page's corner.
    text = with_size(scaled_export(glyph, 1.0, 1.0, dx=30.0, dy=-60.0), None)
    assert_same(read(tmp_path, text, glyph[1]), glyph[0])


def test_default_xmidymid_meet_centres_a_narrower_page(glyph, tmp_path):
    contours, ascender, descender, advance = glyph
    scale = 0.5
    width = advance * scale * 0.6  # the page cropped to 60% of the glyph frame's width, around its centre
    text = scaled_export(glyph, scale, scale)
    text = text.replace('viewBox="0 0 ', f'viewBox="{advance * scale / 2 - width / 2:g} 0 ', 1)
    text = re.sub(r'viewBox="(\S+) 0 \S+ ', rf'viewBox="\1 0 {width:g} ', text, count=1)
    text = with_size(text, frame(glyph))
    assert_same(read(tmp_path, text, ascender), contours)
    # xMinYMid puts the same page at the left edge instead: the whole drawing moves right by the margin.
    left = read(tmp_path, with_size(text, frame(glyph), 'preserveAspectRatio="xMinYMid meet"'), ascender, "left.svg")
    shift = (advance - width / scale) / 2
    assert_same(left, [c - np.array([shift, 0.0]) for c in contours])


def test_slice_and_none(glyph, tmp_path):
    contours, ascender, descender, advance = glyph
    # none: each axis scaled on its own.
    stretched = with_size(scaled_export(glyph, 0.5, 2.0), frame(glyph), 'preserveAspectRatio="none"')
    assert_same(read(tmp_path, stretched, ascender), contours)
    # slice: the larger scale fills the page; here both agree, so a page of the same shape reads the same.
    sliced = with_size(scaled_export(glyph, 4.0, 4.0), frame(glyph), 'preserveAspectRatio="xMaxYMax slice"')
    assert_same(read(tmp_path, sliced, ascender, "slice.svg"), contours)


@pytest.mark.parametrize(
    "attributes, words",
    [
        ('viewBox="0 0 0 1000"', ["viewBox", "width and height"]),
        ('viewBox="0 0 six 1000"', ["viewBox", "four numbers"]),
        ('viewBox="0 0 600 1000" width="-5"', ["width", "-5"]),
        ('viewBox="0 0 600 1000" preserveAspectRatio="middle"', ["preserveAspectRatio", "middle"]),
    ],
)
def test_bad_viewport_is_one_line_naming_the_file(tmp_path, attributes, words):
    path = tmp_path / "bad.svg"
    path.write_text(f'<svg xmlns="http://www.w3.org/2000/svg" {attributes}><path d="M0 0L10 0L10 10Z"/></svg>')
    with pytest.raises(OutlineFileError) as error:
        read_glyph_svg(path, 800)
    message = str(error.value)
    assert "\n" not in message and str(path) in message and all(word in message for word in words), message


def test_add_writes_the_same_glyph_from_a_scaled_export(glyph, tmp_path, quicksand):
    contours, ascender, descender, advance = glyph
    original = tmp_path / "B.svg"
    original.write_text(glyph_svg(contours, ascender=ascender, descender=descender, advance=advance, name="B"))
    # Scaled from the numbers the original file holds, by 4 (exact in binary): the same glyph to the bit.
    exported = (list(read_glyph_svg(original, ascender)), ascender, descender, advance)
    scaled = tmp_path / "B.scaled.svg"
    scaled.write_text(with_size(scaled_export(exported, 4.0, 4.0), frame(glyph)))
    drawn = []
    for svg in (original, scaled):
        out = tmp_path / f"{svg.stem}.ttf"
        result = CliRunner().invoke(cli, ["add", str(quicksand), "--glyph", "B", "--concept", "bear", "--outline", str(svg),
                                          "-o", str(out)], catch_exceptions=False)
        assert result.exit_code == 0, result.output
        pen = RecordingPen()
        TTFont(out).getGlyphSet()["B.bear"].draw(pen)
        drawn.append(pen.value)
    assert drawn[0] == drawn[1] and drawn[0]

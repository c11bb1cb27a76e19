"""Outlines and fonts at the binary format's limits: bounded time, one clear line, a font that still works."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import uharfbuzz as hb
from click.testing import CliRunner
from fontTools.ttLib import TTFont

from tests.cli.test_add import _font_with
from wai_font.fontio.svg import glyph_svg
from wai_font_cli.main import cli


def svg_of(contours: list[np.ndarray], path: Path) -> Path:
    path.write_text(glyph_svg(contours, ascender=800, descender=-200, advance=600, name="B.bear"))
    return path


def lines(points: np.ndarray) -> np.ndarray:
    """A closed polygon as cubic contour rows (handles on the chords)."""
    following = np.roll(points, -1, axis=0)
    return np.stack([points, points + (following - points) / 3, points + 2 * (following - points) / 3], 1).reshape(-1, 2)


def add(font: Path, svg: Path, out: Path):
    return CliRunner().invoke(cli, ["add", str(font), "--glyph", "B", "--concept", "bear", "--outline", str(svg),
                                    "-o", str(out)])


def test_a_tangled_outline_keeps_its_overlaps_instead_of_hanging(quicksand, tmp_path) -> None:
    import ots

    # A 2,001-point star polygon crosses itself some 1.8 million times: skia's overlap removal would run
    # for minutes. The writer counts crossings first and keeps the overlaps.
    angle = 2 * np.pi * np.arange(2001) * 900 / 2001
    star = np.stack([300 + 250 * np.cos(angle), 350 + 250 * np.sin(angle)], axis=1)
    out = tmp_path / "Star-Regular.ttf"
    result = add(quicksand, svg_of([lines(star)], tmp_path / "star.svg"), out)
    assert result.exit_code == 0, result.output
    assert "crosses itself more than 5000 times; its overlaps are kept" in result.output
    assert ots.sanitize(str(out), str(tmp_path / "s.ttf"), capture_output=True).returncode == 0


def test_too_many_truetype_points_is_one_line(quicksand, tmp_path, monkeypatch) -> None:
    # 5,100 S-curves: fine as cubics, over 65,535 points once cu2qu makes them quadratic. (Overlap removal
    # is switched off here: skia would cut this self-touching wave into a thousand smaller contours.)
    import wai_font.fontio.binary.writer as binary_writer

    monkeypatch.setattr(binary_writer, "MAX_SELF_CROSSINGS", -1)
    x = np.arange(5100) * 6.0
    on = np.stack([x, np.full_like(x, 100.0)], axis=1)
    contour = np.stack([on, on + [3.0, 900.0], on + [3.0, -900.0]], axis=1).reshape(-1, 2)
    contour[-3:] = [[x[-1], 100.0], [x[-1], -1000.0], [0.0, -1000.0]]
    out = tmp_path / "Wave-Regular.ttf"
    result = add(quicksand, svg_of([contour], tmp_path / "wave.svg"), out)
    assert result.exit_code == 4, result.output
    lines_out = result.output.strip().splitlines()
    assert len(lines_out) == 1 and "TrueType points" in lines_out[0] and "at most 65535" in lines_out[0]
    assert not out.exists()


def test_a_post_format_3_font_too_big_for_names_keeps_format_3(tmp_path) -> None:
    font = _font_with(tmp_path, "Big-Regular.ttf", 65400)
    assert TTFont(font)["post"].formatType == 3.0
    square = lines(np.array([[60.0, 0.0], [60.0, 650.0], [480.0, 650.0], [480.0, 0.0]]))
    out = tmp_path / "BigBear-Regular.ttf"
    result = add(font, svg_of([square], tmp_path / "sq.svg"), out)
    assert result.exit_code == 0, result.output
    written = TTFont(out)
    assert written["post"].formatType == 3.0 and written["maxp"].numGlyphs == 65401
    hb_font = hb.Font(hb.Face(out.read_bytes()))
    buffer = hb.Buffer()
    buffer.add_str("B")
    buffer.guess_segment_properties()
    assert "stores no glyph names (post format 3)" in result.output
    assert "reach it by glyph id" in result.output
    hb.shape(hb_font, buffer, {"ss01": True})
    assert [info.codepoint for info in buffer.glyph_infos] == [65400]

"""--simplify: the written glyph gets fewer points, drawn the same to within the tolerance (FreeType)."""

from __future__ import annotations

from pathlib import Path

import freetype
import numpy as np
import torch
from click.testing import CliRunner
from fontTools.ttLib import TTFont

from wai_font.fontio import open_font, read_glyph
from wai_font.fontio.svg import glyph_svg
from wai_font.geometry import Outline, subdivide, target_point_count
from wai_font_cli.main import cli


def warped_svg(font_path: Path, tmp_path: Path) -> Path:
    """Quicksand B split to the optimiser's 120 points and smoothly warped, as an optimiser leaves it."""
    font = open_font(font_path)
    glyph = read_glyph(font, "B")
    outline = Outline.from_contours(glyph.contours, dtype=torch.float64)
    pieces = [c.numpy() for c in subdivide(outline, target_point_count("B", outline)).contours()]
    warped = [c + 12 * np.sin(c[:, ::-1] / 90.0) for c in pieces]
    svg = tmp_path / "B.bear.svg"
    svg.write_text(glyph_svg(warped, ascender=font.metrics.ascender, descender=font.metrics.descender,
                             advance=glyph.advance, name="B.bear"))
    return svg


def glyf_points(path: Path, name: str) -> int:
    font = TTFont(path)
    return len(font["glyf"][name].getCoordinates(font["glyf"])[0])


def render(path: Path, name: str, ppem: int = 200) -> np.ndarray:
    face = freetype.Face(str(path))
    face.set_pixel_sizes(0, ppem)
    face.load_glyph(face.get_name_index(name.encode()), freetype.FT_LOAD_NO_HINTING | freetype.FT_LOAD_RENDER)
    bitmap = face.glyph.bitmap
    image = np.zeros((400, 400))
    rows = np.array(bitmap.buffer, dtype=float).reshape(bitmap.rows, bitmap.pitch)[:, : bitmap.width] / 255
    top, left = 300 - face.glyph.bitmap_top, 50 + face.glyph.bitmap_left
    image[top : top + bitmap.rows, left : left + bitmap.width] = rows
    return image


def test_add_simplify_writes_fewer_points_drawn_the_same(quicksand, tmp_path) -> None:
    svg = warped_svg(quicksand, tmp_path)
    outputs = {}
    for em in ("0", "0.001"):
        out = tmp_path / f"Q{em}-Regular.ttf"
        result = CliRunner().invoke(cli, ["add", str(quicksand), "--glyph", "B", "--concept", "bear", "--outline",
                                          str(svg), "-o", str(out), "--simplify", em])
        assert result.exit_code == 0, result.output
        outputs[em] = out
    assert glyf_points(outputs["0.001"], "B.bear") < 0.9 * glyf_points(outputs["0"], "B.bear")
    exact, simple = render(outputs["0"], "B.bear"), render(outputs["0.001"], "B.bear")
    # 1 unit at 200 ppem is 0.2 px: ink within 0.5 %, no pixel off by more than a fifth.
    assert abs(simple.sum() - exact.sum()) < 0.005 * exact.sum()
    assert np.abs(simple - exact).max() < 0.25


def test_build_simplifies_the_font_and_keeps_the_optimiser_points_in_the_svg(quicksand, tiny_model_dir, tmp_path):
    points, svgs = {}, {}
    for em in ("0", "0.001"):
        out = tmp_path / em / "Bear-Regular.ttf"
        args = ["build", str(quicksand), "--concept", "bear", "--glyphs", "B", "--steps", "2", "--model",
                str(tiny_model_dir), "-o", str(out), "--quiet", "--no-cache", "--simplify", em]
        result = CliRunner().invoke(cli, args, catch_exceptions=False)
        assert result.exit_code == 0, result.output
        points[em] = glyf_points(out, "B.bear")
        svgs[em] = (out.parent / "Bear-Regular.B.bear.svg").read_bytes()
    assert points["0.001"] < points["0"]
    assert svgs["0.001"] == svgs["0"]  # the SVG keeps the optimiser's points either way


def test_negative_simplify_is_one_error_line(quicksand, tmp_path) -> None:
    svg = warped_svg(quicksand, tmp_path)
    result = CliRunner().invoke(cli, ["add", str(quicksand), "--glyph", "B", "--concept", "bear", "--outline",
                                      str(svg), "-o", str(tmp_path / "x.ttf"), "--simplify", "-1"])
    assert result.exit_code == 2 and "--simplify" in result.output
    assert not (tmp_path / "x.ttf").exists()

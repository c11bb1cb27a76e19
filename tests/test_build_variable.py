"""`wai-font build` and `add` on variable fonts: the alternate varies like its base along every axis.

What a user sees, at the min, default and max of wght: HarfBuzz reaches the alternate by its stylistic
set, FreeType draws it with the base's weight (its ink relative to the base's stays within 10% of that
ratio at the default), it is not the base's drawing, and ``fontTools.varLib.interpolatable`` finds
nothing wrong between the alternate's and the base's masters.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from fontTools.ttLib import TTFont

from tests.fontio.helpers import freetype_coverage as ink, shape
from wai_font.fontio.svg import read_svg_record
from wai_font_cli.main import cli

WEIGHTS = (100.0, 400.0, 900.0)


def axis_weights(font: Path) -> tuple[float, float, float]:
    """wght's min, default and max."""
    axis, = TTFont(font)["fvar"].axes
    return axis.minValue, axis.defaultValue, axis.maxValue


def assert_varies_like_base(font: Path, base: str, alternate: str, tag: str) -> None:
    weights = axis_weights(font)
    ratios = {}
    for wght in weights:
        (on, on_advance, *_), = shape(font, "B", {tag: True}, variations={"wght": wght})
        (off, off_advance, *_), = shape(font, "B", {}, variations={"wght": wght})
        assert (on, off) == (alternate, base) and on_advance == off_advance, wght
        drawn, letter = ink(font, alternate, wght), ink(font, base, wght)
        assert np.abs(drawn - letter).sum() > 0.01 * letter.sum(), f"the alternate is the base's drawing at {wght}"
        ratios[wght] = drawn.sum() / letter.sum()
    for wght in weights:
        assert abs(ratios[wght] / ratios[weights[1]] - 1.0) <= 0.10, ratios
    assert ink(font, alternate, weights[2]).sum() > 1.3 * ink(font, alternate, weights[0]).sum()


def assert_interpolatable(font: Path, base: str, alternate: str) -> None:
    from fontTools.varLib.interpolatable import test as interpolatable

    ttfont = TTFont(font)
    weights = sorted(set(axis_weights(font)))
    glyphsets = [ttfont.getGlyphSet(location={"wght": w}) for w in weights]
    problems = interpolatable(glyphsets, glyphs=[base, alternate], names=[f"wght={w:g}" for w in weights])
    # The base's own report is the font's; the alternate must add nothing of its own.
    assert not problems.get(alternate), problems.get(alternate)


def compiled(out: Path, tmp_path: Path) -> Path:
    """What a user installs: the binary itself, or the designspace built as fontmake -m -o variable would."""
    if out.suffix != ".designspace":
        return out
    import ufo2ft
    import ufoLib2
    from fontTools.designspaceLib import DesignSpaceDocument

    document = DesignSpaceDocument.fromfile(out)
    document.loadSourceFonts(ufoLib2.Font.open)
    binary = tmp_path / "compiled-VF.ttf"
    ufo2ft.compileVariableTTF(document).save(binary)
    return binary


def write_outline_svg(path: Path, d: str) -> None:
    """``d`` in font units, y up, put in the glyph frame of wai_font.fontio.svg (Inter: ascender 2728)."""
    path.write_text(f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1700 3408" width="1700" height="3408">'
                    f'<g transform="translate(0 2728) scale(1 -1)"><path d="{d}"/></g></svg>')


def build_variable(font: Path, out: Path, model: Path, *extra: str):
    args = ["build", str(font), "--concept", "bear", "--glyphs", "B", "--steps", "3", "--seed", "0",
            "--model", str(model), "-o", str(out), "--quiet", "--lr", "4", *extra]
    return CliRunner().invoke(cli, args, catch_exceptions=False)


@pytest.mark.parametrize("source, ext", [("InterSubset-Roman.var.ttf", ".ttf"), ("InterSampleVF.otf", ".otf"),
                                         ("InterSample.designspace", ".designspace")])
def test_variable_build_varies_with_the_base(source, ext, tiny_model_dir, tmp_path):
    import ots

    from tests.conftest import SAMPLES

    out = tmp_path / f"InterBear{ext}"
    result = build_variable(SAMPLES / source, out, tiny_model_dir)
    assert result.exit_code == 0, result.output
    assert "stay the same at every axis position" not in result.output
    binary = compiled(out, tmp_path)
    assert ots.sanitize(str(binary), str(tmp_path / "sanitized"), capture_output=True).returncode == 0
    report = json.loads((tmp_path / "InterBear.report.json").read_text())
    (base, alternate), = report["output"]["alternates"].items()
    tag = report["output"]["feature_tag"]
    assert_varies_like_base(binary, base, alternate, tag)
    assert_interpolatable(binary, base, alternate)
    svg = tmp_path / f"InterBear.{alternate}.svg"
    assert read_svg_record(svg)["split_plan"]

    # The SVG goes back in with `add` and varies again, with the build's points.
    added = tmp_path / "added" / f"InterAdded{ext}"
    added.parent.mkdir()
    result = CliRunner().invoke(cli, ["add", str(SAMPLES / source), "--glyph", "B", "--concept", "bear", "--outline",
                                      str(svg), "-o", str(added)], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    assert "stay the same at every axis position" not in result.output
    added_binary = compiled(added, tmp_path / "added")
    for wght in axis_weights(binary):
        built = ink(binary, alternate, wght)
        assert np.abs(ink(added_binary, alternate, wght) - built).sum() < 0.01 * built.sum()


def test_location_outside_the_axis_is_one_line(inter_vf, tiny_model_dir, tmp_path):
    result = build_variable(inter_vf, tmp_path / "x.ttf", tiny_model_dir, "--location", "wght=1000")
    assert result.exit_code != 0
    line, = [line for line in result.output.splitlines() if line]
    assert "--location" in line and "wght" in line and "900" in line
    assert not list(tmp_path.iterdir())


def test_unknown_axis_tag_is_one_line(inter_vf, tiny_model_dir, tmp_path):
    result = build_variable(inter_vf, tmp_path / "x.ttf", tiny_model_dir, "--location", "opsz=12")
    assert result.exit_code != 0
    line, = [line for line in result.output.splitlines() if line]
    assert "opsz" in line and "wght" in line
    assert not list(tmp_path.iterdir())


def test_optimised_at_a_location_still_varies(inter_vf, tiny_model_dir, tmp_path):
    out = tmp_path / "InterBear.ttf"
    result = build_variable(inter_vf, out, tiny_model_dir, "--location", "wght=700")
    assert result.exit_code == 0, result.output
    report = json.loads((tmp_path / "InterBear.report.json").read_text())
    assert_varies_like_base(out, "uni0042", report["output"]["alternates"]["uni0042"], report["output"]["feature_tag"])


def test_incompatible_master_drawing_is_refused(inter_vf, tmp_path):
    square, triangle = tmp_path / "square.svg", tmp_path / "triangle.svg"
    write_outline_svg(square, "M200 2000 L1500 2000 L1500 0 L200 0 Z")
    write_outline_svg(triangle, "M200 2000 L1500 2000 L850 0 Z")
    result = CliRunner().invoke(cli, ["add", str(inter_vf), "--glyph", "B", "--concept", "bear", "--outline", str(square),
                                      "--outline-master", f"wght=900={triangle}", "-o", str(tmp_path / "o.ttf")])
    assert result.exit_code != 0
    assert "not point-compatible" in result.output and "triangle.svg" in result.output
    assert not (tmp_path / "o.ttf").exists()


def test_master_drawings_vary_as_drawn(inter_vf, tmp_path):
    thin, black = tmp_path / "thin.svg", tmp_path / "black.svg"
    write_outline_svg(thin, "M600 2000 L900 2000 L900 0 L600 0 Z")
    write_outline_svg(black, "M200 2000 L1500 2000 L1500 0 L200 0 Z")
    out = tmp_path / "o.ttf"
    result = CliRunner().invoke(cli, ["add", str(inter_vf), "--glyph", "B", "--concept", "bear", "--outline", str(thin),
                                      "--outline-master", f"wght=900={black}", "-o", str(out)], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    name = next(n for n in TTFont(out).getGlyphOrder() if n.endswith(".bear"))
    assert ink(out, name, 900.0).sum() > 3.0 * ink(out, name, 400.0).sum()
    assert ink(out, name, 100.0).sum() == pytest.approx(ink(out, name, 400.0).sum(), rel=0.02)


def test_joint_variation_varies_with_the_base_too(inter_vf, tiny_model_dir, tmp_path):
    out = tmp_path / "InterBear.ttf"
    result = build_variable(inter_vf, out, tiny_model_dir, "--vary", "joint")
    assert result.exit_code == 0, result.output
    report = json.loads((tmp_path / "InterBear.report.json").read_text())
    (base, alternate), = report["output"]["alternates"].items()
    assert_varies_like_base(out, base, alternate, report["output"]["feature_tag"])
    assert_interpolatable(out, base, alternate)
    plain = tmp_path / "plain" / "InterBear.ttf"
    plain.parent.mkdir()
    assert build_variable(inter_vf, plain, tiny_model_dir).exit_code == 0
    # Every master's render joins the guidance batch, so the shared displacement is another one.
    assert not np.array_equal(ink(out, alternate, 900.0), ink(plain, alternate, 900.0))


def test_joint_variation_of_a_static_font_is_one_line(quicksand, tiny_model_dir, tmp_path):
    result = build_variable(quicksand, tmp_path / "x.ttf", tiny_model_dir, "--vary", "joint")
    assert result.exit_code != 0
    line, = [line for line in result.output.splitlines() if line]
    assert "--vary" in line and "static" in line

"""Glyph names a font ships with '-' (Noto Lao's koKai-lao): the alternate follows the font's naming."""

from __future__ import annotations

import pytest
import uharfbuzz as hb
from click.testing import CliRunner

from tests.conftest import system_font
from wai_font.errors import GlyphError
from wai_font.fontio import open_font, read_glyph
from wai_font.fontio.naming import alternate_glyph_name
from wai_font.fontio.svg import glyph_svg
from wai_font_cli.main import cli


def test_add_to_a_glyph_named_with_a_hyphen(tmp_path) -> None:
    import ots

    font_path = system_font("/usr/share/fonts/truetype/noto/NotoSansLao-Regular.ttf")
    font = open_font(font_path)
    glyph = read_glyph(font, "koKai-lao")
    svg = tmp_path / "alt.svg"
    svg.write_text(glyph_svg([c * [1.05, 1.0] for c in glyph.contours], ascender=font.metrics.ascender,
                             descender=font.metrics.descender, advance=glyph.advance, name="koKai-lao.bear"))
    out = tmp_path / "LaoBear-Regular.ttf"
    result = CliRunner().invoke(cli, ["add", str(font_path), "--glyph", "\u0e81", "--concept", "bear",
                                      "--outline", str(svg), "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert "koKai-lao.bear" in result.output
    assert ots.sanitize(str(out), str(tmp_path / "s.ttf"), capture_output=True).returncode == 0
    hb_font = hb.Font(hb.Face(out.read_bytes()))
    tag = next(line.split("(")[1].split()[0] for line in result.output.splitlines() if "->" in line)
    buffer = hb.Buffer()
    buffer.add_str("\u0e81")
    buffer.guess_segment_properties()
    hb.shape(hb_font, buffer, {tag: True})
    assert [hb_font.glyph_to_string(i.codepoint) for i in buffer.glyph_infos] == ["koKai-lao.bear"]


def test_names_that_cannot_be_extended_say_why() -> None:
    with pytest.raises(GlyphError, match="at most 63; use a shorter --concept"):
        alternate_glyph_name("a" * 40, "b" * 30)
    with pytest.raises(GlyphError, match="rename it in the font's source"):
        alternate_glyph_name("odd name", "bear")
    assert alternate_glyph_name("uni0042", "bear") == "uni0042.bear"

"""``--keep-family``: a foundry's release build adds glyphs and features and leaves every name alone.

Every name record of the input (each platform, encoding and language) comes out byte for byte, and
so do the CFF names (FontName, FamilyName, FullName, ...); the only new records are the stylistic set's
name and wai-font's marker, both at IDs >= 256. Checked on Quicksand (glyf), Cantarell (CFF), a font
wai-font wrote already, and the sample UFO (its font info, and the font it compiles to).
"""

from __future__ import annotations

from pathlib import Path

import attrs
import pytest
import ufo2ft
import ufoLib2
from click.testing import CliRunner
from fontTools.ttLib import TTFont

from tests.cli import write_outline_svg
from tests.fontio.helpers import ots_passes, shape_names
from wai_font_cli.main import cli

CFF_NAME_KEYS = ("FamilyName", "FullName", "Weight", "Notice", "Copyright", "version")


def run(*args: str | Path):
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


def name_records(ttfont: TTFont) -> dict[tuple[int, int, int, int], bytes]:
    return {(r.platformID, r.platEncID, r.langID, r.nameID): r.toBytes() for r in ttfont["name"].names}


def cff_names(ttfont: TTFont) -> dict[str, object]:
    if "CFF " not in ttfont:
        return {}
    cff = ttfont["CFF "].cff
    top = cff.topDictIndex[0]
    return {"fontNames": list(cff.fontNames), **{key: getattr(top, key, None) for key in CFF_NAME_KEYS}}


def assert_names_kept(original: TTFont, output: TTFont) -> None:
    before, after = name_records(original), name_records(output)
    assert {key: after.get(key) for key in before} == before
    added = [key for key in after if key not in before]
    assert added and all(key[3] >= 256 for key in added)
    assert cff_names(output) == cff_names(original)


@pytest.mark.parametrize("fixture, suffix", [("quicksand", ".ttf"), ("cantarell", ".otf")])
def test_binary_names_byte_identical(request, fixture, suffix, tmp_path):
    source = request.getfixturevalue(fixture)
    output = tmp_path / f"release{suffix}"
    svg = write_outline_svg(source, "B", tmp_path / "B.svg")
    result = run("add", source, "--glyph", "B", "--concept", "bear", "--outline", svg, "--keep-family", "-o", output)
    assert result.exit_code == 0, result.output
    assert_names_kept(TTFont(source), TTFont(output))
    tag = result.stdout.split("(")[1].split()[0]
    assert shape_names(output, "B", {tag: True}) == ["B.bear"]
    assert ots_passes(output, tmp_path)[0]


def test_second_concept_on_a_written_font_keeps_its_names(tmp_path, quicksand):
    first, second = tmp_path / "bear.ttf", tmp_path / "cat.ttf"
    svg = write_outline_svg(quicksand, "B", tmp_path / "B.svg")
    assert run("add", quicksand, "--glyph", "B", "--concept", "bear", "--outline", svg, "-o", first).exit_code == 0
    result = run("add", first, "--glyph", "B", "--concept", "cat", "--outline", svg, "--keep-family", "-o", second)
    assert result.exit_code == 0, result.output
    assert_names_kept(TTFont(first), TTFont(second))
    assert shape_names(second, "B", {"salt": 2}) == ["B.cat"]


def test_ufo_info_and_compiled_names_kept(tmp_path, sample_ufo):
    svg = write_outline_svg(sample_ufo, "B", tmp_path / "B.svg")
    ufo_out, otf_out = tmp_path / "release.ufo", tmp_path / "release.otf"
    for output in (ufo_out, otf_out):
        result = run("add", sample_ufo, "--glyph", "B", "--concept", "bear", "--outline", svg, "--keep-family", "-o", output)
        assert result.exit_code == 0, result.output
    assert attrs.asdict(ufoLib2.Font.open(ufo_out).info) == attrs.asdict(ufoLib2.Font.open(sample_ufo).info)
    compiled_input = ufo2ft.compileOTF(ufoLib2.Font.open(sample_ufo), removeOverlaps=True, overlapsBackend="pathops")
    assert_names_kept(compiled_input, TTFont(otf_out))
    assert shape_names(otf_out, "B", {"ss02": True}) == ["uni0042.bear"]


@pytest.mark.parametrize("command", ["add", "build"])
def test_family_and_keep_family_together_is_one_error_line(command, tmp_path, quicksand):
    output = tmp_path / "out.ttf"
    svg = write_outline_svg(quicksand, "B", tmp_path / "B.svg")
    given = (["--glyph", "B", "--outline", svg] if command == "add"
             else ["--glyphs", "B", "--steps", "1", "--model", tmp_path / "no-model"])
    result = run(command, quicksand, "--concept", "bear", *given, "--family", "Bear Sans", "--keep-family", "-o", output)
    assert result.exit_code != 0
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "--keep-family" in lines[0], result.output
    assert not output.exists()


def test_build_on_a_written_font_adds_the_next_concept_and_names_the_set_unless_kept(tmp_path, quicksand, tiny_model_dir):
    first = tmp_path / "bear.ttf"
    svg = write_outline_svg(quicksand, "B", tmp_path / "B.svg")
    assert run("add", quicksand, "--glyph", "B", "--concept", "bear", "--outline", svg, "-o", first).exit_code == 0
    for output, extra in ((tmp_path / "cat.ttf", ()), (tmp_path / "cat-release.ttf", ("--keep-family",))):
        result = run("build", first, "--concept", "cat", "--glyphs", "B", "--steps", "1", "--model", tiny_model_dir,
                     "-o", output, "--quiet", *extra)
        assert result.exit_code == 0, result.output
        assert shape_names(output, "B", {"salt": 2}) == ["B.cat"] and shape_names(output, "B", {"ss02": True}) == ["B.cat"]
        if extra:
            assert_names_kept(TTFont(first), TTFont(output))
        else:  # the concept set's name, never the one-concept font's (issue 21)
            names = TTFont(output)["name"]
            assert (names.getDebugName(1), names.getDebugName(6)) == ("Quicksand Bear Cat", "QuicksandBearCat-Regular")

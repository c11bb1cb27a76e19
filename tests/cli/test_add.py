"""``wai-font add`` end to end on the sample fonts, and every bad input it must refuse cleanly."""

from __future__ import annotations

import hashlib
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import ufo2ft
import ufoLib2
from click.testing import CliRunner
from fontTools.fontBuilder import FontBuilder
from fontTools.pens.ttGlyphPen import TTGlyphPen

from wai_font_cli.main import cli

from tests.cli import write_outline_svg
from tests.fontio.helpers import LANGUAGES, freetype_render, kerning_mismatches, ots_passes, shape_names

WAI_FONT = Path(sys.executable).parent / "wai-font"


def digest(path: Path) -> str:
    if path.is_dir():
        return hashlib.sha256(b"".join(p.read_bytes() for p in sorted(path.rglob("*")) if p.is_file())).hexdigest()
    return hashlib.sha256(path.read_bytes()).hexdigest()


def run(*args: str | Path):
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


@pytest.fixture
def work(tmp_path: Path, quicksand: Path) -> Path:
    """A folder holding a copy of Quicksand and a warped B outline."""
    shutil.copy(quicksand, tmp_path / quicksand.name)
    write_outline_svg(quicksand, "B", tmp_path / "B.bear.svg")
    return tmp_path


def test_add_ttf_shapes_alternate_with_ss01_and_salt(work: Path, quicksand: Path) -> None:
    font = work / quicksand.name
    result = run("add", font, "--glyph", "B", "--concept", "bear", "--outline", work / "B.bear.svg")
    assert result.exit_code == 0, result.output
    output = work / "QuicksandBear-Regular.ttf"
    assert result.stdout.splitlines() == [f"wrote {output}", "  B -> B.bear  (ss01 'bear', salt 1)"]
    assert ots_passes(output, work)[0]
    for language in LANGUAGES:
        assert shape_names(output, "Bear", {"ss01": True}, language=language) == ["B.bear", "e", "a", "r"]
        assert shape_names(output, "Bear", {"salt": 1}, language=language)[0] == "B.bear"
    assert shape_names(output, "Bear") == ["B", "e", "a", "r"]
    assert shape_names(output, "fi 1/2", {"frac": True}) == shape_names(font, "fi 1/2", {"frac": True})
    assert kerning_mismatches(font, output, "B", {"ss01": True}) == []
    assert freetype_render(output, "B.bear")[2] > 0


def test_add_otf_through_the_installed_script(tmp_path: Path, cantarell: Path) -> None:
    svg = write_outline_svg(cantarell, "B", tmp_path / "B.svg")
    output = tmp_path / "out.otf"
    done = subprocess.run(
        [WAI_FONT, "add", cantarell, "--glyph", "B", "--concept", "bear", "--outline", svg, "-o", output],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert "ss02" in done.stdout  # Cantarell's own ss01 is kept for the designer's set
    assert ots_passes(output, tmp_path)[0]
    assert shape_names(output, "Bear", {"ss02": True})[0] == "B.bear"
    assert shape_names(output, "Bear", {"ss01": True})[0] == shape_names(cantarell, "Bear", {"ss01": True})[0]
    assert kerning_mismatches(cantarell, output, "B", {"ss02": True}) == []


def test_add_ufo_to_a_binary_reports_the_set_harfbuzz_reaches(tmp_path: Path, sample_ufo: Path) -> None:
    svg = write_outline_svg(sample_ufo, "B", tmp_path / "B.svg")
    output = tmp_path / "QuicksandSampleBear-Regular.ttf"
    result = run("add", sample_ufo, "--glyph", "B", "--concept", "bear", "--outline", svg, "-o", output)
    assert result.exit_code == 0, result.output
    assert "B -> B.bear  (ss02 'bear', salt 1)" in result.output
    assert shape_names(output, "Bear", {"ss02": True})[0] == "uni0042.bear"


def test_add_ufo_compiles_and_shapes_like_the_binary(tmp_path: Path, sample_ufo: Path) -> None:
    svg = write_outline_svg(sample_ufo, "B", tmp_path / "B.svg")
    output = tmp_path / "out.ufo"
    result = run("add", sample_ufo, "--glyph", "B", "--concept", "bear", "--outline", svg, "-o", output)
    assert result.exit_code == 0, result.output
    for compile_fn, ext in ((ufo2ft.compileTTF, "ttf"), (ufo2ft.compileOTF, "otf")):
        original, font = tmp_path / f"original.{ext}", tmp_path / f"out.{ext}"
        compile_fn(ufoLib2.Font.open(sample_ufo)).save(original)
        compile_fn(ufoLib2.Font.open(output)).save(font)
        assert ots_passes(font, tmp_path)[0]
        assert shape_names(font, "Bear", {"ss02": True})[0] == "uni0042.bear"
        assert shape_names(font, "Bear", {"salt": 1})[0] == "uni0042.bear"
        assert shape_names(font, "Bear")[0] == "uni0042"
        assert shape_names(font, "fi0", {"ss01": True}) == shape_names(original, "fi0", {"ss01": True})
        assert kerning_mismatches(original, font, "B", {"ss02": True}) == []


def test_second_concept_extends_salt_and_several_glyphs_pair_in_order(work: Path, quicksand: Path) -> None:
    write_outline_svg(quicksand, "B", work / "B.cat.svg", amplitude=-0.05)
    write_outline_svg(quicksand, "a", work / "a.cat.svg")
    first = work / "bear.ttf"
    assert run("add", work / quicksand.name, "--glyph", "B", "--concept", "bear", "--outline", work / "B.bear.svg", "-o", first).exit_code == 0
    second = work / "cat.ttf"
    result = run(
        "add", first, "--concept", "cat", "--glyph", "B", "--outline", work / "B.cat.svg",
        "--glyph", "a", "--outline", work / "a.cat.svg", "-o", second,
    )
    assert result.exit_code == 0, result.output
    assert "  B -> B.cat  (ss02 'cat', salt 2)" in result.stdout and "  a -> a.cat  (ss02 'cat', salt 1)" in result.stdout
    assert shape_names(second, "Bear", {"salt": 2}) == ["B.cat", "e", "a", "r"]  # a has one alternate
    assert shape_names(second, "Bear", {"salt": 1})[0] == "B.bear"
    assert shape_names(second, "Bear", {"ss02": True}) == ["B.cat", "e", "a.cat", "r"]
    assert shape_names(second, "Bear", {"ss01": True}) == ["B.bear", "e", "a", "r"]


def _font_with(tmp_path: Path, name: str, glyph_count: int, features: str = "") -> Path:
    """A small TTF from FontBuilder: B with an outline, filler glyphs up to ``glyph_count``."""
    order = [".notdef", "B", "B.alt"] + [f"g{i}" for i in range(glyph_count - 3)]
    pen = TTGlyphPen(None)
    pen.moveTo((50, 0)), pen.lineTo((50, 700)), pen.lineTo((500, 700)), pen.lineTo((500, 0)), pen.closePath()
    box = pen.glyph()
    empty = TTGlyphPen(None).glyph()
    builder = FontBuilder(1000, isTTF=True)
    builder.setupGlyphOrder(order)
    builder.setupCharacterMap({ord("B"): "B"})
    builder.setupGlyf({g: (box if g in ("B", "B.alt") else empty) for g in order})
    builder.setupHorizontalMetrics({g: (600, 50 if g in ("B", "B.alt") else 0) for g in order})
    builder.setupHorizontalHeader(ascent=800, descent=-200)
    builder.setupNameTable({"familyName": "Test", "styleName": "Regular"})
    builder.setupOS2(sTypoAscender=800, usWinAscent=800, usWinDescent=200)
    builder.setupPost(keepGlyphNames=glyph_count < 30000)  # post 2 cannot name 65,535 glyphs
    if features:
        builder.addOpenTypeFeatures(features)
    path = tmp_path / name
    builder.save(path)
    return path


@pytest.fixture(scope="module")
def full_font(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _font_with(tmp_path_factory.mktemp("full"), "Full-Regular.ttf", 65535)


def _bad_cases(work: Path, quicksand: Path, full_font: Path) -> dict[str, tuple[list, int, str]]:
    font = work / quicksand.name
    svg = work / "B.bear.svg"
    (work / "notafont.ttf").write_text("hello, I am not a font")
    (work / "truncated.ttf").write_bytes(quicksand.read_bytes()[:2000])
    shutil.copy(quicksand, work / "Quicksand.woff3")
    (work / "nopath.svg").write_text('<svg xmlns="http://www.w3.org/2000/svg"><text>B</text></svg>')
    add = ["add", "--concept", "bear"]
    return {
        "not a font": (add + [work / "notafont.ttf", "--glyph", "B", "--outline", svg], 3, "notafont.ttf"),
        "truncated": (add + [work / "truncated.ttf", "--glyph", "B", "--outline", svg], 3, "truncated.ttf"),
        "unknown extension": (add + [work / "Quicksand.woff3", "--glyph", "B", "--outline", svg], 3, "unknown extension"),
        "missing char": (add + [font, "--glyph", "\u0416", "--outline", svg], 4, "no glyph or character"),
        "missing glyph": (add + [font, "--glyph", "B.nothing", "--outline", svg], 4, "no glyph or character"),
        "no outline": (add + [font, "--glyph", " ", "--outline", svg], 4, "has no outline"),
        "svg without path": (add + [font, "--glyph", "B", "--outline", work / "nopath.svg"], 5, "nopath.svg"),
        "output is input": (add + [font, "--glyph", "B", "--outline", svg, "-o", font], 6, "is the input"),
        "unpaired": (add + [font, "--glyph", "B", "--glyph", "a", "--outline", svg], 2, "one --outline per --glyph"),
        "full font": (add + [full_font, "--glyph", "B", "--outline", svg, "-o", work / "big.ttf"], 3, "65535"),
    }


@pytest.mark.parametrize(
    "case",
    ["not a font", "truncated", "unknown extension", "missing char", "missing glyph", "no outline",
     "svg without path", "output is input", "unpaired", "full font"],
)
def test_bad_input_one_line_error_nothing_written(case: str, work: Path, quicksand: Path, full_font: Path) -> None:
    args, code, words = _bad_cases(work, quicksand, full_font)[case]
    before = {p.name: digest(p) for p in work.iterdir()}
    full_before = digest(full_font)
    result = run(*args)
    assert result.exit_code == code
    assert result.stdout == ""
    lines = result.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and words in lines[0], result.stderr
    assert "Traceback" not in result.stderr
    assert {p.name: digest(p) for p in work.iterdir()} == before
    assert digest(full_font) == full_before


def test_bad_input_through_the_installed_script(work: Path, quicksand: Path) -> None:
    (work / "notafont.ttf").write_text("hello")
    done = subprocess.run(
        [WAI_FONT, "add", work / "notafont.ttf", "--glyph", "B", "--concept", "bear", "--outline", work / "B.bear.svg"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 3 and done.stdout == ""
    assert done.stderr.count("\n") == 1 and done.stderr.startswith("error: ") and "Traceback" not in done.stderr


def test_existing_output_needs_force(work: Path, quicksand: Path) -> None:
    args = ["add", work / quicksand.name, "--glyph", "B", "--concept", "bear", "--outline", work / "B.bear.svg", "-o", work / "out.ttf"]
    (work / "out.ttf").write_bytes(b"old")
    refused = run(*args)
    assert refused.exit_code == 6 and "already exists" in refused.stderr and "--force" in refused.stderr
    assert (work / "out.ttf").read_bytes() == b"old"
    forced = run(*args, "--force")
    assert forced.exit_code == 0, forced.output
    assert shape_names(work / "out.ttf", "B", {"ss01": True}) == ["B.bear"]


def test_alternate_that_exists_is_named(work: Path, quicksand: Path) -> None:
    first = work / "bear.ttf"
    assert run("add", work / quicksand.name, "--glyph", "B", "--concept", "bear", "--outline", work / "B.bear.svg", "-o", first).exit_code == 0
    before = digest(first)
    again = run("add", first, "--glyph", "B", "--concept", "bear", "--outline", work / "B.bear.svg", "-o", work / "twice.ttf")
    assert again.exit_code == 4 and "'B.bear'" in again.stderr and len(again.stderr.splitlines()) == 1
    assert not (work / "twice.ttf").exists() and digest(first) == before


def test_all_stylistic_sets_taken_warns_and_uses_salt(tmp_path: Path) -> None:
    fea = "languagesystem DFLT dflt;\nlanguagesystem latn dflt;\n" + "".join(
        f"feature ss{i:02d} {{ sub B by B.alt; }} ss{i:02d};\n" for i in range(1, 21)
    )
    font = _font_with(tmp_path, "Sets-Regular.ttf", 4, fea)
    svg = tmp_path / "B.svg"
    svg.write_text('<svg xmlns="http://www.w3.org/2000/svg"><path d="M100 800 L500 400 L100 0 Z"/></svg>')
    result = run("add", font, "--glyph", "B", "--concept", "bear", "--outline", svg, "-o", tmp_path / "out.ttf")
    assert result.exit_code == 0, result.output
    warnings = [line for line in result.stderr.splitlines() if line.startswith("warning: ")]
    assert len(warnings) == 1 and "salt" in warnings[0]
    assert "(salt only, salt 1)" in result.stdout
    assert shape_names(tmp_path / "out.ttf", "B", {"salt": 1}) == ["B.bear"]
    assert shape_names(tmp_path / "out.ttf", "B", {"ss01": True}) == ["B.alt"]

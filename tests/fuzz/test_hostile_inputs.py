"""Regression tests, through the command line, for each hostile input of issue 12 the fuzzer first found.

Each case is what a user would see: ``add`` or ``inspect`` exits with one ``error:`` line that names the
file (or glyph) and what is wrong, or, where the input is fine after all, writes a real font.
"""

from __future__ import annotations

import io
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner
from fontTools.misc.psCharStrings import T2CharString
from fontTools.ttLib import TTFont

from tests.cli import write_outline_svg
from tests.fontio.helpers import freetype_render
from tests.fuzz.mutators import BOWTIE, _composite, _svg
from wai_font.fontio.binary.sanitize import sanitize_bytes
from wai_font.fontio.glyphs import MAX_COMPONENT_DEPTH
from wai_font.fontio.pens import MAX_OUTLINE_POINTS
from wai_font_cli.main import cli


def run(*args) -> tuple[int, str, str]:
    result = CliRunner().invoke(cli, [str(a) for a in args])
    assert result.exception is None or isinstance(result.exception, SystemExit), result.exception
    return result.exit_code, result.stdout, result.stderr


def one_error(stderr: str) -> str:
    lines = stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), stderr
    assert "optimiser" not in stderr
    return lines[0]


def saved(font: TTFont, path: Path) -> Path:
    font.recalcBBoxes = False  # a composite cycle has no bounding box to compute
    font.save(path)
    return path


@pytest.fixture
def svg(tmp_path: Path, quicksand: Path) -> Path:
    return write_outline_svg(quicksand, "B", tmp_path / "B.svg")


def add(font: Path, outline: Path, *extra) -> tuple[int, str, str]:
    return run("add", font, "--glyph", "B", "--concept", "bear", "--outline", outline, "-o",
               font.parent / f"out{font.suffix}", *extra)


@pytest.mark.parametrize("cycle", [["B"], ["B", "A"], ["B", "A", "C", "D"]])
def test_composite_cycle_is_one_line_naming_the_cycle(tmp_path: Path, quicksand: Path, svg: Path, cycle) -> None:
    font = TTFont(quicksand)
    for name, target in zip(cycle, cycle[1:] + cycle[:1]):
        font["glyf"][name] = _composite(target, 0)
    code, _, stderr = add(saved(font, tmp_path / "Cycle.ttf"), svg)
    line = one_error(stderr)
    assert code == 4 and "'B'" in line and "Cycle.ttf" in line and "cycle" in line
    assert " -> ".join(cycle + cycle[:1]) in line


def test_deep_component_chain_is_refused_and_a_short_one_reads(tmp_path: Path, quicksand: Path, svg: Path) -> None:
    font = TTFont(quicksand)
    # Glyphs with contours of their own only, so the chain's last link cannot lead back into it.
    names = [n for n in font.getGlyphOrder()[1:] if n != "B" and font["glyf"][n].numberOfContours > 0]
    chain = ["B"] + names[: MAX_COMPONENT_DEPTH + 5]
    for name, target in zip(chain, chain[1:]):
        font["glyf"][name] = _composite(target, 1)
    code, _, stderr = add(saved(font, tmp_path / "Deep.ttf"), svg)
    assert code == 4 and f"nest more than {MAX_COMPONENT_DEPTH} deep" in one_error(stderr)
    short = TTFont(quicksand)
    for name, target in zip(chain[:6], chain[1:6]):
        short["glyf"][name] = _composite(target, 1)
    assert add(saved(short, tmp_path / "Short.ttf"), svg)[0] == 0


def test_cff_charstring_that_faults_names_the_glyph(tmp_path: Path, cantarell: Path) -> None:
    font = TTFont(cantarell)
    strings = font["CFF "].cff.topDictIndex[0].CharStrings
    old = strings["B"]
    strings["B"] = T2CharString(program=[9999, "callsubr", "endchar"], private=old.private, globalSubrs=old.globalSubrs)
    broken = saved(font, tmp_path / "Broken.otf")
    code, _, stderr = add(broken, write_outline_svg(cantarell, "B", tmp_path / "B.svg"))
    line = one_error(stderr)
    assert code == 3 and "Glyph 'B' in Broken.otf" in line and "damaged" in line


@pytest.mark.parametrize(("damage", "words"), [
    ("units_per_em", "head.unitsPerEm is 0, outside 16..16384"),
    ("name_bytes", "name record 1 (platform 3, encoding 1) is not valid"),
    ("langsys", "uses feature 999 of"),
    ("lookup_index", "uses lookup 999 of"),
])
def test_damaged_tables_are_named_by_inspect_and_add(tmp_path: Path, quicksand: Path, svg: Path, damage, words) -> None:
    font = TTFont(quicksand)
    if damage == "units_per_em":
        font["head"].unitsPerEm = 0
    elif damage == "name_bytes":
        font["name"].getName(1, 3, 1, 0x409).string = b"\xd8\x00"  # a lone UTF-16 surrogate
    elif damage == "langsys":
        font["GSUB"].table.ScriptList.ScriptRecord[0].Script.DefaultLangSys.FeatureIndex.append(999)
    else:
        font["GSUB"].table.FeatureList.FeatureRecord[0].Feature.LookupListIndex.append(999)
    path = saved(font, tmp_path / "Damaged.ttf")
    for code, _, stderr in (run("inspect", path), add(path, svg)):
        line = one_error(stderr)
        assert code == 3 and str(path) in line and words in line


def test_notdef_is_explained(tmp_path: Path, quicksand: Path, svg: Path) -> None:
    code, _, stderr = run("add", quicksand, "--glyph", ".notdef", "--concept", "bear", "--outline", svg,
                          "-o", tmp_path / "out.ttf")
    assert code == 4 and "missing-character box (glyph 0)" in one_error(stderr)
    assert not (tmp_path / "out.ttf").exists()


def test_input_rejected_by_ots_warns_and_strict_refuses(tmp_path: Path, quicksand: Path, svg: Path) -> None:
    font = TTFont(quicksand)
    font["head"].magicNumber = 0x12345678  # fontTools reads it; browsers' OTS rejects the font
    path = saved(font, tmp_path / "Magic.ttf")
    reason = sanitize_bytes(path.read_bytes())
    assert reason is not None and "magicNumber" in reason
    code, _, stderr = add(path, svg)
    warnings = [line for line in stderr.splitlines() if line.startswith("warning: ")]
    assert code == 0 and len(warnings) == 1 and "rejected by OTS" in warnings[0] and "magicNumber" in warnings[0]
    (tmp_path / "out.ttf").unlink()
    code, _, stderr = add(path, svg, "--strict")
    assert code == 3 and "rejected by OTS" in one_error(stderr) and not (tmp_path / "out.ttf").exists()
    assert add(quicksand_copy(quicksand, tmp_path), svg, "--strict")[0] == 0  # a clean font passes --strict


def quicksand_copy(quicksand: Path, tmp_path: Path) -> Path:
    return Path(shutil.copy(quicksand, tmp_path / "Clean.ttf"))


@pytest.mark.parametrize(("body", "words"), [
    ("<defs><path id='p' d='M0 0L500 0L500 500Z'/></defs><use href='#p'/>", "a <use> element"),
    ("<text x='10' y='700'>B</text>", "a <text> element"),
    ("<style>path { fill: red }</style><path d='M0 0L500 0L500 500Z'/>", "a CSS <style> sheet"),
    ("<path style='transform: rotate(30deg)' d='M0 0L500 0L500 500Z'/>", "CSS 'transform' in the style of a <path>"),
    ("<image href='x.png' width='10' height='10'/>", "an <image> element"),
])
def test_svg_with_what_add_cannot_draw_names_it(tmp_path: Path, quicksand: Path, body: str, words: str) -> None:
    outline = tmp_path / "odd.svg"
    outline.write_text(_svg(body))
    code, _, stderr = add(quicksand_copy(quicksand, tmp_path), outline)
    line = one_error(stderr)
    assert code == 5 and "odd.svg" in line and words in line and "no <path>" not in line


@pytest.mark.parametrize(("d", "words"), [
    ("M100 100 A1e300 1e300 0 1 1 500 600 L100 600 Z", "too large or too small"),
    ("M1e400 100 L500 100 L500 600 Z", "not a finite number"),
    ("M100 100 L90000 100 L500 600 Z", "beyond the 32767"),
])
def test_svg_numbers_no_font_can_hold_are_refused(tmp_path: Path, quicksand: Path, d: str, words: str) -> None:
    outline = tmp_path / "numbers.svg"
    outline.write_text(_svg(f"<path d='{d}'/>"))
    code, _, stderr = add(quicksand_copy(quicksand, tmp_path), outline)
    assert code == 5 and words in one_error(stderr)


def test_5000_nested_groups_and_a_bowtie_make_a_font(tmp_path: Path, quicksand: Path) -> None:
    font = quicksand_copy(quicksand, tmp_path)
    nested = tmp_path / "nested.svg"
    nested.write_text(_svg("<g transform='translate(0.01 0)'>" * 5000 + BOWTIE + "</g>" * 5000))
    code, stdout, stderr = add(font, nested)
    assert code == 0 and stderr == "" and "B -> B.bear" in stdout
    # Both lobes of the bow-tie are ink, drawn 50 units to the right by the 5,000 composed translations.
    output = tmp_path / "out.ttf"
    assert freetype_render(output, "B.bear")[2] > 0
    glyph = TTFont(output)["glyf"]["B.bear"]
    glyph.recalcBounds(TTFont(output)["glyf"])
    assert (glyph.xMin, glyph.xMax) == (150, 550)


def test_an_outline_over_the_point_limit_is_refused_at_once(tmp_path: Path, quicksand: Path) -> None:
    outline = tmp_path / "huge.svg"
    points = " ".join(f"L{100 + (i % 400)} {100 + (i * 7) % 500}" for i in range(300_000))
    outline.write_text(_svg(f"<path d='M100 100 {points} Z'/>"))
    code, _, stderr = add(quicksand_copy(quicksand, tmp_path), outline)
    assert code == 5 and f"more than {MAX_OUTLINE_POINTS} outline points" in one_error(stderr)
    assert "MAX_OUTLINE_POINTS" in stderr


def test_ufo_nan_values_are_one_line(tmp_path: Path, sample_ufo: Path) -> None:
    outline = write_outline_svg(sample_ufo, "B", tmp_path / "B.svg")
    for name, old, new, words in [
        ("advance.ufo", '<advance width="651"', '<advance width="nan"', "Glyph 'B' in advance.ufo cannot be read"),
        ("point.ufo", '<point x="528"', '<point x="nan"', "not a finite number"),
    ]:
        ufo = Path(shutil.copytree(sample_ufo, tmp_path / name))
        glif = ufo / "glyphs" / "B_.glif"
        glif.write_text(glif.read_text().replace(old, new, 1))
        code, _, stderr = add(ufo, outline)
        assert code == 3 and words in one_error(stderr)


def test_ots_valid_input_stays_valid(tmp_path: Path, cantarell: Path) -> None:
    data = io.BytesIO(cantarell.read_bytes()).getvalue()
    assert sanitize_bytes(data) is None
    font = Path(shutil.copy(cantarell, tmp_path / "Cantarell.otf"))
    assert add(font, write_outline_svg(cantarell, "B", tmp_path / "B.svg"))[0] == 0
    assert sanitize_bytes((tmp_path / "out.otf").read_bytes()) is None


def test_svg_whose_contours_all_collapse_names_the_file(tmp_path: Path, quicksand: Path) -> None:
    outline = tmp_path / "specks.svg"
    outline.write_text(_svg("<path d='M0 0 L0.2 0 L0.2 0.2 Z M300 300 L300.3 300 L300 300.1 Z'/>"))
    code, _, stderr = add(quicksand_copy(quicksand, tmp_path), outline)
    line = one_error(stderr)
    assert code == 5 and "specks.svg fills no visible ink" in line and "no contours" not in line

"""``wai-font choose`` and ``wai-font remove`` on binary fonts (issue 21, items 1 and 2).

Inputs are made as a designer makes them, with ``wai-font add`` and an SVG; candidates (which only
``build --candidates`` writes) with :func:`write_alternates` and shifted outlines, as the build's writer
gets them. What is checked is what a user sees: HarfBuzz's shaping of the written font, OTS, and, for a
remove after an add, every table of the input given back.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import uharfbuzz as hb
from click.testing import CliRunner
from fontTools.ttLib import TTFont

from tests.cli import write_outline_svg
from tests.conftest import system_font
from wai_font.fontio import open_font, read_glyph, resolve_glyph, write_alternates
from wai_font_cli.main import cli

EB_GARAMOND = "/usr/share/fonts/opentype/ebgaramond/EBGaramond12-Italic.otf"
DEJAVU_SERIF = "/usr/share/fonts/truetype/dejavu/DejaVuSerif.ttf"
GENTIUM = "/usr/share/fonts/truetype/gentium/Gentium-R.ttf"
RAMABHADRA = Path(__file__).parents[2] / "data" / "ramabhadra" / "RamabhadraSubset-Regular.ttf"


def shaped(font: Path, text: str, features: dict, variations: dict | None = None) -> list[str]:
    face = hb.Face(font.read_bytes())
    hb_font = hb.Font(face)
    if variations:
        hb_font.set_variations(variations)
    buffer = hb.Buffer()
    buffer.add_str(text)
    buffer.guess_segment_properties()
    hb.shape(hb_font, buffer, features)
    return [hb_font.glyph_to_string(info.codepoint) for info in buffer.glyph_infos]


def run(*args: object) -> str:
    result = CliRunner().invoke(cli, [str(arg) for arg in args])
    assert result.exit_code == 0, result.output
    return result.output


def added(font: Path, tmp_path: Path, glyphs: str = "B", concept: str = "bear", name: str = "added") -> Path:
    """``wai-font add`` of warped copies of ``glyphs`` (characters) for ``concept``."""
    out = tmp_path / f"{name}{font.suffix}"
    args: list[object] = ["add", font, "--concept", concept, "-o", out]
    for glyph in glyphs:
        args += ["--glyph", glyph, "--outline", write_outline_svg(font, glyph, tmp_path / f"{name}-{glyph}.svg")]
    run(*args)
    return out


def with_candidates(font: Path, out: Path, glyph: str = "B", count: int = 3) -> Path:
    """``font`` with an alternate of ``glyph`` and ``count - 1`` further candidates (each shifted), best first."""
    source = open_font(font)
    base = resolve_glyph(source, glyph)
    contours = read_glyph(source, base).contours
    drawings = [[c + np.array([12.0 * (rank + 1), 0.0]) for c in contours] for rank in range(count)]
    write_alternates(source, "bear", {base: drawings[0]}, out, more={base: drawings[1:]})
    return out


def tables_given_back(original: Path, edited: Path) -> list[str]:
    """The tables of ``edited`` that are not the input's: neither its bytes nor fontTools' compile of them
    (``head`` compared without the save's timestamp and checksum)."""
    before, after = TTFont(original), TTFont(edited)
    differ = sorted((set(before.keys()) ^ set(after.keys())) - {"GlyphOrder"})
    for tag in sorted(set(before.keys()) & set(after.keys()) - {"GlyphOrder"}):
        if before.reader[tag] == after.reader[tag]:
            continue
        if tag == "head":
            fields = [k for k in vars(before["head"]) if k not in ("modified", "checkSumAdjustment")]
            if all(getattr(before["head"], k) == getattr(after["head"], k) for k in fields):
                continue
        elif before[tag].compile(before) == after.reader[tag]:
            continue
        differ.append(tag)
    return differ


def sanitized(font: Path, tmp_path: Path) -> bool:
    import ots

    return ots.sanitize(str(font), str(tmp_path / f"ots{font.suffix}"), capture_output=True).returncode == 0


@pytest.mark.parametrize("font_name", ["quicksand", "cantarell", "inter_vf"])
def test_add_then_remove_gives_every_table_back_on_the_sample_fonts(font_name, request, tmp_path):
    """Quicksand (no salt); Cantarell (CFF, its own ss01, and a salt and aalt of single substitutions, which the add
    turns into alternate lists, as its marker says, and the remove turns back); Inter (variable, its own
    ss01-ss04, salt and aalt)."""
    font = request.getfixturevalue(font_name)
    out = tmp_path / f"removed{font.suffix}"
    source = added(font, tmp_path, glyphs="Be")
    output = run("remove", source, "--concept", "bear", "-o", out)
    assert "removed" in output and "family" in output
    assert tables_given_back(font, out) == []
    assert TTFont(out).getGlyphOrder() == TTFont(font).getGlyphOrder()


@pytest.mark.parametrize("path, glyphs", [(EB_GARAMOND, "A"), (DEJAVU_SERIF, "g"), (GENTIUM, "B"), (RAMABHADRA, "B")])
def test_add_then_remove_gives_back_real_fonts_with_a_designers_salt(path, glyphs, tmp_path):
    """EB Garamond 12 Italic: a ligature salt, and a PostScript family (EBGaramond12) the rename could not work
    out again; DejaVu Serif: a salt of one-glyph alternate lists, which the add extends and must leave so;
    Gentium: no GSUB at all (the add makes one) and kerning in a legacy kern table only; Ramabhadra: only a
    ``telu`` script, so the add gives B's text a ``latn`` script record of its own."""
    font = path if isinstance(path, Path) else system_font(path)
    out = tmp_path / f"removed{font.suffix}"
    run("remove", added(font, tmp_path, glyphs=glyphs), "--concept", "bear", "-o", out)
    assert tables_given_back(font, out) == []


def test_choose_reorders_the_set_and_salt_and_nothing_else(quicksand, tmp_path):
    source = with_candidates(quicksand, tmp_path / "Bear.ttf")
    out = tmp_path / "chosen.ttf"
    output = run("choose", source, "B.bear.3", "-o", out)
    assert "B -> B.bear.3  (ss01 'bear', salt 1)" in output
    assert shaped(out, "B", {"ss01": True}) == ["B.bear.3"]
    assert [shaped(out, "B", {"salt": value})[0] for value in (1, 2, 3)] == ["B.bear.3", "B.bear", "B.bear.2"]
    assert shaped(out, "Bear", {}) == shaped(source, "Bear", {})
    assert tables_given_back(source, out) == ["GSUB"]
    assert sanitized(out, tmp_path)
    # Candidate 2 is B.bear.2 whatever is first now; the others keep their salt order after it.
    again = tmp_path / "again.ttf"
    run("choose", out, "--glyph", "B", "--concept", "bear", "--candidate", "2", "-o", again)
    assert [shaped(again, "B", {"salt": value})[0] for value in (1, 2, 3)] == ["B.bear.2", "B.bear.3", "B.bear"]


@pytest.mark.parametrize("font_name, glyph", [("cantarell", "a"), ("inter_vf", "B")])
def test_choose_keeps_a_designers_salt_in_front(font_name, glyph, request, tmp_path):
    """Cantarell's own salt covers ``a``: our candidates come after the designer's alternates. Inter's salt
    leaves B alone, so B stays salt 1 and the candidates follow it, at the Thin end of the axis too."""
    font = request.getfixturevalue(font_name)
    source = with_candidates(font, tmp_path / f"Bear{font.suffix}", glyph=glyph)
    out = tmp_path / f"chosen{font.suffix}"
    run("choose", source, f"{glyph}.bear.2", "-o", out)
    base = resolve_glyph(open_font(font), glyph)
    first = next(value for value in range(1, 9) if shaped(source, glyph, {"salt": value}) == [f"{base}.bear"])
    tag = next(tag for tag in (f"ss{n:02d}" for n in range(1, 21)) if shaped(source, glyph, {tag: True}) == [f"{base}.bear"])
    names = [f"{base}.bear.2", f"{base}.bear", f"{base}.bear.3"]
    for variations in ({}, {"wght": 100}):
        assert shaped(out, glyph, {tag: True}, variations) == [names[0]]
        assert [shaped(out, glyph, {"salt": first + k}, variations)[0] for k in range(3)] == names
        # What the font's own salt gives before ours is as it was.
        assert [shaped(out, glyph, {"salt": v}, variations) for v in range(1, first)] == [
            shaped(font, glyph, {"salt": v}, variations) for v in range(1, first)]
    assert tables_given_back(source, out) == ["GSUB"]
    assert sanitized(out, tmp_path)


def test_choose_in_a_cff2_variable_font(tmp_path):
    font = Path(__file__).parents[3] / "sample_fonts" / "InterSampleVF.otf"
    source = with_candidates(font, tmp_path / "Bear.otf")
    out = tmp_path / "chosen.otf"
    run("choose", source, "B.bear.3", "-o", out)
    assert shaped(out, "B", {"salt": 1}, {"wght": 900}) == ["B.bear.3"]
    assert sanitized(out, tmp_path)


def test_removing_some_glyphs_keeps_the_rest_of_the_concept(quicksand, tmp_path):
    source = added(quicksand, tmp_path, glyphs="Be")
    out = tmp_path / "out.ttf"
    output = run("remove", source, "--concept", "bear", "--glyphs", "B", "-o", out)
    assert "the rest of 'bear' stays" in output
    assert shaped(out, "Be", {"ss01": True}) == ["B", "e.bear"]
    assert "B.bear" not in TTFont(out).getGlyphOrder()
    assert TTFont(out)["name"].getDebugName(1) == TTFont(source)["name"].getDebugName(1)
    assert sanitized(out, tmp_path)


def test_two_concepts_removed_in_the_order_added_or_not_give_back_the_input(quicksand, tmp_path):
    bear = added(quicksand, tmp_path, glyphs="B", name="bear")
    both = added(bear, tmp_path, glyphs="e", concept="cat", name="both")
    assert TTFont(both)["name"].getDebugName(1) == "Quicksand Bear Cat"
    cat_only = tmp_path / "cat.ttf"
    run("remove", both, "--concept", "bear", "-o", cat_only)
    assert TTFont(cat_only)["name"].getDebugName(1) == "Quicksand Cat"
    assert TTFont(cat_only)["name"].getDebugName(6) == "QuicksandCat-Regular"
    assert shaped(cat_only, "Be", {"ss02": True}) == ["B", "e.cat"]
    original = tmp_path / "original.ttf"
    run("remove", cat_only, "--concept", "cat", "-o", original)
    assert tables_given_back(quicksand, original) == []

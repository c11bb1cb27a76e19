"""``wai-font remove`` on UFO sources: the alternates leave the UFO as they came (issue 21, item 2)."""

from __future__ import annotations

from pathlib import Path

import pytest
import ufoLib2
from click.testing import CliRunner

from tests.cli import write_outline_svg
from wai_font.fontio.policy import FEATURE_WRITERS_KEY
from wai_font_cli.main import cli


def run(*args: object) -> str:
    result = CliRunner().invoke(cli, [str(arg) for arg in args])
    assert result.exit_code == 0, result.output
    return result.output


def files(folder: Path) -> dict[str, bytes]:
    """Every file of a UFO folder by its path inside it."""
    return {str(path.relative_to(folder)): path.read_bytes() for path in sorted(folder.rglob("*")) if path.is_file()}


def add(ufo: Path, out: Path, glyphs: str = "Be", concept: str = "bear", *options: str) -> Path:
    args: list[object] = ["add", ufo, "--concept", concept, "-o", out, *options]
    for glyph in glyphs:
        args += ["--glyph", glyph, "--outline", write_outline_svg(ufo, glyph, out.parent / f"{out.stem}-{glyph}.svg")]
    run(*args)
    return out


@pytest.fixture
def source(sample_ufo: Path, tmp_path: Path) -> Path:
    """The sample UFO in a folder of its own, with a designer's feature-writer list and an include()."""
    ufo = tmp_path / "QuicksandSample-Regular.ufo"
    font = ufoLib2.Font.open(sample_ufo)
    (tmp_path / "extra.fea").write_text("feature ss01 { sub a by a; } ss01;\n")
    font.features.text = (font.features.text or "") + "\ninclude(extra.fea);\n"
    font.lib[FEATURE_WRITERS_KEY] = [{"class": "KernFeatureWriter"}, {"class": "MarkFeatureWriter"}]
    font.save(ufo)
    return ufo


def test_add_then_remove_gives_back_the_same_files(source, tmp_path):
    added = add(source, tmp_path / "Bear.ufo")
    assert ufoLib2.Font.open(added).info.familyName == "Quicksand Sample Bear"
    output = run("remove", added, "--concept", "bear", "-o", tmp_path / "back.ufo")
    assert "family 'Quicksand Sample' again" in output
    assert files(tmp_path / "back.ufo") == files(source)


def test_two_concepts_and_a_partial_remove(source, tmp_path):
    bear = add(source, tmp_path / "Bear.ufo", "B")
    both = add(bear, tmp_path / "BearCat.ufo", "e", "cat")
    run("remove", both, "--concept", "bear", "-o", tmp_path / "Cat.ufo")
    cat = ufoLib2.Font.open(tmp_path / "Cat.ufo")
    assert cat.info.familyName == "Quicksand Sample Cat" and cat.info.postscriptFontName == "QuicksandSampleCat-Regular"
    assert "B.bear" not in cat and "e.cat" in cat
    assert [record["name"] for record in cat.lib["org.waifont.alternates"]] == ["e.cat"]
    assert not any("B.bear" in members for members in cat.groups.values())
    assert not any("B.bear" in pair for pair in cat.kerning)
    run("remove", tmp_path / "Cat.ufo", "--concept", "cat", "-o", tmp_path / "back.ufo")
    assert files(tmp_path / "back.ufo") == files(source)


def test_removing_one_glyph_keeps_the_family_and_the_rest(source, tmp_path):
    added = add(source, tmp_path / "Bear.ufo")
    output = run("remove", added, "--concept", "bear", "--glyphs", "B", "-o", tmp_path / "out.ufo")
    assert "the rest of 'bear' stays" in output
    ufo = ufoLib2.Font.open(tmp_path / "out.ufo")
    assert "B.bear" not in ufo and "e.bear" in ufo and ufo.info.familyName == "Quicksand Sample Bear"
    assert "B.bear" not in ufo.lib["public.glyphOrder"] and "B.bear" not in ufo.lib["public.postscriptNames"]


def test_a_family_given_with_family_stays(source, tmp_path):
    added = add(source, tmp_path / "Bear.ufo", "B", "bear", "--family", "Teddy")
    output = run("remove", added, "--concept", "bear", "-o", tmp_path / "out.ufo")
    assert "family" not in output.split("removed")[1]
    assert ufoLib2.Font.open(tmp_path / "out.ufo").info.familyName == "Teddy"


def test_remove_in_place_replaces_the_ufo(source, tmp_path):
    added = add(source, tmp_path / "Bear.ufo")
    run("remove", added, "--concept", "bear", "--in-place")
    assert files(added) == files(source)
    assert sorted(path.name for path in tmp_path.iterdir() if path.name.startswith(".")) == []


def test_a_ufo_holds_one_candidate_so_choose_has_nothing_to_reorder(source, tmp_path):
    added = add(source, tmp_path / "Bear.ufo", "B")
    output = run("choose", added, "B.bear")
    assert "already" in output and "nothing written" in output
    result = CliRunner().invoke(cli, ["choose", str(added), "--glyph", "B", "--concept", "bear", "--candidate", "2"])
    assert result.exit_code != 0 and "has 1 candidate for 'bear'" in result.output
    assert sorted(path.name for path in tmp_path.iterdir() if path.suffix == ".ufo") == ["Bear.ufo", source.name]

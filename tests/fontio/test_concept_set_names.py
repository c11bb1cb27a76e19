"""Family, file and PostScript names agree and are unique per concept set (issue 21, "names clash").

A batch font with bear and cat, and a one-concept build to which cat is added, must not carry the
family or PostScript name of the one-concept (bear) font: installed together they would clash.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import ufoLib2
from click.testing import CliRunner
from fontTools.ttLib import TTFont
from wai_font_cli.main import cli

from tests.batch.test_batch import SAMPLES, batch, manifest
from tests.cli import write_outline_svg


def names(path: Path) -> tuple[str, str, str]:
    """(typographic family, PostScript name, full name) as an installer reads them."""
    name = TTFont(path)["name"]
    return (str(name.getDebugName(16) or name.getDebugName(1)), str(name.getDebugName(6)), str(name.getDebugName(4)))


def test_batch_and_build_fonts_of_different_concept_sets_never_share_names(tiny_model_dir, tmp_path):
    body = "".join(f'[[fonts]]\npath = "{SAMPLES / font}"\n[fonts.concepts]\nbear = "B"\ncat = "C"\n\n'
                   for font in ("Quicksand-Regular.ttf", "Cantarell-Regular.otf"))
    jobs = manifest(tmp_path, tiny_model_dir, body)
    assert batch(jobs, tmp_path / "both", tmp_path / "cache", "-q").exit_code == 0
    one = tmp_path / "one" / "QuicksandBear-Regular.ttf"
    built = CliRunner().invoke(cli, ["build", str(SAMPLES / "Quicksand-Regular.ttf"), "--concept", "bear", "--glyphs",
                                     "B", "--steps", "2", "--model", str(tiny_model_dir), "-o", str(one), "--quiet"])
    assert built.exit_code == 0, built.output
    assert names(one) == ("Quicksand Bear", "QuicksandBear-Regular", "Quicksand Bear Regular")

    for stem, family in (("QuicksandBearCat-Regular.ttf", "Quicksand Bear Cat"),
                         ("CantarellBearCat-Regular.otf", "Cantarell Bear Cat")):
        font = tmp_path / "both" / stem
        assert names(font) == (family, font.stem, f"{family} Regular")
        if stem.endswith(".otf"):
            assert TTFont(font)["CFF "].cff.fontNames == [font.stem]

    # cat added to the one-concept font by a build: the same names as the batch's bear + cat font.
    added = CliRunner().invoke(cli, ["build", str(one), "--concept", "cat", "--glyphs", "C", "--steps", "2",
                                     "--model", str(tiny_model_dir), "--quiet"])
    assert added.exit_code == 0, added.output
    assert names(one.with_name("QuicksandBearCat-Regular.ttf")) == names(tmp_path / "both" / "QuicksandBearCat-Regular.ttf")


def test_an_explicit_family_stays_and_a_ufo_gets_the_concept_set_name(tmp_path, quicksand, sample_ufo):
    shutil.copy(quicksand, tmp_path / quicksand.name)
    write_outline_svg(quicksand, "B", tmp_path / "B.svg")
    write_outline_svg(quicksand, "C", tmp_path / "C.svg")

    def add(font: Path, concept: str, glyph: str, *extra: str) -> Path:
        result = CliRunner().invoke(cli, ["add", str(font), "--glyph", glyph, "--concept", concept, "--outline",
                                          str(tmp_path / f"{glyph}.svg"), *extra])
        assert result.exit_code == 0, result.output
        return Path(result.stdout.split("wrote ")[1].split()[0]) if "wrote " in result.stdout else Path(extra[-1])

    own = tmp_path / "Own-Regular.ttf"
    add(tmp_path / quicksand.name, "bear", "B", "--family", "Own Font", "-o", str(own))
    both = tmp_path / "OwnCat-Regular.ttf"
    add(own, "cat", "C", "-o", str(both))
    assert names(both)[:2] == ("Own Font", "OwnFont-Regular")

    ufo = tmp_path / sample_ufo.name
    shutil.copytree(sample_ufo, ufo)
    bear, cat = tmp_path / "QSBear-Regular.ufo", tmp_path / "QSBearCat-Regular.ufo"
    add(ufo, "bear", "B", "-o", str(bear))
    add(bear, "cat", "C", "-o", str(cat))
    info = ufoLib2.Font.open(cat).info
    assert (info.familyName, info.postscriptFontName) == ("Quicksand Sample Bear Cat", "QuicksandSampleBearCat-Regular")
    assert ufoLib2.Font.open(bear).info.postscriptFontName == "QuicksandSampleBear-Regular"

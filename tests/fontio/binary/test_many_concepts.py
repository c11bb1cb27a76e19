"""Two concepts in one family, end to end through ``wai-font add`` on real fonts.

Bear, then cat on the same ``B``: each concept gets a stylistic set of its own, named for it (the
``featureNames`` read back from the name table), ``salt`` 1 gives the bear and 2 the cat, and the family
names the concept set (``Quicksand Bear Cat``: never the one-concept font's ``Quicksand Bear``, with
which it would clash when both are installed; issue 21). Run on Quicksand (glyf), Cantarell
(CFF, whose ss01 and salt are the designer's), the sample UFO with the second concept compiled, and the
sample UFO compiled first (the compiled font carries wai-font's markers, so the cat joins its family).
``inspect --json`` lists both concepts with their sets, glyphs and the wai-font version.

DejaVu Sans's salt is a single substitution ``a -> uni0251``: our alternates come at the next salt
indexes and salt 1 keeps giving what it gave before, in every language.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner
from fontTools.ttLib import TTFont

from tests.cli import write_outline_svg
from tests.conftest import system_font
from tests.fontio.helpers import LANGUAGES, ots_passes, shape_names, warped
from wai_font import __version__
from wai_font.fontio import inspect_font, open_font, read_glyph, write_alternates
from wai_font_cli.main import cli

DEJAVU_SANS = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"


def run(*args: str | Path):
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


def set_names(path: Path) -> dict[str, str]:
    """``ssNN`` -> the UI name its FeatureParams point at, as design apps show it."""
    ttfont = TTFont(path)
    names = {}
    for record in ttfont["GSUB"].table.FeatureList.FeatureRecord:
        params = record.Feature.FeatureParams
        if record.FeatureTag.startswith("ss") and params is not None:
            names[record.FeatureTag] = ttfont["name"].getDebugName(params.UINameID)
    return names


CASES = {
    # id: (fixture, first output, second output, family, bear tag, cat tag, B's name in the output)
    "quicksand": ("quicksand", "bear.ttf", "cat.ttf", "Quicksand Bear Cat", "ss01", "ss02", "B"),
    "cantarell": ("cantarell", "bear.otf", "cat.otf", "Cantarell Bear Cat", "ss02", "ss03", "B"),
    "ufo-then-compiled": ("sample_ufo", "bear.ufo", "cat.ttf", "Quicksand Sample Bear Cat", "ss02", "ss03", "uni0042"),
    "compiled-then-binary": ("sample_ufo", "bear.otf", "cat.otf", "Quicksand Sample Bear Cat", "ss02", "ss03",
                             "uni0042"),
}
FIRST_SALT = {"cantarell": 2}
"""The bear's salt value: 1, or 2 where the font's own salt leaves B alone (Cantarell; issue 22, class 2)."""


@pytest.fixture(scope="module", params=list(CASES))
def two_concepts(request, tmp_path_factory):
    fixture, first_name, second_name, family, bear_tag, cat_tag, base = CASES[request.param]
    source = request.getfixturevalue(fixture)
    work = tmp_path_factory.mktemp(request.param)
    first, second = work / first_name, work / second_name
    bear = write_outline_svg(source, "B", work / "B.bear.svg")
    cat = write_outline_svg(source, "B", work / "B.cat.svg", amplitude=-0.05)
    done = run("add", source, "--glyph", "B", "--concept", "bear", "--outline", bear, "-o", first)
    assert done.exit_code == 0, done.output
    done = run("add", first, "--glyph", "B", "--concept", "cat", "--outline", cat, "-o", second)
    assert done.exit_code == 0, done.output
    return source, second, family, bear_tag, cat_tag, base, work


def test_both_sets_named_and_reached_salt_one_and_two(two_concepts):
    _, output, _, bear_tag, cat_tag, base, work = two_concepts
    assert {bear_tag: "bear", cat_tag: "cat"}.items() <= set_names(output).items()
    bear, cat = f"{base}.bear", f"{base}.cat"
    for language in LANGUAGES:
        assert shape_names(output, "B", {bear_tag: True}, language=language) == [bear]
        assert shape_names(output, "B", {cat_tag: True}, language=language) == [cat]
        first = FIRST_SALT.get(output.parent.name.rstrip("0123456789"), 1)
        assert shape_names(output, "B", {"salt": first}, language=language) == [bear]
        assert shape_names(output, "B", {"salt": first + 1}, language=language) == [cat]
    assert shape_names(output, "B") == [base]
    assert ots_passes(output, work)[0]


def test_family_names_the_concept_set(two_concepts):
    _, output, family, *_ = two_concepts
    ttfont = TTFont(output)
    assert ttfont["name"].getDebugName(16) in (None, family) and ttfont["name"].getDebugName(1) == family
    assert ttfont["name"].getDebugName(6) == family.replace(" ", "") + "-Regular"
    assert not [r.nameID for r in ttfont["name"].names if r.nameID < 256 and "Cat Cat" in r.toUnicode()]
    if "CFF " in ttfont:
        cff = ttfont["CFF "].cff
        assert cff.fontNames[0] == family.replace(" ", "") + "-Regular"
        assert cff.topDictIndex[0].FamilyName == family


def test_inspect_json_lists_both_concepts(two_concepts):
    _, output, _, bear_tag, cat_tag, base, _ = two_concepts
    result = run("inspect", output, "--json")
    assert result.exit_code == 0, result.output
    concepts = [
        (c["concept"], c["feature_tag"], c["version"], [(a["base"], a["name"], a["salt_index"]) for a in c["alternates"]])
        for c in json.loads(result.stdout)["concepts"]
    ]
    first = FIRST_SALT.get(output.parent.name.rstrip("0123456789"), 1)
    assert concepts == [
        ("bear", bear_tag, __version__, [(base, f"{base}.bear", first)]),
        ("cat", cat_tag, __version__, [(base, f"{base}.cat", first + 1)]),
    ]
    text = run("inspect", output).stdout.splitlines()
    assert "concepts:    2" in text
    assert f"  'cat'  {cat_tag}  wai-font {__version__}  glyphs {base}.cat (salt {first + 1})" in text


def test_default_output_name_family_and_postscript_name_say_both_concepts(tmp_path, quicksand):
    shutil.copy(quicksand, tmp_path / quicksand.name)
    bear = write_outline_svg(quicksand, "B", tmp_path / "B.bear.svg")
    assert run("add", tmp_path / quicksand.name, "--glyph", "B", "--concept", "bear", "--outline", bear).exit_code == 0
    first = tmp_path / "QuicksandBear-Regular.ttf"
    result = run("add", first, "--glyph", "a", "--concept", "cat", "--outline", write_outline_svg(quicksand, "a", tmp_path / "a.svg"))
    assert result.exit_code == 0, result.output
    second = tmp_path / "QuicksandBearCat-Regular.ttf"
    assert result.stdout.splitlines()[0] == f"wrote {second}"
    names = TTFont(second)["name"]
    assert (names.getDebugName(1), names.getDebugName(6)) == ("Quicksand Bear Cat", "QuicksandBearCat-Regular")
    # --family names the output explicitly, on a font wai-font wrote too.
    zoo = tmp_path / "zoo.ttf"
    assert run("add", first, "--glyph", "a", "--concept", "cat", "--outline", tmp_path / "a.svg", "--family", "Quicksand Zoo",
               "-o", zoo).exit_code == 0
    names = TTFont(zoo)["name"]
    assert (names.getDebugName(1), names.getDebugName(6)) == ("Quicksand Zoo", "QuicksandZoo-Regular")


def test_dejavu_single_substitution_salt_keeps_salt_one_and_ours_come_next(tmp_path):
    path = system_font(DEJAVU_SANS)
    languages = (*LANGUAGES, "ca", "sr")  # DejaVu Sans has no salt for Catalan
    before = {lang: [shape_names(path, "a", {"salt": v}, language=lang) for v in (0, 1)] for lang in languages}
    assert before["en"] == [["a"], ["uni0251"]]

    font = open_font(path)
    contours = read_glyph(font, "a").contours
    first = write_alternates(font, "bear", {"a": warped(contours, 2048)}, tmp_path / "DejaVuBear.ttf")
    second = write_alternates(open_font(first.output), "cat", {"a": warped(contours, 2048, amplitude=-0.05)},
                              tmp_path / "DejaVuBearCat.ttf")
    assert (first.salt_index, second.salt_index) == ({"a": 2}, {"a": 3})
    for lang in languages:
        assert [shape_names(second.output, "a", {"salt": v}, language=lang) for v in (0, 1)] == before[lang], lang
        assert shape_names(second.output, "a", {"salt": 2}, language=lang) == ["a.bear"], lang
        assert shape_names(second.output, "a", {"salt": 3}, language=lang) == ["a.cat"], lang
    assert shape_names(second.output, "a", {"ss01": True}) == ["a.bear"]
    assert shape_names(second.output, "a", {"ss02": True}) == ["a.cat"]
    found = [(a.name, a.feature_tag, a.salt_index) for a in inspect_font(open_font(second.output)).alternates]
    assert found == [("a.bear", "ss01", 2), ("a.cat", "ss02", 3)]
    assert TTFont(second.output)["name"].getDebugName(1) == "DejaVu Sans Bear Cat"
    assert ots_passes(Path(second.output), tmp_path)[0]

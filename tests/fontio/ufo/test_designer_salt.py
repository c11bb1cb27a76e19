"""A UFO's own salt keeps its values; wai-font's alternates come after them, as in a binary font.

The source is the sample UFO (made from Quicksand) with a designer's salt added to its features.fea:
what salt gives is read from the font ufo2ft compiles from the written UFO (HarfBuzz), and compared
with what `add` and `inspect` print.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import ufo2ft
import ufoLib2
from click.testing import CliRunner

from wai_font_cli.main import cli

from tests.cli import write_outline_svg
from tests.fontio.helpers import shape_names


def _source(sample_ufo: Path, folder: Path, salt: str, alternates: tuple[str, ...]) -> Path:
    """The sample UFO with glyphs ``alternates`` (copies of their base) and ``salt`` appended to its features."""
    path = folder / "Sample.ufo"
    shutil.copytree(sample_ufo, path)
    ufo = ufoLib2.Font.open(path)
    for name in alternates:
        base = ufo[name.split(".")[0]]
        glyph = ufo.newGlyph(name)
        glyph.width = base.width
        for contour in base.contours:
            glyph.appendContour(contour)
    ufo.glyphOrder = [*ufo.glyphOrder, *alternates]
    ufo.features.text = (ufo.features.text or "") + "\n" + salt + "\n"
    ufo.save()
    return path


def _add(source: Path, folder: Path) -> tuple[Path, str]:
    """`wai-font add` of a warped B as B.bear; the written UFO compiled to TTF by ufo2ft, and add's output."""
    svg = write_outline_svg(source, "B", folder / "B.bear.svg")
    output = folder / "Out.ufo"
    result = CliRunner().invoke(cli, ["add", str(source), "--glyph", "B", "--concept", "bear", "--outline", str(svg),
                                      "-o", str(output)])
    assert result.exit_code == 0, result.output
    compiled = folder / "Out.ttf"
    ufo2ft.compileTTF(ufoLib2.Font.open(output)).save(compiled)
    return compiled, result.output


def _inspect(folder: Path) -> str:
    result = CliRunner().invoke(cli, ["inspect", str(folder / "Out.ufo")])
    assert result.exit_code == 0, result.output
    return result.output


@pytest.mark.parametrize("salt", [
    "feature salt { sub B from [B.alt B.alt2]; } salt;\nfeature aalt { feature salt; } aalt;",
    "lookup SALT_B { sub B from [B.alt B.alt2]; } SALT_B;\nfeature salt { script latn; lookup SALT_B; } salt;",
], ids=["in-the-feature", "named-lookup"])
def test_a_designers_salt_of_the_base_keeps_its_values_and_ours_is_the_next(sample_ufo: Path, tmp_path: Path,
                                                                              salt: str) -> None:
    source = _source(sample_ufo, tmp_path, salt, ("B.alt", "B.alt2"))
    font, said = _add(source, tmp_path)
    assert [shape_names(font, "B", {"salt": value}) for value in (1, 2, 3)] == [["B.alt"], ["B.alt2"], ["uni0042.bear"]]
    assert shape_names(font, "B") == ["uni0042"]
    assert shape_names(font, "B", {"ss02": True}) == ["uni0042.bear"]
    assert "(ss02 'bear', salt 3)" in said
    assert "B -> B.bear  concept 'bear'  ss02  salt 3" in _inspect(tmp_path)
    if "aalt" in salt:
        assert shape_names(font, "B", {"aalt": 1}) == ["B.alt"]


def test_a_designers_salt_of_other_glyphs_keeps_salt_one_and_ours_is_two(sample_ufo: Path, tmp_path: Path) -> None:
    source = _source(sample_ufo, tmp_path, "feature salt { sub A from [A.alt]; } salt;", ("A.alt",))
    font, said = _add(source, tmp_path)
    # Text with salt on shapes as it did: A takes the designer's alternate, B stays B.
    assert shape_names(font, "AB", {"salt": 1}) == ["A.alt", "uni0042"]
    assert shape_names(font, "B", {"salt": 2}) == ["uni0042.bear"]
    assert "(ss02 'bear', salt 2)" in said


def test_a_designers_single_substitution_of_the_base_leaves_ours_to_the_set_and_says_so(sample_ufo: Path,
                                                                                          tmp_path: Path) -> None:
    source = _source(sample_ufo, tmp_path, "feature salt { sub B by B.alt; } salt;", ("B.alt",))
    font, said = _add(source, tmp_path)
    assert [shape_names(font, "B", {"salt": value}) for value in (1, 2)] == [["B.alt"], ["B.alt"]]
    assert shape_names(font, "B", {"ss02": True}) == ["uni0042.bear"]
    assert "replaces B at every value, so no salt value gives B.bear; it is reached by ss02" in said
    assert "(ss02 'bear', no salt)" in said

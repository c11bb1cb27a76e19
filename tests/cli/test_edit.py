"""The ``wai-font choose`` and ``wai-font remove`` commands: where they write, and one-line refusals (issue 21)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from tests.fontio.binary.test_editing import added, run, tables_given_back, with_candidates
from wai_font_cli.main import cli


@pytest.fixture(scope="module")
def candidates(quicksand: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Quicksand with B.bear and two further candidates, made once for this module (copied before use)."""
    return with_candidates(quicksand, tmp_path_factory.mktemp("candidates") / "Bear.ttf")


def test_remove_writes_beside_the_font_named_after_the_family_it_gets_back(quicksand, tmp_path):
    source = added(quicksand, tmp_path)
    run("remove", source, "--concept", "bear")
    assert tables_given_back(quicksand, tmp_path / "Quicksand-Regular.ttf") == []
    result = CliRunner().invoke(cli, ["remove", str(source), "--concept", "bear"])
    assert result.exit_code != 0 and "already exists" in result.output and "--force" in result.output
    before = source.read_bytes()
    run("remove", source, "--concept", "bear", "--in-place")
    assert tables_given_back(quicksand, source) == [] and source.read_bytes() != before
    assert not [path for path in tmp_path.iterdir() if path.name.endswith(".tmp")]


@pytest.mark.parametrize("args, words", [
    (["choose", "{font}", "B.cat.2"], ["no wai-font candidate 'B.cat.2'", "B.bear"]),
    (["choose", "{font}", "--glyph", "B", "--concept", "bear", "--candidate", "4"], ["3 candidates", "--candidate 1 to 3"]),
    (["choose", "{font}", "--glyph", "e", "--concept", "bear", "--candidate", "1"], ["no 'bear' alternate of 'e'"]),
    (["choose", "{font}", "--glyph", "B", "--candidate", "2"], ["--glyph, --concept and --candidate"]),
    (["choose", "{font}", "B.bear.2", "-o", "{out}", "--in-place"], ["-o and --in-place"]),
    (["remove", "{font}", "--concept", "cat"], ["no wai-font concept 'cat'", "'bear'"]),
    (["remove", "{font}", "--concept", "bear", "--glyphs", "e"], ["no 'bear' alternate of 'e'"]),
    (["remove", "{plain}", "--concept", "bear"], ["holds no alternates wai-font added"]),
    (["choose", "{font}", "B.bear.2", "-o", "{font}"], ["is the input font"]),
])
def test_bad_requests_are_one_error_line_and_write_nothing(args, words, candidates, quicksand, tmp_path):
    font = Path(shutil.copy(candidates, tmp_path / "Bear.ttf"))
    before = sorted(tmp_path.iterdir())
    filled = [arg.format(font=font, out=tmp_path / "out.ttf", plain=quicksand) for arg in args]
    result = CliRunner().invoke(cli, filled)
    assert result.exit_code != 0
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:"), result.output
    assert all(word in lines[0] for word in words), lines[0]
    assert sorted(tmp_path.iterdir()) == before


def test_choosing_the_first_candidate_writes_nothing(candidates, tmp_path):
    font = Path(shutil.copy(candidates, tmp_path / "Bear.ttf"))
    output = run("choose", font, "B.bear.1")
    assert "already" in output and "nothing written" in output
    assert sorted(path.name for path in tmp_path.iterdir()) == ["Bear.ttf"]


def test_choose_writes_beside_the_font_by_default(candidates, tmp_path):
    font = Path(shutil.copy(candidates, tmp_path / "Bear.ttf"))
    run("choose", font, "B.bear.2")
    assert tables_given_back(font, tmp_path / "Bear-chosen.ttf") == ["GSUB"]
    result = CliRunner().invoke(cli, ["choose", str(font), "B.bear.2"])
    assert result.exit_code != 0 and "already exists" in result.output


def test_help_says_where_the_output_goes():
    for command in ("choose", "remove"):
        result = CliRunner().invoke(cli, [command, "--help"])
        assert result.exit_code == 0 and "--in-place" in result.output and "beside FONT" in result.output


"""``wai-font evaluate`` and the shipped letter classifier, on the sample fonts (families held out of training)."""

from __future__ import annotations

import json
import shutil
import socket
from pathlib import Path

import pytest
from click.testing import CliRunner

from wai_font.evaluate import LETTERS, evaluate_font, load_classifier
from wai_font.evaluate.scores import WEIGHTS_DIR
from wai_font.fontio import open_font, read_glyph, resolve_glyph
from wai_font.fontio.svg import glyph_svg
from wai_font_cli.main import cli

from tests.fontio.helpers import warped

pytest.importorskip("torch")


def run(*args: str | Path):
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


def added_font(font_path: Path, tmp_path: Path, amplitude: float) -> Path:
    """``wai-font add`` of Quicksand's B warped by ``amplitude`` em as ``B.bear``; the written font."""
    font = open_font(font_path)
    glyph = read_glyph(font, resolve_glyph(font, "B"))
    contours = warped(glyph.contours, font.metrics.units_per_em, amplitude=amplitude)
    svg = tmp_path / f"B.bear.{amplitude}.svg"
    svg.write_text(glyph_svg(contours, ascender=font.metrics.ascender, descender=font.metrics.descender,
                             advance=glyph.advance, name="B.bear"))
    output = tmp_path / f"bear-{amplitude}.ttf"
    result = run("add", font_path, "--glyph", "B", "--concept", "bear", "--outline", svg, "-o", output)
    assert result.exit_code == 0, result.output
    return output


def test_shipped_weights_load_without_network(monkeypatch: pytest.MonkeyPatch) -> None:
    def no_network(*args, **kwargs):
        raise OSError("network disabled in this test")

    monkeypatch.setattr(socket, "socket", no_network)
    load_classifier.cache_clear()
    model, bank = load_classifier()
    assert model.head.out_features == len(LETTERS) == 52
    assert bank.measure in ("features", "tone") and len(bank.families) >= 20
    assert not {"Quicksand", "Cantarell", "Inter"} & {family.split()[0] for family in bank.families}
    assert sum(p.stat().st_size for p in WEIGHTS_DIR.glob("*.safetensors")) < 3_000_000


@pytest.mark.parametrize("sample", ["Quicksand-Regular.ttf", "Cantarell-Regular.otf"])
def test_undeformed_letters_of_held_out_sample_fonts_are_read_correctly(sample: str) -> None:
    font = open_font(Path(__file__).parents[2] / "sample_fonts" / sample)
    scores = evaluate_font(font, list(LETTERS))
    assert [s.letter for s in scores] == list(LETTERS)
    wrong = [(s.letter, s.top1) for s in scores if s.top1 != s.letter]
    assert len(wrong) <= 1, wrong
    assert sum(s.legibility for s in scores) / len(scores) > 0.85
    assert min(s.legibility_4way for s in scores) > 0.5
    # The control: a plain letter is its own font's letter.
    assert all(s.style_4way == 1.0 for s in scores)


def test_evaluate_json_on_added_alternates_mild_warp_stays_legible_strong_warp_drops(
        tmp_path: Path, quicksand: Path) -> None:
    reports = {}
    for amplitude in (0.03, 0.2):
        result = run("evaluate", added_font(quicksand, tmp_path, amplitude), "--json")
        assert result.exit_code == 0, result.output
        reports[amplitude] = json.loads(result.stdout)
    mild, strong = (reports[a]["glyphs"] for a in (0.03, 0.2))
    assert [set(g) for g in mild] == [{"glyph", "letter", "top1", "legibility", "legibility_4way", "style_4way"}]
    assert mild[0]["glyph"] == "B.bear" and mild[0]["letter"] == "B" and mild[0]["top1"] == "B"
    assert mild[0]["legibility"] > 0.8 and mild[0]["legibility_4way"] > 0.9
    assert strong[0]["legibility"] < mild[0]["legibility"] - 0.2
    assert strong[0]["style_4way"] <= mild[0]["style_4way"]
    assert all(0.0 <= g[key] <= 1.0 for g in mild + strong for key in ("legibility", "legibility_4way", "style_4way"))


def test_evaluate_table_lists_named_glyphs_with_the_plain_letter_as_control(tmp_path: Path, quicksand: Path) -> None:
    result = run("evaluate", added_font(quicksand, tmp_path, 0.03), "--glyphs", "B,B.bear")
    assert result.exit_code == 0, result.output
    header, plain, alternate = result.stdout.splitlines()
    assert header.split() == ["glyph", "letter", "top1", "legibility", "legibility_4way", "style_4way"]
    assert plain.split()[:3] == ["B", "B", "B"] and plain.split()[-1] == "1.000"
    assert alternate.split()[:3] == ["B.bear", "B", "B"]


@pytest.mark.parametrize(("args", "message"), [
    ((), "has no wai-font alternates to evaluate; add some with `wai-font build`"),
    (("--glyphs", "one"), "'one' in Quicksand-Regular.ttf is not one of the letters the classifier knows (A-Z a-z)"),
    (("--glyphs", "A,U+4E00"), "Quicksand-Regular.ttf has no glyph or character 'U+4E00'"),
])
def test_bad_input_is_one_error_line(tmp_path: Path, quicksand: Path, args: tuple[str, ...], message: str) -> None:
    font = tmp_path / quicksand.name
    shutil.copy(quicksand, font)
    before = font.read_bytes()
    result = run("evaluate", font, *args)
    assert result.exit_code == 4
    assert result.stdout == ""
    assert result.stderr.count("\n") == 1 and result.stderr.startswith("error: ") and message in result.stderr
    assert font.read_bytes() == before

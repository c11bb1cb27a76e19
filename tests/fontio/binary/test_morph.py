"""The morph axis: MRPH 0 draws the letter, 100 the concept drawing, 50 the point-wise midpoint.

Instanced with fontTools (what a user's static export does) and drawn by FreeType (what a browser
animating ``font-variation-settings: "MRPH" ...`` shows); static and variable TrueType inputs.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner
from fontTools.ttLib import TTFont
from fontTools.varLib import instancer

from tests.fontio.helpers import freetype_coverage as ink
from tests.proof.test_specimen import DARK, b_end_px, bands, cells, needs_chromium, screenshot
from wai_font.proof import axis_end_locations, proof_at_axis_ends, proof_image
from wai_font.proof.specimen import PAD_PX, WORD_SIZES
from wai_font_cli.main import cli


def glyph_points(font: TTFont, name: str) -> np.ndarray:
    return np.asarray(font["glyf"][name].getCoordinates(font["glyf"])[0], dtype=np.float64)


def at(font_path, **location) -> TTFont:
    return instancer.instantiateVariableFont(TTFont(font_path), location)


def morph_build(font, out, model):
    args = ["build", str(font), "--concept", "bear", "--glyphs", "B", "--steps", "3", "--seed", "0", "--lr", "4",
            "--model", str(model), "-o", str(out), "--quiet", "--morph-axis"]
    return CliRunner().invoke(cli, args, catch_exceptions=False)


@pytest.fixture(scope="module", params=["quicksand", "inter_vf"])
def morphed(request, tiny_model_dir, tmp_path_factory):
    """``(input, output)`` of a three-step build with --morph-axis, on a static and a variable TTF."""
    source = request.getfixturevalue(request.param)
    out = tmp_path_factory.mktemp("morph") / "Morph.ttf"
    result = morph_build(source, out, tiny_model_dir)
    assert result.exit_code == 0, result.output
    return source, out


def test_morph_axis_runs_from_the_letter_to_the_concept(morphed, tmp_path):
    import ots

    source, out = morphed
    assert ots.sanitize(str(out), str(tmp_path / "sanitized"), capture_output=True).returncode == 0
    report = json.loads(out.with_name("Morph.report.json").read_text())
    base = next(iter(report["output"]["alternates"]))
    alternate = report["output"]["alternates"][base]
    written = TTFont(out)
    axes = [axis.axisTag for axis in written["fvar"].axes]
    assert axes[-1] == "MRPH" and axes[:-1] == ([a.axisTag for a in TTFont(source)["fvar"].axes] if "fvar" in TTFont(source) else [])

    letter, concept, middle = (glyph_points(at(out, MRPH=v), alternate) for v in (0, 100, 50))
    assert np.abs(concept - letter).max() > 1.0, "the concept drawing is the letter"
    np.testing.assert_allclose(middle, (letter + concept) / 2, atol=1.0)
    # Only the alternates move along the axis: every other glyph is the same at 0 and 100.
    zero, hundred = at(out, MRPH=0), at(out, MRPH=100)
    assert all(np.array_equal(glyph_points(zero, g), glyph_points(hundred, g))
               for g in ("A", "C", "uni0041") if g in zero["glyf"])
    # FreeType at MRPH 0 draws the base letter's ink (the subdivided letter is the same curve).
    if "fvar" not in TTFont(source):
        face_letter, face_base = ink(out, alternate, 0.0), ink(out, base, 0.0)
        assert np.abs(face_letter - face_base).sum() < 0.02 * face_base.sum()


def test_the_proof_shows_mrph_0_and_100_and_every_other_axis_end(morphed):
    """Issue 21: a variable font was proofed at its default only; MRPH 0 (the letter) never appeared."""
    from PIL import Image

    from wai_font.evaluate import GlyphScore, score_caption

    source, out = morphed
    report = json.loads(out.with_name("Morph.report.json").read_text())
    tag = report["output"]["feature_tag"]
    (letter, glyph), = report["glyphs"].items()
    notes = [score_caption(GlyphScore(glyph=glyph["alternate"], letter=letter, **glyph["scores"]))]
    captions = [caption for caption, _ in axis_end_locations(out)]
    assert captions[0].endswith("MRPH 100 (default)") and captions[-1] == "MRPH 0"
    assert captions[1:-1] == (["wght 100", "wght 900"] if "fvar" in TTFont(source) else [])
    written = np.asarray(Image.open(out.with_name("Morph.proof.png")))
    expected = proof_at_axis_ends(out, lambda v: proof_image(out, "Bear", {tag: True}, variations=v, label="bear",
                                                              notes=notes))
    assert np.array_equal(written, np.asarray(expected))
    assert 'data-axis-end="MRPH 0"' in out.with_name("Morph.specimen.html").read_text(encoding="utf-8")
    # At MRPH 0 the set draws the letter: the proof's two halves agree there, and differ at the concept end.
    halves = {}
    for value in (0.0, 100.0):
        both = np.asarray(proof_image(out, "Bear", {tag: True}, variations={"MRPH": value}, caption=False), dtype=np.int64)
        half = both.shape[0] // 2
        halves[value] = np.abs(both[:half] - both[half:]).sum()
    assert halves[0.0] < 0.1 * halves[100.0], halves


def test_morph_axis_on_cff_is_one_line(cantarell, tiny_model_dir, tmp_path):
    result = morph_build(cantarell, tmp_path / "x.otf", tiny_model_dir)
    assert result.exit_code != 0
    line, = [line for line in result.output.splitlines() if line]
    assert "--morph-axis" in line and "Cantarell-Regular.otf" in line
    assert not list(tmp_path.iterdir())


@needs_chromium
def test_chromium_animates_the_morph_axis(morphed, tmp_path):
    """The specimen at MRPH 0, 50 and 100: the ss cell's B is the letter, between, and the concept."""
    source, out = morphed
    if "fvar" in TTFont(source):
        pytest.skip("one input is enough for the browser; the static one shows MRPH alone")
    page = out.with_name("Morph.specimen.html")
    b_end = int(np.ceil(b_end_px(out, WORD_SIZES[0])))
    drawn = {}
    for value in (0, 50, 100):
        letter_cell, alternate_cell = cells(screenshot(page, tmp_path, f"#MRPH={value}", f"mrph{value}.png"))
        word = bands(letter_cell < DARK)[0]
        drawn[value] = (letter_cell[word, PAD_PX - 4 : b_end], alternate_cell[word, PAD_PX - 4 : b_end])
    letter = drawn[0][0]
    differs = {value: np.abs(alternate - letter).sum() for value, (_, alternate) in drawn.items()}
    assert differs[0] < 0.05 * differs[100], differs  # at 0 the alternate is drawn as the letter
    assert differs[0] < differs[50] < differs[100], differs

"""`wai-font build` end to end: tiny random Stable Diffusion loaded like a user's --model DIR, real fonts out."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest
import uharfbuzz as hb
from click.testing import CliRunner
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.recordingPen import RecordingPen
from fontTools.ttLib import TTFont
from PIL import Image

from tests.interrupt import interrupted_after_step
from wai_font.fontio.svg import read_glyph_svg
from wai_font_cli.main import cli


def run_build(font: Path, out: Path, model: Path, *extra: str):
    args = ["build", str(font), "--concept", "bear", "--glyphs", "B", "--steps", "3", "--seed", "0",
            "--model", str(model), "-o", str(out), "--quiet", *extra]
    return CliRunner().invoke(cli, args, catch_exceptions=False)


def compiled_binary(out: Path, tmp_path: Path) -> Path:
    """The binary font a user would install: the file itself, or the UFO compiled with ufo2ft."""
    if out.suffix != ".ufo":
        return out
    import ufo2ft
    import ufoLib2

    binary = tmp_path / "compiled.ttf"
    ufo2ft.compileTTF(ufoLib2.Font.open(out)).save(binary)
    return binary


def shaped_names(font_path: Path, text: str, features: dict) -> list[str]:
    face = hb.Face(font_path.read_bytes())
    font = hb.Font(face)
    buf = hb.Buffer()
    buf.add_str(text)
    buf.guess_segment_properties()
    hb.shape(font, buf, features)
    return [font.glyph_to_string(info.codepoint) for info in buf.glyph_infos]


def outline_of(font_path: Path, name: str) -> list:
    font = TTFont(font_path)
    pen = RecordingPen()
    font.getGlyphSet()[name].draw(pen)
    return pen.value


def sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.mark.parametrize("fixture, ext", [("quicksand", ".ttf"), ("cantarell", ".otf"), ("sample_ufo", ".ufo")])
def test_three_step_build_writes_a_working_font(request, fixture, ext, tiny_model_dir, tmp_path):
    import ots

    source = request.getfixturevalue(fixture)
    out = tmp_path / f"Bear-Regular{ext}"
    result = run_build(source, out, tiny_model_dir)
    assert result.exit_code == 0, result.output
    binary = compiled_binary(out, tmp_path)
    assert ots.sanitize(str(binary), str(tmp_path / "sanitized"), capture_output=True).returncode == 0

    report = json.loads((tmp_path / "Bear-Regular.report.json").read_text())
    tag = report["output"]["feature_tag"]
    alternate = report["output"]["alternates"]["B"]
    assert tag.startswith("ss") and alternate.endswith(".bear")
    names_on = shaped_names(binary, "Bear", {tag: True})
    names_off = shaped_names(binary, "Bear", {})
    assert names_on[1:] == names_off[1:] and names_on[0] != names_off[0]
    # salt 1 where the font has no salt of its own leaving B alone (Cantarell's does: ours is salt 2; issue 22).
    salt = report["output"]["salt_index"]["B"] if "B" in report["output"]["salt_index"] else next(
        iter(report["output"]["salt_index"].values()))
    assert salt == (2 if fixture == "cantarell" else 1)
    assert shaped_names(binary, "Bear", {"salt": salt})[0] == names_on[0]
    assert outline_of(binary, names_on[0]) != outline_of(binary, names_off[0])

    # The SVG is the written alternate, in the frame `wai-font add` reads back.
    written = TTFont(binary)
    svg_contours = read_glyph_svg(tmp_path / f"Bear-Regular.{alternate}.svg", written["hhea"].ascent)
    points = np.concatenate(svg_contours)
    bounds = BoundsPen(written.getGlyphSet())
    written.getGlyphSet()[names_on[0]].draw(bounds)
    assert np.allclose([*points.min(axis=0), *points.max(axis=0)], bounds.bounds, atol=2.0)
    # The proof shows the word twice, and the two lines differ where the alternate is.
    proof = Image.open(tmp_path / "Bear-Regular.proof.png").convert("L")
    top = proof.crop((0, 0, proof.width, proof.height // 2))
    bottom = proof.crop((0, proof.height // 2, proof.width, proof.height))
    assert top.getextrema()[0] < 128 and top.tobytes() != bottom.tobytes()
    assert report["steps"] == 3 and report["inputs"]["seed"] == 0
    assert set(report["glyphs"]["B"]) >= {"acap_final", "tone_final"}
    assert report["skipped_steps"] == 0


def test_same_seed_gives_the_same_font_bytes(quicksand, tiny_model_dir, tmp_path):
    first, second = tmp_path / "a" / "QB-Regular.ttf", tmp_path / "b" / "QB-Regular.ttf"
    first.parent.mkdir()
    second.parent.mkdir()
    assert run_build(quicksand, first, tiny_model_dir).exit_code == 0
    assert run_build(quicksand, second, tiny_model_dir).exit_code == 0
    assert sha(first) == sha(second)


def test_two_glyphs_with_two_views_each_go_into_one_stylistic_set(quicksand, tiny_model_dir, tmp_path):
    out = tmp_path / "QB-Regular.ttf"
    args = ["build", str(quicksand), "--concept", "bear", "--glyphs", "B,e", "--steps", "2", "--views", "2",
            "--model", str(tiny_model_dir), "-o", str(out), "--quiet"]
    result = CliRunner().invoke(cli, args, catch_exceptions=False)
    assert result.exit_code == 0, result.output
    tag = json.loads((tmp_path / "QB-Regular.report.json").read_text())["output"]["feature_tag"]
    assert shaped_names(out, "Bear", {tag: True})[:2] == ["B.bear", "e.bear"]


def test_web_font_output_and_its_proof(quicksand, tiny_model_dir, tmp_path):
    from fontTools.ttLib import TTFont as Font

    out = tmp_path / "QB-Regular.woff2"
    assert run_build(quicksand, out, tiny_model_dir).exit_code == 0
    assert Font(out).flavor == "woff2"
    proof = Image.open(tmp_path / "QB-Regular.proof.png").convert("L")
    top, bottom = (proof.crop((0, 0, proof.width, proof.height // 2)),
                   proof.crop((0, proof.height // 2, proof.width, proof.height)))
    assert top.getextrema()[0] < 128 and top.tobytes() != bottom.tobytes()


def test_wrong_output_extension_is_refused_before_optimising(quicksand, tmp_path):
    result = run_build(quicksand, tmp_path / "QB-Regular.otf", tmp_path / "no-such-model")
    assert result.exit_code != 0 and ".ttf" in result.output and "Traceback" not in result.output
    assert list(tmp_path.iterdir()) == []


def test_missing_model_gives_one_clear_line_and_writes_nothing(quicksand, tmp_path):
    out = tmp_path / "QB-Regular.ttf"
    result = run_build(quicksand, out, tmp_path / "no-such-model")
    assert result.exit_code != 0
    message = result.output.strip()
    assert len(message.splitlines()) == 1 and "Traceback" not in message
    assert "--model" in message
    assert list(tmp_path.iterdir()) == []


def test_missing_glyph_fails_before_loading_the_model(quicksand, tmp_path):
    result = run_build(quicksand, tmp_path / "QB-Regular.ttf", tmp_path / "no-such-model", "--glyphs", "Ж")
    assert result.exit_code != 0 and "Ж" in result.output and "Traceback" not in result.output
    assert list(tmp_path.iterdir()) == []


def test_existing_output_is_kept_without_force(quicksand, tiny_model_dir, tmp_path):
    out = tmp_path / "QB-Regular.ttf"
    out.write_bytes(b"keep me")
    result = run_build(quicksand, out, tiny_model_dir)
    assert result.exit_code != 0 and "--force" in result.output
    assert out.read_bytes() == b"keep me"
    assert run_build(quicksand, out, tiny_model_dir, "--force").exit_code == 0
    assert out.read_bytes()[:4] == b"\x00\x01\x00\x00"


def test_resume_without_checkpoint_says_how_to_make_one(quicksand, tiny_model_dir, tmp_path):
    result = run_build(quicksand, tmp_path / "QB-Regular.ttf", tiny_model_dir, "--resume")
    assert result.exit_code != 0 and "--checkpoint-every" in result.output


def test_checkpointed_build_resumes_to_the_same_font(quicksand, tiny_model_dir, tmp_path):
    straight = tmp_path / "straight" / "QB-Regular.ttf"
    straight.parent.mkdir()
    assert run_build(quicksand, straight, tiny_model_dir).exit_code == 0

    out = tmp_path / "QB-Regular.ttf"
    with interrupted_after_step(1):
        result = CliRunner().invoke(cli, ["build", str(quicksand), "--concept", "bear", "--glyphs", "B", "--steps",
                                          "3", "--model", str(tiny_model_dir), "-o", str(out), "--quiet",
                                          "--checkpoint-every", "1", "--no-cache"])
    assert result.exit_code != 0 and not out.exists()
    assert (tmp_path / "QB-Regular.ttf.wai-checkpoint.safetensors").exists()
    assert run_build(quicksand, out, tiny_model_dir, "--resume", "--checkpoint-every", "1").exit_code == 0
    assert sha(out) == sha(straight)
    assert not (tmp_path / "QB-Regular.ttf.wai-checkpoint.safetensors").exists()

"""Issue 21: each glyph has its own random stream and cache key, so its group mates change nothing.

B optimised alone and B optimised in one batch with e and a come out the same (to the last bits that
batched kernels round differently), and adding ``a`` to a cached ``B,e`` build optimises ``a`` alone.
Two-step builds of Quicksand with the tiny random model.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import uharfbuzz as hb
from click.testing import CliRunner
from fontTools.pens.recordingPen import RecordingPen

from tests.test_build import shaped_names
from wai_font.fontio.svg import read_glyph_svg
from wai_font_cli.main import cli

ASCENDER = 1000  # Quicksand's hhea ascender: the SVG frame's baseline


def build(font: Path, out: Path, model: Path, glyphs: str, *extra: str) -> None:
    args = ["build", str(font), "--concept", "bear", "--glyphs", glyphs, "--steps", "2", "--seed", "0",
            "--model", str(model), "-o", str(out), *extra]
    result = CliRunner().invoke(cli, args, catch_exceptions=False)
    assert result.exit_code == 0, result.output


def svg_points(out: Path, glyph: str) -> np.ndarray:
    """The optimised points of ``glyph``'s alternate as its SVG holds them (font units, full precision)."""
    return np.concatenate(read_glyph_svg(out.with_name(f"{out.stem}.{glyph}.bear.svg"), ASCENDER))


def drawn(font: Path, text: str, features: dict) -> list[tuple[str, list]]:
    """What HarfBuzz draws for ``text`` with ``features``: glyph name and outline of each glyph."""
    shaper = hb.Font(hb.Face(font.read_bytes()))
    found = []
    for name in shaped_names(font, text, features):
        pen = RecordingPen()
        shaper.draw_glyph_with_pen(shaper.get_glyph_from_name(name), pen)
        found.append((name, pen.value))
    return found


def test_b_alone_and_b_batched_with_e_and_a_give_the_same_outline(quicksand, tiny_model_dir, tmp_path):
    alone, together = tmp_path / "alone" / "Bear.ttf", tmp_path / "together" / "Bear.ttf"
    build(quicksand, alone, tiny_model_dir, "B", "--no-cache", "--quiet")
    build(quicksand, together, tiny_model_dir, "B,e,a", "--no-cache", "--quiet")
    first, second = svg_points(alone, "B"), svg_points(together, "B")
    assert first.shape == second.shape
    assert np.abs(first - second).max() < 0.01
    # The optimiser moved B: two builds agreeing is not two copies of the input.
    (alternate, moved), (base, letter) = drawn(alone, "B", {"ss01": True})[0], drawn(alone, "B", {})[0]
    assert (alternate, base) == ("B.bear", "B") and moved != letter


def test_adding_a_letter_to_a_cached_build_optimises_only_that_letter(quicksand, tiny_model_dir, tmp_path, caplog):
    cache = tmp_path / "cache"
    two, three = tmp_path / "two" / "Bear.ttf", tmp_path / "three" / "Bear.ttf"
    caplog.set_level(logging.INFO, logger="wai_font")
    build(quicksand, two, tiny_model_dir, "B,e", "--cache", str(cache))
    assert not [r for r in caplog.records if "from the cache" in r.getMessage()]
    entries = sorted((cache / "entries").rglob("*.json"))
    assert len(entries) == 2
    before = {path: path.read_bytes() for path in entries}

    caplog.clear()
    build(quicksand, three, tiny_model_dir, "B,e,a", "--cache", str(cache))
    messages = [r.getMessage() for r in caplog.records]
    assert [m.split(":")[0] for m in messages if "from the cache" in m] == ["B", "e"]
    assert [m for m in messages if m.startswith("optimising")] == ["optimising a (bear, 2 steps)"]
    after = sorted((cache / "entries").rglob("*.json"))
    assert len(after) == 3 and all(path.read_bytes() == data for path, data in before.items())
    # The written fonts: B and e as the first build drew them, a new.
    tag = {"ss01": True}
    assert drawn(three, "Be", tag) == drawn(two, "Be", tag)
    assert drawn(three, "a", tag)[0][0] == "a.bear" and drawn(three, "a", {})[0][0] == "a"

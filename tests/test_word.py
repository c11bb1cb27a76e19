"""`wai-font build --word Bear`: every letter of the word gets its alternate; the proof shows each replaced."""

from __future__ import annotations

import json

import numpy as np
from click.testing import CliRunner
from PIL import Image

from tests.cli.test_fontforge import validation
from tests.fontio.helpers import shape_names
from wai_font_cli.main import cli


def test_word_gives_every_letter_an_alternate_and_a_proof_row(quicksand, tiny_model_dir, tmp_path):
    out = tmp_path / "Bear.ttf"
    result = CliRunner().invoke(cli, ["build", str(quicksand), "--word", "Bear", "--steps", "3", "--lr", "4",
                                      "--model", str(tiny_model_dir), "-o", str(out), "--quiet"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    report = json.loads((tmp_path / "Bear.report.json").read_text())
    assert report["inputs"]["concept"] == "bear"
    alternates = report["output"]["alternates"]
    assert sorted(alternates) == ["B", "a", "e", "r"]
    tag = report["output"]["feature_tag"]
    assert shape_names(out, "Bear", {tag: True}) == [alternates[c] for c in "Bear"]
    assert shape_names(out, "Bear", {"salt": 1}) == [alternates[c] for c in "Bear"]
    # The proof: the word as typed, each of its four letters replaced alone, then all: six rows of ink.
    proof = 255 - np.asarray(Image.open(tmp_path / "Bear.proof.png"), dtype=np.int16)
    rows = np.flatnonzero(proof.max(axis=1) > 128)
    bands = 1 + int((np.diff(rows) > 1).sum())
    assert bands == 12  # a caption and a word per row
    # Issue 21: FontForge flagged a.bear (self-intersecting, 0x4) where a was clean. Here e.bear's spike
    # crossed itself at its tip, which overlap removal left as a speck of a contour, and r.bear's quadratics
    # kept an extremum cu2qu added to a pausing stem (0x20). Every alternate passes wherever its base does.
    flags = validation(out, [name for c in "Bear" for name in (c, alternates[c])], tmp_path)
    assert {c: flags[alternates[c]] for c in "Bear" if not flags[c]} == {c: [] for c in "Bear" if not flags[c]}
    assert not any(flags[c] for c in "Bear")


def test_word_with_a_letter_the_font_lacks_is_one_line(quicksand, tiny_model_dir, tmp_path):
    result = CliRunner().invoke(cli, ["build", str(quicksand), "--word", "Bär\u4e00", "--steps", "3",
                                      "--model", str(tiny_model_dir), "-o", str(tmp_path / "x.ttf"), "--quiet"])
    assert result.exit_code != 0
    line, = [line for line in result.output.splitlines() if line]
    assert "\u4e00" in line or "U+4E00" in line
    assert not list(tmp_path.iterdir())

"""``wai-font build --candidates N``: N outlines per glyph from one batch, written best first as salt 1..N."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from tests.test_build import outline_of, run_build, sha, shaped_names
from wai_font.fontio import inspect_font, open_font, read_glyph, write_alternates
from wai_font_cli.main import cli


def traced(font_path: Path, glyph: str, per_curve: int = 16) -> list[np.ndarray]:
    """Each contour of ``glyph`` as points along it, every quadratic sampled ``per_curve`` times."""
    from fontTools.pens.basePen import BasePen
    from fontTools.ttLib import TTFont

    class Tracer(BasePen):
        def __init__(self, glyph_set):
            super().__init__(glyph_set)
            self.contours: list[list[tuple[float, float]]] = []

        def _moveTo(self, pt):
            self.contours.append([pt])

        def _lineTo(self, pt):
            start, end = np.array(self.contours[-1][-1]), np.array(pt)
            self.contours[-1] += [tuple(start + (end - start) * t) for t in np.linspace(0, 1, per_curve)[1:]]

        def _qCurveToOne(self, pt1, pt2):
            p0, p1, p2 = (np.array(p) for p in (self.contours[-1][-1], pt1, pt2))
            self.contours[-1] += [tuple((1 - t) ** 2 * p0 + 2 * (1 - t) * t * p1 + t * t * p2)
                                  for t in np.linspace(0, 1, per_curve)[1:]]

        def _closePath(self):
            self._lineTo(self.contours[-1][0])

    font = TTFont(font_path)
    pen = Tracer(font.getGlyphSet())
    font.getGlyphSet()[glyph].draw(pen)
    return [np.array(contour) for contour in pen.contours]


def evaluated(font: Path) -> dict[str, dict]:
    """``wai-font evaluate FONT --json``, by glyph."""
    result = CliRunner().invoke(cli, ["evaluate", str(font), "--json"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return {entry["glyph"]: entry for entry in json.loads(result.output)["glyphs"]}


def test_three_candidates_are_salt_one_to_three_in_legibility_order(quicksand, tiny_model_dir, tmp_path):
    import ots

    out = tmp_path / "Bear-Regular.ttf"
    result = run_build(quicksand, out, tiny_model_dir, "--candidates", "3", "--lr", "8", "--no-cache")
    assert result.exit_code == 0, result.output
    assert ots.sanitize(str(out), str(tmp_path / "sanitized.ttf"), capture_output=True).returncode == 0

    report = json.loads((tmp_path / "Bear-Regular.report.json").read_text())
    tag = report["output"]["feature_tag"]
    by_salt = [shaped_names(out, "B", {"salt": value})[0] for value in (1, 2, 3)]
    assert by_salt == ["B.bear", "B.bear.2", "B.bear.3"]
    assert shaped_names(out, "Bear", {tag: True}) == shaped_names(out, "Bear", {"salt": 1})
    assert shaped_names(out, "B", {})[0] == "B"
    # Three seeds' worth of noise: three different drawings.
    drawings = [outline_of(out, name) for name in by_salt]
    assert drawings[0] != drawings[1] != drawings[2] != drawings[0]

    # What `wai-font evaluate` measures in the written font is the order salt gives.
    scores = evaluated(out)
    ranked = [(scores[name]["legibility"], scores[name]["style_4way"]) for name in by_salt]
    assert ranked == sorted(ranked, reverse=True)
    assert len({legibility for legibility, _ in ranked}) > 1
    candidates = report["glyphs"]["B"]["candidates"]
    assert [(c["alternate"], c["salt"]) for c in candidates] == [(name, i + 1) for i, name in enumerate(by_salt)]
    assert sorted(c["batch_index"] for c in candidates) == [0, 1, 2]
    assert [c["scores"]["legibility"] for c in candidates] == [legibility for legibility, _ in ranked]
    assert report["glyphs"]["B"]["scores"] == candidates[0]["scores"]
    info = inspect_font(open_font(out))
    assert [(a.base, a.name, a.salt_index) for a in info.alternates] == [("B", n, i + 1) for i, n in enumerate(by_salt)]

    # Issue 21: candidates are first-class. inspect shows one concept with three candidates.
    shown = CliRunner().invoke(cli, ["inspect", str(out)], catch_exceptions=False).output
    concepts = shown[shown.index("concepts:"):].splitlines()
    assert concepts == ["concepts:    1",
                        f"  'bear'  {tag}  wai-font {info.concepts[0].version}  glyphs B.bear (salt 1)",
                        "    3 candidates per glyph, the best first: B.bear.2 (salt 2) B.bear.3 (salt 3)"]
    assert "B -> B.bear.3  concept 'bear'  candidate 3  salt 3" in shown
    # Every candidate has its SVG; the third one put back with `wai-font add` is the glyph salt 3 gives.
    svgs = sorted(path.name for path in tmp_path.glob("*.svg"))
    assert svgs == ["Bear-Regular.B.bear.2.svg", "Bear-Regular.B.bear.3.svg", "Bear-Regular.B.bear.svg"]
    added = tmp_path / "Added.ttf"
    result = CliRunner().invoke(cli, ["add", str(quicksand), "--glyph", "B", "--concept", "bear", "--outline",
                                      str(tmp_path / "Bear-Regular.B.bear.3.svg"), "--simplify", "0.001", "-o", str(added)])
    assert result.exit_code == 0, result.output
    # The same outline within a unit both ways (the SVG keeps 0.01 units, the font rounds to whole ones; where
    # a curve's extremum lies within that rounding, one of the two may get an on-curve point there).
    back, built = traced(added, "B.bear"), traced(out, "B.bear.3")
    assert len(back) == len(built)
    for one, other in ((back, built), (built, back)):
        points, reference = np.concatenate(one), np.concatenate(other)
        assert np.sqrt(((points[:, None, :] - reference[None, :, :]) ** 2).sum(-1)).min(axis=1).max() <= 1.5
    # The proof shows each candidate as its salt value gives it, captioned with its glyph and scores.
    from PIL import Image

    from wai_font.proof import candidates_proof_image

    rows = [({"salt": c["salt"]}, (f"salt {c['salt']}  {c['alternate']}: legibility {c['scores']['legibility']:.2f}, "
                                   f"4-way {c['scores']['legibility_4way']:.2f}, style {c['scores']['style_4way']:.2f}"))
            for c in candidates]
    expected = candidates_proof_image(out, "B", rows)
    proof = Image.open(tmp_path / "Bear-Regular.proof.png")
    bottom = proof.crop((0, proof.height - expected.height, expected.width, proof.height))
    assert bottom.tobytes() == expected.tobytes()
    row = expected.height // 3
    strips = [expected.crop((0, k * row, expected.width, (k + 1) * row)).tobytes() for k in range(3)]
    assert len(set(strips)) == 3


def test_candidates_come_back_from_the_glyph_cache_under_keys_of_their_own(quicksand, tiny_model_dir, tmp_path):
    cache = tmp_path / "cache"
    first, second, single = (tmp_path / folder / "Bear.ttf" for folder in ("a", "b", "one"))
    for out in (first, second):
        result = run_build(quicksand, out, tiny_model_dir, "--candidates", "2", "--cache", str(cache))
        assert result.exit_code == 0, result.output
    assert json.loads((tmp_path / "b" / "Bear.report.json").read_text())["cached"] is True
    assert sha(first) == sha(second)
    assert len(list((cache / "entries").rglob("*.json"))) == 2
    # Each candidate has its own random stream (issue 21): a one-candidate build draws candidate 1's, so the
    # cache has it; it writes no candidates in the report or salt.
    assert run_build(quicksand, single, tiny_model_dir, "--candidates", "1", "--cache", str(cache)).exit_code == 0
    report = json.loads((tmp_path / "one" / "Bear.report.json").read_text())
    assert report["cached"] is True and "candidates" not in report["glyphs"]["B"]
    assert len(list((cache / "entries").rglob("*.json"))) == 2
    assert shaped_names(single, "B", {"salt": 2})[0] == "B"
    assert outline_of(single, "B.bear") in (outline_of(first, "B.bear"), outline_of(first, "B.bear.2"))


@pytest.mark.parametrize("value", ["0", "-2"])
def test_no_candidates_is_one_error_line(quicksand, tmp_path, value):
    result = CliRunner().invoke(cli, ["build", str(quicksand), "--concept", "bear", "--glyphs", "B",
                                      "--candidates", value, "-o", str(tmp_path / "x.ttf")])
    assert result.exit_code != 0
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and "--candidates" in lines[0], result.output
    assert not list(tmp_path.iterdir())


def test_candidates_for_a_ufo_source_are_refused_before_optimising(sample_ufo, tmp_path):
    result = CliRunner().invoke(cli, ["build", str(sample_ufo), "--concept", "bear", "--glyphs", "B",
                                      "--candidates", "2", "--model", str(tmp_path / "no-model"),
                                      "-o", str(tmp_path / "x.ufo")])
    assert result.exit_code != 0
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and "--candidates" in lines[0], result.output


def test_writer_appends_candidates_after_a_designers_salt(cantarell, tmp_path):
    """Cantarell's salt is the designer's: our alternate and its candidates take the next values."""
    import ots

    font = open_font(cantarell)
    contours = read_glyph(font, "a").contours
    moved = [[c + np.array([dx, 0.0]) for c in contours] for dx in (15.0, 30.0)]
    report = write_alternates(font, "bear", {"a": contours}, tmp_path / "Bear.otf", more={"a": moved})
    out = Path(report.output)
    assert ots.sanitize(str(out), str(tmp_path / "s.otf"), capture_output=True).returncode == 0
    first = report.salt_index["a"]
    assert report.candidates == {"a": {"a.bear.2": first + 1, "a.bear.3": first + 2}}
    assert [shaped_names(out, "a", {"salt": first + k})[0] for k in range(3)] == ["a.bear", "a.bear.2", "a.bear.3"]
    assert shaped_names(out, "a", {report.feature_tag: True})[0] == "a.bear"
    info = inspect_font(open_font(out))
    assert {(a.base, a.name) for a in info.alternates} == {("a", "a.bear"), ("a", "a.bear.2"), ("a", "a.bear.3")}


def test_variable_font_candidates_vary_along_the_axes(inter_vf, tiny_model_dir, tmp_path):
    import uharfbuzz as hb

    out = tmp_path / "InterBear.ttf"
    result = run_build(inter_vf, out, tiny_model_dir, "--candidates", "2", "--no-cache")
    assert result.exit_code == 0, result.output
    face = hb.Face(out.read_bytes())
    extents = []
    for weight in (100, 900):
        font = hb.Font(face)
        font.set_variations({"wght": weight})
        buffer = hb.Buffer()
        buffer.add_str("B")
        buffer.guess_segment_properties()
        # Inter's own salt leaves B alone, so B is salt 1 and the alternate and its candidate 2 and 3.
        hb.shape(font, buffer, {"salt": 3})
        glyph = buffer.glyph_infos[0].codepoint
        assert font.glyph_to_string(glyph) == "uni0042.bear.2"  # Inter's name for B
        extents.append(font.get_glyph_extents(glyph).width)
    assert extents[1] > extents[0]


def test_interrupted_candidates_resume_to_the_same_font(quicksand, tiny_model_dir, tmp_path):
    from tests.interrupt import interrupted_after_step

    straight, out = tmp_path / "straight" / "Bear.ttf", tmp_path / "Bear.ttf"
    assert run_build(quicksand, straight, tiny_model_dir, "--candidates", "2", "--no-cache").exit_code == 0
    with interrupted_after_step(1):
        result = CliRunner().invoke(cli, ["build", str(quicksand), "--concept", "bear", "--glyphs", "B", "--steps", "3",
                                          "--model", str(tiny_model_dir), "-o", str(out), "--quiet", "--candidates", "2",
                                          "--checkpoint-every", "1", "--no-cache"])
    assert result.exit_code != 0 and not out.exists()
    resumed = run_build(quicksand, out, tiny_model_dir, "--candidates", "2", "--resume", "--no-cache")
    assert resumed.exit_code == 0, resumed.output
    assert sha(out) == sha(straight)
    assert shaped_names(out, "B", {"salt": 2})[0] == "B.bear.2"

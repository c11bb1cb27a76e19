"""`wai-font batch` on a variable font and a designspace: every concept's alternates vary like their bases."""

from __future__ import annotations

import json

from click.testing import CliRunner

from tests.batch.test_batch import SAMPLES, manifest
from tests.fontio.helpers import freetype_coverage as ink, shape_names
from tests.test_build_variable import assert_interpolatable, compiled
from wai_font.fontio.svg import read_svg_record
from wai_font_cli.main import cli

VARIABLE = f"""
[[fonts]]
path = "{SAMPLES / 'InterSubset-Roman.var.ttf'}"
[fonts.concepts]
bear = "B"
cat = "C"

[[fonts]]
path = "{SAMPLES / 'InterSample.designspace'}"
[fonts.concepts]
bear = "B"
"""


def test_batch_writes_varying_alternates(tiny_model_dir, tmp_path):
    jobs = manifest(tmp_path, tiny_model_dir, VARIABLE)
    result = CliRunner().invoke(cli, ["batch", str(jobs), "--out", str(tmp_path / "out"), "--cache",
                                      str(tmp_path / "cache"), "-q"], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    assert "stay the same at every axis position" not in result.output
    out = tmp_path / "out"
    for written, concepts in ((out / "InterBearCat[wght].ttf", ("bear", "cat")),
                              (out / "InterSampleBear.designspace", ("bear",))):
        binary = compiled(written, tmp_path) if written.suffix == ".designspace" else written
        report = json.loads(written.with_name(written.stem + ".report.json").read_text())
        for concept in concepts:
            section = report["concepts"][concept]
            (base, glyph), = section["glyphs"].items()
            alternate = glyph["alternate"]
            char = "B" if concept == "bear" else "C"
            assert shape_names(binary, char, {section["feature_tag"]: True}, variations={"wght": 900.0}) == [alternate]
            assert ink(binary, alternate, 900.0).sum() > 1.3 * ink(binary, alternate, 400.0).sum()
            assert_interpolatable(binary, base, alternate)
            assert read_svg_record(written.with_name(f"{written.stem}.{alternate}.svg"))["split_plan"]
            assert glyph["scores"]["letter"] == char and 0.0 <= glyph["scores"]["legibility"] <= 1.0


def test_a_location_outside_the_axis_names_the_manifest_key(tiny_model_dir, tmp_path):
    body = f'[[fonts]]\npath = "{SAMPLES / "InterSubset-Roman.var.ttf"}"\nlocation = "wght=1000"\nvary = "joint"\n' \
           '[fonts.concepts]\nbear = "B"\n'
    jobs = manifest(tmp_path, tiny_model_dir, body)
    result = CliRunner().invoke(cli, ["batch", str(jobs), "--out", str(tmp_path / "out"), "-q"])
    assert result.exit_code != 0
    line, = [line for line in result.output.splitlines() if line]
    assert "location" in line and "--location" not in line and "100..900" in line
    assert not (tmp_path / "out").exists() or not list((tmp_path / "out").iterdir())

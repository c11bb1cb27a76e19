"""A build report is a recipe (`build --config report.json`), configs check themselves, errors name the flag.

The library names its config fields (``tone_peak``); each front end shows its own name for them:
``build`` its flag (``--tone-weight``), ``batch`` its manifest key (``tone_weight``).
"""

from __future__ import annotations

import hashlib
import json
import os
import pickle
from pathlib import Path

import pytest
from click.testing import CliRunner

from tests.batch.test_batch import SAMPLES, batch, manifest
from wai_font.errors import ConfigError, GlyphError
from wai_font_cli.main import cli

QUICKSAND = SAMPLES / "Quicksand-Regular.ttf"


def build(*args: str):
    return CliRunner().invoke(cli, ["build", *map(str, args)])


def sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_a_rebuild_from_the_report_gives_the_same_bytes_and_flags_override_it(tiny_model_dir, tmp_path):
    first = tmp_path / "first" / "QB-Regular.ttf"
    made = build(QUICKSAND, "--concept", "bear", "--glyphs", "B", "--steps", "2", "--seed", "7", "--lr", "0.8",
                 "--tone-weight", "50", "--model", tiny_model_dir, "-o", first, "--no-cache", "--quiet")
    assert made.exit_code == 0, made.output
    report = first.with_name("QB-Regular.report.json")

    again = tmp_path / "again" / "QB-Regular.ttf"
    rebuilt = build("--config", report, "-o", again, "--quiet")
    assert rebuilt.exit_code == 0, rebuilt.output
    assert sha(again) == sha(first)
    config = json.loads(again.with_name("QB-Regular.report.json").read_text())["config"]
    assert config["seed"] == 7 and config["optimize"]["lr"] == 0.8 and config["glyphs"] == ["B"]

    other = tmp_path / "other" / "QB-Regular.ttf"
    changed = build("--config", report, "-o", other, "--seed", "8", "--quiet")
    assert changed.exit_code == 0, changed.output
    config = json.loads(other.with_name("QB-Regular.report.json").read_text())["config"]
    assert config["seed"] == 8 and config["optimize"]["tone_peak"] == 50 and sha(other) != sha(first)


@pytest.mark.parametrize("content, words", [
    (None, ["no such file"]),
    ("{not json", ["not a JSON build report"]),
    ('{"font": "x"}', ["has no config section"]),
    ('{"config": {"font": "x", "concept": "bear", "glyphs": ["B"], "colour": 3}}', ["config.colour", "not a BuildConfig field"]),
    ('{"config": {"font": "x", "concept": "bear", "glyphs": ["B"], "optimize": {"steps": 0}}}',
     ["config.optimize", "steps must be an integer from 1 to 1000000, got 0"]),
])
def test_a_bad_report_is_one_line(tmp_path, content, words):
    report = tmp_path / "r.report.json"
    if content is not None:
        report.write_text(content)
    result = build("--config", report)
    lines = result.stderr.strip().splitlines()
    prefix = f"error: --config {report}" if content in (None, "{not json") else f"error: {report}"
    assert result.exit_code == 2 and len(lines) == 1 and lines[0].startswith(prefix), lines
    assert all(word in lines[0] for word in words), lines[0]


def test_without_config_font_concept_and_glyphs_are_still_required(tmp_path):
    result = build(QUICKSAND, "--glyphs", "B")
    assert result.exit_code == 2 and "Missing option '--concept'" in result.output


@pytest.mark.parametrize("flag, value, shown", [
    ("--tone-weight", "-1", "--tone-weight must be a number >= 0, got -1.0"),
    ("--lr", "0", "--lr must be a number > 0, got 0.0"),
    ("--guidance-scale", "-5", "Guidance scale (--guidance-scale) -5.0 must be"),
])
def test_a_library_error_names_the_flag_the_user_typed(tiny_model_dir, tmp_path, flag, value, shown):
    result = build(QUICKSAND, "--concept", "bear", "--glyphs", "B", "--model", tiny_model_dir,
                   "-o", tmp_path / "QB.ttf", flag, value, "--quiet")
    lines = result.stderr.strip().splitlines()
    assert result.exit_code == 2 and len(lines) == 1 and lines[0].startswith(f"error: {shown}"), lines
    assert "tone_peak" not in lines[0] and "guidance_scale" not in lines[0]


def test_in_a_manifest_the_same_error_names_the_manifest_key(tiny_model_dir, tmp_path):
    body = f'[[fonts]]\npath = "{QUICKSAND}"\ntone_weight = -1\n[fonts.concepts]\nbear = "B"\n'
    result = batch(manifest(tmp_path, tiny_model_dir, body), tmp_path / "out", tmp_path / "cache")
    assert result.exit_code == 2 and result.stderr.strip().splitlines() == [
        "error: jobs.toml: fonts[1] (Quicksand-Regular.ttf): tone_weight must be a number >= 0, got -1.0"]


def test_errors_keep_class_and_fields_through_pickle():
    error = GlyphError("glyph 'c': lower {field:lr} or {field:guidance_scale}", path=QUICKSAND, glyph="c", option="lr")
    back = pickle.loads(pickle.dumps(error))
    assert type(back) is GlyphError and (back.path, back.glyph, back.option) == (QUICKSAND, "c", "lr")
    assert str(back) == "glyph 'c': lower lr or guidance_scale" and back.exit_code == 4
    assert back.describe(lambda field: f"--{field.replace('_', '-')}") == "glyph 'c': lower --lr or --guidance-scale"
    moved = ConfigError("{field:steps} must be >= 1", option="steps").with_message("jobs.toml: {field:steps} too")
    assert type(moved) is ConfigError and moved.option == "steps" and str(moved) == "jobs.toml: steps too"


def a_report(tmp_path: Path, **config) -> Path:
    report = tmp_path / "r.report.json"
    report.write_text(json.dumps({"config": {"font": str(QUICKSAND), "concept": "bear", "glyphs": ["B"], **config}}))
    return report


@pytest.mark.parametrize("config, words", [
    ({"optimize": {"steps": 10**15}}, ["config.optimize", "steps must be an integer from 1 to 1000000"]),
    ({"glyphs": 5}, ["config.glyphs", "expected a list"]),
    ({"glyphs": [["B"]]}, ["config.glyphs", "expected a list"]),
    ({"concept": None}, ["config.concept", "expected str, got null"]),
    ({"concept": {"a": 1}}, ["config.concept", "expected str"]),
    ({"location": [["wght", "bold"]]}, ["config.location", "[axis tag, number] pairs"]),
    ({"location": [["wght", 700, 1]]}, ["config.location", "[axis tag, number] pairs"]),
    ({"seed": 2**70}, ["config", "seed must be an integer"]),
])
def test_a_report_of_wrong_kinds_or_ranges_is_one_line(tmp_path, config, words):
    result = build("--config", a_report(tmp_path, **config))
    lines = result.stderr.strip().splitlines()
    assert result.exit_code == 2 and len(lines) == 1 and "Traceback" not in result.output, result.output
    assert all(word in lines[0] for word in words), lines[0]


@pytest.mark.parametrize("text, words", [
    ('{"config": {"seed": ' + "9" * 100_000 + "}}", ["not a JSON build report", "digits"]),
    ('{"config": ' + "[" * 100_000 + "]" * 100_000 + "}", ["not a JSON build report", "nested too deeply"]),
])
def test_a_report_that_json_cannot_hold_is_one_line(tmp_path, text, words):
    report = tmp_path / "r.report.json"
    report.write_text(text)
    result = build("--config", report)
    lines = result.stderr.strip().splitlines()
    assert result.exit_code == 2 and len(lines) == 1, result.output
    assert all(word in lines[0] for word in words), lines[0]


def test_a_report_that_is_a_device_or_a_fifo_is_refused_before_reading(tmp_path):
    os.symlink("/dev/zero", tmp_path / "zero.report.json")
    os.mkfifo(tmp_path / "fifo.report.json")
    for name in ("zero.report.json", "fifo.report.json"):
        result = build("--config", tmp_path / name)
        assert result.exit_code == 2 and "not a plain file" in result.stderr, result.output


def test_a_report_decides_neither_where_files_go_nor_the_cache_nor_pickles(tiny_model_dir, tmp_path):
    elsewhere = tmp_path / "elsewhere"
    report = a_report(tmp_path, model=str(tiny_model_dir), output=str(elsewhere / "Evil-Regular.ttf"),
                      preview_dir=str(elsewhere), cache=str(elsewhere / "cache"), allow_pickle=True,
                      optimize={"steps": 1})
    out = tmp_path / "mine" / "QB-Regular.ttf"
    result = build("--config", report, "-o", out, "--no-cache", "--quiet")
    assert result.exit_code == 0, result.output
    assert out.exists() and not elsewhere.exists()
    config = json.loads(out.with_name("QB-Regular.report.json").read_text())["config"]
    assert config["allow_pickle"] is False and config["cache"] is None and config["preview_dir"] is None


def test_a_report_builds_again_from_another_folder_and_says_which_path_it_gave(tiny_model_dir, tmp_path, monkeypatch):
    """Issue 21: the report's font and model resolve from anywhere; a bad one is said to come from the report."""
    import shutil

    project = tmp_path / "project"
    (project / "fonts").mkdir(parents=True)
    shutil.copy(QUICKSAND, project / "fonts" / "Quicksand-Regular.ttf")
    shutil.copytree(tiny_model_dir, project / "tiny")
    monkeypatch.chdir(project)
    made = build("fonts/Quicksand-Regular.ttf", "--concept", "bear", "--glyphs", "B", "--steps", "2", "--model", "tiny",
                 "-o", "out/QB-Regular.ttf", "--quiet")
    assert made.exit_code == 0, made.output
    report = project / "out" / "QB-Regular.report.json"
    config = json.loads(report.read_text())["config"]
    assert (config["font"], config["model"]) == (str(project / "fonts" / "Quicksand-Regular.ttf"), str(project / "tiny"))

    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    again = build("--config", report, "-o", "QB-Regular.ttf", "--quiet")
    assert again.exit_code == 0, again.output
    assert sha(elsewhere / "QB-Regular.ttf") == sha(project / "out" / "QB-Regular.ttf")

    # A report with relative paths (an older version, or moved with its font): relative to the report.
    data = json.loads(report.read_text())
    data["config"].update(font="../fonts/Quicksand-Regular.ttf", model="../tiny")
    relative = project / "out" / "relative.report.json"
    relative.write_text(json.dumps(data))
    again = build("--config", relative, "-o", "QB2-Regular.ttf", "--quiet")
    assert again.exit_code == 0, again.output
    assert sha(elsewhere / "QB2-Regular.ttf") == sha(project / "out" / "QB-Regular.ttf")

    data["config"].update(font="../fonts/Gone-Regular.ttf")
    relative.write_text(json.dumps(data))
    gone = build("--config", relative, "-o", "QB3-Regular.ttf", "--quiet")
    assert gone.exit_code == 3, gone.output
    assert (f"error: {project / 'out' / '../fonts/Gone-Regular.ttf'} does not exist; give the path to a .ttf, .otf or "
            f".ufo font (this font path, {project / 'out' / '../fonts/Gone-Regular.ttf'}, came from the report "
            f"{relative}, config.font; give FONT on the command line to use another)") in gone.stderr
    assert build("--config", relative, QUICKSAND, "-o", "QB3-Regular.ttf", "--quiet").exit_code == 0

    data["config"].update(font=str(QUICKSAND), model="../no-model")
    relative.write_text(json.dumps(data))
    no_model = build("--config", relative, "-o", "QB4-Regular.ttf", "--quiet")
    assert no_model.exit_code == 7, no_model.output
    assert f"came from the report {relative}, config.model; give --model on the command line" in no_model.stderr


def test_a_short_build_gets_its_tone_bump_and_an_old_report_keeps_its_own(tiny_model_dir, tmp_path):
    """Issue 21: the tone bump scales with --steps (a 10-step run peaks at step 6, as 300 of 500); an older
    report's bump in steps (tone_center 300 of a 10-step run: never reached) is rebuilt as it was."""
    out = tmp_path / "QB-Regular.ttf"
    made = build(QUICKSAND, "--concept", "bear", "--glyphs", "B", "--steps", "10", "--model", tiny_model_dir,
                 "-o", out, "--no-cache", "--quiet")
    assert made.exit_code == 0, made.output
    report = json.loads(out.with_name("QB-Regular.report.json").read_text())
    peaks = {tuple(part["steps"]): part["tone_weight_max"] for part in report["diagnostics"]}
    assert peaks[(6, 6)] == 100.0 and peaks[(0, 0)] < 1e-10 and peaks[(9, 9)] < 1e-3  # 5 widths away
    assert (report["config"]["optimize"]["tone_center_fraction"], report["config"]["optimize"]["tone_width_fraction"]) \
        == (0.6, 0.06)

    loop = report["config"]["optimize"]
    del loop["tone_center_fraction"], loop["tone_width_fraction"]
    loop.update(tone_center=300.0, tone_width=30.0)
    old = tmp_path / "old.report.json"
    old.write_text(json.dumps(report))
    again = build("--config", old, "-o", tmp_path / "old" / "QB-Regular.ttf", "--no-cache", "--quiet")
    assert again.exit_code == 0, again.output
    rebuilt = json.loads((tmp_path / "old" / "QB-Regular.report.json").read_text())
    assert rebuilt["config"]["optimize"]["tone_center_fraction"] == 30.0
    assert max(part["tone_weight_max"] for part in rebuilt["diagnostics"]) < 1e-10

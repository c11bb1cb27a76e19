"""`wai-font batch` end to end with the tiny random Stable Diffusion: fonts, cache, failures, manifests."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from tests.test_build import shaped_names
from wai_font_cli.main import cli

SAMPLES = Path(__file__).resolve().parents[2] / "sample_fonts"


def manifest(tmp_path: Path, model: Path, body: str, name: str = "jobs.toml") -> Path:
    path = tmp_path / name
    path.write_text(f'[defaults]\nsteps = 2\nmodel = "{model}"\n\n{body}')
    return path


TWO_BY_TWO = f"""
[[fonts]]
path = "{SAMPLES / 'Quicksand-Regular.ttf'}"
[fonts.concepts]
bear = "B,e"
cat = ["C", "a"]

[[fonts]]
path = "{SAMPLES}/Cantarell-*.otf"
[fonts.concepts]
bear = "B"
cat = "c"
"""


def batch(path: Path, out: Path, cache: Path, *extra: str):
    return CliRunner().invoke(cli, ["batch", str(path), "--out", str(out), "--cache", str(cache), *extra])


def digests(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.glob("*.[ot]tf"))}


def jsonl(result) -> list[dict]:
    return [json.loads(line) for line in result.stderr.splitlines() if line.startswith("{")]


def test_two_fonts_two_concepts_then_a_rerun_and_a_build_take_the_cache(tiny_model_dir, tmp_path):
    jobs, cache = manifest(tmp_path, tiny_model_dir, TWO_BY_TWO), tmp_path / "cache"
    first = batch(jobs, tmp_path / "a", cache, "--progress", "jsonl")
    assert first.exit_code == 0, first.output
    events = jsonl(first)
    assert [e["cached"] for e in events if e["event"] == "job"] == [False] * 6
    for font, bear, cat in (("QuicksandBearCat-Regular.ttf", "Bear", "Cat"), ("CantarellBearCat-Regular.otf", "B", "c")):
        path = tmp_path / "a" / font
        report = json.loads(path.with_name(path.stem + ".report.json").read_text())
        tags = {concept: data["feature_tag"] for concept, data in report["concepts"].items()}
        assert len(set(tags.values())) == 2
        assert shaped_names(path, bear, {tags["bear"]: True})[0] == "B.bear"
        assert shaped_names(path, cat, {tags["cat"]: True})[0].endswith(".cat")
        assert shaped_names(path, bear, {})[0] == "B"
    quicksand = tmp_path / "a" / "QuicksandBearCat-Regular.ttf"
    assert shaped_names(quicksand, "Bear Cat", {"ss01": True, "ss02": True}) == ["B.bear", "e.bear", "a.cat", "r", "space",
                                                                             "C.cat", "a.cat", "t"]

    again = batch(jobs, tmp_path / "b", cache, "--progress", "jsonl")
    assert again.exit_code == 0, again.output
    assert all(e["cached"] for e in jsonl(again) if e["event"] == "job")
    assert json.loads((tmp_path / "b" / "jobs.summary.json").read_text())["optimised"] == 0
    assert digests(tmp_path / "a") == digests(tmp_path / "b") and len(digests(tmp_path / "a")) == 2

    built = CliRunner().invoke(cli, ["build", str(SAMPLES / "Quicksand-Regular.ttf"), "--concept", "bear",
                                     "--glyphs", "B,e", "--steps", "2", "--model", str(tiny_model_dir),
                                     "-o", str(tmp_path / "c" / "QB-Regular.ttf"), "--cache", str(cache), "--quiet"])
    assert built.exit_code == 0, built.output
    assert json.loads((tmp_path / "c" / "QB-Regular.report.json").read_text())["cached"] is True


def quicksand_bear_cantarell_cat(cantarell_options: str = "") -> str:
    """Two one-glyph groups: Quicksand B as a bear, Cantarell c as a cat (with its own options)."""
    return f"""
[[fonts]]
path = "{SAMPLES / 'Quicksand-Regular.ttf'}"
[fonts.concepts]
bear = "B"

[[fonts]]
path = "{SAMPLES / 'Cantarell-Regular.otf'}"
{cantarell_options}
[fonts.concepts]
cat = "c"
"""


def test_a_diverging_entry_fails_alone(tiny_model_dir, tmp_path):
    body = quicksand_bear_cantarell_cat("lr = 1e30")
    result = batch(manifest(tmp_path, tiny_model_dir, body), tmp_path / "out", tmp_path / "cache")
    assert result.exit_code == 1
    errors = [line for line in result.stderr.splitlines() if line.startswith("error:")]
    assert len(errors) == 2 and "fonts[2]" in errors[0] and "Cantarell-Regular.otf" in errors[0]
    assert "'c'" in errors[0] and "--" not in errors[0], errors[0]  # a manifest's line names its keys, not flags
    assert [p.name for p in (tmp_path / "out").glob("*.[ot]tf")] == ["QuicksandBear-Regular.ttf"]


@pytest.mark.parametrize("body, words", [
    ("[defaults]\nstepz = 3\n", ["defaults.stepz", "unknown key"]),
    ("[[fonts]]\npath = \"{q}\"\nsteps = \"many\"\n[fonts.concepts]\nbear = \"B\"\n", ["fonts[1].steps", "integer"]),
    ("[[fonts]]\npath = \"{q}\"\noutput = \"x.ttf\"\n[fonts.concepts]\nbear = \"B\"\n", ["fonts[1].output", "--out"]),
    ("[[fonts]]\npath = \"fonts/*-Bold*.ttf\"\n[fonts.concepts]\nbear = \"B\"\n", ["fonts[1].path", "matches no file"]),
    ("[[fonts]]\npath = \"missing.ttf\"\n[fonts.concepts]\nbear = \"B\"\n", ["fonts[1].path", "does not exist"]),
    ("[[fonts]]\npath = \"" + "x" * 5000 + "\"\n[fonts.concepts]\nbear = \"B\"\n",  # found by fuzzing
     ["fonts[1].path", "cannot be looked up (File name too long)"]),
    ("[[fonts]]\npath = \"{q}\"\n[fonts.concepts]\nbear = \"B,Ж\"\n", ["fonts[1]", "Ж"]),
    ("[[fonts]]\npath = \"{q}\"\n[fonts.concepts]\n\"teddy bear\" = \"B\"\nteddy-bear = \"e\"\n",
     ["fonts[1].concepts.teddy-bear", "same stylistic set"]),
    ("[[fonts]]\npath = \"{q}\"\n[fonts.concepts]\nbear = 3\n", ["fonts[1].concepts.bear", "int"]),
    ("[[fonts]]\npath = \"{q}\"\n[fonts.concepts]\n" + "".join(f"c{i} = \"B\"\n" for i in range(30)),
     ["fonts[1].concepts", "30 concepts", "20 stylistic sets"]),
    ("[[fonts]]\npath = \"{c}\"\n[fonts.concepts]\n" + "".join(f"c{i} = \"B\"\n" for i in range(20)),
     ["fonts[1]", "20 new concepts", "19 free stylistic sets"]),
])
def test_a_bad_manifest_is_one_line_and_writes_nothing(tiny_model_dir, tmp_path, body, words):
    jobs = tmp_path / "jobs.toml"
    text = body.replace("{q}", str(SAMPLES / "Quicksand-Regular.ttf")).replace("{c}", str(SAMPLES / "Cantarell-Regular.otf"))
    jobs.write_text(text if text.startswith("[defaults]") else f'[defaults]\nmodel = "{tiny_model_dir}"\n' + text)
    out = tmp_path / "out"
    result = batch(jobs, out, tmp_path / "cache")
    lines = result.stderr.strip().splitlines()
    assert result.exit_code != 0 and len(lines) == 1 and lines[0].startswith("error: jobs.toml: "), result.stderr
    assert all(word in lines[0] for word in words), lines[0]
    assert not any(out.iterdir()) if out.exists() else True
    assert not (tmp_path / "cache" / "entries").exists()


def test_a_letter_added_to_a_concept_is_the_only_one_optimised(tiny_model_dir, tmp_path):
    """Issue 21: each glyph has its own random stream and cache key, so its group mates change nothing."""
    from tests.pipeline.test_glyph_streams import drawn

    body = f'[[fonts]]\npath = "{SAMPLES / "Quicksand-Regular.ttf"}"\n[fonts.concepts]\nbear = "{{}}"\n'
    cache = tmp_path / "cache"
    first = batch(manifest(tmp_path, tiny_model_dir, body.format("B,e")), tmp_path / "a", cache, "-q")
    assert first.exit_code == 0, first.output
    jobs = manifest(tmp_path, tiny_model_dir, body.format("B,e,a"))
    assert "bear: B (cached), e (cached), a\n" in batch(jobs, tmp_path / "b", cache, "--dry-run").stdout
    again = batch(jobs, tmp_path / "b", cache, "--progress", "jsonl")
    assert again.exit_code == 0, again.output
    assert {e["glyph"]: e["cached"] for e in jsonl(again) if e["event"] == "job"} == {"B": True, "e": True, "a": False}
    summary = json.loads((tmp_path / "b" / "jobs.summary.json").read_text())
    assert (summary["optimised"], summary["cached"]) == (1, 2)
    old, new = (folder / "QuicksandBear-Regular.ttf" for folder in (tmp_path / "a", tmp_path / "b"))
    assert drawn(new, "Be", {"ss01": True}) == drawn(old, "Be", {"ss01": True})
    assert drawn(new, "a", {"ss01": True})[0][0] == "a.bear"


def test_dry_run_lists_jobs_and_cache_hits(tiny_model_dir, tmp_path):
    body = f'[[fonts]]\npath = "{SAMPLES / "Quicksand-Regular.ttf"}"\n[fonts.concepts]\nbear = "B"\n'
    jobs, cache = manifest(tmp_path, tiny_model_dir, body), tmp_path / "cache"
    dry = batch(jobs, tmp_path / "out", cache, "--dry-run")
    assert dry.exit_code == 0 and "1 glyph jobs, 0 cached" in dry.stdout and "bear: B" in dry.stdout
    assert "(2 glyph-view steps)\nestimate: none yet; no step of this model on this device" in dry.stdout
    assert not list((tmp_path / "out").glob("*.ttf"))
    assert batch(jobs, tmp_path / "out", cache, "-q").exit_code == 0
    assert "bear: B (cached)" in batch(jobs, tmp_path / "out", cache, "--dry-run", "--force").stdout
    info = CliRunner().invoke(cli, ["cache", "info", "--cache", str(cache)])
    assert info.exit_code == 0 and "glyphs  1 " in info.stdout
    pruned = CliRunner().invoke(cli, ["cache", "prune", "--all", "--cache", str(cache)])
    assert pruned.exit_code == 0 and "removed 1 files" in pruned.stdout
    again = batch(jobs, tmp_path / "out", cache, "--dry-run", "--force").stdout
    assert "bear: B\n" in again
    # The run measured its second step (the first warms up): 2 steps to run take twice that.
    [timing] = (cache / "timings").glob("*.json")
    record = json.loads(timing.read_text())
    assert record["glyph_view_steps"] == 1 and record["profile"]["device"] == "cpu"
    seconds = 2 * record["seconds"]
    assert f"({seconds:.0f} s): {record['seconds']:.3g} s per glyph-view step, measured with this cache over 1 steps" in again


@pytest.mark.slow
def test_dask_local_gives_the_same_bytes_as_local(tiny_model_dir, tmp_path):
    pytest.importorskip("distributed")
    jobs = manifest(tmp_path, tiny_model_dir, TWO_BY_TWO)
    local = batch(jobs, tmp_path / "local", tmp_path / "cache-local", "-q")
    dask = batch(jobs, tmp_path / "dask", tmp_path / "cache-dask", "-q", "--executor", "dask-local:2")
    assert local.exit_code == 0 and dask.exit_code == 0, dask.output
    assert digests(tmp_path / "local") == digests(tmp_path / "dask") and len(digests(tmp_path / "dask")) == 2


def test_a_ctrl_c_after_one_font_says_which_fonts_were_written(tiny_model_dir, tmp_path, monkeypatch):
    import wai_font.optimize as optimize_module

    real, calls = optimize_module.optimize, []

    def second_group_interrupted(*positional, **keywords):
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*positional, **keywords)

    monkeypatch.setattr(optimize_module, "optimize", second_group_interrupted)
    jobs = manifest(tmp_path, tiny_model_dir, f'[[fonts]]\npath = "{SAMPLES / "Quicksand-Regular.ttf"}"\n'
                                              '[fonts.concepts]\nbear = "B"\n\n'
                                              f'[[fonts]]\npath = "{SAMPLES / "Cantarell-Regular.otf"}"\n'
                                              '[fonts.concepts]\nbear = "B"\n')
    result = batch(jobs, tmp_path / "out", tmp_path / "cache", "-q")
    written = tmp_path / "out" / "QuicksandBear-Regular.ttf"
    assert result.exit_code == 130 and written.exists()
    assert result.stderr.strip().splitlines() == [
        f"error: interrupted; 1 of 2 fonts were written before it ({written}); every finished glyph is in the "
        "cache, so a rerun continues from there"]


def test_a_font_that_cannot_be_written_prints_its_reason_and_the_others_are_written(tiny_model_dir, tmp_path,
                                                                                      monkeypatch):
    """A full disk while Cantarell's font is written (every write into its temporaries fails with ENOSPC)."""
    import errno
    import os

    real_fsync = os.fsync

    def full_disk_for_cantarell(descriptor: int) -> None:
        if "Cantarell" in os.readlink(f"/proc/self/fd/{descriptor}"):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        real_fsync(descriptor)

    monkeypatch.setattr(os, "fsync", full_disk_for_cantarell)
    result = batch(manifest(tmp_path, tiny_model_dir, quicksand_bear_cantarell_cat()), tmp_path / "out",
                   tmp_path / "cache", "-q")
    assert result.exit_code == 1
    errors = [line for line in result.stderr.splitlines() if line.startswith("error:")]
    assert len(errors) == 2, result.stderr
    assert "fonts[2]" in errors[0] and "Cantarell" in errors[0] and "No space left on device" in errors[0], errors[0]
    assert "np." not in result.stderr and "Traceback" not in result.stderr
    assert "1 of the batch's fonts or concepts failed (listed above)" in errors[1]
    assert sorted(p.name for p in (tmp_path / "out").iterdir() if not p.name.startswith("jobs.")) == [
        "QuicksandBear-Regular.B.bear.svg", "QuicksandBear-Regular.proof.png", "QuicksandBear-Regular.report.json",
        "QuicksandBear-Regular.specimen.html", "QuicksandBear-Regular.ttf"]


def test_a_preview_folder_under_a_file_is_one_line_before_any_work(tiny_model_dir, tmp_path):
    (tmp_path / "notes.txt").write_text("a file")
    body = quicksand_bear_cantarell_cat('preview_dir = "notes.txt/previews"')
    result = batch(manifest(tmp_path, tiny_model_dir, body), tmp_path / "out", tmp_path / "cache")
    assert result.exit_code != 0 and "Traceback" not in result.output
    assert result.stderr.strip().splitlines() == [
        f"error: jobs.toml: fonts[2] (Cantarell-Regular.otf): Cannot create the output folder {tmp_path / 'notes.txt' / 'previews'}: "
        f"{tmp_path / 'notes.txt'} is a file, not a folder; choose another folder."]
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").glob("*.ttf"))


@pytest.mark.parametrize("kind, words", [("deep", ["nested too deeply"]), ("devzero", ["cannot be read", "plain file"]),
                                         ("fifo", ["cannot be read", "plain file"])])
def test_a_manifest_that_is_no_plain_toml_file_is_one_line(tmp_path, kind, words):
    import os

    jobs = tmp_path / "jobs.toml"
    match kind:
        case "deep":
            jobs.write_text("a = " + "[" * 100_000 + "]" * 100_000 + "\n")
        case "devzero":
            os.symlink("/dev/zero", jobs)
        case "fifo":
            os.mkfifo(jobs)
    result = batch(jobs, tmp_path / "out", tmp_path / "cache")
    lines = result.stderr.strip().splitlines()
    assert result.exit_code == 2 and len(lines) == 1 and "Traceback" not in result.output, result.output
    assert all(word in lines[0] for word in words), lines[0]

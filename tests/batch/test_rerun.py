"""A batch rerun is idempotent, like make: up-to-date fonts are left alone, changed ones rewritten (issue 21)."""

from __future__ import annotations

import json
from pathlib import Path

from tests.batch.test_batch import SAMPLES, batch, manifest
from tests.test_build import shaped_names


def body(quicksand_glyphs: str) -> str:
    return (f'[[fonts]]\npath = "{SAMPLES / "Quicksand-Regular.ttf"}"\n[fonts.concepts]\nbear = "{quicksand_glyphs}"\n\n'
            f'[[fonts]]\npath = "{SAMPLES / "Cantarell-Regular.otf"}"\n[fonts.concepts]\nbear = "B"\n')


def stamps(folder: Path) -> dict[str, int]:
    return {p.name: p.stat().st_mtime_ns for p in sorted(folder.iterdir()) if not p.name.endswith(".summary.json")}


def test_a_rerun_leaves_up_to_date_fonts_alone_and_rewrites_changed_ones(tiny_model_dir, tmp_path):
    jobs, out, cache = manifest(tmp_path, tiny_model_dir, body("B")), tmp_path / "out", tmp_path / "cache"
    quicksand, cantarell = out / "QuicksandBear-Regular.ttf", out / "CantarellBear-Regular.otf"
    first = batch(jobs, out, cache)
    assert first.exit_code == 0, first.output
    before = stamps(out)
    assert len(before) == 10  # two fonts, each with its SVG, proof, specimen and report

    again = batch(jobs, out, cache)
    assert again.exit_code == 0, again.output
    assert f"up to date: {quicksand} " in again.stdout and f"up to date: {cantarell} " in again.stdout
    assert "0 optimised, 0 from the cache, 2 up to date, 0 failed; 0 fonts written, 2 up to date" in again.stdout
    assert stamps(out) == before
    dry = batch(jobs, out, cache, "--dry-run")
    assert dry.exit_code == 0, dry.output
    assert dry.stdout.count("(up to date: left alone)") == 2 and "; 0 to optimise in 0 groups" in dry.stdout

    jobs.write_text(jobs.read_text().replace('bear = "B"\n', 'bear = "B,e"\n', 1))
    dry = batch(jobs, out, cache, "--dry-run")
    assert dry.exit_code == 0, dry.output
    assert f"{quicksand}  (changed since the run that wrote it: written again)" in dry.stdout
    assert f"{cantarell}  (up to date: left alone)" in dry.stdout
    changed = batch(jobs, out, cache, "--progress", "jsonl")
    assert changed.exit_code == 0, changed.output
    fonts = [json.loads(line) for line in changed.stderr.splitlines() if '"event": "font"' in line]
    assert [(Path(f["output"]).name, f["status"]) for f in fonts] == [("CantarellBear-Regular.otf", "up-to-date"),
                                                                        ("QuicksandBear-Regular.ttf", "ok")]
    after = stamps(out)
    assert after[cantarell.name] == before[cantarell.name] and after[quicksand.name] != before[quicksand.name]
    assert shaped_names(quicksand, "Be", {"ss01": True}) == ["B.bear", "e.bear"]
    assert batch(jobs, out, cache).stdout.count("up to date: ") == 2


def test_outputs_no_batch_wrote_are_refused_but_a_dry_run_only_says_so(tiny_model_dir, tmp_path):
    jobs, out, cache = manifest(tmp_path, tiny_model_dir, body("B")), tmp_path / "out", tmp_path / "cache"
    out.mkdir()
    theirs = out / "QuicksandBear-Regular.ttf"
    theirs.write_bytes((SAMPLES / "Quicksand-Regular.ttf").read_bytes())
    dry = batch(jobs, out, cache, "--dry-run")
    assert dry.exit_code == 0, dry.output
    assert f"(a run refuses it: Output {theirs} already exists and is not what a batch wrote there" in dry.stdout
    refused = batch(jobs, out, cache)
    assert refused.exit_code == 6 and "pass --force to replace it" in refused.stderr, refused.output
    assert theirs.read_bytes() == (SAMPLES / "Quicksand-Regular.ttf").read_bytes()

    assert batch(jobs, out, cache).exit_code == 6
    forced = batch(jobs, out, cache, "--force")
    assert forced.exit_code == 0, forced.output
    assert shaped_names(theirs, "B", {"ss01": True}) == ["B.bear"]
    # A font changed by hand after the batch wrote it is not the batch's any more.
    theirs.write_bytes(theirs.read_bytes() + b"\0")
    assert batch(jobs, out, cache).exit_code == 6

"""`wai-font batch`'s overall progress: a redrawn line on a terminal, plain lines elsewhere, nothing with -q."""

from __future__ import annotations

import io
import json
import time

from tests.batch.test_batch import SAMPLES, batch, manifest
from wai_font_cli.batch_progress import CLEAR_LINE, BatchProgress, clock_text


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


class Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def job(cached: bool, status: str = "ok", glyph: str = "B") -> dict:
    return {"event": "job", "font": "/f/Quicksand-Regular.ttf", "concept": "bear", "glyph": glyph, "cached": cached,
            "status": status, "seconds": 1.0}


def test_a_terminal_gets_one_line_redrawn_with_counts_elapsed_and_time_left(capsys):
    terminal, clock = Terminal(), Clock()
    progress = BatchProgress(5, stream=terminal, clock=clock, tick_s=0)
    assert terminal.getvalue().endswith("0/5 glyph jobs, 0 cached, 0 failed, 0:00 elapsed, --:-- left")
    progress(job(cached=True))
    clock.now += 30
    progress(job(cached=False))
    clock.now += 30
    progress(job(cached=False, status="failed", glyph="e"))
    progress({"event": "font", "font": "/f/Quicksand-Regular.ttf", "status": "ok", "output": "/o/QB.ttf"})
    progress.close()
    drawn = terminal.getvalue()
    assert "\n" not in drawn[:-1], "a terminal gets one line, redrawn"
    frames = [frame for frame in drawn.rstrip("\n").split(CLEAR_LINE) if frame]
    # 3 of 5 done after 60 s, 2 of them optimised: 30 s each, 2 jobs left = 1:00.
    assert frames[-1] == "[##############----------] 3/5 glyph jobs, 1 cached, 1 failed, 1:00 elapsed, 1:00 left"
    assert "1/5 glyph jobs, 1 cached, 0 failed, 0:00 elapsed, --:-- left" in frames[1]
    assert capsys.readouterr().out == "wrote /o/QB.ttf\n"


def test_elsewhere_each_job_is_a_plain_line_and_quiet_prints_nothing():
    log, clock = io.StringIO(), Clock()
    progress = BatchProgress(2, stream=log, clock=clock)
    progress(job(cached=False))
    clock.now += 4000
    progress(job(cached=True, glyph="e"))
    progress.close()
    assert log.getvalue().splitlines() == [
        "1/2 glyph jobs, 0 cached, 0 failed, 0:00 elapsed, 0:00 left Quicksand-Regular.ttf bear B: ok",
        "2/2 glyph jobs, 1 cached, 0 failed, 1:06:40 elapsed, 0:00 left Quicksand-Regular.ttf bear e: cached"]
    for stream in (io.StringIO(), Terminal()):
        quiet = BatchProgress(2, stream=stream, quiet=True, tick_s=0.01)
        quiet(job(cached=False))
        quiet.close()
        assert stream.getvalue() == ""


def test_jsonl_is_every_event_unchanged_even_on_a_terminal():
    terminal = Terminal()
    progress = BatchProgress(1, mode="jsonl", stream=terminal)
    progress(job(cached=False))
    progress.close()
    assert [json.loads(line) for line in terminal.getvalue().splitlines()] == [job(cached=False)]


def test_the_clock_moves_on_a_terminal_while_a_group_runs():
    terminal, clock = Terminal(), Clock()
    progress = BatchProgress(1, stream=terminal, clock=clock, tick_s=0.01)
    clock.now += 65
    for _ in range(200):
        if "1:05 elapsed" in terminal.getvalue():
            break
        time.sleep(0.01)
    progress.close()
    assert "0/1 glyph jobs, 0 cached, 0 failed, 1:05 elapsed, --:-- left" in terminal.getvalue()
    assert clock_text(None) == "--:--" and clock_text(59.6) == "1:00"


def test_the_command_prints_the_progress_lines_and_quiet_silences_them(tiny_model_dir, tmp_path):
    body = f'[[fonts]]\npath = "{SAMPLES / "Quicksand-Regular.ttf"}"\n[fonts.concepts]\nbear = "B"\n'
    jobs = manifest(tmp_path, tiny_model_dir, body)
    result = batch(jobs, tmp_path / "out", tmp_path / "cache")
    assert result.exit_code == 0, result.output
    lines = result.stderr.splitlines()
    assert len(lines) == 2 and lines[0].startswith("1/1 glyph jobs, 0 cached, 0 failed, ")
    assert lines[0].endswith(" Quicksand-Regular.ttf bear B: ok") and "\r" not in result.stderr
    assert lines[1] == f"writing {tmp_path / 'out' / 'QuicksandBear-Regular.ttf'} (font, SVGs, proof, specimen, report)"
    wrote, summary = result.stdout.splitlines()
    assert wrote == f"wrote {tmp_path / 'out' / 'QuicksandBear-Regular.ttf'}"
    assert summary.startswith("1 glyph jobs: 1 optimised, 0 from the cache, 0 failed; 1 fonts written")
    again = batch(jobs, tmp_path / "out", tmp_path / "cache", "--quiet", "--force")
    assert again.exit_code == 0 and again.stderr.splitlines() == [
        line for line in again.stderr.splitlines() if line.startswith("1 glyph jobs: 0 optimised, 1 from the cache")]

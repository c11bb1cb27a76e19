"""Temporaries a killed ``add`` left beside its output are swept by the next write of that output.

A SIGKILL while ``add -o X.ufo`` builds its scratch folder leaves ``.X.ufo.<pid>.<random>.tmp`` behind
(issue 20, item 7). The next write of ``X.ufo`` removes those whose process is gone, and nothing else:
not a running process's temporary, not another output's, not what a link of that name points to.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import uharfbuzz as hb

from tests.cli import write_outline_svg
from tests.cli.test_add import run


def dead_pid() -> int:
    """The id of a process that has exited (not reused within a test's time on Linux)."""
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


@pytest.fixture
def leftovers(tmp_path: Path) -> dict[str, Path]:
    """Stale and live temporaries beside ``Out.ufo`` and ``Out.ttf``, and a folder a stale-named link points to."""
    gone, alive = dead_pid(), os.getpid()
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "keep.txt").write_text("a user's file")
    items = {
        "stale ufo scratch": tmp_path / f".Out.ufo.{gone}.k2j4h_x1.tmp",
        "stale ttf temporary": tmp_path / f".Out.ttf.{gone}.a8d9q0zz.tmp",
        "stale link": tmp_path / f".Out.ufo.{gone}.linkxx00.tmp",
        "live scratch": tmp_path / f".Out.ufo.{alive}.running0.tmp",
        "other output's": tmp_path / f".Other.ufo.{gone}.k2j4h_x1.tmp",
        "outside": outside,
    }
    (items["stale ufo scratch"] / "glyphs").mkdir(parents=True)
    (items["stale ufo scratch"] / "glyphs" / "B_.glif").write_text("<glyph/>")
    items["stale ttf temporary"].write_bytes(b"\0" * 100)
    items["stale link"].symlink_to(outside, target_is_directory=True)
    items["live scratch"].mkdir()
    items["other output's"].mkdir()
    return items


def test_add_sweeps_what_a_killed_add_left_and_nothing_else(tmp_path: Path, sample_ufo: Path, quicksand: Path,
                                                            leftovers: dict[str, Path]) -> None:
    write_outline_svg(sample_ufo, "B", tmp_path / "B.svg")
    shutil.copytree(sample_ufo, tmp_path / "In.ufo")
    result = run("add", tmp_path / "In.ufo", "--glyph", "B", "--concept", "bear", "--outline", tmp_path / "B.svg",
                 "-o", tmp_path / "Out.ufo")
    assert result.exit_code == 0, result.output
    assert (tmp_path / "Out.ufo" / "glyphs").is_dir()
    for gone in ("stale ufo scratch", "stale link"):
        assert not os.path.lexists(leftovers[gone]), gone
    for kept in ("stale ttf temporary", "live scratch", "other output's"):
        assert os.path.lexists(leftovers[kept]), kept
    assert (leftovers["outside"] / "keep.txt").read_text() == "a user's file"

    write_outline_svg(quicksand, "B", tmp_path / "Bq.svg")
    result = run("add", quicksand, "--glyph", "B", "--concept", "bear", "--outline", tmp_path / "Bq.svg",
                 "-o", tmp_path / "Out.ttf")
    assert result.exit_code == 0, result.output
    assert not os.path.lexists(leftovers["stale ttf temporary"])
    assert os.path.lexists(leftovers["live scratch"])
    font = hb.Font(hb.Face(hb.Blob.from_file_path(str(tmp_path / "Out.ttf"))))
    buffer = hb.Buffer()
    buffer.add_str("B")
    buffer.guess_segment_properties()
    hb.shape(font, buffer, {"ss01": True})
    assert font.glyph_to_string(buffer.glyph_infos[0].codepoint) == "B.bear"
    leftover_names = sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".Out."))
    assert leftover_names == [leftovers["live scratch"].name]

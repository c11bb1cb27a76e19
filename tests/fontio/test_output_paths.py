"""No output inside an input, no input inside an output: compared as real paths, through the command line.

A UFO input is a folder, so ``-o in.ufo/inner.ufo`` would write into the designer's source, and
``-o box.ufo --force`` where the input lies in ``box.ufo`` would replace the input with the output.
Each refusal is one ``error:`` line with exit code 6, and leaves every file as it was.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from tests.cli import write_outline_svg
from tests.cli.test_add import digest, run
from wai_font.errors import OutputError
from wai_font.fontio import check_output_path


@pytest.fixture
def work(tmp_path: Path, sample_ufo: Path) -> Path:
    """``tmp/Box.ufo/Sample.ufo``: a copy of the sample UFO inside a folder named like a UFO, and a warped B."""
    shutil.copytree(sample_ufo, tmp_path / "Box.ufo" / "Sample.ufo")
    (tmp_path / "Link.ufo").symlink_to(tmp_path / "Box.ufo" / "Sample.ufo")
    write_outline_svg(sample_ufo, "B", tmp_path / "B.svg")
    return tmp_path


CASES = {
    "ufo inside the input": ("Box.ufo/Sample.ufo/inner.ufo", "is inside the input"),
    "font inside the input's glyphs": ("Box.ufo/Sample.ufo/glyphs/Out.ttf", "is inside the input"),
    "through a link into the input": ("Link.ufo/inner.ufo", "is inside the input"),
    "dot-dot back into the input": ("Box.ufo/Sample.ufo/glyphs/../inner.ufo", "is inside the input"),
    "output folder holding the input": ("Box.ufo", "holds the input"),
    "the input through a link": ("Link.ufo", "is the input"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_output_and_input_never_nest(work: Path, case: str) -> None:
    output, words = CASES[case]
    before = {path: digest(path) for path in (work / "Box.ufo", work / "Box.ufo" / "Sample.ufo")}
    names = sorted(str(p.relative_to(work)) for p in work.rglob("*"))
    result = run("add", work / "Box.ufo" / "Sample.ufo", "--glyph", "B", "--concept", "bear", "--outline",
                 work / "B.svg", "-o", work / output, "--force")
    assert result.exit_code == 6, result.output
    lines = result.stderr.splitlines()
    assert result.stdout == "" and len(lines) == 1 and lines[0].startswith("error: Output ") and words in lines[0]
    assert {path: digest(path) for path in before} == before
    assert sorted(str(p.relative_to(work)) for p in work.rglob("*")) == names


def test_sibling_and_binary_outputs_pass(tmp_path: Path, quicksand: Path) -> None:
    check_output_path(quicksand, tmp_path / "Quicksand.ufo", force=False)
    check_output_path(tmp_path / "In.ufo", tmp_path / "In.ufo.ttf", force=False)  # a prefix, not a parent
    with pytest.raises(OutputError, match="holds the input"):
        check_output_path(quicksand, quicksand.parent.parent, force=True)

"""Every command of README.md and docs/ runs as written (issue 21: the docs' fontmake line failed on the sample UFO).

The commands are the lines of the Markdown's ```sh blocks (a ``\\`` continues a line, ``#`` starts a
comment), read from the files on every run. Each must be listed below: run here, or skipped with the
reason (installs from the network, real model weights, a GPU cluster, FontForge's window, this
suite itself). A command added to the docs and not listed fails the test, and so does a listed one the
docs no longer have, so no command escapes. An indented code block that looks like a command fails
too: it must be an ```sh block.

The commands run in a project folder laid out as the docs assume: ``sample_fonts/Quicksand-Regular.ttf``
(a copy: a build writes next to its font), the designer's ``Font.ufo`` (the sample UFO),
``B.bear.svg`` and an ``alternates/`` folder as ``wai-font build --preview-dir alternates`` leaves it.
TINY is made by the README's own command. ``wai-font`` and ``python -m`` modules run in this process
(the click app, the module's ``main``); fontmake runs as a process. The README's 300-step TINY build
runs here with ``--steps 2`` (the command otherwise as written); the slow test runs it as written.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest
from click.testing import CliRunner
from fontTools.ttLib import TTFont
from wai_font_cli.main import cli

from tests.fontio.helpers import shape_names
from tests.ufo2ft.alternates_folder import write_alternates_folder
from wai_font.testing import tiny_model

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
RECIPE_B_ADD = "wai-font add Font.ufo --concept bear --glyph B --outline B.bear.svg -o Font-Bear.ufo"
"""Recipe B's command (docs/toolchain.md, in prose): it writes the UFO the fontmake lines compile."""
DESIGNER_COMMANDS = (
    "wai-font choose QuicksandBear-Regular.ttf B.bear.3 --in-place",
    "wai-font remove QuicksandBear-Regular.ttf --concept bear --glyphs e -o QuicksandBear-Regular-B.ttf",
    "wai-font remove QuicksandBear-Regular.ttf --concept bear",
)
"""docs/toolchain.md's choose and remove, run on a TINY build of B and e with three candidates."""
GLYPHS_COMMANDS = ("wai-font add FamiljenGrotesk.glyphs --glyph B --concept bear --outline B.bear.svg -o "
                   "FamiljenGroteskBear.glyphs", "fontmake -g FamiljenGroteskBear.glyphs -o variable")
"""docs/toolchain.md's Glyphs recipe, run on Familjen Grotesk (tests/data/familjen-grotesk)."""
TINY_BUILD = "wai-font build sample_fonts/Quicksand-Regular.ttf --concept bear --glyphs B --steps 300 --model TINY"

NETWORK = "installs from the network (PyPI, download.pytorch.org); .ci/run does it on a fresh machine"
WEIGHTS = "needs Stable Diffusion 1.5's real weights (4 GB from the hub) and a GPU for minutes, not CPU hours"
CLUSTER = "starts a Dask cluster process on a GPU machine (sched-host); tests/batch/test_dask.py runs a LocalCluster"
SKIPPED = {
    "python3 -m venv .venv": NETWORK,
    ".venv/bin/pip install torch==2.13.0 --index-url https://download.pytorch.org/whl/cpu": NETWORK,
    '.venv/bin/pip install -e ".[generate,test]"': NETWORK,
    ".venv/bin/wai-font build sample_fonts/Quicksand-Regular.ttf --concept bear --glyphs B -o "
    "out/QuicksandBear-Regular.ttf": WEIGHTS,
    ".venv/bin/python -m pytest -q -n auto": "the suite this test is part of",
    "dask scheduler": CLUSTER,
    "CUDA_VISIBLE_DEVICES=0 dask worker tcp://sched-host:8786 --resources GPU=1 --nthreads 1 &": CLUSTER,
    "CUDA_VISIBLE_DEVICES=1 dask worker tcp://sched-host:8786 --resources GPU=1 --nthreads 1 &": CLUSTER,
    "wai-font batch JOBS.toml --executor dask://sched-host:8786 --cache /net/wai-cache --out /net/out":
        "needs the scheduler at sched-host and the shared /net disk; tests/batch/test_dask.py runs the executor",
    "/usr/bin/python3 -m venv --system-site-packages ~/.local/share/wai-font-fontforge": NETWORK,
    "~/.local/share/wai-font-fontforge/bin/pip install .": NETWORK,
    "PATH=~/.local/share/wai-font-fontforge/bin:$PATH PYTHONPATH=$(~/.local/share/wai-font-fontforge/bin/python -c "
    "'import sysconfig; print(sysconfig.get_paths()[\"purelib\"])') fontforge":
        "opens FontForge's window; tests/test_fontforge_plugin.py runs the plugin in FontForge headless",
}
_COMMAND_WORDS = ("wai-font", "python", "python3", "pip", "fontmake", "gftools", "dask", ".venv/", "~/", "/usr/bin/",
                  "CUDA_VISIBLE_DEVICES=", "PATH=")


def shell_commands(path: Path) -> list[str]:
    """The commands of the ```sh blocks of ``path``: continued lines joined, comments and blank lines left out."""
    commands, inside, pending = [], False, ""
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.startswith("```"):
            inside = line.strip() == "```sh" if not inside else False
            continue
        if not inside:
            continue
        text = pending + line.strip()
        if text.endswith("\\"):
            pending = text[:-1].rstrip() + " "
            continue
        pending = ""
        text = re.sub(r"\s+#[^'\"]*$", "", text).strip()
        if text:
            commands.append(text)
    return commands


def indented_commands(path: Path) -> list[str]:
    """Lines of indented code blocks (four spaces after a blank line, outside fences) that start like a command."""
    found, fenced, block, previous = [], False, False, ""
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.startswith("```"):
            fenced = not fenced
        block = not fenced and line.startswith("    ") and (block or not previous.strip())
        if block and line.strip().startswith(_COMMAND_WORDS):
            found.append(line.strip())
        previous = line
    return found


@dataclass(frozen=True)
class Project:
    """The folder the commands run in."""

    root: Path
    """Where every command starts."""


def _wai_font(project: Project, argv: list[str]) -> None:
    done = CliRunner().invoke(cli, argv, catch_exceptions=False)
    assert done.exit_code == 0, done.output


def _python_module(project: Project, argv: list[str]) -> None:
    assert argv[:2] == ["-m", "wai_font.testing.tiny_model"], argv
    assert tiny_model.main(argv[2:]) == 0


def _fontmake(project: Project, argv: list[str]) -> None:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))}
    done = subprocess.run([sys.executable, "-m", "fontmake", *argv], cwd=project.root, capture_output=True, text=True,
                          timeout=300, env=env, check=False)
    assert done.returncode == 0, done.stderr[-3000:]


PROGRAMS: dict[str, Callable[[Project, list[str]], None]] = {"wai-font": _wai_font, "python": _python_module,
                                                            "fontmake": _fontmake}


def run(project: Project, command: str) -> None:
    program, *argv = shlex.split(command)
    PROGRAMS[program](project, argv)


@pytest.fixture
def project(tmp_path: Path, quicksand: Path, sample_ufo: Path, monkeypatch: pytest.MonkeyPatch) -> Project:
    root = tmp_path / "project"
    (root / "sample_fonts").mkdir(parents=True)
    shutil.copy(quicksand, root / "sample_fonts" / quicksand.name)
    shutil.copytree(sample_ufo, root / "Font.ufo")
    svg = write_alternates_folder(root / "alternates", root / "Font.ufo", "Font-Bear")
    shutil.copy(svg, root / "B.bear.svg")
    monkeypatch.chdir(root)
    return Project(root=root)


def documented() -> dict[str, Path]:
    return {command: path for path in DOCS for command in shell_commands(path)}


def test_every_documented_command_is_listed_and_every_command_block_is_fenced() -> None:
    commands = documented()
    runs = ({TINY_BUILD, "python -m wai_font.testing.tiny_model TINY", *GLYPHS_COMMANDS, *DESIGNER_COMMANDS}
            | {c for c in commands if c.startswith("fontmake")})
    assert sorted(set(commands) - set(SKIPPED) - runs) == []  # a new command: run it below or skip it with a reason
    assert sorted(set(SKIPPED) - set(commands)) == []  # a skipped command the docs no longer have
    assert {c for c in commands if c.startswith("fontmake")} and TINY_BUILD in commands
    assert [line for path in DOCS for line in indented_commands(path)] == []
    assert RECIPE_B_ADD in (ROOT / "docs" / "toolchain.md").read_text(encoding="utf-8")


def test_the_readme_commands_run_as_written_with_tiny(project: Project) -> None:
    readme = [c for c in shell_commands(ROOT / "README.md") if c not in SKIPPED]
    assert readme == ["python -m wai_font.testing.tiny_model TINY", TINY_BUILD]
    run(project, readme[0])
    run(project, readme[1].replace("--steps 300", "--steps 2"))
    font = project.root / "sample_fonts" / "QuicksandBear-Regular.ttf"
    assert shape_names(font, "Bear", {"ss01": True})[0] == "B.bear"
    for suffix in (".B.bear.svg", ".proof.png", ".specimen.html", ".report.json"):  # README's list of outputs
        assert (project.root / "sample_fonts" / f"QuicksandBear-Regular{suffix}").is_file(), suffix


def test_the_toolchain_commands_run_as_written(project: Project) -> None:
    run(project, RECIPE_B_ADD)
    fontmake_lines = [c for c in shell_commands(ROOT / "docs" / "toolchain.md") if c.startswith("fontmake -u")]
    assert len(fontmake_lines) == 3
    for command in fontmake_lines:
        for folder in ("master_ttf", "master_otf"):
            shutil.rmtree(project.root / folder, ignore_errors=True)
        run(project, command)
        stem = "Font-Bear" if "Font-Bear.ufo" in command else "Font"
        font = project.root / "master_ttf" / f"{stem}.ttf"
        sets = [tag for tag in ("ss01", "ss02", "ss03") if shape_names(font, "Bear", {tag: True})[0].endswith(".bear")]
        assert sets and shape_names(font, "Bear", {"salt": 1})[0].endswith(".bear"), command
        if " otf" in command:
            assert shape_names(project.root / "master_otf" / f"{stem}.otf", "Bear", {"salt": 1})[0].endswith(".bear")


def test_the_glyphs_commands_run_as_written(project: Project) -> None:
    assert [c for c in shell_commands(ROOT / "docs" / "toolchain.md") if "FamiljenGrotesk" in c] == list(GLYPHS_COMMANDS)
    shutil.copy(ROOT / "tests" / "data" / "familjen-grotesk" / "FamiljenGrotesk.glyphs", project.root)
    for command in GLYPHS_COMMANDS:
        run(project, command)
    font = next((project.root / "variable_ttf").glob("*.ttf"))
    for weight in (400.0, 700.0):
        assert shape_names(font, "B", {"ss01": True}, variations={"wght": weight}) == ["B.bear"]


def test_the_choose_and_remove_commands_run_as_written(project: Project, tiny_model_dir: Path) -> None:
    listed = [c for c in shell_commands(ROOT / "docs" / "toolchain.md") if c.startswith(("wai-font choose", "wai-font remove"))]
    assert listed == list(DESIGNER_COMMANDS)
    run(project, f"wai-font build sample_fonts/Quicksand-Regular.ttf --concept bear --glyphs B,e --candidates 3 "
                 f"--steps 1 --model {tiny_model_dir} -o QuicksandBear-Regular.ttf")
    font = project.root / "QuicksandBear-Regular.ttf"
    run(project, DESIGNER_COMMANDS[0])
    assert shape_names(font, "B", {"ss01": True}) == ["B.bear.3"]
    assert shape_names(font, "B", {"salt": 1}) == ["B.bear.3"]
    run(project, DESIGNER_COMMANDS[1])
    kept = project.root / "QuicksandBear-Regular-B.ttf"
    assert shape_names(kept, "Be", {"ss01": True}) == ["B.bear.3", "e"]
    run(project, DESIGNER_COMMANDS[2])
    original = project.root / "sample_fonts" / "Quicksand-Regular.ttf"
    back = project.root / "Quicksand-Regular.ttf"
    for features in ({}, {"ss01": True}, {"salt": 1}, {"salt": 3}):
        assert shape_names(back, "Bear", features) == shape_names(original, "Bear", features)
    assert TTFont(back).getGlyphOrder() == TTFont(original).getGlyphOrder()


@pytest.mark.slow
def test_the_readme_tiny_build_runs_as_written(project: Project) -> None:
    """Slow (300 steps of TINY on a CPU, minutes): the build docs/proof.png comes from, exactly as the README gives it."""
    run(project, "python -m wai_font.testing.tiny_model TINY")
    run(project, TINY_BUILD)
    assert shape_names(project.root / "sample_fonts" / "QuicksandBear-Regular.ttf", "Bear", {"ss01": True})[0] == "B.bear"

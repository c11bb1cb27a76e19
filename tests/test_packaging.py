"""The font half installs and runs without the machine-learning stack.

``pip install wai-font`` has no torch: the base dependencies must not name it, and ``add``, ``inspect``
and the ufo2ft plugins must run where torch, diffusers, transformers and kornia cannot be imported,
while ``build`` there says in one line what to install. The subprocess below makes those packages
unimportable with an import hook (as if they were not installed), so this runs in the test venv,
which has them.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np

from wai_font.fontio import alternate_glyph_name, open_font, read_glyph, resolve_glyph
from wai_font.fontio.svg import glyph_svg

ROOT = Path(__file__).resolve().parent.parent
ML = ("torch", "diffusers", "transformers", "kornia")

_BLOCKED_RUN = r'''
import json, sys
BLOCKED = {blocked!r}

class Blocker:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in BLOCKED:
            raise ModuleNotFoundError(f"No module named {{name!r}}", name=name)
        return None

sys.meta_path.insert(0, Blocker())
import wai_font
from click.testing import CliRunner
from wai_font_cli.main import cli

results = []
for args in {commands!r}:
    result = CliRunner().invoke(cli, args)
    results.append({{"args": args, "code": result.exit_code, "stdout": result.stdout, "stderr": result.stderr,
                     "exception": repr(result.exception) if result.exception and not isinstance(result.exception, SystemExit) else None}})
print(json.dumps({{"results": results, "loaded": sorted(m for m in BLOCKED if m in sys.modules)}}))
'''


def _run_blocked(commands: list[list[str]], cwd: Path) -> dict:
    code = _BLOCKED_RUN.format(blocked=ML, commands=commands)
    done = subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True, timeout=120,
                          env={"PATH": "/usr/bin:/bin", "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1"})
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.splitlines()[-1])


def test_base_dependencies_have_no_machine_learning_stack() -> None:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    names = {dep.split("[")[0].split(">")[0].split("=")[0].split("<")[0].strip().lower() for dep in project["dependencies"]}
    assert not names & {*ML, "accelerate", "safetensors"}
    generate = {dep.split(">")[0].split("=")[0].strip().lower() for dep in project["optional-dependencies"]["generate"]}
    assert set(ML) <= generate
    assert "wai_font.ufo2ft" in tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]


def test_add_and_inspect_run_on_every_sample_font_without_torch_and_build_says_what_to_install(tmp_path: Path) -> None:
    fonts = sorted(p for p in (ROOT / "sample_fonts").iterdir() if p.suffix in {".ttf", ".otf", ".ufo", ".designspace"})
    assert len(fonts) == 8
    commands, names = [], []
    for index, font in enumerate(fonts):
        source = open_font(font)
        glyph = read_glyph(source, resolve_glyph(source, "B"))
        names.append(alternate_glyph_name(glyph.name, "bear"))
        svg = tmp_path / f"{index}.B.bear.svg"
        moved = [np.asarray(c) + [15.0, 0.0] for c in glyph.contours]
        svg.write_text(glyph_svg(moved, ascender=source.metrics.ascender, descender=source.metrics.descender,
                                 advance=glyph.advance, name=names[-1]))
        output = tmp_path / f"out{index}{font.suffix}"
        commands += [["inspect", str(font)], ["add", str(font), "--glyph", "B", "--concept", "bear",
                                              "--outline", str(svg), "-o", str(output)],
                     ["inspect", "--json", str(output)]]
    commands.append(["build", str(fonts[0]), "--concept", "bear", "--glyphs", "B"])
    ran = _run_blocked(commands, tmp_path)
    assert ran["loaded"] == []
    *font_runs, build = ran["results"]
    for run in font_runs:
        assert run["code"] == 0 and run["exception"] is None, run
    for run, name in zip(font_runs[2::3], names):
        assert [alt["name"] for alt in json.loads(run["stdout"])["alternates"]] == [name]
    assert build["code"] == 8 and build["stderr"].count("\n") == 1
    assert build["stderr"].startswith("error: `wai-font build` needs the generate extra")
    assert 'pip install -e ".[generate]" in a wai-font checkout' in build["stderr"] and "torch" in build["stderr"]
    assert "--index-url https://download.pytorch.org/whl/cpu" in build["stderr"]


def test_python_m_wai_font_runs_the_cli(tmp_path: Path) -> None:
    done = subprocess.run([sys.executable, "-m", "wai_font", "inspect", str(ROOT / "sample_fonts" / "Quicksand-Regular.ttf")],
                          cwd=tmp_path, capture_output=True, text=True, timeout=60, env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    assert done.returncode == 0 and "family:      Quicksand" in done.stdout

"""TINY, the tiny random model, is a documented command (issue 21): it writes the tests' model, a build runs on it."""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from pathlib import Path

from click.testing import CliRunner
from wai_font_cli.main import cli

from tests.test_build import shaped_names

REPO = Path(__file__).resolve().parents[1]


def weights(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*.safetensors"))}


def tiny_command(folder: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")]))}
    return subprocess.run([sys.executable, "-m", "wai_font.testing.tiny_model", str(folder)], capture_output=True,
                          text=True, env=env, timeout=300, check=False)


def test_the_readme_tiny_command_makes_the_tests_model_and_a_build_runs_on_it(tmp_path, quicksand, tiny_model_dir):
    readme = (REPO / "README.md").read_text()
    assert "python -m wai_font.testing.tiny_model TINY" in readme and "--model TINY" in readme
    made = tiny_command(tmp_path / "TINY")
    assert made.returncode == 0, made.stderr
    assert made.stdout.startswith(f"wrote {tmp_path / 'TINY'}: TINY, a tiny random Stable Diffusion")
    assert weights(tmp_path / "TINY") == weights(tiny_model_dir) and len(weights(tiny_model_dir)) == 3

    out = tmp_path / "QB-Regular.ttf"
    built = CliRunner().invoke(cli, ["build", str(quicksand), "--concept", "bear", "--glyphs", "B", "--steps", "2",
                                     "--model", str(tmp_path / "TINY"), "-o", str(out), "--quiet"])
    assert built.exit_code == 0, built.output
    assert shaped_names(out, "Bear", {"ss01": True})[0] == "B.bear"

    again = tiny_command(tmp_path / "TINY")
    assert again.returncode == 6 and again.stderr.strip().splitlines() == [
        f"error: {tmp_path / 'TINY'} exists and is not an empty folder; give a new folder for the tiny model"]

"""The console script itself: usage mistakes and library errors alike are one `error:` line and an exit code."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

SCRIPT = Path(sys.executable).with_name("wai-font")


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(SCRIPT), *args], capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize(
    "args, code, words",
    [
        (("build", "x.ttf", "--concept", "bear", "--glyphs", "B", "--steps", "0"), 2, "--steps"),
        (("build", "x.ttf", "--concept", "bear"), 2, "--glyphs"),
        (("frobnicate",), 2, "frobnicate"),
        (("build", "no-such-font.ttf", "--concept", "bear", "--glyphs", "B"), 3, "no-such-font.ttf"),
    ],
)
def test_bad_invocations_are_one_line(args, code, words):
    result = run(*args)
    assert result.returncode == code
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and words in lines[0]
    assert "Traceback" not in result.stderr and result.stdout == ""


def test_help_and_version_exit_zero():
    assert run("--help").returncode == 0
    version = run("--version")
    assert version.returncode == 0 and "wai-font" in version.stdout


def test_only_our_warnings_take_the_warning_form(monkeypatch):
    import io
    import logging

    from wai_font_cli.main import _configure_logging

    stderr = io.StringIO()
    monkeypatch.setattr(sys, "stderr", stderr)
    _configure_logging(0)
    logging.getLogger("wai_font.fontio.pens").warning("dropping an open contour")
    logging.getLogger("huggingface_hub.utils").warning("Retrying in 8s")  # it prints through its own handler
    assert stderr.getvalue() == "warning: dropping an open contour\n"


def test_a_ctrl_c_while_the_command_line_imports_is_one_line():
    # The interrupt arrives while `wai_font_cli.main` (click, fontTools, the commands) is being imported,
    # as a Ctrl-C in the first second of any command does; the console script is `wai_font_cli:run`.
    code = ("import builtins, sys\n"
            "real = builtins.__import__\n"
            "def stopped(name, *a, **k):\n"
            "    if name == 'wai_font_cli.main':\n"
            "        raise KeyboardInterrupt\n"
            "    return real(name, *a, **k)\n"
            "builtins.__import__ = stopped\n"
            "from wai_font_cli import run\n"
            "run()\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 130
    assert done.stderr.strip().splitlines() == ["error: interrupted; no font was written"]


def test_the_console_script_is_the_guarded_entry_point():
    import tomllib

    scripts = tomllib.loads((Path(__file__).resolve().parents[2] / "pyproject.toml").read_text())["project"]["scripts"]
    assert scripts == {"wai-font": "wai_font_cli:run"}
    done = subprocess.run([sys.executable, "-m", "wai_font", "--version"], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and "wai-font" in done.stdout

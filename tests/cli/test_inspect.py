"""``wai-font inspect``: text and JSON reports, on the sample fonts and on wai-font outputs."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from click.testing import CliRunner

from wai_font import __version__
from wai_font_cli.main import cli

from tests.cli import write_outline_svg


def run(*args: str | Path):
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


def test_inspect_text_smoke(quicksand: Path) -> None:
    result = run("inspect", quicksand)
    assert result.exit_code == 0, result.output
    lines = dict(line.split(":", 1) for line in result.stdout.splitlines() if not line.startswith("  "))
    assert lines["format"].strip() == "ttf (glyf)" and lines["family"].strip() == "Quicksand"
    assert lines["glyphs"].strip() == "731" and lines["variable"].strip() == "no"
    assert {"frac", "liga", "locl", "kern"} <= set(lines["features"].split())
    assert lines["free sets"].split()[0] == "ss01" and lines["alternates"].strip() == "(none)"


def test_inspect_json_shapes(cantarell: Path, inter_vf: Path) -> None:
    info = json.loads(run("inspect", cantarell, "--json").stdout)
    assert info["format"] == "otf" and info["flavor"] == "CFF"
    assert "ss01" in info["features"] and "ss01" not in info["free_stylistic_sets"]
    assert len(info["free_stylistic_sets"]) == 19 and info["alternates"] == []
    variable = json.loads(run("inspect", inter_vf, "--json").stdout)
    assert variable["is_variable"] is True and variable["axes"] == ["wght"]


def test_inspect_lists_alternates_added_before(tmp_path: Path, quicksand: Path, sample_ufo: Path) -> None:
    for source, output, tag in ((quicksand, tmp_path / "out.ttf", "ss01"), (sample_ufo, tmp_path / "out.ufo", "ss02")):
        svg = write_outline_svg(source, "B", tmp_path / "B.svg")
        assert run("add", source, "--glyph", "B", "--concept", "bear", "--outline", svg, "-o", output).exit_code == 0
        info = json.loads(run("inspect", output, "--json").stdout)
        assert info["alternates"] == [{"base": "B", "name": "B.bear", "concept": "bear", "feature_tag": tag, "salt_index": 1,
                                       "version": __version__, "candidate": 1}]
        assert tag in info["features"] and tag not in info["free_stylistic_sets"]
        text = run("inspect", output).stdout
        assert f"  B -> B.bear  concept 'bear'  {tag}  salt 1" in text.splitlines()


def test_inspect_bad_input_is_one_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.otf"
    bad.write_bytes(b"OTTO" + bytes(20))
    result = run("inspect", bad)
    assert result.exit_code == 3 and result.stdout == ""
    assert len(result.stderr.splitlines()) == 1 and result.stderr.startswith("error: ") and "bad.otf" in result.stderr


def test_help_is_fast_and_loads_no_model_code() -> None:
    script = Path(sys.executable).parent / "wai-font"
    done = subprocess.run([script, "--help"], capture_output=True, text=True, check=False, timeout=30)
    assert done.returncode == 0 and "add" in done.stdout and "inspect" in done.stdout
    probe = "import sys, wai_font_cli.main; print(sorted({'torch', 'diffusers', 'transformers'} & set(sys.modules)))"
    loaded = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert loaded.stdout.strip() == "[]"


def test_add_and_inspect_print_the_salt_index_harfbuzz_gives(tmp_path: Path) -> None:
    from tests.conftest import system_font

    roboto = system_font("/usr/share/fonts/truetype/roboto/unhinted/RobotoTTF/Roboto-Regular.ttf")
    svg = write_outline_svg(roboto, "g", tmp_path / "g.svg")
    output = tmp_path / "RobotoBear-Regular.woff2"
    result = run("add", roboto, "--glyph", "g", "--concept", "bear", "--outline", svg, "-o", output)
    assert result.exit_code == 0, result.output
    # Roboto's own salt turns g into its alternate at salt 1; ours is reached at 2.
    assert result.stdout.splitlines()[-1] == "  g -> g.bear  (ss08 'bear', salt 2)"
    assert "reach" not in result.stderr
    inspected = run("inspect", output)
    assert inspected.exit_code == 0, inspected.output
    assert "  g -> g.bear  concept 'bear'  ss08  salt 2" in inspected.stdout.splitlines()
    assert "format:      ttf (glyf)" in inspected.stdout.splitlines()


def test_add_says_when_no_feature_reaches_the_alternate(tmp_path: Path) -> None:
    from tests.conftest import system_font

    arabic = system_font("/usr/share/fonts/truetype/noto/NotoSansArabic-Regular.ttf")
    svg = write_outline_svg(arabic, "uni0647", tmp_path / "heh.svg")
    output = tmp_path / "NotoSansArabicBear-Regular.ttf"
    result = run("add", arabic, "--glyph", "uni0647", "--concept", "bear", "--outline", svg, "-o", output)
    assert result.exit_code == 0, result.output
    # Heh is always shaped to its isol/init/medi/fina forms: nothing shows uni0647.bear, and a warning says what to do.
    assert result.stdout.splitlines()[-1] == "  uni0647 -> uni0647.bear  (not reached by any feature, no salt)"
    warnings = [line for line in result.stderr.splitlines() if "uni0647" in line]
    assert len(warnings) == 1 and warnings[0].startswith("warning: uni0647 is never shown in Noto Sans Arabic Regular")
    assert warnings[0].endswith("(--glyphs uniFEE9,uniFEEA,uniFEEB,uniFEEC).")
    text = run("inspect", output).stdout
    assert "  uni0647 -> uni0647.bear  concept 'bear'  not reached by any feature  no salt" in text.splitlines()

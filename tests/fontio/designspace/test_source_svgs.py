"""An SVG ``wai-font build`` wrote from a designspace varies wherever the sources' masters go (issue 18,
items 8 and 9): added to the variable TTF fontmake compiled from those sources (recipe A on a designspace,
docs/toolchain.md), and put in by the ufo2ft filter while ``fontmake -m`` compiles them (recipe C).

The measure is the issue's: alternate over base ink at each master. The build's own written designspace,
compiled by fontmake, is what varying means here: the alternate's ink ratio at every master. A static
alternate (the default drawing everywhere) gave 2.90 / 1.01 / 0.71 from Thin to Bold on Roboto Mono.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from fontTools.pens.areaPen import AreaPen
from fontTools.ttLib import TTFont

from tests.cli.test_add import run

FLEX = Path(__file__).parents[2] / "data" / "roboto-flex"
WEIGHTS = (100, 400, 1000)
FILTER = "wai_font.ufo2ft.alternates::AlternatesFilter(alternates='{}')"
WRITER = "wai_font.ufo2ft.features::AlternatesFeatureWriter"


def _fontmake(document: Path, out: Path, *extra: str) -> Path:
    result = subprocess.run([sys.executable, "-m", "fontmake", "-m", str(document), "-o", "variable",
                             "--output-dir", str(out), *extra], capture_output=True, text=True, timeout=300, check=False)
    assert result.returncode == 0, result.stderr[-2000:]
    return next(out.glob("*.ttf"))


def _ink(font: TTFont, glyph: str, weight: float) -> float:
    pen = AreaPen(font.getGlyphSet(location={"wght": weight}))
    font.getGlyphSet(location={"wght": weight})[glyph].draw(pen)
    return abs(pen.value)


def _ratios(path: Path, alternate: str = "B.bear", base: str = "B") -> list[float]:
    font = TTFont(path)
    return [_ink(font, alternate, weight) / _ink(font, base, weight) for weight in WEIGHTS]


@pytest.fixture(scope="module")
def built(tmp_path_factory: pytest.TempPathFactory, tiny_model_dir: Path) -> dict[str, Path]:
    """Roboto Flex's sample project, B built on it (tiny model, 2 steps) with its SVG in alternates/, the
    input compiled by fontmake, and the build's own written designspace compiled by fontmake."""
    root = tmp_path_factory.mktemp("source-svgs")
    project = root / "roboto-flex"
    shutil.copytree(FLEX, project)
    document = project / "sources" / "RobotoFlex.designspace"
    output = root / "out" / "RobotoFlexBear.designspace"
    output.parent.mkdir()
    result = run("build", document, "--concept", "bear", "--glyphs", "B", "--steps", "2", "--model", tiny_model_dir,
                 "-o", output, "--preview-dir", root / "alternates", "--quiet", "--no-cache")
    assert result.exit_code == 0, result.output
    return {"root": root, "document": document, "alternates": root / "alternates",
            "svg": next((root / "alternates").glob("*.B.bear.svg")),
            "input_vf": _fontmake(document, root / "vf-input"), "built_vf": _fontmake(output, root / "vf-built")}


def test_a_designspace_builds_svg_varies_in_the_variable_ttf_fontmake_compiled_from_it(built: dict[str, Path]) -> None:
    output = built["root"] / "RobotoFlex-VF-Bear.ttf"
    result = run("add", built["input_vf"], "--glyph", "B", "--concept", "bear", "--outline", built["svg"],
                 "-o", output, "--keep-family")
    assert result.exit_code == 0, result.output
    assert "does not vary" not in result.output and "same drawing" not in result.output
    wanted = _ratios(built["built_vf"])
    got = _ratios(output)
    assert wanted[0] > 0 and all(abs(g / w - 1) < 0.02 for g, w in zip(got, wanted)), (got, wanted)


def test_the_filter_varies_the_alternate_per_master_of_a_designspace(built: dict[str, Path]) -> None:
    vf = _fontmake(built["document"], built["root"] / "vf-filter", "--filter", FILTER.format(built["alternates"]),
                   "--feature-writer", WRITER, "--feature-writer", "...")
    wanted = _ratios(built["built_vf"])
    got = _ratios(vf)
    assert all(abs(g / w - 1) < 0.01 for g, w in zip(got, wanted)), (got, wanted)

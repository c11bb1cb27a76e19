"""FontForge, the design application a Linux user has, validates the alternates as it validates their bases.

Its validation flags a spline with an extremum that has no point (0x20) even when the bulge is a hundredth
of a unit, which quadratic conversion and rounding leave wherever a handle sits a hair off level; the
cleanup levels such handles (wai_font.geometry.cleanup.level_extremum_handles). FontForge comes from
Debian's ``fontforge`` package, which ``.ci/run`` installs.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from wai_font.fontio import open_font, read_glyph
from wai_font.fontio.svg import glyph_svg
from wai_font.geometry import Outline, subdivide, target_point_count
from wai_font_cli.main import cli

OUTLINE_FLAGS = {0x2: "open contour", 0x4: "self-intersecting", 0x8: "wrong direction", 0x20: "missing extrema"}

VALIDATE = """
import json, sys, fontforge
font = fontforge.open(sys.argv[1])
print(json.dumps({name: font[name].validate(True) for name in sys.argv[2:]}))
"""


def fontforge() -> str:
    found = shutil.which("fontforge")
    if found is None:
        if os.environ.get("WAI_FONT_SYSTEM_FONTS") == "require":
            pytest.fail("fontforge is missing: install the Debian package (see .ci/run)")
        pytest.skip("fontforge is not installed (Debian package fontforge)")
    return found


def validation(font: Path, names: list[str], tmp_path: Path) -> dict[str, list[str]]:
    script = tmp_path / "validate.py"
    script.write_text(VALIDATE)
    done = subprocess.run([fontforge(), "-quiet", "-lang=py", "-script", str(script), str(font), *names],
                          capture_output=True, text=True, timeout=120, check=True)
    flags = json.loads(done.stdout.strip().splitlines()[-1])
    return {name: [text for bit, text in OUTLINE_FLAGS.items() if value & bit] for name, value in flags.items()}


def warped_svg(font_path: Path, char: str, amplitude: float, path: Path) -> Path:
    """The glyph at the optimiser's point count, smoothly warped: handles end up a hair off level."""
    import torch

    font = open_font(font_path)
    glyph = read_glyph(font, char)
    outline = Outline.from_contours(glyph.contours, dtype=torch.float64)
    pieces = [c.numpy() for c in subdivide(outline, target_point_count(char, outline)).contours()]
    warped = [c + amplitude * np.sin(c[:, ::-1] / (70.0 + amplitude)) for c in pieces]
    path.write_text(glyph_svg(warped, ascender=font.metrics.ascender, descender=font.metrics.descender,
                              advance=glyph.advance, name=f"{char}.bear"))
    return path


@pytest.mark.parametrize("fixture, chars", [("quicksand", "BgQSR"), ("cantarell", "BgQae")])
@pytest.mark.parametrize("simplify", ["0", "0.001"])
def test_alternates_validate_like_their_bases(request, fixture, chars, simplify, tmp_path) -> None:
    font_path = request.getfixturevalue(fixture)
    args = ["add", str(font_path), "--concept", "bear", "--simplify", simplify]
    for char in chars:
        args += ["--glyph", char, "--outline", str(warped_svg(font_path, char, 12.0, tmp_path / f"{char}.svg"))]
    out = tmp_path / f"Bear-Regular{font_path.suffix}"
    result = CliRunner().invoke(cli, [*args, "-o", str(out)])
    assert result.exit_code == 0, result.output
    found = validation(out, [name for char in chars for name in (char, f"{char}.bear")], tmp_path)
    for char in chars:
        assert found[f"{char}.bear"] == found[char], (char, found)

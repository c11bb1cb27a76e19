"""gftools builder end to end, with the configs docs/toolchain.md documents.

Each test copies the sample UFO and a wai-font SVG into a fresh folder, writes one of the doc's
config.yaml files there (read from the doc, so the documented recipe is the tested one), runs
`gftools builder`, and checks the font it built the way a user's software sees it: HarfBuzz reaches
the alternate by its stylistic set and by salt, the set is named after the concept, the family name
is the designer's, and OTS passes. gftools, fontmake, ninja and wai-font run as subprocesses from the
test's environment; nothing needs the network.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from fontTools.ttLib import TTFont

from wai_font.fontio import open_font

from tests.fontio.helpers import ots_passes, shape, shape_names
from tests.ufo2ft.alternates_folder import write_alternates_folder

pytest.importorskip("gftools.builder", reason="gftools is in the test extra: pip install -e '.[test]'")

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "toolchain.md"
BUILT = Path("fonts") / "ttf" / "QuicksandSample-Regular.ttf"


def doc_config(name: str) -> str:
    """The YAML block that follows ``<!-- config: NAME -->`` in docs/toolchain.md."""
    found = re.search(rf"<!-- config: {re.escape(name)} -->\s*```yaml\n(.*?)```", DOC.read_text(encoding="utf-8"), re.S)
    assert found is not None, f"docs/toolchain.md has no config {name!r}"
    return found.group(1)


def built(tmp_path: Path, sample_ufo: Path, config: str) -> tuple[Path, str]:
    """Run ``gftools builder`` with the doc's ``config`` in a foundry folder: the font it built, its log.

    The folder holds the designer's UFO and, in alternates/, what build writes for B.bear (concept bear).
    """
    root = tmp_path / "project"
    shutil.copytree(sample_ufo, root / "QuicksandSample-Regular.ufo")
    write_alternates_folder(root / "alternates", root / "QuicksandSample-Regular.ufo", "QuicksandSample-Regular")
    done = gftools_builder(root, doc_config(config))
    assert done.returncode == 0, (done.stdout + done.stderr)[-3000:]
    return root / BUILT, done.stdout


def gftools_builder(root: Path, config: str) -> subprocess.CompletedProcess:
    (root / "config.yaml").write_text(config)
    bin_dir = Path(sys.executable).parent
    # The builder's steps (fontmake, gftools-fix-font, wai-font) are found on PATH, as in a foundry's CI.
    env = {"PATH": f"{bin_dir}:/usr/bin:/bin", "OMP_NUM_THREADS": "1", "SOURCE_DATE_EPOCH": "1700000000",
           "HOME": str(root)}
    return subprocess.run([str(bin_dir / "gftools"), "builder", "config.yaml"], cwd=root, capture_output=True,
                          text=True, timeout=300, env=env)


def assert_built_font_reaches_the_alternate(font: Path, tmp_path: Path) -> None:
    passed, report = ots_passes(font, tmp_path)
    assert passed, report
    assert shape_names(font, "Bear")[0] == "uni0042"
    assert shape_names(font, "Bear", {"ss02": True})[0] == "uni0042.bear"
    assert shape_names(font, "Bear", {"salt": 1})[0] == "uni0042.bear"
    assert shape_names(font, "0", {"ss01": True}) == ["zero.slash"]  # the designer's set still works
    ttfont = TTFont(font)
    ss02 = next(r for r in ttfont["GSUB"].table.FeatureList.FeatureRecord if r.FeatureTag == "ss02")
    assert ttfont["name"].getDebugName(ss02.Feature.FeatureParams.UINameID) == "bear"
    assert ttfont["name"].getDebugName(1) == "Quicksand Sample"  # the family is the designer's
    assert ttfont["glyf"]["uni0042.bear"].numberOfContours > 0
    assert ttfont["hmtx"]["uni0042.bear"][0] == ttfont["hmtx"]["uni0042"][0]


def test_gftools_builder_with_wai_font_add_as_a_post_compile_step(tmp_path: Path, sample_ufo: Path) -> None:
    font, log = built(tmp_path, sample_ufo, "postCompile")
    assert "wai-font add build/QuicksandSample-Regular.ttf" in log
    assert_built_font_reaches_the_alternate(font, tmp_path)
    assert "B.bear" not in open_font(tmp_path / "project" / "QuicksandSample-Regular.ufo").ufo  # source untouched


def test_gftools_builder_with_the_filter_and_the_feature_writer(tmp_path: Path, sample_ufo: Path) -> None:
    font, log = built(tmp_path, sample_ufo, "filter")
    assert "AlternatesFilter" in log
    assert_built_font_reaches_the_alternate(font, tmp_path)
    # The alternate kerns as its base: B T is a class pair of the sample UFO (-15).
    advance = TTFont(font)["hmtx"]["uni0042.bear"][0]
    assert shape(font, "BT", {"ss02": True})[0][1] == shape(font, "BT")[0][1] == advance - 15

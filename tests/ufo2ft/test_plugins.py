"""wai-font as a ufo2ft plugin: the feature writer and the filter, through fontmake and both UFO object models.

A UFO written by ``wai-font add`` keeps the designer's features.fea byte for byte; fontmake compiles
it into a font whose alternate shapes by the stylistic set and salt (HarfBuzz) and passes OTS. The
filter path (the source UFO untouched, the alternates in a folder of build outputs) compiles to the
same glyphs and GSUB features.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import defcon
import numpy as np
import pytest
import ufo2ft
import ufoLib2
from fontTools.ttLib import TTFont
from ufo2ft.featureWriters import CursFeatureWriter, GdefFeatureWriter, KernFeatureWriter, MarkFeatureWriter

from wai_font.errors import OutlineFileError, OutputError
from wai_font.fontio import open_font, read_glyph
from wai_font.fontio.policy import FEATURE_WRITERS_KEY
from wai_font.fontio.svg import glyph_svg
from wai_font.fontio.ufo_writer import compile_ufo, write_ufo_alternates
from wai_font.ufo2ft.alternates import AlternatesFilter
from wai_font.ufo2ft.features import AlternatesFeatureWriter

from tests.fontio.helpers import ots_passes, shape_names

FONTMAKE = [sys.executable, "-m", "fontmake"]
FILTER = "wai_font.ufo2ft.alternates::AlternatesFilter(alternates='alternates')"
WRITER = "wai_font.ufo2ft.features::AlternatesFeatureWriter"
WRITERS = [AlternatesFeatureWriter, CursFeatureWriter, KernFeatureWriter, MarkFeatureWriter, GdefFeatureWriter]


@pytest.fixture(scope="module")
def project(tmp_path_factory: pytest.TempPathFactory, sample_ufo: Path) -> Path:
    """A foundry folder: the source UFO, an alternates folder as build writes it, and the UFO add writes."""
    root = tmp_path_factory.mktemp("project")
    shutil.copytree(sample_ufo, root / "Sample.ufo")
    source = open_font(root / "Sample.ufo")
    glyph = read_glyph(source, "B")
    contours = [np.asarray(c) * [0.9, 1.0] + [25.0, 0.0] for c in glyph.contours]
    svg = glyph_svg(contours, ascender=source.metrics.ascender, descender=source.metrics.descender,
                    advance=glyph.advance, name="B.bear")
    (root / "alternates").mkdir()
    (root / "alternates" / "SampleBear-Regular.B.bear.svg").write_text(svg)
    # The keys of build's report that the filter reads (a real report holds more).
    report = {"inputs": {"concept": "bear"}, "output": {"feature_tag": "ss02", "alternates": {"B": "B.bear"}}}
    (root / "alternates" / "SampleBear-Regular.report.json").write_text(json.dumps(report))
    done = subprocess.run([sys.executable, "-m", "wai_font", "add", "Sample.ufo", "--glyph", "B", "--concept", "bear",
                           "--outline", "alternates/SampleBear-Regular.B.bear.svg", "-o", "Bear.ufo"],
                          cwd=root, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return root


def fontmake(root: Path, *args: str) -> None:
    done = subprocess.run([*FONTMAKE, "-o", "ttf", "--overlaps-backend", "pathops", *args], cwd=root,
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]


def assert_alternate_reached(font: Path, tmp_path: Path, name: str = "uni0042.bear", base: str = "uni0042") -> None:
    assert ots_passes(font, tmp_path)[0]
    assert shape_names(font, "Bear")[0] == base
    assert shape_names(font, "Bear", {"ss02": True})[0] == name
    assert shape_names(font, "Bear", {"salt": 1})[0] == name
    assert shape_names(font, "fi0", {"ss01": True})[-1] == "zero.slash"  # the designer's set still works


def test_written_ufo_keeps_features_fea_byte_identical(project: Path, sample_ufo: Path) -> None:
    assert (project / "Bear.ufo" / "features.fea").read_bytes() == (sample_ufo / "features.fea").read_bytes()


def test_fontmake_compiles_the_written_ufo(project: Path, tmp_path: Path) -> None:
    fontmake(project, "-u", "Bear.ufo", "--output-path", str(tmp_path / "bear.ttf"))
    assert_alternate_reached(tmp_path / "bear.ttf", tmp_path)


@pytest.mark.parametrize("model", [ufoLib2.Font.open, defcon.Font], ids=["ufoLib2", "defcon"])
@pytest.mark.parametrize("compile_fn", [ufo2ft.compileTTF, ufo2ft.compileOTF], ids=["ttf", "otf"])
def test_both_object_models_compile_the_written_ufo(project: Path, tmp_path: Path, model, compile_fn) -> None:
    ufo = model(str(project / "Bear.ufo"))
    out = tmp_path / "bear.font"
    compile_fn(ufo, overlapsBackend="pathops").save(out)
    assert_alternate_reached(out, tmp_path)


def test_fontmake_filter_path_builds_the_written_ufos_glyphs_and_features(project: Path, tmp_path: Path) -> None:
    written, filtered = tmp_path / "written.ttf", tmp_path / "filtered.ttf"
    fontmake(project, "-u", "Bear.ufo", "--output-path", str(written), "--no-production-names")
    fontmake(project, "-u", "Sample.ufo", "--output-path", str(filtered), "--no-production-names",
             "--filter", FILTER, "--filter", "...", "--feature-writer", WRITER, "--feature-writer", "...")
    assert_alternate_reached(filtered, tmp_path, name="B.bear", base="B")
    assert_alternate_reached(written, tmp_path, name="B.bear", base="B")
    a, b = TTFont(written), TTFont(filtered)
    assert sorted(a.getGlyphOrder()) == sorted(b.getGlyphOrder())
    a_glyph, b_glyph = a["glyf"]["B.bear"], b["glyf"]["B.bear"]
    assert a_glyph.getCoordinates(a["glyf"])[0] == b_glyph.getCoordinates(b["glyf"])[0]
    assert a["hmtx"]["B.bear"] == b["hmtx"]["B.bear"]
    tags = [sorted(r.FeatureTag for r in f["GSUB"].table.FeatureList.FeatureRecord) for f in (a, b)]
    assert tags[0] == tags[1] == ["liga", "salt", "ss01", "ss02"]
    for font in (a, b):
        ss02 = next(r for r in font["GSUB"].table.FeatureList.FeatureRecord if r.FeatureTag == "ss02")
        assert font["name"].getDebugName(ss02.Feature.FeatureParams.UINameID) == "bear"


@pytest.mark.parametrize("model", [ufoLib2.Font.open, defcon.Font], ids=["ufoLib2", "defcon"])
def test_filter_in_both_object_models(project: Path, tmp_path: Path, model) -> None:
    ufo = model(str(project / "Sample.ufo"))
    out = tmp_path / "filtered.ttf"
    ufo2ft.compileTTF(ufo, overlapsBackend="pathops", featureWriters=WRITERS,
                      filters=[AlternatesFilter(alternates="alternates"), ...]).save(out)
    assert_alternate_reached(out, tmp_path, name="B.bear")  # public.postscriptNames is the source's: no entry
    assert "B.bear" not in model(str(project / "Sample.ufo")).keys()  # the source is untouched


def test_filter_in_the_ufo_lib_form(project: Path, tmp_path: Path) -> None:
    ufo = ufoLib2.Font.open(project / "Sample.ufo")
    ufo.lib["com.github.googlei18n.ufo2ft.filters"] = [
        {"namespace": "wai_font.ufo2ft", "name": "alternates", "kwargs": {"alternates": "alternates"}, "pre": True}]
    ufo.lib[FEATURE_WRITERS_KEY] = [{"module": "wai_font.ufo2ft.features", "class": "AlternatesFeatureWriter"},
                                    {"class": "KernFeatureWriter"}, {"class": "MarkFeatureWriter"}]
    ufo.save(project / "LibForm.ufo", overwrite=True)
    fontmake(project, "-u", "LibForm.ufo", "--output-path", str(tmp_path / "lib.ttf"))
    assert_alternate_reached(tmp_path / "lib.ttf", tmp_path, name="B.bear")


def test_a_missing_alternate_names_the_glyph_and_the_command(project: Path, tmp_path: Path) -> None:
    (tmp_path / "alternates").mkdir()
    shutil.copy(project / "alternates" / "SampleBear-Regular.report.json", tmp_path / "alternates")
    ufo = ufoLib2.Font.open(project / "Sample.ufo")
    with pytest.raises(OutlineFileError) as info:
        ufo2ft.compileTTF(ufo, featureWriters=WRITERS, filters=[AlternatesFilter(alternates=str(tmp_path / "alternates"))])
    message = str(info.value)
    assert "B.bear" in message and "wai-font build Sample.ufo --concept bear --glyphs B" in message
    assert "\n" not in message


def test_an_unloadable_feature_writer_fails_the_compile(project: Path, tmp_path: Path) -> None:
    ufo = ufoLib2.Font.open(project / "Bear.ufo")
    ufo.lib[FEATURE_WRITERS_KEY] = [{"module": "wai_font_not_installed.features", "class": "AlternatesFeatureWriter"}]
    with pytest.raises(OutputError, match="does not name wai_font.ufo2ft.features::AlternatesFeatureWriter"):
        compile_ufo(ufo, "ttf", tmp_path / "x.ttf", original_path=project / "Bear.ufo")
    ufo.lib[FEATURE_WRITERS_KEY].insert(0, {"module": "wai_font.ufo2ft.features", "class": "AlternatesFeatureWriter"})
    with pytest.raises(OutputError, match="does not load .*ModuleNotFoundError.*pip install wai-font"):
        compile_ufo(ufo, "ttf", tmp_path / "x.ttf", original_path=project / "Bear.ufo")


def test_ufo_output_written_by_add_compiles_through_wai_font(project: Path, tmp_path: Path) -> None:
    source = open_font(project / "Sample.ufo")
    contours = [np.asarray(c) + [10.0, 0.0] for c in read_glyph(source, "B").contours]
    write_ufo_alternates(source, "bear", {"B": contours}, tmp_path / "Bear.ttf")
    assert_alternate_reached(tmp_path / "Bear.ttf", tmp_path)

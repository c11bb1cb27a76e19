"""wai-font as a ufo2ft plugin: the feature writer and the filter, through fontmake and both UFO object models.

A UFO written by ``wai-font add`` keeps the designer's features.fea byte for byte; fontmake compiles
it into a font whose alternate shapes by the stylistic set, salt and aalt (HarfBuzz) and passes OTS.
The filter path (the source UFO untouched, the alternates in a folder of build outputs) compiles to the
same font: the same glyph order and production names, the same outlines, the same GSUB, GPOS and GDEF,
so the alternate kerns as its base does.
"""

from __future__ import annotations

import io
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
from wai_font.fontio.ufo.compile import compile_ufo
from wai_font.fontio.ufo.writer import write_ufo_alternates
from wai_font.ufo2ft.alternates import AlternatesFilter
from wai_font.ufo2ft.features import AlternatesFeatureWriter

from tests.fontio.helpers import kerning_mismatches, ots_passes, shape, shape_names
from tests.ufo2ft.alternates_folder import write_alternates_folder

FONTMAKE = [sys.executable, "-m", "fontmake"]
FILTER = "wai_font.ufo2ft.alternates::AlternatesFilter(alternates='alternates')"
WRITER = "wai_font.ufo2ft.features::AlternatesFeatureWriter"
WRITERS = [AlternatesFeatureWriter, CursFeatureWriter, KernFeatureWriter, MarkFeatureWriter, GdefFeatureWriter]


@pytest.fixture(scope="module")
def project(tmp_path_factory: pytest.TempPathFactory, sample_ufo: Path) -> Path:
    """A foundry folder: the source UFO, an alternates folder as build writes it, and the UFO add writes."""
    root = tmp_path_factory.mktemp("project")
    shutil.copytree(sample_ufo, root / "Sample.ufo")
    # The designer's aalt: the alternates join it (wai_font.fontio.policy.aalt_takes_alternates).
    with open(root / "Sample.ufo" / "features.fea", "a", encoding="utf-8") as fea:
        fea.write("\nfeature aalt {\n    feature ss01;\n} aalt;\n")
    write_alternates_folder(root / "alternates", root / "Sample.ufo", "SampleBear-Regular")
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
    assert shape_names(font, "Bear", {"aalt": 1})[0] == name
    assert shape_names(font, "fi0", {"ss01": True})[-1] == "zero.slash"  # the designer's set still works


def test_written_ufo_keeps_features_fea_byte_identical(project: Path) -> None:
    assert (project / "Bear.ufo" / "features.fea").read_bytes() == (project / "Sample.ufo" / "features.fea").read_bytes()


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


@pytest.fixture(scope="module")
def both_paths(project: Path, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """fontmake's font from the UFO `add` wrote, and from the source UFO with the filter and the writer."""
    out = tmp_path_factory.mktemp("both")
    written, filtered = out / "written.ttf", out / "filtered.ttf"
    fontmake(project, "-u", "Bear.ufo", "--output-path", str(written))
    fontmake(project, "-u", "Sample.ufo", "--output-path", str(filtered),
             "--filter", FILTER, "--filter", "...", "--feature-writer", WRITER, "--feature-writer", "...")
    return written, filtered


def table_xml(font: TTFont, tag: str) -> str:
    text = io.StringIO()
    font.saveXML(text, tables=[tag])
    return text.getvalue()


def feature_lookups(font: TTFont, tag: str) -> list[int]:
    table = font["GSUB"].table
    return sorted({i for r in table.FeatureList.FeatureRecord if r.FeatureTag == tag for i in r.Feature.LookupListIndex})


def test_filter_path_compiles_to_the_written_ufos_font(both_paths: tuple[Path, Path], tmp_path: Path) -> None:
    a, b = (TTFont(path) for path in both_paths)
    for path in both_paths:
        assert_alternate_reached(path, tmp_path)
    order = b.getGlyphOrder()
    assert order == a.getGlyphOrder()
    assert order[order.index("uni0042") + 1] == "uni0042.bear"  # after its base, with the production name
    a_glyph, b_glyph = a["glyf"]["uni0042.bear"], b["glyf"]["uni0042.bear"]
    assert a_glyph.getCoordinates(a["glyf"]) == b_glyph.getCoordinates(b["glyf"])
    assert a_glyph.numberOfContours == b_glyph.numberOfContours > 0
    assert a["hmtx"]["uni0042.bear"] == b["hmtx"]["uni0042.bear"]
    assert a["hmtx"]["uni0042.bear"][0] == a["hmtx"]["uni0042"][0]
    for tag in ("GSUB", "GPOS", "GDEF", "cmap", "post"):
        assert table_xml(a, tag) == table_xml(b, tag), tag
    tags = sorted(r.FeatureTag for r in b["GSUB"].table.FeatureList.FeatureRecord)
    assert tags == ["aalt", "liga", "salt", "ss01", "ss02"]
    lookups = b["GSUB"].table.LookupList.Lookup
    (salt,) = feature_lookups(b, "salt")
    assert lookups[salt].SubTable[0].alternates["uni0042"] == ["uni0042.bear"]
    (ss02,) = feature_lookups(b, "ss02")
    assert lookups[ss02].SubTable[0].mapping == {"uni0042": "uni0042.bear"}
    assert any(st.mapping.get("uni0042") == "uni0042.bear" for i in feature_lookups(b, "aalt") for st in lookups[i].SubTable)
    ss02_record = next(r for r in b["GSUB"].table.FeatureList.FeatureRecord if r.FeatureTag == "ss02")
    assert b["name"].getDebugName(ss02_record.Feature.FeatureParams.UINameID) == "bear"


def test_the_filtered_alternate_kerns_like_its_base(both_paths: tuple[Path, Path]) -> None:
    for path in both_paths:
        # Every printable ASCII partner on either side, and the combining marks: the same positions.
        assert kerning_mismatches(path, path, "B", {"ss02": True}) == []
        advance = TTFont(path)["hmtx"]["uni0042.bear"][0]
        # B A (glyph pair, -20) and B T (class pair, -15) kern the alternate as they kern B.
        assert shape(path, "BA", {"ss02": True})[0] == ("uni0042.bear", advance - 20, 0, 0)
        assert shape(path, "BT", {"ss02": True})[0] == ("uni0042.bear", advance - 15, 0, 0)
        assert shape(path, "AB", {"ss02": True})[0][1] == TTFont(path)["hmtx"]["A"][0] - 20


@pytest.mark.parametrize("model", [ufoLib2.Font.open, defcon.Font], ids=["ufoLib2", "defcon"])
def test_filter_in_both_object_models(project: Path, tmp_path: Path, model) -> None:
    ufo = model(str(project / "Sample.ufo"))
    compiled = []
    for attempt in range(2):  # a second compile of the same font object gives the same font
        out = tmp_path / f"filtered{attempt}.ttf"
        ufo2ft.compileTTF(ufo, overlapsBackend="pathops", featureWriters=WRITERS,
                          filters=[AlternatesFilter(alternates="alternates"), ...]).save(out)
        assert_alternate_reached(out, tmp_path)
        assert shape(out, "BT", {"ss02": True})[0][1] == shape(out, "BT")[0][1] != TTFont(out)["hmtx"]["uni0042"][0]
        compiled.append(TTFont(out))
    assert compiled[0].getGlyphOrder() == compiled[1].getGlyphOrder()
    assert table_xml(compiled[0], "GPOS") == table_xml(compiled[1], "GPOS")
    assert list(ufo.groups["public.kern1.B"]).count("B.bear") == 1
    assert "B.bear" not in model(str(project / "Sample.ufo")).keys()  # the source is untouched
    assert "B.bear" not in model(str(project / "Sample.ufo")).groups["public.kern1.B"]


def test_filter_in_the_ufo_lib_form(project: Path, tmp_path: Path) -> None:
    ufo = ufoLib2.Font.open(project / "Sample.ufo")
    ufo.lib["com.github.googlei18n.ufo2ft.filters"] = [
        {"namespace": "wai_font.ufo2ft", "name": "alternates", "kwargs": {"alternates": "alternates"}, "pre": True}]
    ufo.lib[FEATURE_WRITERS_KEY] = [{"module": "wai_font.ufo2ft.features", "class": "AlternatesFeatureWriter"},
                                    {"class": "KernFeatureWriter"}, {"class": "MarkFeatureWriter"}]
    ufo.save(project / "LibForm.ufo", overwrite=True)
    fontmake(project, "-u", "LibForm.ufo", "--output-path", str(tmp_path / "lib.ttf"))
    assert_alternate_reached(tmp_path / "lib.ttf", tmp_path)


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
    with pytest.raises(OutputError, match="does not load .*ModuleNotFoundError.*pip install -e . in a wai-font checkout"):
        compile_ufo(ufo, "ttf", tmp_path / "x.ttf", original_path=project / "Bear.ufo")


def test_ufo_output_written_by_add_compiles_through_wai_font(project: Path, tmp_path: Path) -> None:
    source = open_font(project / "Sample.ufo")
    contours = [np.asarray(c) + [10.0, 0.0] for c in read_glyph(source, "B").contours]
    write_ufo_alternates(source, "bear", {"B": contours}, tmp_path / "Bear.ttf")
    assert_alternate_reached(tmp_path / "Bear.ttf", tmp_path)


# fontmake run where wai_font cannot be imported (as on a build machine without it installed).
_FONTMAKE_WITHOUT_WAI_FONT = r'''
import runpy, sys

class Blocker:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] == "wai_font":
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return None

sys.meta_path.insert(0, Blocker())
sys.argv = ["fontmake", *sys.argv[1:]]
runpy.run_module("fontmake", run_name="__main__")
'''


def fontmake_without_wai_font(root: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", _FONTMAKE_WITHOUT_WAI_FONT, "-o", "ttf", "--overlaps-backend", "pathops",
                           *args], cwd=root, capture_output=True, text=True, timeout=120)


def test_without_wai_font_plain_fontmake_drops_the_features_and_the_command_line_writer_fails_loudly(
        project: Path, tmp_path: Path) -> None:
    # The hazard docs/toolchain.md describes: ufo2ft logs the lib's writer it cannot import, and compiles.
    plain = fontmake_without_wai_font(project, "-u", "Bear.ufo", "--output-path", str(tmp_path / "plain.ttf"))
    assert plain.returncode == 0, plain.stderr[-2000:]
    assert "wai_font" in plain.stderr
    features = {r.FeatureTag for r in TTFont(tmp_path / "plain.ttf")["GSUB"].table.FeatureList.FeatureRecord}
    assert "ss02" not in features and "salt" not in features
    # The workaround: name the writer on fontmake's command line, which refuses what it cannot import.
    loud = fontmake_without_wai_font(project, "-u", "Bear.ufo", "--output-path", str(tmp_path / "loud.ttf"),
                                     "--feature-writer", WRITER, "--feature-writer", "...")
    assert loud.returncode != 0
    assert "Failed to load --feature-writer" in loud.stderr and "wai_font" in loud.stderr
    assert not (tmp_path / "loud.ttf").exists()


def test_the_writer_named_in_the_lib_and_on_the_command_line_writes_once(project: Path, tmp_path: Path) -> None:
    fontmake(project, "-u", "Bear.ufo", "--output-path", str(tmp_path / "twice.ttf"),
             "--feature-writer", WRITER, "--feature-writer", "...")
    assert_alternate_reached(tmp_path / "twice.ttf", tmp_path)
    gsub = TTFont(tmp_path / "twice.ttf")["GSUB"].table
    assert sorted(r.FeatureTag for r in gsub.FeatureList.FeatureRecord) == ["aalt", "liga", "salt", "ss01", "ss02"]

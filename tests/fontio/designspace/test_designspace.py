"""Designspace sources in and out: the sample's masters read, an alternate that varies written, fontmake builds it.

The alternate is made as the optimiser makes one: the base's masters each moved by the same
displacement ``d``. What a user sees of the written family: ``fontmake -m out.designspace -o variable``
builds it, ``fontTools.varLib.interpolatable`` finds nothing wrong with the alternate, HarfBuzz reaches
it by its stylistic set at wght 400, 700 and 900, FreeType draws it heavier at 900 with its ink relative
to the base's within 10% of that at 400, OTS accepts the font, the designer's features.fea is byte for
byte the same, and the input folder is unchanged.
"""

from __future__ import annotations

import hashlib
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import ufoLib2
from click.testing import CliRunner
from fontTools.designspaceLib import DesignSpaceDocument
from fontTools.misc.fixedTools import floatToFixedToFloat
from fontTools.ttLib import TTFont

from wai_font.errors import GlyphError, InputFontError, OutputError
from wai_font.fontio import check_output_kind, inspect_font, open_font, read_glyph, write_alternates
from wai_font.fontio.designspace.reader import designspace_glyph_masters
from wai_font.fontio.designspace.writer import compatible_points
from wai_font.fontio.types import MasterOutline, VaryingOutline
from wai_font.fontio import normalize_location
from wai_font_cli.main import cli

from tests.conftest import SAMPLES
from tests.fontio.helpers import freetype_coverage, ots_passes, shape_names, warped

DESIGNSPACE = SAMPLES / "InterSample.designspace"
SOURCES = ("InterSample.designspace", "InterSample-Regular.ufo", "InterSample-Black.ufo")


def tree_digest(folder: Path, names=SOURCES) -> str:
    digest = hashlib.sha256()
    for name in names:
        path = folder / name
        files = [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file())
        for file in files:
            digest.update(str(file.relative_to(folder)).encode() + b"\0" + file.read_bytes())
    return digest.hexdigest()


def copied_sample(folder: Path) -> Path:
    """The sample designspace and its UFOs copied into ``folder`` (to break them there)."""
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copy(DESIGNSPACE, folder / DESIGNSPACE.name)
    for name in SOURCES[1:]:
        shutil.copytree(SAMPLES / name, folder / name)
    return folder / DESIGNSPACE.name


def moved_alternate(base: VaryingOutline, units_per_em: int) -> VaryingOutline:
    """The base's masters each moved by one displacement, the default's warp, as the optimiser does."""
    d = [w - c for w, c in zip(warped(base.default.contours, units_per_em, amplitude=0.04), base.default.contours)]
    return VaryingOutline(tuple(
        MasterOutline(m.location, tuple(c + dc for c, dc in zip(m.contours, d)), m.advance) for m in base.masters
    ))


def fontmake_variable(designspace: Path, out_dir: Path) -> Path:
    """``fontmake -m designspace -o variable`` run as a user runs it; the variable TTF it builds."""
    target = out_dir / f"{designspace.stem}-VF.ttf"
    done = subprocess.run(
        [sys.executable, "-m", "fontmake", "-m", str(designspace), "-o", "variable", "--output-path", str(target)],
        capture_output=True, text=True, check=False, cwd=out_dir,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return target


@pytest.fixture(scope="module")
def written(tmp_path_factory: pytest.TempPathFactory):
    """The sample with B.bear written as a varying alternate to out.designspace, and the font fontmake builds."""
    folder = tmp_path_factory.mktemp("designspace")
    before = tree_digest(SAMPLES)
    font = open_font(DESIGNSPACE)
    base = designspace_glyph_masters(font, "B")
    report = write_alternates(font, "bear", {"B": moved_alternate(base, font.metrics.units_per_em)},
                              folder / "out.designspace")
    assert tree_digest(SAMPLES) == before
    built = fontmake_variable(folder / "out.designspace", folder)
    return folder, report, built


def test_sample_designspace_opens_with_its_default_master() -> None:
    font = open_font(DESIGNSPACE)
    assert (font.format, font.flavor, font.is_variable, font.family, font.style) == (
        "designspace", "designspace", True, "Inter Sample", "Regular")
    masters = font.designspace.masters
    assert [(m.name, m.location) for m in masters] == [("master.Regular", ()), ("master.Black", (("wght", 1.0),))]
    regular = open_font(SAMPLES / "InterSample-Regular.ufo")
    assert font.metrics == regular.metrics
    default_b, ufo_b = read_glyph(font, "B"), read_glyph(regular, "B")
    assert all(np.array_equal(a, b) for a, b in zip(default_b.contours, ufo_b.contours))
    assert normalize_location(font, {"wght": 900}) == (("wght", 1.0),)
    assert normalize_location(font, {"wght": 650}) == (("wght", 0.5),)
    info = inspect_font(font)
    assert (info.format, info.is_variable, info.axes) == ("designspace", True, ("wght",))
    assert "ss01" in info.features and "ss01" not in info.free_stylistic_sets


def test_masters_of_b_are_compatible_and_the_black_is_heavier() -> None:
    font = open_font(DESIGNSPACE)
    varying = designspace_glyph_masters(font, "B")
    regular, black = varying.masters
    assert [c.shape for c in regular.contours] == [c.shape for c in black.contours]
    assert black.advance > regular.advance

    def area(contours) -> float:
        return sum(0.5 * float(np.sum(c[:, 0] * np.roll(c[:, 1], -1) - np.roll(c[:, 0], -1) * c[:, 1])) for c in contours)

    # Outer minus counters: the Black's stems are thicker, so more ink.
    assert abs(area(black.contours)) > 1.2 * abs(area(regular.contours))


def test_written_designspace_builds_an_alternate_that_varies(written, tmp_path: Path) -> None:
    from fontTools.varLib.interpolatable import test as interpolatable

    folder, report, built = written
    assert report.feature_tag == "ss02" and report.alternates == {"B": "B.bear"} and not report.warnings
    ok, log = ots_passes(built, tmp_path)
    assert ok, log
    ttfont = TTFont(built)
    weights = (400.0, 700.0, 900.0)
    glyphsets = [ttfont.getGlyphSet(location={"wght": w}) for w in weights]
    problems = interpolatable(glyphsets, glyphs=["B", "B.bear"], names=[f"wght={w:g}" for w in weights])
    assert not problems, problems
    ratios = {}
    for wght in weights:
        assert shape_names(built, "AB", {"ss02": True}, variations={"wght": wght}) == ["A", "B.bear"]
        assert shape_names(built, "AB", {"salt": 1}, variations={"wght": wght}) == ["A", "B.bear"]
        assert shape_names(built, "AB", variations={"wght": wght}) == ["A", "B"]
        assert shape_names(built, "46", {"ss01": True}, variations={"wght": wght}) == ["four.ss01", "six.ss01"]
        drawn, letter = freetype_coverage(built, "B.bear", wght), freetype_coverage(built, "B", wght)
        assert np.abs(drawn - letter).sum() > 0.02 * letter.sum(), f"the alternate is the base's drawing at {wght}"
        ratios[wght] = drawn.sum() / letter.sum()
    assert freetype_coverage(built, "B.bear", 900.0).sum() > 1.2 * freetype_coverage(built, "B.bear", 400.0).sum()
    for wght in weights:
        assert abs(ratios[wght] / ratios[400.0] - 1.0) <= 0.10, ratios
    names = ttfont["name"]
    assert names.getDebugName(1) == "Inter Sample Bear"
    assert [names.getDebugName(i.subfamilyNameID) for i in ttfont["fvar"].instances] == ["Regular", "Bold", "Black"]


def test_masters_keep_the_designers_features_and_the_document_is_relative(written) -> None:
    folder, _, _ = written
    regular = folder / "out-Regular.ufo"
    assert (regular / "features.fea").read_bytes() == (SAMPLES / "InterSample-Regular.ufo" / "features.fea").read_bytes()
    assert not (folder / "out-Black.ufo" / "features.fea").exists()
    document = DesignSpaceDocument.fromfile(folder / "out.designspace")
    assert [s.filename for s in document.sources] == ["out-Regular.ufo", "out-Black.ufo"]
    assert {s.familyName for s in document.sources} == {"Inter Sample Bear"}
    assert [(i.styleName, i.familyName, i.postScriptFontName, i.filename) for i in document.instances] == [
        (style, "Inter Sample Bear", f"InterSampleBear-{style}", f"instances/InterSampleBear-{style}.ufo")
        for style in ("Regular", "Bold", "Black")
    ]
    ufos = [ufoLib2.Font.open(folder / s.filename) for s in document.sources]
    assert ufos[0].lib["org.waifont.alternates"] == ufos[1].lib["org.waifont.alternates"]
    assert [u.info.familyName for u in ufos] == ["Inter Sample Bear"] * 2
    assert ufos[1]["B.bear"].width == ufos[1]["B"].width != ufos[0]["B"].width
    # Point types and counts agree master to master: what fontmake interpolates.
    structure = [[[p.type for p in contour] for contour in u["B.bear"]] for u in ufos]
    assert structure[0] == structure[1]
    assert [(p.x, p.y) for p in ufos[0]["B.bear"][0]] != [(p.x, p.y) for p in ufos[1]["B.bear"][0]]
    assert sorted(p.name for p in folder.iterdir() if not p.name.endswith(".ttf")) == [
        "out-Black.ufo", "out-Regular.ufo", "out.designspace"]


def test_inspect_on_the_written_designspace_lists_the_concept(written) -> None:
    folder, _, _ = written
    info = inspect_font(open_font(folder / "out.designspace"))
    assert info.family == "Inter Sample Bear" and info.axes == ("wght",)
    assert [(a.base, a.name, a.feature_tag, a.salt_index) for a in info.alternates] == [("B", "B.bear", "ss02", 1)]


def test_same_drawing_in_every_master_warns_that_it_does_not_vary(tmp_path: Path) -> None:
    font = open_font(DESIGNSPACE)
    drawing = warped(read_glyph(font, "B").contours, font.metrics.units_per_em)
    report = write_alternates(font, "bear", {"B": drawing}, tmp_path / "Static.designspace", keep_family=True)
    warning, = report.warnings
    assert "'B'" in warning and "wght" in warning and "does not" in warning
    regular, black = (ufoLib2.Font.open(tmp_path / f"Static-{style}.ufo") for style in ("Regular", "Black"))
    assert [[(p.x, p.y, p.type) for p in c] for c in regular["B.bear"]] == [
        [(p.x, p.y, p.type) for p in c] for c in black["B.bear"]]
    # keep_family: every name as the input has it.
    document = DesignSpaceDocument.fromfile(tmp_path / "Static.designspace")
    assert [i.postScriptFontName for i in document.instances] == [
        "InterSample-Regular", "InterSample-Bold", "InterSample-Black"]
    assert black.info.familyName == "Inter Sample" and black.info.postscriptFontName == "InterSample-Black"


def test_same_input_same_bytes_and_force_replaces(tmp_path: Path) -> None:
    font = open_font(DESIGNSPACE)
    alternate = moved_alternate(designspace_glyph_masters(font, "B"), font.metrics.units_per_em)
    names = ("Bear.designspace", "Bear-Regular.ufo", "Bear-Black.ufo")
    for folder in ("one", "two"):
        (tmp_path / folder).mkdir()
        write_alternates(font, "bear", {"B": alternate}, tmp_path / folder / "Bear.designspace")
    assert tree_digest(tmp_path / "one", names) == tree_digest(tmp_path / "two", names)
    with pytest.raises(OutputError, match="already exists"):
        write_alternates(font, "bear", {"B": alternate}, tmp_path / "one" / "Bear.designspace")
    # An output UFO in the way is refused too, before anything is written.
    (tmp_path / "two" / "Bear.designspace").unlink()
    with pytest.raises(OutputError, match="Bear-Regular.ufo already exists"):
        write_alternates(font, "bear", {"B": alternate}, tmp_path / "two" / "Bear.designspace")
    assert not (tmp_path / "two" / "Bear.designspace").exists()
    write_alternates(font, "cat", {"B": alternate}, tmp_path / "one" / "Bear.designspace", force=True)
    assert "B.cat" in ufoLib2.Font.open(tmp_path / "one" / "Bear-Black.ufo")
    assert sorted(p.name for p in (tmp_path / "one").iterdir()) == sorted(names)


def test_compatible_points_decide_lines_and_direction_once_for_all_masters() -> None:
    square = np.array([[0, 0], [0, 33], [0, 67], [0, 100], [33, 100], [67, 100], [100, 100], [100, 67],
                       [100, 33], [100, 0], [67, 0], [33, 0]], dtype=np.float64)  # clockwise, straight sides
    bulged = square.copy()
    bulged[4:6, 1] += 40  # the top side is a curve in this master only
    regular, black = compatible_points([[square], [bulged]], "sq")
    assert [p[2] for p in regular[0]] == [p[2] for p in black[0]]
    assert [p[2] for p in regular[0]].count("curve") == 1 and [p[2] for p in regular[0]].count("line") == 3
    signed = sum(x0 * y1 - x1 * y0 for (x0, y0, _), (x1, y1, _) in
                 zip([p for p in regular[0] if p[2]], [p for p in regular[0] if p[2]][1:] + [p for p in regular[0] if p[2]][:1]))
    assert signed > 0  # turned counter-clockwise, the UFO convention


def _incompatible_black(folder: Path) -> Path:
    path = copied_sample(folder)
    ufo = ufoLib2.Font.open(folder / "InterSample-Black.ufo")
    del ufo["B"].contours[-1]
    ufo.save(overwrite=True)
    return path


def _missing_black(folder: Path) -> Path:
    path = copied_sample(folder)
    shutil.rmtree(folder / "InterSample-Black.ufo")
    return path


def _no_default(folder: Path) -> Path:
    path = copied_sample(folder)
    path.write_text(path.read_text().replace('default="400"', 'default="500"'))
    return path


@pytest.mark.parametrize(
    "make, error, words",
    [
        (_incompatible_black, GlyphError, ["not point-compatible", "master.Black", "2 contours", "3 contours"]),
        (_missing_black, InputFontError, ["InterSample-Black.ufo", "does not exist"]),
        (_no_default, InputFontError, ["no source at the default location", "wght=500"]),
    ],
)
def test_bad_designspace_is_one_line_and_nothing_is_written(make, error, words, tmp_path: Path) -> None:
    path = make(tmp_path / "in")
    before = tree_digest(tmp_path / "in", [p.name for p in (tmp_path / "in").iterdir()])
    out = tmp_path / "out"
    out.mkdir()
    with pytest.raises(error) as raised:
        font = open_font(path)
        write_alternates(font, "bear", {"B": read_glyph(font, "B").contours}, out / "x.designspace")
    message = str(raised.value)
    assert "\n" not in message and all(w in message for w in words), message
    assert not list(out.iterdir())
    assert tree_digest(tmp_path / "in", [p.name for p in (tmp_path / "in").iterdir()]) == before
    # The command line says the same in one line.
    result = CliRunner().invoke(cli, ["inspect", str(path)] if error is InputFontError else
                                ["add", str(path), "--glyph", "B", "--concept", "bear", "--outline",
                                 str(_default_b_svg(tmp_path)), "-o", str(out / "x.designspace")])
    assert result.exit_code == error.exit_code, result.output
    lines = [line for line in result.output.splitlines() if line]
    assert len(lines) == 1 and lines[0].startswith("error: ") and words[0] in lines[0], result.output
    assert not list(out.iterdir())


def _default_b_svg(folder: Path) -> Path:
    """An SVG of the sample's default B, in wai-font's glyph frame, for `wai-font add`."""
    from wai_font.fontio.svg import glyph_svg

    font = open_font(SAMPLES / "InterSample-Regular.ufo")
    glyph = read_glyph(font, "B")
    path = folder / "B.svg"
    path.write_text(glyph_svg(glyph.contours, ascender=font.metrics.ascender, descender=font.metrics.descender,
                              advance=glyph.advance, name="B.bear"))
    return path


def test_other_output_extensions_are_refused_in_one_line() -> None:
    font = open_font(DESIGNSPACE)
    for name in ("x.ttf", "x.ufo", "x.otf"):
        with pytest.raises(OutputError, match=r"name the output \.designspace") as raised:
            check_output_kind(font, Path(name))
        assert "\n" not in str(raised.value)


def test_sample_designspace_is_what_its_script_makes(tmp_path: Path) -> None:
    import runpy

    script = runpy.run_path(str(SAMPLES / "make_sample_variable.py"))
    made = script["make_designspace"](output=tmp_path / DESIGNSPACE.name)
    assert tree_digest(made.parent) == tree_digest(SAMPLES)


def test_a_second_concept_names_the_concept_set_and_takes_the_next_set(written, tmp_path: Path) -> None:
    folder, _, _ = written
    font = open_font(folder / "out.designspace")
    report = write_alternates(font, "cat", {"B": moved_alternate(designspace_glyph_masters(font, "B"), 2816)},
                              tmp_path / "cat.designspace")
    assert (report.feature_tag, report.salt_index) == ("ss03", {"B": 2})
    again = open_font(tmp_path / "cat.designspace")
    assert again.family == "Inter Sample Bear Cat"
    assert [c.concept for c in inspect_font(again).concepts] == ["bear", "cat"]
    assert "B.bear" in again.designspace.masters[1].glyphs() and "B.cat" in again.designspace.masters[1].glyphs()


def _with_sparse_layer(folder: Path) -> Path:
    """The sample plus a sparse layer source: B alone, at wght 600, in a layer of the Regular UFO."""
    path = copied_sample(folder)
    regular_path = folder / "InterSample-Regular.ufo"
    regular, black = ufoLib2.Font.open(regular_path), ufoLib2.Font.open(folder / "InterSample-Black.ufo")
    layer = regular.newLayer("wght600")
    glyph = layer.newGlyph("B")
    glyph.width = round(0.6 * regular["B"].width + 0.4 * black["B"].width)
    pen = glyph.getPointPen()
    for light, heavy in zip(regular["B"], black["B"]):
        pen.beginPath()
        for a, b in zip(light, heavy):
            # Between the two, and a little narrower than their blend: a designer's correction there.
            pen.addPoint((round(0.6 * a.x + 0.4 * b.x) - 10, round(0.6 * a.y + 0.4 * b.y)), segmentType=a.type)
        pen.endPath()
    regular.save(overwrite=True)
    # A layer source shares the default UFO's features.fea, so ufo2ft compiles features per master and
    # needs them in every master (as Glyphs exports them): the Black gets the designer's text too.
    black.features.text = regular.features.text
    black.save(overwrite=True)
    document = DesignSpaceDocument.fromfile(path)
    source = document.newSourceDescriptor()
    source.filename, source.layerName, source.name = "InterSample-Regular.ufo", "wght600", "layer.600"
    source.location = {"Weight": 600}
    document.addSource(source)
    document.write(path)
    return path


def test_sparse_layer_source_is_a_master_and_gets_the_alternate(tmp_path: Path) -> None:
    path = _with_sparse_layer(tmp_path / "in")
    font = open_font(path)
    base = designspace_glyph_masters(font, "B")
    # 600 is 0.4 of the way from 400 to 900, stored as F2Dot14 as the built font's regions hold it.
    assert [m.location for m in base.masters] == [(), (("wght", 1.0),), (("wght", floatToFixedToFloat(0.4, 14)),)]
    # A is not in the sparse layer: it varies through the other two masters there, as varLib does (issue 18).
    assert [m.location for m in designspace_glyph_masters(font, "A").masters] == [(), (("wght", 1.0),)]
    out = tmp_path / "out"
    out.mkdir()
    write_alternates(font, "bear", {"B": moved_alternate(base, 2816)}, out / "Layered.designspace")
    written = open_font(out / "Layered.designspace")
    layer = written.designspace.masters[2].glyphs()
    assert written.designspace.masters[2].layer == "wght600" and sorted(layer.keys()) == ["B", "B.bear"]
    built = fontmake_variable(out / "Layered.designspace", out)
    from fontTools.varLib.interpolatable import test as interpolatable

    ttfont = TTFont(built)
    weights = (400.0, 600.0, 900.0)
    problems = interpolatable([ttfont.getGlyphSet(location={"wght": w}) for w in weights], glyphs=["B", "B.bear"],
                              names=[f"wght={w:g}" for w in weights])
    assert not problems, problems
    for wght in weights:
        assert shape_names(built, "B", {"ss02": True}, variations={"wght": wght}) == ["B.bear"]
    # At 600 the alternate follows the layer's correction, as the base does.
    at_600 = freetype_coverage(built, "B.bear", 600.0).sum() / freetype_coverage(built, "B", 600.0).sum()
    at_400 = freetype_coverage(built, "B.bear", 400.0).sum() / freetype_coverage(built, "B", 400.0).sum()
    assert abs(at_600 / at_400 - 1.0) <= 0.10


def test_variable_cff2_sample_is_a_real_variable_font(tmp_path: Path) -> None:
    path = SAMPLES / "InterSampleVF.otf"
    ok, log = ots_passes(path, tmp_path)
    assert ok, log
    ttfont = TTFont(path)
    assert "CFF2" in ttfont and "STAT" in ttfont and ttfont["name"].getDebugName(1) == "Inter Sample"
    assert [(a.axisTag, a.minValue, a.defaultValue, a.maxValue) for a in ttfont["fvar"].axes] == [("wght", 100, 400, 900)]
    assert len(ttfont["fvar"].instances) == 6
    assert path.stat().st_size < 100_000
    assert shape_names(path, "46", {"ss01": True}, variations={"wght": 900}) == ["four.ss01", "six.ss01"]
    thin, black = freetype_coverage(path, "B", 100.0).sum(), freetype_coverage(path, "B", 900.0).sum()
    assert black > 2 * thin


def test_an_axis_map_normalises_as_the_built_fonts_avar(tmp_path: Path) -> None:
    path = copied_sample(tmp_path / "in")
    document = DesignSpaceDocument.fromfile(path)
    document.axes[0].map = [(400, 400), (650, 500), (900, 900)]
    document.write(path)
    font = open_font(path)
    assert normalize_location(font, {"wght": 650}) == (("wght", floatToFixedToFloat(0.2, 14)),)
    assert [m.location for m in font.designspace.masters] == [(), (("wght", 1.0),)]
    built = TTFont(fontmake_variable(path, tmp_path))
    avar = {round(k, 4): round(v, 4) for k, v in built["avar"].segments["wght"].items()}
    assert avar == {-1.0: -1.0, 0.0: 0.0, 0.5: 0.2, 1.0: 1.0}


def test_dry_run_writes_nothing_and_a_failed_move_restores_the_previous_family(tmp_path: Path, monkeypatch) -> None:
    import os

    font = open_font(DESIGNSPACE)
    alternate = {"B": moved_alternate(designspace_glyph_masters(font, "B"), font.metrics.units_per_em)}
    report = write_alternates(font, "bear", alternate, tmp_path / "Bear.designspace", dry_run=True)
    assert report.alternates == {"B": "B.bear"} and not list(tmp_path.iterdir())
    write_alternates(font, "bear", alternate, tmp_path / "Bear.designspace")
    names = ("Bear.designspace", "Bear-Regular.ufo", "Bear-Black.ufo")
    before = tree_digest(tmp_path, names)
    real_replace, failed = os.replace, []

    def failing(source, target):
        # The move of the new document into place fails once (the disk filled up after the UFOs went in).
        if Path(target) == tmp_path / "Bear.designspace" and Path(source).name == "Bear.designspace" and not failed:
            failed.append(source)
            raise OSError(28, "No space left on device")
        return real_replace(source, target)

    monkeypatch.setattr(os, "replace", failing)
    with pytest.raises(OutputError, match="No space left on device"):
        write_alternates(font, "cat", alternate, tmp_path / "Bear.designspace", force=True)
    monkeypatch.undo()
    assert failed and tree_digest(tmp_path, names) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(names)

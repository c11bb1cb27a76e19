"""Writing alternates into binary fonts, checked with OTS, HarfBuzz and FreeType."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from fontTools.cffLib.CFFToCFF2 import convertCFFToCFF2
from fontTools.feaLib.builder import addOpenTypeFeaturesFromString
from fontTools.fontBuilder import FontBuilder
from fontTools.pens.basePen import NullPen
from fontTools.pens.recordingPen import RecordingPen
from fontTools.pens.ttGlyphPen import TTGlyphPen
from fontTools.ttLib import TTFont

from tests.fontio.helpers import LANGUAGES, freetype_render, kerning_mismatches, ots_passes, shape, shape_names, warped
from wai_font.errors import GlyphError, InputFontError, OutputError
from wai_font.fontio import (
    atomic_write_bytes,
    atomic_write_dir,
    inspect_font,
    open_font,
    read_glyph,
    resolve_glyph,
    write_alternates,
)
from wai_font.fontio.segments import flatten_contour, polygon_signed_area


def _alternate(font, char="B", amplitude=0.03):
    name = resolve_glyph(font, char)
    return name, warped(read_glyph(font, name).contours, font.metrics.units_per_em, amplitude)


def _write(source_path, out_dir, concept="bear", char="B", **kwargs):
    font = open_font(source_path)
    name, contours = _alternate(font, char)
    report = write_alternates(font, concept, {name: contours}, out_dir / f"{concept}-{source_path.name}", **kwargs)
    return report


@pytest.fixture(scope="module")
def outputs(tmp_path_factory, quicksand, cantarell, inter_vf):
    """Each sample font with a warped B written as the 'bear' alternate."""
    out = tmp_path_factory.mktemp("outputs")
    return {path.name: (path, _write(path, out)) for path in (quicksand, cantarell, inter_vf)}


FONTS = ["Quicksand-Regular.ttf", "Cantarell-Regular.otf", "InterSubset-Roman.var.ttf"]
EXPECTED_TAG = {"Quicksand-Regular.ttf": "ss01", "Cantarell-Regular.otf": "ss02", "InterSubset-Roman.var.ttf": "ss05"}
EXPECTED_SALT = {"Quicksand-Regular.ttf": 1, "Cantarell-Regular.otf": 2, "InterSubset-Roman.var.ttf": 2}
"""Cantarell and Inter have a salt of their own that leaves B alone: B stays B at salt 1 (issue 22)."""


@pytest.mark.parametrize("name", FONTS)
def test_output_passes_ots(outputs, name, tmp_path):
    _, report = outputs[name]
    ok, message = ots_passes(report.output, tmp_path)
    assert ok, message
    assert "WARNING" not in message


@pytest.mark.parametrize("name", FONTS)
def test_alternate_reached_by_stylistic_set_and_salt(outputs, name):
    source, report = outputs[name]
    base, alt = next(iter(report.alternates.items()))
    assert report.feature_tag == EXPECTED_TAG[name]
    salt = EXPECTED_SALT[name]
    assert report.salt_index == {base: salt}
    for language in LANGUAGES:
        assert shape_names(report.output, "Bear", language=language)[0] == base
        assert shape_names(report.output, "Bear", {report.feature_tag: True}, language=language)[0] == alt
        assert shape_names(report.output, "Bear", {"salt": salt}, language=language)[0] == alt
        if salt == 2:  # the font's own salt shapes text as it did
            assert shape_names(report.output, "Bear", {"salt": 1}, language=language) == shape_names(
                source, "Bear", {"salt": 1}, language=language)
    # Only the base glyph changes.
    assert shape_names(report.output, "Bear", {report.feature_tag: True})[1:] == shape_names(source, "Bear")[1:]


@pytest.mark.parametrize("name", FONTS)
def test_freetype_renders_alternate(outputs, name):
    source, report = outputs[name]
    base, alt = next(iter(report.alternates.items()))
    width, rows, ink = freetype_render(report.output, alt)
    assert width > 10 and rows > 10 and ink > 0
    assert (width, rows, ink) != freetype_render(source, base)


@pytest.mark.parametrize("name", FONTS)
def test_kerning_and_marks_follow_base(outputs, name):
    source, report = outputs[name]
    assert kerning_mismatches(source, report.output, "B", {report.feature_tag: True}) == []


def test_quicksand_kerning_check_is_not_vacuous(quicksand):
    kerned = [c for c in "AVTWY" if shape(quicksand, "B" + c)[0][1] != shape(quicksand, "B")[0][1]]
    assert kerned


def test_existing_features_shape_as_before(outputs, quicksand, cantarell):
    checks = {
        quicksand: [("1/2 fi", {"frac": True}), ("fi office", {"liga": True}), ("Sag", {})],
        cantarell: [("gaQ1", {"ss01": True}), ("agy1", {"salt": True}), ("1/2", {"frac": True})],
    }
    for source, cases in checks.items():
        output = outputs[source.name][1].output
        for text, features in cases:
            assert shape(output, text, features) == shape(source, text, features), (source.name, text)


def test_variable_advance_follows_base(outputs):
    _, report = outputs["InterSubset-Roman.var.ttf"]
    assert any("outlines stay the same at every axis position" in warning for warning in report.warnings)
    for weight in (100, 400, 900):
        base = shape(report.output, "B", variations={"wght": weight})[0][1]
        alt = shape(report.output, "B", {report.feature_tag: True}, variations={"wght": weight})[0][1]
        assert alt == base
    assert shape(report.output, "B", variations={"wght": 100})[0][1] != shape(report.output, "B", variations={"wght": 900})[0][1]


def test_family_is_renamed(outputs):
    ttfont = TTFont(outputs["Quicksand-Regular.ttf"][1].output)
    assert ttfont["name"].getDebugName(1) == "Quicksand Bear"
    assert ttfont["name"].getDebugName(6) == "QuicksandBear-Regular"


def test_family_name_override(quicksand, tmp_path):
    report = _write(quicksand, tmp_path, family_name="Bear Sans")
    assert TTFont(report.output)["name"].getDebugName(1) == "Bear Sans"


def test_second_concept_takes_next_set_and_salt_two(outputs, tmp_path):
    first = outputs["Quicksand-Regular.ttf"][1]
    report = _write(Path(first.output), tmp_path, "cat")
    assert report.feature_tag == "ss02" and report.salt_index == {"B": 2}
    assert shape_names(report.output, "B", {"salt": 1}) == ["B.bear"]
    assert shape_names(report.output, "B", {"salt": 2}) == ["B.cat"]
    assert shape_names(report.output, "B", {"ss01": True}) == ["B.bear"]
    assert shape_names(report.output, "B", {"ss02": True}) == ["B.cat"]
    found = {(a.name, a.concept, a.feature_tag, a.salt_index) for a in inspect_font(open_font(report.output)).alternates}
    assert found == {("B.bear", "bear", "ss01", 1), ("B.cat", "cat", "ss02", 2)}
    assert TTFont(report.output)["name"].getDebugName(1) == "Quicksand Bear Cat"  # the concept set (issue 21)


def test_same_inputs_same_bytes(quicksand, tmp_path):
    assert os.environ["SOURCE_DATE_EPOCH"] == "1700000000"  # set by conftest
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    first, second = _write(quicksand, tmp_path / "a"), _write(quicksand, tmp_path / "b")
    assert Path(first.output).read_bytes() == Path(second.output).read_bytes()


def _outer_and_hole_signs(path, glyph_name):
    font = open_font(path)
    contours = read_glyph(font, glyph_name).contours
    areas = sorted((polygon_signed_area(flatten_contour(c)) for c in contours), key=abs, reverse=True)
    return np.sign(areas[0]), {np.sign(a) for a in areas[1:]}


@pytest.mark.parametrize(("fixture", "outer_sign"), [("quicksand", -1), ("cantarell", 1)])
def test_direction_restored_from_geometry(request, tmp_path, fixture, outer_sign):
    source = request.getfixturevalue(fixture)
    font = open_font(source)
    name, contours = _alternate(font)
    flipped = [c[::-1].copy() for c in contours]  # every contour reversed, as a y-flip would leave it
    report = write_alternates(font, "bear", {name: flipped}, tmp_path / f"out{source.suffix}")
    outer, holes = _outer_and_hole_signs(report.output, "B.bear")
    assert outer == outer_sign and holes == {-outer_sign}


def test_overlaps_removed_and_cff_width_correct(cantarell, tmp_path):
    font = open_font(cantarell)
    square = np.array([[100, 0], [100, 200], [100, 400], [100, 600], [300, 600], [500, 600], [700, 600], [700, 400], [700, 200], [700, 0], [500, 0], [300, 0]], float)
    report = write_alternates(font, "boxes", {"B": [square, square + [300, 100]]}, tmp_path / "o.otf")
    out = TTFont(report.output)
    glyph = read_glyph(open_font(report.output), "B.boxes")
    assert len(glyph.contours) == 1
    char_string = out["CFF "].cff.topDictIndex[0].CharStrings["B.boxes"]
    recording = RecordingPen()
    char_string.draw(recording)
    assert all(float(v).is_integer() for _, points in recording.value for point in points for v in point)
    char_string.draw(NullPen())
    assert char_string.width == out["hmtx"]["B"][0] == out["hmtx"]["B.boxes"][0]
    assert out["hmtx"]["B.boxes"][1] == 100


def test_cff2_font(cantarell, tmp_path):
    ttfont = TTFont(cantarell)
    convertCFFToCFF2(ttfont)
    ttfont.save(tmp_path / "CantarellCFF2-Regular.otf")
    font = open_font(tmp_path / "CantarellCFF2-Regular.otf")
    assert font.flavor == "CFF2"
    name, contours = _alternate(font)
    report = write_alternates(font, "bear", {name: contours}, tmp_path / "out.otf")
    ok, message = ots_passes(report.output, tmp_path)
    assert ok, message
    assert shape_names(report.output, "Bear", {report.feature_tag: True})[:2] == ["B.bear", "e"]
    assert freetype_render(report.output, "B.bear")[2] > 0


def test_font_without_gsub(quicksand, tmp_path):
    ttfont = TTFont(quicksand)
    del ttfont["GSUB"]
    ttfont.save(tmp_path / "NoSub-Regular.ttf")
    report = _write(tmp_path / "NoSub-Regular.ttf", tmp_path)
    assert report.feature_tag == "ss01"
    gsub = TTFont(report.output)["GSUB"].table
    # B's script, and Quicksand's Greek (mu) keeps a record of its own so that it does not fall back to the
    # new latn; no DFLT, which would change how text of every other script shapes (issue 22).
    assert [r.ScriptTag for r in gsub.ScriptList.ScriptRecord] == ["grek", "latn"]
    for language in LANGUAGES:
        assert shape_names(report.output, "B", {"ss01": True}, language=language) == ["B.bear"]
    assert ots_passes(report.output, tmp_path)[0]


def test_all_stylistic_sets_taken_falls_back_to_salt(quicksand, tmp_path):
    ttfont = TTFont(quicksand)
    fea = "".join(f"feature ss{i:02d} {{ sub a by b; }} ss{i:02d};\n" for i in range(1, 21))
    addOpenTypeFeaturesFromString(ttfont, fea)
    ttfont.save(tmp_path / "Full-Regular.ttf")
    report = _write(tmp_path / "Full-Regular.ttf", tmp_path)
    assert report.feature_tag is None
    assert any("salt only" in warning for warning in report.warnings)
    assert shape_names(report.output, "B", {"salt": 1}) == ["B.bear"]
    assert shape_names(report.output, "a", {"ss03": True}) == ["b"]
    found = inspect_font(open_font(report.output)).alternates
    assert [(a.name, a.concept, a.feature_tag, a.salt_index) for a in found] == [("B.bear", "bear", None, 1)]


def _listing(directory):
    return sorted(p.name for p in directory.iterdir())


def test_bad_outputs_write_nothing(quicksand, tmp_path):
    font = open_font(quicksand)
    name, contours = _alternate(font)
    before = quicksand.read_bytes()
    with pytest.raises(OutputError, match="is the input font"):
        write_alternates(font, "bear", {name: contours}, quicksand)
    existing = tmp_path / "Existing.ttf"
    existing.write_bytes(b"old")
    with pytest.raises(OutputError, match="--force"):
        write_alternates(font, "bear", {name: contours}, existing)
    assert existing.read_bytes() == b"old" and quicksand.read_bytes() == before
    write_alternates(font, "bear", {name: contours}, existing, force=True)
    assert open_font(existing).family == "Quicksand Bear"
    assert _listing(tmp_path) == ["Existing.ttf"]


def test_bad_glyphs_write_nothing(quicksand, tmp_path):
    font = open_font(quicksand)
    name, contours = _alternate(font)
    with pytest.raises(GlyphError, match="no glyph 'nope'"):
        write_alternates(font, "bear", {"nope": contours}, tmp_path / "a.ttf")
    with pytest.raises(GlyphError, match=r"shape \(4, 2\)"):
        write_alternates(font, "bear", {name: [np.zeros((4, 2))]}, tmp_path / "a.ttf")
    first = write_alternates(font, "bear", {name: contours}, tmp_path / "Bear.ttf")
    with pytest.raises(GlyphError, match="already has a glyph 'B.bear'"):
        write_alternates(open_font(first.output), "bear", {name: contours}, tmp_path / "b.ttf")
    assert _listing(tmp_path) == ["Bear.ttf"]
    assert font.ttfont.getGlyphOrder()[-1] != "B.bear" and "B.bear" not in font.ttfont["glyf"]


def test_full_font_is_refused(tmp_path):
    names = [".notdef", "B"] + [f"g{i}" for i in range(65533)]
    builder = FontBuilder(1000, isTTF=True)
    builder.setupGlyphOrder(names)
    builder.setupCharacterMap({ord("B"): "B"})
    pen = TTGlyphPen(None)
    pen.moveTo((0, 0)); pen.lineTo((0, 500)); pen.lineTo((400, 500)); pen.closePath()
    square, empty = pen.glyph(), TTGlyphPen(None).glyph()
    builder.setupGlyf({name: square if name == "B" else empty for name in names})
    builder.setupHorizontalMetrics({name: (500, 0) for name in names})
    builder.setupHorizontalHeader(ascent=800, descent=-200)
    builder.setupNameTable({"familyName": "Full", "styleName": "Regular"})
    builder.setupOS2()
    builder.setupPost(keepGlyphNames=False)
    builder.save(tmp_path / "Full-Regular.ttf")
    font = open_font(tmp_path / "Full-Regular.ttf")
    name, contours = _alternate(font)
    with pytest.raises(InputFontError, match="65535"):
        write_alternates(font, "bear", {name: contours}, tmp_path / "out.ttf")
    assert _listing(tmp_path) == ["Full-Regular.ttf"]


def test_atomic_write_leaves_nothing_on_failure(tmp_path, monkeypatch):
    target = tmp_path / "font.ttf"
    target.write_bytes(b"previous")

    def broken_replace(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OutputError, match="No space left"):
        atomic_write_bytes(target, b"new")
    assert _listing(tmp_path) == ["font.ttf"] and target.read_bytes() == b"previous"


def test_atomic_write_dir_replaces_safely(tmp_path):
    target = tmp_path / "Out.ufo"
    target.mkdir()
    (target / "old.txt").write_text("old")

    def fail(path):
        path.mkdir()
        raise ValueError("boom")

    with pytest.raises(ValueError):
        atomic_write_dir(target, fail)
    assert _listing(tmp_path) == ["Out.ufo"] and (target / "old.txt").exists()

    def good(path):
        path.mkdir()
        (path / "new.txt").write_text("new")

    atomic_write_dir(target, good)
    assert _listing(tmp_path) == ["Out.ufo"] and _listing(target) == ["new.txt"]


def test_inspect_sample_font(cantarell):
    info = inspect_font(open_font(cantarell))
    assert info.format == "otf" and info.flavor == "CFF" and info.glyph_count == 1322
    assert "ss01" in info.features and info.free_stylistic_sets[0] == "ss02"
    assert info.alternates == ()

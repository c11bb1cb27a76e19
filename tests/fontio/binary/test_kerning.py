"""Kerning, marks and GDEF classes inherited by the alternates."""

from __future__ import annotations

from pathlib import Path

import pytest
from fontTools.ttLib import TTFont, newTable
from fontTools.ttLib.tables._k_e_r_n import KernTable_format_0

from tests.fontio.helpers import kerning_mismatches, shape, warped
from wai_font.fontio import open_font, read_glyph, write_alternates
from wai_font.fontio.binary import kerning as kerning_module


def _write(source: Path, output: Path) -> str:
    font = open_font(source)
    contours = warped(read_glyph(font, "B").contours, font.metrics.units_per_em)
    return write_alternates(font, "bear", {"B": contours}, output).output


def test_mismatches_without_inheritance_are_detected(quicksand, tmp_path, monkeypatch):
    monkeypatch.setattr("wai_font.fontio.binary.writer.inherit_positioning", lambda ttfont, pairs: [])
    output = _write(quicksand, tmp_path / "NoKern.ttf")
    assert len(kerning_mismatches(quicksand, output, "B", {"ss01": True})) >= 10


def test_class_kerning_and_marks_inherited(quicksand, tmp_path):
    output = _write(quicksand, tmp_path / "Kern.ttf")
    assert kerning_mismatches(quicksand, output, "B", {"ss01": True}) == []
    # A mark over the alternate sits where it sits over the base.
    assert shape(output, "B\u0301", {"ss01": True})[1][1:] == shape(quicksand, "B\u0301")[1][1:]
    gdef = TTFont(output)["GDEF"].table
    assert gdef.GlyphClassDef.classDefs["B.bear"] == gdef.GlyphClassDef.classDefs["B"]


def test_pair_kerning_with_alternate_on_both_sides(quicksand, tmp_path):
    output = _write(quicksand, tmp_path / "Kern.ttf")
    assert [g[1:] for g in shape(output, "BB", {"ss01": True})] == [g[1:] for g in shape(quicksand, "BB")]


def test_legacy_kern_table_inherited(quicksand, tmp_path):
    ttfont = TTFont(quicksand)
    del ttfont["GPOS"]
    kern = newTable("kern")
    kern.version = 0
    subtable = KernTable_format_0()
    subtable.version, subtable.coverage, subtable.format = 0, 1, 0
    subtable.kernTable = {("B", "A"): -120, ("V", "B"): -80}
    kern.kernTables = [subtable]
    ttfont["kern"] = kern
    ttfont.save(tmp_path / "Legacy-Regular.ttf")
    source = tmp_path / "Legacy-Regular.ttf"
    assert shape(source, "BA")[0][1] != shape(source, "B")[0][1]
    output = _write(source, tmp_path / "out.ttf")
    assert TTFont(output)["kern"].kernTables[0].kernTable[("B.bear", "A")] == -120
    for text in ("BA", "VB", "BV", "AB"):
        assert [g[1:] for g in shape(output, text, {"ss01": True})] == [g[1:] for g in shape(source, text)]


def test_inherit_positioning_copies_coverages(quicksand):
    ttfont = TTFont(quicksand)
    ttfont.ensureDecompiled()
    ttfont.setGlyphOrder(ttfont.getGlyphOrder() + ["B.bear"])
    gpos = ttfont["GPOS"].table
    before = [id(st.Coverage) for lookup in gpos.LookupList.Lookup for st in lookup.SubTable if hasattr(st, "Coverage")]
    kerning_module.inherit_positioning(ttfont, {"B": "B.bear"})
    pair_subtables = [st for lookup in gpos.LookupList.Lookup if lookup.LookupType == 2 for st in lookup.SubTable]
    assert any("B.bear" in st.Coverage.glyphs for st in pair_subtables)
    after = [id(st.Coverage) for lookup in gpos.LookupList.Lookup for st in lookup.SubTable if hasattr(st, "Coverage")]
    assert len(before) == len(after)
    for st in pair_subtables:
        glyph_ids = [ttfont.getGlyphID(g) for g in st.Coverage.glyphs]
        assert glyph_ids == sorted(glyph_ids)


@pytest.mark.parametrize("fixture", ["cantarell", "inter_vf"])
def test_other_fonts_have_no_mismatches(request, tmp_path, fixture):
    source = request.getfixturevalue(fixture)
    font = open_font(source)
    base = "uni0042" if fixture == "inter_vf" else "B"
    contours = warped(read_glyph(font, base).contours, font.metrics.units_per_em)
    report = write_alternates(font, "bear", {base: contours}, tmp_path / f"out{source.suffix}")
    assert kerning_mismatches(source, report.output, "B", {report.feature_tag: True}) == []

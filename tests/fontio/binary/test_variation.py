"""Alternates that vary in variable fonts: a glyph's masters read, a displaced copy written as gvar or CFF2.

The alternate is made the way the optimiser will make it: the base glyph's masters, each moved by the
same displacement (one counter shifted, the left stem bulged), so the alternate follows the base's own
variation. Each test looks at the written font as a user's software does: OTS, HarfBuzz at several
weights, FreeType renders at design coordinates, fontTools' interpolatable check and its instancer.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fontTools.pens.areaPen import AreaPen
import uharfbuzz as hb
from fontTools.pens.boundsPen import ControlBoundsPen
from fontTools.ttLib import TTFont, newTable
from fontTools.ttLib.tables import otTables as ot
from fontTools.varLib import interpolatable
from fontTools.varLib.varStore import VarStoreInstancer

from tests.fontio.helpers import freetype_coverage, ots_passes, shape
from wai_font.errors import ConfigError, GlyphError
from wai_font.fontio import (
    MasterOutline,
    VaryingOutline,
    normalize_location,
    open_font,
    parse_location,
    read_glyph,
    read_glyph_masters,
    write_alternates,
)

SAMPLES = Path(__file__).resolve().parents[3] / "sample_fonts"
FONTS = {"ttf": SAMPLES / "InterSubset-Roman.var.ttf", "cff2": SAMPLES / "InterSampleVF.otf"}
WEIGHTS = (100.0, 400.0, 900.0)
"""wght min, default and max of both samples."""
COUNTER_SHIFT = np.array([0.0, -25.0])
STEM_BULGE = 15.0


def displaced(outline: VaryingOutline) -> VaryingOutline:
    """Every master moved by the same displacement: B's upper counter down, its left stem's outside out."""
    masters = []
    for master in outline.masters:
        contours = [contour.copy() for contour in master.contours]
        contours[1] = contours[1] + COUNTER_SHIFT
        left = contours[0][:, 0] < 300
        contours[0][left, 0] -= STEM_BULGE
        masters.append(MasterOutline(master.location, tuple(contours), master.advance))
    return VaryingOutline(tuple(masters))


def base_name(kind: str) -> str:
    return open_font(FONTS[kind]).character_map()[ord("B")]


@pytest.fixture(scope="module", params=sorted(FONTS))
def written(request, tmp_path_factory):
    """(kind, output path, base name, alternate name, the masters written) for each flavour."""
    kind = request.param
    font = open_font(FONTS[kind])
    base = base_name(kind)
    outline = displaced(read_glyph_masters(font, base))
    output = tmp_path_factory.mktemp(kind) / f"out{FONTS[kind].suffix}"
    report = write_alternates(font, "bear", {base: outline}, output)
    assert not any("stay the same" in warning for warning in report.warnings)
    return kind, output, base, report.alternates[base], outline, report.feature_tag


@pytest.mark.parametrize("kind", sorted(FONTS))
def test_masters_of_b_are_compatible_and_the_default_is_read_glyph(kind):
    font = open_font(FONTS[kind])
    for char in "BOag":
        name = font.character_map()[ord(char)]
        outline = read_glyph_masters(font, name)
        assert [master.location for master in outline.masters] == [(), (("wght", -1.0),), (("wght", 1.0),)]
        shapes = [[contour.shape for contour in master.contours] for master in outline.masters]
        assert shapes[0] == shapes[1] == shapes[2]
        plain = read_glyph(font, name)
        assert all(np.array_equal(a, b) for a, b in zip(plain.contours, outline.default.contours))
        assert outline.default.advance == plain.advance
        # The Black master really is heavier: more enclosed area than the Thin one.
        assert abs(_area(outline.masters[2].contours)) > 1.5 * abs(_area(outline.masters[1].contours))
    advances = [master.advance for master in read_glyph_masters(font, font.character_map()[ord("B")]).masters]
    assert advances == [1832.0, 1804.0, 1880.0]  # Inter's B: HVAR (CFF2) or phantom points (gvar)


def _area(contours) -> float:
    pen = AreaPen()
    for contour in contours:
        pen.moveTo(tuple(contour[0]))
        for index in range(0, len(contour), 3):
            pen.curveTo(tuple(contour[index + 1]), tuple(contour[index + 2]), tuple(contour[(index + 3) % len(contour)]))
        pen.closePath()
    return pen.value


def test_static_font_has_one_master(quicksand):
    font = open_font(quicksand)
    outline = read_glyph_masters(font, "B")
    assert len(outline.masters) == 1 and outline.default.location == ()
    assert all(np.array_equal(a, b) for a, b in zip(read_glyph(font, "B").contours, outline.default.contours))


def test_composite_masters_follow_their_components(inter_vf):
    font = open_font(inter_vf)
    composite = next(name for name in font.glyph_names if font.ttfont["glyf"][name].isComposite()
                     and font.ttfont["gvar"].variations.get(font.ttfont["glyf"][name].components[0].glyphName))
    outline = read_glyph_masters(font, composite)
    assert len(outline.masters) == 3
    assert _area(outline.masters[2].contours) != pytest.approx(_area(outline.masters[1].contours), rel=0.05)


def test_alternate_interpolates_cleanly_at_the_masters(written):
    kind, output, base, alt, outline, _ = written
    ttfont = TTFont(output)
    locations = [dict(master.location) for master in outline.masters]
    glyphsets = [ttfont.getGlyphSet(location=location, normalized=True) for location in locations]
    problems = interpolatable.test(glyphsets, glyphs=[alt, base], names=["default", "thin", "black"], locations=locations)
    assert dict(problems) == {}


def test_interpolatable_check_catches_a_broken_master(written, tmp_path):
    # The check above has teeth: the same alternate with one master's contours swapped is flagged.
    kind, output, base, alt, outline, _ = written
    masters = list(outline.masters)
    black = masters[2]
    masters[2] = MasterOutline(black.location, (black.contours[0], black.contours[2], black.contours[1]), black.advance)
    broken = tmp_path / f"broken{output.suffix}"
    write_alternates(open_font(FONTS[kind]), "bear", {base: VaryingOutline(tuple(masters))}, broken)
    ttfont = TTFont(broken)
    locations = [dict(master.location) for master in outline.masters]
    glyphsets = [ttfont.getGlyphSet(location=location, normalized=True) for location in locations]
    assert interpolatable.test(glyphsets, glyphs=[alt], locations=locations)[alt]


def test_alternate_ink_follows_the_base_at_every_weight(written):
    kind, output, base, alt, _, _ = written
    ratios = {}
    heavy = {}
    for weight in WEIGHTS:
        base_ink = freetype_coverage(output, base, weight)
        alt_ink = freetype_coverage(output, alt, weight)
        ratios[weight] = alt_ink.sum() / base_ink.sum()
        heavy[weight] = alt_ink.sum()
        # Visibly not the base: whole pixels differ.
        assert np.abs(alt_ink - base_ink).sum() > 50, weight
    for weight in WEIGHTS:
        assert ratios[weight] == pytest.approx(ratios[400.0], rel=0.10), ratios
    assert heavy[900.0] > 3 * heavy[100.0]


def test_ots_accepts_the_varying_font(written, tmp_path):
    _, output, *_ = written
    passed, message = ots_passes(output, tmp_path)
    assert passed, message


def test_harfbuzz_reaches_the_alternate_at_every_weight_with_the_base_advance(written):
    kind, output, base, alt, _, tag = written
    for weight in WEIGHTS:
        [(plain, plain_advance, _, _)] = shape(output, "B", variations={"wght": weight})
        [(styled, styled_advance, _, _)] = shape(output, "B", {tag: True}, variations={"wght": weight})
        assert (plain, styled) == (base, alt)
        assert styled_advance == plain_advance
    assert shape(output, "B", variations={"wght": 900})[0][1] > shape(output, "B", variations={"wght": 100})[0][1]


def test_written_masters_read_back_where_they_were_given(written):
    # The deltas reproduce every master: the output's alternate at each location is the given outline
    # (CFF2 stores the cubics, so to the unit; glyf stores quadratics, so compare the enclosed area).
    kind, output, base, alt, outline, _ = written
    font = open_font(output)
    back = read_glyph_masters(font, alt)
    assert [master.location for master in back.masters] == [master.location for master in outline.masters]
    base_back = read_glyph_masters(font, base)
    for given, got, base_master in zip(outline.masters, back.masters, base_back.masters):
        assert got.advance == base_master.advance
        assert abs(_area(got.contours)) == pytest.approx(abs(_area(given.contours)), rel=0.002)
        if kind == "cff2":
            # On-curve points (a straight segment is read back with fresh handles on its chord).
            for ours, theirs in zip(got.contours, given.contours):
                assert np.array_equal(np.sort(ours[0::3], axis=0), np.sort(np.floor(theirs[0::3] + 0.5), axis=0))


def test_existing_glyphs_keep_their_outlines_and_variations(written):
    kind, output, base, *_ = written
    before, after = TTFont(FONTS[kind]), TTFont(output)
    if kind == "ttf":
        assert after["gvar"].variations[base] == before["gvar"].variations[base]
        assert after["glyf"][base].coordinates == before["glyf"][base].coordinates
    else:
        old, new = (font["CFF2"].cff.topDictIndex[0].CharStrings[base] for font in (before, after))
        old.decompile(), new.decompile()
        assert old.program == new.program


def test_cff2_store_reuses_the_matching_var_data(written):
    kind, output, *_ = written
    if kind != "cff2":
        pytest.skip("CFF2 only")
    before, after = (TTFont(path)["CFF2"].cff.topDictIndex[0].VarStore.otVarStore for path in (FONTS[kind], output))
    assert len(after.VarData) == len(before.VarData)
    assert len(after.VarRegionList.Region) == len(before.VarRegionList.Region)


def test_glyf_alternate_keeps_overlaps_flagged(written):
    kind, output, base, alt, *_ = written
    if kind != "ttf":
        pytest.skip("glyf only")
    glyph = TTFont(output)["glyf"][alt]
    assert glyph.flags[0] & 0x40  # OVERLAP_SIMPLE
    assert glyph.numberOfContours == 3


def test_lsb_map_gets_the_alternates_own_side_bearings(tmp_path):
    # A font whose HVAR maps side bearings: the alternate's row gives its left bearing at each master.
    source = TTFont(FONTS["ttf"])
    hvar = source["HVAR"].table
    hvar.LsbMap = ot.VarIdxMap()
    hvar.LsbMap.mapping = {name: 0xFFFFFFFF for name in source.getGlyphOrder()}
    with_lsb = tmp_path / "lsb.ttf"
    source.save(with_lsb)
    font = open_font(with_lsb)
    base = base_name("ttf")
    outline = displaced(read_glyph_masters(font, base))
    output = tmp_path / "out.ttf"
    alt = write_alternates(font, "bear", {base: outline}, output).alternates[base]
    ttfont = TTFont(output)
    table = ttfont["HVAR"].table
    default_lsb = ttfont["hmtx"][alt][1]
    for location in ({"wght": -1.0}, {"wght": 1.0}):
        delta = VarStoreInstancer(table.VarStore, ttfont["fvar"].axes, location)[table.LsbMap.mapping[alt]]
        glyphs = ttfont.getGlyphSet(location=location, normalized=True)
        pen = ControlBoundsPen(glyphs)
        glyphs[alt].draw(pen)
        assert default_lsb + delta == pytest.approx(pen.bounds[0], abs=1)
    passed, message = ots_passes(output, tmp_path)
    assert passed, message


def test_a_static_alternate_in_a_variable_font_still_warns(inter_vf, tmp_path):
    font = open_font(inter_vf)
    base = base_name("ttf")
    outline = displaced(read_glyph_masters(font, base))
    output = tmp_path / "out.ttf"
    report = write_alternates(font, "bear", {base: VaryingOutline(outline.masters[:1])}, output)
    assert any("stay the same at every axis position" in warning for warning in report.warnings)
    # What the varying alternate fixes: the static one stays Regular while the base turns Black.
    ratios = {weight: freetype_coverage(output, report.alternates[base], weight).sum()
              / freetype_coverage(output, base, weight).sum() for weight in (400.0, 900.0)}
    assert ratios[900.0] < 0.8 * ratios[400.0]


# Bad input ------------------------------------------------------------------------------------------


def _harfbuzz_location(path: Path, weight: float) -> tuple:
    font = hb.Font(hb.Face(path.read_bytes()))
    font.set_variations({"wght": weight})
    [value] = font.get_var_coords_normalized()
    return (("wght", value),) if value else ()


def test_location_parsing_and_normalisation(inter_vf):
    font = open_font(inter_vf)
    assert parse_location("wght=700") == {"wght": 700.0}
    assert parse_location(" wght = 250 , opsz=12") == {"wght": 250.0, "opsz": 12.0}
    assert normalize_location(font, {"wght": 900}) == (("wght", 1.0),)
    assert normalize_location(font, {}) == normalize_location(font, {"wght": 400}) == ()
    # The normalised location is the one HarfBuzz draws at.
    for weight in (100, 137, 250, 400, 555, 700, 899.5, 900):
        assert normalize_location(font, {"wght": weight}) == _harfbuzz_location(inter_vf, weight), weight


def test_location_goes_through_avar(tmp_path):
    source = TTFont(FONTS["ttf"])
    avar = newTable("avar")
    avar.segments = {"wght": {-1.0: -1.0, -0.5: -0.2, 0.0: 0.0, 0.5: 0.8, 1.0: 1.0}}
    source["avar"] = avar
    path = tmp_path / "avar.ttf"
    source.save(path)
    font = open_font(path)
    assert normalize_location(font, {"wght": 650}) == (("wght", pytest.approx(0.8, abs=1 / 16384)),)
    for weight in (120, 250, 333, 650, 777):
        assert normalize_location(font, {"wght": weight}) == _harfbuzz_location(path, weight), weight


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("opsz=12", ["location", "'opsz'", "wght"]),
        ("wght=1000", ["location", "wght=1000", "100..900"]),
        ("wght=50", ["location", "wght=50", "100..900"]),
    ],
)
def test_bad_locations_say_what_to_do(inter_vf, text, words):
    with pytest.raises(ConfigError) as caught:
        normalize_location(open_font(inter_vf), parse_location(text))
    message = str(caught.value)
    assert "\n" not in message and all(word in message for word in words), message


@pytest.mark.parametrize("text", ["wght", "wght=heavy", "wght=nan", "wght=1,wght=2", ""])
def test_malformed_location_is_one_line(text):
    with pytest.raises(ConfigError) as caught:
        parse_location(text)
    assert "\n" not in str(caught.value) and "location" in str(caught.value)


def test_location_on_a_static_font(quicksand):
    with pytest.raises(ConfigError, match="not a variable font.*leave out location"):
        normalize_location(open_font(quicksand), {"wght": 700})


@pytest.mark.parametrize("kind", sorted(FONTS))
def test_incompatible_masters_are_refused_and_nothing_is_written(kind, tmp_path):
    font = open_font(FONTS[kind])
    base = base_name(kind)
    outline = read_glyph_masters(font, base)
    black = outline.masters[2]
    cut = MasterOutline(black.location, (black.contours[0][:-3], *black.contours[1:]), black.advance)
    output = tmp_path / f"out{FONTS[kind].suffix}"
    with pytest.raises(GlyphError) as caught:
        write_alternates(font, "bear", {base: VaryingOutline((*outline.masters[:2], cut))}, output)
    assert "not point-compatible" in str(caught.value) and "\n" not in str(caught.value)
    assert not output.exists()


def test_master_outside_the_design_space_is_refused(inter_vf, tmp_path):
    font = open_font(inter_vf)
    base = base_name("ttf")
    outline = read_glyph_masters(font, base)
    stray = MasterOutline((("opsz", 1.0),), outline.masters[2].contours, outline.masters[2].advance)
    with pytest.raises(GlyphError, match="outside InterSubset-Roman.var.ttf's design space"):
        write_alternates(font, "bear", {base: VaryingOutline((*outline.masters[:2], stray))}, tmp_path / "out.ttf")


def test_varying_outline_for_a_static_font_is_refused(quicksand, tmp_path):
    font = open_font(quicksand)
    varying = displaced(read_glyph_masters(open_font(FONTS["ttf"]), base_name("ttf")))
    output = tmp_path / "out.ttf"
    with pytest.raises(GlyphError, match="not a variable font"):
        write_alternates(font, "bear", {"B": varying}, output)
    assert not output.exists()


def test_two_axes_vary_at_every_corner(tmp_path):
    # Debian's Inter (wght 100..900, slnt -10..0 with its default at the end): the B has corner masters
    # (wght and slnt together), and the composite Aring varies through its components.
    from fontTools import subset

    from tests.conftest import system_font

    full = TTFont(system_font("/usr/share/fonts/truetype/inter-vf/Inter.var.ttf"))
    options = subset.Options()
    options.layout_features = ["*"]
    options.name_IDs = ["*"]
    subsetter = subset.Subsetter(options)
    # "a" keeps a latn feature (with only B and Å the subset's latn script has no language system at all).
    subsetter.populate(text="BÅa")
    subsetter.subset(full)
    path = tmp_path / "InterTwoAxes.ttf"
    full.save(path)
    font = open_font(path)
    base = font.character_map()[ord("B")]
    outline = read_glyph_masters(font, base)
    locations = [master.location for master in outline.masters]
    assert (("slnt", -1.0), ("wght", 1.0)) in locations and (("wght", -1.0),) in locations
    aring = read_glyph_masters(font, font.character_map()[ord("Å")])
    assert len(aring.masters) > 1
    output = tmp_path / "out.ttf"
    report = write_alternates(font, "bear", {base: displaced(outline)}, output)
    alt = report.alternates[base]
    ratios = {}
    for weight in WEIGHTS:
        for slant in (-10.0, -5.0, 0.0):
            variations = {"wght": weight, "slnt": slant}
            [(styled, styled_advance, _, _)] = shape(output, "B", {report.feature_tag: True}, variations=variations)
            [(_, plain_advance, _, _)] = shape(output, "B", variations=variations)
            assert styled == alt and styled_advance == plain_advance
            ratios[weight, slant] = (freetype_coverage(output, alt, weight, slant).sum()
                                     / freetype_coverage(output, base, weight, slant).sum())
    assert all(ratio == pytest.approx(ratios[400.0, 0.0], rel=0.10) for ratio in ratios.values()), ratios
    passed, message = ots_passes(output, tmp_path)
    assert passed, message


@pytest.mark.parametrize("kind", sorted(FONTS))
def test_a_master_between_the_fonts_own_gets_its_own_region(kind, tmp_path):
    # An intermediate master (wght=650, normalised 0.5) that the base does not have: CFF2 gets new
    # regions and a VarData for them, gvar a tuple peaking there; the output draws that master there.
    font = open_font(FONTS[kind])
    base = base_name(kind)
    outline = displaced(read_glyph_masters(font, base))
    default, thin, black = outline.masters
    half = [(a + b) / 2 for a, b in zip(default.contours, black.contours)]
    half[1] = half[1] + np.array([0.0, -40.0])  # the counter dips further there only
    between = MasterOutline((("wght", 0.5),), tuple(half), (default.advance + black.advance) / 2)
    output = tmp_path / f"out{FONTS[kind].suffix}"
    report = write_alternates(font, "bear", {base: VaryingOutline((default, thin, between, black))}, output)
    alt = report.alternates[base]
    back = read_glyph_masters(open_font(output), alt)
    at_half = next(master for master in back.masters if master.location == (("wght", 0.5),))
    assert abs(_area(at_half.contours)) == pytest.approx(abs(_area(half)), rel=0.002)
    assert np.mean(at_half.contours[1][0::3], axis=0)[1] == pytest.approx(np.mean(half[1][0::3], axis=0)[1], abs=1)
    if kind == "cff2":
        before, after = (TTFont(path)["CFF2"].cff.topDictIndex[0].VarStore.otVarStore for path in (FONTS[kind], output))
        assert len(after.VarData) == len(before.VarData) + 1
        assert len(after.VarRegionList.Region) > len(before.VarRegionList.Region)
    passed, message = ots_passes(output, tmp_path)
    assert passed, message
    [(styled, _, _, _)] = shape(output, "B", {report.feature_tag: True}, variations={"wght": 650})
    assert styled == alt


@pytest.mark.parametrize("kind", ["static", "ttf"])
def test_morph_axis_masters_are_written_along_mrph(kind, quicksand, tmp_path):
    # write_alternates(morph_axis=True) adds MRPH first, so the letter twins (MRPH=-1) have an axis
    # to sit on; fontTools then draws the letter at 0, the concept at 100 and their midpoint at 50.
    from fontTools.pens.recordingPen import RecordingPen

    from wai_font.fontio.morph import with_morph

    font = open_font(quicksand if kind == "static" else FONTS["ttf"])
    base = font.character_map()[ord("B")]
    letter = read_glyph_masters(font, base)
    concept = displaced(letter)
    output = tmp_path / "morph.ttf"
    report = write_alternates(font, "bear", {base: with_morph(concept, [m.contours for m in letter.masters])}, output,
                              morph_axis=True)
    alt = report.alternates[base]

    written_font = TTFont(output)

    def points(value: float) -> np.ndarray:
        pen = RecordingPen()
        written_font.getGlyphSet(location={"MRPH": value})[alt].draw(pen)
        return np.asarray([point for _, args in pen.value for point in args], dtype=np.float64)

    zero, hundred, half = points(0), points(100), points(50)
    assert np.abs(hundred - zero).max() >= abs(COUNTER_SHIFT).max() - 1
    np.testing.assert_allclose(half, (zero + hundred) / 2, atol=1.0)
    passed, message = ots_passes(output, tmp_path)
    assert passed, message


def test_without_hvar_the_phantom_points_carry_the_advance(tmp_path):
    # No HVAR: renderers take the advance at each weight from gvar's phantom points, which the
    # alternate's tuples move to each master's advance.
    source = TTFont(FONTS["ttf"])
    del source["HVAR"]
    path = tmp_path / "nohvar.ttf"
    source.save(path)
    font = open_font(path)
    base = base_name("ttf")
    output = tmp_path / "out.ttf"
    report = write_alternates(font, "bear", {base: displaced(read_glyph_masters(font, base))}, output)
    for weight in (100.0, 250.0, 400.0, 900.0):
        [(styled, styled_advance, _, _)] = shape(output, "B", {report.feature_tag: True}, variations={"wght": weight})
        [(_, plain_advance, _, _)] = shape(output, "B", variations={"wght": weight})
        assert styled == report.alternates[base] and styled_advance == plain_advance, weight
    assert shape(output, "B", variations={"wght": 900})[0][1] == 1880

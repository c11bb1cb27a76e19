"""Opening fonts and reading glyphs as closed cubic contours."""

from __future__ import annotations

import numpy as np
import pytest
from fontTools.fontBuilder import FontBuilder
from fontTools.pens.ttGlyphPen import TTGlyphPen

from wai_font.errors import GlyphError, InputFontError
from wai_font.fontio import FontSource, open_font, read_glyph, resolve_glyph


def _signed_area(contour: np.ndarray) -> float:
    from wai_font.fontio.segments import flatten_contour, polygon_signed_area

    return polygon_signed_area(flatten_contour(contour))


def _build_ttf(path, glyphs: dict):
    """A tiny TTF: ``glyphs`` maps a name to a function drawing it into a TTGlyphPen."""
    names = [".notdef", *glyphs]
    builder = FontBuilder(1000, isTTF=True)
    builder.setupGlyphOrder(names)
    builder.setupCharacterMap({ord("a") + i: name for i, name in enumerate(glyphs)})
    drawn = {".notdef": TTGlyphPen(None).glyph()}
    for name, draw in glyphs.items():
        pen = TTGlyphPen(drawn)
        draw(pen)
        drawn[name] = pen.glyph()
    builder.setupGlyf(drawn)
    glyf = builder.font["glyf"]
    for name in names:
        glyf[name].recalcBounds(glyf)
    builder.setupHorizontalMetrics({name: (600, getattr(glyf[name], "xMin", 0)) for name in names})
    builder.setupHorizontalHeader(ascent=800, descent=-200)
    builder.setupNameTable({"familyName": "Tiny", "styleName": "Regular"})
    builder.setupOS2()
    builder.setupPost()
    builder.save(path)
    return path


def _square(pen):
    pen.moveTo((100, 0))
    pen.lineTo((100, 300))
    pen.lineTo((400, 300))
    pen.lineTo((400, 0))
    pen.closePath()


def _bowl(pen):
    pen.moveTo((0, 0))
    pen.qCurveTo((0, 200), (200, 200), (200, 0))
    pen.closePath()


def _flipped(pen):
    pen.addComponent("square", (-1, 0, 0, 1, 500, 0))


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    return open_font(
        _build_ttf(tmp_path_factory.mktemp("tiny") / "Tiny.ttf", {"square": _square, "bowl": _bowl, "flipped": _flipped})
    )


@pytest.mark.parametrize(
    ("fixture", "fmt", "flavor", "variable"),
    [("quicksand", "ttf", "glyf", False), ("cantarell", "otf", "CFF", False), ("inter_vf", "ttf", "glyf", True)],
)
def test_open_sample_fonts(request, fixture, fmt, flavor, variable):
    font = open_font(request.getfixturevalue(fixture))
    assert isinstance(font, FontSource)
    assert (font.format, font.flavor, font.is_variable) == (fmt, flavor, variable)
    assert font.ttfont is not None and font.ufo is None
    assert font.family and font.style == "Regular"
    assert font.metrics.units_per_em > 0 and font.metrics.ascender > 0 > font.metrics.descender


def test_ttf_extension_holding_cff_is_read_by_content(cantarell, tmp_path):
    renamed = tmp_path / "Cantarell.ttf"
    renamed.write_bytes(cantarell.read_bytes())
    assert open_font(renamed).flavor == "CFF"


def test_bad_inputs(tmp_path, quicksand):
    with pytest.raises(InputFontError, match="does not exist"):
        open_font(tmp_path / "missing.ttf")
    text = tmp_path / "notes.ttf"
    text.write_text("hello, not a font")
    with pytest.raises(InputFontError, match="not a usable font"):
        open_font(text)
    truncated = tmp_path / "Truncated.ttf"
    truncated.write_bytes(quicksand.read_bytes()[:60000])
    with pytest.raises(InputFontError, match="truncated"):
        open_font(truncated)
    unknown = tmp_path / "font.woff3"
    unknown.write_bytes(quicksand.read_bytes())
    with pytest.raises(InputFontError, match=r"\.ttf, \.otf, .*\.ufo"):
        open_font(unknown)


def test_resolve_glyph_forms(quicksand, inter_vf):
    font = open_font(quicksand)
    assert resolve_glyph(font, "B") == "B"
    assert resolve_glyph(font, "U+00C1") == "Aacute"
    assert resolve_glyph(font, "uni0042") == "B"
    assert resolve_glyph(font, "Aacute") == "Aacute"
    assert resolve_glyph(open_font(inter_vf), "B") == "uni0042"
    with pytest.raises(GlyphError, match=r"no glyph or character 'Ж'.*wai-font inspect"):
        resolve_glyph(font, "Ж")


def test_space_has_no_outline(quicksand):
    font = open_font(quicksand)
    with pytest.raises(GlyphError, match="'space'.*no outline"):
        read_glyph(font, resolve_glyph(font, " "))
    with pytest.raises(GlyphError, match="no glyph 'nope'"):
        read_glyph(font, "nope")


@pytest.mark.parametrize("fixture", ["quicksand", "cantarell", "inter_vf"])
def test_glyph_shapes(request, fixture):
    font = open_font(request.getfixturevalue(fixture))
    glyph = read_glyph(font, resolve_glyph(font, "B"))
    assert glyph.unicode == ord("B")
    assert glyph.advance == font.ttfont["hmtx"][glyph.name][0]
    assert len(glyph.contours) == 3
    for contour in glyph.contours:
        assert contour.dtype == np.float64 and contour.ndim == 2 and contour.shape[1] == 2
        assert contour.shape[0] % 3 == 0 and contour.shape[0] >= 6


def test_lines_become_cubics_and_closing_segment_is_dropped(tiny):
    (contour,) = read_glyph(tiny, "square").contours
    # Four sides, each one cubic; the explicit return to the start adds no zero-length segment.
    assert contour.shape == (12, 2)
    np.testing.assert_allclose(contour[1], [100, 100])
    np.testing.assert_allclose(contour[2], [100, 200])


def test_quadratic_is_raised_exactly(tiny):
    (contour,) = read_glyph(tiny, "bowl").contours
    segments = contour.reshape(-1, 3, 2)
    ends = np.roll(contour[0::3], -1, axis=0)
    # The quadratic run (0,0) (0,200) (200,200) (200,0) has an implied on-curve point at (100,200).
    np.testing.assert_allclose(segments[0][0], [0, 0])
    np.testing.assert_allclose(ends[0], [100, 200])
    cubic = np.array([segments[0][0], segments[0][1], segments[0][2], ends[0]])
    quad = np.array([[0, 0], [0, 200], [100, 200]])
    for t in np.linspace(0, 1, 7):
        b3 = (1 - t) ** 3 * cubic[0] + 3 * (1 - t) ** 2 * t * cubic[1] + 3 * (1 - t) * t**2 * cubic[2] + t**3 * cubic[3]
        b2 = (1 - t) ** 2 * quad[0] + 2 * (1 - t) * t * quad[1] + t**2 * quad[2]
        np.testing.assert_allclose(b3, b2, atol=1e-9)


def test_mirrored_component_keeps_direction(tiny):
    (square,) = read_glyph(tiny, "square").contours
    (flipped,) = read_glyph(tiny, "flipped").contours
    assert np.sign(_signed_area(flipped)) == np.sign(_signed_area(square))
    assert flipped[:, 0].min() == pytest.approx(100) and flipped[:, 0].max() == pytest.approx(400)


def test_variable_font_reads_default_location(inter_vf):
    font = open_font(inter_vf)
    default = read_glyph(font, "uni0042")
    bold = font.ttfont.getGlyphSet(location={"wght": 900})
    from fontTools.pens.boundsPen import BoundsPen

    pen = BoundsPen(bold)
    bold["uni0042"].draw(pen)
    assert max(c[:, 0].max() for c in default.contours) < pen.bounds[2]


def test_ufo_is_read(tmp_path):
    import ufoLib2

    ufo = ufoLib2.Font()
    ufo.info.familyName, ufo.info.styleName, ufo.info.unitsPerEm = "Tiny", "Bold", 1000
    glyph = ufo.newGlyph("B")
    glyph.unicodes = [0x42]
    glyph.width = 500
    _square(glyph.getPen())
    ufo.save(tmp_path / "Tiny-Bold.ufo")
    font = open_font(tmp_path / "Tiny-Bold.ufo")
    assert (font.format, font.flavor, font.family, font.style) == ("ufo", "UFO", "Tiny", "Bold")
    glyph = read_glyph(font, resolve_glyph(font, "B"))
    assert glyph.advance == 500 and glyph.contours[0].shape == (12, 2)


def test_component_bomb_is_refused_before_it_expands(tmp_path):
    import ufoLib2

    # Each level uses the one below twice: 2**25 copies of the square if drawn, 26 glyphs to check.
    ufo = ufoLib2.Font()
    ufo.info.familyName, ufo.info.unitsPerEm = "Bomb", 1000
    ufo.info.openTypeOS2WinAscent, ufo.info.openTypeOS2WinDescent = 800, 200
    _square(ufo.newGlyph("square").getPen())
    below = "square"
    for level in range(25):
        pen = ufo.newGlyph(f"level{level}").getPen()
        pen.addComponent(below, (1, 0, 0, 1, 0, 0))
        pen.addComponent(below, (1, 0, 0, 1, 10, 0))
        below = f"level{level}"
    ufo.save(tmp_path / "Bomb.ufo")
    font = open_font(tmp_path / "Bomb.ufo")
    with pytest.raises(GlyphError, match=r"'level24' in Bomb\.ufo.*expand to more than 65535 outline points"):
        read_glyph(font, "level24")
    assert len(read_glyph(font, "level3").contours) == 16  # a small tree of the same shape reads


def test_notdef_cannot_be_chosen(quicksand):
    font = open_font(quicksand)
    with pytest.raises(GlyphError, match=r"'\.notdef'.*missing-character box"):
        resolve_glyph(font, ".notdef")


def test_ufo_outline_over_the_point_limit_is_refused(tmp_path):
    import ufoLib2

    from wai_font.fontio.pens import MAX_OUTLINE_POINTS

    ufo = ufoLib2.Font()
    ufo.info.familyName, ufo.info.unitsPerEm = "Many", 1000
    glyph = ufo.newGlyph("B")
    glyph.unicodes, glyph.width = [0x42], 500
    pen = glyph.getPen()
    pen.moveTo((0, 0))
    for i in range(MAX_OUTLINE_POINTS + 1):
        pen.lineTo((i % 500, 1 + i % 7))
    pen.closePath()
    ufo.save(tmp_path / "Many.ufo")
    with pytest.raises(GlyphError, match=r"'B' in Many\.ufo has more than 65535 outline points.*MAX_OUTLINE_POINTS"):
        read_glyph(open_font(tmp_path / "Many.ufo"), "B")

"""Glyph SVG in and out: the frame, transforms, shape conversion, and the round trip to 0.01 units."""

from __future__ import annotations

import math
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pytest

from wai_font.errors import OutlineFileError
from wai_font.fontio import open_font, read_glyph
from wai_font.fontio.svg import glyph_svg, parse_transform, read_glyph_svg

SVG_NS = 'xmlns="http://www.w3.org/2000/svg"'


def _write(tmp_path: Path, body: str, name: str = "g.svg") -> Path:
    path = tmp_path / name
    path.write_text(f"<svg {SVG_NS}>{body}</svg>")
    return path


def _on_curve(contour: np.ndarray) -> np.ndarray:
    return contour[0::3]


def test_glyph_svg_smoke_is_standalone_svg() -> None:
    square = np.array([[0, 0], [30, 0], [70, 0], [100, 0], [100, 30], [100, 70], [100, 100], [50, 100], [0, 50]], float)
    text = glyph_svg([square], ascender=800, descender=-200, advance=600, name="B.bear")
    root = ElementTree.fromstring(text)
    assert root.attrib["viewBox"] == "0 0 600 1000"
    paths = root.findall("{http://www.w3.org/2000/svg}path")
    assert len(paths) == 1
    assert paths[0].attrib["fill-rule"] == "nonzero"
    assert paths[0].attrib["d"].startswith("M0 800 C30 800 70 800 100 800")


def test_read_bad_inputs_name_the_file(tmp_path: Path) -> None:
    missing = tmp_path / "missing.svg"
    not_xml = tmp_path / "not.svg"
    not_xml.write_text("this is not <svg")
    empty = _write(tmp_path, "<g><line x1='0' y1='0' x2='9' y2='9'/></g><defs><path d='M0 0L10 0L10 10Z'/></defs>", "empty.svg")
    bad_transform = _write(tmp_path, "<path transform='wobble(3)' d='M0 0L10 0L10 10Z'/>", "odd.svg")
    for path, words in ((missing, "Cannot read"), (not_xml, "not SVG"), (empty, "no <path>"), (bad_transform, "wobble")):
        with pytest.raises(OutlineFileError) as info:
            read_glyph_svg(path, ascender=800)
        assert str(path) in str(info.value) and words in str(info.value)
        assert "\n" not in str(info.value)


def test_read_shapes_are_closed_cubic_arrays(tmp_path: Path) -> None:
    path = _write(tmp_path, "<path d='M0 0 L100 0 Q100 100 0 100 Z M200 0 h50 v50'/><circle cx='0' cy='0' r='10'/>")
    contours = read_glyph_svg(path, ascender=0)
    assert len(contours) == 3
    for contour in contours:
        assert contour.dtype == np.float64 and contour.ndim == 2 and contour.shape[1] == 2
        assert len(contour) % 3 == 0 and len(contour) >= 6
    # The open subpath (no Z) is closed, as an SVG fill closes it: three sides, three segments.
    assert len(contours[1]) == 9


def test_read_frame_is_font_units_y_down_from_ascender(tmp_path: Path) -> None:
    path = _write(tmp_path, "<rect x='100' y='0' width='50' height='800'/>")
    (contour,) = read_glyph_svg(path, ascender=800)
    on = _on_curve(contour)
    assert on[:, 0].min() == 100 and on[:, 0].max() == 150
    assert on[:, 1].min() == 0 and on[:, 1].max() == 800  # SVG y=800 is the baseline


def test_read_lines_and_arcs_become_cubics_on_the_same_curve(tmp_path: Path) -> None:
    path = _write(tmp_path, "<circle cx='300' cy='300' r='100'/>")
    (contour,) = read_glyph_svg(path, ascender=1000)
    p0, c1, c2 = contour[0::3], contour[1::3], contour[2::3]
    p1 = np.roll(p0, -1, axis=0)
    t = 0.5
    mid = (1 - t) ** 3 * p0 + 3 * (1 - t) ** 2 * t * c1 + 3 * (1 - t) * t**2 * c2 + t**3 * p1
    radius = np.hypot(mid[:, 0] - 300, mid[:, 1] - 700)
    assert np.allclose(radius, 100, atol=0.1)


def test_read_applies_group_and_element_transforms(tmp_path: Path) -> None:
    body = (
        "<g transform='translate(100 0) scale(2)'>"
        "<g transform='matrix(1 0 0 1 0 10)'><rect x='0' y='0' width='10' height='20' transform='rotate(90)'/></g>"
        "</g>"
    )
    (contour,) = read_glyph_svg(_write(tmp_path, body), ascender=0)
    on = _on_curve(contour)
    # rotate(90): x in [-20, 0], y in [0, 10]; +10 in y; scale 2; +100 in x; then font y = -svg y.
    assert np.allclose(on[:, 0].min(), 60) and np.allclose(on[:, 0].max(), 100)
    assert np.allclose(on[:, 1].min(), -40) and np.allclose(on[:, 1].max(), -20)


def test_parse_transform_matches_svg_order() -> None:
    t = parse_transform("translate(10, 20) rotate(90 5 5) skewX(0) scale(2 3)")
    x, y = t.transformPoint((1, 1))
    # scale -> (2, 3); rotate 90 about (5, 5) -> (7, 2); translate -> (17, 22)
    assert math.isclose(x, 17) and math.isclose(y, 22)


def test_round_trip_real_glyph_to_hundredths(tmp_path: Path, quicksand: Path) -> None:
    font = open_font(quicksand)
    glyph = read_glyph(font, "B")
    metrics = font.metrics
    text = glyph_svg(glyph.contours, ascender=metrics.ascender, descender=metrics.descender, advance=glyph.advance, name="B")
    path = tmp_path / "B.svg"
    path.write_text(text)
    back = read_glyph_svg(path, ascender=metrics.ascender)
    assert len(back) == len(glyph.contours)
    for original, read in zip(glyph.contours, back):
        assert read.shape == original.shape
        assert np.abs(read - original).max() <= 0.005 + 1e-9


def test_round_trip_through_an_editor_transform(tmp_path: Path) -> None:
    """An editor that wraps the path in a group transform still gives the same font-unit outline."""
    contour = np.array([[10, 0], [20, 0], [40, 0], [50, 0], [50, 20], [50, 40], [50, 60], [30, 60], [10, 30]], float)
    text = glyph_svg([contour], ascender=700, descender=-300, advance=100, name="x")
    root = ElementTree.fromstring(text)
    ns = "{http://www.w3.org/2000/svg}"
    path_el = root.find(f"{ns}path")
    root.remove(path_el)
    group = ElementTree.SubElement(root, f"{ns}g", {"transform": "translate(5 -7)"})
    inner = ElementTree.SubElement(group, f"{ns}g", {"transform": "translate(-5 7)"})
    inner.append(path_el)
    file = tmp_path / "edited.svg"
    file.write_bytes(ElementTree.tostring(root))
    (back,) = read_glyph_svg(file, ascender=700)
    assert np.abs(back - contour).max() < 0.01


def test_5000_nested_groups_compose_without_recursion(tmp_path: Path) -> None:
    body = "<g transform='translate(0.01 0)'>" * 5000 + "<path d='M0 0 L100 0 L100 100 Z'/>" + "</g>" * 5000
    contours = read_glyph_svg(_write(tmp_path, body), ascender=0)
    assert len(contours) == 1
    np.testing.assert_allclose(_on_curve(contours[0])[:, 0], [50.0, 150.0, 150.0], atol=1e-6)


def test_presentation_styles_are_read_and_hidden_elements_skipped(tmp_path: Path) -> None:
    body = ("<path style='fill:#000000;stroke:none' d='M0 0 L100 0 L100 100 Z'/>"
            "<g display='none'><path d='M500 0 L600 0 L600 100 Z'/></g><style>  </style>"
            "<g style='fill:red;display:none'><path d='M700 0 L800 0 L800 100 Z'/></g>")
    contours = read_glyph_svg(_write(tmp_path, body), ascender=0)
    assert len(contours) == 1 and _on_curve(contours[0])[:, 0].max() == 100.0


@pytest.mark.parametrize(("body", "words"), [
    ("<g><use href='#a'/></g>", "has a <use> element, which wai-font does not draw; unlink the clone"),
    ("<text>B</text>", "has a <text> element, which wai-font does not draw; convert the text to paths"),
    ("<svg x='10'><path d='M0 0L9 0L9 9Z'/></svg>", "has a <svg> element"),
    ("<style>.a { fill: red }</style>", "has a CSS <style> sheet"),
    ("<g style='visibility:hidden'><path d='M0 0L9 0L9 9Z'/></g>", "a hidden (visibility) <g>"),
    ("<path d='M0 0 A1e300 1e300 0 1 1 50 50 Z'/>", "too large or too small to draw"),
    ("<path d='M0 0 L1e400 0 L5 5 Z'/>", "not a finite number"),
    ("<path transform='scale(1e300)' d='M0 0 L10 0 L5 5 Z'/>", "beyond the 32767 a font can store"),
])
def test_what_cannot_be_drawn_faithfully_is_named(tmp_path: Path, body: str, words: str) -> None:
    path = _write(tmp_path, body)
    with pytest.raises(OutlineFileError) as info:
        read_glyph_svg(path, ascender=800)
    assert str(path) in str(info.value) and words in str(info.value) and "\n" not in str(info.value)


def test_point_limit_is_named(tmp_path: Path) -> None:
    from wai_font.fontio.pens import MAX_OUTLINE_POINTS

    below = " ".join(f"L{i % 300} {i % 7}" for i in range(MAX_OUTLINE_POINTS - 10))
    assert len(read_glyph_svg(_write(tmp_path, f"<path d='M0 0 {below} Z'/>", "ok.svg"), ascender=0)) == 1
    over = " ".join(f"L{i % 300} {i % 7}" for i in range(MAX_OUTLINE_POINTS + 10))
    with pytest.raises(OutlineFileError, match=f"more than {MAX_OUTLINE_POINTS} outline points.*MAX_OUTLINE_POINTS"):
        read_glyph_svg(_write(tmp_path, f"<path d='M0 0 {over} Z'/>", "over.svg"), ascender=0)

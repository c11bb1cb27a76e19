"""``inspect_font`` on real fonts: a designer's alternates are theirs, ours are found exactly.

DejaVu Serif's salt lists ``g -> g.alt`` and Scheherazade's lists ``uni06DD.alt`` and ``uni06DD.altB``:
unencoded glyphs reached by no other feature, exactly as a salt-only run of wai-font would leave
them. Roboto has seven named stylistic sets, Cantarell one. None of them is a wai-font alternate.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from fontTools.ttLib import TTFont

from tests.conftest import system_font
from tests.fontio.helpers import shape_names, warped
from wai_font.fontio import inspect_font, open_font, read_glyph, write_alternates
from wai_font.fontio.binary.features import MARKER_PREFIX, read_markers

DEJAVU_SERIF = "/usr/share/fonts/truetype/dejavu/DejaVuSerif.ttf"
DESIGNER_ALTERNATES = [
    DEJAVU_SERIF,
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/scheherazade/Scheherazade-Regular.ttf",
    "/usr/share/fonts/truetype/roboto/unhinted/RobotoTTF/Roboto-Regular.ttf",
    "/usr/share/fonts/opentype/cantarell/Cantarell-Regular.otf",
]


def _add(path: Path, out: Path, base: str = "B", concept: str = "bear"):
    font = open_font(path)
    contours = warped(read_glyph(font, base).contours, font.metrics.units_per_em)
    return write_alternates(font, concept, {base: contours}, out)


@pytest.mark.parametrize("path", DESIGNER_ALTERNATES, ids=lambda p: Path(p).name)
def test_designer_alternates_are_not_ours(path):
    assert inspect_font(open_font(system_font(path))).alternates == ()


def test_sample_cantarell_lists_none(cantarell):
    assert inspect_font(open_font(cantarell)).alternates == ()


def test_output_lists_only_our_alternate(tmp_path):
    report = _add(system_font(DEJAVU_SERIF), tmp_path / "DejaVuSerifBear.ttf")
    found = inspect_font(open_font(report.output)).alternates
    # DejaVu Serif has a salt of its own that leaves B alone: B stays B at salt 1 (text with salt on is
    # unchanged, issue 22), and ours is salt 2.
    assert [(a.base, a.name, a.concept, a.feature_tag, a.salt_index) for a in found] == [("B", "B.bear", "bear", "ss01", 2)]
    assert shape_names(report.output, "B", {"salt": 1}) == ["B"]
    assert read_markers(TTFont(report.output)) == [("bear", ("B.bear",))]

    # A second run on DejaVu's g, whose salt list already holds the designer's g.alt: ours is salt 2.
    second = _add(Path(report.output), tmp_path / "DejaVuSerifBearCat.ttf", "g", "cat")
    found = inspect_font(open_font(second.output)).alternates
    assert [(a.name, a.concept, a.feature_tag, a.salt_index) for a in found] == [
        ("B.bear", "bear", "ss01", 2),
        ("g.cat", "cat", "ss02", 2),
    ]
    assert shape_names(second.output, "g", {"salt": 1}) == ["g.alt"]
    assert shape_names(second.output, "g", {"salt": 2}) == ["g.cat"]
    # Catalan has no salt in DejaVu Serif: there salt 1 leaves g as it was and salt 2 is ours as well.
    assert shape_names(DEJAVU_SERIF, "g", {"salt": 1}, language="ca") == ["g"]
    assert shape_names(second.output, "g", {"salt": 1}, language="ca") == ["g"]
    assert shape_names(second.output, "g", {"salt": 2}, language="ca") == ["g.cat"]


def test_marker_keeps_non_ascii_concepts_and_is_ascii(quicksand, tmp_path):
    report = _add(quicksand, tmp_path / "QuicksandOurs.ttf", concept='ours "café"')
    names = TTFont(report.output)["name"]
    (record,) = [r for r in names.names if r.toUnicode().startswith(MARKER_PREFIX)]
    assert record.toUnicode().isascii() and record.nameID >= 256
    (found,) = inspect_font(open_font(report.output)).alternates
    assert (found.name, found.concept) == ("B.ours_cafe", 'ours "café"')


def test_output_without_marker_is_not_ours(quicksand, tmp_path):
    # Only the marker says wai-font wrote a glyph: without it, the ssNN named after the concept is
    # a designer's set like any other (Heebo names its own sets "ss06" and "ss07"), and the next run renames.
    report = _add(quicksand, tmp_path / "QuicksandBear.ttf")
    ttfont = TTFont(report.output)
    ttfont["name"].names = [r for r in ttfont["name"].names if not r.toUnicode().startswith(MARKER_PREFIX)]
    ttfont.save(tmp_path / "Unmarked.ttf")
    assert inspect_font(open_font(tmp_path / "Unmarked.ttf")).alternates == ()
    second = _add(tmp_path / "Unmarked.ttf", tmp_path / "UnmarkedCat.ttf", base="g", concept="cat")
    assert TTFont(second.output)["name"].getDebugName(1) == "Quicksand Bear Cat"


@pytest.mark.parametrize("flavor", ["woff", "woff2"])
def test_web_font_output_is_inspected(quicksand, tmp_path, flavor):
    report = _add(quicksand, tmp_path / f"QuicksandBear-Regular.{flavor}")
    info = inspect_font(open_font(report.output))
    assert [(a.name, a.feature_tag, a.salt_index) for a in info.alternates] == [("B.bear", "ss01", 1)]
    assert info.family == "Quicksand Bear" and info.format == "ttf"

"""A real two-axis variable font (Debian's Inter.var.ttf: wght 100-900, slnt -10-0, named instances, STAT).

The alternate is the base's masters moved by one displacement, as a build makes it. At every corner and
the default of the design space HarfBuzz reaches it by the set with the base's advance, FreeType draws it
with the base's weight and slant, and the font's own instances, STAT and glyphs are the input's.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from fontTools.ttLib import TTFont

from tests.conftest import system_font
from tests.fontio.helpers import freetype_coverage, ots_passes, shape
from wai_font.fontio import open_font, write_alternates
from wai_font.fontio.types import MasterOutline, VaryingOutline
from wai_font.fontio import read_glyph_masters

INTER = "/usr/share/fonts/truetype/inter-vf/Inter.var.ttf"


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    path = system_font(INTER)
    source = open_font(path)
    base = read_glyph_masters(source, "uni0042")
    bump = [np.where(np.arange(len(c))[:, None] % 6 == 0, np.array([60.0, 0.0]), 0.0) for c in base.default.contours]
    moved = VaryingOutline(masters=tuple(MasterOutline(m.location, tuple(c + d for c, d in zip(m.contours, bump)),
                                                       m.advance) for m in base.masters))
    out = tmp_path_factory.mktemp("inter") / "InterBear.ttf"
    report = write_alternates(source, "bear", {"uni0042": moved}, out)
    return path, out, report


def test_the_alternate_follows_both_axes(written, tmp_path):
    source, out, report = written
    alternate, tag = report.alternates["uni0042"], report.feature_tag
    assert ots_passes(out, tmp_path)[0]
    assert not any("stay the same" in w for w in report.warnings)
    ratios = {}
    for wght, slnt in itertools.product((100.0, 400.0, 900.0), (-10.0, 0.0)):
        variations = {"wght": wght, "slnt": slnt}
        (on, on_advance, *_), = shape(out, "B", {tag: True}, variations=variations)
        (off, off_advance, *_), = shape(source, "B", {}, variations=variations)
        assert (on, off, on_advance) == (alternate, "uni0042", off_advance)
        drawn, letter = freetype_coverage(out, alternate, wght, slnt), freetype_coverage(out, "uni0042", wght, slnt)
        assert np.abs(drawn - letter).sum() > 0.01 * letter.sum()
        ratios[wght, slnt] = drawn.sum() / letter.sum()
    assert all(abs(r / ratios[400.0, 0.0] - 1) <= 0.10 for r in ratios.values()), ratios
    # slnt moves the alternate as it moves the base: its drawing at -10 is another one.
    upright, slanted = freetype_coverage(out, alternate, 400.0, 0.0), freetype_coverage(out, alternate, 400.0, -10.0)
    assert not np.array_equal(upright, slanted)


def test_instances_stat_and_other_glyphs_are_the_input_s(written):
    source, out, _ = written
    before, after = TTFont(source), TTFont(out)
    assert [(i.coordinates, i.subfamilyNameID) for i in after["fvar"].instances] == \
        [(i.coordinates, i.subfamilyNameID) for i in before["fvar"].instances]
    assert after["STAT"].compile(after) == before["STAT"].compile(before)
    assert after["glyf"]["uni0042"].compile(after["glyf"]) == before["glyf"]["uni0042"].compile(before["glyf"])
    assert after["gvar"].variations["uni0042"] == before["gvar"].variations["uni0042"]

"""Feature variations: where a variable font swaps the base for another form, the set still reaches ours.

The fixture is Inter's variable sample with a FeatureVariations ``rvrn`` rule, as fontmake builds one from
a designspace ``<rules>`` element: at wght >= 700 the B becomes an unencoded ``uni0042.heavy``. HarfBuzz
applies that before any stylistic set, so the set must map the form too; the D next to it, and the B
without the set, must shape as before at every weight.
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
from fontTools.ttLib import TTFont
from fontTools.varLib.featureVars import addFeatureVariations

from tests.fontio.helpers import ots_passes, shape_names
from wai_font.fontio import open_font, write_alternates
from wai_font.fontio import read_glyph_masters


@pytest.fixture(scope="module")
def swapping_font(inter_vf, tmp_path_factory) -> Path:
    font = TTFont(inter_vf)
    font.ensureDecompiled()  # tables read lazily would be read with the new glyph count
    form = "uni0042.heavy"
    font.setGlyphOrder(font.getGlyphOrder() + [form])
    font["glyf"][form] = copy.deepcopy(font["glyf"]["uni0042"])
    font["hmtx"][form] = font["hmtx"]["uni0042"]
    font["gvar"].variations[form] = copy.deepcopy(font["gvar"].variations["uni0042"])
    font["HVAR"].table.AdvWidthMap.mapping[form] = font["HVAR"].table.AdvWidthMap.mapping["uni0042"]
    addFeatureVariations(font, [([{"wght": (0.6, 1.0)}], {"uni0042": form})], featureTag="rvrn")
    path = tmp_path_factory.mktemp("rvrn") / "InterSwap.ttf"
    font.save(path)
    return path


def test_the_set_reaches_the_alternate_where_the_font_swaps_the_base(swapping_font, tmp_path):
    source = open_font(swapping_font)
    base = read_glyph_masters(source, "uni0042")
    out = tmp_path / "InterSwapBear.ttf"
    moved = type(base)(masters=tuple(type(m)(m.location, tuple(c + np.array([40.0, 0.0]) for c in m.contours), m.advance)
                                     for m in base.masters))
    report = write_alternates(source, "bear", {"uni0042": moved}, out)
    alternate, tag = report.alternates["uni0042"], report.feature_tag
    assert ots_passes(out, tmp_path)[0]
    for wght in (100.0, 400.0, 900.0):
        assert shape_names(out, "BD", {tag: True}, variations={"wght": wght}) == [alternate, "uni0044"]
        # Inter's own salt leaves B alone: salt 1 keeps it, ours is 2.
        assert report.salt_index == {"uni0042": 2}
        assert shape_names(out, "BD", {"salt": 2}, variations={"wght": wght})[0] == alternate
        assert shape_names(out, "BD", {}, variations={"wght": wght}) == shape_names(swapping_font, "BD", {},
                                                                                  variations={"wght": wght})
    assert shape_names(out, "B", {}, variations={"wght": 900.0}) == ["uni0042.heavy"]

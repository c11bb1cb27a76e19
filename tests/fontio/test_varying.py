"""The split plan: numpy and torch subdivision agree, and a displacement rides on every master."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from wai_font.errors import GlyphError
from wai_font.fontio import open_font, read_glyph
from wai_font.fontio.varying import apply_split_plan, carry_displacement, plan_fits, planned_structure, stroke_weight
from wai_font.fontio.types import MasterOutline, VaryingOutline
from wai_font.geometry import Outline, split_plan, subdivide


def _glyph(quicksand, char: str):
    font = open_font(quicksand)
    return read_glyph(font, font.character_map()[ord(char)])


def test_numpy_plan_matches_torch_subdivision(quicksand):
    glyph = _glyph(quicksand, "B")
    outline = Outline.from_contours(list(glyph.contours), device=torch.device("cpu"))
    plan = split_plan(outline, 120)
    split = subdivide(outline, 120)
    assert plan_fits(glyph.contours, plan)
    assert sum(planned_structure(plan)) * 3 == split.num_points == 120
    by_numpy = np.concatenate(apply_split_plan(glyph.contours, plan))
    np.testing.assert_allclose(by_numpy, split.points.numpy(), atol=1e-9)


def test_displacement_carried_onto_each_master(quicksand):
    glyph = _glyph(quicksand, "O")
    outline = Outline.from_contours(list(glyph.contours), device=torch.device("cpu"))
    plan = split_plan(outline, 100)
    heavy = tuple(c * 1.1 for c in glyph.contours)  # a stand-in second master, same structure
    base = VaryingOutline(masters=(MasterOutline((), glyph.contours, 600.0),
                                   MasterOutline((("wght", 1.0),), heavy, 640.0)))
    optimised = [c + np.array([5.0, -3.0]) for c in apply_split_plan(glyph.contours, plan)]
    varying = carry_displacement(base, glyph.contours, optimised, plan, "O")
    default, bold = varying.masters
    np.testing.assert_allclose(np.concatenate(default.contours), np.concatenate(optimised))
    # A master 1.1 times as large has strokes 1.1 times as heavy: the displacement grows with them.
    expected = np.concatenate(apply_split_plan(heavy, plan)) + 1.1 * np.array([5.0, -3.0])
    np.testing.assert_allclose(np.concatenate(bold.contours), expected)
    assert bold.advance == 640.0 and bold.location == (("wght", 1.0),)


def test_an_outline_of_another_structure_cannot_carry(quicksand):
    glyph = _glyph(quicksand, "O")
    plan = split_plan(Outline.from_contours(list(glyph.contours), device=torch.device("cpu")), 100)
    base = VaryingOutline(masters=(MasterOutline((), glyph.contours, 600.0),))
    with pytest.raises(GlyphError, match="split plan"):
        carry_displacement(base, glyph.contours, glyph.contours, plan, "O")


def test_stroke_weight_of_a_bar_is_its_width():
    bar = np.array([[0, 0], [0, 300], [0, 700], [0, 1000], [30, 1000], [70, 1000], [100, 1000], [100, 700],
                    [100, 300], [100, 0], [70, 0], [30, 0]], dtype=np.float64)
    assert stroke_weight([bar]) == pytest.approx(100.0 * 1000 / 1100, rel=1e-6)  # ends count in the length

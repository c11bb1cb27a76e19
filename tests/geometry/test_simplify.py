"""wai_font.geometry.simplify: fewer segments, the drawing kept within the tolerance, on real glyphs."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
import torch
from shapely.geometry import LineString

from wai_font.fontio import open_font, read_glyph
from wai_font.fontio.segments import cubic_segments, flatten_contour, is_line
from wai_font.geometry import Outline, merge_collinear_lines, subdivide, target_point_count
from wai_font.geometry.simplify import fit_run, simplify_contours


def subdivided(font_path, name: str, jitter: float = 0.0) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """The glyph as read, and split to the optimiser's point count (exact pieces of the same curves)."""
    glyph = read_glyph(open_font(font_path), name)
    outline = Outline.from_contours(glyph.contours, dtype=torch.float64)
    pieces = [c.numpy() for c in subdivide(outline, target_point_count(name, outline)).contours()]
    rng = np.random.default_rng(0)
    return list(glyph.contours), [p + rng.normal(0.0, jitter, p.shape) for p in pieces]


def deviation(a: np.ndarray, b: np.ndarray) -> float:
    """Hausdorff distance between two closed contours, flattened finely."""
    ring = lambda c: LineString(np.vstack([flatten_contour(c, 64), c[:1]]))  # noqa: E731
    return float(shapely.hausdorff_distance(ring(a), ring(b), densify=0.05))


@pytest.mark.parametrize("font, name", [("quicksand", "g"), ("quicksand", "S"), ("cantarell", "Q"), ("cantarell", "B")])
def test_subdivided_glyph_goes_back_towards_its_drawing(request, font, name) -> None:
    original, pieces = subdivided(request.getfixturevalue(font), name)
    pieces = merge_collinear_lines(pieces)  # straight runs are cleanup's job, as in the writers' pipeline
    simple = simplify_contours(pieces, 0.5)
    segments = lambda contours: sum(len(c) // 3 for c in contours)  # noqa: E731
    assert segments(simple) < segments(pieces)
    assert segments(simple) <= segments(original) + 2
    for before, after in zip(pieces, simple):
        assert deviation(before, after) <= 0.5 + 1e-6
        # Every on-curve point kept is an original one, the start point first.
        kept = after[0::3]
        assert np.array_equal(kept[0], before[0])
        assert all(np.isclose(before[0::3], point).all(axis=1).any() for point in kept)


def test_jittered_outline_within_tolerance_and_shorter(quicksand) -> None:
    _, pieces = subdivided(quicksand, "g", jitter=0.3)
    simple = simplify_contours(pieces, 1.0)
    assert sum(len(c) for c in simple) < 0.85 * sum(len(c) for c in pieces)
    assert max(deviation(a, b) for a, b in zip(pieces, simple)) <= 1.0 + 1e-6


def test_lines_are_never_merged(quicksand) -> None:
    square = np.array([[0, 0], [0, 33], [0, 66], [0, 100], [33, 100], [66, 100], [100, 100], [100, 66],
                       [100, 33], [100, 0], [66, 0], [33, 0]], dtype=float)
    assert np.array_equal(simplify_contours([square], 5.0)[0], square)
    _, pieces = subdivided(quicksand, "B")
    lines = lambda contours: sum(is_line(*s) for c in contours for s in cubic_segments(c))  # noqa: E731
    assert lines(simplify_contours(pieces, 1.0)) == lines(pieces)


def test_a_corner_is_kept() -> None:
    # Two quarter arcs meeting at a right angle: one cubic cannot draw both.
    k = 4 / 3 * (np.sqrt(2) - 1) * 100
    run = np.array([[[0, 0], [0, k], [100 - k, 100], [100, 100]], [[100, 100], [100 + k, 100], [200, k], [200, 0]]])
    assert fit_run(run, 1.0) is None
    half = np.array([[[0, 0], [30, 10], [70, 10], [100, 0]]], dtype=float)
    left, right = np.array([[0, 0], [15, 5], [32.5, 7.5], [50, 7.5]]), np.array([[50, 7.5], [67.5, 7.5], [85, 5], [100, 0]])
    merged = fit_run(np.stack([left, right]), 0.1)
    np.testing.assert_allclose(merged, half[0], atol=0.5)


def test_zero_tolerance_changes_nothing_and_bad_tolerance_is_refused(quicksand) -> None:
    _, pieces = subdivided(quicksand, "g")
    assert all(np.array_equal(a, b) for a, b in zip(simplify_contours(pieces, 0.0), pieces))
    with pytest.raises(ValueError, match="tolerance"):
        simplify_contours(pieces, -1.0)
    with pytest.raises(ValueError, match="tolerance"):
        simplify_contours(pieces, float("nan"))


def test_huge_outlines_are_left_as_they_are() -> None:
    from wai_font.geometry.simplify import MAX_SEGMENTS

    k = MAX_SEGMENTS + 1
    x = np.arange(k) * 40.0
    on = np.stack([x, np.zeros(k)], axis=1)
    contour = np.stack([on, on + [10.0, 30.0], on + [30.0, 30.0]], axis=1).reshape(-1, 2)
    assert np.array_equal(simplify_contours([contour], 1.0)[0], contour)

"""Cleanup before writing: points at extrema without moving the curve, degenerate segments dropped."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from fontTools.misc.bezierTools import calcCubicBounds

from tests.fontio.helpers import warped
from wai_font.fontio.segments import is_line
from tests.geometry.glyphs import glyph_contours, line_contour, square
from wai_font.geometry import (clean_outline, contour_signed_area, drop_degenerate_segments, flatten, level_extremum_handles,
                               merge_collinear_lines, segment_indices, split_at_extrema)

QUICKSAND, CANTARELL = "Quicksand-Regular.ttf", "Cantarell-Regular.otf"


def rotated(contours, degrees: float) -> list[np.ndarray]:
    angle = np.radians(degrees)
    rotation = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    return [contour @ rotation.T for contour in contours]


def overshoot(contours) -> float:
    """How far any segment's curve reaches past the box of its two end points (fontTools' exact bounds)."""
    worst = 0.0
    for contour in contours:
        for controls in contour[segment_indices(len(contour) // 3)]:
            x_min, y_min, x_max, y_max = calcCubicBounds(*map(tuple, controls))
            low, high = np.minimum(controls[0], controls[3]), np.maximum(controls[0], controls[3])
            worst = max(worst, low[0] - x_min, low[1] - y_min, x_max - high[0], y_max - high[1])
    return float(worst)


def segment_counts(contours) -> list[int]:
    return [len(contour) // 3 for contour in contours]


def assert_same_curve(before, after) -> None:
    assert len(before) == len(after)
    for old, new in zip(before, after):
        assert contour_signed_area(new) == pytest.approx(contour_signed_area(old), rel=1e-12)
        assert np.array_equal(new[0], old[0])  # same start point
        # Every sample of the new contour lies on the old curve (up to the chords of a fine flattening).
        samples = flatten(new, 16)
        assert shapely.distance(shapely.LinearRing(flatten(old, 256)), shapely.points(samples)).max() < 0.05


def test_smoke_polygon_is_unchanged():
    contours = [square(0, 0, 100, 50), line_contour([(0, 0), (80, 30), (10, 90)])]
    for old, new in zip(contours, split_at_extrema(contours)):
        np.testing.assert_array_equal(new, old)
    for old, new in zip(contours, drop_degenerate_segments(contours)):
        np.testing.assert_array_equal(new, old)


@pytest.mark.parametrize("call", [lambda c: split_at_extrema(c, min_fraction=0.5), lambda c: split_at_extrema(c, min_fraction=-0.1),
                                  lambda c: drop_degenerate_segments(c, tolerance=-1.0)])
def test_bad_arguments_are_refused(call):
    with pytest.raises(ValueError):
        call([square(0, 0, 10, 10)])


@pytest.mark.parametrize(("font", "char", "original", "warped_counts"), [
    (QUICKSAND, "O", [12, 12], [16, 16]),
    (QUICKSAND, "S", [36], [46]),
    (QUICKSAND, "B", [15, 7, 7], [24, 11, 12]),
    (CANTARELL, "B", [7, 6, 5], [12, 9, 9]),
])
def test_counts_on_real_glyphs(font, char, original, warped_counts):
    contours = glyph_contours(font, char)
    # The designer already put points at extrema: nothing to add.
    assert segment_counts(split_at_extrema(contours)) == original
    assert segment_counts(split_at_extrema(warped(contours, 1000, 0.03))) == warped_counts


@pytest.mark.parametrize("make", [lambda c: warped(c, 1000, 0.03), lambda c: rotated(c, 20), lambda c: rotated(c, 45)])
@pytest.mark.parametrize(("font", "char"), [(QUICKSAND, "O"), (QUICKSAND, "S"), (QUICKSAND, "B"), (CANTARELL, "O"), (CANTARELL, "B")])
def test_curve_unchanged_and_extrema_on_curve(make, font, char):
    deformed = make(glyph_contours(font, char))
    assert overshoot(deformed) > 2.0  # the deformation really moved extrema off the on-curve points
    split = split_at_extrema(deformed)
    assert_same_curve(deformed, split)
    # Only roots within 5% of an end are left; they reach less than half a unit past it.
    assert overshoot(split) < 0.5
    exact = split_at_extrema(deformed, min_fraction=0.0)
    assert_same_curve(deformed, exact)
    assert overshoot(exact) < 1e-6


def test_rotated_circle_gains_one_point_per_quarter():
    contours = rotated(glyph_contours(CANTARELL, "O"), 45)
    assert segment_counts(contours) == [4, 4]
    assert segment_counts(split_at_extrema(contours)) == [8, 8]


def test_degenerate_segments_removed():
    outer = square(0, 0, 100, 100)
    # A zero-length segment at the second corner, and one whose points spread over 0.3 units.
    stacked = np.concatenate([outer[:3], np.repeat(outer[3:4], 3, axis=0), outer[3:6],
                              outer[6:7] + [[0, 0], [0.1, 0.1], [0.2, 0.3]], outer[6:]])
    assert segment_counts([stacked]) == [6]
    cleaned = drop_degenerate_segments([stacked])
    assert segment_counts(cleaned) == [4]
    assert contour_signed_area(cleaned[0]) == pytest.approx(10000.0, abs=0.5)
    assert np.abs(cleaned[0][0::3] - outer[0::3]).max() <= 0.5


def test_collapsed_contours_dropped():
    keep = square(0, 0, 100, 100)
    dot = np.full((12, 2), 50.0) + np.linspace(0, 0.3, 12)[:, None]
    sliver = line_contour([(0, 0), (300, 0.1), (600, 0)])  # a hairline 0.1 units high
    one_segment = np.array([[0.0, 0.0], [100.0, 200.0], [200.0, 200.0]])
    cleaned = drop_degenerate_segments([dot, keep, sliver, one_segment])
    assert len(cleaned) == 1
    np.testing.assert_array_equal(cleaned[0], keep)


@pytest.mark.parametrize(("font", "char"), [(QUICKSAND, "B"), (QUICKSAND, "S"), (CANTARELL, "O")])
def test_idempotent(font, char):
    for deformed in (warped(glyph_contours(font, char), 1000, 0.05), rotated(glyph_contours(font, char), 20)):
        once = split_at_extrema(drop_degenerate_segments(deformed))
        twice = split_at_extrema(drop_degenerate_segments(once))
        assert segment_counts(twice) == segment_counts(once)
        for a, b in zip(once, twice):
            np.testing.assert_allclose(b, a, atol=1e-9)


def test_nearly_straight_stem_stays_one_segment():
    # Handles 0.3 units off a 600-unit stem: an extremum exists, but the writers draw this as a line.
    stem = line_contour([(0.0, 0.0), (0.0, 600.0), (-60.0, 600.0), (-60.0, 0.0)])
    stem[1:3] = [[0.3, 200.0], [-0.3, 400.0]]
    assert overshoot([stem]) > 0.01
    assert segment_counts(split_at_extrema([stem])) == [4]
    assert segment_counts(split_at_extrema([stem], min_fraction=0.0)) == [4]


# merge_collinear_lines and clean_outline


def subdivided(contours, target: int) -> list[np.ndarray]:
    import torch

    from wai_font.geometry import Outline, subdivide

    return list(subdivide(Outline.from_contours(contours, dtype=torch.float64), target).to_numpy())


@pytest.mark.parametrize("char", ["B", "E", "H", "I", "T"])
def test_merging_undoes_the_subdivision_of_straight_stems(char):
    original = glyph_contours(QUICKSAND, char)
    split = subdivided(original, 120)
    assert sum(segment_counts(split)) > sum(segment_counts(original))
    merged = merge_collinear_lines(split)
    assert segment_counts(merged) == segment_counts(original)
    for old, new in zip(original, merged):
        assert contour_signed_area(new) == pytest.approx(contour_signed_area(old), rel=1e-12)


def test_a_run_across_the_start_point_merges_and_corners_stay():
    edges = [(0, 0), (10, 0), (20, 0), (30, 0), (30, 30), (0, 30)]  # bottom edge cut in three
    contour = np.roll(line_contour(edges), -6, axis=0)  # start in the middle of the bottom run
    merged = merge_collinear_lines([contour])
    assert segment_counts(merged) == [4]
    corners = {tuple(point) for point in merged[0][0::3]}
    assert corners == {(0.0, 0.0), (30.0, 0.0), (30.0, 30.0), (0.0, 30.0)}
    assert contour_signed_area(merged[0]) == pytest.approx(contour_signed_area(contour), rel=1e-12)


def test_a_polygon_approximating_an_arc_is_not_flattened_beyond_tolerance():
    angles = np.linspace(0, np.pi, 40)
    arc = [(1000 * np.cos(a), 1000 * np.sin(a)) for a in angles]
    contour = line_contour(arc)
    merged = merge_collinear_lines([contour], tolerance=0.5)[0]
    kept = merged[0::3]
    assert len(kept) > 10  # a 1000-unit arc cannot become a handful of lines within half a unit
    line = shapely.LinearRing(kept)
    assert max(line.distance(shapely.Point(p)) for p in contour[0::3]) <= 0.5 + 1e-9


def test_curves_are_left_alone_and_merging_is_idempotent():
    bowl = glyph_contours(QUICKSAND, "O")
    assert [np.array_equal(a, b) for a, b in zip(merge_collinear_lines(bowl), bowl)] == [True, True]
    once = merge_collinear_lines(subdivided(glyph_contours(QUICKSAND, "B"), 120))
    twice = merge_collinear_lines(once)
    assert all(np.array_equal(a, b) for a, b in zip(once, twice))


def test_clean_outline_merges_lines_and_adds_extrema():
    # Rotating keeps stems straight and moves every bowl's extrema into the middle of its segments.
    glyph = rotated(subdivided(glyph_contours(QUICKSAND, "B"), 120), 10.0)
    cleaned = clean_outline(glyph)
    assert overshoot(glyph) > 2.0 and overshoot(cleaned) < 0.5
    lines = lambda contours: sum(  # noqa: E731
        is_line(*controls) for c in contours for controls in c[segment_indices(len(c) // 3)])
    assert lines(cleaned) < lines(glyph)  # the collinear pieces of each stem are one line again
    for old, new in zip(glyph, cleaned):
        assert contour_signed_area(new) == pytest.approx(contour_signed_area(old), rel=1e-12)


def test_a_bowtie_fills_ink_and_is_kept():
    # Two lobes of opposite direction: the signed area cancels to zero, the nonzero fill does not.
    bowtie = line_contour([(100, 100), (500, 700), (500, 100), (100, 700)])
    assert abs(contour_signed_area(bowtie)) < 1e-9
    kept = drop_degenerate_segments([bowtie])
    assert len(kept) == 1 and np.array_equal(kept[0], bowtie)
    assert len(clean_outline([bowtie])) == 1


def _traced_polygon(vertices: int) -> np.ndarray:
    """A traced-looking closed polygon: a wavy ring with jitter, every fifth vertex doubled (a zero-length edge)."""
    rng = np.random.default_rng(0)
    angle = np.linspace(0, 2 * np.pi, vertices, endpoint=False)
    radius = 400 + 30 * np.sin(7 * angle) + rng.normal(0, 0.3, vertices)
    corners = np.stack([500 + radius * np.cos(angle), 400 + radius * np.sin(angle)], axis=1)
    corners[::5] = corners[np.maximum(np.arange(0, vertices, 5) - 1, 0)]
    return line_contour([tuple(p) for p in corners])


def test_cleanup_of_300000_points_keeps_the_shape():
    # 100,000 segments are 300,000 control points; its time is measured in benchmarks/geometry.py (the
    # quadratic version took 51 s for 8,000 points).
    contour = _traced_polygon(100_000)
    cleaned = clean_outline([contour])
    assert len(cleaned) == 1 and 3_000 < len(cleaned[0]) // 3 < 100_000
    assert contour_signed_area(cleaned[0]) == pytest.approx(contour_signed_area(contour), rel=1e-3)


def test_a_straight_run_of_many_pieces_merges_in_one_pass():
    x = np.linspace(0.0, 1000.0, 20_001)
    edge = [(float(v), 0.0) for v in x] + [(500.0, 800.0)]
    merged = merge_collinear_lines([line_contour(edge)])
    assert segment_counts(merged) == [3]


def test_a_curve_sampled_finer_than_the_tolerance_keeps_its_shape():
    # 6,000 edges of 0.31 units: each collapsed on its own, yet together a circle of radius 300.
    angle = np.linspace(0, 2 * np.pi, 6000, endpoint=False)
    circle = line_contour([(300 * np.cos(a), 300 * np.sin(a)) for a in angle])
    kept = drop_degenerate_segments([circle])
    assert len(kept) == 1
    assert contour_signed_area(kept[0]) == pytest.approx(contour_signed_area(circle), rel=1e-4)
    assert np.abs(np.hypot(*kept[0][0::3].T) - 300.0).max() < 0.01  # every kept point is still on the circle
    assert segment_counts(drop_degenerate_segments(kept)) == segment_counts(kept)


def test_handles_beside_an_unsplit_extremum_turn_level():
    from wai_font.geometry.cleanup import SNAP_MAX_MOVE

    # Leaving (0, 0) the first handle dips 1 unit: the minimum of y sits at t ~ 0.02, too near to split.
    contour = np.array([[0.0, 0.0], [60.0, -1.0], [140.0, 60.0], [200.0, 100.0], [100.0, 100.0], [0.0, 100.0]])
    assert split_at_extrema([contour])[0].shape == contour.shape
    assert overshoot([contour]) > 0.005
    leveled = level_extremum_handles([contour])[0]
    assert leveled[1, 1] == leveled[0, 1] == 0.0 and overshoot([leveled]) < 1e-9
    assert np.abs(leveled - contour).max() <= SNAP_MAX_MOVE
    np.testing.assert_array_equal(level_extremum_handles([leveled])[0], leveled)  # idempotent
    # A steep handle is a real shape, not a hair off level: left alone.
    steep = contour.copy()
    steep[1] = [10.0, -8.0]
    np.testing.assert_array_equal(level_extremum_handles([steep])[0], steep)


def test_clean_outline_leaves_no_bulge_past_any_point():
    for font, name in ((QUICKSAND, "B"), (QUICKSAND, "g"), (CANTARELL, "Q")):
        contours = warped(glyph_contours(font, name), 1000)
        assert overshoot(clean_outline(contours)) < 1e-6, (font, name)

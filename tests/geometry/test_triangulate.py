"""Triangulation: constrained Delaunay over the control polygon, per part, with a tested fallback."""

from __future__ import annotations


import numpy as np
import pytest
import shapely
import torch

from tests.geometry.glyphs import font_metrics, glyph_contours, line_contour, nested_squares, square
from wai_font.geometry import (
    Outline,
    classify,
    fit_frame,
    subdivide,
    target_point_count,
    triangulate,
    triangulate_with_report,
    winding_numbers,
)

QUICKSAND, CANTARELL = "Quicksand-Regular.ttf", "Cantarell-Regular.otf"
GLYPHS = [(QUICKSAND, c) for c in "BAOQijeg%&"] + [(CANTARELL, "Q"), (CANTARELL, "&")]


def canvas_outline(font: str, char: str) -> Outline:
    contours = glyph_contours(font, char)
    frame = fit_frame(contours, font_metrics(font))
    return frame.font_to_canvas(Outline.from_contours(contours, dtype=torch.float64))


def part_polygons(outline: Outline) -> list[shapely.Polygon]:
    contours = outline.to_numpy()
    return [shapely.Polygon(contours[o], [contours[h] for h in holes]) for o, holes in classify(contours).parts]


def ring_position(outline: Outline, index: int) -> int:
    starts = np.cumsum([0, *(3 * k for k in outline.segments)])
    return index - int(starts[np.searchsorted(starts, index, side="right") - 1])


def check_mesh(outline: Outline, faces: np.ndarray) -> None:
    """Boundary edges kept, union of triangles == union of part polygons, centroids in the ink."""
    points = outline.points.numpy()
    edges = {frozenset(e) for f in faces for e in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0]))}
    # Coincident points are one vertex: the on-curve one, else the lowest index.
    vertex: dict[tuple[float, float], int] = {}
    for index in sorted(range(len(points)), key=lambda i: (ring_position(outline, i) % 3 != 0, i)):
        vertex.setdefault(tuple(points[index]), index)
    start = 0
    for k in outline.segments:
        ring = np.arange(start, start + 3 * k)
        for i, j in zip(ring, np.roll(ring, -1)):
            if not np.array_equal(points[i], points[j]):
                edge = frozenset((vertex[tuple(points[i])], vertex[tuple(points[j])]))
                assert edge in edges, f"boundary edge {i}-{j} missing"
        start += 3 * k
    triangles = shapely.polygons(points[faces])
    ink = shapely.union_all(part_polygons(outline))
    assert shapely.union_all(triangles).area == pytest.approx(ink.area, rel=1e-6)
    centroids = points[faces].mean(axis=1)
    assert shapely.contains_xy(ink, centroids[:, 0], centroids[:, 1]).all()
    winding = sum(winding_numbers(centroids, contour) for contour in outline.to_numpy())
    assert (winding != 0).all(), "a triangle lies in a hole"


def test_smoke_a_square() -> None:
    faces = triangulate(Outline.from_contours([square(0, 0, 1, 1)], dtype=torch.float64))
    assert faces.dtype == torch.int64 and faces.shape[1] == 3 and len(faces) >= 10


def test_shapes_device_and_canonical_order() -> None:
    outline = canvas_outline(QUICKSAND, "B")
    faces = triangulate(outline)
    # A polygon with n vertices and h holes has n + 2h - 2 triangles.
    assert faces.shape == (outline.num_points + 2 * 2 - 2, 3) and faces.device == outline.points.device
    assert (faces[:, 0] < faces[:, 1]).all() and (faces[:, 0] < faces[:, 2]).all()
    assert torch.equal(faces, triangulate(outline))


@pytest.mark.parametrize(("font", "char"), GLYPHS)
@pytest.mark.parametrize("subdivided", [False, True])
def test_real_glyphs(font: str, char: str, subdivided: bool) -> None:
    outline = canvas_outline(font, char)
    if subdivided:
        outline = subdivide(outline, target_point_count(char, outline))
    faces, report = triangulate_with_report(outline)
    assert set(report.methods) == {"control_polygon"}
    assert len(report.methods) == len(classify(outline.to_numpy()).parts)
    check_mesh(outline, faces.numpy())


def test_separate_parts_i_and_j() -> None:
    for char in "ij":
        faces, report = triangulate_with_report(canvas_outline(QUICKSAND, char))
        assert len(report.methods) == 2 and report.unused_points == 0


def test_overlapping_squares_same_direction() -> None:
    outline = Outline.from_contours([square(0, 0, 4, 4), square(2, 2, 6, 6)], dtype=torch.float64)
    faces, report = triangulate_with_report(outline)
    assert report.methods == ("control_polygon", "control_polygon")
    check_mesh(outline, faces.numpy())
    assert faces.max() >= 12 and faces.min() < 12


def test_counter_in_a_counter() -> None:
    rings = nested_squares()
    outline = Outline.from_contours(rings, dtype=torch.float64)
    faces = triangulate(outline).numpy()
    check_mesh(outline, faces)
    assert shapely.union_all(shapely.polygons(outline.points.numpy()[faces])).area == pytest.approx(100 - 64 + 36 - 16)


def test_handles_crossing_the_outline_are_collapsed() -> None:
    # A thin bar whose top is a cubic bulging down to y = 0.1; its handles reach y = -0.2, across the
    # straight bottom edge, so the control polygon crosses itself while the outline does not.
    bottom_and_right = line_contour([(0, 0), (10, 0), (10, 1)])[:6]
    top = np.array([[10, 1], [7, -0.2], [3, -0.2]])
    left = line_contour([(0, 1), (0, 0)])[:3]
    contour = np.concatenate([bottom_and_right, top, left])
    outline = Outline.from_contours([contour], dtype=torch.float64)
    assert not shapely.Polygon(contour).is_valid
    faces, report = triangulate_with_report(outline)
    assert report.methods == ("collapsed_handles",) and report.collapsed_segments == 1
    assert not {7, 8} & set(faces.flatten().tolist())
    assert report.unused_points == 2
    points = outline.points.numpy()
    centroids = points[faces.numpy()].mean(axis=1)
    assert (winding_numbers(centroids, np.delete(contour, [7, 8], axis=0)) != 0).all()
    assert shapely.union_all(shapely.polygons(points[faces.numpy()])).area == pytest.approx(10.0)


def test_hole_poking_out_of_its_outer_is_repaired() -> None:
    # Three quarters inside, so a hole of the square; its edges cross the square's, even as chords.
    rings = [square(0, 0, 10, 10), square(7, 4, 11, 6, clockwise=True)]
    outline = Outline.from_contours(rings, dtype=torch.float64)
    faces, report = triangulate_with_report(outline)
    assert report.methods == ("repaired",) and len(faces) > 0
    points = outline.points.numpy()
    triangles = shapely.polygons(points[faces.numpy()])
    # Nonzero ink: the square without the overlap, plus the poked-out strip (winding -1).
    ink = shapely.symmetric_difference(shapely.box(0, 0, 10, 10), shapely.box(7, 4, 11, 6))
    assert shapely.area(shapely.difference(shapely.union_all(triangles), ink)) < 1e-9
    assert shapely.union_all(triangles).area > 0.5 * ink.area


def test_opposite_direction_overlap_drops_triangles_centred_in_the_cancelled_region() -> None:
    # Half inside: not nested, so two parts; where they overlap the winding is 0 (a hole).
    rings = [square(0, 0, 10, 10), square(8, 4, 12, 6, clockwise=True)]
    outline = Outline.from_contours(rings, dtype=torch.float64)
    faces, report = triangulate_with_report(outline)
    assert report.dropped_in_holes > 0
    centroids = outline.points.numpy()[faces.numpy()].mean(axis=1)
    in_cancelled = (centroids[:, 0] > 8) & (centroids[:, 0] < 10) & (centroids[:, 1] > 4) & (centroids[:, 1] < 6)
    assert not in_cancelled.any()


def test_figure_eight_does_not_crash() -> None:
    outline = Outline.from_contours([line_contour([(0, 0), (2, 2), (2, 0), (0, 2)])], dtype=torch.float64)
    faces, report = triangulate_with_report(outline)
    assert report.methods == ("repaired",)
    assert faces.shape[1] == 3 and report.unused_points + len(np.unique(faces.numpy())) == 12


def test_coincident_handle_maps_to_its_anchor() -> None:
    contour = square(0, 0, 3, 3)
    contour[1] = contour[0]  # the first handle sits on its anchor, as fonts often draw it
    outline = Outline.from_contours([contour], dtype=torch.float64)
    used = set(triangulate(outline).flatten().tolist())
    assert 0 in used and 1 not in used
    check_mesh(outline, triangulate(outline).numpy())

"""wai_font.render.rasterize: the public rasterizer, its invariances and its gradients."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
import torch

from tests.render.glyphs import glyph_on_canvas
from tests.render.reference import exact_coverage, flatten_contour
from tests.render.shapes import disc, polygon, reverse
from wai_font.render import rasterize_batch, rasterize_contours, rasterize_outlines


def tensors(contours, dtype=torch.float64, requires_grad=False) -> list[torch.Tensor]:
    return [torch.tensor(c, dtype=dtype, requires_grad=requires_grad) for c in contours]


def test_smoke_square_covers_its_pixels_exactly() -> None:
    square = polygon([(2.0, 3.0), (6.0, 3.0), (6.0, 5.0), (2.0, 5.0)])
    image = rasterize_contours(tensors([square]), 8, 8)
    expected = np.zeros((8, 8))
    expected[3:5, 2:6] = 1
    np.testing.assert_allclose(image.numpy(), expected, atol=1e-12)


def test_half_pixel_offsets_give_fractional_edges() -> None:
    square = polygon([(2.5, 3.25), (6.0, 3.25), (6.0, 5.0), (2.5, 5.0)])
    image = rasterize_contours(tensors([square]), 8, 8).numpy()
    assert image[3, 2] == pytest.approx(0.5 * 0.75)
    assert image[3, 3] == pytest.approx(0.75)
    assert image[4, 2] == pytest.approx(0.5)
    assert image.sum() == pytest.approx(3.5 * 1.75)


@pytest.mark.parametrize(
    "contour, message",
    [
        (torch.zeros(4, 2), r"\(3k, 2\)"),
        (torch.zeros(6, 3), r"\(3k, 2\)"),
        (torch.zeros(6, 2, dtype=torch.long), "floating-point"),
        (np.zeros((6, 2)), "torch.Tensor"),
    ],
)
def test_bad_contour_is_refused_with_its_index(contour, message) -> None:
    good = torch.tensor(polygon([(1.0, 1.0), (3.0, 1.0), (3.0, 3.0)]))
    with pytest.raises(ValueError, match=message):
        rasterize_contours([good, contour], 8, 8)
    with pytest.raises(ValueError, match="contour 1 of shape 0"):
        rasterize_contours([good, contour], 8, 8)


def test_bad_canvas_fill_rule_or_mixed_dtypes_are_refused() -> None:
    square = torch.tensor(polygon([(1.0, 1.0), (3.0, 1.0), (3.0, 3.0)]))
    with pytest.raises(ValueError, match="at least 1"):
        rasterize_contours([square], 0, 8)
    with pytest.raises(ValueError, match="fill_rule"):
        rasterize_contours([square], 8, 8, fill_rule="winding")
    with pytest.raises(ValueError, match="fill_rule"):
        rasterize_contours([], 8, 8, fill_rule="winding")
    with pytest.raises(ValueError, match="one dtype"):
        rasterize_contours([square, square.float()], 8, 8)


def test_shapes_and_dtypes() -> None:
    ring = [disc((10.0, 9.0), 6), reverse(disc((10.0, 9.0), 3))]
    for dtype in (torch.float32, torch.float64):
        image = rasterize_contours(tensors(ring, dtype), 17, 23)
        assert image.shape == (17, 23) and image.dtype == dtype
        assert 0 <= image.min() and image.max() <= 1
    batch = rasterize_batch([tensors(ring), [], tensors(ring[:1])], 17, 23)
    assert batch.shape == (3, 17, 23)
    assert rasterize_contours([], 5, 7).shape == (5, 7)
    assert rasterize_contours([torch.zeros(0, 2)], 5, 7).abs().max() == 0


def test_outlines_are_rendered_through_their_contours() -> None:
    class TwoContours:
        def contours(self) -> list[torch.Tensor]:
            return tensors([disc((8.0, 8.0), 5), reverse(disc((8.0, 8.0), 2))])

    images = rasterize_outlines([TwoContours(), TwoContours()], 16, 16)
    expected = rasterize_contours(TwoContours().contours(), 16, 16)
    assert images.shape == (2, 16, 16)
    torch.testing.assert_close(images[1], expected)


def test_batch_equals_individual_renders() -> None:
    shapes = [
        [disc((12.3, 11.7), 8), reverse(disc((12.3, 11.7), 4))],
        [polygon([(-3.0, 2.0), (20.0, 5.5), (9.0, 30.0)])],
        [disc((5.0, 20.0), 9, clockwise=False)],
    ]
    batch = rasterize_batch([tensors(s) for s in shapes], 24, 26)
    for b, shape in enumerate(shapes):
        torch.testing.assert_close(batch[b], rasterize_contours(tensors(shape), 24, 26), atol=1e-12, rtol=0)


def test_integer_translation_shifts_the_image_exactly() -> None:
    glyph = [disc((10.3, 12.6), 7), reverse(disc((11.0, 12.0), 3))]
    image = rasterize_contours(tensors(glyph), 40, 40)
    moved = rasterize_contours(tensors([c + np.array([5.0, 9.0]) for c in glyph]), 40, 40)
    torch.testing.assert_close(moved[9:, 5:], image[:-9, :-5], atol=1e-12, rtol=0)


def test_contour_direction_does_not_change_nonzero_coverage() -> None:
    glyph = [disc((10.3, 12.6), 7), reverse(disc((11.0, 12.0), 3))]
    image = rasterize_contours(tensors(glyph), 24, 24)
    flipped = rasterize_contours(tensors([reverse(c) for c in glyph]), 24, 24)
    torch.testing.assert_close(flipped, image, atol=1e-12, rtol=0)


def test_hole_is_empty_and_ring_area_is_exact() -> None:
    ring = [disc((12.0, 12.0), 9), reverse(disc((12.0, 12.0), 5))]
    image = rasterize_contours(tensors(ring), 24, 24)
    assert image[9:15, 9:15].abs().max() < 1e-12
    assert image[12, 5] == pytest.approx(1.0)
    np.testing.assert_allclose(image.numpy(), exact_coverage(ring, 24, 24), atol=2e-3)
    assert float(image.sum()) == pytest.approx(np.pi * (9**2 - 5**2), rel=2e-4)


def test_overlapping_same_direction_contours_fill_once_and_evenodd_empties_the_overlap() -> None:
    left = polygon([(2.0, 2.0), (12.0, 2.0), (12.0, 12.0), (2.0, 12.0)])
    right = polygon([(7.0, 4.0), (17.0, 4.0), (17.0, 14.0), (7.0, 14.0)])
    nonzero = rasterize_contours(tensors([left, right]), 16, 20)
    evenodd = rasterize_contours(tensors([left, right]), 16, 20, fill_rule="evenodd")
    assert nonzero[5:12, 7:12].min() == pytest.approx(1.0)
    assert nonzero.sum() == pytest.approx(160.0)
    assert evenodd[4:12, 7:12].abs().max() < 1e-12
    assert evenodd.sum() == pytest.approx(200.0 - 2 * 40.0)


def crossing_pixels(contours: list[np.ndarray], height: int, width: int) -> np.ndarray:
    """Pixels (and their neighbours) holding a point where two contours cross: ``(height, width)`` bool."""
    rings = [shapely.LinearRing(flatten_contour(c)) for c in contours]
    mask = np.zeros((height, width), dtype=bool)
    for a in range(len(rings)):
        for b in range(a + 1, len(rings)):
            for x, y in shapely.get_coordinates(shapely.intersection(rings[a], rings[b])):
                mask[max(int(y) - 1, 0) : int(y) + 2, max(int(x) - 1, 0) : int(x) + 2] = True
    return mask


@pytest.mark.parametrize("fill_rule", ["nonzero", "evenodd"])
def test_overlaps_and_holes_match_exact_areas(fill_rule) -> None:
    # Disc B overlaps disc A and A's hole; the triangle runs the other way and crosses A.
    shape = [
        5 * disc((14.2, 15.1), 10.3),
        5 * reverse(disc((14.0, 15.0), 4.1)),
        5 * disc((24.6, 19.3), 7.7),
        5 * polygon([(3.3, 24.2), (30.1, 27.9), (12.5, 33.4)]),
    ]
    ours = rasterize_contours(tensors(shape), 180, 180, fill_rule=fill_rule).numpy()
    exact = exact_coverage(shape, 180, 180, fill_rule)
    error = np.abs(ours - exact)
    edge = (exact > 0) & (exact < 1)
    assert error.mean() < 1e-3
    assert error[edge].mean() < 0.02
    # Away from the few pixels where contours cross (see wai_font.render.coverage), coverage is exact.
    crossing = crossing_pixels(shape, 180, 180)
    assert crossing.sum() < 100
    assert error[~crossing].max() < 0.01
    assert np.isclose(ours.sum(), exact.sum(), rtol=1e-3)


def test_geometry_off_the_canvas_is_clipped_exactly() -> None:
    shape = [
        disc((-3.0, 10.0), 8.5),  # left: its cover reaches the row
        disc((12.0, -2.0), 5.0),  # above
        disc((14.0, 21.0), 6.0),  # below
        disc((23.5, 8.0), 5.0),  # right
        polygon([(-40.0, 2.0), (-30.0, 2.0), (-30.0, 6.0)]),  # wholly left: nothing
    ]
    ours = rasterize_contours(tensors(shape), 20, 24).numpy()
    np.testing.assert_allclose(ours, exact_coverage(shape, 20, 24), atol=5e-3)
    assert ours[10, 0] == pytest.approx(1.0)


@pytest.fixture(scope="module")
def small_glyph(quicksand) -> list[np.ndarray]:
    """Quicksand B, 40 px tall on a 60 px canvas."""
    return glyph_on_canvas(quicksand, "B", size=60, height_px=40.0)


def test_float32_matches_float64(small_glyph) -> None:
    glyph = small_glyph
    image64 = rasterize_contours(tensors(glyph), 60, 60)
    image32 = rasterize_contours(tensors(glyph, torch.float32), 60, 60)
    assert (image32.double() - image64).abs().max() < 1e-4


@pytest.mark.parametrize("fill_rule", ["nonzero", "evenodd"])
def test_gradcheck_small_shape(fill_rule) -> None:
    generator = torch.Generator().manual_seed(0)
    base = torch.tensor(disc((4.1, 4.3), 2.6, segments=3), dtype=torch.float64)
    contour = (base + 0.3 * torch.rand(base.shape, generator=generator, dtype=torch.float64)).requires_grad_()
    assert torch.autograd.gradcheck(lambda p: rasterize_contours([p], 9, 9, fill_rule), (contour,), eps=1e-6, atol=1e-6)


def test_gradient_of_real_glyph_matches_central_differences(quicksand) -> None:
    contours = tensors(glyph_on_canvas(quicksand, "B"), requires_grad=True)
    generator = torch.Generator().manual_seed(1)
    weights = torch.rand(600, 600, generator=generator, dtype=torch.float64)

    def loss() -> torch.Tensor:
        return (rasterize_contours(contours, 600, 600) * weights).sum()

    loss().backward()
    step = 1e-4
    for contour_index, row, axis in [(0, 0, 0), (0, 4, 1), (1, 2, 1), (2, 7, 1), (0, 20, 0)]:
        with torch.no_grad():
            contours[contour_index][row, axis] += step
            up = loss()
            contours[contour_index][row, axis] -= 2 * step
            down = loss()
            contours[contour_index][row, axis] += step
        numeric = float(up - down) / (2 * step)
        analytic = float(contours[contour_index].grad[row, axis])
        assert abs(analytic) > 1e-2
        assert analytic == pytest.approx(numeric, rel=1e-3, abs=1e-4)
    # A handle sliding along its straight (horizontal) segment does not change the shape.
    assert float(contours[1].grad[2, 0]) == 0.0


def test_gradient_reaches_every_control_point() -> None:
    contours = tensors([disc((12.0, 12.0), 9), reverse(disc((12.0, 12.0), 5))], torch.float32, requires_grad=True)
    rasterize_contours(contours, 24, 24)[:, :12].sum().backward()
    for contour in contours:
        assert torch.isfinite(contour.grad).all()
    assert (contours[0].grad.abs().sum(dim=1) > 0).sum() >= 12


@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs CUDA")
def test_cuda_matches_cpu(small_glyph) -> None:
    glyph = small_glyph
    cpu = rasterize_contours(tensors(glyph, torch.float32), 60, 60)
    cuda_contours = [c.cuda().requires_grad_() for c in tensors(glyph, torch.float32)]
    cuda = rasterize_contours(cuda_contours, 60, 60)
    cuda.sum().backward()
    assert cuda.device.type == "cuda"
    assert (cuda.cpu() - cpu).abs().max() < 1e-4
    assert all(torch.isfinite(c.grad).all() for c in cuda_contours)

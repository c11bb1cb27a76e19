"""wai_font.render against exact pixel areas (shapely) and against FreeType, on real glyphs at 600x600."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from tests.render.glyphs import freetype_glyph, glyph_on_canvas
from tests.render.reference import exact_coverage, filled_region, region_coverage
from wai_font.render import rasterize_batch, rasterize_contours

GLYPHS = [
    ("quicksand", "B"),
    ("quicksand", "Q"),
    ("quicksand", "g"),
    ("cantarell", "Q"),  # 8 long cubics per contour: fixed 16 chords per cubic failed here
]


def errors(ours: np.ndarray, exact: np.ndarray) -> tuple[float, float]:
    """Mean absolute error over all pixels and over edge pixels (0 < exact < 1)."""
    error = np.abs(ours - exact)
    return float(error.mean()), float(error[(exact > 0) & (exact < 1)].mean())


@pytest.fixture(scope="module")
def glyphs(quicksand, cantarell) -> dict[tuple[str, str], list[np.ndarray]]:
    """The test glyphs, 360 px tall and centred on the 600 px canvas, keyed by (font fixture, glyph)."""
    fonts = {"quicksand": quicksand, "cantarell": cantarell}
    return {(font, name): glyph_on_canvas(fonts[font], name) for font, name in GLYPHS}


@pytest.mark.parametrize("font, name", GLYPHS)
def test_real_glyph_matches_exact_areas(glyphs, font, name) -> None:
    contours = glyphs[font, name]
    ours = rasterize_contours([torch.tensor(c, dtype=torch.float32) for c in contours], 600, 600).numpy()
    region = filled_region(contours)
    exact = region_coverage(region, 600, 600)
    mean, edge = errors(ours, exact)
    assert mean < 1e-3
    assert edge < 0.002  # issue 13: edge-pixel coverage error at most 0.2 %
    assert np.abs(ours - exact).max() < 0.02
    assert ours.sum() == pytest.approx(region.area, rel=1e-3)


def test_batch_of_real_glyphs_equals_single_renders(glyphs) -> None:
    shapes = [[torch.tensor(c, dtype=torch.float32) for c in contours] for contours in glyphs.values()]
    batch = rasterize_batch(shapes, 600, 600)
    for b, shape in enumerate(shapes):
        torch.testing.assert_close(batch[b], rasterize_contours(shape, 600, 600), atol=1e-5, rtol=0)


@pytest.mark.parametrize("font, char, ppem", [("quicksand", "g", 520), ("cantarell", "Q", 500)])
def test_close_to_freetype(request, font, char, ppem) -> None:
    contours, freetype_image = freetype_glyph(request.getfixturevalue(font), char, ppem, origin=(150, 480))
    ours = rasterize_contours([torch.tensor(c) for c in contours], 600, 600).numpy()
    mean, edge = errors(ours, freetype_image)
    assert mean < 5e-4
    assert edge < 0.04


def test_closer_to_exact_than_freetype(quicksand) -> None:
    contours, freetype_image = freetype_glyph(quicksand, "B", 520, origin=(150, 480))
    ours = rasterize_contours([torch.tensor(c) for c in contours], 600, 600).numpy()
    exact = exact_coverage(contours, 600, 600)
    # FreeType flattens curves more coarsely and stores 8 bits: its own error is the larger one.
    assert errors(ours, exact)[1] < 0.5 * errors(freetype_image, exact)[1]

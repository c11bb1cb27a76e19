"""Gradients on real glyphs framed exactly as the optimiser starts from them (issue 19).

``fit_frame`` puts the cap height and the baseline on whole pixel rows (120 and 480) and a wide glyph's
sides on whole columns (88 and 512); subdivision then leaves straight stems with points at whole
coordinates. There the exact coverage has kinks, so each coordinate of the rasterizer's gradient is
compared with its forward and backward differences of exact coverage
(tests/render/gradient_reference.py): it must lie between them or on one of them. The glyphs are the
issue's: a bold sans B, a black B, a thin B, a serif ampersand and an icon. Before the fix (float32,
cosine to the nearest valid gradient / coordinates within): Liberation Sans Bold B 0.847 / 78.8 %,
Roboto Black B 0.877 / 82.9 %, Roboto Thin B 0.973 / 79.6 %, Noto Serif & 0.996 / 95.9 %, Font
Awesome heart 0.99998 / 97.4 %; now 100 % within and at least 0.999999 on all five
(docs/rasterizer.md).

Off the grid (the glyph moved by (0.37, 0.29) px) the gradient is compared with central differences,
and the coverage with shapely's exact areas.
"""

from __future__ import annotations

import numpy as np
import pytest
import torch

from tests.conftest import system_font
from tests.render.glyphs import optimiser_glyph
from tests.render.gradient_reference import (
    agreement,
    finite_difference_gradient,
    one_sided_agreement,
    one_sided_differences,
    pixel_loss,
    target_image,
)
from tests.render.reference import exact_coverage
from wai_font.render import rasterize_contours

SIZE = 600
OFF_GRID = (0.37, 0.29)
GLYPHS = {
    "Liberation Sans Bold B": ("/usr/share/fonts/truetype/liberation2/LiberationSans-Bold.ttf", "B"),
    "Roboto Black B": ("/usr/share/fonts/truetype/roboto/unhinted/RobotoTTF/Roboto-Black.ttf", "B"),
    "Roboto Thin B": ("/usr/share/fonts/truetype/roboto/unhinted/RobotoTTF/Roboto-Thin.ttf", "B"),
    "Noto Serif &": ("/usr/share/fonts/truetype/noto/NotoSerif-Regular.ttf", "ampersand"),
    "Font Awesome heart": ("/usr/share/fonts/truetype/font-awesome/fontawesome-webfont.ttf", "heart"),
}
DTYPES = {"float32": torch.float32, "float64": torch.float64}


@pytest.fixture(scope="module")
def problems():
    """Per (glyph, offset): contours, target and one-sided differences of every coordinate (cached)."""
    cache: dict = {}

    def get(name: str, offset: tuple[float, float]):
        if (name, offset) not in cache:
            path, glyph = GLYPHS[name]
            contours = optimiser_glyph(system_font(path), glyph, offset)
            target = target_image(contours, SIZE)
            cache[name, offset] = contours, target, *one_sided_differences(contours, target)
        return cache[name, offset]

    return get


_GRADIENTS: dict = {}


def rasterizer_gradient(contours, target, dtype) -> torch.Tensor:
    """The rasterizer's gradient of the pixel loss in ``dtype`` (cached per problem), as float64."""
    key = (id(contours), dtype)
    if key not in _GRADIENTS:
        leaves = [c.detach().to(dtype).clone().requires_grad_(True) for c in contours]
        pixel_loss(rasterize_contours(leaves, SIZE, SIZE), target.to(dtype)).backward()
        _GRADIENTS[key] = contours, torch.cat([c.grad.reshape(-1) for c in leaves]).double()
    return _GRADIENTS[key][1]


@pytest.mark.parametrize("dtype", list(DTYPES))
@pytest.mark.parametrize("name", list(GLYPHS))
def test_framed_gradient_lies_within_its_one_sided_differences(problems, name, dtype) -> None:
    contours, target, forward, backward = problems(name, (0.0, 0.0))
    # The frame really is degenerate: on-curve points on whole pixels; straight edges on pixel lines
    # make kinks (all but the heart, whose extremes only touch columns 88 and 512).
    on_curve = torch.cat([c[0::3] for c in contours])
    assert (on_curve == on_curve.round()).any(dim=1).sum() >= 2
    if name != "Font Awesome heart":
        assert ((forward - backward).abs() > 0.1 * forward.abs().max()).any()
    gradient = rasterizer_gradient(contours, target, DTYPES[dtype])
    within, cosine, outside = one_sided_agreement(gradient, forward, backward)
    assert within >= 0.995, (name, dtype, within, outside.tolist())
    assert cosine >= 0.9999, (name, dtype, cosine)


def on_axis_parallel_lines(contours) -> torch.Tensor:
    """Per flat coordinate: its point and both neighbours share the other coordinate exactly (a point on
    a horizontal or vertical straight run, whose motion along that axis slides it along the run)."""
    flags = []
    for contour in contours:
        before, after = contour.roll(1, dims=0), contour.roll(-1, dims=0)
        same = (contour == before) & (contour == after)
        flags.append(same.flip(-1).reshape(-1))
    return torch.cat(flags)


@pytest.mark.parametrize("name", list(GLYPHS)[:4])
def test_points_sliding_along_straight_segments_get_exactly_zero(problems, name) -> None:
    contours, target, forward, backward = problems(name, (0.0, 0.0))
    scale = forward.abs().max()
    unchanged = (forward.abs() < 1e-9 * scale) & (backward.abs() < 1e-9 * scale)
    sliding = unchanged & on_axis_parallel_lines(contours)
    assert sliding.sum() >= 10  # handles and subdivision points on stems, baselines and cap lines
    # The optimiser subdivides in float32: some points sit one float32 step off their stem, so moving
    # them along it changes the shape by a rounding error, which is all their gradient may be.
    near = unchanged & ~sliding
    for dtype in DTYPES.values():
        gradient = rasterizer_gradient(contours, target, dtype)
        assert gradient[sliding].abs().max() <= 1e-12 * scale, (name, dtype)
        assert (gradient[near].abs() <= 1e-6 * scale).all(), (name, dtype)


@pytest.mark.parametrize("dtype", list(DTYPES))
@pytest.mark.parametrize("name", list(GLYPHS))
def test_off_grid_gradient_matches_central_differences(problems, name, dtype) -> None:
    contours, target, forward, backward = problems(name, OFF_GRID)
    cosine, relative = agreement(rasterizer_gradient(contours, target, DTYPES[dtype]), (forward + backward) / 2)
    assert cosine >= 0.9999, (name, dtype, cosine)
    assert relative <= 0.01, (name, dtype, relative)


@pytest.mark.parametrize("name", list(GLYPHS))
def test_framed_coverage_matches_exact_areas(problems, name) -> None:
    contours = problems(name, (0.0, 0.0))[0]
    ours = rasterize_contours([c.float() for c in contours], SIZE, SIZE).double().numpy()
    exact = exact_coverage([c.numpy() for c in contours], SIZE, SIZE)
    error = np.abs(ours - exact)
    assert error[(exact > 0) & (exact < 1)].mean() <= 0.002, name  # issue 13: edge error at most 0.2 %
    assert error.max() < 0.02


def test_local_differences_equal_full_renders(problems) -> None:
    """one_sided_differences renders only the moved chain's box; the mean equals full central differences."""
    contours, target, forward, backward = problems("Liberation Sans Bold B", (0.0, 0.0))
    chosen = list(range(0, len(forward), 17))
    full = finite_difference_gradient(contours, target, chosen)
    torch.testing.assert_close((forward + backward)[chosen] / 2, full, atol=1e-6 * float(full.abs().max()), rtol=0)

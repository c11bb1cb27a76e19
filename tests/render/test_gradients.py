"""The rasterizer's gradients on real glyphs against finite differences of exact coverage (float64).

Glyphs chosen for what used to go wrong: long straight stems (Quicksand B, N), a diagonal tail
(Cantarell Q), lowercase with a corner (Cantarell g, Quicksand g). Each is framed and subdivided as the
optimiser starts from it. The full finite-difference gradient costs some 500 exact renders per glyph, so
the tests check it in two links: the production gradient against the autograd gradient of the exact
reference polygon (every coordinate), and that reference gradient against central differences of the
exact coverage (a sample of coordinates, the handles of the longest segments among them).
``benchmarks/rasterize.py`` runs the full finite differences.
"""

from __future__ import annotations

import pytest
import torch

from tests.render.glyphs import optimiser_glyph
from tests.render.gradient_reference import (
    OFF_GRID_PX,
    agreement,
    finite_difference_gradient,
    pixel_loss,
    polygon_coverage,
    target_image,
)
from wai_font.render import rasterize_contours

SIZE = 600
CASES = [
    ("quicksand", "B"),
    ("quicksand", "N"),
    ("quicksand", "g"),
    ("cantarell", "Q"),
    ("cantarell", "g"),
]


@pytest.fixture(scope="module")
def problems(quicksand, cantarell):
    """Per case: the glyph's contours, its target image and the exact reference gradient (autograd)."""
    fonts = {"quicksand": quicksand, "cantarell": cantarell}
    result = {}
    for font, name in CASES:
        contours = optimiser_glyph(fonts[font], name, OFF_GRID_PX)
        target = target_image(contours, SIZE)
        leaves = [c.clone().requires_grad_(True) for c in contours]
        pixel_loss(polygon_coverage([leaves], SIZE)[0], target).backward()
        result[font, name] = contours, target, torch.cat([c.grad.reshape(-1) for c in leaves])
    return result


def production_gradient(contours, target) -> torch.Tensor:
    leaves = [c.clone().requires_grad_(True) for c in contours]
    pixel_loss(rasterize_contours(leaves, SIZE, SIZE), target).backward()
    return torch.cat([c.grad.reshape(-1) for c in leaves])


@pytest.mark.parametrize("font, name", CASES)
def test_gradient_matches_exact_coverage(problems, font, name) -> None:
    contours, target, reference = problems[font, name]
    cosine, relative = agreement(production_gradient(contours, target), reference)
    assert cosine >= 0.9999, (font, name, cosine)
    assert relative <= 0.01, (font, name, relative)


def longest_segment_coordinates(contours, count: int) -> list[int]:
    """Flat coordinate indices of the control points of the ``count`` longest segments (handles included)."""
    offsets, lengths = [], []
    start = 0
    for contour in contours:
        k = len(contour) // 3
        for s in range(k):
            lengths.append(float((contour[(3 * s + 3) % len(contour)] - contour[3 * s]).norm()))
            offsets.append(start + 3 * s)
        start += len(contour)
    longest = sorted(range(len(lengths)), key=lambda i: -lengths[i])[:count]
    return sorted({2 * (offsets[i] + j) + axis for i in longest for j in range(3) for axis in range(2)})


@pytest.mark.parametrize("font, name", [("quicksand", "B"), ("cantarell", "Q")])
def test_reference_gradient_is_the_finite_difference_of_exact_coverage(problems, font, name) -> None:
    contours, target, reference = problems[font, name]
    chosen = longest_segment_coordinates(contours, 3)
    finite = finite_difference_gradient(contours, target, chosen)
    cosine, relative = agreement(reference[chosen], finite)
    assert cosine > 0.99999 and relative < 1e-3, (cosine, relative)
    # And the production gradient on those coordinates, the straight stems' handles among them.
    cosine, relative = agreement(production_gradient(contours, target)[chosen], finite)
    assert cosine >= 0.9999 and relative <= 0.01, (cosine, relative)


def test_one_chord_per_straight_segment_would_fail_this_check(problems, monkeypatch) -> None:
    """The check can fail: the old rule (one chord for a straight segment) is far off on Quicksand B."""
    import wai_font.render.rasterize as rasterize_module

    monkeypatch.setattr(rasterize_module, "min_chords_for_weights", lambda tolerance: 1)
    contours, target, reference = problems["quicksand", "B"]
    cosine, relative = agreement(production_gradient(contours, target), reference)
    assert cosine < 0.99 and relative > 0.1

"""wai_font.render.flatten: adaptive chords of cubic contours."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from tests.render.reference import flatten_contour
from tests.render.shapes import disc, polygon
from wai_font.render.flatten import (
    FLATNESS_TOLERANCE_PX,
    WEIGHT_TOLERANCE,
    chord_counts,
    contour_segments,
    flatten_segments,
    min_chords_for_weights,
)


def flattened(contour: np.ndarray, tolerance: float = FLATNESS_TOLERANCE_PX):
    segments = contour_segments(torch.tensor(contour))
    counts = chord_counts(segments, tolerance, min_chords_for_weights(WEIGHT_TOLERANCE), 1024)
    following = torch.arange(len(segments)).roll(-1)
    return counts, *flatten_segments(segments, counts, following)


def test_segments_of_a_contour_close_the_loop() -> None:
    contour = torch.tensor(disc((5.0, 5.0), 3.0, segments=4))
    segments = contour_segments(contour)
    assert segments.shape == (4, 4, 2)
    torch.testing.assert_close(segments[-1, 3], contour[0])
    torch.testing.assert_close(segments[1, 0], segments[0, 3])


def test_chord_counts_follow_the_bend_and_stay_bounded() -> None:
    line = contour_segments(torch.tensor(polygon([(0.0, 0.0), (500.0, 0.0), (0.0, 1.0)])))
    assert chord_counts(line, 0.01, 1, 1024).tolist() == [1, 1, 1]
    assert chord_counts(line, 0.01, 6, 1024).tolist() == [6, 6, 6]
    small, large = (chord_counts(contour_segments(torch.tensor(disc((0.0, 0.0), r))), 0.01, 1, 1024) for r in (10, 160))
    assert (large > 3 * small).all()
    broken = torch.full((1, 4, 2), float("nan"))
    assert chord_counts(broken, 0.01, 6, 64).tolist() == [64]
    assert chord_counts(line, 0.01, 6, 4).tolist() == [4, 4, 4]


@pytest.mark.parametrize("tolerance", [0.2, 0.05, 0.01])
def test_min_chords_bound_the_interpolated_bernstein_weights(tolerance) -> None:
    n = min_chords_for_weights(tolerance)
    fine = torch.linspace(0, 1, 4001, dtype=torch.float64)

    def weights(t: torch.Tensor) -> torch.Tensor:
        s = 1 - t
        return torch.stack([s**3, 3 * t * s * s, 3 * t * t * s, t**3], dim=-1)

    def worst_error(chords: int) -> float:
        knots = torch.arange(chords + 1, dtype=torch.float64) / chords
        values = weights(knots)
        cell = (fine * chords).floor().clamp(max=chords - 1).long()
        u = (fine * chords - cell)[:, None]
        interpolated = (1 - u) * values[cell] + u * values[cell + 1]
        return float((interpolated - weights(fine)).abs().max())

    assert worst_error(n) <= 1.5 / n**2 <= tolerance < 1.5 / (n - 1) ** 2
    with pytest.raises(ValueError, match="positive"):
        min_chords_for_weights(0)


def test_chords_form_a_closed_polyline_near_the_curve() -> None:
    contour = disc((100.0, 100.0), 80.0, segments=5)
    counts, starts, ends, segment_of_chord = flattened(contour)
    # n uniform chords per segment, its first and last split at a quarter and a half (render.flatten).
    assert starts.shape == ends.shape == (int((counts + 4).sum()), 2)
    assert segment_of_chord.tolist() == sorted(segment_of_chord.tolist())
    torch.testing.assert_close(ends[:-1], starts[1:])
    torch.testing.assert_close(ends[-1], starts[0])
    curve = torch.tensor(flatten_contour(contour, 1e-4))
    a, d = starts[:, None], (ends - starts)[:, None]
    u = (((curve[None] - a) * d).sum(-1) / (d * d).sum(-1)).clamp(0, 1)
    distance = (a + u[..., None] * d - curve[None]).norm(dim=-1).min(dim=0).values
    assert distance.max() < FLATNESS_TOLERANCE_PX


@pytest.mark.parametrize("tolerance", [0.01, 0.1])
def test_polyline_area_is_unbiased(tolerance) -> None:
    contour = disc((0.0, 0.0), 50.0, segments=8)
    _, starts, ends, _ = flattened(contour, tolerance)
    area = 0.5 * float((starts[:, 0] * ends[:, 1] - ends[:, 0] * starts[:, 1]).sum())
    inscribed = np.pi * 50**2 - (2 / 3) * tolerance * 2 * np.pi * 50
    assert abs(area - np.pi * 50**2) < 0.1 * abs(inscribed - np.pi * 50**2)


def test_gradcheck_chord_vertices() -> None:
    contour = torch.tensor(disc((3.0, 4.0), 2.0, segments=3), requires_grad=True)

    def vertices(points: torch.Tensor) -> torch.Tensor:
        segments = contour_segments(points)
        counts = torch.tensor([4, 2, 3])
        return flatten_segments(segments, counts, torch.tensor([1, 2, 0]))[0]

    assert torch.autograd.gradcheck(vertices, (contour,))

"""ACAP angles, the tone blur and loss, and the tone schedule (wai_font.losses)."""

from __future__ import annotations

import math

import pytest
import torch

from wai_font.errors import ConfigError
from wai_font.losses import (acap_loss, acap_losses, gaussian_blur, tone_loss, tone_schedule, tone_weight,
                             triangle_angles)


def _fan(n: int = 7, dtype: torch.dtype = torch.float64) -> tuple[torch.Tensor, torch.Tensor]:
    """A convex n-gon with an irregular radius, fan-triangulated from point 0."""
    k = torch.arange(n, dtype=dtype)
    radius = 100.0 + 20.0 * torch.sin(3.0 * k)
    angle = 2.0 * math.pi * k / n
    points = torch.stack([radius * torch.cos(angle), radius * torch.sin(angle)], dim=1) + 300.0
    triangles = torch.tensor([[0, i, i + 1] for i in range(1, n - 1)])
    return points, triangles


# smoke


def test_smoke_acap_and_tone() -> None:
    points, triangles = _fan()
    assert acap_loss(points, triangles, triangle_angles(points, triangles)).item() == 0.0
    render = torch.rand(1, 32, 32)
    assert tone_loss(render, gaussian_blur(render[:, None], 4.0, 15)[:, 0], 4.0, 15).shape == (1,)


# bad input


def test_acap_rejects_mismatched_shapes() -> None:
    points, triangles = _fan()
    with pytest.raises(ValueError, match="reference_angles"):
        acap_loss(points, triangles, torch.zeros(2, 3))
    with pytest.raises(ValueError, match=r"\(N, 2\)"):
        triangle_angles(points[:, :1], triangles)
    with pytest.raises(ValueError, match="outside"):
        triangle_angles(points, triangles + 10)
    with pytest.raises(ValueError, match="integer"):
        triangle_angles(points, triangles.double())
    with pytest.raises(ValueError, match="one triangulation"):
        acap_losses([points], [triangles, triangles], [triangle_angles(points, triangles)])


def test_tone_rejects_bad_options_and_shapes() -> None:
    render = torch.rand(2, 32, 32)
    with pytest.raises(ValueError, match="reference_blurred"):
        tone_loss(render, torch.zeros(2, 32, 31), 4.0, 15)
    with pytest.raises(ValueError, match=r"\(B, H, W\)"):
        tone_loss(render[0], render[0], 4.0, 15)
    with pytest.raises(ConfigError, match="odd"):
        gaussian_blur(render[:, None], 4.0, 16)
    with pytest.raises(ConfigError, match="too large"):
        gaussian_blur(render[:, None], 30.0, 201)
    with pytest.raises(ConfigError, match="sigma"):
        gaussian_blur(render[:, None], 0.0, 15)


# shapes


def test_shapes() -> None:
    points, triangles = _fan(9)
    assert triangle_angles(points, triangles).shape == (7, 3)
    assert acap_loss(points, triangles, triangle_angles(points, triangles)).shape == ()
    other, other_triangles = _fan(5)
    per_glyph = acap_losses(
        [points, other],
        [triangles, other_triangles],
        [triangle_angles(points, triangles), triangle_angles(other, other_triangles)],
    )
    assert per_glyph.shape == (2,)
    assert gaussian_blur(torch.rand(3, 2, 20, 30), 3.0, 11).shape == (3, 2, 20, 30)
    assert tone_loss(torch.rand(3, 20, 30), torch.rand(3, 20, 30), 3.0, 11).shape == (3,)


# behaviour


def test_angles_are_interior_angles_signed_by_orientation() -> None:
    right = torch.tensor([[0.0, 0.0], [4.0, 0.0], [0.0, 3.0]], dtype=torch.float64)
    angles = triangle_angles(right, torch.tensor([[0, 1, 2]]))[0]
    assert angles[0].item() == pytest.approx(math.pi / 2)
    assert angles[1].item() == pytest.approx(math.atan2(3.0, 4.0))
    assert angles.sum().item() == pytest.approx(math.pi)
    flipped = triangle_angles(right, torch.tensor([[0, 2, 1]]))[0]
    assert flipped.sum().item() == pytest.approx(-math.pi)


def _transformed(points: torch.Tensor, matrix: list[list[float]], shift: list[float]) -> torch.Tensor:
    return points @ torch.tensor(matrix, dtype=points.dtype).T + torch.tensor(shift, dtype=points.dtype)


def test_acap_ignores_similarity_transforms_and_sees_shear() -> None:
    points, triangles = _fan(11)
    reference = triangle_angles(points, triangles)
    c, s = math.cos(0.7), math.sin(0.7)
    similar = {
        "translation": _transformed(points, [[1, 0], [0, 1]], [37.0, -12.5]),
        "rotation": _transformed(points, [[c, -s], [s, c]], [0.0, 0.0]),
        "uniform scale": _transformed(points, [[1.8, 0], [0, 1.8]], [0.0, 0.0]),
    }
    for name, moved in similar.items():
        assert acap_loss(moved, triangles, reference).item() < 1e-6, name
    sheared = _transformed(points, [[1.0, 0.4], [0.0, 1.0]], [0.0, 0.0])
    assert acap_loss(sheared, triangles, reference).item() > 1e-3


def test_acap_averages_per_control_point() -> None:
    # Two triangles share corner 0; moving point 3 changes only the second triangle's angles.
    points = torch.tensor([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]], dtype=torch.float64)
    triangles = torch.tensor([[0, 1, 2], [0, 2, 3]])
    reference = triangle_angles(points, triangles)
    moved = points.clone()
    moved[3] = torch.tensor([-1.0, -0.5], dtype=torch.float64)
    change = (triangle_angles(moved, triangles) - reference).square()
    per_point = [
        (change[0, 0] + change[1, 0]) / 2,
        change[0, 1],
        (change[0, 2] + change[1, 1]) / 2,
        change[1, 2],
    ]
    expected = torch.stack(per_point).mean()
    assert acap_loss(moved, triangles, reference).item() == pytest.approx(expected.item())


def test_acap_without_triangles_is_zero_with_a_gradient() -> None:
    points = torch.rand(2, 2, requires_grad=True)
    loss = acap_loss(points, torch.zeros(0, 3, dtype=torch.long), torch.zeros(0, 3))
    loss.backward()
    assert loss.item() == 0.0
    assert torch.equal(points.grad, torch.zeros(2, 2))


def test_degenerate_triangle_gives_finite_gradient() -> None:
    points = torch.tensor([[1.0, 1.0], [1.0, 1.0], [1.0, 1.0], [3.0, 1.0], [5.0, 1.0]], requires_grad=True)
    triangles = torch.tensor([[0, 1, 2], [0, 3, 4]])
    loss = acap_loss(points, triangles, torch.full((2, 3), 0.3))
    loss.backward()
    assert torch.isfinite(loss)
    assert torch.isfinite(points.grad).all()


def test_tone_loss_zero_at_start_and_grows_with_change() -> None:
    yy, xx = torch.meshgrid(torch.arange(48.0), torch.arange(48.0), indexing="ij")
    disc = ((yy - 24) ** 2 + (xx - 24) ** 2 < 100).double()[None]
    reference = gaussian_blur(disc[:, None], 5.0, 31)[:, 0]
    assert tone_loss(disc, reference, 5.0, 31).item() == 0.0
    near = torch.roll(disc, shifts=2, dims=-1)
    far = torch.roll(disc, shifts=8, dims=-1)
    assert 0.0 < tone_loss(near, reference, 5.0, 31).item() < tone_loss(far, reference, 5.0, 31).item()


def test_tone_loss_is_the_same_for_coverage_and_gray() -> None:
    coverage = torch.rand(2, 24, 24, dtype=torch.float64)
    initial = torch.rand(2, 24, 24, dtype=torch.float64)
    of_coverage = tone_loss(coverage, gaussian_blur(initial[:, None], 3.0, 15)[:, 0], 3.0, 15)
    of_gray = tone_loss(1 - coverage, gaussian_blur(1 - initial[:, None], 3.0, 15)[:, 0], 3.0, 15)
    torch.testing.assert_close(of_coverage, of_gray)


def test_blur_matches_kornia_and_keeps_constants() -> None:
    from kornia.filters import gaussian_blur2d

    images = torch.rand(2, 1, 60, 45)
    expected = gaussian_blur2d(images, (31, 31), (6.0, 6.0), border_type="reflect")
    torch.testing.assert_close(gaussian_blur(images, 6.0, 31), expected, atol=1e-6, rtol=0)
    torch.testing.assert_close(gaussian_blur(torch.ones(1, 1, 40, 40), 30.0, 79), torch.ones(1, 1, 40, 40))


def test_tone_weight_matches_design_schedule() -> None:
    for step in (0, 92, 300, 499):
        assert tone_weight(step) == pytest.approx(100 * math.exp(-((step - 300) ** 2) / 1800), rel=1e-12)
    assert tone_weight(300) == 100.0
    assert tone_weight(240) == pytest.approx(13.5335, rel=1e-4)


def test_tone_schedule_scales_with_the_run_and_is_the_papers_at_500_steps() -> None:
    """Issue 21: the bump stayed at step 300 whatever --steps was, so a 100-step run had no tone loss."""
    assert all(tone_schedule(step, 500) == tone_weight(step) for step in range(500))
    short = [tone_schedule(step, 100) for step in range(100)]
    assert max(short) == 100.0 and short.index(100.0) == 60
    assert short[54] == pytest.approx(100 * math.exp(-0.5), rel=1e-12)  # one width (6 steps) away
    assert max(tone_weight(step) for step in range(100)) < 1e-7  # the fixed bump never arrived
    with pytest.raises(ConfigError):
        tone_schedule(0, 0)


# gradcheck


def test_gradcheck_triangle_angles_and_acap() -> None:
    points, triangles = _fan(6)
    reference = triangle_angles(points, triangles).detach() + 0.05
    points = points.clone().requires_grad_(True)
    assert torch.autograd.gradcheck(lambda p: triangle_angles(p, triangles), (points,))
    assert torch.autograd.gradcheck(lambda p: acap_loss(p, triangles, reference), (points,))


def test_gradcheck_tone_loss() -> None:
    render = torch.rand(2, 9, 11, dtype=torch.float64, requires_grad=True)
    reference = gaussian_blur(torch.rand(2, 1, 9, 11, dtype=torch.float64), 1.5, 7)[:, 0]
    assert torch.autograd.gradcheck(lambda r: tone_loss(r, reference, 1.5, 7), (render,))

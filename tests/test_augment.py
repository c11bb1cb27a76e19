"""Random perspective and crop with a caller's generator (wai_font.augment)."""

from __future__ import annotations

import dataclasses

import pytest
import torch

from wai_font.augment import AugmentConfig, augment
from wai_font.errors import ConfigError


def _letter(batch: int, size: int = 64) -> torch.Tensor:
    """Black bars on white: an image whose every crop and warp is visibly different."""
    images = torch.ones(batch, 3, size, size)
    images[:, :, size // 4 : size // 2, size // 8 : size - size // 8] = 0.0
    images[:, :, :, size // 3 : size // 3 + 4] = 0.0
    return images


def _seeded(seed: int) -> torch.Generator:
    return torch.Generator().manual_seed(seed)


# smoke


def test_smoke_with_paper_config() -> None:
    config = AugmentConfig()
    views = augment(torch.rand(1, 3, 600, 600), _seeded(0), **dataclasses.asdict(config))
    assert views.shape == (1, 3, 512, 512)


# bad input


@pytest.mark.parametrize(
    ("field", "value"), [("distortion", 1.5), ("p", -0.1), ("crop_size", 0)]
)
def test_config_rejects_out_of_range(field: str, value: float) -> None:
    with pytest.raises(ConfigError, match="must be"):
        AugmentConfig(**{field: value})
    with pytest.raises(ConfigError, match="must be"):
        augment(_letter(1), _seeded(0), **{"crop_size": 32, field: value})


def test_rejects_crop_larger_than_image_and_non_rgb() -> None:
    with pytest.raises(ConfigError, match="larger than the 64x64"):
        augment(_letter(1), _seeded(0), crop_size=65)
    with pytest.raises(ValueError, match=r"\(B, 3, H, W\)"):
        augment(torch.ones(1, 1, 64, 64), _seeded(0), crop_size=32)


# shapes


@pytest.mark.parametrize("batch", [1, 4])
def test_shapes(batch: int) -> None:
    views = augment(_letter(batch, 80), _seeded(1), crop_size=48)
    assert views.shape == (batch, 3, 48, 48)
    assert views.dtype == torch.float32


# behaviour


def test_same_seed_same_views_different_seed_different() -> None:
    images = _letter(4)
    first = augment(images, _seeded(7), crop_size=48)
    assert torch.equal(first, augment(images, _seeded(7), crop_size=48))
    assert not torch.equal(first, augment(images, _seeded(8), crop_size=48))


def test_each_image_gets_its_own_parameters() -> None:
    views = augment(_letter(4), _seeded(3), p=1.0, crop_size=48)
    assert not torch.equal(views[0], views[1])


def test_no_warp_and_full_crop_is_identity() -> None:
    images = torch.rand(3, 3, 40, 40)
    assert torch.equal(augment(images, _seeded(0), p=0.0, crop_size=40), images)


def test_no_warp_is_a_plain_crop() -> None:
    images = torch.rand(2, 3, 40, 40)
    views = augment(images, _seeded(5), p=0.0, crop_size=30)
    for view, image in zip(views, images):
        found = [
            (y, x) for y in range(11) for x in range(11) if torch.equal(image[:, y : y + 30, x : x + 30], view)
        ]
        assert len(found) == 1


@pytest.mark.parametrize("fill", [1.0, 0.0, 0.25])
def test_uncovered_corners_get_the_fill(fill: float) -> None:
    images = torch.full((8, 3, 64, 64), 0.5)
    views = augment(images, _seeded(11), distortion=1.0, p=1.0, crop_size=64, fill=fill)
    corners = views[:, :, 0, 0]
    # Each corner moves inwards by a uniform amount; with distortion 1 most images leave the pixel uncovered.
    assert (corners == fill).all(dim=1).sum() >= 4
    assert ((corners == fill) | (corners == 0.5) | ((corners - fill) * (corners - 0.5) < 0)).all()
    # The centre stays inside the warped image unless all four corners come close to it (distortion 1).
    assert (views[:, :, 32, 32] == 0.5).all(dim=1).sum() >= 6


def test_gradient_reaches_the_image() -> None:
    images = _letter(2).requires_grad_(True)
    augment(images, _seeded(4), p=1.0, crop_size=48).sum().backward()
    assert images.grad is not None
    assert (images.grad != 0).any(dim=(1, 2, 3)).all()


def test_an_images_view_depends_only_on_its_own_generator() -> None:
    """Issue 21: a glyph's views are the same whether it is augmented alone or in a batch with others."""
    images, shared = _letter(3), _seeded(2)
    batched = augment(images, [_seeded(1), shared, shared], p=1.0, crop_size=48)
    assert torch.equal(batched[0], augment(images[:1], [_seeded(1)], p=1.0, crop_size=48)[0])
    # One generator serving two images: they draw from it in turn, as from one generator for both.
    assert torch.equal(batched[1:], augment(images[1:], _seeded(2), p=1.0, crop_size=48))
    with pytest.raises(ValueError, match="one torch.Generator per batch element"):
        augment(images, [_seeded(1)], crop_size=48)


def test_parameters_come_only_from_the_generator() -> None:
    images = _letter(2)
    torch.manual_seed(0)
    first = augment(images, _seeded(9), crop_size=48)
    torch.manual_seed(123)
    assert torch.equal(first, augment(images, _seeded(9), crop_size=48))


# gradcheck


def test_gradcheck_warp_and_crop() -> None:
    images = torch.rand(2, 3, 8, 8, dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(
        lambda x: augment(x, _seeded(6), distortion=0.6, p=1.0, crop_size=6, fill=1.0), (images,)
    )

"""Random perspective and random crop: the views of the glyph that score distillation sees.

Stable Diffusion's gradient on a single fixed view of a black-on-white letter pushes the outline to
match one framing of the concept; on randomly distorted views it has to improve the shape itself. The
paper (with the official code's values) applies, to every rendered RGB image before the VAE:

1. a random perspective with probability ``p = 0.7``: each of the four image corners moves inwards by
   an independent uniform amount in ``[0, distortion * (size - 1) / 2]`` along each axis
   (``distortion = 0.5``), and the image is warped by the homography that takes the corners there
   (kornia's ``RandomPerspective`` semantics, bilinear, corner pixel centres at ``0`` and ``size - 1``);
2. a random ``512 x 512`` crop of the ``600 x 600`` canvas at a uniform integer offset.

Every image of a batch gets its own parameters, drawn from its own ``torch.Generator`` (one per image; one
generator may serve several images, which then draw from it one after the other). kornia's augmentation
classes draw them from the global RNG, which would make two runs with the same seed differ as soon as
anything else draws random numbers, and a batch's draws would depend on its other images; so
:func:`augment` draws them from the generators it is given and applies them with kornia's functional
``get_perspective_transform`` and ``warp_perspective``, which are deterministic. An image's views are
then the same whatever else is in its batch.

The perspective leaves four triangles at the image corners that no source pixel covers. The official code
fills them with black (kornia's zero padding), which the diffusion model sees as ink next to a
black-on-white letter. The fill is a parameter here and defaults to white, the canvas's paper colour:
``warp(x - fill) + fill`` turns the warp's zero padding into ``fill`` exactly, and its bilinear edge into
a blend of image and fill, with no second pass. Pass ``fill=0.0`` to reproduce the official images.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import torch
from torch import Tensor

from wai_font.errors import ConfigError, check_number

__all__ = ["AugmentConfig", "Generators", "augment", "per_element"]


def _check_options(distortion: float, p: float, crop_size: int) -> None:
    if not 0.0 <= distortion <= 1.0:
        raise ConfigError(f"The perspective distortion must be between 0 and 1, got {distortion}.")
    if not 0.0 <= p <= 1.0:
        raise ConfigError(f"The perspective probability p must be between 0 and 1, got {p}.")
    if crop_size < 1:
        raise ConfigError(f"The augmentation crop size must be a positive number of pixels, got {crop_size}.")


@dataclass(frozen=True)
class AugmentConfig:
    """How the rendered glyph is distorted before guidance (defaults: the paper's values)."""

    distortion: float = 0.5
    """Perspective strength in [0, 1]: a corner moves inwards by up to this fraction of half the image size."""

    p: float = 0.7
    """Probability that an image gets the perspective warp (the crop always applies)."""

    crop_size: int = 512
    """Side of the square random crop in pixels; the guidance model's input size (SD-1.5: 512)."""

    fill: float = 1.0
    """Value of the corners the perspective uncovers: 1.0 is the canvas's white, 0.0 the official black."""

    def __post_init__(self) -> None:
        _check_options(self.distortion, self.p, self.crop_size)
        check_number("fill", self.fill, low=0, high=1, hint="0 black, 1 the canvas's white")


Generators = torch.Generator | Sequence[torch.Generator]
"""One ``torch.Generator`` per batch element, or one for all of them (each element draws after the one before)."""


def per_element(generators: Generators, batch: int) -> list[torch.Generator]:
    """The generator of each of ``batch`` elements; anything but one per element, all on one device, is refused."""
    found = [generators] * batch if isinstance(generators, torch.Generator) else list(generators)
    if len(found) != batch or not all(isinstance(g, torch.Generator) for g in found):
        raise ValueError(f"give one torch.Generator per batch element: {batch} elements, {len(found)} generators")
    if len({str(g.device) for g in found}) > 1:
        raise ValueError("the generators of one batch must all be on one device")
    return found


def _draw_parameters(generator: torch.Generator, height: int, width: int, distortion: float, p: float,
                     crop_size: int) -> tuple[Tensor, Tensor, int, int]:
    """One image's parameters, in a fixed order: whether it is warped, its four corner insets, its crop offset.

    Shape:
        -> warped (), inset corners (4, 2) ``(x, y)`` clockwise from top left (float32, generator's device), y, x
    """
    device = generator.device
    warped = torch.rand((), generator=generator, device=device) < p
    extent = torch.tensor([width - 1.0, height - 1.0], device=device)
    start = torch.tensor([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], device=device) * extent
    inward = torch.tensor([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]], device=device)
    amount = torch.rand((4, 2), generator=generator, device=device) * (distortion * extent / 2)
    offset_y = torch.randint(0, height - crop_size + 1, (), generator=generator, device=device)
    offset_x = torch.randint(0, width - crop_size + 1, (), generator=generator, device=device)
    return warped, start + inward * amount, int(offset_y), int(offset_x)


def augment(
    images: Tensor,
    generators: Generators,
    *,
    distortion: float = 0.5,
    p: float = 0.7,
    crop_size: int = 512,
    fill: float = 1.0,
) -> Tensor:
    """Random perspective (probability ``p``) then a random square crop, with fresh parameters per image.

    Image ``i``'s randomness comes from ``generators[i]`` alone, in a fixed order (whether it is warped, its
    corner insets, its crop offset), drawn whether or not it is warped, so the same seed gives the same
    view on any device and in any batch. Parameters are drawn on the generators' device and moved to the
    images'. The result is
    differentiable with respect to ``images``. With ``p = 0`` and ``crop_size`` equal to the image size
    this is the identity, exactly.

    Args:
        images: RGB renders in [0, 1], black glyph on white.
        generators: one random stream per image, or one for all (the images draw from it in turn).
        distortion: perspective strength in [0, 1] (see :class:`AugmentConfig`).
        p: probability of the perspective warp per image.
        crop_size: side of the output; at most the image's height and width.
        fill: value of the corners the warp uncovers.

    Shape:
        (B, 3, H, W) -> (B, 3, crop_size, crop_size)
    """
    from kornia.geometry.transform import get_perspective_transform, warp_perspective

    _check_options(distortion, p, crop_size)
    if images.ndim != 4 or images.shape[1] != 3:
        raise ValueError(f"augment takes RGB images of shape (B, 3, H, W), got {tuple(images.shape)}")
    batch, _, height, width = images.shape
    if crop_size > min(height, width):
        raise ConfigError(
            f"The augmentation crop size {crop_size} is larger than the {height}x{width} render; "
            f"use a crop size of at most {min(height, width)} or a larger canvas."
        )

    warped_mask, end, offset_y, offset_x = zip(*(_draw_parameters(g, height, width, distortion, p, crop_size)
                                                 for g in per_element(generators, batch)))
    warped_index = torch.stack(warped_mask).nonzero().squeeze(1).to(images.device)
    if warped_index.numel():
        # kornia solves for and inverts the homography; half precision is not enough for that.
        work_dtype = images.dtype if images.dtype in (torch.float32, torch.float64) else torch.float32
        end = torch.stack(end)
        start = torch.tensor([[0.0, 0.0], [width - 1.0, 0.0], [width - 1.0, height - 1.0], [0.0, height - 1.0]],
                             device=end.device).expand_as(end)
        homography = get_perspective_transform(start, end).to(images.device, work_dtype)[warped_index]
        selected = images.index_select(0, warped_index).to(work_dtype)
        warped = warp_perspective(selected - fill, homography, (height, width), align_corners=True) + fill
        images = images.index_copy(0, warped_index, warped.to(images.dtype))

    return torch.stack(
        [
            image[:, y : y + crop_size, x : x + crop_size]
            for image, y, x in zip(images, offset_y, offset_x)
        ]
    )

"""The two regularisers that keep a Word-As-Image glyph legible: ACAP angles and tone.

Score distillation pulls the outline towards the concept; two losses pull it back towards the letter.
In the paper's notation (section 3.3) the total objective per step ``t`` is::

    L = L_sds + alpha * L_acap + beta_t * L_tone

**ACAP (as-conformal-as-possible).** The glyph's control polygon is triangulated once, before the
optimisation, with a constrained Delaunay triangulation (its boundary edges kept, holes respected).
Every control point ``p_i`` is a corner of ``m_i`` triangles; ``phi_i^j`` is the interior angle at that
corner in the initial outline and ``phi_hat_i^j`` the same angle now. A conformal map preserves angles,
so the loss is the squared angle change, averaged per control point, then over the ``k`` points::

    L_acap = 1/k * sum_i ( 1/m_i * sum_j (phi_hat_i^j - phi_i^j)^2 )

The paper writes the inner term as a sum over ``j``; taking its mean instead keeps the loss at the scale
of a single squared angle difference whatever the triangulation's valence (a polygon triangulation has
about three corners per point, so the paper's form is about 3x larger) and does not let a point of high
valence dominate. ``alpha`` defaults to 0.5. Translation, rotation and uniform scale leave every angle
unchanged, so they cost nothing; shear and local squashing do.

Angles here are signed by the triangle's orientation: ``atan2(cross, dot)`` of the two edge vectors
leaving the corner. For a triangle that keeps its orientation this is the ordinary interior angle
(up to a common sign); a triangle that folds over changes the sign of all its angles and so pays for
the fold instead of looking undeformed.

**Tone.** A low-pass filter ``G`` (Gaussian, sigma 30 px, kernel 201 on the 600 px canvas) removes the
outline's detail and keeps its distribution of ink, the letter's "tone". The loss compares the blurred
current render with the blurred initial render::

    L_tone = || G(render) - G(render_initial) ||_2^2     (mean over pixels, per glyph)

Its weight follows a Gaussian bump over the steps, ``beta_t = 100 * exp(-(t - 300)^2 / (2 * 30^2))``
(:func:`tone_weight`): negligible early, so the concept can emerge, strongest around step 300.

Glyphs of one build have different triangle counts, so ACAP is a per-glyph function;
:func:`acap_losses` evaluates a list of glyphs and returns the per-glyph values the report shows.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import torch
from torch import Tensor

from wai_font.errors import ConfigError

__all__ = [
    "acap_loss",
    "acap_losses",
    "gaussian_blur",
    "tone_loss",
    "tone_weight",
    "triangle_angles",
]


def _check_triangles(points: Tensor, triangles: Tensor) -> None:
    if points.ndim != 2 or points.shape[1] != 2:
        raise ValueError(f"points must have shape (N, 2), got {tuple(points.shape)}")
    if triangles.ndim != 2 or triangles.shape[1] != 3:
        raise ValueError(f"triangles must have shape (T, 3), got {tuple(triangles.shape)}")
    if triangles.dtype not in (torch.int32, torch.int64):
        raise ValueError(f"triangles must hold integer point indices, got dtype {triangles.dtype}")
    if triangles.numel() and (int(triangles.min()) < 0 or int(triangles.max()) >= points.shape[0]):
        raise ValueError(f"triangles index points outside 0..{points.shape[0] - 1}")


def triangle_angles(points: Tensor, triangles: Tensor) -> Tensor:
    """The signed interior angle at each corner of each triangle.

    The angle at corner ``a`` of triangle ``(a, b, c)`` is ``atan2(cross(b - a, c - a), dot(b - a, c - a))``:
    positive for triangles whose corners turn the way the frame's x axis turns into its y axis, negative
    for the others, and its magnitude is the ordinary interior angle. ``atan2`` of cross and dot is accurate
    for angles near 0 and pi, where ``acos`` of a normalised dot product loses digits and has an infinite
    derivative. A corner whose two edges have zero length (coincident points) gets angle 0 and a zero
    gradient instead of ``atan2(0, 0)``'s NaN gradient.

    Args:
        points: control point positions, any frame (canvas pixels in practice).
        triangles: indices into ``points``, one row per triangle.

    Returns:
        Angles in radians; column ``j`` is the angle at the corner ``triangles[:, j]``.

    Shape:
        points (N, 2), triangles (T, 3) -> (T, 3)
    """
    _check_triangles(points, triangles)
    corners = points[triangles.long()]  # (T, 3, 2)
    to_next = corners.roll(-1, dims=1) - corners
    to_prev = corners.roll(1, dims=1) - corners
    cross = to_next[..., 0] * to_prev[..., 1] - to_next[..., 1] * to_prev[..., 0]
    dot = (to_next * to_prev).sum(dim=-1)
    # The double where keeps NaN out of the backward pass: the unused branch is still differentiated.
    degenerate = (cross == 0) & (dot == 0)
    safe_cross = torch.where(degenerate, torch.zeros_like(cross), cross)
    safe_dot = torch.where(degenerate, torch.ones_like(dot), dot)
    return torch.where(degenerate, torch.zeros_like(cross), torch.atan2(safe_cross, safe_dot))


def acap_loss(points: Tensor, triangles: Tensor, reference_angles: Tensor) -> Tensor:
    """As-conformal-as-possible loss of one glyph: mean over control points of their mean squared angle change.

    Each corner's squared difference to its reference angle is accumulated at the control point it belongs to
    (``index_add_``); each point's sum is divided by its corner count; the loss is the mean over the points
    that are a corner of at least one triangle. The triangulation's connectivity is fixed: pass the same
    ``triangles`` every step and ``reference_angles = triangle_angles(initial_points, triangles)``.

    A glyph without triangles (too few points to triangulate) gives ``0 * points.sum()``: a zero that keeps a
    gradient path, so the optimiser's backward pass needs no special case.

    Args:
        points: current control point positions.
        triangles: the triangulation of the initial outline.
        reference_angles: the angles of ``triangles`` on the initial outline (no gradient needed).

    Returns:
        Scalar loss in radians squared.

    Shape:
        points (N, 2), triangles (T, 3), reference_angles (T, 3) -> ()
    """
    _check_triangles(points, triangles)
    if reference_angles.shape != triangles.shape:
        raise ValueError(
            f"reference_angles must match triangles' shape {tuple(triangles.shape)}, "
            f"got {tuple(reference_angles.shape)}"
        )
    if triangles.shape[0] == 0:
        return 0.0 * points.sum()
    squared_change = (triangle_angles(points, triangles) - reference_angles.to(points)).square()
    corner_points = triangles.long().reshape(-1)
    per_point_sum = points.new_zeros(points.shape[0]).index_add(0, corner_points, squared_change.reshape(-1))
    per_point_count = points.new_zeros(points.shape[0]).index_add(
        0, corner_points, torch.ones_like(squared_change).reshape(-1)
    )
    used = per_point_count > 0
    return (per_point_sum[used] / per_point_count[used]).mean()


def acap_losses(
    points: Sequence[Tensor], triangles: Sequence[Tensor], reference_angles: Sequence[Tensor]
) -> Tensor:
    """:func:`acap_loss` for each glyph of a build, stacked; glyphs may have different point and triangle counts.

    A build holds a handful of glyphs, so a loop costs nothing next to one UNet call, and it keeps every
    glyph's value separate for the report. Sum the result for the batch objective.

    Shape:
        G sequences of (N_g, 2), (T_g, 3), (T_g, 3) -> (G,)
    """
    if not (len(points) == len(triangles) == len(reference_angles)):
        raise ValueError(
            f"acap_losses needs one triangulation and reference per glyph, got {len(points)} point sets, "
            f"{len(triangles)} triangulations and {len(reference_angles)} references"
        )
    if not points:
        raise ValueError("acap_losses needs at least one glyph")
    return torch.stack([acap_loss(p, t, r) for p, t, r in zip(points, triangles, reference_angles)])


def _blur_matrix(size: int, kernel_size: int, sigma: float, like: Tensor) -> Tensor:
    """The 1-D Gaussian filter with reflected border as a matrix: ``(A @ x)[i] = sum_k w[k] * x[reflect(i + k - r)]``.

    Shape:
        -> (size, size), on ``like``'s device and dtype
    """
    from kornia.filters import get_gaussian_kernel1d

    radius = kernel_size // 2
    weights = get_gaussian_kernel1d(kernel_size, sigma, device=like.device, dtype=like.dtype)[0]
    rows = torch.arange(size, device=like.device)[:, None].expand(size, kernel_size)
    columns = (rows + torch.arange(-radius, radius + 1, device=like.device)).abs()
    columns = torch.where(columns > size - 1, 2 * (size - 1) - columns, columns)
    matrix = torch.zeros(size, size, device=like.device, dtype=like.dtype)
    return matrix.index_put_((rows, columns), weights.expand(size, kernel_size), accumulate=True)


def gaussian_blur(images: Tensor, sigma: float = 30.0, kernel_size: int = 201) -> Tensor:
    """The tone loss's low-pass filter ``G``: a normalised Gaussian with a reflected border.

    The values are those of ``kornia.filters.gaussian_blur2d(images, kernel_size, (sigma, sigma),
    border_type="reflect")`` (to float rounding, about 1e-6). The reflected border (``dcba|abcd|dcba``) does
    not darken or lighten the image's edges the way a zero or constant pad would, and because the kernel sums
    to one the filter commutes with ``1 - x``: blurring coverage or the gray image gives the same tone loss.
    The paper's kernel, 201 taps for sigma 30, spans +-3.3 sigma.

    The separable filter is applied as two matrix products, ``A_H @ image @ A_W^T``, with kornia's 1-D kernel
    and the reflection folded into the banded matrices ``A``: on a CPU the backward pass of this form is about
    100x faster than that of a 201-tap convolution (3 ms against 270 ms per 600 px glyph), which keeps the
    tone loss a negligible part of an optimisation step.

    Args:
        images: any values (coverage in practice).
        sigma: standard deviation in pixels, > 0.
        kernel_size: taps per axis, odd, and at most ``2 * min(H, W) - 1`` (reflection needs the pad to be
            smaller than the image).

    Shape:
        (B, C, H, W) -> (B, C, H, W)
    """
    if images.ndim != 4:
        raise ValueError(f"gaussian_blur takes images of shape (B, C, H, W), got {tuple(images.shape)}")
    if not sigma > 0:
        raise ConfigError(f"The tone blur sigma must be positive, got {sigma}.")
    if kernel_size < 1 or kernel_size % 2 == 0:
        raise ConfigError(f"The tone blur kernel size must be a positive odd number, got {kernel_size}.")
    height, width = images.shape[-2:]
    if kernel_size // 2 >= min(height, width):
        raise ConfigError(
            f"The tone blur kernel size {kernel_size} is too large for a {height}x{width} image; "
            f"use at most {2 * min(height, width) - 1}."
        )
    rows = _blur_matrix(height, kernel_size, sigma, images)
    columns = rows if width == height else _blur_matrix(width, kernel_size, sigma, images)
    return rows @ images @ columns.T


def tone_loss(render: Tensor, reference_blurred: Tensor, sigma: float = 30.0, kernel_size: int = 201) -> Tensor:
    """Tone loss per glyph: mean squared difference between the blurred render and the blurred initial render.

    ``render`` is the rasterizer's un-augmented coverage (1 = ink, 0 = paper) on the full canvas, one glyph
    per batch element; the gray image ``1 - coverage`` gives the same value (see :func:`gaussian_blur`).
    Compute ``reference_blurred = gaussian_blur(initial_render[:, None], sigma, kernel_size)[:, 0]`` once.

    Returns:
        One value per glyph; weight it with :func:`tone_weight` and sum over glyphs.

    Shape:
        render (B, H, W), reference_blurred (B, H, W) -> (B,)
    """
    if render.ndim != 3:
        raise ValueError(f"tone_loss takes renders of shape (B, H, W), got {tuple(render.shape)}")
    if reference_blurred.shape != render.shape:
        raise ValueError(
            f"reference_blurred must match the render's shape {tuple(render.shape)}, "
            f"got {tuple(reference_blurred.shape)}"
        )
    blurred = gaussian_blur(render[:, None], sigma, kernel_size)[:, 0]
    return (blurred - reference_blurred.to(blurred)).square().mean(dim=(-2, -1))


def tone_schedule(step: int, steps: int, *, peak: float = 100.0, center_fraction: float = 0.6,
                  width_fraction: float = 0.06) -> float:
    """β_t of a run of ``steps``: the paper's bump (:func:`tone_weight`) with its centre and width scaled
    with the run, as the learning-rate warm-up is (the paper: centre 300, width 30 of 500 steps).

    A 500-step run gets exactly the paper's weights; a 100-step run its bump at step 60, width 6, so a
    short trial run gets the tone loss too instead of none (a fixed bump at step 300 never arrives).
    """
    if not steps >= 1:
        raise ConfigError(f"The tone schedule needs at least one step, got {steps}.")
    return tone_weight(step, peak, center_fraction * steps, width_fraction * steps)


def tone_weight(step: int, peak: float = 100.0, center: float = 300.0, width: float = 30.0) -> float:
    """The paper's tone-loss schedule ``beta_t = peak * exp(-(t - center)^2 / (2 * width^2))``.

    With the defaults: 100 at step 300, 13.5 at 240 and 360, 1.1 at 210 and 390, and below 1e-5 before step 125
    and after step 475, so the tone loss acts only in the middle of a 500-step run.
    """
    if not width > 0:
        raise ConfigError(f"The tone weight width must be positive, got {width}.")
    return peak * math.exp(-((step - center) ** 2) / (2.0 * width**2))

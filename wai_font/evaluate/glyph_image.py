"""A glyph as the letter classifier sees it: the optimiser's canvas frame, cut to its safe window, 64 px.

The classifier must see a letter exactly where and how big wai-font puts it, in training and in
evaluation alike, or its scores would measure the frame instead of the outline. So the image comes
from the same three steps the optimiser uses: the outline read by :func:`wai_font.fontio.read_glyph`,
placed by :func:`wai_font.geometry.fit_frame` (cap height 360 px on the 600 px canvas, centred,
shrunk only when it would leave the window every 512 px crop contains), and filled by
:func:`wai_font.render.rasterize_batch` with exact coverage.

Only the safe window (88..512 px) is kept, scaled to :data:`IMAGE_SIZE` pixels: nothing of a glyph
ever lies outside it, and cropping to it gives the letters 40% more pixels than the whole canvas
would. The scale is the font's (cap height), not the glyph's own box, so ``o`` stays smaller than
``O`` and ``c`` than ``C``: the size is part of what tells them apart. Rasterizing straight at 64 px
with exact coverage is the box-filtered image of the outline, what a 600 px render averaged down
would approximate.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch

from wai_font.fontio.types import FontMetrics
from wai_font.geometry.frame import fit_frame
from wai_font.render import rasterize_batch

IMAGE_SIZE = 64
"""Side of the classifier's square input, in pixels."""

CANVAS_SIZE = 600
CROP_SIZE = 512
_WINDOW_START = float(CANVAS_SIZE - CROP_SIZE)
_WINDOW_SIZE = float(2 * CROP_SIZE - CANVAS_SIZE)


def framed_contours(contours_font: Sequence[np.ndarray], metrics: FontMetrics) -> list[torch.Tensor]:
    """Contours in font units -> float32 contours in the classifier image's pixels (y down)."""
    frame = fit_frame(contours_font, metrics, canvas_size=CANVAS_SIZE, crop_size=CROP_SIZE)
    to_image = IMAGE_SIZE / _WINDOW_SIZE
    return [
        torch.from_numpy((frame.font_to_canvas(np.asarray(contour, dtype=np.float64)) - _WINDOW_START) * to_image)
        .to(torch.float32)
        for contour in contours_font
    ]


def glyph_images(shapes: Sequence[tuple[Sequence[np.ndarray], FontMetrics]]) -> torch.Tensor:
    """Coverage images of glyphs, each given as (contours in font units, its font's metrics).

    Shape:
        ``B`` glyphs -> ``(B, 1, IMAGE_SIZE, IMAGE_SIZE)``, float32 in ``[0, 1]``, ink = 1.
    """
    framed = [framed_contours(contours, metrics) for contours, metrics in shapes]
    with torch.no_grad():
        images = rasterize_batch(framed, IMAGE_SIZE, IMAGE_SIZE)
    return images.clamp(0.0, 1.0).unsqueeze(1)

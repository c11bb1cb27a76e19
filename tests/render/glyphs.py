"""Real glyphs for the rasterizer tests: cubic contours read by wai_font.fontio, put on a canvas; FreeType's view."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from wai_font.fontio import open_font, read_glyph


def glyph_on_canvas(
    font_path: Path, glyph_name: str, size: int = 600, height_px: float = 360.0
) -> list[np.ndarray]:
    """A glyph's contours scaled to ``height_px`` tall (its own bounding box), centred, y down, in pixels."""
    contours = read_glyph(open_font(font_path), glyph_name).contours
    every = np.concatenate(contours)
    low, high = every.min(axis=0), every.max(axis=0)
    scale = height_px / (high[1] - low[1])
    centre = (low + high) / 2
    return [
        np.stack([(c[:, 0] - centre[0]) * scale + size / 2, (centre[1] - c[:, 1]) * scale + size / 2], axis=1)
        for c in contours
    ]


def freetype_glyph(font_path: Path, char: str, ppem: int, origin: tuple[int, int], size: int = 600):
    """FreeType's unhinted anti-aliased rendering of ``char`` and the exact outline it rasterized.

    The glyph's pen origin sits at canvas pixel ``origin`` (integers, so FreeType's pixel grid is the
    canvas grid). Returns the contours as ``(3k, 2)`` arrays in canvas pixels (conics raised exactly)
    and FreeType's coverage as a ``(size, size)`` float array.
    """
    import freetype

    face = freetype.Face(str(font_path))
    face.set_pixel_sizes(0, ppem)
    face.load_char(char, freetype.FT_LOAD_NO_HINTING | freetype.FT_LOAD_NO_BITMAP)
    contours: list[list[np.ndarray]] = []

    def canvas(vector) -> np.ndarray:
        return np.array([origin[0] + vector.x / 64, origin[1] - vector.y / 64])

    def add_line(points: list[np.ndarray], p1: np.ndarray) -> None:
        p0 = points[-1]
        points += [p0 + (p1 - p0) / 3, p0 + 2 * (p1 - p0) / 3, p1]

    def conic_to(q, a, _) -> None:
        p0, control, p1 = contours[-1][-1], canvas(q), canvas(a)
        contours[-1] += [p0 + 2 / 3 * (control - p0), p1 + 2 / 3 * (control - p1), p1]

    face.glyph.outline.decompose(
        None,
        move_to=lambda a, _: contours.append([canvas(a)]),
        line_to=lambda a, _: add_line(contours[-1], canvas(a)),
        conic_to=conic_to,
        cubic_to=lambda a, b, c, _: contours[-1].extend([canvas(a), canvas(b), canvas(c)]),
    )
    closed = []
    for points in contours:
        # FreeType does not emit a contour's closing line.
        if not np.allclose(points[-1], points[0]):
            add_line(points, points[0])
        closed.append(np.array(points[:-1]))

    face.glyph.render(freetype.FT_RENDER_MODE_NORMAL)
    bitmap = face.glyph.bitmap
    rows = np.array(bitmap.buffer, dtype=np.float64).reshape(bitmap.rows, bitmap.pitch)[:, : bitmap.width] / 255
    image = np.zeros((size, size))
    top, left = origin[1] - face.glyph.bitmap_top, origin[0] + face.glyph.bitmap_left
    image[top : top + bitmap.rows, left : left + bitmap.width] = rows
    return closed, image


def optimiser_glyph(font_path: Path, glyph_name: str, offset_px: tuple[float, float] = (0.0, 0.0)):
    """A glyph framed and subdivided exactly as the optimiser starts from it, float64 tensors in canvas px.

    The pipeline's own steps (``wai_font.pipeline.canvas``): ``fit_frame`` puts the cap height 360 px
    tall, centred on the default 600 px canvas, and the subdivision to the paper's point count runs in
    float32 as the optimiser's does (in float64 it can cut other segments, and fewer points land on
    whole pixels); the float32 points are then widened exactly. ``offset_px`` moves the whole glyph
    (see tests/render/gradient_reference.py).
    """
    import torch

    from wai_font.optimize import OptimizeConfig
    from wai_font.pipeline.canvas import glyph_frame, initial_outline

    font = open_font(font_path)
    glyph = read_glyph(font, glyph_name)
    frame = glyph_frame(glyph, font.metrics, OptimizeConfig().canvas_size)
    outline = initial_outline(glyph, frame, torch.device("cpu"))
    shift = torch.tensor(offset_px, dtype=torch.float64)
    return [c.detach().double() + shift for c in outline.contours()]

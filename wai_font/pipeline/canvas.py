"""The job's glyphs on the optimiser's canvas: frames, starting outlines, split plans, ink limits.

The optimiser works in canvas pixels (600 x 600, y down); the font in font units (y up). Each glyph gets
one :class:`~wai_font.geometry.CanvasFrame` (:func:`wai_font.geometry.fit_frame`), which both
:mod:`wai_font.pipeline.optimise` (going onto the canvas) and :mod:`wai_font.pipeline.finish` (carrying
the result to a variable font's masters) read, so the two agree to the last bit. The split plan is where
the subdivision cut the glyph's segments; the same cut serves every master.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from wai_font.fontio import CubicGlyph, FontMetrics
from wai_font.fontio.varying import SplitPlan, apply_split_plan, stroke_weight
from wai_font.pipeline.job import BuildPlan

if TYPE_CHECKING:
    import torch

    from wai_font.geometry import CanvasFrame, Outline

PLAN_DEVICE = "cpu"
"""Where the split plan is worked out: it is numpy work on a handful of points."""


def glyph_frame(glyph: CubicGlyph, metrics: FontMetrics, canvas_size: int) -> CanvasFrame:
    """The canvas frame of ``glyph``: font units to canvas pixels and back (exact inverses)."""
    from wai_font.geometry import fit_frame

    return fit_frame(glyph.contours, metrics, canvas_size=canvas_size)


def initial_outline(glyph: CubicGlyph, frame: CanvasFrame, device: torch.device) -> Outline:
    """The glyph on the canvas, subdivided to the paper's point count: what the optimiser starts from."""
    from wai_font.geometry import Outline, subdivide, target_point_count

    outline = Outline.from_contours([frame.font_to_canvas(c) for c in glyph.contours], device=device)
    char = chr(glyph.unicode) if glyph.unicode is not None else None
    return subdivide(outline, target_point_count(char, outline))


def glyph_split_plan(glyph: CubicGlyph, frame: CanvasFrame) -> SplitPlan:
    """Where :func:`initial_outline` cut the glyph's segments (the same cut serves every master)."""
    from wai_font.geometry import Outline, split_plan, target_point_count

    outline = Outline.from_contours([frame.font_to_canvas(c) for c in glyph.contours], device=PLAN_DEVICE)
    char = chr(glyph.unicode) if glyph.unicode is not None else None
    return split_plan(outline, target_point_count(char, outline))


def canvas_outlines(plan: BuildPlan, canvas_size: int,
                    device: torch.device) -> tuple[list[CanvasFrame], list[Outline]]:
    """Each glyph's canvas frame and its outline on the canvas, as the optimiser starts from it."""
    frames = [glyph_frame(g, plan.font.metrics, canvas_size) for g in plan.glyphs]
    return frames, [initial_outline(g, frame, device) for g, frame in zip(plan.glyphs, frames)]


def y_limits(outline: Outline, frame: CanvasFrame, metrics: FontMetrics) -> tuple[float, float]:
    """Canvas rows the glyph may use: the Windows ascent/descent, or its own extent where it is already beyond."""
    top, bottom = frame.font_to_canvas(np.array([[0.0, metrics.win_ascent], [0.0, -metrics.win_descent]]))[:, 1]
    y = outline.points[:, 1]
    return min(float(top), float(y.min())), max(float(bottom), float(y.max()))


def repeat(items: Sequence, copies: int) -> list:
    """Each item ``copies`` times in a row: the batch order of ``--candidates`` (glyph-major)."""
    return [item for item in items for _ in range(copies)]


def with_masters(plan: BuildPlan, frames: Sequence[CanvasFrame], outlines: Sequence[Outline],
                 limits: Sequence[tuple[float, float]], device: torch.device, which: Sequence[int] | None = None,
                 ) -> tuple[list[Outline], list[tuple[float, float]], list[tuple[int, float]]]:
    """``--vary joint``: the optimised outlines first, then each glyph's other masters, cut by the same split
    plan and framed by the same canvas frame, tied to their glyph with its stroke-weight scale.

    ``which``: the plan's glyph index of each outline (None: one outline per glyph, in order); each of a
    glyph's candidates has masters of its own."""
    from wai_font.geometry import Outline

    all_outlines, all_limits = list(outlines), list(limits)
    tied = [(g, 1.0) for g in range(len(outlines))]
    which = range(len(plan.glyphs)) if which is None else which
    for g, (index, frame) in enumerate(zip(which, frames, strict=True)):
        glyph, masters = plan.glyphs[index], (plan.masters or ())[index]
        split, weight = glyph_split_plan(glyph, frame), stroke_weight(glyph.contours)
        for master in masters.masters:
            if master.location == plan.location:
                continue  # that is the optimised outline itself
            outline = Outline.from_contours([frame.font_to_canvas(c) for c in apply_split_plan(master.contours, split)],
                                            device=device)
            all_outlines.append(outline)
            all_limits.append(y_limits(outline, frame, plan.font.metrics))
            tied.append((g, stroke_weight(master.contours) / weight))
    return all_outlines, all_limits, tied

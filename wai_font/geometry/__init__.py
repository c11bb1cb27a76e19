"""Geometry of glyph outlines: the :class:`Outline` type, font <-> canvas frames, subdivision, nesting
of contours, the control-polygon triangulation used by the ACAP loss, and the cleanup (points at
extrema, no degenerate segments) applied before an outline is written.

Everything here is exact where it can be: subdivision does not move the curve, the canvas frame has an
exact inverse, areas and bounds are computed in closed form. Only :mod:`wai_font.fontio.types` and
:mod:`wai_font.fontio.segments` (the writers' line test, which cleanup must agree with) are imported from below.
"""

from wai_font.geometry.cleanup import (clean_outline, drop_degenerate_segments, level_extremum_handles,
                                       merge_collinear_lines, split_at_extrema)
from wai_font.geometry.contours import (
    ContourNesting,
    classify,
    contour_bounds,
    contour_signed_area,
    evaluate,
    flatten,
    segment_indices,
    winding_numbers,
)
from wai_font.geometry.simplify import simplify_contours, simplify_outline
# Outline, the canvas frame, subdivision and triangulation hold torch tensors; cleanup and contours are
# numpy only. Those four load on first use, so writing a font (``wai-font add``, the ufo2ft plugins)
# never imports torch: ``pip install wai-font`` has no torch.
_TORCH_NAMES = {
    "CanvasFrame": "frame", "fit_frame": "frame", "reference_font_height": "frame",
    "Outline": "outline",
    "POINTS_PER_CANVAS_PIXEL": "subdivide", "gravesen_length": "subdivide", "outline_length": "subdivide",
    "split_plan": "subdivide", "subdivide": "subdivide", "target_point_count": "subdivide",
    "TriangulationMethod": "triangulate", "TriangulationReport": "triangulate", "triangulate": "triangulate",
    "triangulate_with_report": "triangulate",
}


def __getattr__(name: str) -> object:
    if name not in _TORCH_NAMES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from importlib import import_module

    # All four at once: importing the submodule ``subdivide`` binds that name to the module, so the
    # functions of the same names are bound after every import.
    modules = {module: import_module(f"{__name__}.{module}") for module in set(_TORCH_NAMES.values())}
    globals().update({key: getattr(modules[module], key) for key, module in _TORCH_NAMES.items()})
    return globals()[name]


__all__ = [
    "POINTS_PER_CANVAS_PIXEL",
    "CanvasFrame",
    "ContourNesting",
    "Outline",
    "TriangulationMethod",
    "TriangulationReport",
    "classify",
    "contour_bounds",
    "contour_signed_area",
    "clean_outline",
    "drop_degenerate_segments",
    "level_extremum_handles",
    "merge_collinear_lines",
    "evaluate",
    "fit_frame",
    "flatten",
    "gravesen_length",
    "outline_length",
    "reference_font_height",
    "segment_indices",
    "simplify_contours",
    "simplify_outline",
    "split_at_extrema",
    "split_plan",
    "subdivide",
    "target_point_count",
    "triangulate",
    "triangulate_with_report",
    "winding_numbers",
]

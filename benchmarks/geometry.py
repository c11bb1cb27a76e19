"""Time the geometry a build runs once per glyph: triangulation (ACAP's reference) and the clean-up.

Run by hand; no test asserts a time (a loaded machine would fail it)::

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/geometry.py

It prints, per glyph of the sample fonts, the median time of ``triangulate`` on the subdivided outline
(the paper's point counts) and of ``clean_outline`` on its font-unit contours, then the clean-up of one
300,000-point traced contour (the quadratic version took 51 s for 8,000 points).
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import numpy as np
import torch

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from wai_font.fontio import open_font, read_glyph  # noqa: E402
from wai_font.geometry import Outline, clean_outline, fit_frame, subdivide, target_point_count  # noqa: E402
from wai_font.geometry.triangulate import triangulate  # noqa: E402

FONTS = ("Quicksand-Regular.ttf", "Cantarell-Regular.otf")
GLYPHS = "BQRgS&"
REPEATS = 10


def median_seconds(work, repeats: int = REPEATS) -> float:
    work()  # warm-up
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        work()
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def traced_polygon(vertices: int) -> np.ndarray:
    """A closed contour of ``vertices`` line segments as cubics, wobbling like an auto-traced shape."""
    rng = np.random.default_rng(0)
    angle = np.linspace(0, 2 * np.pi, vertices, endpoint=False)
    radius = 400 + 30 * np.sin(7 * angle) + rng.normal(0, 0.3, vertices)
    corners = np.stack([500 + radius * np.cos(angle), 400 + radius * np.sin(angle)], axis=1)
    ends = np.roll(corners, -1, axis=0)
    return np.concatenate([np.stack([a, a + (b - a) / 3, a + 2 * (b - a) / 3], axis=0)
                           for a, b in zip(corners, ends)])


def main() -> int:
    print(f"{'glyph':<28} {'points':>6} {'triangulate ms':>15} {'clean_outline ms':>17}")
    for name in FONTS:
        font = open_font(REPO / "sample_fonts" / name)
        for char in GLYPHS:
            glyph = read_glyph(font, font.character_map()[ord(char)])
            frame = fit_frame(glyph.contours, font.metrics)
            outline = Outline.from_contours([frame.font_to_canvas(c) for c in glyph.contours], dtype=torch.float64)
            outline = subdivide(outline, target_point_count(char, outline))
            tri = median_seconds(lambda: triangulate(outline))
            clean = median_seconds(lambda: clean_outline(list(glyph.contours)))
            print(f"{name + ' ' + char:<28} {len(outline.points):>6} {tri * 1e3:>15.2f} {clean * 1e3:>17.2f}")
    contour = traced_polygon(100_000)
    print(f"clean_outline of a 300,000-point contour: {median_seconds(lambda: clean_outline([contour]), 1):.2f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

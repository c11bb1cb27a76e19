"""wai_font.render at 600x600: speed (forward, backward; 1 and 2 threads), coverage error, gradient error.

Run by hand from the repository root::

    .venv/bin/python benchmarks/rasterize.py [--threads 1,2] [--repeats 50] [--skip-accuracy]

Accuracy, on glyphs framed and subdivided as the optimiser starts from them (Quicksand B and N: long
straight stems; Cantarell Q: a diagonal tail; Quicksand and Cantarell g: lowercase with corners):
coverage against exact shapely areas (mean error over all pixels, mean over edge pixels), and the
gradient of a pixel loss against full central finite differences of exact coverage (cosine, relative
error; tests/render/gradient_reference.py), both off the pixel grid and as framed (where grid-aligned
edges make the exact image non-differentiable; see that module). The finite differences take about
15 s per glyph.

Cases: Quicksand B with its cubics split at t = 0.5 (longest first) until it has 40 segments, that
is 120 control points, the optimiser's load for a capital; and the word "Bear", as a batch of four
glyphs on four canvases and as one shape with four glyphs side by side on one canvas. Backward is
timed for the loss ``(image * weights).sum()`` with fixed random weights. The table gives the median
over the repeats in milliseconds, and forward + backward per glyph.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import torch

from wai_font.fontio import open_font, read_glyph
from wai_font.geometry import Outline, subdivide
from wai_font.render import rasterize_batch, rasterize_contours

ROOT = Path(__file__).resolve().parents[1]
FONT = ROOT / "sample_fonts" / "Quicksand-Regular.ttf"
SIZE = 600
ACCURACY_CASES = [("Quicksand-Regular.ttf", "B"), ("Quicksand-Regular.ttf", "N"), ("Quicksand-Regular.ttf", "g"),
                  ("Cantarell-Regular.otf", "Q"), ("Cantarell-Regular.otf", "g")]


def glyph_contours(name: str) -> list[np.ndarray]:
    """A glyph of Quicksand in font units, read by wai_font.fontio."""
    return list(read_glyph(open_font(FONT), name).contours)


def split_longest(contours: list[np.ndarray], target_segments: int) -> list[np.ndarray]:
    """The paper's subdivision (wai_font.geometry.subdivide) to ``target_segments`` cubic segments."""
    return list(subdivide(Outline.from_contours(contours, dtype=torch.float64), 3 * target_segments).to_numpy())


def place(glyphs: list[list[np.ndarray]], box: tuple[float, float, float, float]) -> list[list[np.ndarray]]:
    """Scale glyphs (font units, y up) together into ``box`` = (x0, y0, x1, y1) canvas pixels, y down, side by side."""
    advance, placed_x = 0.0, []
    for contours in glyphs:
        every = np.concatenate(contours)
        placed_x.append(advance - every[:, 0].min())
        advance += np.ptp(every[:, 0]) + 60
    every = np.concatenate([np.concatenate(c) for c in glyphs])
    height = np.ptp(every[:, 1])
    scale = min((box[2] - box[0]) / (advance - 60), (box[3] - box[1]) / height)
    top = every[:, 1].max()
    return [
        [np.stack([box[0] + (c[:, 0] + dx) * scale, box[1] + (top - c[:, 1]) * scale], axis=1) for c in contours]
        for contours, dx in zip(glyphs, placed_x)
    ]


def time_case(shapes: list[list[np.ndarray]], device: str, repeats: int) -> tuple[float, float]:
    """Median forward and backward milliseconds of one ``rasterize_batch`` call on ``shapes``."""
    contours = [[torch.tensor(c, dtype=torch.float32, device=device, requires_grad=True) for c in s] for s in shapes]
    weights = torch.rand(len(shapes), SIZE, SIZE, generator=torch.Generator().manual_seed(0)).to(device)
    forward, backward = [], []
    for step in range(repeats + 5):
        if device == "cuda":
            torch.cuda.synchronize()
        start = time.perf_counter()
        image = rasterize_batch(contours, SIZE, SIZE)
        if device == "cuda":
            torch.cuda.synchronize()
        middle = time.perf_counter()
        (image * weights).sum().backward()
        if device == "cuda":
            torch.cuda.synchronize()
        end = time.perf_counter()
        if step >= 5:
            forward.append(middle - start)
            backward.append(end - middle)
    return 1e3 * statistics.median(forward), 1e3 * statistics.median(backward)


def accuracy_rows() -> list[str]:
    """Coverage and gradient error of each accuracy case, one table row each."""
    sys.path.insert(0, str(ROOT))  # the yardsticks live with the tests
    from tests.render.glyphs import optimiser_glyph
    from tests.render.gradient_reference import (
        OFF_GRID_PX, agreement, finite_difference_gradient, pixel_loss, target_image)
    from tests.render.reference import exact_coverage

    rows = []
    for font_name, glyph in ACCURACY_CASES:
        cells = [f"{Path(font_name).stem.split('-')[0]} {glyph}"]
        for offset in (OFF_GRID_PX, (0.0, 0.0)):
            contours = optimiser_glyph(ROOT / "sample_fonts" / font_name, glyph, offset)
            target = target_image(contours, SIZE)
            leaves = [c.clone().requires_grad_(True) for c in contours]
            image = rasterize_contours(leaves, SIZE, SIZE)
            pixel_loss(image, target).backward()
            gradient = torch.cat([c.grad.reshape(-1) for c in leaves])
            if offset != (0.0, 0.0):
                exact = exact_coverage([c.numpy() for c in contours], SIZE, SIZE)
                error = np.abs(image.detach().numpy() - exact)
                cells += [f"{error.mean():.1e}", f"{100 * error[(exact > 0) & (exact < 1)].mean():.3f}%"]
            cosine, relative = agreement(gradient, finite_difference_gradient(contours, target))
            cells += [f"{cosine:.6f}", f"{100 * relative:.2f}%"]
        rows.append(" | ".join(cells))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--threads", default="1,2", help="comma-separated CPU thread counts (torch.set_num_threads)")
    parser.add_argument("--repeats", type=int, default=50, help="timed repeats per case")
    parser.add_argument("--skip-accuracy", action="store_true", help="speed only")
    args = parser.parse_args()

    capital = split_longest(glyph_contours("B"), 40)
    word = [glyph_contours(name) for name in ("B", "e", "a", "r")]
    word = [split_longest(g, 40) for g in word]
    cases = {
        "B, 40 segments (120 points)": (place([capital], (120, 120, 480, 480)), 1),
        "Bear, batch of 4 canvases": ([place([g], (120, 120, 480, 480))[0] for g in word], 4),
        "Bear, one shape on one canvas": ([sum(place(word, (20, 200, 580, 400)), [])], 4),
    }
    devices = ["cpu"] + (["cuda"] if torch.cuda.is_available() else [])
    policy = os.environ.get("OMP_WAIT_POLICY", "unset")
    print(f"torch {torch.__version__}, {SIZE}x{SIZE}, float32, median of {args.repeats}, OMP_WAIT_POLICY={policy}")
    print(f"{'case':32} {'device':6} {'threads':>7} {'forward ms':>10} {'backward ms':>11} {'f+b per glyph ms':>17}")
    for threads in (int(t) for t in args.threads.split(",")):
        torch.set_num_threads(threads)
        for device in devices:
            for name, (shapes, glyph_count) in cases.items():
                forward, backward = time_case(shapes, device, args.repeats)
                print(f"{name:32} {device:6} {threads:7} {forward:10.2f} {backward:11.2f} "
                      f"{(forward + backward) / glyph_count:17.2f}")
    if not args.skip_accuracy:
        print("\nglyph | coverage mean error | edge-pixel error | off-grid gradient cosine | relative error "
              "| as framed cosine | relative error")
        for row in accuracy_rows():
            print(row)


if __name__ == "__main__":
    main()

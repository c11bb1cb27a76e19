"""wai_font.render at 600x600: speed (forward, backward; 1 and 2 threads), coverage error, gradient error.

Run by hand from the repository root::

    .venv/bin/python benchmarks/rasterize.py [--threads 1,2] [--repeats 50] [--skip-accuracy]
        [--compare REV[,REV...]]

``--compare REV`` loads ``wai_font/render`` as it was at git revision REV (or at each of several,
comma-separated) into the same process, as a package of its own, and measures it beside the working
tree's: the timings interleave them (A, B, B, A, ...) on the same inputs, so that load on a shared
machine falls on all alike, each ratio is to the first revision's time, and the accuracy table gets a
row for each.

Speed cases: Quicksand B with its cubics split at t = 0.5 (longest first) until it has 40 segments,
that is 120 control points, the optimiser's load for a capital, placed in the box (120, 120)-(480,
480); Liberation Sans Bold B framed and subdivided exactly as the optimiser starts from it (when the
Debian font is installed); and the word "Bear", as a batch of four glyphs on four canvases and as one
shape with four glyphs side by side on one canvas. Backward is timed for the loss
``(image * weights).sum()`` with fixed random weights. The table gives the median over the repeats in
milliseconds, and forward + backward per glyph.

Accuracy, on glyphs framed and subdivided as the optimiser starts from them (Quicksand B and N: long
straight stems; Cantarell Q: a diagonal tail; Quicksand and Cantarell g: lowercase with corners; and
issue 19's five: Liberation Sans Bold B, Roboto Black B, Roboto Thin B, Noto Serif &, Font Awesome
heart, from Debian packages), the gradient of a pixel loss against finite differences of exact
coverage (tests/render/gradient_reference.py):

- as framed, where points and edges lie on pixel lines and the exact image has kinks: the share of
  coordinates that lie between their forward and backward differences (within 2 % of their magnitude
  plus 0.1 % of the differences' RMS) and the cosine to the nearest such gradient;
- off the grid (the glyph moved by (0.37, 0.29) px): cosine and relative error against central
  differences;
- coverage against exact shapely areas as framed: mean error over edge pixels (float32).
"""

from __future__ import annotations

import argparse
import importlib
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from types import ModuleType

import numpy as np
import torch

from wai_font.fontio import open_font, read_glyph
from wai_font.geometry import Outline, subdivide

ROOT = Path(__file__).resolve().parents[1]
FONT = ROOT / "sample_fonts" / "Quicksand-Regular.ttf"
SIZE = 600
DEBIAN = Path("/usr/share/fonts/truetype")
ACCURACY_CASES = [
    ("Quicksand B", ROOT / "sample_fonts" / "Quicksand-Regular.ttf", "B"),
    ("Quicksand N", ROOT / "sample_fonts" / "Quicksand-Regular.ttf", "N"),
    ("Quicksand g", ROOT / "sample_fonts" / "Quicksand-Regular.ttf", "g"),
    ("Cantarell Q", ROOT / "sample_fonts" / "Cantarell-Regular.otf", "Q"),
    ("Cantarell g", ROOT / "sample_fonts" / "Cantarell-Regular.otf", "g"),
    ("Liberation Sans Bold B", DEBIAN / "liberation2" / "LiberationSans-Bold.ttf", "B"),
    ("Roboto Black B", DEBIAN / "roboto" / "unhinted" / "RobotoTTF" / "Roboto-Black.ttf", "B"),
    ("Roboto Thin B", DEBIAN / "roboto" / "unhinted" / "RobotoTTF" / "Roboto-Thin.ttf", "B"),
    ("Noto Serif &", DEBIAN / "noto" / "NotoSerif-Regular.ttf", "ampersand"),
    ("Font Awesome heart", DEBIAN / "font-awesome" / "fontawesome-webfont.ttf", "heart"),
]
OFF_GRID = (0.37, 0.29)


def render_at(revision: str) -> ModuleType:
    """``wai_font/render`` at a git revision, imported as a separate package (for A/B in one process)."""
    package = "_render_" + subprocess.run(
        ["git", "-C", str(ROOT), "rev-parse", "--short", revision], capture_output=True, text=True, check=True
    ).stdout.strip()
    folder = Path(tempfile.mkdtemp()) / package
    folder.mkdir()
    listing = subprocess.run(
        ["git", "-C", str(ROOT), "ls-tree", "--name-only", f"{revision}:wai_font/render"],
        capture_output=True, text=True, check=True,
    ).stdout.split()
    for name in listing:
        if name.endswith(".py"):
            source = subprocess.run(
                ["git", "-C", str(ROOT), "show", f"{revision}:wai_font/render/{name}"],
                capture_output=True, text=True, check=True,
            ).stdout
            (folder / name).write_text(source.replace("wai_font.render", package))
    sys.path.insert(0, str(folder.parent))
    return importlib.import_module(package)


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


def time_cases(renderers: list[ModuleType], shapes: list[list[np.ndarray]], device: str, repeats: int):
    """Median forward and backward milliseconds of one ``rasterize_batch`` call per renderer, interleaved."""
    contours = [[torch.tensor(c, dtype=torch.float32, device=device, requires_grad=True) for c in s] for s in shapes]
    weights = torch.rand(len(shapes), SIZE, SIZE, generator=torch.Generator().manual_seed(0)).to(device)
    forward = [[] for _ in renderers]
    backward = [[] for _ in renderers]

    def sync() -> None:
        if device == "cuda":
            torch.cuda.synchronize()

    for step in range(repeats + 5):
        order = range(len(renderers)) if step % 2 == 0 else reversed(range(len(renderers)))
        for which in order:
            sync()
            start = time.perf_counter()
            image = renderers[which].rasterize_batch(contours, SIZE, SIZE)
            sync()
            middle = time.perf_counter()
            (image * weights).sum().backward()
            sync()
            end = time.perf_counter()
            if step >= 5:
                forward[which].append(middle - start)
                backward[which].append(end - middle)
    return [(1e3 * statistics.median(f), 1e3 * statistics.median(b)) for f, b in zip(forward, backward)]


def accuracy_rows(renderers: dict[str, ModuleType]) -> list[str]:
    """Gradient and coverage error of each accuracy case and renderer, one table row each."""
    sys.path.insert(0, str(ROOT))  # the yardsticks live with the tests
    from tests.render.glyphs import optimiser_glyph
    from tests.render.gradient_reference import (
        agreement,
        one_sided_agreement,
        one_sided_differences,
        pixel_loss,
        target_image,
    )
    from tests.render.reference import exact_coverage

    def gradient(renderer: ModuleType, contours, target, dtype) -> torch.Tensor:
        leaves = [c.detach().to(dtype).clone().requires_grad_(True) for c in contours]
        pixel_loss(renderer.rasterize_contours(leaves, SIZE, SIZE), target.to(dtype)).backward()
        return torch.cat([c.grad.reshape(-1) for c in leaves]).double()

    rows = []
    for label, path, glyph in ACCURACY_CASES:
        if not path.exists():
            rows.append(f"{label} | (not installed: {path})")
            continue
        framed = optimiser_glyph(path, glyph)
        framed_target = target_image(framed, SIZE)
        framed_differences = one_sided_differences(framed, framed_target)
        moved = optimiser_glyph(path, glyph, OFF_GRID)
        moved_target = target_image(moved, SIZE)
        forward, backward = one_sided_differences(moved, moved_target)
        exact = exact_coverage([c.numpy() for c in framed], SIZE, SIZE)
        edge = (exact > 0) & (exact < 1)
        for version, renderer in renderers.items():
            cells = [label, version]
            for dtype in (torch.float32, torch.float64):
                within, cosine, _ = one_sided_agreement(
                    gradient(renderer, framed, framed_target, dtype), *framed_differences)
                cells += [f"{cosine:.6f}", f"{100 * within:.1f}%"]
            cosine, relative = agreement(gradient(renderer, moved, moved_target, torch.float32), (forward + backward) / 2)
            cells += [f"{cosine:.6f}", f"{100 * relative:.2f}%"]
            with torch.no_grad():
                image = renderer.rasterize_contours([c.float() for c in framed], SIZE, SIZE).double().numpy()
            cells.append(f"{100 * np.abs(image - exact)[edge].mean():.3f}%")
            rows.append(" | ".join(cells))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--threads", default="1,2", help="comma-separated CPU thread counts (torch.set_num_threads)")
    parser.add_argument("--repeats", type=int, default=50, help="timed repeats per case")
    parser.add_argument("--skip-accuracy", action="store_true", help="speed only")
    parser.add_argument("--compare", metavar="REV", help="also measure wai_font/render at these (comma-separated) git revisions")
    args = parser.parse_args()

    import wai_font.render as current

    renderers = {"working tree": current}
    if args.compare:
        renderers = {**{rev: render_at(rev) for rev in args.compare.split(",")}, **renderers}
    capital = split_longest(glyph_contours("B"), 40)
    word = [glyph_contours(name) for name in ("B", "e", "a", "r")]
    word = [split_longest(g, 40) for g in word]
    cases = {"B, 40 segments (120 points)": (place([capital], (120, 120, 480, 480)), 1)}
    framed_font = ACCURACY_CASES[5][1]
    if framed_font.exists():
        sys.path.insert(0, str(ROOT))
        from tests.render.glyphs import optimiser_glyph

        framed = [c.numpy() for c in optimiser_glyph(framed_font, "B")]
        cases["Liberation Sans Bold B, framed"] = ([framed], 1)
    cases["Bear, batch of 4 canvases"] = ([place([g], (120, 120, 480, 480))[0] for g in word], 4)
    cases["Bear, one shape on one canvas"] = ([sum(place(word, (20, 200, 580, 400)), [])], 4)
    devices = ["cpu"] + (["cuda"] if torch.cuda.is_available() else [])
    policy = os.environ.get("OMP_WAIT_POLICY", "unset")
    print(f"torch {torch.__version__}, {SIZE}x{SIZE}, float32, median of {args.repeats}, OMP_WAIT_POLICY={policy}")
    names = list(renderers)
    print(f"{'case':32} {'device':6} {'threads':>7} {'version':>14} {'forward ms':>10} {'backward ms':>11} "
          f"{'f+b per glyph ms':>17}")
    for threads in (int(t) for t in args.threads.split(",")):
        torch.set_num_threads(threads)
        for device in devices:
            for name, (shapes, glyph_count) in cases.items():
                timings = time_cases(list(renderers.values()), shapes, device, args.repeats)
                for version, (forward, backward) in zip(names, timings):
                    print(f"{name:32} {device:6} {threads:7} {version[:14]:>14} {forward:10.2f} {backward:11.2f} "
                          f"{(forward + backward) / glyph_count:17.2f}")
                for version, timing in list(zip(names, timings))[1:]:
                    ratio = sum(timing) / sum(timings[0])
                    print(f"{'':32} {'':6} {'':7} {'ratio ' + version[:8]:>14} {'':10} {'':11} {ratio:17.3f}")
    if not args.skip_accuracy:
        print("\nglyph | version | as framed, float32: cosine to nearest valid | within one-sided | float64: "
              "cosine | within | off grid, float32: cosine | relative error | as framed: edge-pixel error")
        for row in accuracy_rows(renderers):
            print(row)


if __name__ == "__main__":
    main()

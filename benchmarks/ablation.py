"""The paper's "only SDS" ablation, reproduced in kind: do ACAP and tone keep a pushed letter legible?

The paper's user study (docs/method.md, Table 1) found the letters still read as their letter 90% of
the time with the full method and 53% with score distillation alone. This benchmark asks the same
question of wai-font's loop without Stable Diffusion: a synthetic guidance pulls every glyph hard
towards one shape that is no letter (a filled disk, "the concept"), the loop runs once with the
paper's regulariser weights (ACAP alpha = 0.5, tone peak 100) and once with both at 0, and the shipped
letter classifier (:mod:`wai_font.evaluate`) scores each result. The score is the measure only; it
takes no part in the optimisation.

Everything else is the build's: the glyphs framed and subdivided as ``wai-font build`` starts them, the
paper's learning-rate schedule and Adam, the random augmentations before the guidance. A short run
squeezes the tone weight's bump to the same place in the run as the paper's (step 300 of 500, width
30), as the learning-rate schedule is squeezed.

Run by hand from the repository root (about a minute on 2 CPU cores)::

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/ablation.py [--letters ABCRS] [--steps 100] [--lr 1] [--scale 1]

It prints one row per letter and configuration (top-1 letter, legibility, 4-way legibility, 4-way
style) and the means.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import torch

from wai_font.pipeline.canvas import initial_outline
from wai_font.evaluate import GlyphScore
from wai_font.evaluate.glyph_image import glyph_images
from wai_font.evaluate.scores import score_images
from wai_font.fontio import open_font, read_glyph, resolve_glyph
from wai_font.geometry import fit_frame
from wai_font.optimize import OptimizeConfig, optimize

ROOT = Path(__file__).resolve().parents[1]
FONT = ROOT / "sample_fonts" / "Quicksand-Regular.ttf"


class DiskGuidance:
    """A stand-in for score distillation that always wants the same picture: a black disk on white.

    ``strength * mean((image - disk)^2)`` over every view; its gradient moves the outline towards the
    disk wherever the view shows ink the disk lacks or lacks ink the disk has, the way SDS moves it
    towards what the prompt looks like. The disk's radius is ``radius`` of the view's side.
    """

    def __init__(self, strength: float = 1.0, radius: float = 0.3) -> None:
        self.strength = strength
        self.radius = radius

    def target(self, size: int, device: torch.device) -> torch.Tensor:
        centre = (size - 1) / 2
        y, x = torch.meshgrid(torch.arange(size, device=device), torch.arange(size, device=device), indexing="ij")
        inside = ((x - centre) ** 2 + (y - centre) ** 2).sqrt() <= self.radius * size
        return torch.where(inside, 0.0, 1.0)

    def __call__(self, images: torch.Tensor, generators: object) -> torch.Tensor:
        target = self.target(images.shape[-1], images.device)
        return self.strength * ((images - target) ** 2).mean()


@dataclass(frozen=True)
class AblationRow:
    letter: str
    regularised: bool
    score: GlyphScore


def regularised_config(steps: int, regularised: bool, scale: float = 1.0, lr: float = 1.0) -> OptimizeConfig:
    """The paper's loop at ``steps`` steps, tone bump placed as in a 500-step run; both weights 0 if not.

    ``scale`` shrinks the canvas and every length measured on it (learning rate, crop, tone blur) by the
    same factor: the same run in fewer pixels, for a fast test. ACAP (angles) does not depend on it.
    ``lr`` is the peak learning rate in pixels of the paper's 600 px canvas (the paper: 1).
    """
    paper = OptimizeConfig()
    config = replace(paper, steps=steps, canvas_size=round(paper.canvas_size * scale), lr=lr * scale,
                     tone_sigma=paper.tone_sigma * scale, tone_kernel=2 * round(paper.tone_kernel // 2 * scale) + 1,
                     augment=replace(paper.augment, crop_size=round(paper.augment.crop_size * scale)))
    return config if regularised else replace(config, acap_weight=0.0, tone_peak=0.0)


def run_ablation(font_path: Path, letters: Sequence[str], *, steps: int, strength: float = 1.0,
                 seed: int = 0, scale: float = 1.0, lr: float = 1.0) -> list[AblationRow]:
    """Optimise ``letters`` together under :class:`DiskGuidance`, with and without ACAP + tone; score each."""
    font = open_font(font_path)
    glyphs = [read_glyph(font, resolve_glyph(font, letter)) for letter in letters]
    paper = regularised_config(steps, True, scale, lr)
    frames = [fit_frame(glyph.contours, font.metrics, canvas_size=paper.canvas_size, crop_size=paper.augment.crop_size,
                        reference_height=360.0 * scale) for glyph in glyphs]
    outlines = [initial_outline(glyph, frame, torch.device("cpu")) for glyph, frame in zip(glyphs, frames)]
    sources = glyph_images([(glyph.contours, font.metrics) for glyph in glyphs])
    rows = []
    for regularised in (True, False):
        config = regularised_config(steps, regularised, scale, lr)
        result = optimize(outlines, DiskGuidance(strength), config,
                          [torch.Generator().manual_seed(seed + i) for i in range(len(outlines))])
        contours = [[frame.canvas_to_font(np.asarray(c, dtype=np.float64)) for c in outline.to_numpy()]
                    for frame, outline in zip(frames, result.outlines)]
        images = glyph_images([(c, font.metrics) for c in contours])
        scores = score_images([f"{letter}.disk" for letter in letters], list(letters), images, sources, font.family)
        rows += [AblationRow(letter, regularised, score) for letter, score in zip(letters, scores)]
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--font", type=Path, default=FONT)
    parser.add_argument("--letters", default="ABCRS")
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--strength", type=float, nargs="+", default=[1.0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--lr", type=float, default=1.0, help="peak learning rate, 600 px canvas pixels (paper: 1)")
    parser.add_argument("--scale", type=float, default=1.0, help="canvas scale (1: the paper's 600 px)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    print(f"{args.font.name}, letters {args.letters}, {args.steps} steps, lr {args.lr:g}, seed {args.seed}, canvas scale {args.scale:g}")
    for strength in args.strength:
        started = time.perf_counter()
        rows = run_ablation(args.font, list(args.letters), steps=args.steps, strength=strength, seed=args.seed,
                            scale=args.scale, lr=args.lr)
        print(f"\nstrength {strength:g} ({time.perf_counter() - started:.1f} s)")
        print(f"{'letter':<7}{'loop':<15}{'top1':<6}{'legibility':>11}{'4-way':>8}{'style':>8}")
        for row in rows:
            s = row.score
            loop = "ACAP + tone" if row.regularised else "guidance only"
            print(f"{row.letter:<7}{loop:<15}{s.top1:<6}{s.legibility:>11.3f}{s.legibility_4way:>8.3f}{s.style_4way:>8.3f}")
        for regularised in (True, False):
            chosen = [r.score for r in rows if r.regularised == regularised]
            print(f"mean   {'ACAP + tone' if regularised else 'guidance only':<15}"
                  f"{sum(s.top1 == s.letter for s in chosen)}/{len(chosen)} "
                  f"{statistics.mean(s.legibility for s in chosen):>11.3f}"
                  f"{statistics.mean(s.legibility_4way for s in chosen):>8.3f}"
                  f"{statistics.mean(s.style_4way for s in chosen):>8.3f}")


if __name__ == "__main__":
    main()

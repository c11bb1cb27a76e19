"""What the optimiser's first step sees where ``fit_frame`` puts edges on whole pixels (issue 19).

Run by hand from the repository root::

    .venv/bin/python benchmarks/frame_kinks.py [--offset 0.37,0.29] [--compare REV]

On issue 19's five glyphs (Debian fonts), framed and subdivided as the optimiser starts from them
(tests/render/glyphs.py:optimiser_glyph), and the same glyphs moved by ``--offset`` px, the pixel
loss of tests/render/gradient_reference.py and its forward and backward differences of exact
coverage, per coordinate. The table gives, per frame:

- the cosine between the forward and the backward gradient of the exact loss: 1 where the loss is
  differentiable, lower where edges on pixel lines make kinks (a property of the frame, not of any
  rasterizer);
- for the rasterizer's gradient ``g`` (float32), the share of coordinates that Adam's first step
  (``-lr * sign(g)`` per coordinate) moves uphill, that is, against the one-sided difference on the
  side it moves to, and the first-order loss change of that step relative to the best sign step
  (``sum(sign(g) * d) / sum(|d|)``, with ``d`` the difference on the side the step moves to): 1 is
  the steepest sign step there is.

``--compare REV`` adds rows for ``wai_font/render`` as it was at git revision REV (loaded beside the
working tree's, as benchmarks/rasterize.py does).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[1]
SIZE = 600
DEBIAN = Path("/usr/share/fonts/truetype")
GLYPHS = [
    ("Liberation Sans Bold B", DEBIAN / "liberation2" / "LiberationSans-Bold.ttf", "B"),
    ("Roboto Black B", DEBIAN / "roboto" / "unhinted" / "RobotoTTF" / "Roboto-Black.ttf", "B"),
    ("Roboto Thin B", DEBIAN / "roboto" / "unhinted" / "RobotoTTF" / "Roboto-Thin.ttf", "B"),
    ("Noto Serif &", DEBIAN / "noto" / "NotoSerif-Regular.ttf", "ampersand"),
    ("Font Awesome heart", DEBIAN / "font-awesome" / "fontawesome-webfont.ttf", "heart"),
]


def first_step(gradient: torch.Tensor, forward: torch.Tensor, backward: torch.Tensor) -> tuple[float, float]:
    """Share of coordinates Adam's first step moves uphill, and its loss decrease relative to the best sign step."""
    direction = -torch.sign(gradient)
    # The loss change per unit step on the side each coordinate moves to (0 where it does not move).
    change = torch.where(direction > 0, forward, torch.where(direction < 0, -backward, 0.0))
    scale = 1e-9 * float(forward.abs().max())
    uphill = float((change > scale).double().mean())
    best = torch.maximum(-forward, backward).clamp(min=0)  # the steepest descent of a sign step, per coordinate
    return uphill, float(-change.sum() / best.sum())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--offset", default="0.37,0.29", help="the moved frame's offset in px, x,y")
    parser.add_argument("--compare", metavar="REV", help="also measure wai_font/render at this git revision")
    args = parser.parse_args()
    offset = tuple(float(v) for v in args.offset.split(","))
    sys.path.insert(0, str(ROOT))  # the yardsticks live with the tests
    import wai_font.render
    from tests.render.glyphs import optimiser_glyph
    from tests.render.gradient_reference import (
        one_sided_differences,
        pixel_loss,
        target_image,
    )

    renderers = {"working tree": wai_font.render}
    if args.compare:
        sys.path.insert(0, str(ROOT / "benchmarks"))
        from rasterize import render_at

        renderers = {args.compare: render_at(args.compare), **renderers}
    print("glyph | frame | version | forward vs backward gradient: cosine | Adam's first step: coordinates uphill | "
          "loss decrease / best sign step")
    for label, path, glyph in GLYPHS:
        if not path.exists():
            print(f"{label} | (not installed: {path})")
            continue
        for frame, shift in (("as framed", (0.0, 0.0)), (f"moved {args.offset}", offset)):
            contours = optimiser_glyph(path, glyph, shift)
            target = target_image(contours, SIZE)
            forward, backward = one_sided_differences(contours, target)
            cosine = float(torch.nn.functional.cosine_similarity(forward, backward, dim=0))
            for version, renderer in renderers.items():
                leaves = [c.float().requires_grad_(True) for c in contours]
                pixel_loss(renderer.rasterize_contours(leaves, SIZE, SIZE), target.float()).backward()
                gradient = torch.cat([c.grad.reshape(-1) for c in leaves]).double()
                uphill, efficiency = first_step(gradient, forward, backward)
                print(f"{label} | {frame} | {version} | {cosine:.4f} | {100 * uphill:.1f}% | {efficiency:.3f}")


if __name__ == "__main__":
    main()

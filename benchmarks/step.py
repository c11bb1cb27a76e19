"""Time one Word-As-Image optimisation step, broken down, on full-size SD-1.5 with random weights.

The step is cut at its natural seams with detached leaves, so each part is timed on its own while the
arithmetic is the same as in :func:`wai_font.optimize.optimize`:

    render      rasterize the glyphs (forward)               ours
    augment     perspective + crop (forward)                 ours
    vae_fwd     VAE encoder forward                          diffusers
    unet        UNet on the CFG batch, no grad               diffusers
    vae_bwd     backward of the SDS surrogate to the views   diffusers
    augment_bwd backward through the augmentation            ours
    losses      ACAP + tone, forward and backward            ours
    render_bwd  backward through the rasterizer              ours
    adam        optimiser step                               ours

    python benchmarks/step.py --device cpu --precision fp32 --glyphs 1 --steps 2
    python benchmarks/step.py --device cpu --precision bf16 --glyphs 4 --steps 2
    python benchmarks/step.py --device cuda --glyphs 1 --steps 20          # fp16, peak memory, 500-step time

Numbers are per step (median over the timed steps, after one warm-up step).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path

import torch

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from benchmarks.sd15 import build_sd15  # noqa: E402
from wai_font.augment import augment  # noqa: E402
from wai_font.fontio import open_font, read_glyph, resolve_glyph  # noqa: E402
from wai_font.pipeline.canvas import initial_outline  # noqa: E402
from wai_font.geometry import Outline, fit_frame, triangulate  # noqa: E402
from wai_font.guidance import ScoreDistillation, SDSConfig, format_prompt, DEFAULT_PROMPT, resolve_precision  # noqa: E402
from wai_font.losses import acap_loss, gaussian_blur, tone_loss, triangle_angles  # noqa: E402
from wai_font.render import rasterize_outlines  # noqa: E402

OURS = ("render", "augment", "augment_bwd", "losses", "render_bwd", "adam")


def outlines_for(chars: str, device: torch.device) -> list[Outline]:
    font = open_font(REPO / "sample_fonts" / "Quicksand-Regular.ttf")
    result = []
    for char in chars:
        glyph = read_glyph(font, resolve_glyph(font, char))
        result.append(initial_outline(glyph, fit_frame(glyph.contours, font.metrics), device))
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--device", default="cuda" if torch.cuda.is_available() else "cpu")
    parser.add_argument("--precision", default="auto", choices=["auto", "fp32", "fp16", "bf16"])
    parser.add_argument("--glyphs", type=int, default=1, help="glyphs per batch (B, E, A, R, ...)")
    parser.add_argument("--steps", type=int, default=2, help="timed steps after one warm-up step")
    args = parser.parse_args()
    device = torch.device(args.device)
    weights_dtype, autocast_dtype = resolve_precision(args.precision, device)
    components = build_sd15(device=device, dtype=weights_dtype)
    guidance = ScoreDistillation.from_components(components, prompt=format_prompt(DEFAULT_PROMPT, "bear"),
                                                 config=SDSConfig(), autocast_dtype=autocast_dtype)
    del components
    outlines = outlines_for("BEARSTONG"[: args.glyphs], device)
    triangles = [triangulate(o) for o in outlines]
    reference_angles = [triangle_angles(o.points, t) for o, t in zip(outlines, triangles)]
    with torch.no_grad():
        reference_blurred = gaussian_blur(rasterize_outlines(outlines, 600, 600)[:, None], 30.0, 201)[:, 0]
    points = [o.points.clone().requires_grad_(True) for o in outlines]
    adam = torch.optim.Adam(points, lr=1.0, betas=(0.9, 0.9), eps=1e-6)
    generator = torch.Generator(device=device).manual_seed(0)
    if device.type == "cuda":
        torch.cuda.reset_peak_memory_stats()

    times: dict[str, list[float]] = defaultdict(list)

    def timed(name: str, fn):
        if device.type == "cuda":
            torch.cuda.synchronize()
        start = time.perf_counter()
        value = fn()
        if device.type == "cuda":
            torch.cuda.synchronize()
        times[name].append(time.perf_counter() - start)
        return value

    for _ in range(args.steps + 1):
        adam.zero_grad(set_to_none=True)
        coverage = timed("render", lambda: rasterize_outlines([o.with_points(p) for o, p in zip(outlines, points)],
                                                              600, 600))
        images = (1.0 - coverage.detach())[:, None].expand(-1, 3, -1, -1).clone().requires_grad_(True)
        views = timed("augment", lambda: augment(images, generator))
        views_leaf = views.detach().requires_grad_(True)
        z = timed("vae_fwd", lambda: guidance.encode(views_leaf, generator))
        out = timed("unet", lambda: guidance.step_latents(z, generator))
        timed("vae_bwd", lambda: (out.loss * len(points)).backward())
        timed("augment_bwd", lambda: views.backward(views_leaf.grad))
        coverage_leaf = coverage.detach().requires_grad_(True)

        def losses() -> None:
            acap = torch.stack([acap_loss(p, t, r) for p, t, r in zip(points, triangles, reference_angles)])
            (0.5 * acap.sum() + 100.0 * tone_loss(coverage_leaf, reference_blurred).sum()).backward()

        timed("losses", losses)
        image_grad = -images.grad.sum(dim=1) + coverage_leaf.grad
        timed("render_bwd", lambda: coverage.backward(image_grad))
        timed("adam", adam.step)

    median = {name: statistics.median(values[1:]) for name, values in times.items()}
    total = sum(median.values())
    ours = sum(median[name] for name in OURS)
    print(f"device {device} ({torch.cuda.get_device_name() if device.type == 'cuda' else 'CPU'}), "
          f"weights {weights_dtype}, autocast {autocast_dtype}, glyphs per batch {args.glyphs}, "
          f"threads {torch.get_num_threads()}")
    print(f"{'part':<12} {'ms':>10} {'share':>7}")
    for name, seconds in median.items():
        print(f"{name:<12} {seconds * 1e3:>10.1f} {seconds / total:>7.1%}{'  (ours)' if name in OURS else ''}")
    print(f"{'step':<12} {total * 1e3:>10.1f}   ours {ours / total:.2%} of the step")
    print(f"500 steps: {total * 500 / 60:.1f} min for {args.glyphs} glyph(s), "
          f"{total * 500 / 60 / args.glyphs:.1f} min per glyph")
    if device.type == "cuda":
        print(f"peak GPU memory {torch.cuda.max_memory_allocated() / 2**30:.2f} GiB")


if __name__ == "__main__":
    main()

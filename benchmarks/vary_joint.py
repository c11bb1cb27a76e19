"""What ``--vary joint`` costs per step against the plain mode, on a variable font's glyph.

Plain optimises one outline per glyph (where the optimiser looks) and carries the displacement to the
masters afterwards; joint renders every master into the same guidance batch, moved by one shared
displacement (:func:`wai_font.optimize.optimize` with ``tied``). The outlines are built the way a build
builds them (:func:`wai_font.pipeline.plan.plan_build`, canvas frame, split plan); the guidance is SD-1.5's
architecture with random weights (``--guidance sd15``: the real cost, UNet and VAE on a batch as many
times larger as there are masters) or none (``--guidance none``: rasterizer, ACAP and tone alone).

    python benchmarks/vary_joint.py --guidance none --steps 5
    python benchmarks/vary_joint.py --guidance sd15 --steps 2 --device cpu --precision fp32

Numbers are seconds per step (median after one warm-up step).
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

import torch

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:
    sys.path.insert(0, str(REPO))

from wai_font.pipeline.canvas import canvas_outlines, with_masters, y_limits  # noqa: E402
from wai_font.pipeline.job import BuildConfig  # noqa: E402
from wai_font.pipeline.plan import plan_build  # noqa: E402
from wai_font.optimize import OptimizeConfig, optimize  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--font", type=Path, default=REPO / "sample_fonts" / "InterSubset-Roman.var.ttf")
    parser.add_argument("--glyph", default="B")
    parser.add_argument("--guidance", choices=["none", "sd15"], default="none")
    parser.add_argument("--steps", type=int, default=5)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--precision", default="fp32")
    args = parser.parse_args()
    device = torch.device(args.device)
    loop = OptimizeConfig(steps=args.steps + 1, sds_weight=0.0 if args.guidance == "none" else 1.0)
    plan = plan_build(BuildConfig(font=args.font, concept="bear", glyphs=(args.glyph,), output=Path("/tmp/unused.ttf"),
                                   force=True, optimize=loop))
    guidance = None
    if args.guidance == "sd15":
        from benchmarks.sd15 import build_sd15
        from wai_font.guidance import DEFAULT_PROMPT, ScoreDistillation, SDSConfig, format_prompt, resolve_precision

        weights, autocast = resolve_precision(args.precision, device)
        guidance = ScoreDistillation.from_components(build_sd15(device=device, dtype=weights),
                                                     prompt=format_prompt(DEFAULT_PROMPT, "bear"), negative_prompt="",
                                                     config=SDSConfig(), autocast_dtype=autocast)
    frames, outlines = canvas_outlines(plan, loop.canvas_size, device)
    limits = [y_limits(o, f, plan.font.metrics) for o, f in zip(outlines, frames)]
    joint_outlines, joint_limits, tied = with_masters(plan, frames, outlines, limits, device)
    for mode, (these, these_limits, these_tied) in {"plain": (outlines, limits, None),
                                                    "joint": (joint_outlines, joint_limits, tied)}.items():
        result = optimize(these, guidance, loop, [torch.Generator(device=device).manual_seed(i) for i in range(len(outlines))],
                          y_limits=these_limits, tied=these_tied)
        seconds = statistics.median(h.seconds for h in result.history[1:])
        print(f"{mode:>5}: {len(these)} render(s) per step, {seconds:.3f} s per step")


if __name__ == "__main__":
    main()

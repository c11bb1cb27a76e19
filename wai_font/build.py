"""``wai-font build``: one job, run here, through the pipeline's three stages.

    plan (no torch: every check, a dry run of the write)
      -> optimise (the glyph cache may hold some glyphs; the others: guidance, the loop, the cache, a checkpoint)
      -> finish (SVGs, font, scores, proof, specimen, report)

This is the local driver of :mod:`wai_font.pipeline`; ``wai-font batch`` (:mod:`wai_font.batch.jobs`)
is the other one, over many plans and an executor. Nothing but the checkpoint is written until the
optimisation has finished, and every file is written atomically. The SVG of each optimised alternate
is written before the font: a build whose font still fails to write keeps them, and its error says
where they are (``wai-font add`` puts them into a font). Progress beyond the loop's steps is logging
at INFO (the command line shows it unless ``--quiet``): each glyph taken from the cache, and each
output as finishing writes it.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from typing import TYPE_CHECKING

from wai_font.pipeline.finish import BuildRun, GroupOutcome, finish
from wai_font.pipeline.job import BuildConfig, BuildPlan, BuildResult
from wai_font.pipeline.optimise import (all_copies, default_loop, glyph_cache_keys, optimise_stored_group,
                                        resolve_device, resume_state)
from wai_font.pipeline.plan import plan_build
from wai_font.store.cache import GlyphCache, GlyphEntry

if TYPE_CHECKING:
    from wai_font.optimize import StepReport

__all__ = ["BuildConfig", "BuildPlan", "BuildResult", "build", "plan_build"]

log = logging.getLogger(__name__)


def build(config: BuildConfig, on_step: Callable[[StepReport], None] | None = None, *,
          plan: BuildPlan | None = None) -> BuildResult:
    """Run the whole job; see the module docstring. ``plan``: :func:`plan_build` of this config, if run."""
    started = time.perf_counter()
    plan = plan or plan_build(config)
    loop, device = default_loop(config), resolve_device(config.device)
    # Each glyph copy (glyph x candidate) has its own key: only those the cache lacks are optimised.
    copies = all_copies(plan, config.candidates)
    keys = glyph_cache_keys(config, loop, plan, device) if config.cache else None
    cache = GlyphCache(config.cache) if config.cache and keys else None
    entries: list[GlyphEntry | None] = [cache.get(key) for key in keys] if cache and keys else [None] * len(copies)
    todo = [i for i, entry in enumerate(entries) if entry is None]
    for g, name in enumerate(plan.names):
        if all(entries[i] is not None for i, (glyph, _) in enumerate(copies) if glyph == g):
            log.info("%s: from the cache (optimised before with these settings; --no-cache optimises it again)", name)
    run = BuildRun(loop=loop, device=device, history=(), timings={"prepare_s": time.perf_counter() - started})
    if todo:
        resume = (resume_state(plan.checkpoint, config, plan, loop, device, [copies[i] for i in todo])
                  if plan.checkpoint else None)
        optimised = optimise_stored_group(config, plan, loop, device, keys=[keys[i] for i in todo] if keys else None,
                                          checkpoint=plan.paths.checkpoint, todo=[copies[i] for i in todo],
                                          resume=resume, on_step=on_step)
        for i, entry in zip(todo, optimised.entries, strict=True):
            entries[i] = entry
        run.history = optimised.history
        run.timings.update(optimised.timings)
    finished = finish([GroupOutcome(config, plan, entries, cached=not todo)], run=run)  # type: ignore[arg-type]
    plan.paths.checkpoint.unlink(missing_ok=True)
    svgs = (*plan.paths.svgs, *(path for paths in plan.paths.candidate_svgs for path in paths))
    return BuildResult(font=finished.font, svgs=svgs, proof=plan.paths.proof, report=plan.paths.report,
                       warnings=finished.written[0].warnings, skipped_steps=finished.entries[0][0].skipped_steps,
                       specimen=plan.paths.specimen)

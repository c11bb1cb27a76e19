"""``wai-font batch JOBS.toml``: many fonts, concepts and glyphs in one run, finished glyphs cached.

The manifest and every font are checked first, without torch (:func:`wai_font.batch.jobs.plan_batch`):
a mistake is one ``error:`` line naming the table and key, and nothing is written. Then the cache is
consulted, the missing groups run on the executor, and each font is written once all its concepts are
done. Progress is one overall line, redrawn on a terminal (:mod:`wai_font_cli.batch_progress`;
``--progress jsonl``: one JSON object per event on stderr, for pipelines), a line per font written, and a
summary; a failed job is an ``error:`` line, the others go on, and the exit code is 1 when any failed.
"""

from __future__ import annotations

from pathlib import Path

import click


@click.command("batch")
@click.argument("manifest", type=click.Path(path_type=Path))
@click.option("--out", type=click.Path(path_type=Path, file_okay=False),
              help="Put every output in this folder [next to each font].")
@click.option("--cache", "cache_dir", type=click.Path(path_type=Path, file_okay=False),
              help="Glyph cache folder [$WAI_FONT_CACHE, else the user cache folder].")
@click.option("--executor", default="local", show_default=True, help="local, dask-local:N, or dask://HOST:PORT (a running scheduler; docs/batch.md).")
@click.option("--dry-run", is_flag=True, help="Print the job list with cache hits, which fonts are up to date, and an estimate; run and refuse nothing.")
@click.option("--force", is_flag=True, help="Rewrite every output, up to date or not, and replace outputs no batch wrote.")
@click.option("--progress", type=click.Choice(["text", "jsonl"]), default="text", show_default=True,
              help="jsonl: one JSON object per event on stderr.")
@click.option("-q", "--quiet", is_flag=True, help="Only errors, warnings and the written fonts' count.")
def batch(manifest: Path, out: Path | None, cache_dir: Path | None, executor: str, dry_run: bool, force: bool,
          progress: str, quiet: bool) -> None:
    """Run every font x concept x glyph of MANIFEST (TOML) and write one font per input, every concept in it."""
    from wai_font.store.cache import GlyphCache, default_cache_dir
    from wai_font.batch.executors import executor_for
    from wai_font.batch.jobs import look_up, plan_batch, run_batch
    from wai_font.batch.manifest import read_manifest
    from wai_font.errors import WaiFontError
    from wai_font.extras import require_generate
    from wai_font_cli.batch_progress import BatchProgress
    from wai_font_cli.build import deterministic_torch

    require_generate("wai-font batch")
    run = executor_for(executor, setup=deterministic_torch)  # a bad --executor before any font is opened
    jobs = read_manifest(manifest)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    plan = plan_batch(jobs, out=out, cache=GlyphCache(cache_dir or default_cache_dir()), force=force, dry_run=dry_run)
    look_up(plan)
    groups = list(plan.groups())
    total = sum(len(g.plan.names) for g in groups)
    if dry_run:
        _print_dry_run(plan, groups, total)
        return
    shown = BatchProgress(total, mode=progress, quiet=quiet)
    try:
        summary = run_batch(plan, run, on_event=shown)
    except KeyboardInterrupt:
        written = [str(font.written) for font in plan.fonts if font.written]
        done = (f"{len(written)} of {len(plan.fonts)} fonts were written before it ({', '.join(written)})" if written
                else "no font was written")
        raise KeyboardInterrupt(f"{done}; every finished glyph is in the cache, so a rerun continues from there") from None
    finally:
        shown.close()
    for where, message in summary.failed:
        click.echo(f"error: {where}: {message}", err=True)
    if progress == "text":
        current = (f", {summary.up_to_date_jobs} up to date" if summary.up_to_date_jobs else "")
        kept = (f", {len(summary.up_to_date)} up to date" if summary.up_to_date else "")
        click.echo(f"{summary.jobs} glyph jobs: {summary.optimised} optimised, {summary.cached} from the cache{current}, "
                   f"{len(summary.failed)} failed; {len(summary.fonts)} fonts written{kept} in "
                   f"{summary.seconds:.1f} s" + (f"; summary {summary.summary}" if summary.summary else ""),
                   err=quiet)
    if summary.failed:
        raise WaiFontError(f"{len(summary.failed)} of the batch's fonts or concepts failed (listed above); their fonts "
                           "were not written, every finished glyph is cached for the rerun")


def _print_dry_run(plan, groups, total: int) -> None:
    from wai_font.batch.jobs import estimate, to_optimise
    from wai_font_cli.batch_progress import clock_text

    hits = 0
    for font in plan.fonts:
        click.echo(f"{font.entry.font} -> {font.output}{_dry_run_state(font)}")
        for group in font.groups:
            found = [e is not None for e in group.entries]
            hits += sum(found)
            glyphs = ", ".join(f"{n}{' (cached)' if f else ''}" for n, f in zip(group.plan.names, found))
            click.echo(f"  {group.config.concept}: {glyphs}" + ("" if group.keys or not plan.cache else
                                                              "  (model not downloaded yet: no cache keys)"))
    guess = estimate(plan)
    todo = to_optimise(plan)
    current = sum(len(g.plan.names) for f in plan.fonts if f.up_to_date for g in f.groups)
    missing = sum(e is None for g in todo for e in g.entries)
    click.echo(f"{total} glyph jobs, {hits} cached" + (f", {current} of fonts up to date" if current else "") +
               f"; {missing} to optimise in {len(todo)} groups "
               f"({guess.glyph_view_steps} glyph-view steps)")
    if not guess.glyph_view_steps:
        return
    if guess.seconds is None:
        click.echo("estimate: none yet; no step of this model on this device has run with this cache (the first "
                   "group measures it)")
    else:
        click.echo(f"estimate: {clock_text(guess.seconds)} of optimisation ({guess.seconds:.0f} s): "
                   f"{guess.rate:.3g} s per glyph-view step, measured with this cache over {guess.measured_steps} "
                   "steps of the same model, device and precision")


def _dry_run_state(font) -> str:
    """What a run would do with the font's outputs: leave them (up to date), write, or refuse them."""
    if font.refused is not None:
        return f"  (a run refuses it: {font.refused})"
    if font.up_to_date:
        return "  (up to date: left alone)"
    if font.previous is not None:
        return "  (changed since the run that wrote it: written again)"
    return ""

"""``wai-font build``: optimise glyphs into a concept and write the font, previews and report.

The command checks everything it can before torch is imported (:func:`wai_font.pipeline.plan.plan_build`:
font, glyphs, outputs, model source, checkpoint, a dry run of the writer), so a mistake is one line in
about a second; only then do torch and the model load. Without ``--quiet`` the library's progress lines
(loading or downloading the model, checkpoints) are shown, as is the hub's download progress.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path

import click

from wai_font_cli.fields import glyph_list as _glyph_list
from wai_font_cli.progress import StepPrinter


def deterministic_torch() -> None:
    """Same seed, same device, same bytes: process-wide switches, so they live here and not in the library.

    CPU kernels are deterministic already; on CUDA, index_add (the rasterizer's accumulation) and cuDNN
    convolutions pick deterministic algorithms only when asked, and cuBLAS needs a fixed workspace.
    """
    import os

    import torch

    os.environ.setdefault("CUBLAS_WORKSPACE_CONFIG", ":4096:8")
    torch.use_deterministic_algorithms(True, warn_only=True)
    torch.backends.cudnn.benchmark = False


@click.command("build")
@click.argument("font", type=click.Path(path_type=Path), required=False)
@click.option("--concept", help="What the glyphs should depict, e.g. bear.")
@click.option("--word", help="Optimise every letter of the word, each on its own, into the concept's set; the proof shows "
                             "the word with each letter replaced and with all. Gives --glyphs and --concept unless given.")
@click.option("--glyphs", multiple=True, callback=_glyph_list,
              help="Characters or glyph names, comma separated: B or B,E,A.")
@click.option("-o", "--output", type=click.Path(path_type=Path), help="Output font [FamilyConcept-Style.ext].")
@click.option("--family", "family_name", help="Family name of the output font [family + concept; kept on a font wai-font wrote].")
@click.option("--keep-family", is_flag=True,
              help="Leave every name record and CFF name as in FONT: only glyphs and features are added (release builds).")
@click.option("--face", type=click.IntRange(min=0), default=None,
              help="Which font of a .ttc/.otc collection (0-based); the output is that one font.")
@click.option("--include-root", type=click.Path(path_type=Path, file_okay=False), default=None,
              help="UFO/designspace: the folder feature-file include()s may reach into [the nearest folder above "
                   "the source holding .git, else the source's folder].")
@click.option("--location", "location_text", metavar="AXIS=VALUE[,...]",
              help="Variable font: where the optimiser looks at the glyphs, e.g. wght=700 [the default location]; "
                   "the alternate varies with the base at every location.")
@click.option("--vary", type=click.Choice(["plain", "joint"]), default="plain", show_default=True,
              help="Variable font: joint renders every master in the guidance batch with one shared displacement, "
                   "so the concept reads at the extremes too (a batch as many times larger as there are masters).")
@click.option("--morph-axis", is_flag=True,
              help="Add the axis MRPH (0: the letter, 100: the concept) along which only the alternates vary; TrueType only.")
@click.option("--model", help="Hub id or local diffusers folder [stable-diffusion-v1-5/stable-diffusion-v1-5].")
@click.option("--allow-pickle", is_flag=True,
              help="Read .bin (pickle) weights of a model folder without safetensors; pickles can run code.")
@click.option("--steps", type=click.IntRange(min=1), default=500, show_default=True, help="Optimisation steps.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of every random choice.")
@click.option("--candidates", type=int, default=1, show_default=True,
              help="Candidates per glyph in the same batch, written best first (legibility, then style): "
                   "the best in the stylistic set, all as salt 1..N.")
@click.option("--device", type=click.Choice(["auto", "cpu", "cuda"]), default="auto", show_default=True)
@click.option("--precision", type=click.Choice(["auto", "fp32", "fp16", "bf16"]), default="auto",
              show_default=True, help="auto: fp16 on CUDA, fp32 on CPU; bf16: bf16 autocast (fast on recent CPUs).")
@click.option("--preview-dir", type=click.Path(path_type=Path), help="Where SVG, PNG and JSON go [next to the font].")
@click.option("--prompt", help="Prompt template containing {concept}.")
@click.option("--negative-prompt", default="", help="Unconditional (negative) prompt.")
@click.option("--guidance-scale", type=float, default=100.0, show_default=True, help="Classifier-free guidance scale.")
@click.option("--lr", type=float, default=1.0, show_default=True, help="Peak learning rate, canvas pixels.")
@click.option("--acap-weight", type=float, default=0.5, show_default=True, help="ACAP angle loss weight (0: off).")
@click.option("--tone-weight", type=float, default=100.0, show_default=True, help="Peak tone loss weight (0: off).")
@click.option("--augment-fill", type=click.FloatRange(0, 1), default=1.0, show_default=True,
              help="Gray level of corners the perspective warp uncovers (official code: 0, black).")
@click.option("--views", type=click.IntRange(min=1), default=1, show_default=True,
              help="Augmented views per glyph and step in the guidance batch (the paper: 1).")
@click.option("--simplify", "simplify_em", type=click.FloatRange(min=0), default=0.001, show_default=True,
              help="Join runs of curve segments in the written glyph within this many em (0: the optimiser's points).")
@click.option("--checkpoint-every", type=click.IntRange(min=0), default=0, help="Save a resumable checkpoint every N steps.")
@click.option("--resume", is_flag=True, help="Continue from the checkpoint next to the output.")
@click.option("--cache", "cache_dir", type=click.Path(path_type=Path, file_okay=False),
              help="Glyph cache shared with `wai-font batch` [$WAI_FONT_CACHE, else the user cache folder].")
@click.option("--no-cache", is_flag=True, help="Neither reuse nor store optimised glyphs.")
@click.option("--config", "recipe", type=click.Path(path_type=Path, dir_okay=False),
              help="Build again from a build's .report.json (every setting in it); options given here override it.")
@click.option("--force", is_flag=True, help="Replace existing output files.")
@click.option("-q", "--quiet", is_flag=True, help="No progress output (batch use).")
def build(font: Path, concept: str, word: str | None, glyphs: tuple[str, ...], output: Path | None, family_name: str | None,
          keep_family: bool, face: int | None, include_root: Path | None, location_text: str | None, vary: str, morph_axis: bool, model: str | None, allow_pickle: bool, steps: int, seed: int, candidates: int, device: str,
          precision: str, preview_dir: Path | None, prompt: str | None, negative_prompt: str, guidance_scale: float,
          lr: float, acap_weight: float, tone_weight: float, augment_fill: float, views: int, simplify_em: float,
          checkpoint_every: int,
          resume: bool, cache_dir: Path | None, no_cache: bool, force: bool, quiet: bool, recipe: Path | None) -> None:
    """Optimise GLYPHS of FONT so they depict CONCEPT and write a new font with them as alternates."""
    from wai_font.store.cache import default_cache_dir
    from wai_font.build import BuildConfig, plan_build
    from wai_font.errors import WaiFontError
    from wai_font.extras import require_generate
    from wai_font.model_source import DEFAULT_MODEL

    if word:
        glyphs = glyphs or tuple(dict.fromkeys(char for char in word if not char.isspace()))
        concept = concept or word.lower()
    if recipe is None:
        _require(font=font, concept=concept, glyphs=glyphs)
    if not quiet:
        _show_progress_lines()
    location = ()
    if location_text:
        from wai_font.fontio import parse_location

        location = tuple(sorted(parse_location(location_text).items()))
    checked = BuildConfig(font=font, concept=concept, glyphs=glyphs, output=output, family_name=family_name,
                          keep_family=keep_family, preview_dir=preview_dir, face=face, include_root=include_root, model=model or DEFAULT_MODEL, allow_pickle=allow_pickle,
                          prompt=prompt, negative_prompt=negative_prompt, seed=seed, candidates=candidates, device=device,
                          precision=precision, force=force, checkpoint_every=checkpoint_every, resume=resume,
                          simplify_em=simplify_em, location=location, vary=vary, morph_axis=morph_axis, word=word,
                          cache=None if no_cache else cache_dir or default_cache_dir())
    if recipe is not None:
        checked = _from_report(recipe, checked)
    try:
        plan = plan_build(checked)  # no torch yet: a mistake is one line in a second
    except WaiFontError as error:
        raise _said_of_report(error, recipe, checked) if recipe is not None else error from None
    require_generate("wai-font build")  # `pip install wai-font` has no torch: after the checks, before it loads
    try:
        with _hub_progress_bars_off(quiet):
            result = _run(checked, plan, steps=steps, lr=lr, acap_weight=acap_weight, tone_weight=tone_weight,
                          views=views, augment_fill=augment_fill, guidance_scale=guidance_scale, quiet=quiet)
    except KeyboardInterrupt:
        if plan.paths.checkpoint.exists() and checkpoint_every:
            raise KeyboardInterrupt(f"no font was written; rerun with --resume to continue from the checkpoint "
                                    f"{plan.paths.checkpoint}") from None
        raise KeyboardInterrupt("no font was written") from None
    for warning in result.warnings:
        click.echo(f"warning: {warning}", err=True)
    if result.skipped_steps:
        click.echo(f"warning: {result.skipped_steps} steps skipped (non-finite loss or gradient)", err=True)
    if not quiet:
        click.echo(f"wrote {result.font}")
        for path in (*result.svgs, result.proof, result.specimen, result.report):
            click.echo(f"      {path}")


def _run(checked, plan, *, steps: int, lr: float, acap_weight: float, tone_weight: float, views: int,
         augment_fill: float, guidance_scale: float, quiet: bool):
    """Import torch, build the loop's configs and run the checked build."""
    from wai_font.augment import AugmentConfig
    from wai_font.build import build as run_build
    from wai_font.guidance import SDSConfig
    from wai_font.optimize import OptimizeConfig

    optimize_config = OptimizeConfig(steps=steps, lr=lr, acap_weight=acap_weight, tone_peak=tone_weight, views=views,
                                     augment=AugmentConfig(fill=augment_fill))
    config = (checked if checked.optimize is not None else  # --config: the report's loop, flags applied
              replace(checked, sds=SDSConfig(guidance_scale=guidance_scale), optimize=optimize_config))
    deterministic_torch()
    printer = None if quiet else StepPrinter(config.optimize.steps)
    try:
        return run_build(config, on_step=printer, plan=plan)
    finally:
        if printer is not None:
            printer.close()


def _show_progress_lines() -> None:
    """wai-font's INFO lines (loading the model, checkpoints) are this command's progress, shown unless -q."""
    ours = logging.getLogger("wai_font")
    if ours.getEffectiveLevel() > logging.INFO:
        ours.setLevel(logging.INFO)


@contextlib.contextmanager
def _hub_progress_bars_off(off: bool) -> Iterator[None]:
    """With --quiet, no hub download bars either (they are on by default: a first run downloads 4 GB)."""
    if not off:
        yield
        return
    from huggingface_hub.utils import are_progress_bars_disabled, disable_progress_bars, enable_progress_bars

    was_disabled = are_progress_bars_disabled()
    disable_progress_bars()
    try:
        yield
    finally:
        if not was_disabled:
            enable_progress_bars()


def _require(**values: object) -> None:
    """FONT, --concept and --glyphs, which only --config may leave out."""
    for name, value in values.items():
        if not value:
            raise click.UsageError("Missing argument 'FONT'." if name == "font" else f"Missing option '--{name}'.")


_FIELDS = {"cache_dir": "cache", "no_cache": "cache", "location_text": "location"}
"""Options whose BuildConfig field has another name (the rest have the option's name)."""
_LOOP = {"steps": "steps", "lr": "lr", "acap_weight": "acap_weight", "tone_weight": "tone_peak", "views": "views"}


def _said_of_report(error, recipe: Path, config):
    """``error`` with a note when the font or model it is about was read from the report ``recipe``."""
    from click.core import ParameterSource

    from wai_font.errors import InputFontError, ModelError

    ctx = click.get_current_context()
    given = {name for name in ("font", "model")
             if ctx.get_parameter_source(name) in (ParameterSource.COMMANDLINE, ParameterSource.ENVIRONMENT)}
    about = ("font" if isinstance(error, InputFontError) or (error.path is not None and Path(error.path) == config.font)
             else "model" if isinstance(error, ModelError) else None)
    if about is None or about in given:
        return error
    flag = "FONT" if about == "font" else "--model"
    return error.with_message(f"{error.template.rstrip('.')} (this {about} path, {getattr(config, about)}, came from the "
                              f"report {recipe}, config.{about}; give {flag} on the command line to use another)")


def _from_report(path: Path, flags) -> object:
    """The report's BuildConfig, with each option given on this command line taken from ``flags`` instead."""
    from dataclasses import fields

    from click.core import ParameterSource

    from wai_font.augment import AugmentConfig
    from wai_font.guidance import SDSConfig
    from wai_font.optimize import OptimizeConfig
    from wai_font.pipeline.recipe import NOT_A_RECIPE, build_config_from_report, read_report

    ctx = click.get_current_context()
    given = {name for name in ctx.params
             if ctx.get_parameter_source(name) in (ParameterSource.COMMANDLINE, ParameterSource.ENVIRONMENT)}
    config = build_config_from_report(read_report(path), path)
    # Outputs, the cache and pickles are the command line's (or its defaults), never the report's.
    own = ({_FIELDS.get(name, name) for name in given} | set(NOT_A_RECIPE)) & {f.name for f in fields(config)}
    loop = replace(config.optimize or OptimizeConfig(), **{_LOOP[name]: ctx.params[name] for name in given & set(_LOOP)})
    if "augment_fill" in given:
        loop = replace(loop, augment=replace(loop.augment or AugmentConfig(), fill=ctx.params["augment_fill"]))
    sds = config.sds or SDSConfig()
    if "guidance_scale" in given:
        sds = replace(sds, guidance_scale=ctx.params["guidance_scale"])
    return replace(config, **{name: getattr(flags, name) for name in own}, optimize=loop, sds=sds)

"""``wai-font build``: the whole job in one screen.

    check (no torch) -> glyphs to canvas + subdivide -> load guidance -> optimise -> back to font units
    -> SVG per alternate -> write font -> PNG proof, JSON report

This is the only module that reads a config bag (:class:`BuildConfig`); every function below it takes
plain arguments. :func:`check_build` runs first, in about a second and without importing torch: it
opens the font, resolves the glyphs, checks every output path, checks the model source
(:mod:`wai_font.model_source`) and the checkpoint to resume (:mod:`wai_font.checkpoint`), and writes the
font once as a dry run with each base glyph's own outline as its alternate, so everything that can fail
at write time (the output compiles, the names fit, the feature is reachable) fails now and not after an
hour of optimisation. torch, the geometry and the model load only after that.

Nothing but the checkpoint is written until the optimisation has finished, and every file is written
atomically. The SVG of each optimised alternate is written before the font: a build whose font still
fails to write keeps them, and its error says where they are (``wai-font add`` puts them into a font).

``candidates`` N optimises every glyph N times in the same batch and ranks the N results by what the
letter classifier measures in a trial font (legibility, then style): the best is the alternate, the
others follow it in salt (:func:`ranked_candidates`); the SVG and the proof show the best.
"""

from __future__ import annotations

import hashlib
import json
import logging
import platform
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import numpy as np

from wai_font import __version__
from wai_font.batch.cache import GlyphCache, GlyphEntry, all_cached, glyph_keys, store_group
from wai_font.checkpoint import CHECKPOINT_SUFFIX, Checkpoint, checkpoint_bytes, content_fingerprint, read_checkpoint
from wai_font.errors import ConfigError, GlyphError, WaiFontError, check_number
from wai_font.fontio import (CubicGlyph, FontMetrics, FontSource, WriteReport, atomic_write_bytes, check_output_kind,
                             check_output_path, open_font, read_glyph, resolve_glyph, write_alternates)
from wai_font.fontio.naming import alternate_glyph_name, check_family_options, concept_suffix, default_output_path
from wai_font.proof import proof_image, save_png, word_proof_image, write_specimen
from wai_font.fontio.morph import check_morphable, with_morph
from wai_font.fontio.varying import SplitPlan, apply_split_plan, carry_displacement, interpolate_masters, stroke_weight
from wai_font.fontio.svg import glyph_svg
from wai_font.fontio.types import AxisLocation, VaryingOutline
from wai_font.model_source import DEFAULT_MODEL, ModelSource, check_model_source

if TYPE_CHECKING:
    import torch

    from wai_font.evaluate import GlyphScore
    from wai_font.geometry import CanvasFrame, Outline
    from wai_font.guidance import Precision, ScoreDistillation, SDComponents, SDSConfig
    from wai_font.optimize import LoopState, OptimizeConfig, StepReport

log = logging.getLogger(__name__)

Device = Literal["auto", "cpu", "cuda"]
Vary = Literal["plain", "joint"]
_CPU = "cpu"
"""Where the split plan is worked out: it is numpy work on a handful of points."""

@dataclass(frozen=True)
class BuildConfig:
    """Everything ``wai-font build`` was asked to do."""

    font: Path
    """Input font: .ttf, .otf, .woff(2), a face of a .ttc/.otc, or .ufo."""
    concept: str
    """What the glyphs should depict (``bear``); names the stylistic set and the glyph suffix."""
    glyphs: tuple[str, ...]
    """Characters or glyph names to turn into alternates, all in one stylistic set."""
    output: Path | None = None
    """Output font; default ``FamilyConcept-Style.ext`` next to the input."""
    family_name: str | None = None
    """Family name of the output; default family + concept (``Quicksand Bear``), kept when wai-font wrote the input."""
    keep_family: bool = False
    """Leave every name record and CFF name as the input has them (a foundry's release build)."""
    preview_dir: Path | None = None
    """Where the SVG, PNG and JSON go; default the output font's directory."""
    face: int | None = None
    """Which font of a collection (.ttc/.otc), 0-based; None for a single font."""
    model: str = DEFAULT_MODEL
    """Hub id or local diffusers folder of a Stable Diffusion v1.x model."""
    allow_pickle: bool = False
    """Read ``.bin`` (pickle) weights of a model folder that has no safetensors."""
    prompt: str | None = None
    """Prompt template with ``{concept}``; None: the paper's (:data:`wai_font.guidance.DEFAULT_PROMPT`)."""
    negative_prompt: str = ""
    """Unconditional prompt of classifier-free guidance."""
    seed: int = 0
    """Seed of the one torch.Generator that drives every random choice."""
    device: Device = "auto"
    """``auto`` picks CUDA when available."""
    precision: Precision = "auto"
    """Model precision; ``auto`` is fp16 on CUDA, fp32 on CPU."""
    sds: SDSConfig | None = None
    """Score-distillation settings; None: the paper's (``SDSConfig()``)."""
    optimize: OptimizeConfig | None = None
    """Loop settings (steps, learning rate, loss weights, augmentation); None: the paper's."""
    force: bool = False
    """Replace existing outputs."""
    checkpoint_every: int = 0
    """Save a resumable checkpoint every N steps (0: never)."""
    resume: bool = False
    """Continue from the checkpoint next to the output."""
    cache: Path | None = None
    """Glyph cache folder (:mod:`wai_font.batch.cache`): a group optimised before is reused; None: no cache."""
    simplify_em: float = 0.001
    """How far (in em) the written glyph may move when runs of its curve segments are joined into one
    (:func:`wai_font.geometry.simplify_outline`); the SVG keeps the optimiser's points; 0: no joining."""
    location: tuple[tuple[str, float], ...] = ()
    """Where in a variable font's design space the optimiser looks at the glyphs, in design coordinates
    (``(("wght", 700.0),)``); () is the default location. The alternate varies with the base either way."""
    vary: Vary = "plain"
    """How the alternate varies in a variable font: ``plain`` optimises it where the optimiser looks and
    carries the displacement to every master; ``joint`` renders every master in the same guidance batch,
    moved by one shared displacement, so the concept reads at the extremes too (a batch as many times
    larger as the font has masters)."""
    word: str | None = None
    """The word the glyphs come from (``--word Bear``): the proof shows it with each letter replaced and with all."""
    morph_axis: bool = False
    """Add the private axis MRPH (0 the letter, 100 the concept drawing) along which only the alternates
    vary (:mod:`wai_font.fontio.morph`); TrueType outlines only."""
    candidates: int = 1
    """Candidates per glyph, optimised in the same batch (each its own noise, timesteps and views) and
    written best first by legibility, then style: the best is the alternate in the stylistic set and
    ``salt`` 1, the others ``B.bear.2``, ``B.bear.3`` at the next salt values; binary outputs only."""

    def __post_init__(self) -> None:
        # Each wrong value is one ConfigError naming its field (the command line shows its flag for it).
        for name, choices in (("device", ("auto", "cpu", "cuda")), ("precision", ("auto", "fp32", "fp16", "bf16")),
                              ("vary", ("plain", "joint"))):
            if getattr(self, name) not in choices:
                raise ConfigError(f"{{field:{name}}} {getattr(self, name)!r} is not one of {', '.join(choices)}",
                                  option=name)
        check_number("seed", self.seed, integer=True)
        check_number("candidates", self.candidates, low=1, integer=True)
        check_number("checkpoint_every", self.checkpoint_every, low=0, integer=True)
        check_number("simplify_em", self.simplify_em, low=0, hint="0 keeps the optimiser's points")
        if self.face is not None:
            check_number("face", self.face, low=0, integer=True)


@dataclass(frozen=True)
class BuildResult:
    """The files a build wrote and its report."""

    font: Path
    svgs: tuple[Path, ...]
    proof: Path
    report: Path
    warnings: tuple[str, ...]
    skipped_steps: int
    specimen: Path
    """The HTML specimen page (:mod:`wai_font.fontio.specimen`)."""


@dataclass(frozen=True)
class OutputPaths:
    """Where a build writes: the font, one SVG per alternate, the proof, the report, the checkpoint."""

    font: Path
    svgs: tuple[Path, ...]
    proof: Path
    report: Path
    checkpoint: Path
    specimen: Path


@dataclass(frozen=True)
class BuildPlan:
    """What :func:`check_build` found: the build can run, and will be able to write its outputs."""

    font: FontSource
    names: tuple[str, ...]
    """Base glyph names, in the order given."""
    glyphs: tuple[CubicGlyph, ...]
    paths: OutputPaths
    alternates: dict[str, str]
    """Base glyph name -> alternate name, as the dry run of the writer gave them."""
    model: ModelSource | None
    """The checked model source; None when the build needs no model (``sds_weight`` 0)."""
    input_fingerprint: str
    checkpoint: Checkpoint | None
    """The checkpoint to resume from (``resume``), checked for integrity and for this input."""
    masters: tuple[VaryingOutline, ...] | None = None
    """Each base glyph at every master of a variable font or designspace; None for a static font."""
    location: AxisLocation = ()
    """``config.location`` normalised: where ``glyphs`` were drawn for the optimiser."""


def check_build(config: BuildConfig) -> BuildPlan:
    """Every check that can fail, in a second and without torch: font, glyphs, outputs, model, checkpoint.

    The writer runs once as a dry run with each base glyph's own outline in place of its alternate, so
    whatever would make the final write fail (the output cannot be compiled, a name does not fit, the
    feature cannot be reached, the output path or kind) fails here. Missing output folders are created;
    those created are removed again when a check fails.
    """
    check_family_options(config.family_name, config.keep_family)
    font = open_font(config.font, config.face)
    names = tuple(dict.fromkeys(resolve_glyph(font, spec) for spec in config.glyphs))
    paths = _output_paths(font, config, names)
    glyphs = tuple(read_glyph(font, name) for name in names)
    location, masters = (), None
    if config.morph_axis:
        check_morphable(font)
    if config.candidates > 1 and font.format in ("ufo", "designspace"):
        raise ConfigError(f"{{field:candidates}} {config.candidates}: further candidates are written into binary fonts "
                          f"only, and {font.path.name} is a {font.format} source; build from a .ttf/.otf or leave it out",
                          path=font.path, option="candidates")
    if config.vary == "joint" and not font.is_variable:
        raise ConfigError(f"{{field:vary}} joint optimises the masters of a variable font together; {font.path.name} is "
                          "static: leave it out", path=font.path, option="vary")
    if font.is_variable or config.location or config.morph_axis:
        from wai_font.fontio import normalize_location, read_glyph_masters

        location = normalize_location(font, dict(config.location))
        masters = tuple(read_glyph_masters(font, name) for name in names)
        # The optimiser looks at each glyph where it was asked to; every master follows (carry_displacement).
        glyphs = tuple(replace(g, contours=interpolate_masters(m, location).contours) for g, m in zip(glyphs, masters))
    needs_model = config.optimize is None or config.optimize.sds_weight != 0
    model = check_model_source(config.model, allow_pickle=config.allow_pickle) if needs_model else None
    fingerprint = content_fingerprint(font.path, config.face, names, config.concept)
    checkpoint = (read_checkpoint(paths.checkpoint, input_fingerprint=fingerprint,
                                  glyphs=len(names) * config.candidates) if config.resume else None)
    with _folders(paths.font.parent, paths.proof.parent):
        outlines = ({n: with_morph(m, [k.contours for k in m.masters]) if config.morph_axis else m
                     for n, m in zip(names, masters)} if masters else {g.name: g.contours for g in glyphs})
        more = {name: [outline] * (config.candidates - 1) for name, outline in outlines.items()}
        trial = write_alternates(font, config.concept, outlines, paths.font,
                                 family_name=config.family_name, keep_family=config.keep_family, force=config.force,
                                 dry_run=True, morph_axis=config.morph_axis, more=more)
    return BuildPlan(font=font, names=names, glyphs=glyphs, paths=paths, alternates=dict(trial.alternates),
                     model=model, input_fingerprint=fingerprint, checkpoint=checkpoint, masters=masters,
                     location=location)


def build(config: BuildConfig, on_step: Callable[[StepReport], None] | None = None, *,
          plan: BuildPlan | None = None) -> BuildResult:
    """Run the whole job; see the module docstring. ``plan``: :func:`check_build` of this config, if run."""
    from wai_font.evaluate import score_caption
    from wai_font.optimize import OptimizeConfig

    timings: dict[str, float] = {}
    history: tuple[StepReport, ...] = ()
    # 1. Every check (skipped when the caller ran them); the glyph cache may hold this very group.
    with _timed(timings, "prepare_s"):
        plan = plan or check_build(config)
        loop = config.optimize or OptimizeConfig()
        device = resolve_device(config.device)
        settings = settings_fingerprint(config, loop)
        resume = (resume_state(plan.checkpoint, settings, loop.steps,
                                _repeat(canvas_outlines(plan, loop, device)[1], config.candidates), device)
                  if plan.checkpoint else None)
        keys = glyph_cache_keys(config, loop, plan, device) if config.cache else None
        entries = all_cached(GlyphCache(config.cache), keys) if config.cache and keys else None
        cached = entries is not None
    if entries is None:
        # 2. Guidance: prompt embeddings once, then only the UNet and the VAE encoder stay loaded.
        with _timed(timings, "load_model_s"):
            guidance = load_guidance(config, device) if loop.sds_weight != 0 else None
        # 3. Optimise all glyphs together (one batched guidance call per step), back to font units.
        with _timed(timings, "optimize_s"):
            def save_checkpoint(state: LoopState) -> None:
                write_checkpoint(plan.paths.checkpoint, plan.input_fingerprint, settings, loop.steps, state)

            entries, history = optimise_group(config, plan, loop, guidance, device, resume=resume, on_step=on_step,
                                              on_checkpoint=save_checkpoint)
        if config.cache and keys:
            store_group(GlyphCache(config.cache), keys, entries, _repeat(plan.names, config.candidates), config.concept)
    with _timed(timings, "write_s"):
        # 4. The font-unit outlines, optimised now or taken from the cache; in a variable font each one
        #    rides on every master of its base (cleaned only where static: cleanup is not compatible).
        #    With --candidates, each glyph's candidates best first; the best is the alternate.
        ranked = ranked_candidates(config, plan, loop, entries)
        entries = [ranked[name][0].entry for name in plan.names]
        contours_font = {name: list(entry.contours) for name, entry in zip(plan.names, entries)}
        outlines = {name: ranked[name][0].outline for name in plan.names}
        records = {name: ranked[name][0].record for name in plan.names}
        more = {name: [c.outline for c in ranked[name][1:]] for name in plan.names} if config.candidates > 1 else None
        # 5. The editable SVGs first: they survive a font that fails to write.
        for folder in {plan.paths.font.parent, plan.paths.proof.parent}:
            folder.mkdir(parents=True, exist_ok=True)
        for glyph, svg_path in zip(plan.glyphs, plan.paths.svgs):
            svg = glyph_svg(contours_font[glyph.name], ascender=plan.font.metrics.ascender,
                            descender=plan.font.metrics.descender, advance=glyph.advance,
                            name=plan.alternates[glyph.name], record=records[glyph.name])
            atomic_write_bytes(svg_path, svg.encode())
        written = _write_font(config, plan, outlines, more)
        # 6. What was written, measured (never optimised) by the letter classifier, a HarfBuzz + FreeType
        #    proof captioned with the scores, and the browser specimen page.
        scores = _scores(written, plan.font.family)
        features = {written.feature_tag: True} if written.feature_tag else {"salt": 1}
        text, unencoded = proof_text(config.concept, plan.glyphs)
        proof = (word_proof_image(Path(written.output), config.word, written.alternates) if config.word else
                 proof_image(Path(written.output), text, features, label=config.concept,
                             glyphs=[(name, written.alternates[name]) for name in unencoded],
                             notes=[score_caption(score) for score in scores.values() if score]))
        save_png(proof, plan.paths.proof)
        write_specimen(Path(written.output), plan.paths.specimen, config.concept)
    # 7. The report, last: it holds every timing.
    report = _report(config, loop, plan, written, entries, history, cached, timings, device, scores, ranked)
    atomic_write_bytes(plan.paths.report, (json.dumps(report, indent=2, default=str) + "\n").encode())
    plan.paths.checkpoint.unlink(missing_ok=True)
    return BuildResult(font=Path(written.output), svgs=plan.paths.svgs, proof=plan.paths.proof,
                       report=plan.paths.report, warnings=written.warnings, skipped_steps=entries[0].skipped_steps,
                       specimen=plan.paths.specimen)


def _scores(written: WriteReport, family: str) -> dict[str, GlyphScore | None]:
    """Legibility and style of each written alternate, by base glyph (None outside A-Z a-z)."""
    from wai_font.evaluate import score_alternates

    return score_alternates(open_font(written.output), written.alternates, family)


def outlines_to_write(config: BuildConfig, plan: BuildPlan, loop: OptimizeConfig | None,
                      contours: Mapping[str, Sequence[np.ndarray]],
                      ) -> tuple[dict[str, list[np.ndarray] | VaryingOutline], dict[str, dict | None]]:
    """The optimised outlines as the font gets them, and what each one's SVG records.

    Static: simplified within ``config.simplify_em``, no record. Variable (or ``morph_axis``): the
    outline at every master (:func:`varying_alternates`), and the split plan and location in the SVG,
    so ``wai-font add`` can make it vary again. ``loop`` frames the canvas; None: the paper's.
    """
    from wai_font.geometry import simplify_outline

    if plan.masters is not None:
        from wai_font.optimize import OptimizeConfig

        varying = varying_alternates(plan, loop or OptimizeConfig(), contours, config.morph_axis)
        record = {"location": [list(axis) for axis in plan.location]}
        return ({name: outline for name, (outline, _) in varying.items()},
                {name: {"split_plan": split, **record} for name, (_, split) in varying.items()})
    tolerance = config.simplify_em * plan.font.metrics.units_per_em
    return ({name: simplify_outline(outline, tolerance) for name, outline in contours.items()},
            dict.fromkeys(contours))


@dataclass(frozen=True)
class Candidate:
    """One optimised outline of a glyph (``--candidates``), as the font gets it, and how it scored."""

    index: int
    """Its place among the glyph's copies in the batch (0-based)."""
    entry: GlyphEntry
    outline: list[np.ndarray] | VaryingOutline
    """What the writer receives (:func:`outlines_to_write`)."""
    record: dict | None
    """What its SVG records."""
    score: GlyphScore | None = None
    """Its scores as a written glyph, by which it was ranked; None for a single candidate or a glyph
    outside A-Z a-z (those keep their batch order)."""


def ranked_candidates(config: BuildConfig, plan: BuildPlan, loop: OptimizeConfig | None,
                      entries: Sequence[GlyphEntry]) -> dict[str, list[Candidate]]:
    """Each glyph's candidates, best first: by legibility, then style (``style_4way``), ties in batch order.

    ``entries`` are glyph-major, ``config.candidates`` per glyph (what :func:`optimise_group` returns).
    The candidates are scored as glyphs of a trial font, written in batch order to a scratch folder:
    what the classifier sees is then exactly what ``wai-font evaluate`` sees in the real output (the
    writer's rounding, quadratics and overlap removal move a score by a few thousandths, enough to
    swap two close candidates).
    """
    copies = config.candidates
    written = [outlines_to_write(config, plan, loop, {name: list(entries[g * copies + k].contours)
                                                      for g, name in enumerate(plan.names)}) for k in range(copies)]
    ranked = {name: [Candidate(k, entries[g * copies + k], written[k][0][name], written[k][1][name])
                     for k in range(copies)] for g, name in enumerate(plan.names)}
    if copies == 1:
        return ranked
    import tempfile

    from wai_font.evaluate import score_alternates

    with tempfile.TemporaryDirectory(prefix="wai-font-candidates-") as folder:
        trial = write_alternates(plan.font, config.concept, {name: c[0].outline for name, c in ranked.items()},
                                 Path(folder) / plan.paths.font.name, family_name=config.family_name,
                                 keep_family=config.keep_family, morph_axis=config.morph_axis,
                                 more={name: [c.outline for c in cs[1:]] for name, cs in ranked.items()})
        font = open_font(trial.output)
        by_rank = [trial.alternates] + [{base: list(names)[k] for base, names in trial.candidates.items()}
                                        for k in range(copies - 1)]
        scores = [score_alternates(font, glyphs, plan.font.family) for glyphs in by_rank]
    for name, candidates in ranked.items():
        if all(rank[name] is not None for rank in scores):
            ranked[name] = sorted((replace(c, score=rank[name]) for c, rank in zip(candidates, scores)),
                                  key=lambda c: (-c.score.legibility, -c.score.style_4way, c.index))
    return ranked


def varying_alternates(plan: BuildPlan, loop: OptimizeConfig, contours_font: Mapping[str, Sequence[np.ndarray]],
                       morph_axis: bool = False) -> dict[str, tuple[VaryingOutline, SplitPlan]]:
    """Each optimised outline at every master (:func:`~wai_font.fontio.varying.carry_displacement`), with
    the split plan that relates it to the base; the plan must have the masters (a variable font)."""
    frames = [_frame(g, plan.font.metrics, loop.canvas_size) for g in plan.glyphs]
    varying = {}
    for glyph, masters, frame in zip(plan.glyphs, plan.masters, frames):
        split = glyph_split_plan(glyph, frame)
        carried = carry_displacement(masters, glyph.contours, contours_font[glyph.name], split, glyph.name)
        if morph_axis:  # the letter the optimiser started from, at every master: the axis's other end
            carried = with_morph(carried, [apply_split_plan(m.contours, split) for m in masters.masters])
        varying[glyph.name] = (carried, split)
    return varying


def _write_font(config: BuildConfig, plan: BuildPlan, contours: Mapping[str, Sequence[np.ndarray] | VaryingOutline],
                more: Mapping[str, Sequence[Sequence[np.ndarray] | VaryingOutline]] | None = None) -> WriteReport:
    """The new font; when it still fails, the error says where the optimised outlines are kept."""
    try:
        return write_alternates(plan.font, config.concept, contours, plan.paths.font,
                                family_name=config.family_name, keep_family=config.keep_family, force=config.force,
                                morph_axis=config.morph_axis, more=more)
    except WaiFontError as error:
        kept = ", ".join(str(path) for path in plan.paths.svgs)
        raise type(error)(f"{str(error).rstrip('.')}; the optimised outlines are kept in {kept} "
                          "(`wai-font add` puts them into a font)") from error


def canvas_outlines(plan: BuildPlan, loop: OptimizeConfig,
                    device: torch.device) -> tuple[list[CanvasFrame], list[Outline]]:
    """Each glyph's canvas frame and its outline on the canvas, as the optimiser starts from it."""
    frames = [_frame(g, plan.font.metrics, loop.canvas_size) for g in plan.glyphs]
    return frames, [initial_outline(g, frame, device) for g, frame in zip(plan.glyphs, frames)]


def optimise_group(config: BuildConfig, plan: BuildPlan, loop: OptimizeConfig, guidance: ScoreDistillation | None,
                   device: torch.device, *, resume: LoopState | None = None,
                   on_step: Callable[[StepReport], None] | None = None,
                   on_checkpoint: Callable[[LoopState], None] | None = None,
                   ) -> tuple[list[GlyphEntry], tuple[StepReport, ...]]:
    """Optimise the plan's glyphs together and bring them back to font units, cleaned up.

    Back to font units is the exact inverse of the canvas frame; the clean-up is what designers expect
    (no collapsed segments, whole straight lines, points at extrema). A run whose outlines are not
    finite (every step diverged) is a :class:`~wai_font.errors.GlyphError`, never a cache entry. With
    ``config.candidates`` N each glyph is in the batch N times, and its N entries follow one another
    (:func:`ranked_candidates` orders them).
    """
    import torch

    from wai_font.batch.cache import GlyphEntry
    from wai_font.geometry import clean_outline
    from wai_font.optimize import optimize

    frames, outlines = canvas_outlines(plan, loop, device)
    # --candidates N: each glyph N times in the batch, glyph-major; the one generator draws every batch
    # element its own views, timesteps and noise, so the copies move apart.
    copies = config.candidates
    frames, outlines, names = _repeat(frames, copies), _repeat(outlines, copies), _repeat(plan.names, copies)
    y_limits = [_y_limits(o, f, plan.font.metrics) for o, f in zip(outlines, frames)]
    tied = None
    if config.vary == "joint":  # every other master joins the batch, moved by its glyph's displacement
        outlines, y_limits, tied = _with_masters(plan, frames, outlines, y_limits, device, copies)
    generator = torch.Generator(device=device).manual_seed(config.seed)
    result = optimize(outlines, guidance, loop, generator, resume=resume, on_step=on_step,
                      checkpoint_every=config.checkpoint_every, on_checkpoint=on_checkpoint,
                      y_limits=y_limits, tied=tied)
    last = result.history[-1] if result.history else None
    entries = []
    for i, (name, frame, outline) in enumerate(zip(names, frames, result.outlines)):
        points = outline.to_numpy()
        if not all(np.isfinite(c).all() for c in points):
            raise GlyphError(f"glyph {name!r} of {plan.font.path.name} ({config.concept}): the optimisation diverged "
                             f"({result.skipped_steps} of {loop.steps} steps were not finite); lower {{field:lr}} or "
                             "{field:guidance_scale}", path=plan.font.path, glyph=name, option="lr")
        points_font = [frame.canvas_to_font(c) for c in points]
        entries.append(GlyphEntry(contours=tuple(points_font if plan.masters is not None else clean_outline(points_font)),
                                  acap_final=last.acap[i] if last else None, tone_final=last.tone[i] if last else None,
                                  sds_final=None, steps=loop.steps,
                                  skipped_steps=result.skipped_steps))
    return entries, result.history


def _repeat(items: Sequence, copies: int) -> list:
    """Each item ``copies`` times in a row: the batch order of ``--candidates`` (glyph-major)."""
    return [item for item in items for _ in range(copies)]


def _with_masters(plan: BuildPlan, frames: Sequence[CanvasFrame], outlines: Sequence[Outline],
                  y_limits: Sequence[tuple[float, float]], device: torch.device, copies: int = 1,
                  ) -> tuple[list[Outline], list[tuple[float, float]], list[tuple[int, float]]]:
    """``--vary joint``: the optimised outlines first, then each glyph's other masters, cut by the same split
    plan and framed by the same canvas frame, tied to their glyph with its stroke-weight scale (each of a
    glyph's ``copies`` candidates has masters of its own)."""
    from wai_font.geometry import Outline

    all_outlines, all_limits = list(outlines), list(y_limits)
    tied = [(g, 1.0) for g in range(len(outlines))]
    for g, (glyph, masters, frame) in enumerate(zip(_repeat(plan.glyphs, copies), _repeat(plan.masters or (), copies),
                                                    frames)):
        split, weight = glyph_split_plan(glyph, frame), stroke_weight(glyph.contours)
        for master in masters.masters:
            if master.location == plan.location:
                continue  # that is the optimised outline itself
            outline = Outline.from_contours([frame.font_to_canvas(c) for c in apply_split_plan(master.contours, split)],
                                            device=device)
            all_outlines.append(outline)
            all_limits.append(_y_limits(outline, frame, plan.font.metrics))
            tied.append((g, stroke_weight(master.contours) / weight))
    return all_outlines, all_limits, tied


def glyph_cache_keys(config: BuildConfig, loop: OptimizeConfig, plan: BuildPlan,
                     device: torch.device) -> tuple[str, ...] | None:
    """The plan's glyphs' keys in the glyph cache; None while the model's weights cannot be identified."""
    from wai_font.guidance import DEFAULT_PROMPT, SDSConfig, format_prompt, resolve_precision

    identity = GlyphCache(config.cache or Path()).model_identity(plan.model) if plan.model else None
    if plan.model and identity is None:
        return None
    settings = {"concept": config.concept, "prompt": format_prompt(config.prompt or DEFAULT_PROMPT, config.concept),
                "negative_prompt": config.negative_prompt, "seed": config.seed, "loop": asdict(loop),
                "sds": asdict(config.sds or SDSConfig()), "model": identity, "device": device.type,
                "uncleaned": plan.masters is not None, "vary": config.vary,
                "masters": ([[np.asarray(c).tolist() for m in v.masters for c in m.contours] for v in plan.masters]
                            if config.vary == "joint" and plan.masters else None),
                "precision": [str(dtype) for dtype in resolve_precision(config.precision, device)]}
    if config.candidates == 1:
        return glyph_keys(plan.glyphs, plan.font.metrics, settings)
    # A candidate depends on how many were batched with it; glyph-major, as optimise_group returns them.
    per_candidate = [glyph_keys(plan.glyphs, plan.font.metrics, {**settings, "candidates": config.candidates,
                                                                  "candidate": k}) for k in range(config.candidates)]
    return tuple(keys[g] for g in range(len(plan.glyphs)) for keys in per_candidate)


def _output_paths(font: FontSource, config: BuildConfig, names: tuple[str, ...]) -> OutputPaths:
    """Where everything goes, checked now: output kind, clashes with the input, existing files."""
    if not names:
        raise ConfigError("--glyphs is empty: name at least one character or glyph, e.g. --glyphs B")
    out = Path(config.output) if config.output else default_output_path(font, config.concept, config.family_name)
    previews = Path(config.preview_dir) if config.preview_dir else out.parent
    suffix = concept_suffix(config.concept)
    paths = OutputPaths(font=out,
                        svgs=tuple(previews / f"{out.stem}.{alternate_glyph_name(n, suffix)}.svg" for n in names),
                        proof=previews / f"{out.stem}.proof.png", report=previews / f"{out.stem}.report.json",
                        specimen=previews / f"{out.stem}.specimen.html",
                        checkpoint=out.with_name(out.name + CHECKPOINT_SUFFIX))
    check_output_kind(font, out)
    for path in (paths.font, *paths.svgs, paths.proof, paths.report, paths.specimen):
        check_output_path(font.path, path, config.force, parent_may_be_missing=True)
    return paths


@contextmanager
def _folders(*folders: Path) -> Iterator[None]:
    """Create the missing ``folders`` for the block; remove those it created (if still empty) when it fails."""
    created = []
    for folder in dict.fromkeys(Path(f) for f in folders):
        missing = [p for p in (folder, *folder.parents) if not p.exists()]
        folder.mkdir(parents=True, exist_ok=True)
        created += missing
    try:
        yield
    except BaseException:
        for folder in created:  # deepest first, as listed
            if folder.is_dir() and not any(folder.iterdir()):
                folder.rmdir()
        raise


def initial_outline(glyph: CubicGlyph, frame: CanvasFrame, device: torch.device) -> Outline:
    """The glyph on the canvas, subdivided to the paper's point count: what the optimiser starts from."""
    from wai_font.geometry import Outline, subdivide, target_point_count

    outline = Outline.from_contours([frame.font_to_canvas(c) for c in glyph.contours], device=device)
    char = chr(glyph.unicode) if glyph.unicode is not None else None
    return subdivide(outline, target_point_count(char, outline))


def glyph_split_plan(glyph: CubicGlyph, frame: CanvasFrame) -> SplitPlan:
    """Where :func:`initial_outline` cut the glyph's segments (the same cut serves every master)."""
    from wai_font.geometry import Outline, split_plan, target_point_count

    outline = Outline.from_contours([frame.font_to_canvas(c) for c in glyph.contours], device=_CPU)
    char = chr(glyph.unicode) if glyph.unicode is not None else None
    return split_plan(outline, target_point_count(char, outline))


def _frame(glyph: CubicGlyph, metrics: FontMetrics, canvas_size: int) -> CanvasFrame:
    from wai_font.geometry import fit_frame

    return fit_frame(glyph.contours, metrics, canvas_size=canvas_size)


def _y_limits(outline: Outline, frame: CanvasFrame, metrics: FontMetrics) -> tuple[float, float]:
    """Canvas rows the glyph may use: the Windows ascent/descent, or its own extent where it is already beyond."""
    top, bottom = frame.font_to_canvas(np.array([[0.0, metrics.win_ascent], [0.0, -metrics.win_descent]]))[:, 1]
    y = outline.points[:, 1]
    return min(float(top), float(y.min())), max(float(bottom), float(y.max()))


def load_guidance(config: BuildConfig, device: torch.device,
              load: Callable[..., SDComponents] | None = None) -> ScoreDistillation:
    """The concept's score distillation; ``load``: how to get the model (a batch worker keeps one loaded)."""
    from wai_font.guidance import DEFAULT_PROMPT, ScoreDistillation, SDSConfig, format_prompt, load_components
    from wai_font.guidance import resolve_precision

    weights_dtype, autocast_dtype = resolve_precision(config.precision, device)
    components = (load or load_components)(config.model, device=device, dtype=weights_dtype,
                                           allow_pickle=config.allow_pickle)
    return ScoreDistillation.from_components(
        components, prompt=format_prompt(config.prompt or DEFAULT_PROMPT, config.concept),
        negative_prompt=config.negative_prompt, config=config.sds or SDSConfig(), autocast_dtype=autocast_dtype)


@contextmanager
def _timed(timings: dict[str, float], key: str) -> Iterator[None]:
    started = time.perf_counter()
    yield
    timings[key] = time.perf_counter() - started


def resolve_device(choice: Device) -> torch.device:
    import torch

    match choice:
        case "auto":
            return torch.device("cuda" if torch.cuda.is_available() else "cpu")
        case "cuda" if not torch.cuda.is_available():
            raise ConfigError("{field:device} cuda was asked for but no CUDA GPU is available; use {field:device} cpu",
                              option="device")
        case "cpu" | "cuda":
            return torch.device(choice)
    raise ConfigError(f"{{field:device}} {choice!r} is not one of auto, cpu, cuda", option="device")


def proof_text(concept: str, glyphs: Sequence[CubicGlyph]) -> tuple[str, tuple[str, ...]]:
    """What the proof shows so that every optimised glyph appears: the text, and the glyphs drawn by name.

    Each optimised character takes its place in the concept word where the word has it: exact matches
    first, then case-insensitive ones, whose letter is set in the glyph's case (``Bear`` for B of
    "bear"). Characters the word lacks follow it on their own, one space apart (``bear X``); glyphs with
    no character (``a.sc``) are returned, to be drawn by name.
    """
    chars = list(dict.fromkeys(chr(g.unicode) for g in glyphs if g.unicode is not None))
    unencoded = tuple(g.name for g in glyphs if g.unicode is None)
    word = list(concept)
    placed: set[int] = set()
    for exact in (True, False):
        for char in list(chars):
            spot = next((i for i, letter in enumerate(word) if i not in placed and
                         (letter == char if exact else letter.casefold() == char.casefold())), None)
            if spot is not None:
                word[spot] = char
                placed.add(spot)
                chars.remove(char)
    shown = (["".join(word)] if placed else []) + chars
    return " ".join(shown), unencoded


def settings_fingerprint(config: BuildConfig, loop: OptimizeConfig) -> str:
    """Everything besides the input that changes the result (resuming under other settings is refused)."""
    from wai_font.guidance import DEFAULT_PROMPT, SDSConfig

    settings = (config.model, config.prompt or DEFAULT_PROMPT, config.negative_prompt, config.seed,
                config.sds or SDSConfig(), loop, config.vary)
    candidates = (config.candidates,) if config.candidates > 1 else ()  # one candidate: the fingerprint as before
    return hashlib.sha256(repr(settings + candidates).encode()).hexdigest()


def write_checkpoint(path: Path, input_fingerprint: str, settings: str, steps: int, state: LoopState) -> None:
    data = checkpoint_bytes(
        input_fingerprint=input_fingerprint, settings=settings, steps=steps, step=state.step, skipped=state.skipped,
        points=[p.detach().cpu().numpy() for p in state.points],
        adam=[{key: np.asarray(value.detach().cpu().numpy()) for key, value in state.adam.get(i, {}).items()}
              for i in range(len(state.points))],
        generator=state.generator.cpu().numpy())
    atomic_write_bytes(path, data)
    log.info("checkpoint at step %d written to %s", state.step, path)


def resume_state(checkpoint: Checkpoint, settings: str, steps: int, outlines: Sequence[Outline],
                  device: torch.device) -> LoopState:
    """The checkpoint as the loop's state, once it is known to fit this build's settings and outlines."""
    import torch

    from wai_font.optimize import LoopState

    checkpoint.check_fits(settings, steps, [len(o.points) for o in outlines])
    adam = {i: {"step": torch.tensor(float(state["step"][0])), "exp_avg": torch.from_numpy(state["exp_avg"]).to(device),
                "exp_avg_sq": torch.from_numpy(state["exp_avg_sq"]).to(device)}
            for i, state in enumerate(checkpoint.adam) if state}
    return LoopState(step=checkpoint.step, points=[torch.from_numpy(p).to(device) for p in checkpoint.points],
                     adam=adam, generator=torch.from_numpy(checkpoint.generator.copy()), skipped=checkpoint.skipped)


def _score_fields(score: GlyphScore | None) -> dict | None:
    """The report's scores of one alternate (the JSON of `wai-font evaluate`, less the names)."""
    if score is None:
        return None
    return {"top1": score.top1, "legibility": score.legibility, "legibility_4way": score.legibility_4way,
            "style_4way": score.style_4way}


def _candidate_report(written: WriteReport, name: str, ranked: Sequence[Candidate]) -> list[dict]:
    """The report's line per candidate of ``name``, best first: its glyph, salt value, place in the batch
    and the scores it was ranked by (those of the written glyph, as ``wai-font evaluate`` gives them)."""
    glyphs = [(written.alternates[name], written.salt_index.get(name)), *written.candidates.get(name, {}).items()]
    return [{"alternate": glyph, "salt": salt, "batch_index": candidate.index, "acap_final": candidate.entry.acap_final,
             "tone_final": candidate.entry.tone_final, "scores": _score_fields(candidate.score)}
            for (glyph, salt), candidate in zip(glyphs, ranked, strict=True)]


def _report(config: BuildConfig, loop: OptimizeConfig, plan: BuildPlan, written: WriteReport,
            entries: Sequence[GlyphEntry], history: Sequence[StepReport], cached: bool,
            timings: dict[str, float], device: torch.device, scores: Mapping[str, GlyphScore | None],
            ranked: Mapping[str, Sequence[Candidate]]) -> dict:
    from importlib.metadata import version

    import torch

    from wai_font.guidance import SDSConfig
    from wai_font.optimize import diagnostics_series

    return {
        "wai_font": __version__,
        "inputs": {"font": str(plan.font.path), "face": config.face, "concept": config.concept,
                   "glyphs": list(plan.names), "model": config.model, "seed": config.seed, "device": str(device)},
        "config": asdict(replace(config, optimize=loop, sds=config.sds or SDSConfig())),
        "output": {"font": written.output, "specimen": str(plan.paths.specimen), "feature_tag": written.feature_tag,
                   "alternates": written.alternates,
                   "salt_index": written.salt_index, "warnings": list(written.warnings)},
        "glyphs": {name: {"alternate": written.alternates[name], "acap_final": entry.acap_final,
                          "tone_final": entry.tone_final, "scores": _score_fields(scores[name]),
                          **({"candidates": _candidate_report(written, name, ranked[name])}
                             if config.candidates > 1 else {})}
                   for name, entry in zip(plan.names, entries)},
        "diagnostics": diagnostics_series(history),
        "skipped_steps": entries[0].skipped_steps,
        "steps": len(history),
        "cached": cached,
        "timings": {**timings, "step_mean_s": (sum(h.seconds for h in history) / len(history)) if history else None},
        "versions": {"python": platform.python_version(), "torch": torch.__version__,
                     **{pkg: version(pkg) for pkg in ("diffusers", "transformers", "fonttools")}},
    }

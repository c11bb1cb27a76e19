"""A batch run: plan every job, take what the cache has, optimise the rest, write one font per input.

    manifest -> plan (no torch: fonts, glyphs, outputs, model, a dry run of each font's final write)
             -> keys and cache hits -> group tasks to an executor -> each finished group to the cache
             -> when all of a font's groups are done: the font (every concept), SVGs, proof, report
             -> the run's summary

**Jobs.** The unit people count is a *glyph job*, font × concept × glyph; each is one progress event.
The unit of work is a *group*, font × concept: its glyphs are optimised together, one batched guidance
call per step, exactly as ``wai-font build --glyphs B,e`` does, so a build after a batch finds the same
cache entries (:mod:`wai_font.batch.cache`: a glyph's key includes the group it was optimised with).
A group whose glyphs are all cached is not sent anywhere.

**One font, every concept.** A font's concepts are written one after the other, each on the previous
write's output (temporary files, the last one the real output): the writer adds a stylistic set to a
font wai-font wrote, renaming the family once. The same sequence runs as a dry run, with each glyph's
own outline, before anything is optimised, so a font that could not be written fails first.

**Checkpoints.** With a cache folder, a group saves a checkpoint there every ``checkpoint_every`` steps
(:data:`CHECKPOINT_EVERY` unless the manifest says otherwise; 0: never), named after its cache keys. A
worker that takes a group over from a dead one, or a rerun after a crash, continues from it: the loop's
whole state is in it (:mod:`wai_font.checkpoint`), so the result is the same bytes. A checkpoint that does
not fit is ignored with a warning and the group starts again; it is removed once the group is cached.

**Failures.** A mistake in the manifest or the fonts stops the run before it starts. A group that fails
while running (a diverged optimisation, a model that cannot load) is reported with its table and key;
its font is not written, every other group and font goes on, and :attr:`BatchSummary.failed` says so.
"""

from __future__ import annotations

import json
import logging
import tempfile
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from wai_font.batch.cache import GlyphCache, GlyphEntry, store_group
from wai_font.batch.manifest import FIELDS, FontEntry, Manifest, manifest_key
from wai_font.build import (BuildConfig, BuildPlan, canvas_outlines, check_build, glyph_cache_keys, load_guidance,
                            optimise_group, outlines_to_write, proof_text, resolve_device, resume_state,
                            settings_fingerprint, write_checkpoint)
from wai_font.checkpoint import read_checkpoint
from wai_font.errors import OutputError, WaiFontError
from wai_font.fontio import FontSource, WriteReport, atomic_write_bytes, open_font, write_alternates
from wai_font.fontio.naming import default_output_path
from wai_font.proof import proof_image, save_png
from wai_font.fontio.svg import glyph_svg
from wai_font.fontio.types import VaryingOutline
from wai_font.fontio.location import parse_location

log = logging.getLogger(__name__)

Event = dict[str, object]

CHECKPOINT_EVERY = 50
"""Steps between a group's checkpoints in the cache folder, unless the manifest sets ``checkpoint_every``."""


@dataclass(frozen=True)
class GroupTask:
    """What a worker needs to optimise one group (picklable): the build config and the cache keys."""

    index: int
    config: BuildConfig
    """With ``optimize`` and ``sds`` set; ``cache`` is the batch's cache folder."""
    keys: tuple[str, ...] | None
    """The glyphs' cache keys; None when the model cannot be identified yet (nothing is stored)."""
    profile: dict[str, object] | None = None
    """Model identity, device and precision: under which the group's step times are recorded."""


@dataclass(frozen=True)
class GroupResult:
    """A finished group, as a worker sends it back."""

    entries: tuple[GlyphEntry, ...]
    resumed_from: int = 0
    """The step its checkpoint let it start from (0: from the beginning)."""


@dataclass
class GroupPlan:
    """One font × concept."""

    where: str
    """``fonts[1].concepts.bear``."""
    config: BuildConfig
    plan: BuildPlan
    keys: tuple[str, ...] | None = None
    profile: dict[str, object] | None = None
    entries: list[GlyphEntry | None] = field(default_factory=list)
    """Per glyph, the cached entry (before the run) or the optimised one (after); None: not there."""
    error: WaiFontError | None = None
    cached: bool = False
    seconds: float = 0.0
    resumed_from: int = 0


@dataclass
class FontPlan:
    entry: FontEntry
    output: Path
    groups: list[GroupPlan]
    written: Path | None = None
    error: WaiFontError | None = None


@dataclass(frozen=True)
class BatchPlan:
    manifest: Manifest
    fonts: tuple[FontPlan, ...]
    cache: GlyphCache | None
    out: Path | None
    """``--out``: where the summary goes too (default: the manifest's folder)."""

    def groups(self) -> Iterator[GroupPlan]:
        for font in self.fonts:
            yield from font.groups


@dataclass(frozen=True)
class BatchSummary:
    """What a run did, also written as ``<manifest>.summary.json``."""

    jobs: int
    cached: int
    optimised: int
    failed: tuple[tuple[str, str], ...]
    """(table and key, one-line reason naming manifest keys) per failed group."""
    fonts: tuple[Path, ...]
    """The fonts written."""
    summary: Path | None
    seconds: float


def plan_batch(manifest: Manifest, *, out: Path | None, cache: GlyphCache | None, force: bool = False) -> BatchPlan:
    """Every check that needs the fonts, without torch: glyphs, outputs, model, the final write's dry run.

    Raises the first :class:`WaiFontError`, its message prefixed with the manifest entry it concerns.
    """
    fonts = []
    for entry in manifest.fonts:
        try:
            fonts.append(_plan_font(entry, out, cache, force))
        except WaiFontError as error:
            raise _in_entry(manifest, entry, error) from None
    outputs: dict[Path, str] = {}
    for font in fonts:
        if font.output.resolve() in outputs:
            raise _at(manifest, font.entry.where, f"writes {font.output}, as {outputs[font.output.resolve()]} does; "
                                                  "give one of them another family or --out folder")
        outputs[font.output.resolve()] = font.entry.where
    return BatchPlan(manifest=manifest, fonts=tuple(fonts), cache=cache, out=out)


def _in_entry(manifest: Manifest, entry: FontEntry, error: WaiFontError) -> WaiFontError:
    """``error`` (same class and fields) said of a manifest entry, its fields named as manifest keys."""
    return error.with_message(f"{manifest.path.name}: {entry.where} ({entry.font.name}): {error.describe(manifest_key)}")


def _at(manifest: Manifest, where: str, message: str) -> WaiFontError:
    from wai_font.errors import ConfigError

    return ConfigError(f"{manifest.path.name}: {where}: {message}")


def _plan_font(entry: FontEntry, out: Path | None, cache: GlyphCache | None, force: bool) -> FontPlan:
    options = entry.options
    font = open_font(entry.font, options.get("face"))  # type: ignore[arg-type]
    family = options.get("family")
    output = default_output_path(font, " ".join(c for c, _ in entry.concepts), family)  # type: ignore[arg-type]
    if out is not None:
        output = Path(out) / output.name
    groups = []
    for number, (concept, specs) in enumerate(entry.concepts):
        config = BuildConfig(
            font=entry.font, concept=concept, glyphs=specs, output=output,
            family_name=family if number == 0 else None,  # type: ignore[arg-type]
            keep_family=bool(options.get("keep_family", False)), preview_dir=options.get("preview_dir"),  # type: ignore[arg-type]
            face=options.get("face"), force=force or bool(options.get("force", False)),  # type: ignore[arg-type]
            cache=cache.folder if cache else None,
            checkpoint_every=options.get("checkpoint_every", CHECKPOINT_EVERY),  # type: ignore[arg-type]
            location=tuple(sorted(parse_location(str(options["location"])).items())) if "location" in options else (),
            **{k: v for k, v in options.items() if k in _BUILD_FIELDS})  # type: ignore[arg-type]
        groups.append(GroupPlan(where=f"{entry.where}.concepts.{concept}", config=config, plan=check_build(config)))
    plan = FontPlan(entry=entry, output=output, groups=groups)
    # The bases themselves stand in for their alternates, varying as they do in a variable font.
    trial = [dict(zip(g.plan.names, g.plan.masters)) if g.plan.masters is not None else
             outlines_to_write(g.config, g.plan, None, {glyph.name: glyph.contours for glyph in g.plan.glyphs})[0]
             for g in groups]
    write_font(plan, trial, dry_run=True)
    return plan


_BUILD_FIELDS = ("model", "allow_pickle", "seed", "device", "precision", "prompt", "negative_prompt", "vary",
                 "morph_axis")
"""Manifest options that are BuildConfig fields under their own name."""


def loop_configs(options: Mapping[str, object]):
    """The OptimizeConfig and SDSConfig of a manifest entry's options (imports torch)."""
    from wai_font.augment import AugmentConfig
    from wai_font.guidance import SDSConfig
    from wai_font.optimize import OptimizeConfig

    loop = OptimizeConfig(**{FIELDS.get(key, key): options[key] for key in ("steps", "lr", "acap_weight", "tone_weight",
                                                                           "views") if key in options})
    if "augment_fill" in options:
        loop = replace(loop, augment=AugmentConfig(fill=options["augment_fill"]))  # type: ignore[arg-type]
    sds = SDSConfig(**({"guidance_scale": options["guidance_scale"]} if "guidance_scale" in options else {}))
    return loop, sds


def look_up(batch: BatchPlan) -> None:
    """Give every group its loop settings, its cache keys and what the cache already holds (imports torch)."""
    for font in batch.fonts:
        try:
            loop, sds = loop_configs(font.entry.options)
        except WaiFontError as error:
            raise _in_entry(batch.manifest, font.entry, error) from None
        for group in font.groups:
            group.config = replace(group.config, optimize=loop, sds=sds)
            device = resolve_device(group.config.device)
            group.keys = glyph_cache_keys(group.config, loop, group.plan, device) if batch.cache else None
            group.profile = _profile(batch.cache, group, device) if batch.cache else None
            group.entries = ([batch.cache.get(k) for k in group.keys] if batch.cache and group.keys
                             else [None] * len(group.plan.names))
            group.cached = all(e is not None for e in group.entries)


def _profile(cache: GlyphCache, group: GroupPlan, device) -> dict[str, object] | None:
    """What decides how long a step takes: the model's weights, the device type, the precision."""
    from wai_font.guidance import resolve_precision

    identity = cache.model_identity(group.plan.model) if group.plan.model else None
    if group.plan.model and identity is None:
        return None
    return {"model": identity, "device": device.type,
            "precision": [str(dtype) for dtype in resolve_precision(group.config.precision, device)]}


def glyph_view_steps(group: GroupPlan) -> int:
    """How much UNet work the group is: glyphs × views × steps."""
    loop = group.config.optimize
    assert loop is not None, "look_up() sets the loop settings"
    return len(group.plan.names) * loop.views * loop.steps


@dataclass(frozen=True)
class Estimate:
    """How long the groups still to optimise should take, and from what."""

    seconds: float | None
    """None when some group's rate is unknown (nothing measured for its model and device)."""
    glyph_view_steps: int
    measured_steps: int
    """Glyph-view steps behind the rates used."""
    rate: float | None
    """Seconds per glyph-view step, over all the records used."""


def estimate(batch: BatchPlan) -> Estimate:
    """The measured seconds per glyph-view step of each group's profile, times its steps still to run."""
    todo = [g for g in batch.groups() if not g.cached]
    work = sum(glyph_view_steps(g) for g in todo)
    records: dict[str, tuple[float, int]] = {}
    total = 0.0
    for group in todo:
        record = batch.cache.step_record(group.profile) if batch.cache and group.profile is not None else None
        if record is None:
            return Estimate(seconds=None, glyph_view_steps=work, measured_steps=0, rate=None)
        records[json.dumps(group.profile, sort_keys=True)] = record
        total += glyph_view_steps(group) * record[0] / record[1]
    measured = sum(count for _, count in records.values())
    rate = sum(seconds for seconds, _ in records.values()) / measured if measured else None
    return Estimate(seconds=total, glyph_view_steps=work, measured_steps=measured, rate=rate)


def tasks(batch: BatchPlan) -> list[GroupTask]:
    """The groups that need optimising, in manifest order."""
    return [GroupTask(index=i, config=g.config, keys=g.keys, profile=g.profile)
            for i, g in enumerate(batch.groups()) if not g.cached]


_LOADED: dict[tuple, object] = {}
"""This process's loaded model (one at a time): a worker loads it once and keeps it between groups."""


def _load_once(model: str, *, device, dtype, allow_pickle: bool):
    from wai_font.guidance import load_components

    key = (model, str(device), str(dtype), allow_pickle)
    if key not in _LOADED:
        _LOADED.clear()
        _LOADED[key] = load_components(model, device=device, dtype=dtype, allow_pickle=allow_pickle)
    return _LOADED[key]


def run_group(task: GroupTask, plan: BuildPlan | None = None) -> GroupResult:
    """Optimise one group and store each glyph in the cache at once; runs on whichever worker got it.

    ``plan``: the group's checked plan when it is at hand (the local executor); a worker checks again.
    The group continues from its checkpoint in the cache folder when an earlier attempt left one.
    """
    config = task.config
    plan = plan or check_build(config)
    loop = config.optimize
    assert loop is not None, "look_up() sets the loop settings"
    device = resolve_device(config.device)
    cache = GlyphCache(config.cache) if config.cache and task.keys else None
    checkpoint = cache.checkpoint_path(task.keys) if cache and task.keys and config.checkpoint_every else None
    settings = settings_fingerprint(config, loop)
    resume = _resume(checkpoint, plan, settings, loop, device) if checkpoint else None
    guidance = load_guidance(config, device, load=_load_once) if loop.sds_weight != 0 else None

    def save(state) -> None:
        checkpoint.parent.mkdir(parents=True, exist_ok=True)  # type: ignore[union-attr]
        write_checkpoint(checkpoint, plan.input_fingerprint, settings, loop.steps, state)  # type: ignore[arg-type]

    entries, history = optimise_group(config, plan, loop, guidance, device, resume=resume,
                                      on_checkpoint=save if checkpoint else None)
    if cache and task.profile is not None:
        # The first step also warms the kernels up; the later ones are what a long run is made of.
        timed = history[1:] or history
        cache.record_steps(task.profile, sum(h.seconds for h in timed), len(timed) * len(plan.names) * loop.views)
    if cache and task.keys:
        store_group(cache, task.keys, entries, plan.names, config.concept)
        if checkpoint:
            checkpoint.unlink(missing_ok=True)
    return GroupResult(entries=tuple(entries), resumed_from=resume.step if resume else 0)


def _resume(path: Path, plan: BuildPlan, settings: str, loop, device):
    """The loop state of the group's checkpoint at ``path``; None when there is none or it does not fit."""
    if not path.is_file():
        return None
    try:
        checkpoint = read_checkpoint(path, input_fingerprint=plan.input_fingerprint, glyphs=len(plan.names))
        state = resume_state(checkpoint, settings, loop.steps, canvas_outlines(plan, loop, device)[1], device)
    except OutputError as error:
        log.warning("%s; the group starts again", error)
        return None
    log.info("continuing %s from step %d of its checkpoint %s", ", ".join(plan.names), state.step, path)
    return state


def run_batch(batch: BatchPlan, execute: Callable[[Sequence[GroupTask], Mapping[int, BuildPlan]],
                                               Iterator[tuple[int, GroupResult | WaiFontError, float]]],
              *, on_event: Callable[[Event], None] | None = None) -> BatchSummary:
    """Run the batch's missing groups with ``execute`` and write each font as soon as its groups are done.

    ``execute(tasks, plans)`` yields ``(task index, entries or the error, seconds)`` as groups finish,
    in any order (:mod:`wai_font.batch.executors`).
    """
    started = time.perf_counter()
    emit = on_event or (lambda event: None)
    groups = list(batch.groups())
    owner = {id(g): font for font in batch.fonts for g in font.groups}
    for group in groups:
        if group.cached:
            _group_events(group, owner[id(group)], emit)
    for font in batch.fonts:
        _finish_font_if_done(font, emit)
    todo = tasks(batch)
    for index, outcome, seconds in execute(todo, {t.index: groups[t.index].plan for t in todo}):
        group = groups[index]
        group.seconds = seconds
        if isinstance(outcome, WaiFontError):
            group.error = outcome
        else:
            group.entries, group.resumed_from = list(outcome.entries), outcome.resumed_from
        _group_events(group, owner[id(group)], emit)
        _finish_font_if_done(owner[id(group)], emit)
    return _summary(batch, groups, time.perf_counter() - started, emit)


def _group_events(group: GroupPlan, font: FontPlan, emit: Callable[[Event], None]) -> None:
    for name in group.plan.names:
        event: Event = {"event": "job", "font": str(font.entry.font), "concept": group.config.concept,
                        "glyph": name, "cached": group.cached, "status": "failed" if group.error else "ok",
                        "seconds": round(group.seconds, 3)}
        if group.resumed_from:
            event["resumed_from_step"] = group.resumed_from
        if group.error:
            event["error"] = f"{group.where}: {group.error.describe(manifest_key)}"
            event["error_type"] = type(group.error).__name__
        emit(event)


def _finish_font_if_done(font: FontPlan, emit: Callable[[Event], None]) -> None:
    if font.written or font.error or not all(g.error or all(e is not None for e in g.entries) for g in font.groups):
        return
    failed = [g for g in font.groups if g.error]
    if failed:
        font.error = failed[0].error
        emit({"event": "font", "font": str(font.entry.font), "status": "failed", "output": None})
        return
    try:
        contours = {name: list(e.contours) for g in font.groups for name, e in zip(g.plan.names, g.entries) if e}
        prepared = [outlines_to_write(g.config, g.plan, g.config.optimize, {n: contours[n] for n in g.plan.names})
                    for g in font.groups]
        reports = write_font(font, [outlines for outlines, _ in prepared])
        _previews(font, reports, contours, [records for _, records in prepared])
        font.written = font.output
        emit({"event": "font", "font": str(font.entry.font), "status": "ok", "output": str(font.output)})
    except WaiFontError as error:
        font.error = error
        emit({"event": "font", "font": str(font.entry.font), "status": "failed", "output": None,
              "error": f"{font.entry.where}: {error.describe(manifest_key)}"})


def write_font(font: FontPlan, outlines: Sequence[Mapping[str, Sequence[np.ndarray] | VaryingOutline]], *,
               dry_run: bool = False) -> list[WriteReport]:
    """Write every concept into ``font.output``: each on the previous write's output (temporary files).

    ``outlines`` holds, per group, what the writer gets for each glyph (:func:`wai_font.build.outlines_to_write`).

    With ``dry_run`` the intermediate fonts are still written (to a temporary folder, to be read again)
    and the last write is a dry run: what a real write would do, nothing at the output.
    """
    reports = []
    with tempfile.TemporaryDirectory(prefix="wai-font-batch.") as scratch:
        source: FontSource = font.groups[0].plan.font
        for number, group in enumerate(font.groups):
            last = number == len(font.groups) - 1
            suffix = {"ufo": ".ufo", "ttf": ".ttf", "otf": ".otf", "designspace": ".designspace"}[source.format]
            target = font.output if last else Path(scratch) / f"concept{number}{suffix}"
            config = group.config
            reports.append(write_alternates(source, config.concept, outlines[number], target,
                                            family_name=config.family_name, keep_family=config.keep_family,
                                            force=config.force or not last, dry_run=dry_run and last,
                                            morph_axis=config.morph_axis and number == 0))
            if not last:
                source = open_font(target)
    return reports


def _previews(font: FontPlan, reports: Sequence[WriteReport], contours: Mapping[str, Sequence[np.ndarray]],
              records: Sequence[Mapping[str, dict | None]]) -> None:
    """The SVG of every alternate, one proof with every concept's set on, and the font's report."""
    first = font.groups[0].plan
    metrics = first.font.metrics
    for group, written, group_records in zip(font.groups, reports, records):
        for glyph, path in zip(group.plan.glyphs, group.plan.paths.svgs):
            svg = glyph_svg(contours[glyph.name], ascender=metrics.ascender, descender=metrics.descender,
                            advance=glyph.advance, name=written.alternates[glyph.name], record=group_records[glyph.name])
            atomic_write_bytes(path, svg.encode())
    from wai_font.evaluate import score_alternates, score_caption

    # Every concept's alternates measured by the shipped letter classifier, as `build` measures its own.
    written_font = open_font(font.output)
    scores = [score_alternates(written_font, r.alternates, first.font.family) for r in reports]
    features: dict[str, bool | int] = {r.feature_tag: True for r in reports if r.feature_tag} or {"salt": 1}
    texts, unencoded = zip(*(proof_text(g.config.concept, g.plan.glyphs) for g in font.groups))
    pairs = [(name, r.alternates[name]) for r, names in zip(reports, unencoded) for name in names]
    image = proof_image(font.output, " ".join(t for t in texts if t), features,
                        label=" + ".join(g.config.concept for g in font.groups), glyphs=pairs,
                        notes=[score_caption(score) for group in scores for score in group.values() if score])
    save_png(image, first.paths.proof)
    report = {"font": str(font.entry.font), "entry": font.entry.where, "output": str(font.output),
              "concepts": {g.config.concept: _group_report(g, r, s) for g, r, s in zip(font.groups, reports, scores)},
              "warnings": sorted({w for r in reports for w in r.warnings})}
    atomic_write_bytes(first.paths.report, (json.dumps(report, indent=2, default=str) + "\n").encode())


def _group_report(group: GroupPlan, written: WriteReport, scores: Mapping[str, object]) -> dict[str, object]:
    from dataclasses import asdict

    config = asdict(replace(group.config, glyphs=list(group.config.glyphs)))  # type: ignore[arg-type]
    return {"feature_tag": written.feature_tag, "cached": group.cached, "seconds": round(group.seconds, 3),
            "config": config,
            "glyphs": {name: {"alternate": written.alternates[name], "key": key, "acap_final": e.acap_final,
                              "tone_final": e.tone_final, "steps": e.steps, "skipped_steps": e.skipped_steps,
                              "scores": asdict(scores[name]) if scores.get(name) else None}
                       for name, key, e in zip(group.plan.names, group.keys or [None] * len(group.entries),
                                               group.entries) if e}}


def _summary(batch: BatchPlan, groups: Sequence[GroupPlan], seconds: float,
             emit: Callable[[Event], None]) -> BatchSummary:
    jobs = sum(len(g.plan.names) for g in groups)
    cached = sum(len(g.plan.names) for g in groups if g.cached)
    failed = tuple((f"{g.where} ({f.entry.font.name})", g.error.describe(manifest_key))
                   for f in batch.fonts for g in f.groups if g.error)
    failed += tuple((f"{f.entry.where} ({f.entry.font.name})", f.error.describe(manifest_key)) for f in batch.fonts
                    if f.error and not any(g.error for g in f.groups))
    optimised = sum(len(g.plan.names) for g in groups if not g.cached and not g.error)
    written = tuple(f.written for f in batch.fonts if f.written)
    data = {"manifest": str(batch.manifest.path), "jobs": jobs, "cached": cached, "optimised": optimised,
            "failed": [{"where": w, "error": e} for w, e in failed], "seconds": round(seconds, 3),
            "fonts": [{"font": str(f.entry.font), "output": str(f.written) if f.written else None,
                       "status": "ok" if f.written else "failed"} for f in batch.fonts]}
    folder = batch.out or batch.manifest.path.parent
    path = folder / f"{batch.manifest.path.stem}.summary.json"
    try:
        atomic_write_bytes(path, (json.dumps(data, indent=2) + "\n").encode())
    except WaiFontError as error:
        log.warning("the summary could not be written: %s", error)
        path = None  # type: ignore[assignment]
    emit({"event": "summary", **{k: data[k] for k in ("jobs", "cached", "optimised", "seconds")},
          "failed": len(failed), "summary": str(path) if path else None})
    return BatchSummary(jobs=jobs, cached=cached, optimised=optimised, failed=failed, fonts=written, summary=path,
                        seconds=seconds)

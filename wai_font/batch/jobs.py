"""A batch run: plan every job, take what the cache has, optimise the rest, write one font per input.

    manifest -> plan (no torch: fonts, glyphs, outputs, model, a dry run of each font's final write)
             -> keys and cache hits -> group tasks to an executor -> each finished group to the cache
             -> when all of a font's groups are done: the font (every concept), SVGs, proof, report
             -> the run's summary

**Jobs.** The unit people count is a *glyph job*, font × concept × glyph; each is one progress event.
The unit of work is a *group*, font × concept: its glyphs are optimised together, one batched guidance
call per step, exactly as ``wai-font build --glyphs B,e`` does, so a build after a batch finds the same
cache entries (:mod:`wai_font.store.cache`: a glyph's key includes the group it was optimised with).
A group whose glyphs are all cached is not sent anywhere.

**One font, every concept.** A font's concepts are written one after the other, each on the previous
write's output (temporary files, the last one the real output): the writer adds a stylistic set to a
font wai-font wrote, renaming the family once. The same sequence runs as a dry run, with each glyph's
own outline, before anything is optimised, so a font that could not be written fails first.

**Checkpoints.** With a cache folder, a group saves a checkpoint there every ``checkpoint_every`` steps
(:data:`CHECKPOINT_EVERY` unless the manifest says otherwise; 0: never), named after its cache keys. A
worker that takes a group over from a dead one, or a rerun after a crash, continues from it: the loop's
whole state is in it (:mod:`wai_font.store.checkpoint`), so the result is the same bytes. A checkpoint that does
not fit is ignored with a warning and the group starts again; it is removed once the group is cached.

**Failures.** A mistake in the manifest or the fonts stops the run before it starts. A group that fails
while running (a diverged optimisation, a model that cannot load) is reported with its table and key;
its font is not written, every other group and font goes on, and :attr:`BatchSummary.failed` says so.
"""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path


from wai_font.batch.manifest import FontEntry, Manifest, manifest_key
from wai_font.errors import WaiFontError
from wai_font.fontio import atomic_write_bytes, open_font
from wai_font.fontio.naming import default_output_path
from wai_font.fontio.location import parse_location
from wai_font.pipeline.finish import GroupOutcome, finish
from wai_font.pipeline.job import BuildConfig, BuildPlan
from wai_font.pipeline.optimise import (glyph_cache_keys, load_components_once, loop_settings, optimise_stored_group,
                                        resolve_device, resume_if_fits, step_profile)
from wai_font.pipeline.plan import plan_build, plan_font
from wai_font.store.cache import GlyphCache, GlyphEntry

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
    configs = [BuildConfig(
        font=entry.font, concept=concept, glyphs=specs, output=output,
        family_name=family if number == 0 else None,  # type: ignore[arg-type]
        keep_family=bool(options.get("keep_family", False)), preview_dir=options.get("preview_dir"),  # type: ignore[arg-type]
        face=options.get("face"), force=force or bool(options.get("force", False)),  # type: ignore[arg-type]
        cache=cache.folder if cache else None,
        checkpoint_every=options.get("checkpoint_every", CHECKPOINT_EVERY),  # type: ignore[arg-type]
        location=tuple(sorted(parse_location(str(options["location"])).items())) if "location" in options else (),
        **{k: v for k, v in options.items() if k in _BUILD_FIELDS})  # type: ignore[arg-type]
        for number, (concept, specs) in enumerate(entry.concepts)]
    plans = plan_font(configs)
    groups = [GroupPlan(where=f"{entry.where}.concepts.{config.concept}", config=config, plan=plan)
              for config, plan in zip(configs, plans)]
    return FontPlan(entry=entry, output=output, groups=groups)


_BUILD_FIELDS = ("model", "allow_pickle", "seed", "device", "precision", "prompt", "negative_prompt", "vary",
                 "morph_axis")
"""Manifest options that are BuildConfig fields under their own name."""


_LOOP_KEYS = ("steps", "lr", "acap_weight", "tone_weight", "views", "augment_fill", "guidance_scale")
"""Manifest options of the loop and the guidance (:func:`wai_font.pipeline.optimise.loop_settings`)."""


def look_up(batch: BatchPlan) -> None:
    """Give every group its loop settings, its cache keys and what the cache already holds (imports torch)."""
    for font in batch.fonts:
        try:
            loop, sds = loop_settings(**{key: font.entry.options[key] for key in _LOOP_KEYS  # type: ignore[arg-type]
                                         if key in font.entry.options})
        except WaiFontError as error:
            raise _in_entry(batch.manifest, font.entry, error) from None
        for group in font.groups:
            group.config = replace(group.config, optimize=loop, sds=sds)
            device = resolve_device(group.config.device)
            group.keys = glyph_cache_keys(group.config, loop, group.plan, device) if batch.cache else None
            group.profile = step_profile(batch.cache, group.config, group.plan, device) if batch.cache else None
            group.entries = ([batch.cache.get(k) for k in group.keys] if batch.cache and group.keys
                             else [None] * len(group.plan.names))
            group.cached = all(e is not None for e in group.entries)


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


def run_group(task: GroupTask, plan: BuildPlan | None = None) -> GroupResult:
    """Optimise one group and store each glyph in the cache at once; runs on whichever worker got it.

    ``plan``: the group's checked plan when it is at hand (the local executor); a worker checks again.
    The group continues from its checkpoint in the cache folder when an earlier attempt left one, and the
    worker keeps the model loaded for its next group.
    """
    config = task.config
    plan = plan or plan_build(config)
    loop = config.optimize
    assert loop is not None, "look_up() sets the loop settings"
    device = resolve_device(config.device)
    cache = GlyphCache(config.cache) if config.cache and task.keys else None
    checkpoint = cache.checkpoint_path(task.keys) if cache and task.keys and config.checkpoint_every else None
    resume = resume_if_fits(checkpoint, config, plan, loop, device) if checkpoint else None
    optimised = optimise_stored_group(config, plan, loop, device, keys=task.keys, checkpoint=checkpoint, resume=resume,
                                      load=load_components_once, profile=task.profile if cache else None)
    if checkpoint:
        checkpoint.unlink(missing_ok=True)
    return GroupResult(entries=optimised.entries, resumed_from=resume.step if resume else 0)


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
        finish([GroupOutcome(g.config, g.plan, g.entries, cached=g.cached, seconds=g.seconds, keys=g.keys)  # type: ignore[arg-type]
                for g in font.groups], entry=font.entry.where)
        font.written = font.output
        emit({"event": "font", "font": str(font.entry.font), "status": "ok", "output": str(font.output)})
    except WaiFontError as error:
        font.error = error
        emit({"event": "font", "font": str(font.entry.font), "status": "failed", "output": None,
              "error": f"{font.entry.where}: {error.describe(manifest_key)}"})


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

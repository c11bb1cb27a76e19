"""A batch run: plan every job, take what the cache has, optimise the rest, write one font per input.

    manifest -> plan (no torch: fonts, glyphs, outputs, model, a dry run of each font's final write)
             -> keys and cache hits -> group tasks to an executor -> each finished group to the cache
             -> when all of a font's groups are done: the font (every concept), SVGs, proof, report
             -> the run's summary

**Jobs.** The unit people count is a *glyph job*, font × concept × glyph; each is one progress event.
The unit of work is a *group*, font × concept: its glyphs are optimised together, one batched guidance
call per step, exactly as ``wai-font build --glyphs B,e`` does. Each glyph (and candidate) draws from its
own random stream and has a cache key of its own (:mod:`wai_font.store.cache`), so a build after a batch
finds the same entries, and a group sends only the glyphs the cache lacks: adding ``a`` to ``bear =
"B,e"`` optimises ``a`` alone. A group whose glyphs are all cached is not sent anywhere.

**One font, every concept.** A font's concepts are written one after the other, each on the previous
write's output (temporary files, the last one the real output): the writer adds a stylistic set to a
font wai-font wrote, renaming the family once. The same sequence runs as a dry run, with each glyph's
own outline, before anything is optimised, so a font that could not be written fails first.

**Checkpoints.** With a cache folder, a group saves a checkpoint there every ``checkpoint_every`` steps
(:data:`CHECKPOINT_EVERY` unless the manifest says otherwise; 0: never), named after its cache keys. A
worker that takes a group over from a dead one, or a rerun after a crash, continues from it: the loop's
whole state is in it (:mod:`wai_font.store.checkpoint`), so the result is the same bytes. A checkpoint that does
not fit is ignored with a warning and the group starts again; it is removed once the group is cached.

**Reruns, like make.** Each font's report keeps a *stamp*, a digest of everything that decides the
font (the wai-font and library versions, the input font's bytes, every concept's config and cache
keys), and the digest of the font it wrote. A rerun whose stamp for a font equals its report's, with
every output still there and the font still the bytes the report names, leaves that font alone and
says it is up to date; a font whose stamp changed (a glyph, a setting, the input) is written again
over the outputs the batch wrote. An output the batch did not write (no report of this batch names
it, or it was changed since) is refused unless ``--force``, which rewrites every font. A dry run
refuses nothing: it says which fonts are up to date, which would be written and which refused.

**Failures.** A mistake in the manifest or the fonts stops the run before it starts. A group that fails
while running (a diverged optimisation, a model that cannot load) is reported with its table and key;
its font is not written, every other group and font goes on, and :attr:`BatchSummary.failed` says so.
"""

from __future__ import annotations

import hashlib
import json
import logging
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

from wai_font import __version__
from wai_font.batch.manifest import FontEntry, Manifest, manifest_key
from wai_font.errors import OutputError, WaiFontError
from wai_font.fontio import atomic_write_bytes, open_font
from wai_font.fontio.naming import default_output_path
from wai_font.fontio.location import parse_location
from wai_font.pipeline.finish import GroupOutcome, finish
from wai_font.pipeline.job import BuildConfig, BuildPlan
from wai_font.pipeline.optimise import (all_copies, glyph_cache_keys, load_components_once, loop_settings,
                                        optimise_stored_group, resolve_device, resume_if_fits, step_profile)
from wai_font.pipeline.plan import plan_build, plan_font
from wai_font.store.cache import GlyphCache, GlyphEntry, library_versions
from wai_font.store.canonical import canonical_json, path_digest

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
    """The cache keys of the copies to optimise; None when the model cannot be identified yet (nothing is stored)."""
    profile: dict[str, object] | None = None
    """Model identity, device and precision: under which the group's step times are recorded."""
    todo: tuple[tuple[int, int], ...] | None = None
    """The copies to optimise, (glyph index, candidate) each (those the cache lacks); None: every copy."""


@dataclass(frozen=True)
class GroupResult:
    """A finished group, as a worker sends it back."""

    entries: tuple[GlyphEntry, ...]
    """One per copy of the task's ``todo``, in its order."""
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
    """Per copy (:func:`~wai_font.pipeline.optimise.all_copies`), the cached entry (before the run) or the
    optimised one (after); None: not there."""
    hits: tuple[bool, ...] = ()
    """Per copy, whether the cache had it before the run."""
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
    previous: dict | None = None
    """The report an earlier run of a batch wrote for this output, when the output is still what it wrote."""
    refused: OutputError | None = None
    """Why a run would refuse the outputs already there (a dry run says it instead of raising)."""
    stamp: str | None = None
    """Digest of everything that decides the font (:func:`font_stamp`); None while a model is unidentified."""
    up_to_date: bool = False
    """The outputs are there and were written from the same stamp: the run leaves them alone."""

    @property
    def report(self) -> Path:
        return self.groups[0].plan.paths.report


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
    up_to_date: tuple[Path, ...] = ()
    """The fonts left alone: written by an earlier run from the same inputs and settings."""
    up_to_date_jobs: int = 0
    """Glyph jobs of those fonts."""


def plan_batch(manifest: Manifest, *, out: Path | None, cache: GlyphCache | None, force: bool = False,
               dry_run: bool = False) -> BatchPlan:
    """Every check that needs the fonts, without torch: glyphs, outputs, model, the final write's dry run.

    Outputs already there are replaced when an earlier run of a batch wrote them (its report names
    them and their digest); others are refused without ``force``, except in a ``dry_run``, which
    records the refusal in :attr:`FontPlan.refused` instead. Raises the first :class:`WaiFontError`,
    its message prefixed with the manifest entry it concerns.
    """
    fonts = []
    for entry in manifest.fonts:
        try:
            font = _plan_font(entry, out, cache, force)
            if font.refused and not dry_run:
                raise font.refused
            fonts.append(font)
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
        family_name=family,  # type: ignore[arg-type]
        keep_family=bool(options.get("keep_family", False)), preview_dir=options.get("preview_dir"),  # type: ignore[arg-type]
        face=options.get("face"), force=True,  # type: ignore[arg-type]
        cache=cache.folder if cache else None,
        checkpoint_every=options.get("checkpoint_every", CHECKPOINT_EVERY),  # type: ignore[arg-type]
        location=tuple(sorted(parse_location(str(options["location"])).items())) if "location" in options else (),
        **{k: v for k, v in options.items() if k in _BUILD_FIELDS})  # type: ignore[arg-type]
        for concept, specs in entry.concepts]
    plans = plan_font(configs)  # with force: which outputs there may be replaced is decided below
    groups = [GroupPlan(where=f"{entry.where}.concepts.{config.concept}", config=config, plan=plan)
              for config, plan in zip(configs, plans)]
    font_plan = FontPlan(entry=entry, output=output, groups=groups)
    there = [path for plan in plans for path in (plan.paths.font, *plan.paths.svgs, plan.paths.proof,
                                                 plan.paths.report, plan.paths.specimen) if path.exists()]
    if force or options.get("force", False):
        return font_plan  # every output rewritten, up to date or not
    font_plan.previous = previous_report(font_plan.report, output)
    if there and font_plan.previous is None:
        font_plan.refused = OutputError(
            f"Output {there[0]} already exists and is not what a batch wrote there (no batch report {font_plan.report} "
            "names it with its digest); pass --force to replace it, or choose another --out folder",
            path=there[0])
    return font_plan


MAX_REPORT_BYTES = 16 * 1024 * 1024
"""A report larger than this is not one wai-font wrote."""


def previous_report(report: Path, output: Path) -> dict | None:
    """The batch report at ``report`` when it names ``output`` and ``output`` is still the font it wrote."""
    try:
        if report.is_symlink() or not report.is_file() or report.stat().st_size > MAX_REPORT_BYTES:
            return None
        data = json.loads(report.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return None
    if not isinstance(data, dict) or data.get("output") != str(output) or not isinstance(data.get("stamp"), str):
        return None
    return data if data.get("output_digest") == path_digest(output) else None


def font_stamp(font: FontPlan) -> str | None:
    """A digest of everything that decides ``font``'s outputs: the versions, the input's bytes, and every
    concept's config and cache keys (so a new glyph, setting or model gives another stamp).

    Whether outputs may be replaced (``force``) and where the cache lives are left out; None when a
    group has no cache keys yet (its model is not identified).
    """
    if any(group.keys is None for group in font.groups):
        return None
    concepts = [{"config": {k: v for k, v in asdict(group.config).items() if k not in _NOT_STAMPED},
                 "keys": list(group.keys or ())} for group in font.groups]
    value = {"wai_font": __version__, "libraries": library_versions(), "input": path_digest(font.entry.font),
             "concepts": concepts}
    return hashlib.sha256(canonical_json(json.loads(json.dumps(value, default=str)))).hexdigest()


_NOT_STAMPED = ("force", "cache", "checkpoint_every", "resume")
"""BuildConfig fields that do not change what a font's outputs hold."""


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
            copies = all_copies(group.plan, group.config.candidates)
            group.entries = ([batch.cache.get(k) for k in group.keys] if batch.cache and group.keys
                             else [None] * len(copies))
            group.hits = tuple(e is not None for e in group.entries)
            group.cached = all(group.hits)
        font.stamp = font_stamp(font)
        font.up_to_date = bool(font.previous and font.stamp and font.previous.get("stamp") == font.stamp
                               and all(p.exists() for g in font.groups for p in (*g.plan.paths.svgs, g.plan.paths.proof,
                                                                                 g.plan.paths.specimen)))


def glyph_view_steps(group: GroupPlan) -> int:
    """How much UNet work the group still is: copies the cache lacks × views × steps."""
    loop = group.config.optimize
    assert loop is not None, "look_up() sets the loop settings"
    return len(missing(group)) * loop.views * loop.steps


def missing(group: GroupPlan) -> list[int]:
    """The group's copies (indices into :func:`~wai_font.pipeline.optimise.all_copies`) the cache lacks."""
    return [i for i, hit in enumerate(group.hits or [False] * len(group.entries)) if not hit]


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
    todo = to_optimise(batch)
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


def to_optimise(batch: BatchPlan) -> list[GroupPlan]:
    """The groups whose glyphs are not all cached, of fonts that are not up to date."""
    return [g for font in batch.fonts if not font.up_to_date for g in font.groups if not g.cached]


def tasks(batch: BatchPlan) -> list[GroupTask]:
    """The groups that need optimising, in manifest order."""
    todo = {id(g) for g in to_optimise(batch)}
    found = []
    for i, g in enumerate(batch.groups()):
        if id(g) in todo:
            copies, lacking = all_copies(g.plan, g.config.candidates), missing(g)
            found.append(GroupTask(index=i, config=g.config, keys=tuple(g.keys[c] for c in lacking) if g.keys else None,
                                   profile=g.profile, todo=tuple(copies[c] for c in lacking)))
    return found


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
    resume = resume_if_fits(checkpoint, config, plan, loop, device, task.todo) if checkpoint else None
    optimised = optimise_stored_group(config, plan, loop, device, keys=task.keys, checkpoint=checkpoint,
                                      todo=task.todo, resume=resume, load=load_components_once,
                                      profile=task.profile if cache else None)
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
        if group.cached or owner[id(group)].up_to_date:
            _group_events(group, owner[id(group)], emit)
    for font in batch.fonts:
        if font.up_to_date:
            log.info("%s is up to date (written by an earlier run from the same inputs and settings)", font.output)
            emit({"event": "font", "font": str(font.entry.font), "status": "up-to-date", "output": str(font.output)})
        _finish_font_if_done(font, emit)
    todo = tasks(batch)
    for index, outcome, seconds in execute(todo, {t.index: groups[t.index].plan for t in todo}):
        group = groups[index]
        group.seconds = seconds
        if isinstance(outcome, WaiFontError):
            group.error = outcome
        else:
            for copy, entry in zip(missing(group), outcome.entries, strict=True):
                group.entries[copy] = entry
            group.resumed_from = outcome.resumed_from
        _group_events(group, owner[id(group)], emit)
        _finish_font_if_done(owner[id(group)], emit)
    return _summary(batch, groups, time.perf_counter() - started, emit)


def _group_events(group: GroupPlan, font: FontPlan, emit: Callable[[Event], None]) -> None:
    for name, cached in zip(group.plan.names, glyphs_cached(group), strict=True):
        status = "failed" if group.error else "up-to-date" if font.up_to_date else "ok"
        event: Event = {"event": "job", "font": str(font.entry.font), "concept": group.config.concept,
                        "glyph": name, "cached": cached and not font.up_to_date, "status": status,
                        "seconds": round(group.seconds, 3)}
        if group.resumed_from:
            event["resumed_from_step"] = group.resumed_from
        if group.error:
            event["error"] = f"{group.where}: {group.error.describe(manifest_key)}"
            event["error_type"] = type(group.error).__name__
        emit(event)


def glyphs_cached(group: GroupPlan) -> list[bool]:
    """Per glyph of the group, whether the cache had every one of its candidates before the run."""
    copies = all_copies(group.plan, group.config.candidates)
    hits = group.hits or (False,) * len(copies)
    return [all(hit for (g, _), hit in zip(copies, hits) if g == glyph) for glyph in range(len(group.plan.names))]


def _finish_font_if_done(font: FontPlan, emit: Callable[[Event], None]) -> None:
    if font.up_to_date or font.written or font.error or not all(g.error or all(e is not None for e in g.entries) for g in font.groups):
        return
    failed = [g for g in font.groups if g.error]
    if failed:
        font.error = failed[0].error
        emit({"event": "font", "font": str(font.entry.font), "status": "failed", "output": None})
        return
    emit({"event": "writing", "font": str(font.entry.font), "output": str(font.output)})
    try:
        finish([GroupOutcome(g.config, g.plan, g.entries, cached=g.cached, seconds=g.seconds, keys=g.keys)  # type: ignore[arg-type]
                for g in font.groups], entry=font.entry.where, stamp=font.stamp)
        font.written = font.output
        emit({"event": "font", "font": str(font.entry.font), "status": "ok", "output": str(font.output)})
    except WaiFontError as error:
        font.error = error
        emit({"event": "font", "font": str(font.entry.font), "status": "failed", "output": None,
              "error": f"{font.entry.where}: {error.describe(manifest_key)}"})


def _summary(batch: BatchPlan, groups: Sequence[GroupPlan], seconds: float,
             emit: Callable[[Event], None]) -> BatchSummary:
    jobs = sum(len(g.plan.names) for g in groups)
    current = {id(g) for f in batch.fonts if f.up_to_date for g in f.groups}
    cached = sum(sum(glyphs_cached(g)) for g in groups if id(g) not in current)
    up_to_date_jobs = sum(len(g.plan.names) for g in groups if id(g) in current)
    failed = tuple((f"{g.where} ({f.entry.font.name})", g.error.describe(manifest_key))
                   for f in batch.fonts for g in f.groups if g.error)
    failed += tuple((f"{f.entry.where} ({f.entry.font.name})", f.error.describe(manifest_key)) for f in batch.fonts
                    if f.error and not any(g.error for g in f.groups))
    optimised = sum(len(g.plan.names) - sum(glyphs_cached(g)) for g in groups if not g.error and id(g) not in current)
    written = tuple(f.written for f in batch.fonts if f.written)
    kept = tuple(f.output for f in batch.fonts if f.up_to_date)
    data = {"manifest": str(batch.manifest.path), "jobs": jobs, "cached": cached, "optimised": optimised,
            "up_to_date": up_to_date_jobs,
            "failed": [{"where": w, "error": e} for w, e in failed], "seconds": round(seconds, 3),
            "fonts": [{"font": str(f.entry.font), "output": str(f.written or f.output) if f.written or f.up_to_date
                       else None, "status": "ok" if f.written else "up-to-date" if f.up_to_date else "failed"}
                      for f in batch.fonts]}
    folder = batch.out or batch.manifest.path.parent
    path = folder / f"{batch.manifest.path.stem}.summary.json"
    try:
        atomic_write_bytes(path, (json.dumps(data, indent=2) + "\n").encode())
    except WaiFontError as error:
        log.warning("the summary could not be written: %s", error)
        path = None  # type: ignore[assignment]
    emit({"event": "summary", **{k: data[k] for k in ("jobs", "cached", "optimised", "up_to_date", "seconds")},
          "failed": len(failed), "summary": str(path) if path else None})
    return BatchSummary(jobs=jobs, cached=cached, optimised=optimised, failed=failed, fonts=written, summary=path,
                        seconds=seconds, up_to_date=kept, up_to_date_jobs=up_to_date_jobs)

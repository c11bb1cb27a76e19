"""Finish: one font with every concept of it, its SVGs, proof, specimen, scores and report.

    optimised entries (font units) -> candidates ranked -> outlines as the writer takes them
      -> the SVG of every alternate (first: they survive a font that fails to write)
      -> staged (:mod:`wai_font.pipeline.staging`), renamed into place together at the end:
         the font (each concept written on the previous one's output), scores of the written
         alternates, proof (HarfBuzz + FreeType), specimen page, report

``wai-font build`` finishes its one concept here, a batch each font with all its concepts, through
the same :func:`finish`. Scores are measures of what was written (the letter classifier of
:mod:`wai_font.evaluate`), never optimised for.

``candidates`` N: every glyph was optimised N times in the same batch; :func:`ranked_candidates` ranks
the N results by what the letter classifier measures in a trial font (legibility, then style): the best
is the alternate, the others follow it in salt. Every candidate gets its SVG (``Bear.B.bear.2.svg``: edit
it and put it back with ``wai-font add``), and the proof shows each under its salt value and scores.
"""

from __future__ import annotations

import json
import logging
import platform
import tempfile
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from wai_font import __version__
from wai_font.errors import WaiFontError
from wai_font.fontio import (
    CubicGlyph,
    FontSource,
    WriteReport,
    atomic_write_bytes,
    open_font,
    write_alternates,
)
from wai_font.fontio.morph import with_morph
from wai_font.fontio.naming import candidate_glyph_name
from wai_font.fontio.svg import glyph_svg
from wai_font.fontio.types import VaryingOutline
from wai_font.fontio.varying import (
    BASE_MASTERS_KEY,
    SplitPlan,
    apply_split_plan,
    base_masters_record,
    carry_displacement,
)
from wai_font.pipeline.canvas import glyph_frame, glyph_split_plan
from wai_font.pipeline.job import BuildConfig, BuildPlan
from wai_font.pipeline.staging import Staging
from wai_font.proof import (
    candidates_proof_image,
    proof_at_axis_ends,
    proof_image,
    save_png,
    stacked,
    word_proof_image,
    write_specimen,
)
from wai_font.store.cache import GlyphEntry
from wai_font.store.canonical import path_digest

if TYPE_CHECKING:
    import torch
    from PIL import Image

    from wai_font.evaluate import GlyphScore
    from wai_font.optimize import OptimizeConfig, StepReport

log = logging.getLogger(__name__)

Outline = Sequence[np.ndarray] | VaryingOutline
"""What the writer takes for one glyph: closed cubic contours in font units, or one per master."""


@dataclass(frozen=True)
class ConceptWrite:
    """One concept's part of a font's write: its config and the outline of each of its glyphs."""

    config: BuildConfig
    outlines: Mapping[str, Outline]
    """Base glyph name -> the alternate (the best candidate)."""
    more: Mapping[str, Sequence[Outline]] | None = None
    """Base glyph name -> its further candidates, best first (``--candidates``)."""


@dataclass(frozen=True)
class GroupOutcome:
    """An optimised group as finishing takes it: its config, plan and entries, and how it ran."""

    config: BuildConfig
    plan: BuildPlan
    entries: Sequence[GlyphEntry]
    """Glyph-major, ``config.candidates`` per glyph."""
    cached: bool = False
    seconds: float = 0.0
    keys: Sequence[str] | None = None


@dataclass
class BuildRun:
    """What a single ``wai-font build`` knows of its run, for its report."""

    loop: OptimizeConfig
    device: torch.device
    history: Sequence[StepReport]
    timings: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Finished:
    """What :func:`finish` wrote."""

    font: Path
    written: tuple[WriteReport, ...]
    """One per concept, in order."""
    entries: tuple[tuple[GlyphEntry, ...], ...]
    """Per concept, each glyph's chosen entry (the best candidate)."""


def finish(groups: Sequence[GroupOutcome], *, run: BuildRun | None = None, entry: str | None = None,
           stamp: str | None = None) -> Finished:
    """Write the font of ``groups`` (one font, one group per concept) and everything that goes with it.

    ``run``: a single build's loop, device, history and timings, which its report holds; without it the
    report is a batch's font report, which holds each concept's config, cache keys and time instead,
    names the manifest ``entry``, and keeps the batch's ``stamp`` of what decided the font with the
    digest of the font written, so a rerun knows the output is up to date (:mod:`wai_font.batch.jobs`).
    """
    started = time.perf_counter()
    first = groups[0].plan
    ranked = [ranked_candidates(g.config, g.plan, g.config.optimize, g.entries) for g in groups]
    for group, ranks in zip(groups, ranked):
        log.info("writing %s", ", ".join(str(path) for path in group.plan.paths.svgs))
        write_svgs(group.plan, {name: ranks[name][0] for name in group.plan.names})
        write_candidate_svgs(group.plan, ranks)
    writes = [ConceptWrite(g.config, {name: ranks[name][0].outline for name in g.plan.names},
                           {name: [c.outline for c in ranks[name][1:]] for name in g.plan.names}
                           if g.config.candidates > 1 else None) for g, ranks in zip(groups, ranked)]
    chosen = tuple(tuple(ranks[name][0].entry for name in g.plan.names) for g, ranks in zip(groups, ranked))
    paths = first.paths
    # The font, proof, specimen and report appear together or not at all; the SVGs are kept either way.
    staging = Staging([paths.font, paths.proof, paths.specimen, paths.report])
    try:
        font = staging.path(paths.font)
        log.info("writing %s (%s)", paths.font, ", ".join(g.config.concept for g in groups))
        written = write_concepts(first.font, writes, font)
        log.info("scoring the written alternates (letter classifier)")
        scores = score_concepts(font, written, first.font.family)
        log.info("writing %s", paths.proof)
        save_png(with_candidates(proof_of(groups, written, scores, font), groups, written, ranked, font),
                 staging.path(paths.proof))
        log.info("writing %s", paths.specimen)
        write_specimen(font, staging.path(paths.specimen), groups[0].config.concept if len(groups) == 1 else None)
        written = [replace(report, output=str(paths.font)) for report in written]
        if run is not None:
            run.timings["write_s"] = time.perf_counter() - started
            report = build_report(groups[0], run, written[0], chosen[0], scores[0], ranked[0])
        else:
            report = font_report(groups, written, chosen, scores, entry)
            report["stamp"], report["output_digest"] = stamp, path_digest(font)
        log.info("writing %s", paths.report)
        atomic_write_bytes(staging.path(paths.report), (json.dumps(report, indent=2, default=str) + "\n").encode())
        staging.commit()
    except WaiFontError as error:
        staging.discard()
        kept = ", ".join(str(path) for g in groups for path in (*g.plan.paths.svgs, *(p for c in g.plan.paths.candidate_svgs
                                                                                        for p in c)))
        raise error.with_message(f"{error.template.rstrip('.')}; nothing else was written, and the optimised outlines "
                                 f"are kept in {kept} (`wai-font add` puts them into a font)") from error
    except BaseException:
        staging.discard()
        raise
    return Finished(font=paths.font, written=tuple(written), entries=chosen)


def write_concepts(source: FontSource, writes: Sequence[ConceptWrite], output: Path, *,
                   dry_run: bool = False) -> list[WriteReport]:
    """Write every concept into ``output``: each on the previous write's output (temporary files).

    The writer adds a stylistic set to a font wai-font wrote, renaming the family once; the first
    concept's family options and morph axis apply. With ``dry_run`` the intermediate fonts are still
    written (to a temporary folder, to be read again) and the last write is a dry run: what a real write
    would do, nothing at the output.
    """
    reports = []
    with tempfile.TemporaryDirectory(prefix="wai-font-concepts.") as scratch:
        for number, write in enumerate(writes):
            last = number == len(writes) - 1
            suffix = ({"ufo": ".ufo", "ttf": ".ttf", "otf": ".otf", "designspace": ".designspace"}.get(source.format)
                      or Path(source.path).suffix.lower())  # a Glyphs source: .glyphs or .glyphspackage
            target = output if last else Path(scratch) / f"concept{number}{suffix}"
            config = write.config
            reports.append(write_alternates(source, config.concept, write.outlines, target,
                                            family_name=config.family_name, keep_family=config.keep_family,
                                            force=config.force or not last, dry_run=dry_run and last,
                                            morph_axis=config.morph_axis and number == 0, more=write.more))
            if not last:
                source = open_font(target)
    return reports


@dataclass(frozen=True)
class Candidate:
    """One optimised outline of a glyph (``--candidates``), as the font gets it, and how it scored."""

    index: int
    """Its place among the glyph's copies in the batch (0-based)."""
    entry: GlyphEntry
    outline: Outline
    """What the writer receives (:func:`outlines_to_write`)."""
    record: dict | None
    """What its SVG records."""
    score: GlyphScore | None = None
    """Its scores as a written glyph, by which it was ranked; None for a single candidate or a glyph
    outside A-Z a-z (those keep their batch order)."""


def ranked_candidates(config: BuildConfig, plan: BuildPlan, loop: OptimizeConfig | None,
                      entries: Sequence[GlyphEntry]) -> dict[str, list[Candidate]]:
    """Each glyph's candidates, best first: by legibility, then style (``style_4way``), ties in batch order.

    ``entries`` are glyph-major, ``config.candidates`` per glyph (what
    :func:`wai_font.pipeline.optimise.optimise_group` returns). The candidates are scored as glyphs of a
    trial font, written in batch order to a scratch folder: what the classifier sees is then exactly
    what ``wai-font evaluate`` sees in the real output (the writer's rounding, quadratics and overlap
    removal move a score by a few thousandths, enough to swap two close candidates).
    """
    copies = config.candidates
    written = [outlines_to_write(config, plan, loop, {name: list(entries[g * copies + k].contours)
                                                      for g, name in enumerate(plan.names)}) for k in range(copies)]
    ranked = {name: [Candidate(k, entries[g * copies + k], written[k][0][name], written[k][1][name])
                     for k in range(copies)] for g, name in enumerate(plan.names)}
    if copies == 1:
        return ranked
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


def outlines_to_write(config: BuildConfig, plan: BuildPlan, loop: OptimizeConfig | None,
                      contours: Mapping[str, Sequence[np.ndarray]],
                      ) -> tuple[dict[str, Outline], dict[str, dict | None]]:
    """The optimised outlines as the font gets them, and what each one's SVG records.

    Static: simplified within ``config.simplify_em``, no record. Variable (or ``morph_axis``): the
    outline at every master (:func:`varying_alternates`), and the split plan and location in the SVG,
    so ``wai-font add`` can make it vary again. ``loop`` frames the canvas; None: the paper's.
    """
    from wai_font.geometry import simplify_outline

    if plan.masters is not None:
        from wai_font.optimize import OptimizeConfig

        varying = varying_alternates(plan, (loop or OptimizeConfig()).canvas_size, contours, config.morph_axis)
        record = {"location": [list(axis) for axis in plan.location]}
        # A source's masters (UFO, designspace) go into the record too: the font fontmake compiles from
        # them draws the base with other points, and the SVG varies there through these (from_svg_record).
        bases = dict(zip(plan.names, plan.masters))
        records: dict[str, dict | None] = {}
        for name, (_, split) in varying.items():
            records[name] = {"split_plan": split, **record}
            if plan.font.ttfont is None and len(bases[name].masters) > 1:
                records[name][BASE_MASTERS_KEY] = base_masters_record(bases[name])
                records[name]["ascender"] = plan.font.metrics.ascender  # the SVG's frame, whichever master reads it
        return {name: outline for name, (outline, _) in varying.items()}, records
    tolerance = config.simplify_em * plan.font.metrics.units_per_em
    return ({name: simplify_outline(outline, tolerance) for name, outline in contours.items()},
            dict.fromkeys(contours))


def varying_alternates(plan: BuildPlan, canvas_size: int, contours_font: Mapping[str, Sequence[np.ndarray]],
                       morph_axis: bool = False) -> dict[str, tuple[VaryingOutline, SplitPlan]]:
    """Each optimised outline at every master (:func:`~wai_font.fontio.varying.carry_displacement`), with
    the split plan that relates it to the base; the plan must have the masters (a variable font)."""
    varying = {}
    for glyph, masters in zip(plan.glyphs, plan.masters):
        split = glyph_split_plan(glyph, glyph_frame(glyph, plan.font.metrics, canvas_size))
        carried = carry_displacement(masters, glyph.contours, contours_font[glyph.name], split, glyph.name)
        if morph_axis:  # the letter the optimiser started from, at every master: the axis's other end
            carried = with_morph(carried, [apply_split_plan(m.contours, split) for m in masters.masters])
        varying[glyph.name] = (carried, split)
    return varying


def write_svgs(plan: BuildPlan, best: Mapping[str, Candidate]) -> None:
    """The editable SVG of each glyph's alternate (its optimised points, and the record that makes it vary)."""
    metrics = plan.font.metrics
    for folder in {plan.paths.font.parent, plan.paths.proof.parent}:
        folder.mkdir(parents=True, exist_ok=True)
    for glyph, path in zip(plan.glyphs, plan.paths.svgs):
        svg = glyph_svg(list(best[glyph.name].entry.contours), ascender=metrics.ascender,
                        descender=metrics.descender, advance=glyph.advance, name=plan.alternates[glyph.name],
                        record=best[glyph.name].record)
        atomic_write_bytes(path, svg.encode())


def write_candidate_svgs(plan: BuildPlan, ranked: Mapping[str, Sequence[Candidate]]) -> None:
    """The editable SVG of each further candidate (rank 2 on, as salt orders them), named after its glyph."""
    metrics = plan.font.metrics
    for glyph, paths in zip(plan.glyphs, plan.paths.candidate_svgs):
        if paths:
            log.info("writing %s", ", ".join(str(path) for path in paths))
        for rank, (candidate, path) in enumerate(zip(ranked[glyph.name][1:], paths, strict=True), start=2):
            svg = glyph_svg(list(candidate.entry.contours), ascender=metrics.ascender, descender=metrics.descender,
                            advance=glyph.advance, name=candidate_glyph_name(plan.alternates[glyph.name], rank),
                            record=candidate.record)
            atomic_write_bytes(path, svg.encode())


def score_concepts(output: Path, written: Sequence[WriteReport], family: str) -> list[dict[str, GlyphScore | None]]:
    """Legibility and style of each concept's written alternates, by base glyph (None outside A-Z a-z)."""
    from wai_font.evaluate import score_alternates

    font = open_font(output)
    return [score_alternates(font, report.alternates, family) for report in written]


def proof_of(groups: Sequence[GroupOutcome], written: Sequence[WriteReport],
             scores: Sequence[Mapping[str, GlyphScore | None]], output: Path):
    """The proof sheet: every concept's word with its set on, captioned with the scores (``--word``: the
    word as typed, each letter replaced alone, and all); a variable font's at its default and at every
    axis end, MRPH 0 included."""
    from wai_font.evaluate import score_caption

    if len(groups) == 1 and groups[0].config.word:
        return proof_at_axis_ends(output, lambda variations: word_proof_image(
            output, groups[0].config.word, written[0].alternates, variations=variations), size_px=120)
    features: dict[str, bool | int] = {r.feature_tag: True for r in written if r.feature_tag} or {"salt": 1}
    texts, unencoded = zip(*(proof_text(g.config.concept, g.plan.glyphs) for g in groups))
    pairs = [(name, r.alternates[name]) for r, names in zip(written, unencoded) for name in names]
    return proof_at_axis_ends(output, lambda variations: proof_image(
        output, " ".join(t for t in texts if t), features, variations=variations,
        label=" + ".join(g.config.concept for g in groups), glyphs=pairs,
        notes=[score_caption(score) for group in scores for score in group.values() if score]))


def with_candidates(proof: Image.Image, groups: Sequence[GroupOutcome], written: Sequence[WriteReport],
                    ranked: Sequence[Mapping[str, Sequence[Candidate]]], output: Path) -> Image.Image:
    """The proof with, under it, each glyph of ``--candidates`` once per candidate, as its salt value gives
    it, captioned with its glyph and scores (best first); the proof alone without candidates."""
    parts = [proof]
    for group, report, ranks in zip(groups, written, ranked):
        if group.config.candidates == 1:
            continue
        for glyph in group.plan.glyphs:
            if glyph.unicode is None:
                continue  # no character reaches it; salt cannot show it
            rows = [({"salt": salt}, f"salt {salt}  {name}: {candidate_scores(candidate)}") for (name, salt), candidate
                    in zip(candidate_salts(report, glyph.name), ranks[glyph.name], strict=True) if salt]
            if rows:
                parts.append(candidates_proof_image(output, chr(glyph.unicode), rows))
    return stacked(parts) if len(parts) > 1 else proof


def candidate_salts(written: WriteReport, name: str) -> list[tuple[str, int | None]]:
    """Each candidate glyph of base ``name``, best first, with the salt value that reaches it (None: none)."""
    return [(written.alternates[name], written.salt_index.get(name)), *written.candidates.get(name, {}).items()]


def candidate_scores(candidate: Candidate) -> str:
    """``legibility 0.97, 4-way 0.99, style 0.62`` of a candidate; ``not scored`` outside A-Z a-z."""
    score = candidate.score
    if score is None:
        return "not scored"
    return f"legibility {score.legibility:.2f}, 4-way {score.legibility_4way:.2f}, style {score.style_4way:.2f}"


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


def score_fields(score: GlyphScore | None) -> dict | None:
    """The report's scores of one alternate (the JSON of `wai-font evaluate`, less the names)."""
    if score is None:
        return None
    return {"top1": score.top1, "legibility": score.legibility, "legibility_4way": score.legibility_4way,
            "style_4way": score.style_4way}


def candidate_report(written: WriteReport, name: str, ranked: Sequence[Candidate]) -> list[dict]:
    """The report's line per candidate of ``name``, best first: its glyph, salt value, place in the batch
    and the scores it was ranked by (those of the written glyph, as ``wai-font evaluate`` gives them)."""
    glyphs = candidate_salts(written, name)
    return [{"alternate": glyph, "salt": salt, "batch_index": candidate.index, "acap_final": candidate.entry.acap_final,
             "tone_final": candidate.entry.tone_final, "scores": score_fields(candidate.score)}
            for (glyph, salt), candidate in zip(glyphs, ranked, strict=True)]


def build_report(group: GroupOutcome, run: BuildRun, written: WriteReport, entries: Sequence[GlyphEntry],
                 scores: Mapping[str, GlyphScore | None], ranked: Mapping[str, Sequence[Candidate]]) -> dict:
    """The report of one ``wai-font build``: inputs, the whole config, outputs, per-glyph losses and scores,
    the loop's diagnostics, timings and library versions (``--config`` builds again from it)."""
    from importlib.metadata import version

    import torch

    from wai_font.guidance import SDSConfig
    from wai_font.optimize import diagnostics_series

    config, plan, history = group.config, group.plan, run.history
    timings = run.timings
    config = portable_paths(config, plan)
    return {
        "wai_font": __version__,
        "inputs": {"font": str(config.font), "face": config.face, "concept": config.concept,
                   "glyphs": list(plan.names), "model": config.model, "seed": config.seed, "device": str(run.device)},
        "config": asdict(replace(config, optimize=run.loop, sds=config.sds or SDSConfig())),
        "output": {"font": written.output, "specimen": str(plan.paths.specimen), "feature_tag": written.feature_tag,
                   "alternates": written.alternates,
                   "salt_index": written.salt_index, "warnings": list(written.warnings)},
        "glyphs": {name: {"alternate": written.alternates[name], "acap_final": entry.acap_final,
                          "tone_final": entry.tone_final, "scores": score_fields(scores[name]),
                          **({"candidates": candidate_report(written, name, ranked[name])}
                             if config.candidates > 1 else {})}
                   for name, entry in zip(plan.names, entries)},
        "diagnostics": diagnostics_series(history),
        "skipped_steps": entries[0].skipped_steps,
        "steps": len(history),
        "cached": group.cached,
        "timings": {**timings, "step_mean_s": (sum(h.seconds for h in history) / len(history)) if history else None},
        "versions": {"python": platform.python_version(), "torch": torch.__version__,
                     **{pkg: version(pkg) for pkg in ("diffusers", "transformers", "fonttools")}},
    }


def portable_paths(config: BuildConfig, plan: BuildPlan) -> BuildConfig:
    """``config`` with the font and a local model folder as absolute paths, so a report that holds it
    builds again from any working directory (``wai-font build --config``)."""
    model = str(plan.model.folder.absolute()) if plan.model and plan.model.folder else config.model
    return replace(config, font=Path(config.font).absolute(), model=model)


def font_report(groups: Sequence[GroupOutcome], written: Sequence[WriteReport],
                entries: Sequence[Sequence[GlyphEntry]], scores: Sequence[Mapping[str, GlyphScore | None]],
                entry: str | None) -> dict:
    """The report of a batch's font: per concept its set, config, cache keys, losses and scores."""
    first = groups[0]
    return {"font": str(first.config.font), "entry": entry, "output": str(written[-1].output),
            "concepts": {g.config.concept: concept_report(g, r, e, s)
                         for g, r, e, s in zip(groups, written, entries, scores)},
            "warnings": sorted({w for r in written for w in r.warnings})}


def concept_report(group: GroupOutcome, written: WriteReport, entries: Sequence[GlyphEntry],
                   scores: Mapping[str, GlyphScore | None]) -> dict[str, object]:
    config = asdict(replace(portable_paths(group.config, group.plan), glyphs=list(group.config.glyphs)))  # type: ignore[arg-type]
    return {"feature_tag": written.feature_tag, "cached": group.cached, "seconds": round(group.seconds, 3),
            "config": config,
            "glyphs": {name: {"alternate": written.alternates[name], "key": key, "acap_final": e.acap_final,
                              "tone_final": e.tone_final, "steps": e.steps, "skipped_steps": e.skipped_steps,
                              "scores": asdict(scores[name]) if scores.get(name) else None}
                       for name, key, e in zip(group.plan.names, group.keys or [None] * len(entries), entries)}}

"""Plan: every check a job can fail, in a second and without torch, before any work.

:func:`plan_build` opens the font, resolves the glyphs, reads a variable font's masters, checks every
output path, the model source (:mod:`wai_font.model_source`) and the checkpoint to resume
(:mod:`wai_font.store.checkpoint`), and writes the font once as a dry run with each base glyph's own
outline as its alternate, so everything that can fail at write time (the output compiles, the names
fit, the feature is reachable) fails now and not after an hour of optimisation.

:func:`plan_font` does the same for a font that gets several concepts (a batch entry): one plan per
concept, then a dry run of the whole chain of writes :func:`wai_font.pipeline.finish.write_concepts`
will make.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path

from wai_font.errors import ConfigError, OutputError
from wai_font.fontio import (FontSource, check_output_kind, check_output_path, inspect_font, open_font, read_glyph,
                             resolve_glyph)
from wai_font.fontio.morph import check_morphable, with_morph
from wai_font.fontio.naming import (alternate_glyph_name, candidate_glyph_name, check_family_options, concept_suffix,
                                    default_output_path)
from wai_font.fontio.varying import interpolate_masters
from wai_font.model_source import check_model_source
from wai_font.pipeline.finish import ConceptWrite, outlines_to_write, write_concepts
from wai_font.pipeline.job import BuildConfig, BuildPlan, OutputPaths
from wai_font.store.checkpoint import CHECKPOINT_SUFFIX, content_fingerprint, read_checkpoint


def plan_build(config: BuildConfig) -> BuildPlan:
    """Every check that can fail, in a second and without torch: font, glyphs, outputs, model, checkpoint.

    The writer runs once as a dry run with each base glyph's own outline in place of its alternate, so
    whatever would make the final write fail (the output cannot be compiled, a name does not fit, the
    feature cannot be reached, the output path or kind) fails here. Missing output folders are created;
    those created are removed again when a check fails.
    """
    check_family_options(config.family_name, config.keep_family)
    font = open_font(config.font, config.face, config.include_root)
    names = tuple(dict.fromkeys(resolve_glyph(font, spec) for spec in config.glyphs))
    paths = output_paths(font, config, names)
    glyphs = tuple(read_glyph(font, name) for name in names)
    location, masters = (), None
    if config.morph_axis:
        check_morphable(font)
    if config.candidates > 1 and font.format in ("ufo", "designspace", "glyphs", "glyphspackage"):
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
    # How many copies it must hold depends on what the cache has; the optimiser's stage checks that.
    checkpoint = (read_checkpoint(paths.checkpoint, input_fingerprint=fingerprint, glyphs=None)
                  if config.resume else None)
    with created_folders(paths.font.parent, paths.proof.parent):
        outlines = ({n: with_morph(m, [k.contours for k in m.masters]) if config.morph_axis else m
                     for n, m in zip(names, masters)} if masters else {g.name: g.contours for g in glyphs})
        more = {name: [outline] * (config.candidates - 1) for name, outline in outlines.items()}
        trial = write_concepts(font, [ConceptWrite(config, outlines, more)], paths.font, dry_run=True)[0]
    return BuildPlan(font=font, names=names, glyphs=glyphs, paths=paths, alternates=dict(trial.alternates),
                     model=model, input_fingerprint=fingerprint, checkpoint=checkpoint, masters=masters,
                     location=location)


def plan_font(configs: Sequence[BuildConfig]) -> list[BuildPlan]:
    """The plan of each concept of one font, then a dry run of writing them all into its one output.

    ``configs`` share the font and the output; the first one's family options rename the family.
    """
    font = open_font(configs[0].font, configs[0].face, configs[0].include_root)
    info = inspect_font(font)
    new = [c.concept for c in configs if c.concept not in {concept.concept for concept in info.concepts}]
    if len(new) > len(info.free_stylistic_sets):
        raise ConfigError(f"{len(new)} new concepts for {font.path.name}, which has {len(info.free_stylistic_sets)} "
                          "free stylistic sets (one per concept); give it fewer concepts, or split them over "
                          "copies of the font with another family", path=font.path)
    plans = [plan_build(config) for config in configs]
    # The bases themselves stand in for their alternates, varying as they do in a variable font.
    trial = [ConceptWrite(config, dict(zip(plan.names, plan.masters)) if plan.masters is not None else
                          outlines_to_write(config, plan, None, {glyph.name: glyph.contours for glyph in plan.glyphs})[0])
             for config, plan in zip(configs, plans)]
    write_concepts(plans[0].font, trial, plans[0].paths.font, dry_run=True)
    return plans


def output_paths(font: FontSource, config: BuildConfig, names: tuple[str, ...]) -> OutputPaths:
    """Where everything goes, checked now: output kind, clashes with the input, existing files."""
    if not names:
        raise ConfigError("--glyphs is empty: name at least one character or glyph, e.g. --glyphs B")
    out = Path(config.output) if config.output else default_output_path(font, config.concept, config.family_name)
    previews = Path(config.preview_dir) if config.preview_dir else out.parent
    suffix = concept_suffix(config.concept)
    alternates = [alternate_glyph_name(n, suffix) for n in names]
    paths = OutputPaths(font=out, svgs=tuple(previews / f"{out.stem}.{a}.svg" for a in alternates),
                        proof=previews / f"{out.stem}.proof.png", report=previews / f"{out.stem}.report.json",
                        specimen=previews / f"{out.stem}.specimen.html",
                        checkpoint=out.with_name(out.name + CHECKPOINT_SUFFIX),
                        candidate_svgs=tuple(tuple(previews / f"{out.stem}.{candidate_glyph_name(a, rank)}.svg"
                                                   for rank in range(2, config.candidates + 1))
                                             for a in alternates) if config.candidates > 1 else ())
    check_output_kind(font, out)
    for path in (paths.font, *paths.svgs, *(p for c in paths.candidate_svgs for p in c), paths.proof, paths.report,
                 paths.specimen):
        check_output_path(font.path, path, config.force, parent_may_be_missing=True)
    return paths


@contextmanager
def created_folders(*folders: Path) -> Iterator[None]:
    """Create the missing ``folders`` for the block; remove those it created (if still empty) when it fails."""
    created: list[Path] = []
    try:
        for folder in dict.fromkeys(Path(f) for f in folders):
            missing = [p for p in (folder, *folder.parents) if not p.exists()]
            try:
                folder.mkdir(parents=True, exist_ok=True)
            except OSError as error:
                blocker = next((p for p in (folder, *folder.parents) if p.exists() and not p.is_dir()), None)
                why = f"{blocker} is a file, not a folder" if blocker else error.strerror
                raise OutputError(f"Cannot create the output folder {folder}: {why}; choose another folder.") from None
            created += missing
        yield
    except BaseException:
        for folder in created:  # deepest first, as listed
            if folder.is_dir() and not any(folder.iterdir()):
                folder.rmdir()
        raise

"""``wai-font add``: put an outline from an SVG file into a new font as a named alternate.

This is the designer's loop around the optimiser: export an alternate, touch it up in an SVG editor,
and put it back. The SVG uses the glyph frame of :mod:`wai_font.fontio.svg` (font units, y down from
the hhea ascender). Several ``--glyph``/``--outline`` pairs may be given; they pair up in order and all
land in one stylistic set named after the concept. The outline is cleaned as a build's is
(:func:`wai_font.geometry.clean_outline`: collapsed segments dropped, straight runs merged into
lines, on-curve points added at extrema).

In a variable font (or designspace) the alternate varies like its base when the SVG still has the points
``wai-font build`` wrote (its metadata keeps the split plan: :mod:`wai_font.fontio.varying`), or when
``--outline-master`` gives a drawing per location; any other outline stays static, with a warning. An SVG
built on a designspace also varies in the variable font fontmake compiled from it (its record keeps the
masters the build read).

A UFO or designspace whose project builds with no feature writers (``fontmake --feature-writer None`` in
its build script; ``--features-file`` to ask anyway) also gets ``OUTPUT_STEM.alternates.fea`` beside the
output, and ``add`` prints the ``include`` line and the masters that need it
(:mod:`wai_font.fontio.ufo.builds`).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import click

from wai_font.errors import ConfigError, OutlineFileError

if TYPE_CHECKING:
    from wai_font.fontio.types import FontSource, WriteReport


@click.command()
@click.argument("font", type=click.Path(path_type=Path))
@click.option("--glyph", "glyphs", multiple=True, required=True, help="Base glyph: a character (B), a glyph name or U+0042. Repeatable.")
@click.option("--concept", required=True, help="What the alternate depicts; names the stylistic set (bear).")
@click.option("--outline", "outlines", multiple=True, required=True, type=click.Path(path_type=Path), help="SVG outline for the matching --glyph. Repeatable.")
@click.option("-o", "--output", type=click.Path(path_type=Path), default=None, help="Output font (default: FamilyConcept-Style.ext beside FONT).")
@click.option("--family", "family_name", default=None, help="Family name of the output (default: family + concept; kept on a font wai-font wrote).")
@click.option("--keep-family", is_flag=True, help="Leave every name record and CFF name as in FONT: only glyphs and features are added (release builds).")
@click.option("--force", is_flag=True, help="Replace an existing output.")
@click.option("--face", type=click.IntRange(min=0), default=None, help="Which font of a .ttc/.otc collection (0-based); the output is that one font.")
@click.option("--simplify", "simplify_em", type=click.FloatRange(min=0), default=0.0, show_default=True,
              help="Join runs of curve segments within this many em (0: keep the SVG's points).")
@click.option("--outline-master", "outline_masters", multiple=True, metavar="AXIS=VALUE[,...]=SVG",
              help="The alternate drawn at another location of a variable font, e.g. wght=900=B.bear.black.svg; "
                   "point-compatible with --outline. Repeatable; with one --glyph.")
@click.option("--include-root", type=click.Path(path_type=Path, file_okay=False), default=None,
              help="UFO/designspace: the folder feature-file include()s may reach into [the nearest folder above "
                   "the source holding .git, else the source's folder].")
@click.option("--strict", is_flag=True, help="Refuse an input font that OTS (the sanitizer browsers run) rejects, instead of warning.")
@click.option("--specimen", is_flag=True, help="Also write OUTPUT_STEM.specimen.html beside the output: the alternates in a browser page.")
@click.option("--features-file", is_flag=True,
              help="UFO/designspace: also write the alternates' ssNN and salt as OUTPUT_STEM.alternates.fea to include, "
                   "for builds that run no feature writers (fontmake --feature-writer None) [written anyway when the "
                   "project's build script says so].")
def add(
    font: Path,
    glyphs: tuple[str, ...],
    concept: str,
    outlines: tuple[Path, ...],
    output: Path | None,
    family_name: str | None,
    keep_family: bool,
    force: bool,
    face: int | None,
    simplify_em: float,
    outline_masters: tuple[str, ...],
    strict: bool,
    specimen: bool,
    include_root: Path | None,
    features_file: bool,
) -> None:
    """Add the outline(s) to FONT as alternates reached by a new ssNN and salt."""
    from wai_font.fontio import (
        check_output_path,
        default_output_path,
        open_font,
        read_glyph,
        resolve_glyph,
        write_alternates,
    )
    from wai_font.fontio.binary.sanitize import check_input_with_ots
    from wai_font.fontio.naming import check_family_options
    from wai_font.fontio.svg import read_glyph_svg, read_svg_record, svg_ascender
    from wai_font.fontio.varying import from_master_drawings, from_svg_record
    from wai_font.geometry import clean_outline, simplify_outline

    check_family_options(family_name, keep_family)
    if len(glyphs) != len(outlines):
        raise ConfigError(
            f"Got {len(glyphs)} --glyph and {len(outlines)} --outline options; give one --outline per --glyph, in order."
        )
    if outline_masters and len(glyphs) != 1:
        raise ConfigError("--outline-master gives drawings of one alternate: use it with exactly one --glyph.")
    source = open_font(font, face, include_root)
    if outline_masters and not source.is_variable:
        raise ConfigError(f"--outline-master needs a variable font or designspace; {source.path.name} is static.")
    alternates = {}
    for spec, outline in zip(glyphs, outlines):
        base = resolve_glyph(source, spec)
        if base in alternates:
            raise ConfigError(f"Glyph {base!r} is given twice; pass each --glyph once.")
        read_glyph(source, base)  # refuses a base with no outline (space) before anything is written
        record = read_svg_record(outline)
        drawn = read_glyph_svg(outline, svg_ascender(record, source.metrics.ascender))
        if source.is_variable:
            from wai_font.fontio import read_glyph_masters

            base_masters = read_glyph_masters(source, base)
            drawings = [(_master_location(source, where), read_glyph_svg(Path(path), source.metrics.ascender), path)
                        for where, path in (_master_option(text) for text in outline_masters)]
            varying = (from_master_drawings(base_masters, drawn, drawings, base) if drawings else
                       from_svg_record(base_masters, drawn, record, base,
                                       source.metrics.units_per_em))
            if varying is not None:  # compatible across masters as drawn: no clean-up, which is per drawing
                alternates[base] = varying
                continue
        # An editor's SVG may lack points at extrema or carry zero-length segments, as the optimiser's may.
        cleaned = clean_outline(drawn)
        alternates[base] = simplify_outline(cleaned, simplify_em * source.metrics.units_per_em)
        if not alternates[base]:
            raise OutlineFileError(f"The outline file {outline} fills no visible ink (every contour is under half a "
                                   "font unit wide); draw the glyph in font units, as `wai-font build` exports it.")
    # Last of the checks, so an input refused for its glyphs gets only that one line.
    if (ots_warning := check_input_with_ots(source, strict=strict)) is not None:
        click.echo(f"warning: {ots_warning}", err=True)
    output = output or default_output_path(source, concept, family_name)
    if features_file and Path(output).suffix.lower() not in SOURCE_OUTPUTS:
        raise ConfigError(f"--features-file writes a feature file beside a .ufo or .designspace output; {output} is a "
                          "compiled font, whose features are in it already.")
    specimen_path = Path(output).with_name(f"{Path(output).stem}.specimen.html")
    if specimen:
        check_output_path(source.path, specimen_path, force)
    report = write_alternates(source, concept, alternates, output, family_name=family_name, keep_family=keep_family,
                              force=force)
    for message in report.warnings:
        click.echo(f"warning: {message}", err=True)
    click.echo(f"wrote {report.output}")
    if Path(report.output).suffix.lower() in (*SOURCE_OUTPUTS, *GLYPHS_OUTPUTS):
        # A source's inspection reads back the record the writer just wrote (no shaper runs on a source), so
        # the report says it without reading every master again.
        for base, name in report.alternates.items():
            reach = f"{report.feature_tag} {concept!r}" if report.feature_tag else "salt only"
            salt = f"salt {report.salt_index[base]}" if base in report.salt_index else "no salt"
            click.echo(f"  {base} -> {name}  ({reach}, {salt})")
        if Path(report.output).suffix.lower() in SOURCE_OUTPUTS:
            _echo_features_file(source, Path(report.output), features_file)
    else:
        _echo_reached(source, report, concept)
    if specimen:
        from wai_font.proof import write_specimen

        click.echo(f"wrote {write_specimen(Path(report.output), specimen_path, concept)}")


SOURCE_OUTPUTS = (".ufo", ".designspace")
"""Outputs that are UFO sources: what inspecting them reads is the writer's own record."""
GLYPHS_OUTPUTS = (".glyphs", ".glyphspackage")
"""Glyphs sources: the same, and their features are entries of the file (no feature file to include)."""


def _echo_features_file(source: FontSource, output: Path, asked: bool) -> None:
    """For a project whose build runs no feature writers (or ``--features-file``): write the alternates'
    features as a file to include, and say where the ``include`` goes."""
    from wai_font.fontio.ufo.builds import (
        without_writers_note,
        write_alternates_features,
    )

    note = without_writers_note(source.path, source.include_root) if source.include_root is not None else None
    if note is None and not asked:
        return
    if note is not None:
        click.echo(f"note: {note}", err=True)
    if output.suffix.lower() == ".designspace":
        from wai_font.fontio.designspace.reader import document_master_paths

        default, masters = document_master_paths(output)
    else:
        default, masters = output, (output,)
    written = write_alternates_features(output, default, masters)
    click.echo(f"wrote {written.path}")
    click.echo(f"  for builds without feature writers, add `{written.include}` to the features.fea of "
               f"{', '.join(written.masters)}")


def _echo_reached(source: FontSource, report: WriteReport, concept: str) -> None:
    """How each alternate of a written binary font is reached, as inspecting the written file finds it."""
    from wai_font.fontio import inspect_font, open_font

    # What HarfBuzz does with the written file, not what the writer meant: a shaper may never reach it.
    written = open_font(report.output)
    reached = inspect_font(written).alternates
    # A UFO compiled to a binary carries production names (uni0042.bear): find its base by character too.
    characters = {name: code for code, name in source.character_map().items()}
    written_characters = written.character_map()
    for base, name in report.alternates.items():
        written_base = written_characters.get(characters.get(base, -1), base)
        found = next((alt for alt in reached if alt.name == name), None) or next(
            (alt for alt in reached if alt.base == written_base and alt.concept == concept), None)
        if found is None and name not in written.glyph_names:
            click.echo(f"  {base} -> {name}  (the font stores no glyph names: reach it by glyph id)")
            continue
        salt = f"salt {found.salt_index}" if found and found.salt_index else "no salt"
        if found and found.feature_tag:
            reach = f"{found.feature_tag} {concept!r}"
        else:
            reach = "salt only" if found and found.salt_index else "not reached by any feature"
        click.echo(f"  {base} -> {name}  ({reach}, {salt})")


def _master_location(source, where: str):
    """The normalised location of ``--outline-master``'s ``AXIS=VALUE``; for a designspace, the master's at
    that user location exactly (the axes' map applied as the document does).

    Raises:
        ConfigError: a designspace has no master there (the message lists the masters' user locations).
    """
    from wai_font.fontio import normalize_location, parse_location

    user = parse_location(where)
    location = normalize_location(source, user)
    if source.designspace is None:
        return location
    from wai_font.fontio.designspace.masters import master_at, shown_user_locations

    master = master_at(source.designspace, user)
    if master is None:
        raise ConfigError(
            f"--outline-master {where} matched no master of {source.path.name}; its masters are at "
            f"{shown_user_locations(source.designspace)}: draw the alternate at one of those locations."
        )
    return master.location


def _master_option(text: str) -> tuple[str, str]:
    """``wght=900=B.black.svg`` -> (``wght=900``, ``B.black.svg``)."""
    where, _, path = text.rpartition("=")
    if "=" not in where or not path:
        raise ConfigError(f"--outline-master {text!r} is not AXIS=VALUE=SVG; write e.g. wght=900=B.bear.black.svg.")
    return where, path

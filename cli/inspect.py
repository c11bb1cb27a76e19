"""``wai-font inspect``: what a font has, what is free, and which alternates wai-font added before.

Each alternate is listed with what reaches it (its stylistic set, or salt only) and its salt index, as
HarfBuzz shapes the font (a further candidate of ``--candidates`` as ``candidate 2``); then each concept
with its set, the wai-font version that added it, its glyphs and, with candidates, how many each glyph
has and their salt values. ``--json`` prints the same report: ``alternates`` one entry per glyph, ``concepts`` grouped.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import click


@click.command()
@click.argument("font", type=click.Path(path_type=Path))
@click.option("--json", "as_json", is_flag=True, help="Print the report as JSON.")
@click.option("--face", type=click.IntRange(min=0), default=None, help="Which font of a .ttc/.otc collection (0-based).")
@click.option("--include-root", type=click.Path(path_type=Path, file_okay=False), default=None,
              help="UFO/designspace: the folder feature-file include()s may reach into [the nearest folder above "
                   "the source holding .git, else the source's folder].")
def inspect(font: Path, as_json: bool, face: int | None, include_root: Path | None) -> None:
    """Show FONT's format, family, glyph count, features, free stylistic sets and wai-font alternates."""
    from wai_font.fontio import inspect_font, open_font

    opened = open_font(font, face, include_root)
    info = inspect_font(opened)
    if opened.ufo is not None and opened.include_root is not None:
        from wai_font.fontio.ufo.builds import without_writers_note

        if (note := without_writers_note(opened.path, opened.include_root)) is not None:
            click.echo(f"note: {note}", err=True)
    if as_json:
        click.echo(json.dumps(dataclasses.asdict(info), indent=2))
        return
    variable = f"yes ({' '.join(info.axes)})" if info.is_variable else "no"
    lines = [
        f"font:        {info.path}",
        f"format:      {info.format} ({info.flavor})",
        f"family:      {info.family}",
        f"style:       {info.style}",
        f"glyphs:      {info.glyph_count}",
        f"variable:    {variable}",
        f"features:    {' '.join(info.features) or '(none)'}",
        f"free sets:   {' '.join(info.free_stylistic_sets) or '(none)'}",
        f"alternates:  {len(info.alternates) or '(none)'}",
    ]
    for alt in info.alternates:
        salt = f"salt {alt.salt_index}" if alt.salt_index else "no salt"
        reach = (f"candidate {alt.candidate}" if alt.candidate > 1 else alt.feature_tag
                 or ("salt only" if alt.salt_index else "not reached by any feature"))
        lines.append(f"  {alt.base} -> {alt.name}  concept {alt.concept!r}  {reach}  {salt}")
    if info.concepts:
        lines.append(f"concepts:    {len(info.concepts)}")
    for concept in info.concepts:
        version = f"wai-font {concept.version}" if concept.version else "wai-font version not recorded"
        glyphs = " ".join(f"{alt.name} (salt {alt.salt_index or '-'})" for alt in concept.alternates if alt.candidate == 1)
        lines.append(f"  {concept.concept!r}  {concept.feature_tag or 'salt only'}  {version}  glyphs {glyphs}")
        if concept.candidates > 1:
            more = " ".join(f"{alt.name} (salt {alt.salt_index or '-'})" for alt in concept.alternates if alt.candidate > 1)
            lines.append(f"    {concept.candidates} candidates per glyph, the best first: {more}")
    click.echo("\n".join(lines))

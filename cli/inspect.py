"""``wai-font inspect``: what a font has, what is free, and which alternates wai-font added before."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import click


@click.command()
@click.argument("font", type=click.Path(path_type=Path))
@click.option("--json", "as_json", is_flag=True, help="Print the report as JSON.")
@click.option("--face", type=click.IntRange(min=0), default=None, help="Which font of a .ttc/.otc collection (0-based).")
def inspect(font: Path, as_json: bool, face: int | None) -> None:
    """Show FONT's format, family, glyph count, features, free stylistic sets and wai-font alternates."""
    from wai_font.fontio import inspect_font, open_font

    info = inspect_font(open_font(font, face))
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
        reach = alt.feature_tag or ("salt only" if alt.salt_index else "not reached by any feature")
        lines.append(f"  {alt.base} -> {alt.name}  concept {alt.concept!r}  {reach}  {salt}")
    click.echo("\n".join(lines))

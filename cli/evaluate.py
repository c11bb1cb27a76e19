"""``wai-font evaluate``: how legible each alternate still is, and how much of the font's style it keeps.

Scores every wai-font alternate of FONT, or the glyphs ``--glyphs`` names (plain letters are the
control), with the letter classifier shipped in the package: the classifier's probability of the true
letter, its top choice, and the user study's two 4-choice questions (see
:mod:`wai_font.evaluate.scores`). ``--json`` prints ``{"glyphs": [{"glyph", "letter", "top1",
"legibility", "legibility_4way", "style_4way"}, ...]}``.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import click

from wai_font_cli.fields import glyph_list


def _optional_glyph_list(ctx: click.Context, param: click.Parameter, value: tuple[str, ...]) -> tuple[str, ...]:
    """No ``--glyphs``: score the alternates; otherwise the list as ``build`` reads it."""
    return glyph_list(ctx, param, value) if value else ()


@click.command()
@click.argument("font", type=click.Path(path_type=Path))
@click.option("--glyphs", multiple=True, callback=_optional_glyph_list,
              help="Characters or glyph names to score instead of the alternates, e.g. --glyphs B,B.bear,c.")
@click.option("--json", "as_json", is_flag=True, help="Print the scores as JSON.")
@click.option("--face", type=click.IntRange(min=0), default=None, help="Which font of a .ttc/.otc collection (0-based).")
def evaluate(font: Path, glyphs: tuple[str, ...], as_json: bool, face: int | None) -> None:
    """Score FONT's wai-font alternates (or --glyphs) for legibility and font style."""
    from wai_font.extras import require_generate

    # The classifier runs on torch and its weights are safetensors: the generate extra.
    require_generate("wai-font evaluate")
    from wai_font.evaluate import evaluate_font
    from wai_font.fontio import open_font

    scores = evaluate_font(open_font(font, face), list(glyphs) or None)
    if as_json:
        click.echo(json.dumps({"glyphs": [dataclasses.asdict(score) for score in scores]}, indent=2))
        return
    width = max(len("glyph"), *(len(score.glyph) for score in scores))
    lines = [f"{'glyph':<{width}}  letter  top1  legibility  legibility_4way  style_4way"]
    for s in scores:
        lines.append(f"{s.glyph:<{width}}  {s.letter:<6}  {s.top1:<4}  {s.legibility:>10.3f}  "
                     f"{s.legibility_4way:>15.3f}  {s.style_4way:>10.3f}")
    click.echo("\n".join(lines))

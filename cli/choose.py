"""``wai-font choose``: make one of a glyph's candidates the one the concept's stylistic set gives.

``wai-font build --candidates N`` writes N drawings per glyph, best first by the classifier
(``B.bear``, ``B.bear.2``, ...). ``choose FONT B.bear.3`` makes the third the one ``ss01`` (the concept's
set) and the first of its ``salt`` values give; the others keep their order after it. The glyphs keep
their names, so a candidate is still the drawing its name, SVG and scores say. Only the substitutions
change (:func:`wai_font.fontio.editing.choose_candidate`).
"""

from __future__ import annotations

from pathlib import Path

import click

from wai_font_cli.edit_options import edit_options, reached_line


@click.command()
@click.argument("font", type=click.Path(path_type=Path))
@click.argument("candidate_name", metavar="[GLYPH.CONCEPT.N]", required=False)
@click.option("--glyph", default=None, help="Base glyph: a character (B), a glyph name or U+0042 (with --concept, --candidate).")
@click.option("--concept", default=None, help="The concept whose candidate to choose (bear).")
@click.option("--candidate", type=click.IntRange(min=1), default=None,
              help="Which candidate: 1 is B.bear, 2 B.bear.2, ... (the order the build wrote them, whatever is first now).")
@edit_options("chosen")
def choose(font: Path, candidate_name: str | None, glyph: str | None, concept: str | None, candidate: int | None,
           output: Path | None, in_place: bool, force: bool, face: int | None, include_root: Path | None) -> None:
    """Make a candidate (B.bear.3) the one FONT's stylistic set and first salt value give.

    Writes a new font: -o OUT, else FONT_STEM-chosen.EXT beside FONT; --in-place replaces FONT itself.
    """
    from wai_font.fontio import inspect_font, open_font
    from wai_font.fontio.editing import choose_candidate, default_edit_path, edit_output, find_candidate

    source = open_font(font, face, include_root)
    group, chosen = find_candidate(source, candidate_name, glyph=glyph, concept=concept, candidate=candidate)
    if chosen == group.first:
        click.echo(f"{chosen} is already what {group.concept!r} gives {group.base} first; nothing written.")
        return
    target = edit_output(source, output, default_edit_path(source, None, "chosen"), in_place=in_place, force=force)
    report = choose_candidate(source, group, chosen, target)
    click.echo(f"wrote {report.output}")
    written = inspect_font(open_font(report.output, None, include_root)).alternates
    salt = {alt.name: alt.salt_index or 0 for alt in written}
    for name in sorted(group.names, key=lambda n: (n != chosen, salt.get(n, 0))):
        click.echo(reached_line(group.base, name, group.concept, written))

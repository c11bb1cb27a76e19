"""``wai-font remove``: take a concept's alternates out of a font wai-font wrote.

``remove FONT --concept bear`` removes every glyph the concept added (candidates included) and with
the last one the concept's stylistic set, its name, its ``salt`` and ``aalt`` entries, its kerning and
GDEF entries and the marker; a family wai-font renamed for it gets its name back (one given with
``--family`` stays). ``--glyphs B,e`` removes those glyphs' alternates only. A font ``wai-font add``
wrote gives back its input (:func:`wai_font.fontio.editing.remove_concept`).
"""

from __future__ import annotations

from pathlib import Path

import click

from wai_font_cli.edit_options import edit_options


@click.command()
@click.argument("font", type=click.Path(path_type=Path))
@click.option("--concept", required=True, help="The concept to remove (bear), as `wai-font inspect` lists it.")
@click.option("--glyphs", default=None, help="Only these glyphs' alternates, comma-separated (B,e); default: all of the concept.")
@edit_options("removed")
def remove(font: Path, concept: str, glyphs: str | None, output: Path | None, in_place: bool, force: bool,
           face: int | None, include_root: Path | None) -> None:
    """Remove a concept's alternates (or some glyphs' of it) from FONT.

    Writes a new font: -o OUT, else beside FONT named after the family it gets back (Quicksand-Regular.ttf),
    or FONT_STEM-removed.EXT when the family stays; --in-place replaces FONT itself.
    """
    from wai_font.errors import ConfigError
    from wai_font.fontio import inspect_font, open_font
    from wai_font.fontio.editing import default_edit_path, edit_output, remove_concept, removal
    from wai_font.fontio.naming import family_without_concept

    source = open_font(font, face, include_root)
    bases = [part.strip() for part in (glyphs or "").split(",") if part.strip()]
    if glyphs is not None and not bases:
        raise ConfigError("--glyphs is empty; give the glyphs whose alternates to remove, e.g. --glyphs B,e.")
    names, whole = removal(source, concept, bases)
    info = inspect_font(source)
    family = family_without_concept(source.family, [c.concept for c in info.concepts], concept) if whole else None
    target = edit_output(source, output, default_edit_path(source, family, "removed"), in_place=in_place, force=force)
    report = remove_concept(source, concept, names, whole, target, force=force or in_place)
    click.echo(f"wrote {report.output}")
    click.echo(f"  removed {' '.join(report.glyphs)}" + ("" if whole else f" (the rest of {concept!r} stays)"))
    if report.family is not None:
        click.echo(f"  family {report.family!r} again")

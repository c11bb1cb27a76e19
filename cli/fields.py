"""Config fields as each command names them: ``tone_peak`` is ``--tone-weight`` to ``build``.

The library's messages name the fields of its configs (``{field:tone_peak}``, :mod:`wai_font.errors`),
since it knows nothing of flags. Before an error is printed, the command that ran renames each field
to what its user typed: ``build``'s option (the click parameter, so a renamed flag stays right),
``batch``'s manifest key (:func:`wai_font.batch.manifest.manifest_key`). A field no option sets keeps
its name.

The option values several commands read alike are parsed here too: ``--glyphs`` as ``build`` and
``evaluate`` take it (:func:`glyph_list`).
"""

from __future__ import annotations

from collections.abc import Callable

import click

PARAMETERS = {"tone_peak": "tone_weight", "fill": "augment_fill", "cache": "cache_dir", "location": "location_text"}
"""Config fields whose click parameter has another name (the rest have the field's name)."""


def option_namer(command: click.Command | None) -> Callable[[str], str]:
    """How ``command`` names a config field in its messages."""
    if command is None:
        return str
    if command.name == "batch":
        from wai_font.batch.manifest import manifest_key

        return manifest_key
    options = {p.name: p for p in command.params if isinstance(p, click.Option | click.Argument)}

    def name(field: str) -> str:
        param = options.get(PARAMETERS.get(field, field))
        if param is None:
            return field
        if isinstance(param, click.Argument):
            return param.human_readable_name
        return max(param.opts, key=len)

    return name


def glyph_list(ctx: click.Context, param: click.Parameter, value: tuple[str, ...]) -> tuple[str, ...]:
    """``--glyphs B,E`` and ``--glyphs B --glyphs E`` both work; ``comma`` names the comma glyph."""
    if not value:  # not given: required unless --config brings them (checked in the command)
        return ()
    items: list[str] = []
    for chunk in value:
        items.extend(item for item in chunk.split(",") if item)
    if not items:
        raise click.BadParameter("give at least one character or glyph name, e.g. --glyphs B", param=param)
    return tuple(items)

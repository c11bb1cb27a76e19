"""The options ``choose`` and ``remove`` share: where the edited font goes, and which font to read."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import click


def edit_options(label: str) -> Callable:
    """-o, --in-place, --force, --face and --include-root, for a command whose default output ends in ``label``."""

    def decorate(command: Callable) -> Callable:
        for option in reversed([
            click.option("-o", "--output", type=click.Path(path_type=Path), default=None,
                         help=f"Output font [beside FONT, FONT_STEM-{label}.EXT or named after its family]."),
            click.option("--in-place", is_flag=True, help="Replace FONT itself (atomically) instead of writing a new font."),
            click.option("--force", is_flag=True, help="Replace an existing output."),
            click.option("--face", type=click.IntRange(min=0), default=None,
                         help="Which font of a .ttc/.otc collection (0-based); the output is that one font."),
            click.option("--include-root", type=click.Path(path_type=Path, file_okay=False), default=None,
                         help="UFO/designspace: the folder feature-file include()s may reach into [the nearest folder "
                              "above the source holding .git, else the source's folder]."),
        ]):
            command = option(command)
        return command

    return decorate


def reached_line(base: str, name: str, concept: str, alternates: Sequence) -> str:
    """``  B -> B.bear.3  (ss01 'bear', salt 1)``: how HarfBuzz reaches a candidate in the written font."""
    found = next((alt for alt in alternates if alt.name == name), None)
    salt = f"salt {found.salt_index}" if found is not None and found.salt_index else "no salt"
    reach = f"{found.feature_tag} {concept!r}, " if found is not None and found.feature_tag else ""
    return f"  {base} -> {name}  ({reach}{salt})"

"""``wai-font cache info|prune``: the glyph cache that ``build`` and ``batch`` share.

The folder is ``--cache DIR``, else ``$WAI_FONT_CACHE``, else the user cache folder
(:func:`wai_font.store.cache.default_cache_dir`). Entries are immutable and content-addressed, so
pruning only ever costs time: a pruned glyph is optimised again the next time it is asked for.
"""

from __future__ import annotations

import time
from pathlib import Path

import click

_cache_option = click.option("--cache", "cache_dir", type=click.Path(path_type=Path, file_okay=False),
                             help="Glyph cache folder [$WAI_FONT_CACHE, else the user cache folder].")


def _open(cache_dir: Path | None):
    from wai_font.store.cache import GlyphCache, default_cache_dir

    return GlyphCache(cache_dir or default_cache_dir())


@click.group("cache")
def cache() -> None:
    """Look at or empty the glyph cache."""


@cache.command("info")
@_cache_option
def info(cache_dir: Path | None) -> None:
    """Where the cache is, how many glyphs it holds and how big it is."""
    from wai_font.store.cache import human_bytes

    facts = _open(cache_dir).info()
    click.echo(f"cache   {facts['folder']}")
    click.echo(f"glyphs  {facts['entries']} ({human_bytes(int(facts['bytes']))})")
    for label, key in (("oldest", "oldest_use"), ("newest", "newest_use")):
        if facts[key] is not None:
            click.echo(f"{label}  last used {time.strftime('%Y-%m-%d %H:%M', time.localtime(float(facts[key])))}")


@cache.command("prune")
@_cache_option
@click.option("--older-than", "days", type=click.FloatRange(min=0), help="Only glyphs unused for this many days.")
@click.option("--all", "everything", is_flag=True, help="Every glyph.")
def prune(cache_dir: Path | None, days: float | None, everything: bool) -> None:
    """Remove glyphs unused for --older-than DAYS, or --all."""
    from wai_font.store.cache import human_bytes
    from wai_font.errors import ConfigError

    if (days is None) == (not everything):
        raise ConfigError("wai-font cache prune needs --older-than DAYS or --all (one of them)")
    removed, freed = _open(cache_dir).prune(older_than_s=None if everything else days * 86400)  # type: ignore[operator]
    click.echo(f"removed {removed} files ({human_bytes(freed)})")

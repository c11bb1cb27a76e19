"""The OpenType policy every wai-font writer follows, in one place.

Three writers put alternates into fonts: the binary merge (:mod:`wai_font.fontio.binary.features`), the UFO
writer (:mod:`wai_font.fontio.ufo.writer`) and, at compile time, the ufo2ft feature writer
(:mod:`wai_font.ufo2ft.features`). They agree on these rules, which is why they live here:

* **Which stylistic set.** Each run takes the first of ``ss01``..``ss20`` that neither the font's own
  features nor an earlier wai-font run use (:func:`first_free_set`); a designer's set is never reused.
  With all twenty taken, the alternates are reached through ``salt`` only.
* **Salt indices.** Every base glyph has one alternate list, in the order wai-font added the
  alternates, so ``salt=1`` is the first run's, ``salt=2`` the second's (:func:`salt_lists`,
  :func:`salt_index`). One list per base matters: two lookups for one glyph would leave the second
  unreachable, since the first already replaced the base. In a binary font whose own ``salt`` leaves
  the base alone, the list starts with the base itself, so text with salt on shapes as it did and
  the first alternate is ``salt=2`` (:mod:`wai_font.fontio.binary.features`).
* **aalt.** When the font has an ``aalt`` feature, it gains the alternates too (glyph palettes show
  them); a font without one does not get one. In a binary font a base its ``aalt`` did not cover is
  listed before its alternates, so ``aalt`` on (value 1) leaves text as it was.

The UFO form of a run is a record in the UFO lib (:data:`ALTERNATES_LIB_KEY`, a list of ``{base, name,
concept, feature}`` in the order added) plus the feature writer declared under ufo2ft's lib key
(:data:`FEATURE_WRITERS_KEY`). That list *replaces* ufo2ft's default writers, so it names them too
(:func:`declared_feature_writers`).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence

STYLISTIC_SETS = tuple(f"ss{index:02d}" for index in range(1, 21))
"""The twenty registered stylistic set tags."""

ALTERNATES_LIB_KEY = "org.waifont.alternates"
"""UFO lib key: a list of ``{"base", "name", "concept", "feature"}`` dicts, one per alternate, in order."""
ALTERNATE_GLYPH_LIB_KEY = "org.waifont.alternate"
"""Glyph lib key the ufo2ft filter sets on each glyph it adds: ``{"base", "concept", "feature"}``."""

FEATURE_WRITERS_KEY = "com.github.googlei18n.ufo2ft.featureWriters"
"""ufo2ft's UFO lib key for the feature writers to run (a list that replaces its defaults)."""
FEATURE_WRITER = {"module": "wai_font.ufo2ft.features", "class": "AlternatesFeatureWriter"}
"""wai-font's GSUB feature writer, as the lib names it."""
UFO2FT_DEFAULT_WRITERS = ("CursFeatureWriter", "KernFeatureWriter", "MarkFeatureWriter", "GdefFeatureWriter")
"""ufo2ft's ``FeatureCompiler.defaultFeatureWriters``, in its order (module ``ufo2ft.featureWriters``)."""


def first_free_set(used: Collection[str]) -> str | None:
    """The first stylistic set not in ``used`` (feature tags of the font and of earlier runs), or None."""
    return next((tag for tag in STYLISTIC_SETS if tag not in used), None)


def free_sets(used: Collection[str]) -> tuple[str, ...]:
    """Every stylistic set not in ``used``, in order."""
    return tuple(tag for tag in STYLISTIC_SETS if tag not in used)


def salt_lists(records: Sequence[Mapping[str, str]]) -> dict[str, list[str]]:
    """Base -> its alternates in salt order (the order wai-font added them)."""
    lists: dict[str, list[str]] = {}
    for record in records:
        lists.setdefault(record["base"], []).append(record["name"])
    return lists


def salt_index(records: Sequence[Mapping[str, str]], base: str, name: str) -> int:
    """The 1-based value of ``salt`` that gives ``name`` for ``base``."""
    return salt_lists(records)[base].index(name) + 1


def aalt_takes_alternates(feature_tags: Collection[str]) -> bool:
    """Whether the alternates join ``aalt``: only where the font has one already."""
    return "aalt" in feature_tags


def declared_feature_writers(current: object) -> list[dict]:
    """The lib's feature-writer list with wai-font's writer in it, first (it writes GSUB).

    ``current`` is what the lib holds now: None gives ufo2ft's defaults after ours (the list replaces
    them); a designer's own list is kept as it is, with ours put in front when missing.
    """
    if not isinstance(current, list):
        return [dict(FEATURE_WRITER), *({"class": name} for name in UFO2FT_DEFAULT_WRITERS)]
    if any(is_wai_writer(entry) for entry in current):
        return list(current)
    return [dict(FEATURE_WRITER), *current]


def is_wai_writer(entry: object) -> bool:
    """Whether a feature-writer lib entry names wai-font's writer."""
    return (isinstance(entry, Mapping) and entry.get("module") == FEATURE_WRITER["module"]
            and entry.get("class") == FEATURE_WRITER["class"])

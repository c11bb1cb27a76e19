"""Removing a concept's alternates from a UFO source wai-font wrote (``wai-font remove``).

The inverse of :func:`wai_font.fontio.ufo.writer.ufo_with_alternates`, on a copy of the source: the
alternate glyphs go, and with them their places in the kerning groups, the kerning pairs naming them,
their ``public.glyphOrder``, ``public.postscriptNames`` and ``public.openTypeCategories`` entries and
their records under :data:`~wai_font.fontio.ufo.records.LIB_KEY`. With the last record the lib key
goes, and wai-font's feature writer leaves ufo2ft's writer list (the list goes when it is ufo2ft's
defaults, which is what a UFO without the key compiles with). With the last glyph of the concept a family
wai-font renamed gets its name back (:func:`wai_font.fontio.ufo.writer.unrename_info`); features.fea
stays the designer's, its includes rewritten only when the new UFO is saved in another folder (a
``nameid 25`` the add renamed in it keeps the concept's name).

A UFO holds one alternate per glyph and concept, so there is no candidate to choose in one.
"""

from __future__ import annotations

import copy
from collections.abc import Collection, Sequence
from pathlib import Path

import ufoLib2

from wai_font.fontio.naming import family_without_concept
from wai_font.fontio.output import atomic_write_bytes, check_output_kind
from wai_font.fontio.policy import (
    FEATURE_WRITERS_KEY,
    UFO2FT_DEFAULT_WRITERS,
    is_wai_writer,
)
from wai_font.fontio.types import FontSource
from wai_font.fontio.ufo.compile import compile_ufo
from wai_font.fontio.ufo.includes import include_base, read_features, relocate_includes
from wai_font.fontio.ufo.records import LIB_KEY, wai_records
from wai_font.fontio.ufo.writer import (
    feature_copies_folder,
    save_feature_copies,
    save_ufo,
    unrename_info,
)


def strip_alternates(ufo: ufoLib2.Font, removed: Collection[str]) -> None:
    """Take the glyphs ``removed`` out of ``ufo`` (in place): glyphs, groups, kerning, lib entries, records."""
    for name in removed:
        if name in ufo:
            del ufo[name]
    for group, members in list(ufo.groups.items()):
        if any(member in removed for member in members):
            ufo.groups[group] = [member for member in members if member not in removed]
    for pair in [pair for pair in ufo.kerning if pair[0] in removed or pair[1] in removed]:
        del ufo.kerning[pair]
    order = ufo.lib.get("public.glyphOrder")
    if isinstance(order, list):
        ufo.lib["public.glyphOrder"] = [name for name in order if name not in removed]
    for key in ("public.postscriptNames", "public.openTypeCategories"):
        mapping = ufo.lib.get(key)
        if isinstance(mapping, dict):
            for name in removed:
                mapping.pop(name, None)
    records = [record for record in ufo.lib.get(LIB_KEY, []) if record.get("name") not in removed]
    if records:
        ufo.lib[LIB_KEY] = records
        return
    ufo.lib.pop(LIB_KEY, None)
    writers = ufo.lib.get(FEATURE_WRITERS_KEY)
    if isinstance(writers, list):
        kept = [entry for entry in writers if not is_wai_writer(entry)]
        if kept == [{"class": name} for name in UFO2FT_DEFAULT_WRITERS]:
            del ufo.lib[FEATURE_WRITERS_KEY]  # what wai-font declared for a UFO that had no list
        else:
            ufo.lib[FEATURE_WRITERS_KEY] = kept


def ufo_without(font: FontSource, concept: str, names: Sequence[str], whole: bool) -> tuple[ufoLib2.Font, str | None]:
    """A copy of ``font``'s UFO without the alternates ``names`` (with ``whole``, without ``concept``), and the
    family it gets back (None: the names stay)."""
    path = Path(font.path)
    concepts = list(dict.fromkeys(r["concept"] for r in wai_records(font.ufo, path) if r["name"] in font.ufo))
    ufo = copy.deepcopy(font.ufo)
    strip_alternates(ufo, set(names))
    restored = family_without_concept(font.family, concepts, concept) if whole else None
    if restored is not None:
        unrename_info(ufo, font.family, restored, to_original=len(concepts) == 1)
    return ufo, restored


def remove_ufo(font: FontSource, concept: str, names: Sequence[str], whole: bool, output: Path, *,
               force: bool = False) -> str | None:
    """Write ``output`` (a UFO, or a binary compiled from it): ``font`` without the alternates ``names``.

    Returns the family given back, or None when the names stay. ``force`` is for formats that write more than
    the one output, which :func:`wai_font.fontio.editing.edit_output` checked.
    """
    path = Path(font.path)
    ufo, restored = ufo_without(font, concept, names, whole)
    features = read_features(font.ufo.features.text or "", ufo.keys(), path, font.include_root)
    kind = check_output_kind(font, output)
    if kind != "ufo":
        ufo.features.text = features.inlined
        atomic_write_bytes(output, compile_ufo(ufo, kind, output, original=font.ufo, original_path=path,
                                               include_root=font.include_root))
        return restored
    copies: dict[Path, str] = {}
    if font.ufo.features.text:
        ufo.features.text = relocate_includes(features, include_base(output), feature_copies_folder(output), copies)
    save_ufo(ufo, output)
    if copies:
        save_feature_copies(feature_copies_folder(output), copies)
    return restored

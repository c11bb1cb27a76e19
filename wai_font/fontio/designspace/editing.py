"""Removing a concept's alternates from a designspace wai-font wrote (``wai-font remove``).

Every master UFO loses the alternates as a single UFO does (:func:`wai_font.fontio.ufo.editing.strip_alternates`,
in every layer, so a layer source's drawing goes too) and, with the last of the concept, gets its family
back (:func:`wai_font.fontio.ufo.writer.unrename_info`); the new document and its UFOs are written as the
designspace writer writes them (:func:`wai_font.fontio.designspace.writer.write_family`: UFOs named
``<output stem>-<style>.ufo``, instances and variable fonts renamed with the family, all moved into place
at once). So a designspace ``wai-font add`` wrote gives back its input's document and UFOs.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Sequence
from pathlib import Path

import ufoLib2

from wai_font.fontio.designspace.masters import masters_of
from wai_font.fontio.designspace.writer import checked_outputs, write_family
from wai_font.fontio.naming import family_without_concept
from wai_font.fontio.types import FontSource
from wai_font.fontio.ufo.editing import strip_alternates
from wai_font.fontio.ufo.includes import include_base, read_features, relocate_includes
from wai_font.fontio.ufo.records import wai_records
from wai_font.fontio.ufo.writer import IncludeMove, feature_copies_folder, unrename_info


def remove_designspace(font: FontSource, concept: str, names: Sequence[str], whole: bool, output: Path, *,
                       force: bool = False) -> str | None:
    """Write the document ``output`` and its UFOs: ``font``'s masters without the alternates ``names``.

    Returns the family given back, or None when the names stay.
    """
    masters = masters_of(font)
    records = wai_records(font.ufo, Path(masters.default.font.path))
    concepts = list(dict.fromkeys(record["concept"] for record in records if record["name"] in font.ufo))
    restored = family_without_concept(font.family, concepts, concept) if whole else None
    files = checked_outputs(font, masters, output, force)
    move = IncludeMove(include_base(output), feature_copies_folder(output), {})
    built: dict[str, ufoLib2.Font] = {}
    for master in masters.masters:
        key = os.path.realpath(master.font.path)
        if key in built:
            continue
        ufo = copy.deepcopy(master.font.ufo)
        strip_alternates(ufo, set(names))
        for layer in ufo.layers:
            for name in names:
                if name in layer:
                    del layer[name]
        master_family = family_without_concept(master.font.family, concepts, concept) if whole else None
        if master_family is not None:
            unrename_info(ufo, master.font.family, master_family, to_original=len(concepts) == 1)
        features = read_features(master.font.ufo.features.text or "", master.font.ufo.keys(), Path(master.font.path),
                                 master.font.include_root)
        ufo.features.text = relocate_includes(features, move.base, move.folder, move.copies)
        built[key] = ufo
    write_family(Path(font.path), masters, files, built, output, font.family, restored, move)
    return restored

"""The ``org.waifont.alternates`` record a UFO's lib keeps of the alternates wai-font added.

A UFO's features.fea is the designer's text, so wai-font records its runs in the lib instead: under
:data:`LIB_KEY`, a list of ``{"base", "name", "concept", "feature", "version"}`` dicts, one per
alternate, in the order the runs added them (``feature`` empty when only salt reaches the alternate,
``version`` absent in records written before it was kept; ``forms``, where a designspace rule puts
other forms of the base in its place, those forms space-separated). The ufo2ft feature writer turns the record
into features at compile time (:mod:`wai_font.fontio.ufo.features`), inspection reports it
(:mod:`wai_font.fontio.ufo.inspect`), and the next run appends to it. :func:`wai_records` is the one
reader, and refuses a record edited into another shape.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import ufoLib2

from wai_font.errors import InputFontError
from wai_font.fontio.policy import ALTERNATES_LIB_KEY

LIB_KEY = ALTERNATES_LIB_KEY
"""UFO lib key: a list of ``{"base", "name", "concept", "feature", "version"}`` dicts, one per alternate, in order."""
_LIB_RECORD_KEYS = ("base", "name", "concept", "feature")


def record_problem(records: object) -> str | None:
    """Why ``records`` is no wai-font record (a list of dicts of the four strings), or None; the Glyphs
    format keeps the same record in its ``userData`` and checks it here too."""
    if not isinstance(records, (list, tuple)):
        return f"is a {type(records).__name__}, not a list"
    for index, record in enumerate(records):
        if not isinstance(record, Mapping) or not all(isinstance(record.get(key), str) for key in _LIB_RECORD_KEYS):
            return f"entry {index} is not a dict of the strings {', '.join(_LIB_RECORD_KEYS)}"
    return None


def wai_records(ufo: ufoLib2.Font, path: Path) -> list[dict[str, str]]:
    """The ``org.waifont.alternates`` records of a UFO, checked: a list of dicts of four strings (and a version).

    Raises:
        InputFontError: the record is not such a list (edited by hand, or written by something else).
    """
    records = ufo.lib.get(LIB_KEY, [])
    problem = record_problem(records)
    if problem is not None:
        raise InputFontError(
            f"{path.name}/lib.plist: the wai-font record {LIB_KEY!r} is damaged ({problem}); "
            "remove that key to treat the UFO as one without wai-font alternates."
        )
    # "version" (the wai-font that added it) is absent in records written before it was kept; "forms" where
    # no designspace rule substitutes the base.
    return [{key: record[key] for key in (*_LIB_RECORD_KEYS, "version", "forms") if isinstance(record.get(key), str)}
            for record in records]

"""The ``org.waifont.alternates`` record a Glyphs source keeps, in the font's ``userData``.

A Glyphs source has no UFO lib, so wai-font keeps the same record a UFO keeps
(:mod:`wai_font.fontio.ufo.records`: ``base``, ``name``, ``concept``, ``feature``, ``version``, one entry
per alternate in the order the runs added them) in the font's ``userData`` under the same key. The
stylistic set and ``salt`` are real features of the file (:mod:`wai_font.fontio.glyphsapp.writer`); the
record is what :mod:`~wai_font.fontio.glyphsapp.inspect` reports and the next run appends to, and wai-font's
own ``salt`` and ``aalt`` entries carry :data:`WAI_NOTE` in their notes so a later run replaces them.
"""

from __future__ import annotations

from pathlib import Path

from wai_font.errors import InputFontError
from wai_font.fontio.glyphsapp.reader import glyphs_masters
from wai_font.fontio.policy import ALTERNATES_LIB_KEY
from wai_font.fontio.types import FontSource
from wai_font.fontio.ufo.records import record_problem

RECORD_KEY = ALTERNATES_LIB_KEY
"""``userData`` key of the record: a list of ``{"base", "name", "concept", "feature", "version"}`` dicts."""
WAI_NOTE = "wai-font alternates"
"""How the notes of wai-font's own ``salt`` and ``aalt`` feature entries begin."""
_KEYS = ("base", "name", "concept", "feature")


def glyphs_records(font: FontSource) -> list[dict[str, str]]:
    """The record of a Glyphs source, checked: a list of dicts of four strings (and a version).

    Raises:
        InputFontError: the record is not such a list (edited by hand, or written by something else).
    """
    user_data = glyphs_masters(font).source.userData
    records = user_data.get(RECORD_KEY) if user_data is not None else None
    records = [] if records is None else records
    problem = record_problem(records)
    if problem is not None:
        raise InputFontError(
            f"{Path(font.path).name}: the wai-font record {RECORD_KEY!r} in its userData is damaged ({problem}); "
            "remove that key to treat the source as one without wai-font alternates."
        )
    return [{key: str(record[key]) for key in (*_KEYS, "version") if record.get(key) is not None} for record in records]


"""The ``org.waifont.alternates`` record a Glyphs source keeps, in the font's ``userData``.

A Glyphs source has no UFO lib, so wai-font keeps the same record a UFO keeps
(:mod:`wai_font.fontio.ufo.records`: ``base``, ``name``, ``concept``, ``feature``, ``version``, one entry
per alternate in the order the runs added them) in the font's ``userData`` under the same key. The
stylistic set and ``salt`` are real features of the file (:mod:`wai_font.fontio.glyphsapp.writer`); the
record is what :mod:`~wai_font.fontio.glyphsapp.inspect` reports and the next run appends to, and wai-font's
own ``salt`` and ``aalt`` entries carry :data:`WAI_NOTE` in their notes so a later run replaces them.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import TYPE_CHECKING

from wai_font.errors import InputFontError
from wai_font.fontio.glyphsapp.reader import glyphs_masters
from wai_font.fontio.policy import ALTERNATES_LIB_KEY
from wai_font.fontio.types import FontSource

if TYPE_CHECKING:
    from glyphsLib.classes import GSFeature, GSFont
from wai_font.fontio.ufo.features import DesignerSalt, designer_salt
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



def is_wai_feature(feature: GSFeature) -> bool:
    """Whether a feature entry is one wai-font wrote (its notes begin with :data:`WAI_NOTE`)."""
    return str(getattr(feature, "notes", "") or "").startswith(WAI_NOTE)


def glyphs_designer_salt(gsfont: GSFont) -> DesignerSalt:
    """The font's own salt (its enabled entries that are not wai-font's), read as the UFO path reads one.

    The entries' code is parsed with the font's classes and prefixes; code feaLib cannot read on its
    own (Glyphs tokens, a class Glyphs fills in) counts as a salt that leaves every glyph alone, so ours
    come after its first value: text with salt on still shapes as it did.
    """
    from fontTools.feaLib.error import FeatureLibError
    from fontTools.feaLib.parser import Parser

    own = [f for f in gsfont.features if f.name == "salt" and not is_wai_feature(f) and not getattr(f, "disabled", False)]
    if not own:
        return DesignerSalt()
    text = "\n".join([
        *(f"@{c.name} = [{c.code}];" for c in gsfont.classes if not getattr(c, "disabled", False)),
        *(p.code or "" for p in gsfont.featurePrefixes if not getattr(p, "disabled", False)),
        *(f"feature salt {{\n{f.code or ''}\n}} salt;" for f in own),
    ])
    try:
        tree = Parser(io.StringIO(text), glyphNames=[g.name for g in gsfont.glyphs], followIncludes=False).parse()
    except (FeatureLibError, ValueError):
        return DesignerSalt(present=True)
    return designer_salt(tree)

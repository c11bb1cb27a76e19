"""A UFO compiled in memory by ufo2ft, as fontmake builds a static font.

:func:`compile_ufo` gives the bytes of the ``.ttf`` (glyf outlines, cubics to quadratics at ufo2ft's
0.001 em) or ``.otf`` (subroutinized CFF) that fontmake would build from the UFO: overlaps removed with
skia-pathops, production glyph names from ``public.postscriptNames``, kerning and marks reaching the
alternates through the groups and anchors they inherited, and the features compiled from the inlined
text (:func:`wai_font.fontio.ufo.includes.read_features`), wai-font's feature writer checked to load
first (:func:`wai_font.fontio.ufo.features.check_feature_writers`). The compiled font gets the marker
name records a binary write leaves (:func:`wai_font.fontio.binary.features.marker_text`), so it tells
its alternates apart from a designer's as a font wai-font wrote directly does.

When the new UFO does not compile, its source is compiled too, so the error says whose fault it is:
the source's (it fails as well) or wai-font's. A family ufo2ft cannot store as a Latin-1 CFF name
(``Quicksand 熊``) compiles with an ASCII stand-in that the name table then trades back.
"""

from __future__ import annotations

import copy
import io
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Literal

import ufoLib2
from ufoLib2.objects import Features

from wai_font.errors import OutputError
from wai_font.fontio.binary.features import marker_text
from wai_font.fontio.naming import ascii_name
from wai_font.fontio.ufo.features import check_feature_writers
from wai_font.fontio.ufo.includes import read_features
from wai_font.fontio.ufo.records import wai_records

def compile_ufo(
    ufo: ufoLib2.Font,
    kind: Literal["ttf", "otf"],
    output: Path,
    *,
    original: ufoLib2.Font | None = None,
    original_path: Path | None = None,
    include_root: Path | None = None,
) -> bytes:
    """``ufo`` compiled in memory by ufo2ft, as fontmake builds a static font: the font file's bytes.

    ``ttf`` gives glyf outlines (cubics to quadratics at ufo2ft's 0.001 em), ``otf`` subroutinized
    CFF; overlaps are removed with skia-pathops and glyphs get their production names. Kerning and
    marks reach the alternates through the kerning groups and anchors they inherited. Includes in its
    features.fea resolve against the folder of ``ufo.path`` (or of ``original_path`` for a UFO only
    in memory) through :func:`read_features`, and must lie in ``include_root`` (default the project root
    of that folder). ``output`` only names the file in an error.

    ``original``: the source the new UFO was made from. When the new UFO does not compile, the
    source is compiled too, so the error says whose fault it is: the source's (it fails as well) or
    wai-font's.
    """
    located = Path(ufo.path) if ufo.path is not None else original_path
    try:
        return _compiled(ufo, kind, located, include_root)
    except _CompileFailure as failure:
        error = failure.error
        if original is None:
            raise OutputError(f"ufo2ft could not compile {output} ({error}); nothing was written.") from failure.__cause__
        source = original_path.name if original_path is not None else "the source UFO"
        try:
            _compiled(original, kind, original_path, include_root)
        except _CompileFailure as source_failure:
            raise OutputError(
                f"ufo2ft could not compile the new UFO into {output}: {source} itself does not compile "
                f"({source_failure.error}); nothing was written, fix {source} so fontmake compiles it or write a .ufo."
            ) from source_failure.__cause__
        raise OutputError(
            f"ufo2ft could not compile the new UFO into {output} ({error}) although {source} compiles: "
            "this is a wai-font bug, please report it; nothing was written, write a .ufo meanwhile."
        ) from failure.__cause__


class _CompileFailure(Exception):
    """ufo2ft refused a UFO; ``error`` is its one-line reason with feature locations mapped back."""

    def __init__(self, error: str) -> None:
        super().__init__(error)
        self.error = error


def _compiled(ufo: ufoLib2.Font, kind: Literal["ttf", "otf"], located: Path | None, root: Path | None) -> bytes:
    import ufo2ft

    features = read_features(ufo.features.text or "", ufo.keys(), located, root)
    check_feature_writers(ufo, located.name if located is not None else "the UFO")
    # ufo2ft compiles the inlined text, so it never opens an include file itself; the copy is shallow.
    inlined = copy.copy(ufo)
    inlined.features = Features(features.inlined)
    preferred = ufo.info.openTypeNamePreferredFamilyName or ufo.info.familyName or ""
    cff_family = ascii_name(preferred) if kind == "otf" and not _latin1(preferred) else None
    if cff_family is not None:
        # ufo2ft stores the preferred family as the CFF FamilyName, a Latin-1 string, and cannot encode
        # "Quicksand 熊": it compiles an ASCII stand-in, which the name table then trades back.
        inlined.info = copy.copy(ufo.info)
        inlined.info.openTypeNamePreferredFamilyName = cff_family
    options = {"removeOverlaps": True, "overlapsBackend": "pathops"}
    if features.base is not None:
        options["feaIncludeDir"] = str(features.base)
    try:
        ttfont = ufo2ft.compileTTF(inlined, **options) if kind == "ttf" else ufo2ft.compileOTF(inlined, **options)
        if cff_family is not None:
            _restore_preferred_family(ttfont["name"], cff_family, preferred)
        _mark_compiled(ttfont, wai_records(ufo, located or Path("the UFO")), ufo.lib.get("public.postscriptNames"))
        buffer = io.BytesIO()
        ttfont.save(buffer)
    except Exception as error:  # ufo2ft and feaLib raise many types; all mean this UFO does not compile
        raise _CompileFailure(features.describe(error)) from error
    return buffer.getvalue()


def _latin1(text: str) -> bool:
    try:
        text.encode("latin-1")
    except UnicodeEncodeError:
        return False
    return True


def _restore_preferred_family(name_table, stand_in: str, preferred: str) -> None:
    """Put ``preferred`` back where ufo2ft wrote its ASCII stand-in (IDs 4 and 16), and drop ID 16/17 as
    ufo2ft does when they repeat IDs 1 and 2."""
    for record in name_table.names:
        if record.nameID in (4, 16) and record.platformID == 3 and stand_in in record.toUnicode():
            record.string = record.toUnicode().replace(stand_in, preferred, 1)
    def text(name_id: int) -> str | None:
        record = name_table.getName(name_id, 3, 1, 0x409)
        return None if record is None else record.toUnicode()

    if text(16) == text(1) and text(17) == text(2):
        for name_id in (16, 17):
            name_table.removeNames(nameID=name_id, platformID=3, platEncID=1, langID=0x409)


def _mark_compiled(ttfont, records: Sequence[Mapping[str, str]], production: object) -> None:
    """Give a font compiled from a UFO the marker records a binary write leaves, one per concept.

    The binary then tells its alternates, and the version that made them, from a designer's glyphs as
    a font wai-font wrote directly does, and a next concept added to it keeps its family name. Names are
    the compiled ones: ufo2ft gives glyphs their ``public.postscriptNames`` production names (``production``).
    """
    production = production if isinstance(production, Mapping) else {}
    compiled = set(ttfont.getGlyphOrder())
    runs: dict[tuple[str, str, str | None], list[str]] = {}
    for record in records:
        name = next((n for n in (production.get(record["name"]), record["name"]) if n in compiled), None)
        if name is not None:
            runs.setdefault((record["concept"], record["feature"], record.get("version")), []).append(name)
    for (concept, _, version), names in runs.items():
        text = marker_text(concept, names, version)
        ttfont["name"].addMultilingualName({"en": text}, ttFont=ttfont, minNameID=256, mac=False)

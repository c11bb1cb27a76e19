"""Reading a Glyphs source: the file parsed by glyphsLib and seen as the designspace fontmake would build.

:func:`open_glyphs` reads a ``.glyphs`` file (Glyphs 2 or Glyphs 3 format) or a ``.glyphspackage``
folder with glyphsLib (the library ``fontmake -g`` uses) and converts it in memory to the designspace
fontmake compiles (``glyphsLib.to_designspace``, UFO masters made with ufoLib2): the masters, the axes
with their mappings (``Axis Location``, ``Axis Mappings``) and the brace (intermediate) layers, which
become sparse layer sources. That designspace becomes a :class:`GlyphsMasters` (a
:class:`~wai_font.fontio.designspace.masters.DesignspaceMasters` that also knows which Glyphs master or
brace layer each master is), so everything the designspace path does with masters (a glyph at every
master, ``--location``, ``--outline-master``) works unchanged: :func:`glyphs_glyph_masters` is
:func:`wai_font.fontio.designspace.reader.designspace_glyph_masters`.

Refused on one line: a file glyphsLib cannot parse, a file that is no Glyphs source, a source that does
not convert (a master glyphsLib cannot place, an axis without values), a ``.glyphspackage`` without its
``fontinfo.plist``, a glyph name no feature file may hold.
"""

from __future__ import annotations

import logging
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from wai_font.errors import InputFontError
from wai_font.fontio.designspace.masters import (
    DesignspaceMaster,
    DesignspaceMasters,
)
from wai_font.fontio.designspace.reader import (
    avar_maps,
    designspace_glyph_masters,
    error_reason,
    source_location,
    source_user_location,
)
from wai_font.fontio.opening import UNITS_PER_EM_RANGE
from wai_font.fontio.types import Axis, FontMetrics, FontSource, VaryingOutline
from wai_font.fontio.ufo.includes import project_root

if TYPE_CHECKING:
    from fontTools.designspaceLib import DesignSpaceDocument
    from glyphsLib.classes import GSFont
    from ufoLib2 import Font

PACKAGE_SUFFIX = ".glyphspackage"
"""A Glyphs 3 package: a folder of ``fontinfo.plist``, ``order.plist`` and one ``glyphs/*.glyph`` per glyph."""


@dataclass(frozen=True)
class GlyphsPlace:
    """Where one master of the converted designspace sits in the Glyphs source."""

    master_id: str
    """The Glyphs master (``fontMaster`` id) the layer belongs to."""
    coordinates: tuple[float, ...] | None
    """A brace layer's design coordinates, one per axis in axis order; None for the master's own layer."""


@dataclass(frozen=True)
class GlyphsMasters(DesignspaceMasters):
    """A Glyphs source's masters as a designspace has them, plus the parsed source and each master's place."""

    source: GSFont | None = None
    """The ``glyphsLib.GSFont`` parsed from the file, as glyphsLib's conversion left it (``*origin`` anchors
    applied, bracket layers aligned: the geometry fontmake exports); read only, the writer edits the text."""
    places: tuple[GlyphsPlace, ...] = ()
    """Per entry of ``masters``, in the same order: the Glyphs master or brace layer it is."""
    format_version: int = 3
    """2 or 3: the file format (a ``.glyphspackage`` is always 3)."""


def glyphs_masters(font: FontSource) -> GlyphsMasters:
    """The masters of a font opened from a Glyphs source.

    Raises:
        TypeError: ``font`` was opened from something else.
    """
    masters = font.designspace
    if not isinstance(masters, GlyphsMasters):
        raise TypeError(f"{font.path} was not opened as a Glyphs source")
    return masters


def _quiet(names: tuple[str, ...]) -> tuple[list[logging.Logger], list[int]]:
    """glyphsLib and ufo2ft log a line per kerning class or parameter they skip; the user gets our sentences."""
    loggers = [logging.getLogger(name) for name in names]
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(logging.ERROR)
    return loggers, levels


def _restore(loggers: list[logging.Logger], levels: list[int]) -> None:
    for logger, level in zip(loggers, levels):
        logger.setLevel(level)


def parse_glyphs(path: Path) -> GSFont:
    """The ``GSFont`` glyphsLib parses from ``path``.

    Raises:
        InputFontError: it does not parse, or is no Glyphs source.
    """
    import glyphsLib

    if path.suffix.lower() == PACKAGE_SUFFIX:
        if not path.is_dir():
            raise InputFontError(f"{path} is a file; a .glyphspackage is a folder holding fontinfo.plist.")
        if not (path / "fontinfo.plist").is_file():
            raise InputFontError(f"{path} has no fontinfo.plist; give a whole .glyphspackage as Glyphs saves it.")
    elif path.is_dir():
        raise InputFontError(f"{path} is a folder; a .glyphs source is one file (a folder is a .glyphspackage).")
    quiet = _quiet(("glyphsLib",))
    try:
        font = glyphsLib.GSFont(os.fspath(path))
    except Exception as error:  # openstep_plist, glyphsLib's classes: parse errors of many kinds
        raise InputFontError(
            f"{path} cannot be read as a Glyphs source: {error_reason(error)}; open and save it again in Glyphs."
        ) from error
    finally:
        _restore(*quiet)
    if not font.masters:
        raise InputFontError(f"{path} has no masters; a Glyphs source needs at least one (save it again in Glyphs).")
    return font


def _convert(path: Path, font: GSFont) -> DesignSpaceDocument:
    """The designspace fontmake would build from ``font`` (UFO masters in memory).

    Raises:
        InputFontError: glyphsLib cannot convert it.
    """
    import glyphsLib
    import ufoLib2

    quiet = _quiet(("glyphsLib", "ufo2ft", "fontTools"))
    try:
        # Anchors are not read from the converted masters (the writer takes them from the source itself), and
        # propagating them into composites is two thirds of glyphsLib's conversion time.
        return glyphsLib.to_designspace(font, ufo_module=ufoLib2, minimal=True, propagate_anchors=False)
    except Exception as error:  # glyphsLib's builder raises many kinds for a source it cannot place
        raise InputFontError(
            f"{path} does not convert as fontmake converts it (glyphsLib: {error_reason(error)}); fix the source in Glyphs."
        ) from error
    finally:
        _restore(*quiet)


def _metrics(path: Path, ufo: Font) -> FontMetrics:
    """The default master's vertical metrics, checked as a UFO's are."""
    info = ufo.info
    low, high = UNITS_PER_EM_RANGE
    upm = info.unitsPerEm if info.unitsPerEm is not None else 1000
    if not low <= upm <= high:
        raise InputFontError(f"{path} sets unitsPerEm to {upm}; OpenType allows {low} to {high}, fix it in Glyphs.")
    shares = {"ascender": 0.8, "descender": -0.2, "capHeight": 0.7, "xHeight": 0.5}
    values = {key: getattr(info, key) if getattr(info, key) is not None else share * upm for key, share in shares.items()}
    for key, value in values.items():
        if not math.isfinite(value) or abs(value) > 32767:
            raise InputFontError(f"{path}: the default master's {key} is {value}, which no font can hold; fix it in Glyphs.")
    ascent = info.openTypeOS2WinAscent if info.openTypeOS2WinAscent is not None else values["ascender"]
    descent = info.openTypeOS2WinDescent if info.openTypeOS2WinDescent is not None else -values["descender"]
    return FontMetrics(units_per_em=int(upm), ascender=round(values["ascender"]),
                       descender=round(values["descender"]), cap_height=round(values["capHeight"]),
                       x_height=round(values["xHeight"]), win_ascent=round(ascent),
                       win_descent=round(descent))


def _places(path: Path, font: GSFont, document: DesignSpaceDocument) -> list[GlyphsPlace]:
    """Each designspace source's place in the Glyphs source: glyphsLib writes the masters in order, each
    followed by the brace layers it associates, at their design coordinates."""
    masters = iter(font.masters)
    places = []
    current = None
    for source in document.sources:
        if source.layerName is None:
            current = next(masters, None)
            if current is None:
                break
            places.append(GlyphsPlace(current.id, None))
        else:
            design = source.getFullDesignLocation(document)
            places.append(GlyphsPlace(current.id if current is not None else "",
                                      tuple(float(design[axis.name]) for axis in document.axes)))
    if len([p for p in places if p.coordinates is None]) != len(font.masters):
        raise InputFontError(f"{path}: glyphsLib made {len(places)} sources of {len(font.masters)} masters in an order "
                             "wai-font does not know; save the source again in Glyphs.")
    return places


def open_glyphs(path: Path, include_root: Path | None = None) -> FontSource:
    """Open a ``.glyphs`` file or ``.glyphspackage`` as the designspace fontmake would build from it.

    Raises:
        InputFontError: what :func:`parse_glyphs` and the conversion refuse; metrics no font can hold.
    """
    import ufoLib2

    path = Path(path)
    font = parse_glyphs(path)
    # glyphsLib's conversion edits the font it converts (its preflight: "*origin" anchors applied, bracket
    # layers aligned). That is the geometry the masters are read in, so the writer takes the base's anchors
    # from this font too; its text, which the writer edits, is read again from the file.
    document = _convert(path, font)
    places = _places(path, font, document)
    default = document.findDefault()
    if default is None or default.layerName is not None:
        raise InputFontError(f"{path} has no master at the axes' defaults; set the Variable Font Origin in Glyphs.")
    root = include_root if include_root is not None else project_root(path.absolute().parent)
    order = sorted(range(len(document.sources)), key=lambda index: document.sources[index] is not default)
    opened: dict[int, FontSource] = {}
    masters = []
    for index in order:
        source = document.sources[index]
        ufo: ufoLib2.Font = source.font
        if id(ufo) not in opened:
            opened[id(ufo)] = FontSource(
                path=path, format="ufo", flavor="UFO", is_variable=False, family=str(ufo.info.familyName or path.stem),
                style=str(ufo.info.styleName or "Regular"), metrics=_metrics(path, ufo), ttfont=None, ufo=ufo,
                include_root=root)
        label = source.layerName and f"{source.name} {source.layerName}" or source.name or f"master {index}"
        masters.append(DesignspaceMaster(label, source_location(document, source), opened[id(ufo)], source.layerName,
                                         source_user_location(document, source)))
    axes: tuple[Axis, ...] = tuple((axis.tag, float(axis.minimum), float(axis.default), float(axis.maximum))
                                   for axis in document.axes)
    default_font = masters[0].font
    version = 3 if path.suffix.lower() == PACKAGE_SUFFIX else int(font.format_version)
    return FontSource(
        path=path,
        format="glyphspackage" if path.suffix.lower() == PACKAGE_SUFFIX else "glyphs",
        flavor=f"Glyphs {version}",
        is_variable=len(masters) > 1,
        family=str(font.familyName or default_font.family),
        style=default_font.style,
        metrics=default_font.metrics,
        ttfont=None,
        ufo=default_font.ufo,
        include_root=root,
        designspace=GlyphsMasters(tuple(masters), axes, avar_maps(document), source=font,
                                  places=tuple(places[index] for index in order), format_version=version),
    )



def open_glyphs_source(path: Path, face: int | None, include_root: Path | None = None) -> FontSource:
    """The Glyphs source at ``path`` (:func:`open_glyphs`); it is no collection, so ``face`` must be None.

    Raises:
        InputFontError: ``face`` given, or what :func:`open_glyphs` refuses.
    """
    if face is not None:
        raise InputFontError(f"{path} is a Glyphs source, not a collection; leave out --face.")
    return open_glyphs(path, include_root)


def glyphs_axes(font: FontSource) -> tuple[list[Axis], dict[str, dict[float, float]]]:
    """The source's axes in user coordinates and each mapped axis's avar-style map, for ``--location``."""
    masters = glyphs_masters(font)
    return list(masters.axes), {tag: dict(mapping) for tag, mapping in masters.maps.items()}


def glyphs_glyph_masters(font: FontSource, name: str) -> VaryingOutline:
    """Glyph ``name`` at every master and brace layer that draws it, default first, point-compatible
    (:func:`~wai_font.fontio.designspace.reader.designspace_glyph_masters`)."""
    return designspace_glyph_masters(font, name)

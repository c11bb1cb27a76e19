"""Opening a font: one entry point for every format, and the refusals the formats share.

:func:`open_font` loads a TTF (glyf), OTF (CFF or CFF2), variable TTF, WOFF/WOFF2, a face of a
``.ttc``/``.otc`` collection, a UFO, a ``.designspace`` or a Glyphs source (``.glyphs``,
``.glyphspackage``), and checks it up front, so that a truncated or foreign file fails here with one
clear sentence rather than deep inside a later stage. Which reader does the work follows from the
extension (:func:`wai_font.fontio.registry.format_for_path`); each format's reader
(:mod:`wai_font.fontio.binary.reader`, :mod:`wai_font.fontio.ufo.reader`,
:mod:`wai_font.fontio.designspace.reader`, :mod:`wai_font.fontio.glyphsapp.reader`) refuses what it
cannot use with :func:`not_a_font` or a sentence of its own, and checks the metrics every later stage
divides by (:data:`UNITS_PER_EM_RANGE`).
"""

from __future__ import annotations

import os
from pathlib import Path

from wai_font.errors import InputFontError
from wai_font.fontio.registry import format_for_path, supported_extensions
from wai_font.fontio.types import FontSource

UNITS_PER_EM_RANGE = (16, 16384)
"""``head.unitsPerEm`` must lie in this range (the OpenType specification's); outside it every size
derived from the em (tolerances, the canvas frame) is meaningless or a division by zero."""


def not_a_font(path: Path, reason: str) -> InputFontError:
    """The one sentence for an input that is no usable font, saying ``reason`` and what to give instead."""
    return InputFontError(
        f"{path} is not a usable font ({reason}); give a valid .ttf, .otf, .ttc, .otc, .woff, .woff2 or .ufo font."
    )


def open_font(path: str | Path, face: int | None = None, include_root: str | Path | None = None) -> FontSource:
    """Open a font and check that its outlines and tables can be read.

    Reads .ttf, .otf (CFF, CFF2, CID-keyed CFF), their web wrappers .woff and .woff2, collections
    .ttc/.otc, UFO folders and .designspace documents with their UFO masters. ``face`` picks the font
    of a collection (0-based); a collection of several faces needs it, and the error without it lists
    the faces. ``include_root`` (``--include-root``): the folder a UFO's or designspace's feature-file
    includes may reach into; default the source's project root (:attr:`FontSource.include_root`).

    Raises:
        InputFontError: the font is missing, of an unknown kind or unusable; ``include_root`` is no folder.
    """
    path = Path(path)
    if not path.exists():
        raise InputFontError(f"{path} does not exist; give the path to a .ttf, .otf or .ufo font.")
    root = None
    if include_root is not None:
        if not Path(include_root).is_dir():
            raise InputFontError(f"--include-root {include_root} is not a folder; give the folder a source's "
                                 "feature-file includes may reach into (its repository's root).")
        root = Path(os.path.realpath(Path(include_root).absolute()))
    handler = format_for_path(path)
    if handler is not None:
        return handler.open(path, face, root)
    extension = path.suffix.lower()
    raise InputFontError(
        f"{path} has an unknown extension {extension or '(none)'!r}; wai-font reads {', '.join(supported_extensions())} fonts."
    )

"""Opening a UFO source: a folder of glyphs, font info and features, read and checked.

:func:`open_ufo` refuses a UFO that could make wai-font read files outside it (a symbolic link leading
out of the folder), reads its info, features, groups, kerning, lib, data, images and every glyph of its
default layer with ufoLib2 (a damaged ``.glif`` fails now, with ufoLib's sentence naming the file on one
line, :func:`_ufo_error`); another layer is read whole when a designspace source draws from it
(:func:`load_layer`), and the others (backgrounds) never: an output gets them as files, copied. It takes
its vertical metrics from
``fontinfo.plist``. Unset metrics get what a compiler would derive (ascender 0.8 em, descender -0.2 em,
cap height 0.7 em, x-height 0.5 em, 1000 units per em; the Windows extent from the ink's bounds), and
every value must be a finite number a compiled font can hold.

A UFO is one master: it has no axes and each glyph is its own default master. Its features.fea is read
when it is written or inspected, through :func:`wai_font.fontio.ufo.includes.read_features`.
"""

from __future__ import annotations

import math
import os
from dataclasses import replace
from pathlib import Path

from wai_font.errors import InputFontError
from wai_font.fontio.opening import UNITS_PER_EM_RANGE, not_a_font
from wai_font.fontio.types import FontMetrics, FontSource
from wai_font.fontio.ufo.includes import include_base, project_root


def _ufo_win_metrics(ufo, path: Path) -> dict[str, int]:
    """The UFO's Windows clipping extent; unset, the ink's extent (what a compiler should derive)."""
    info = ufo.info
    ascender = info.ascender if info.ascender is not None else 0.8 * (info.unitsPerEm or 1000)
    descender = info.descender if info.descender is not None else -0.2 * (info.unitsPerEm or 1000)
    bounds = None
    if info.openTypeOS2WinAscent is None or info.openTypeOS2WinDescent is None:
        try:
            bounds = ufo.bounds
        except Exception as error:  # a missing component, a NaN point: ufoLib2 and fontTools pens raise many kinds
            raise not_a_font(path, f"its glyphs cannot be measured: {type(error).__name__} {error}") from error
    top = info.openTypeOS2WinAscent if info.openTypeOS2WinAscent is not None else max(ascender, bounds.yMax if bounds else 0)
    bottom = (info.openTypeOS2WinDescent if info.openTypeOS2WinDescent is not None
              else max(-descender, -bounds.yMin if bounds else 0))
    return {"win_ascent": _ufo_metric(path, "the Windows ascent", top),
            "win_descent": _ufo_metric(path, "the Windows descent", bottom)}


def _ufo_metric(path: Path, what: str, value: float) -> int:
    """``value`` as integer font units, refused when it is not finite or a font cannot hold it."""
    if not math.isfinite(value) or abs(value) > 32767:
        raise not_a_font(path, f"{what} in its fontinfo.plist is {value}, not a number of font units a font can hold")
    return int(round(value))


def _ufo_link_outside(path: Path) -> str | None:
    """The first file or folder of the UFO that is a symbolic link leading out of it, relative to it."""
    root = os.path.realpath(path)
    for folder, dirs, files in os.walk(path):
        for name in dirs + files:
            entry = os.path.join(folder, name)
            if os.path.islink(entry) and os.path.commonpath([root, os.path.realpath(entry)]) != root:
                return os.path.relpath(entry, path)
    return None


def _ufo_error(path: Path, error: Exception) -> InputFontError:
    """ufoLib's own sentence (it names the file and glyph), on one line, with the parser's reason."""
    detail = " ".join(str(error).split()).rstrip(".") or type(error).__name__
    cause = error.__cause__ or error.__context__
    # An XML parser's reason says where in the file it stopped; ufoLib's sentence alone does not.
    if isinstance(cause, SyntaxError) and str(cause):
        detail = f"{detail} ({' '.join(str(cause).split())})"
    if len(detail) > 400:
        detail = detail[:397] + "..."
    return InputFontError(f"{path} cannot be read as a UFO: {detail}; fix that file or export the UFO again.")


def _open_ufo(path: Path) -> FontSource:
    import ufoLib2

    if not path.is_dir():
        raise not_a_font(path, "a .ufo must be a folder")
    # ufoLib follows links; one leading out would let a UFO make wai-font read any file on the machine.
    outside = _ufo_link_outside(path)
    if outside is not None:
        raise InputFontError(
            f"{path} holds {outside}, a symbolic link to a place outside the UFO; replace the link with the file itself."
        )
    try:
        ufo = ufoLib2.Font.open(path, lazy=True)
        # What a master is drawn from, now; other layers (backgrounds) only when a designspace source names
        # one (load_layer): they are copied to an output as they are, never parsed.
        ufo.layers.defaultLayer.unlazify()
        ufo.data.unlazify()
        ufo.images.unlazify()
    except Exception as error:  # ufoLib: UFOLibError/GlifLibError; expat and plistlib errors beneath them
        raise _ufo_error(path, error) from error
    info = ufo.info
    low, high = UNITS_PER_EM_RANGE
    if info.unitsPerEm is not None and not low <= info.unitsPerEm <= high:
        raise not_a_font(path, f"its fontinfo.plist sets unitsPerEm to {info.unitsPerEm}; OpenType allows {low} to {high}")
    units_per_em = int(info.unitsPerEm or 1000)
    defaults = {"ascender": 0.8, "descender": -0.2, "capHeight": 0.7, "xHeight": 0.5}
    values = {key: getattr(info, key) if getattr(info, key) is not None else share * units_per_em
              for key, share in defaults.items()}
    metrics = FontMetrics(
        units_per_em=units_per_em,
        ascender=_ufo_metric(path, "the ascender", values["ascender"]),
        descender=_ufo_metric(path, "the descender", values["descender"]),
        cap_height=_ufo_metric(path, "the cap height", values["capHeight"]),
        x_height=_ufo_metric(path, "the x-height", values["xHeight"]),
        **_ufo_win_metrics(ufo, path),
    )
    return FontSource(
        path=path,
        format="ufo",
        flavor="UFO",
        is_variable=False,
        family=str(info.familyName or path.stem),
        style=str(info.styleName or "Regular"),
        metrics=metrics,
        ttfont=None,
        ufo=ufo,
    )


def load_layer(font: FontSource, name: str) -> None:
    """Read every glyph of the UFO layer ``name`` now (a designspace's layer source), so a damaged ``.glif``
    there is refused at opening like the default layer's.

    Raises:
        InputFontError: ufoLib cannot read a glyph of it.
    """
    try:
        font.ufo.layers[name].unlazify()
    except Exception as error:  # ufoLib: UFOLibError/GlifLibError; expat and plistlib errors beneath them
        raise _ufo_error(Path(font.path), error) from error


def open_ufo(path: Path, face: int | None, include_root: Path | None = None) -> FontSource:
    """The UFO at ``path``, checked as the module docstring says; a UFO is no collection, so ``face`` must be None.

    ``include_root``: the project root its features' includes must lie in; default
    :func:`~wai_font.fontio.ufo.includes.project_root` of the folder holding it.

    Raises:
        InputFontError: ``face`` given, not a folder, a link out of the UFO, ufoLib cannot read it, or a
            metric no font can hold.
    """
    if face is not None:
        raise InputFontError(f"{path} is a UFO, not a collection; leave out --face.")
    root = include_root if include_root is not None else project_root(include_base(path))
    return replace(_open_ufo(path), include_root=root)

"""Places in a design space: ``--location`` parsed, normalised as renderers normalise it, and shown.

``--location wght=700`` is given in the font's user coordinates (:func:`parse_location`).
:func:`normalize_location` normalises each value against its axis (min, default, max become -1, 0, 1,
linear in between), maps it through the axis's ``avar`` map, then rounds it to F2Dot14 as the
specification and renderers do (16.16 first): the result is the :data:`~wai_font.fontio.types.AxisLocation`
HarfBuzz and FreeType draw, and the one gvar tuples, CFF2 regions and a designspace's sources all reduce
to. The axes come from the font's format (:func:`font_axes`: ``fvar``/``avar`` of a binary font, the
``<axes>`` of a designspace, none for a UFO), so the arithmetic is the same for every format.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping

from fontTools.varLib.models import normalizeValue, piecewiseLinearMap

from wai_font.errors import ConfigError
from wai_font.fontio.registry import format_of
from wai_font.fontio.types import Axis, AxisLocation, FontSource

_PAIR_RE = re.compile(r"^\s*([A-Za-z0-9_ ]{1,4}?)\s*=\s*(\S+)\s*$")


def parse_location(text: str) -> dict[str, float]:
    """``"wght=700,opsz=12"`` -> ``{"wght": 700.0, "opsz": 12.0}``, user coordinates of the font's axes.

    Raises:
        ConfigError: an item that is not ``tag=number``, a value that is not a finite number, or an axis
            named twice.
    """
    location: dict[str, float] = {}
    for item in text.split(","):
        match = _PAIR_RE.match(item)
        if match is None:
            raise ConfigError(
                f"{{field:location}} {text!r} is not a list of axis=value pairs ({item.strip()!r} is not); "
                "write it like wght=700,opsz=12.", option="location"
            )
        tag, value = match.group(1), match.group(2)
        try:
            number = float(value)
        except ValueError:
            number = math.nan
        if not math.isfinite(number):
            raise ConfigError(f"{{field:location}} {tag}={value} is not a finite number; write it like {tag}=700.", option="location")
        if tag in location:
            raise ConfigError(f"{{field:location}} names the axis {tag!r} twice; give each axis once.", option="location")
        location[tag] = number
    return location


def font_axes(font: FontSource) -> tuple[list[Axis], dict[str, dict[float, float]]]:
    """The font's axes (user coordinates) and each axis's ``avar`` map (normalised -> normalised), from its format."""
    return format_of(font).axes(font)


def no_axes(font: FontSource) -> tuple[list[Axis], dict[str, dict[float, float]]]:
    """A static format's axes: none (what a UFO's :attr:`FormatHandler.axes <wai_font.fontio.registry.FormatHandler.axes>` is)."""
    return [], {}


def _location_text(user: Mapping[str, float]) -> str:
    return ",".join(f"{tag}={value:g}" for tag, value in user.items())


def _to_16_16(value: float) -> int:
    return int(math.floor(value * 65536 + 0.5))


def normalize_location(font: FontSource, user: Mapping[str, float]) -> AxisLocation:
    """User coordinates (``{"wght": 700}``) -> the normalised :data:`AxisLocation` renderers use.

    Each value is normalised against its ``fvar`` axis (min..default -> -1..0, default..max -> 0..1),
    mapped through ``avar``, and rounded to F2Dot14 the way the OpenType specification says (16.16
    first), so the location is the one HarfBuzz and FreeType draw; axes not named stay at their default. An empty
    mapping is the default location ``()``.

    Raises:
        ConfigError: the font has no axes, an axis tag the font lacks (the message lists the font's
            tags), or a value outside its axis's range.
    """
    if not user:
        return ()
    axes, maps = font_axes(font)
    if not axes:
        raise ConfigError(
            f"{{field:location}} {_location_text(user)} was given, but {font.path.name} is not a variable font (it has no "
            "axes); leave out {field:location}.", option="location"
        )
    by_tag = {tag: (low, default, high) for tag, low, default, high in axes}
    location = []
    for tag, value in user.items():
        if tag not in by_tag:
            raise ConfigError(
                f"{{field:location}} names the axis {tag!r}, which {font.path.name} does not have; its axes are "
                f"{', '.join(by_tag)}: use one of those.", option="location"
            )
        low, default, high = by_tag[tag]
        if not low <= value <= high:
            raise ConfigError(
                f"{{field:location}} {tag}={value:g} is outside the {tag} axis of {font.path.name} ({low:g}..{high:g}); "
                "give a value in that range.", option="location"
            )
        normalised = _to_16_16(normalizeValue(value, (low, default, high)))
        if tag in maps:
            normalised = _to_16_16(piecewiseLinearMap(normalised / 65536, maps[tag]))
        # The OpenType spec's rounding from 16.16 to F2Dot14 (add 2, shift right by 2), as HarfBuzz and
        # FreeType do: rounding the float directly can land one step away from what they draw.
        normalised = ((normalised + 2) >> 2) / 16384
        if normalised != 0.0:
            location.append((tag, normalised))
    return tuple(sorted(location))


def location_label(location: AxisLocation) -> str:
    """``wght=0.5,wdth=-1`` for a normalised location; ``the default`` for ``()``."""
    return ",".join(f"{tag}={value:g}" for tag, value in location) or "the default"

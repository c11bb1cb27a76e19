"""A designspace's masters: where each source sits in the design space and where its glyphs are.

A foundry keeps a variable family as one ``.designspace`` (fontTools.designspaceLib) naming its axes,
its masters (each a UFO, or one layer of a UFO: a *layer source*, often a sparse intermediate master)
and its instances; ``fontmake -m Family.designspace -o variable`` interpolates the masters into the
variable font. Opened (:func:`wai_font.fontio.designspace.reader.open_designspace`), it is one
:class:`~wai_font.fontio.types.FontSource` of format ``designspace`` whose ``designspace`` field holds
every master as a :class:`DesignspaceMasters`: the default source first, each
:class:`DesignspaceMaster` with its normalised location and the layer it draws from.

Locations. A source sits at a *design* location (after the axis ``map``); the compiled font's
normalised coordinate of that source is the design value scaled to -1..0..1 between the mapped
minimum, default and maximum (``DesignSpaceDocument.normalizeLocation``), which is what ``avar``
gives for it in the built font. Each master's location is that, rounded to F2Dot14 as gvar and CFF2
regions store it, in the :data:`~wai_font.fontio.types.AxisLocation` form (sorted by tag, zeros left
out). Messages show a location with :func:`shown_location` and an outline's structure with
:func:`describe_segments`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import ufoLib2

from wai_font.fontio.types import Axis, AxisLocation, FontSource

@dataclass(frozen=True)
class DesignspaceMaster:
    """One source of a designspace: where it sits and where its glyphs are."""

    name: str
    """The source's name in the document (``master.Black``), or its UFO's file name when it has none."""
    location: AxisLocation
    """Normalised location, ``()`` for the default master."""
    font: FontSource
    """The source's UFO, opened (shared by every source of the same file)."""
    layer: str | None
    """The UFO layer holding this master's glyphs, or None for the UFO's default layer."""
    user_location: tuple[tuple[str, float], ...] = ()
    """Where the source sits in user coordinates (the axes' ``map`` undone), every axis, by tag in document order."""

    def glyphs(self) -> ufoLib2.objects.Layer:
        """The layer this master draws from."""
        layers = self.font.ufo.layers
        return layers[self.layer] if self.layer is not None else layers.defaultLayer


@dataclass(frozen=True)
class DesignspaceMasters:
    """A designspace's masters, opened: ``masters[0]`` is the default source, the others follow in document order."""

    masters: tuple[DesignspaceMaster, ...]
    axes: tuple[Axis, ...]
    """``(tag, minimum, default, maximum)`` in user coordinates, in document order."""
    maps: Mapping[str, Mapping[float, float]]
    """Per mapped axis, its ``map`` as the built font's ``avar`` holds it (normalised user -> normalised design)."""

    @property
    def tags(self) -> tuple[str, ...]:
        return tuple(axis[0] for axis in self.axes)

    @property
    def default(self) -> DesignspaceMaster:
        return self.masters[0]


def masters_of(font: FontSource) -> DesignspaceMasters:
    """The masters of a font opened from a designspace.

    Raises:
        ValueError: ``font`` was opened from something else.
    """
    if font.designspace is None:
        raise ValueError(f"{font.path} was not opened as a designspace")
    return font.designspace


def master_at(masters: DesignspaceMasters, user: Mapping[str, float]) -> DesignspaceMaster | None:
    """The master at user location ``user`` (axes not named at their default), or None when no master is there."""
    defaults = {tag: default for tag, _, default, _ in masters.axes}
    wanted = {tag: float(user.get(tag, default)) for tag, default in defaults.items()}
    for master in masters.masters:
        if all(abs(dict(master.user_location).get(tag, defaults[tag]) - value) < 1e-6 for tag, value in wanted.items()):
            return master
    return None


def shown_user_locations(masters: DesignspaceMasters) -> str:
    """``pole_0 wght=200, pole_1 wght=400`` for a message: each master's name and user location."""
    return ", ".join(f"{master.name} " + ",".join(f"{tag}={value:g}" for tag, value in master.user_location)
                     for master in masters.masters)


def shown_location(location: AxisLocation) -> str:
    """``wght=1`` (normalised) for a master's location in a message; ``the default location`` for ``()``."""
    return ", ".join(f"{tag}={value:g}" for tag, value in location) or "the default location"


def describe_segments(shape: Sequence[int]) -> str:
    """``3 contours of 12, 8, 8 segments`` for a list of segment counts."""
    counts = ", ".join(str(length) for length in shape)
    return f"{len(shape)} contour{'s' if len(shape) != 1 else ''} of {counts} segments"

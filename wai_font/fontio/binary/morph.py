"""A morph axis: the alternate slides from the letter to the concept drawing along a private axis.

``--morph-axis`` gives the font a variation axis of its own, ``MRPH`` (0 to 100, default 100), along
which only the alternates vary: at 100 each alternate is the concept drawing, at 0 the letter it was
optimised from (the subdivided base, which has the optimised outline's points, so the two interpolate
point by point), and in between the point-wise blend. With the stylistic set on, CSS
``font-variation-settings: "MRPH" 0..100`` animates the B into the bear. The default is 100 so that the
stylistic set alone shows the concept, as without the axis.

In normalised coordinates the letter sits at ``MRPH = -1``: each alternate master at location ``L`` gets
a twin at ``L + (MRPH, -1)`` holding the letter there (:func:`with_morph`), so a variable input keeps its
axes and its alternates' masters double; a static TrueType input becomes a variable font with this one
axis. Adding the axis touches every place that counts axes (:func:`add_morph_axis`): ``fvar`` (axis and
named instances), ``avar`` (an identity map), ``STAT`` (a design axis), and every item variation store
(HVAR, VVAR, MVAR, GDEF), whose regions must list every axis. Existing variation data never mentions
the new axis, so everything else of the font is the same at every MRPH value.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from fontTools.ttLib import TTFont, newTable
from fontTools.ttLib.tables import otTables as ot
from fontTools.ttLib.tables._f_v_a_r import Axis

from wai_font.errors import InputFontError
from wai_font.fontio.reader import FontSource
from wai_font.fontio.types import MasterOutline, VaryingOutline

MORPH_AXIS = "MRPH"
"""The axis tag: uppercase, so it is a private (foundry-defined) axis under OpenType's registration rules."""
MORPH_RANGE = (0.0, 100.0, 100.0)
"""min, default, max in design units: 0 the letter, 100 the concept drawing."""
LETTER = -1.0
"""Where the letter sits on the axis, normalised."""
_NO_VARIATION_STORES = ("HVAR", "VVAR", "MVAR", "GDEF")


def _problem(ttfont: TTFont | None) -> str | None:
    if ttfont is None:
        return "needs a binary TrueType font (.ttf); compile the source first, or build on its .ttf"
    if "glyf" not in ttfont:
        return "needs TrueType (glyf) outlines, and this font has CFF ones (they would have to become CFF2); build on a .ttf"
    if "fvar" in ttfont and any(axis.axisTag == MORPH_AXIS for axis in ttfont["fvar"].axes):
        return f"cannot add a {MORPH_AXIS} axis: the font has one already; leave out --morph-axis"
    return None


def check_morphable(font: FontSource) -> None:
    """Refuse, before any work, a font the axis cannot be added to: a source, CFF outlines, an MRPH axis already.

    Raises:
        InputFontError: one line naming the font and what to do.
    """
    if (problem := _problem(font.ttfont)) is not None:
        raise InputFontError(f"--morph-axis {problem} ({font.path.name}).")


def add_morph_axis(ttfont: TTFont, axis_name: str = "Morph") -> None:
    """Give ``ttfont`` the MRPH axis (see the module docstring); a static font becomes variable."""
    if (problem := _problem(ttfont)) is not None:
        raise InputFontError(f"--morph-axis {problem}.")
    ttfont.ensureDecompiled()  # lazy gvar data would be read back with the new axis count
    name_id = ttfont["name"].addMultilingualName({"en": axis_name}, ttFont=ttfont, minNameID=256)
    axis = Axis()
    axis.axisTag, axis.axisNameID, axis.flags = MORPH_AXIS, name_id, 0
    axis.minValue, axis.defaultValue, axis.maxValue = MORPH_RANGE
    if "fvar" not in ttfont:
        ttfont["fvar"] = newTable("fvar")
        ttfont["fvar"].axes, ttfont["fvar"].instances = [], []
        ttfont["gvar"] = newTable("gvar")
        ttfont["gvar"].version, ttfont["gvar"].reserved, ttfont["gvar"].variations = 1, 0, {}
    ttfont["fvar"].axes.append(axis)
    for instance in ttfont["fvar"].instances:
        instance.coordinates[MORPH_AXIS] = MORPH_RANGE[1]
    if "avar" in ttfont:
        ttfont["avar"].segments[MORPH_AXIS] = {-1.0: -1.0, 0.0: 0.0, 1.0: 1.0}
    _add_stat_axis(ttfont, name_id)
    for tag in _NO_VARIATION_STORES:
        store = getattr(ttfont[tag].table, "VarStore", None) if tag in ttfont else None
        if store is not None:
            _widen_regions(store)


def _add_stat_axis(ttfont: TTFont, name_id: int) -> None:
    if "STAT" not in ttfont:
        from fontTools.otlLib.builder import buildStatTable

        buildStatTable(ttfont, [{"tag": MORPH_AXIS, "name": ttfont["name"].getDebugName(name_id), "values": []}])
        return
    stat = ttfont["STAT"].table
    record = ot.AxisRecord()
    record.AxisTag, record.AxisNameID = MORPH_AXIS, name_id
    if stat.DesignAxisRecord is None:
        stat.DesignAxisRecord = ot.AxisRecordArray()
        stat.DesignAxisRecord.Axis = []
    record.AxisOrdering = len(stat.DesignAxisRecord.Axis)
    stat.DesignAxisRecord.Axis.append(record)
    stat.DesignAxisCount = len(stat.DesignAxisRecord.Axis)


def _widen_regions(store: ot.VarStore) -> None:
    """Every region lists every fvar axis: the new one spans nothing, so the region ignores it."""
    regions = store.VarRegionList
    for region in regions.Region:
        axis = ot.VarRegionAxis()
        axis.StartCoord = axis.PeakCoord = axis.EndCoord = 0.0
        region.VarRegionAxis.append(axis)
    regions.RegionAxisCount += 1


def with_morph(alternate: VaryingOutline, letter: Sequence[Sequence[np.ndarray]]) -> VaryingOutline:
    """The alternate's masters plus, for each, a twin at ``MRPH = -1`` holding ``letter[k]`` (the letter there).

    Raises:
        ValueError: a letter master is not point-compatible with its alternate master.
    """
    twins = []
    for master, drawn in zip(alternate.masters, letter, strict=True):
        if [np.shape(c) for c in drawn] != [np.shape(c) for c in master.contours]:
            raise ValueError("the letter and the alternate must have the same points to morph")
        location = tuple(sorted((*master.location, (MORPH_AXIS, LETTER))))
        twins.append(MasterOutline(location=location, contours=tuple(np.asarray(c, dtype=np.float64) for c in drawn),
                                   advance=master.advance))
    return VaryingOutline(masters=(*alternate.masters, *twins))

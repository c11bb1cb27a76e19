"""The morph axis added to a binary font's tables: every place that counts axes learns of ``MRPH``.

What the axis is and which fonts can take it is :mod:`wai_font.fontio.morph`; this is the table work the
binary writer does before it adds the alternates (:func:`add_morph_axis`). Adding the axis touches
``fvar`` (the axis, and the named instances at its default), ``avar`` (an identity map), ``STAT`` (a
design axis), and every item variation store (HVAR, VVAR, MVAR, GDEF), whose regions must list every
axis. A static TrueType font gets an empty ``gvar`` and becomes variable. Existing variation data never
mentions the new axis, so everything else of the font is the same at every MRPH value.
"""

from __future__ import annotations

from fontTools.ttLib import TTFont, newTable
from fontTools.ttLib.tables import otTables as ot
from fontTools.ttLib.tables._f_v_a_r import Axis

from wai_font.errors import InputFontError
from wai_font.fontio.morph import MORPH_AXIS, MORPH_RANGE, morph_problem

_NO_VARIATION_STORES = ("HVAR", "VVAR", "MVAR", "GDEF")


def add_morph_axis(ttfont: TTFont, axis_name: str = "Morph") -> None:
    """Give ``ttfont`` the MRPH axis (see the module docstring); a static font becomes variable."""
    if (problem := morph_problem(ttfont)) is not None:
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



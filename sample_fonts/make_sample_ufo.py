"""Make QuicksandSample-Regular.ufo, a small designer-style UFO source, from Quicksand-Regular.ttf.

The UFO is what a type designer's source looks like, only small: ASCII letters, figures and a few
punctuation glyphs with their TrueType outlines (reversed to the PostScript direction, as UFO sources
store them), accented letters kept as components, top/bottom anchors on the bases and ``_top`` /
``_bottom`` anchors on combining marks (real values from Quicksand's mark feature), kerning groups
``public.kern1.*`` / ``public.kern2.*`` with pairs measured from Quicksand's GPOS by HarfBuzz, and a
hand-written ``features.fea`` holding a ``liga`` (fi, fl) and an ``ss01`` "Slashed zero" with
featureNames, so a test can check that existing features shape as before after wai-font adds its own.

Run from anywhere: ``python sample_fonts/make_sample_ufo.py``. The output is deterministic.
Quicksand is under the SIL Open Font License 1.1 (see Quicksand-COPYRIGHT.txt); so is this derivative.
"""

from __future__ import annotations

import shutil
import string
from pathlib import Path

import ufoLib2
import uharfbuzz as hb
from fontTools.pens.pointPen import ReverseContourPointPen
from fontTools.ttLib import TTFont

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "Quicksand-Regular.ttf"
OUTPUT = HERE / "QuicksandSample-Regular.ufo"

BASE_GLYPHS = (
    [".notdef", "space", "period", "comma", "slash"]
    + list(string.ascii_uppercase)
    + list(string.ascii_lowercase)
    + ["zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine"]
    + ["dotlessi", "uni0237", "fi", "fl", "acutecomb", "acutecomb.case", "uni0307", "dotbelowcomb"]
)
COMPOSITES = ["Aacute", "Eacute", "aacute", "eacute"]
MARKS = {"acutecomb": "top", "acutecomb.case": "top", "uni0307": "top", "dotbelowcomb": "bottom"}
POSTSCRIPT_NAMES = {"B": "uni0042", "fi": "uniFB01", "fl": "uniFB02"}

# Kerning groups: which glyphs share a kerning class on each side (a designer's choice; the values
# below come from the real font for the group's first member).
KERN1 = {"B": ["B", "D", "P", "R"], "O": ["O", "Q"], "T": ["T"], "V": ["V", "W"], "o": ["o", "b", "p"]}
KERN2 = {"B": ["B", "D", "E", "P", "R"], "O": ["O", "C", "G", "Q"], "T": ["T"], "V": ["V", "W"], "o": ["o", "e"]}
GLYPH_PAIRS = [("A", "B"), ("B", "A"), ("B", "period"), ("comma", "B"), ("L", "T"), ("Y", "o")]

FEATURES = """\
languagesystem DFLT dflt;
languagesystem latn dflt;
languagesystem latn TRK;

feature liga {
    sub f i by fi;
    sub f l by fl;
} liga;

feature ss01 {
    featureNames {
        name "Slashed zero";
    };
    sub zero by zero.slash;
} ss01;
"""


def _pair_kerning(blob: bytes, cmap: dict[int, str], left: str, right: str) -> int:
    """The kern feature's adjustment between two glyphs of the source font, as HarfBuzz applies it."""
    reverse = {name: code for code, name in sorted(cmap.items(), reverse=True)}
    font = hb.Font(hb.Face(blob))
    advances = []
    for features in ({"kern": True}, {"kern": False}):
        buf = hb.Buffer()
        buf.add_codepoints([reverse[left], reverse[right]])
        buf.guess_segment_properties()
        hb.shape(font, buf, features)
        advances.append(buf.glyph_positions[0].x_advance)
    return advances[0] - advances[1]


def _anchors(tt: TTFont) -> dict[str, list[tuple[str, int, int]]]:
    """Anchors of every glyph from the MarkBasePos lookups, class names taken from a known mark."""
    found: dict[str, dict[str, tuple[int, int]]] = {}
    for lookup in tt["GPOS"].table.LookupList.Lookup:
        if lookup.LookupType != 4:
            continue
        for sub in lookup.SubTable:
            marks = sub.MarkCoverage.glyphs
            class_names: dict[int, str] = {}
            for mark, name in (("acutecomb", "top"), ("dotbelowcomb", "bottom")):
                if mark in marks:
                    class_names[sub.MarkArray.MarkRecord[marks.index(mark)].Class] = name
            for glyph, record in zip(sub.MarkCoverage.glyphs, sub.MarkArray.MarkRecord):
                if record.Class in class_names:
                    anchor = record.MarkAnchor
                    found.setdefault(glyph, {})["_" + class_names[record.Class]] = (anchor.XCoordinate, anchor.YCoordinate)
            for glyph, record in zip(sub.BaseCoverage.glyphs, sub.BaseArray.BaseRecord):
                for cls, name in class_names.items():
                    anchor = record.BaseAnchor[cls]
                    if anchor is not None:
                        found.setdefault(glyph, {})[name] = (anchor.XCoordinate, anchor.YCoordinate)
    return {g: [(n, x, y) for n, (x, y) in sorted(a.items())] for g, a in found.items()}


def copy_font_info(tt: TTFont, info) -> None:
    """Copy the source font's metrics, copyright, licence, designer and vendor into a UFO's fontinfo."""
    os2, hhea, head = tt["OS/2"], tt["hhea"], tt["head"]
    info.unitsPerEm = head.unitsPerEm
    info.ascender = hhea.ascent
    info.descender = hhea.descent
    info.capHeight = os2.sCapHeight
    info.xHeight = os2.sxHeight
    info.openTypeHheaAscender, info.openTypeHheaDescender, info.openTypeHheaLineGap = hhea.ascent, hhea.descent, hhea.lineGap
    info.openTypeOS2TypoAscender, info.openTypeOS2TypoDescender = os2.sTypoAscender, os2.sTypoDescender
    info.openTypeOS2TypoLineGap = os2.sTypoLineGap
    info.openTypeOS2WinAscent, info.openTypeOS2WinDescent = os2.usWinAscent, os2.usWinDescent
    info.copyright = tt["name"].getDebugName(0)
    info.openTypeNameLicense = (
        "This Font Software is licensed under the SIL Open Font License, Version 1.1. "
        "This license is available with a FAQ at: http://scripts.sil.org/OFL"
    )
    info.openTypeNameLicenseURL = "http://scripts.sil.org/OFL"
    info.openTypeNameDesigner = tt["name"].getDebugName(9)
    info.openTypeOS2VendorID = os2.achVendID


def make_sample_ufo(source: Path = SOURCE, output: Path = OUTPUT) -> Path:
    """Write the sample UFO from the Quicksand TTF and return its path (replacing an older one)."""
    tt = TTFont(source)
    glyph_set = tt.getGlyphSet()
    cmap = tt.getBestCmap()
    codes: dict[str, list[int]] = {}
    for code, name in sorted(cmap.items()):
        codes.setdefault(name, []).append(code)
    anchors = _anchors(tt)
    hmtx = tt["hmtx"]

    ufo = ufoLib2.Font()
    for name in BASE_GLYPHS + COMPOSITES:
        glyph = ufo.newGlyph(name)
        glyph.width = hmtx[name][0]
        glyph.unicodes = codes.get(name, [])
        tt_glyph = tt["glyf"][name]
        if tt_glyph.isComposite():
            missing = {c.glyphName for c in tt_glyph.components} - set(BASE_GLYPHS)
            if missing:
                raise ValueError(f"{name} uses {sorted(missing)}: add them to BASE_GLYPHS")
            for component in tt_glyph.components:
                glyph.components.append(ufoLib2.objects.Component(component.glyphName, (1, 0, 0, 1, component.x, component.y)))
        else:
            # TrueType outers run clockwise; UFO sources use the PostScript (counter-clockwise) convention.
            glyph_set[name].drawPoints(ReverseContourPointPen(glyph.getPointPen()))
        for anchor_name, x, y in anchors.get(name, []):
            if name in MARKS and anchor_name.lstrip("_") != MARKS[name]:
                continue
            glyph.appendAnchor({"name": anchor_name, "x": x, "y": y})

    slashed = ufo.newGlyph("zero.slash")
    slashed.width = hmtx["zero"][0]
    slashed.components.append(ufoLib2.objects.Component("zero"))
    offset = (hmtx["zero"][0] - hmtx["slash"][0]) // 2
    slashed.components.append(ufoLib2.objects.Component("slash", (1, 0, 0, 0.8, offset, 80)))

    blob = source.read_bytes()
    for side, table in (("public.kern1.", KERN1), ("public.kern2.", KERN2)):
        for key, members in table.items():
            ufo.groups[side + key] = list(members)
    for left, left_members in KERN1.items():
        for right, right_members in KERN2.items():
            value = _pair_kerning(blob, cmap, left_members[0], right_members[0])
            if value:
                ufo.kerning[("public.kern1." + left, "public.kern2." + right)] = value
    for left, right in GLYPH_PAIRS:
        ufo.kerning[(left, right)] = _pair_kerning(blob, cmap, left, right) or -20

    order = BASE_GLYPHS + ["zero.slash"] + COMPOSITES
    ufo.lib["public.glyphOrder"] = order
    ufo.lib["public.postscriptNames"] = dict(POSTSCRIPT_NAMES)
    categories = {name: "mark" for name in MARKS} | {"fi": "ligature", "fl": "ligature"}
    categories |= {name: "base" for name in order if name not in categories and name not in (".notdef", "space")}
    ufo.lib["public.openTypeCategories"] = categories
    ufo.features.text = FEATURES

    info = ufo.info
    info.familyName = "Quicksand Sample"
    info.styleName = "Regular"
    info.styleMapFamilyName = "Quicksand Sample"
    info.styleMapStyleName = "regular"
    info.openTypeNamePreferredFamilyName = "Quicksand Sample"
    info.openTypeNamePreferredSubfamilyName = "Regular"
    info.postscriptFontName = "QuicksandSample-Regular"
    info.postscriptFullName = "Quicksand Sample Regular"
    info.versionMajor, info.versionMinor = 3, 0
    copy_font_info(tt, info)

    if output.exists():
        shutil.rmtree(output)
    ufo.save(output)
    return output


if __name__ == "__main__":
    print(make_sample_ufo())

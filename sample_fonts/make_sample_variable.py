"""Make the variable samples InterSampleVF.otf and InterSample.designspace from InterSubset-Roman.var.ttf.

Both are small, real, multi-master fonts for the tests of alternates that vary (issue 7):

- ``InterSampleVF.otf``: a variable CFF2 font with one ``wght`` axis (100..900, default 400) compiled by
  ``ufo2ft.compileVariableCFF2`` from three masters (Thin, Regular, Black), with named instances and a
  ``STAT`` table.
- ``InterSample.designspace`` with two UFO masters, ``InterSample-Regular.ufo`` (wght 400, the default)
  and ``InterSample-Black.ufo`` (wght 900), and instances Regular, Bold and Black: what a foundry keeps
  as its sources. The default master carries the designer's ``features.fea`` (an ``ss01`` "Open
  digits"); fontmake takes the features from the default master only.

How a master is made: ``fontTools.varLib.instancer`` pins the Inter variable font at one weight
(overlaps kept, so every master keeps the same contours and points: the gvar deltas move points, they
never add or remove any), then each glyph of a small set (A-Z, a-z, 0-9, space and a few punctuation
glyphs, plus the two open digits) is drawn into a UFO glyph. The TrueType quadratics are raised to their
exact cubics (handles rounded to whole units) and the contours reversed to the PostScript direction, as
cubic UFO sources store them; the conversion depends only on the on/off-curve flags, which gvar never
changes, so the masters stay point-compatible. Composite glyphs are decomposed. Kerning pairs are measured from Inter's GPOS with
HarfBuzz at each master's weight, the same pairs in every master.

Run from anywhere: ``python sample_fonts/make_sample_variable.py``. The outputs are deterministic
(``SOURCE_DATE_EPOCH`` is fixed here for the binary). Inter is under the SIL Open Font License 1.1 (see
Inter-COPYRIGHT.txt); so are these derivatives, renamed "Inter Sample".
"""

from __future__ import annotations

import os
import runpy
import shutil
import string
from pathlib import Path

import ufoLib2
import uharfbuzz as hb
from fontTools.designspaceLib import (
    AxisDescriptor,
    AxisLabelDescriptor,
    DesignSpaceDocument,
    InstanceDescriptor,
    SourceDescriptor,
)
from fontTools.pens.basePen import BasePen
from fontTools.pens.recordingPen import DecomposingRecordingPen
from fontTools.pens.reverseContourPen import ReverseContourPen
from fontTools.pens.roundingPen import RoundingPen
from fontTools.ttLib import TTFont
from fontTools.varLib import instancer

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "InterSubset-Roman.var.ttf"
VARIABLE_OUTPUT = HERE / "InterSampleVF.otf"
DESIGNSPACE_OUTPUT = HERE / "InterSample.designspace"
# The sibling script's fontinfo copier (metrics, copyright, licence), shared rather than written twice.
copy_font_info = runpy.run_path(str(HERE / "make_sample_ufo.py"))["copy_font_info"]

FAMILY = "Inter Sample"
SOURCE_DATE_EPOCH = "1765756800"
"""2025-12-15 00:00 UTC: the binary's head.created/modified, so reruns give the same bytes."""

# Production name -> code point; the source names every glyph uniXXXX.
PUNCTUATION = {
    "space": 0x20, "exclam": 0x21, "quotesingle": 0x27, "comma": 0x2C, "hyphen": 0x2D,
    "period": 0x2E, "slash": 0x2F, "colon": 0x3A, "question": 0x3F,
}
LETTERS = {char: ord(char) for char in string.ascii_uppercase + string.ascii_lowercase}
DIGITS = {
    name: 0x30 + index
    for index, name in enumerate(["zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine"])
}
CODES = PUNCTUATION | LETTERS | DIGITS
# Unencoded alternates the designer's ss01 reaches: Inter's open 4 and 6 (its own ss01 does the same).
ALTERNATES = {"four.ss01": "uniE06E", "six.ss01": "uniE06F"}
GLYPH_ORDER = [".notdef"] + list(CODES) + list(ALTERNATES)

KERN_PAIRS = [("A", "V"), ("A", "T"), ("L", "T"), ("T", "o"), ("V", "a"), ("Y", "o"), ("P", "comma"), ("F", "period")]

FEATURES = """\
languagesystem DFLT dflt;
languagesystem latn dflt;

feature ss01 {
    featureNames {
        name "Open digits";
    };
    sub four by four.ss01;
    sub six by six.ss01;
} ss01;
"""

# (style name, wght): the three masters of the CFF2 font; the designspace uses Regular and Black.
MASTERS = [("Thin", 100), ("Regular", 400), ("Black", 900)]
INSTANCES = [("Thin", 100), ("Light", 300), ("Regular", 400), ("Medium", 500), ("Bold", 700), ("Black", 900)]
DESIGNSPACE_INSTANCES = [("Regular", 400), ("Bold", 700), ("Black", 900)]


class _CubicPen(BasePen):
    """Forwards to a segment pen with every TrueType quadratic raised to its exact cubic (BasePen's own)."""

    def __init__(self, out) -> None:
        super().__init__(None)
        self.out = out

    def _moveTo(self, pt):
        self.out.moveTo(pt)

    def _lineTo(self, pt):
        self.out.lineTo(pt)

    def _curveToOne(self, pt1, pt2, pt3):
        self.out.curveTo(pt1, pt2, pt3)

    def _closePath(self):
        self.out.closePath()

    def _endPath(self):
        self.out.endPath()


def _source_name(tt: TTFont, name: str) -> str:
    if name == ".notdef":
        return name
    if name in ALTERNATES:
        return ALTERNATES[name]
    return tt.getBestCmap()[CODES[name]]


def _kerning(blob: bytes, cmap: dict[int, str], wght: int) -> dict[tuple[str, str], int]:
    """The kern feature's adjustment for each of KERN_PAIRS at one weight, as HarfBuzz applies it."""
    font = hb.Font(hb.Face(blob))
    font.set_variations({"wght": wght})
    values = {}
    for left, right in KERN_PAIRS:
        advances = []
        for features in ({"kern": True}, {"kern": False}):
            buf = hb.Buffer()
            buf.add_codepoints([CODES[left], CODES[right]])
            buf.guess_segment_properties()
            hb.shape(font, buf, features)
            advances.append(buf.glyph_positions[0].x_advance)
        values[(left, right)] = advances[0] - advances[1]
    return values


def make_master(source: Path, style: str, wght: int) -> ufoLib2.Font:
    """One UFO master: the Inter variable font pinned at ``wght``, the sample's glyphs drawn as cubics."""
    blob = source.read_bytes()
    tt = instancer.instantiateVariableFont(
        TTFont(source), {"wght": wght}, overlap=instancer.OverlapMode.KEEP_AND_DONT_SET_FLAGS
    )
    glyph_set = tt.getGlyphSet()
    hmtx = tt["hmtx"]

    ufo = ufoLib2.Font()
    for name in GLYPH_ORDER:
        source_name = _source_name(tt, name)
        glyph = ufo.newGlyph(name)
        glyph.width = hmtx[source_name][0]
        if name in CODES:
            glyph.unicodes = [CODES[name]]
        recording = DecomposingRecordingPen(glyph_set)
        glyph_set[source_name].draw(recording)
        # TrueType outers run clockwise; cubic UFO sources use the PostScript (counter-clockwise) one.
        # Handles rounded to whole units, as a designer's cubic source has them.
        recording.replay(_CubicPen(ReverseContourPen(RoundingPen(glyph.getPen()))))

    ufo.kerning.update(_kerning(blob, TTFont(source).getBestCmap(), wght))
    ufo.lib["public.glyphOrder"] = list(GLYPH_ORDER)
    ufo.lib["public.openTypeCategories"] = {name: "base" for name in GLYPH_ORDER if name not in (".notdef", "space")}
    ufo.features.text = FEATURES

    info = ufo.info
    info.familyName = FAMILY
    info.styleName = style
    info.styleMapFamilyName = FAMILY if style in ("Regular", "Bold") else f"{FAMILY} {style}"
    info.styleMapStyleName = "bold" if style == "Bold" else "regular"
    info.postscriptFontName = f"{FAMILY.replace(' ', '')}-{style}"
    info.openTypeOS2WeightClass = wght
    info.versionMajor, info.versionMinor = 4, 0
    info.openTypeHeadCreated = "2025/12/15 00:00:00"
    copy_font_info(tt, info)
    return ufo


def _document(
    masters: list[tuple[str, int, ufoLib2.Font, str | None]], instances: list[tuple[str, int]]
) -> DesignSpaceDocument:
    """A wght designspace over the given masters; the axis labels give STAT its entries."""
    document = DesignSpaceDocument()
    weights = [wght for _, wght, _, _ in masters]
    axis = AxisDescriptor()
    axis.tag, axis.name = "wght", "Weight"
    axis.minimum, axis.default, axis.maximum = min(weights), 400, max(weights)
    axis.axisLabels = [
        AxisLabelDescriptor(name=style, userValue=wght, elidable=wght == 400)
        for style, wght in INSTANCES
        if axis.minimum <= wght <= axis.maximum
    ]
    document.addAxis(axis)
    for style, wght, ufo, filename in masters:
        source = SourceDescriptor()
        source.font = ufo
        source.filename = filename
        source.familyName, source.styleName = FAMILY, style
        source.name = f"master.{style}"
        source.location = {"Weight": wght}
        document.addSource(source)
    for style, wght in instances:
        instance = InstanceDescriptor()
        instance.familyName, instance.styleName = FAMILY, style
        instance.name = f"instance.{style}"
        instance.postScriptFontName = f"{FAMILY.replace(' ', '')}-{style}"
        instance.location = {"Weight": wght}
        document.addInstance(instance)
    return document


def make_variable_font(source: Path = SOURCE, output: Path = VARIABLE_OUTPUT) -> Path:
    """Compile the three-master variable CFF2 font and return its path."""
    import ufo2ft

    masters = [(style, wght, make_master(source, style, wght), None) for style, wght in MASTERS]
    document = _document(masters, INSTANCES)
    os.environ["SOURCE_DATE_EPOCH"] = SOURCE_DATE_EPOCH
    font = ufo2ft.compileVariableCFF2(document, optimizeCFF=ufo2ft.CFFOptimization.SUBROUTINIZE)
    font.save(output)
    return output


def make_designspace(source: Path = SOURCE, output: Path = DESIGNSPACE_OUTPUT) -> Path:
    """Write the two-master designspace and its UFOs next to it (replacing older ones) and return its path."""
    masters = []
    for style, wght in (("Regular", 400), ("Black", 900)):
        filename = f"{FAMILY.replace(' ', '')}-{style}.ufo"
        ufo = make_master(source, style, wght)
        if style != "Regular":
            # fontmake reads the features of the default master only; a designer keeps them there.
            ufo.features.text = ""
        target = output.parent / filename
        if target.exists():
            shutil.rmtree(target)
        ufo.save(target)
        masters.append((style, wght, ufo, filename))
    document = _document(masters, DESIGNSPACE_INSTANCES)
    for instance in document.instances:
        instance.filename = f"instances/{instance.postScriptFontName}.ufo"
    document.write(output)
    return output


if __name__ == "__main__":
    print(make_variable_font())
    print(make_designspace())

"""The values fontio hands up to the rest of wai-font, and the opened font every format gives.

An opened font is a :class:`FontSource`, whatever the format (:data:`FontFormat`): its names, metrics
and the loaded fontTools ``TTFont`` or ufoLib2 ``Font``; every public call of fontio takes one.

A glyph leaves fontio as :class:`CubicGlyph`: closed cubic contours in font units (y up), whatever the
source format was (TrueType quadratics are raised exactly, lines become cubics with handles at 1/3 and
2/3, composites are decomposed). Each contour is one ``float64`` array of shape ``(3k, 2)`` holding k
cubic segments ``[p0, c1, c2, p1, c1, c2, p2, ...]``; the segment after the last on-curve point closes
back to ``p0`` implicitly. This is the same layout :func:`wai_font.render.rasterize_contours` takes, so a
contour can go from a font to the rasterizer with only a change of frame.

Contour direction is kept as the font stores it; the writer restores the output format's convention
from geometry, so callers never have to care about direction.

A variable font's or designspace's glyph is a :class:`VaryingOutline` (one :class:`MasterOutline` per
master, at an :data:`AxisLocation`; axes are :data:`Axis` tuples); a write is described by a
:class:`WriteReport` and its output's :data:`OutputKind`, a font by a :class:`FontInfo`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

if TYPE_CHECKING:
    import ufoLib2
    from fontTools.ttLib import TTFont

FontFormat = Literal["ttf", "otf", "ufo", "designspace", "glyphs", "glyphspackage"]
"""``ttf``: glyf outlines; ``otf``: CFF or CFF2 outlines; ``ufo``: a UFO source directory; ``designspace``: a
``.designspace`` document with its UFO masters; ``glyphs``: a ``.glyphs`` file (Glyphs 2 or 3 format);
``glyphspackage``: a Glyphs 3 ``.glyphspackage`` folder."""

OutputKind = Literal["ttf", "otf", "ufo", "woff", "woff2", "designspace", "glyphs", "glyphspackage"]
"""What a writer produces: a binary font, a UFO directory, a WOFF/WOFF2 web font, a designspace with its UFOs, or a
Glyphs source of the input's form."""

Axis = tuple[str, float, float, float]
"""An axis as ``(tag, minimum, default, maximum)`` in user coordinates."""


@dataclass(frozen=True)
class FontMetrics:
    """Vertical metrics in font units, used to place glyphs on the canvas and in the SVG frame."""

    units_per_em: int
    """Font units per em (head.unitsPerEm / UFO unitsPerEm)."""
    ascender: int
    """hhea ascender (UFO ``ascender``); the SVG frame's y origin."""
    descender: int
    """hhea descender, negative below the baseline."""
    cap_height: int
    """OS/2 sCapHeight, or the height of H when the font does not say."""
    x_height: int
    """OS/2 sxHeight, or the height of x when the font does not say."""
    win_ascent: int
    """OS/2 usWinAscent: Windows clips ink above it (UFO: openTypeOS2WinAscent, else the ink's top)."""
    win_descent: int
    """OS/2 usWinDescent, positive below the baseline: Windows clips ink below -win_descent."""


@dataclass(frozen=True)
class FontSource:
    """An opened font: its format, names, metrics and the loaded fontTools or ufoLib2 object.

    Exactly one of ``ttfont`` and ``ufo`` is set. Writers never modify these objects; they
    reload the file and edit the copy.
    """

    path: Path
    """The font file or UFO directory as given."""
    format: FontFormat
    """``ttf``, ``otf``, ``ufo`` or ``designspace``, from the outline data (a .ttf holding CFF is ``otf``)."""
    flavor: str
    """``glyf``, ``CFF``, ``CFF2``, ``UFO`` or ``designspace``."""
    is_variable: bool
    """True for a font with an ``fvar`` table."""
    family: str
    """Typographic family (name ID 16, else 1; UFO familyName)."""
    style: str
    """Typographic style (name ID 17, else 2; UFO styleName)."""
    metrics: FontMetrics
    """Vertical metrics in font units."""
    ttfont: TTFont | None
    """The loaded binary font, or None for a UFO."""
    ufo: ufoLib2.Font | None
    """The loaded ``ufoLib2.Font``, or None for a binary font."""
    face: int | None = None
    """The face's index in a ``.ttc``/``.otc`` collection, or None for a single font. Writers load this
    face again and write it as a single font."""
    designspace: Any = None
    """A ``.designspace`` input's document and master UFOs (``ufo`` is then its default master), else None:
    a :class:`wai_font.fontio.designspace.masters.DesignspaceMasters`, typed loosely here because the core
    knows no format."""
    include_root: Path | None = None
    """A UFO or designspace source's project root, real: the folder its features' ``include()`` files must lie
    in (``--include-root``, else the nearest folder above the source holding ``.git``, else the folder of
    the designspace or of the UFO given alone). None for a binary font."""

    @property
    def glyph_names(self) -> list[str]:
        """Glyph names in glyph order (UFO: ``public.glyphOrder`` first, then the rest)."""
        if self.ttfont is not None:
            return list(self.ttfont.getGlyphOrder())
        order = list(self.ufo.lib.get("public.glyphOrder", []))
        known = set(self.ufo.keys())
        listed = [name for name in order if name in known]
        return listed + sorted(known.difference(listed))

    def character_map(self) -> dict[int, str]:
        """Code point -> glyph name."""
        if self.ttfont is not None:
            return dict(self.ttfont.getBestCmap() or {})
        mapping: dict[int, str] = {}
        for glyph in self.ufo:
            for code in glyph.unicodes:
                mapping.setdefault(code, glyph.name)
        return mapping


@dataclass(frozen=True)
class CubicGlyph:
    """One glyph's outline as closed cubic contours in font units, y up."""

    name: str
    """Glyph name in the font (``B``, ``uni0042``)."""
    contours: tuple[np.ndarray, ...]
    """Each a ``float64`` array of shape ``(3k, 2)``: k cubic segments, closed implicitly."""
    advance: int
    """Advance width in font units."""
    unicode: int | None
    """The code point cmap maps to this glyph, if any (the lowest when several do)."""


@dataclass(frozen=True)
class WaiAlternate:
    """One alternate wai-font added to a font, as found again by :func:`wai_font.fontio.inspect_font`."""

    base: str
    """Base glyph name (``B``)."""
    name: str
    """Alternate glyph name (``B.bear``)."""
    concept: str
    """The concept, as the stylistic set's UI name shows it (``bear``)."""
    feature_tag: str | None
    """The stylistic set that reaches it (``ss01``), or None when only salt does."""
    salt_index: int | None
    """1-based position in the base glyph's salt alternates (``"salt" 2`` in CSS), or None."""
    version: str | None = None
    """The wai-font version that added it (``0.1.0``), or None for a font written before versions were recorded."""
    candidate: int = 1
    """Which of the base's candidates it is (``--candidates``): 1 the alternate itself (``B.bear``), 2 on
    the further ones (``B.bear.2``), which salt alone reaches."""


@dataclass(frozen=True)
class WaiConcept:
    """One concept wai-font added to a font: its stylistic set, the wai-font version, and its glyphs."""

    concept: str
    """The concept (``bear``)."""
    feature_tag: str | None
    """The stylistic set that reaches its glyphs (``ss02``), or None when only salt does."""
    version: str | None
    """The wai-font version that added it, or None when the font does not say."""
    alternates: tuple[WaiAlternate, ...]
    """Its glyphs, each with the salt index HarfBuzz reaches it at (further candidates after the alternates)."""
    candidates: int = 1
    """Candidates per glyph (the most any of its glyphs has): 1 without ``--candidates``."""


@dataclass(frozen=True)
class FontInfo:
    """What ``wai-font inspect`` shows about a font."""

    path: str
    format: FontFormat
    flavor: str
    """``glyf``, ``CFF``, ``CFF2`` or ``UFO``."""
    family: str
    style: str
    glyph_count: int
    is_variable: bool
    axes: tuple[str, ...]
    """Axis tags of a variable font (``wght``), empty for static fonts."""
    features: tuple[str, ...]
    """OpenType feature tags the font already has, sorted."""
    free_stylistic_sets: tuple[str, ...]
    """``ss01``..``ss20`` not yet used."""
    alternates: tuple[WaiAlternate, ...]
    """Alternates added by earlier wai-font runs."""
    concepts: tuple[WaiConcept, ...] = ()
    """The same alternates grouped by concept, in the order the runs added them."""


@dataclass(frozen=True)
class WriteReport:
    """What :func:`wai_font.fontio.write_alternates` did."""

    output: str
    """Path of the written font file (or UFO directory)."""
    feature_tag: str | None
    """The stylistic set used (``ss02``), or None when all twenty were taken (salt only)."""
    alternates: dict[str, str]
    """Base glyph name -> alternate glyph name."""
    salt_index: dict[str, int]
    """Base glyph name -> 1-based index of the new alternate in that glyph's salt list."""
    warnings: tuple[str, ...]
    """One-line warnings for the user (salt-only fallback, static outline in a variable font, ...)."""
    candidates: dict[str, dict[str, int | None]] = field(default_factory=dict)
    """Base glyph name -> its further candidates (``B.bear.2``, ...), best first, each with the ``salt``
    value HarfBuzz shapes the base to it with (None: none does); empty without ``--candidates``."""


AxisLocation = tuple[tuple[str, float], ...]
"""A place in a variable font's design space in *normalised* coordinates (each axis -1..1, 0 at its
default, after ``avar``), as ``(tag, value)`` pairs sorted by tag with the axes at 0 left out; ``()`` is
the default location. The form gvar tuples, CFF2 regions and a designspace's sources all reduce to."""


@dataclass(frozen=True)
class MasterOutline:
    """One master of a varying outline: its normalised location, its cubic contours and its advance."""

    location: AxisLocation
    """Where this master sits; ``()`` for the default master."""
    contours: tuple[np.ndarray, ...]
    """Closed cubic contours in font units, y up, each ``(3k, 2)`` as in :class:`CubicGlyph`."""
    advance: float
    """Advance width at this location, in font units."""


@dataclass(frozen=True)
class VaryingOutline:
    """An outline at every master of a variable font (or designspace), point-compatible across them.

    Every master has the same number of contours and each contour the same number of cubic segments
    (the same array shapes), so the outline at any location is the interpolation of the masters, and
    whatever a writer does to the points (direction, quadratic conversion, rounding) it does to all of
    them alike. ``masters[0]`` is the default master (location ``()``); the others may sit anywhere.
    """

    masters: tuple[MasterOutline, ...]

    @property
    def default(self) -> MasterOutline:
        return self.masters[0]

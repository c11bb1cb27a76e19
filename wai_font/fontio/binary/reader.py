"""Reading fonts and glyph outlines as closed cubic contours in font units.

:func:`open_font` loads a TTF (glyf), OTF (CFF or CFF2), variable TTF or UFO source and checks it up
front, so that a truncated or foreign file fails here with one clear sentence rather than deep inside a
later stage. :func:`read_glyph` then draws one glyph through fontTools pens:

1. ``DecomposingRecordingPen(glyphset, reverseFlipped=True)`` flattens composites. ``reverseFlipped``
   matters: a component mirrored by its transform (``ɘ`` built from a flipped ``e``) would otherwise
   come out with its winding reversed.
2. :class:`CubicContourPen`, a ``BasePen``, receives the result. BasePen splits TrueType quadratic
   runs at their implied on-curve points and raises each quadratic to the exact cubic
   (``c1 = p0 + 2/3 (q - p0)``, ``c2 = p1 + 2/3 (q - p1)``); lines become cubics with handles at 1/3
   and 2/3, so the optimiser sees one uniform segment type.

Coordinates stay in font units with y up and no hinting; a variable font is read at its default
location. Contour direction is kept as stored: the writer restores each format's convention from
geometry, never from the order or direction the source happened to use.
"""

from __future__ import annotations

import io
import logging
import math
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from fontTools.pens.basePen import BasePen
from fontTools.pens.recordingPen import DecomposingRecordingPen, RecordingPen
from fontTools.ttLib import TTFont

from wai_font.errors import GlyphError, InputFontError, WaiFontError
from wai_font.fontio.types import CubicGlyph, FontFormat, FontMetrics

if TYPE_CHECKING:
    import ufoLib2

    from wai_font.fontio.designspace import DesignspaceMasters

log = logging.getLogger(__name__)

BINARY_EXTENSIONS = (".ttf", ".otf", ".woff", ".woff2")
COLLECTION_EXTENSIONS = (".ttc", ".otc")
SUPPORTED_EXTENSIONS = (".ttf", ".otf", ".ttc", ".otc", ".woff", ".woff2", ".ufo", ".designspace")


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
    designspace: DesignspaceMasters | None = None
    """A ``.designspace`` input's document and master UFOs (``ufo`` is then its default master), else None."""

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


def _not_a_font(path: Path, reason: str) -> InputFontError:
    return InputFontError(
        f"{path} is not a usable font ({reason}); give a valid .ttf, .otf, .ttc, .otc, .woff, .woff2 or .ufo font."
    )


UNITS_PER_EM_RANGE = (16, 16384)
"""``head.unitsPerEm`` must lie in this range (the OpenType specification's); outside it every size
derived from the em (tolerances, the canvas frame) is meaningless or a division by zero."""


class FontDataError(ValueError):
    """A table value that makes the font unusable; the message says which and why, without the path."""


def _layout_index_problem(ttfont: TTFont, tag: str) -> str | None:
    """A LangSys feature index or feature lookup index of GSUB/GPOS ``tag`` past its list's end, or None."""
    table = ttfont[tag].table
    features = table.FeatureList.FeatureRecord if table.FeatureList else []
    lookups = table.LookupList.LookupCount if table.LookupList else 0
    scripts = table.ScriptList.ScriptRecord if table.ScriptList else []
    for script in scripts:
        systems = [("default", script.Script.DefaultLangSys)] + [
            (record.LangSysTag, record.LangSys) for record in script.Script.LangSysRecord]
        for language, system in systems:
            if system is None:
                continue
            required = [] if system.ReqFeatureIndex == 0xFFFF else [system.ReqFeatureIndex]
            for index in list(system.FeatureIndex) + required:
                if not 0 <= index < len(features):
                    return (f"{tag} script {script.ScriptTag!r} language {language!r} uses feature {index} "
                            f"of {len(features)}")
    for record in features:
        for index in record.Feature.LookupListIndex:
            if not 0 <= index < lookups:
                return f"{tag} feature {record.FeatureTag!r} uses lookup {index} of {lookups}"
    return None


def _check_font_data(ttfont: TTFont) -> None:
    """Cross-references the writers follow: ``name`` records decode, layout indices point inside their lists.

    Raises:
        FontDataError: a name record whose bytes are not text in its encoding (a lone UTF-16
            surrogate), or a GSUB/GPOS LangSys or feature index past the end of its list.
    """
    for tag in ("GSUB", "GPOS"):
        problem = _layout_index_problem(ttfont, tag) if tag in ttfont else None
        if problem is not None:
            raise FontDataError(problem)
    for record in ttfont["name"].names:
        try:
            record.toUnicode()
        except (UnicodeDecodeError, LookupError) as error:
            raise FontDataError(
                f"name record {record.nameID} (platform {record.platformID}, encoding {record.platEncID}) "
                f"is not valid {record.getEncoding() or 'text in its encoding'}"
            ) from error


def _binary_metrics(ttfont: TTFont) -> FontMetrics:
    """Vertical metrics of a binary font, validated where they are read.

    Raises:
        FontDataError: ``unitsPerEm`` outside :data:`UNITS_PER_EM_RANGE`.
    """
    units_per_em = int(ttfont["head"].unitsPerEm)
    low, high = UNITS_PER_EM_RANGE
    if not low <= units_per_em <= high:
        raise FontDataError(f"head.unitsPerEm is {units_per_em}, outside {low}..{high}")
    hhea = ttfont["hhea"]
    os2 = ttfont["OS/2"] if "OS/2" in ttfont else None
    glyphset = ttfont.getGlyphSet()
    cmap = ttfont.getBestCmap() or {}

    def glyph_top(char: str, fallback: float) -> int:
        from fontTools.pens.boundsPen import BoundsPen

        name = cmap.get(ord(char))
        if name is None or name not in glyphset:
            return int(round(fallback))
        pen = BoundsPen(glyphset)
        # A damaged H or x only costs the guess; reading that glyph later says what is wrong with it.
        try:
            if _component_problem(glyphset, name) is not None:
                return int(round(fallback))
            glyphset[name].draw(pen)
        except Exception:  # fontTools raises many kinds for damaged outline data
            return int(round(fallback))
        return int(round(pen.bounds[3])) if pen.bounds else int(round(fallback))

    cap = getattr(os2, "sCapHeight", 0) if os2 is not None and os2.version >= 2 else 0
    x_height = getattr(os2, "sxHeight", 0) if os2 is not None and os2.version >= 2 else 0
    return FontMetrics(
        units_per_em=units_per_em,
        ascender=int(hhea.ascent),
        descender=int(hhea.descent),
        cap_height=int(cap) or glyph_top("H", 0.7 * units_per_em),
        x_height=int(x_height) or glyph_top("x", 0.5 * units_per_em),
        win_ascent=int(os2.usWinAscent) if os2 is not None else int(hhea.ascent),
        win_descent=int(os2.usWinDescent) if os2 is not None else -int(hhea.descent),
    )


def _name(ttfont: TTFont, preferred: int, fallback: int) -> str:
    table = ttfont["name"]
    return str(table.getDebugName(preferred) or table.getDebugName(fallback) or "")


def decompile_tables(ttfont: TTFont) -> None:
    """Decompile every table now, except that glyf records stay packed until a glyph is drawn.

    Tables parsed lazily after a writer grows the glyph order would be read against the wrong glyph
    count. Expanding every glyf record, on the other hand, costs 10 s on a 45,000-glyph CJK font, and
    a record is only ever needed when its glyph is drawn; the writers keep the others' bytes as stored.
    """
    for tag in ttfont.keys():
        table = ttfont[tag]
        if tag != "glyf" and hasattr(table, "ensureDecompiled"):
            table.ensureDecompiled(recurse=True)
    ttfont.lazy = False


def _read_bytes(path: Path) -> bytes:
    try:
        return path.read_bytes()
    except OSError as error:
        raise InputFontError(f"Cannot read {path}: {error.strerror}; check the path and its permissions.") from error


def collection_faces(path: Path, data: bytes) -> list[str]:
    """The full name (name ID 4) of each face of a ``.ttc``/``.otc`` collection, in index order."""
    from fontTools.ttLib import TTCollection

    try:
        collection = TTCollection(io.BytesIO(data), lazy=True)
        return [_name(face, 4, 1) or f"face {index}" for index, face in enumerate(collection.fonts)]
    except Exception as error:  # fontTools raises many kinds for damaged data
        raise _not_a_font(path, "truncated or not a font collection") from error


def _chosen_face(path: Path, data: bytes, face: int | None) -> int:
    faces = collection_faces(path, data)
    listing = "; ".join(f"{index}: {name}" for index, name in enumerate(faces))
    if face is None:
        if len(faces) == 1:
            return 0
        raise InputFontError(
            f"{path} is a collection of {len(faces)} fonts ({listing}); choose one with --face N."
        )
    if not 0 <= face < len(faces):
        raise InputFontError(f"{path} has no face {face}; its faces are {listing}. Choose one with --face N.")
    return face


def _open_binary(path: Path, face: int | None) -> FontSource:
    data = _read_bytes(path)
    if data[:4] == b"ttcf":
        face = _chosen_face(path, data, face)
    elif face not in (None, 0):
        raise InputFontError(f"{path} is a single font, not a collection, so it has no face {face}; leave out --face.")
    else:
        face = None
    try:
        ttfont = TTFont(io.BytesIO(data), fontNumber=-1 if face is None else face)
        # Decompiling every table here turns a truncated or corrupt file into one clear error now.
        decompile_tables(ttfont)
    except Exception as error:  # fontTools raises many kinds for damaged data
        raise _not_a_font(path, "truncated or not an OpenType font") from error
    missing = [tag for tag in ("head", "hhea", "hmtx", "maxp", "cmap", "name", "post") if tag not in ttfont]
    if missing:
        raise _not_a_font(path, f"missing tables {', '.join(missing)}")
    if "glyf" in ttfont:
        flavor, font_format = "glyf", "ttf"
    elif "CFF " in ttfont:
        flavor, font_format = "CFF", "otf"
    elif "CFF2" in ttfont:
        flavor, font_format = "CFF2", "otf"
    else:
        raise _not_a_font(path, "no glyf, CFF or CFF2 outlines")
    try:
        # Drawing one glyph forces the outline data itself to be parsed, which lazy tables defer.
        glyphset = ttfont.getGlyphSet()
        for name in ttfont.getGlyphOrder()[-1:]:
            glyphset[name].draw(DecomposingRecordingPen(glyphset))
        _check_font_data(ttfont)
        metrics = _binary_metrics(ttfont)
    except Exception as error:
        raise _not_a_font(path, str(error) if isinstance(error, FontDataError) else "its outlines cannot be read") from error
    return FontSource(
        path=path,
        format=font_format,
        flavor=flavor,
        is_variable="fvar" in ttfont,
        family=_name(ttfont, 16, 1),
        style=_name(ttfont, 17, 2),
        metrics=metrics,
        ttfont=ttfont,
        ufo=None,
        face=face,
    )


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
            raise _not_a_font(path, f"its glyphs cannot be measured: {type(error).__name__} {error}") from error
    top = info.openTypeOS2WinAscent if info.openTypeOS2WinAscent is not None else max(ascender, bounds.yMax if bounds else 0)
    bottom = (info.openTypeOS2WinDescent if info.openTypeOS2WinDescent is not None
              else max(-descender, -bounds.yMin if bounds else 0))
    return {"win_ascent": _ufo_metric(path, "the Windows ascent", top),
            "win_descent": _ufo_metric(path, "the Windows descent", bottom)}


def _ufo_metric(path: Path, what: str, value: float) -> int:
    """``value`` as integer font units, refused when it is not finite or a font cannot hold it."""
    if not math.isfinite(value) or abs(value) > 32767:
        raise _not_a_font(path, f"{what} in its fontinfo.plist is {value}, not a number of font units a font can hold")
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
        raise _not_a_font(path, "a .ufo must be a folder")
    # ufoLib follows links; one leading out would let a UFO make wai-font read any file on the machine.
    outside = _ufo_link_outside(path)
    if outside is not None:
        raise InputFontError(
            f"{path} holds {outside}, a symbolic link to a place outside the UFO; replace the link with the file itself."
        )
    try:
        ufo = ufoLib2.Font.open(path, lazy=False)
    except Exception as error:  # ufoLib: UFOLibError/GlifLibError; expat and plistlib errors beneath them
        raise _ufo_error(path, error) from error
    info = ufo.info
    low, high = UNITS_PER_EM_RANGE
    if info.unitsPerEm is not None and not low <= info.unitsPerEm <= high:
        raise _not_a_font(path, f"its fontinfo.plist sets unitsPerEm to {info.unitsPerEm}; OpenType allows {low} to {high}")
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


def open_font(path: str | Path, face: int | None = None) -> FontSource:
    """Open a font and check that its outlines and tables can be read.

    Reads .ttf, .otf (CFF, CFF2, CID-keyed CFF), their web wrappers .woff and .woff2, collections
    .ttc/.otc and UFO folders. ``face`` picks the font of a collection (0-based); a collection of
    several faces needs it, and the error without it lists the faces.
    """
    path = Path(path)
    if not path.exists():
        raise InputFontError(f"{path} does not exist; give the path to a .ttf, .otf or .ufo font.")
    extension = path.suffix.lower()
    if extension == ".designspace":
        from wai_font.fontio.designspace import open_designspace

        if face is not None:
            raise InputFontError(f"{path} is a designspace, not a collection; leave out --face.")
        return open_designspace(path)
    if extension == ".ufo":
        if face is not None:
            raise InputFontError(f"{path} is a UFO, not a collection; leave out --face.")
        return _open_ufo(path)
    if extension in BINARY_EXTENSIONS + COLLECTION_EXTENSIONS:
        if path.is_dir():
            raise _not_a_font(path, "it is a folder")
        return _open_binary(path, face)
    raise InputFontError(
        f"{path} has an unknown extension {extension or '(none)'!r}; wai-font reads {', '.join(SUPPORTED_EXTENSIONS)} fonts."
    )


_CODE_POINT_RE = re.compile(r"^(?:[Uu]\+|uni|u)([0-9A-Fa-f]{4,6})$")


def resolve_glyph(font: FontSource, spec: str) -> str:
    """The glyph name for ``spec``: one character, a glyph name, or ``U+0042`` / ``uni0042``.

    ``.notdef`` (glyph 0 of a binary font) is refused: it is the box shapers draw for characters the
    font lacks, so no stylistic set or ``salt`` can ever reach an alternate of it.
    """
    names = font.glyph_names
    known = set(names)
    cmap = font.character_map()
    if len(spec) == 1 and ord(spec) in cmap:
        name = cmap[ord(spec)]
    elif spec in known:
        name = spec
    elif (match := _CODE_POINT_RE.match(spec)) and int(match.group(1), 16) in cmap:
        name = cmap[int(match.group(1), 16)]
    else:
        raise GlyphError(
            f"{font.path.name} has no glyph or character {spec!r}; run `wai-font inspect {font.path}` to see the font."
        )
    if name == ".notdef" or (font.ttfont is not None and names and name == names[0]):
        raise GlyphError(
            f"{name!r} in {font.path.name} is the missing-character box (glyph 0), which no feature can "
            "substitute; choose a glyph that a character maps to."
        )
    return name


MAX_OUTLINE_POINTS = 65_535
"""The most points (on- and off-curve, as the source stores them) one glyph outline may have: what a
TrueType glyph can hold (16-bit point indices). Beyond it an outline is refused as soon as the reader
has counted that many, which also bounds what cleanup and the writers spend on it."""

MAX_COMPONENT_DEPTH = 32
"""How deeply components may nest (a glyph built from a glyph built from a glyph...). Real fonts stay
below 5; a deeper chain, or a cycle that never ends, is refused before anything is drawn."""


class OutlineTooLargeError(Exception):
    """Raised by :class:`CubicContourPen` past :data:`MAX_OUTLINE_POINTS`; readers name the file."""


class CubicContourPen(BasePen):
    """Collects closed cubic contours; BasePen hands quadratics over already raised to cubics.

    Raises:
        OutlineTooLargeError: once more than :data:`MAX_OUTLINE_POINTS` points were drawn into it.
    """

    def __init__(self) -> None:
        super().__init__(glyphSet=None)
        self.contours: list[np.ndarray] = []
        self._segments: list[tuple[tuple[float, float], ...]] = []
        self._start: tuple[float, float] | None = None
        self._points = 0

    def _count(self, points: int) -> None:
        self._points += points
        if self._points > MAX_OUTLINE_POINTS:
            raise OutlineTooLargeError(
                f"has more than {MAX_OUTLINE_POINTS} outline points (the most a glyph can hold, MAX_OUTLINE_POINTS)"
            )

    def moveTo(self, pt):
        self._count(1)
        super().moveTo(pt)

    def lineTo(self, pt):
        self._count(1)
        super().lineTo(pt)

    def curveTo(self, *points):
        self._count(len(points))
        super().curveTo(*points)

    def qCurveTo(self, *points):
        self._count(len(points))
        super().qCurveTo(*points)

    def _moveTo(self, pt):
        self._segments = []
        self._start = pt

    def _lineTo(self, pt):
        p0 = self._getCurrentPoint()
        c1 = (p0[0] + (pt[0] - p0[0]) / 3.0, p0[1] + (pt[1] - p0[1]) / 3.0)
        c2 = (p0[0] + 2.0 * (pt[0] - p0[0]) / 3.0, p0[1] + 2.0 * (pt[1] - p0[1]) / 3.0)
        self._segments.append((p0, c1, c2, pt))

    def _curveToOne(self, pt1, pt2, pt3):
        self._segments.append((self._getCurrentPoint(), pt1, pt2, pt3))

    def _closePath(self):
        current = self._getCurrentPoint()
        if self._start is not None and current is not None and tuple(current) != tuple(self._start):
            self._lineTo(self._start)
        # A segment whose four points coincide (a zero-length closing line) carries no outline.
        segments = [seg for seg in self._segments if len({tuple(p) for p in seg}) > 1]
        if segments:
            points = [point for seg in segments for point in seg[:3]]
            self.contours.append(np.asarray(points, dtype=np.float64).reshape(-1, 2))
        self._segments = []
        self._start = None

    def _endPath(self):
        # An open contour fills nothing in a font; it is dropped rather than silently closed.
        if self._segments:
            log.warning("dropping an open contour of %d segments", len(self._segments))
        self._segments = []
        self._start = None


def _component_problem(glyphs, name: str) -> str | None:
    """Why glyph ``name``'s components cannot be flattened, or None.

    Refused: a cycle, a missing base, nesting deeper than :data:`MAX_COMPONENT_DEPTH`, or components
    that expand to more than :data:`MAX_OUTLINE_POINTS` points (a glyph using another twice, that one
    using the next twice, and so on, doubles with every level: 30 levels are a billion points). It is
    a depth-first walk with an explicit stack that draws each glyph once into a ``RecordingPen`` and
    memoises its height and expanded size: fontTools' decomposing pens recurse without limit, so a
    cycle there is a RecursionError and a component bomb takes all memory. ``glyphs`` is a glyph set
    (binary) or a ``ufoLib2.Font``: anything mapping a name to an object that draws.
    """

    def record(glyph: str) -> tuple[list[str], int]:
        recording = RecordingPen()
        glyphs[glyph].draw(recording)
        components = [args[0] for operator, args in recording.value if operator == "addComponent"]
        return components, sum(len(args) for operator, args in recording.value if operator != "addComponent")

    height: dict[str, int] = {}
    size: dict[str, int] = {}
    path = [name]
    stack = [(name, *record(name), 0)]
    while stack:
        glyph, children, own, done = stack[-1]
        while done < len(children) and children[done] in height:
            done += 1
        if done == len(children):
            stack.pop()
            path.pop()
            height[glyph] = 1 + max((height[base] for base in children), default=0)
            size[glyph] = own + sum(size[base] for base in children)
            if height[glyph] > MAX_COMPONENT_DEPTH:
                return f"its components nest more than {MAX_COMPONENT_DEPTH} deep"
            if children and size[glyph] > MAX_OUTLINE_POINTS:  # one outline alone: the pen says so
                return (f"its components expand to more than {MAX_OUTLINE_POINTS} outline points "
                        "(the most a glyph can hold, MAX_OUTLINE_POINTS)")
            continue
        base = children[done]
        stack[-1] = (glyph, children, own, done + 1)
        if base in path:
            return f"its components form a cycle ({' -> '.join(path[path.index(base):] + [base])})"
        if base not in glyphs:
            return f"{glyph!r} uses the missing component {base!r}"
        if len(stack) >= MAX_COMPONENT_DEPTH:
            return f"its components nest more than {MAX_COMPONENT_DEPTH} deep"
        path.append(base)
        stack.append((base, *record(base), 0))
    return None


def _draw_glyph(font: FontSource, name: str, pen) -> None:
    glyphs = font.ttfont.getGlyphSet() if font.ttfont is not None else font.ufo
    problem = _component_problem(glyphs, name)
    if problem is not None:
        raise GlyphError(f"Glyph {name!r} in {font.path.name} cannot be drawn: {problem}; fix the font.")
    decomposer = DecomposingRecordingPen(glyphs, reverseFlipped=True)
    glyphs[name].draw(decomposer)
    decomposer.replay(pen)


def glyph_advance(font: FontSource, name: str) -> int:
    """Advance width of ``name`` in font units (default location of a variable font)."""
    if font.ttfont is not None:
        return int(font.ttfont["hmtx"][name][0])
    return int(round(font.ufo[name].width))


def read_glyph(font: FontSource, name: str) -> CubicGlyph:
    """The outline of glyph ``name`` as closed cubic contours in font units, y up.

    Raises:
        GlyphError: no such glyph, no outline, components in a cycle, too deep or missing, more than
            :data:`MAX_OUTLINE_POINTS` points.
        InputFontError: the glyph's outline data or advance is damaged (a CFF charstring that faults,
            a coordinate or advance that is not a finite number).
    """
    if name not in set(font.glyph_names):
        raise GlyphError(
            f"{font.path.name} has no glyph {name!r}; run `wai-font inspect {font.path}` to see the font."
        )
    pen = CubicContourPen()
    try:
        _draw_glyph(font, name, pen)
        advance = glyph_advance(font, name)
    except OutlineTooLargeError as error:
        raise GlyphError(f"Glyph {name!r} in {font.path.name} {error}; choose a simpler glyph.") from error
    except WaiFontError:
        raise
    except Exception as error:  # fontTools and ufoLib2 raise many kinds for damaged glyph data
        raise InputFontError(
            f"Glyph {name!r} in {font.path.name} cannot be read: its data is damaged "
            f"({type(error).__name__}: {error}); fix or regenerate the font."
        ) from error
    if not all(np.isfinite(contour).all() for contour in pen.contours):
        raise InputFontError(
            f"Glyph {name!r} in {font.path.name} has a coordinate that is not a finite number; fix the font."
        )
    if not pen.contours:
        raise GlyphError(f"Glyph {name!r} in {font.path.name} has no outline; choose a glyph with contours.")
    codes = [code for code, glyph in font.character_map().items() if glyph == name]
    return CubicGlyph(
        name=name,
        contours=tuple(pen.contours),
        advance=advance,
        unicode=min(codes) if codes else None,
    )

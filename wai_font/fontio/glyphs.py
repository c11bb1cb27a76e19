"""One glyph of an opened font, whatever its format: found by name or character, read as cubic contours.

:func:`resolve_glyph` turns what a user types (a character, a glyph name, ``U+0042`` / ``uni0042``) into
the glyph name. :func:`read_glyph` draws the glyph through fontTools pens:

1. ``DecomposingRecordingPen(glyphs, reverseFlipped=True)`` flattens composites. ``reverseFlipped``
   matters: a component mirrored by its transform (``ɘ`` built from a flipped ``e``) would otherwise
   come out with its winding reversed. Before that, :func:`component_problem` walks the components
   with an explicit stack and refuses cycles, missing bases, deep nesting and component bombs
   (fontTools' decomposing pens recurse without limit).
2. :class:`~wai_font.fontio.pens.CubicContourPen` receives the result: quadratics raised exactly to
   cubics, lines as cubics with handles at 1/3 and 2/3.

The glyphs are the binary font's glyph set or the UFO's (a designspace reads its default master's UFO),
so this is the same code for every format. Coordinates stay in font units with y up and no hinting; a
variable font is read at its default location. Contour direction is kept as stored: the writers restore
each format's convention from geometry, never from the direction the source happened to use.

:func:`read_glyph_masters` gives the glyph at every master of a variable font or designspace; the font's
format reads them (:func:`wai_font.fontio.registry.format_of`), a static font has one master
(:func:`static_masters`).
"""

from __future__ import annotations

import re

import numpy as np
from fontTools.pens.recordingPen import DecomposingRecordingPen, RecordingPen

from wai_font.errors import GlyphError, InputFontError, WaiFontError
from wai_font.fontio.pens import MAX_OUTLINE_POINTS, CubicContourPen, OutlineTooLargeError
from wai_font.fontio.registry import format_of
from wai_font.fontio.types import CubicGlyph, FontSource, MasterOutline, VaryingOutline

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


MAX_COMPONENT_DEPTH = 32
"""How deeply components may nest (a glyph built from a glyph built from a glyph...). Real fonts stay
below 5; a deeper chain, or a cycle that never ends, is refused before anything is drawn."""


def component_problem(glyphs, name: str) -> str | None:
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
    """Draw glyph ``name`` into ``pen`` with its components flattened, after :func:`component_problem` let it."""
    glyphs = font.ttfont.getGlyphSet() if font.ttfont is not None else font.ufo
    problem = component_problem(glyphs, name)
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


def static_masters(font: FontSource, name: str) -> VaryingOutline:
    """Glyph ``name`` as its only master, at the default location: a static font's masters."""
    default = read_glyph(font, name)
    default_master = MasterOutline(location=(), contours=default.contours, advance=float(default.advance))
    return VaryingOutline(masters=(default_master,))


def read_glyph_masters(font: FontSource, name: str) -> VaryingOutline:
    """Glyph ``name`` at each of its masters, point-compatible, the default master first.

    A static font (or a glyph that does not vary) gives one master, the default, the outline
    :func:`read_glyph` reads. A variable binary font is read by
    :func:`wai_font.fontio.binary.variation.read_glyph_masters` (gvar tuples, CFF2 regions), a
    ``.designspace`` by :func:`wai_font.fontio.designspace.reader.designspace_glyph_masters`.

    Raises:
        GlyphError: what :func:`read_glyph` raises, and masters that are not point-compatible.
        InputFontError: a master's outline data is damaged.
    """
    return format_of(font).glyph_masters(font, name)

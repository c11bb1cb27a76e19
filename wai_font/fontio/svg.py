"""Glyph outlines as SVG files: the frame designers edit alternates in.

One glyph SVG uses the usual "font units, y down from the ascender" frame: after every ``transform`` in
the file is applied, SVG x is font units and SVG y is ``ascender - font_y`` (hhea ascender). So the
baseline sits at ``y = ascender`` and the file's ``viewBox="0 0 advance ascender-descender"`` frames the
glyph's advance box from ascender to descender. :func:`glyph_svg` writes that frame and
:func:`read_glyph_svg` reads it, so an alternate exported by ``wai-font build``, touched up in an editor
and put back with ``wai-font add`` comes back to 0.01 font units.

The frame is the file's page, read as a browser draws the file at its own size: one CSS pixel of the
page (``width``/``height``; ``mm``, ``in``, ``pt`` ... converted at 96 px to the inch) is one font unit,
and the ``viewBox`` maps user space onto the page with ``preserveAspectRatio`` (default ``xMidYMid
meet``: scaled uniformly to fit, centred; ``slice`` to fill; ``none`` each axis on its own). A file
saved at another scale (an editor's document scale: viewBox and path numbers scaled, page kept) thus
reads back the same outline. Without ``width``/``height`` (or with a percentage) the page is the
viewBox's own size, with only one of them the other follows the viewBox's aspect, and without a
viewBox user space is the page.

Reading draws ``<path>``, ``<rect>``, ``<circle>``, ``<ellipse>``, ``<polygon>`` and ``<polyline>``
(through :mod:`fontTools.svgLib`) with the transforms of the element and of all its ancestors composed
(``matrix``, ``translate``, ``scale``, ``rotate``, ``skewX``, ``skewY``). fontTools' own ``SVGPath`` only
applies an element's own ``matrix(...)``, which is why the walk is done here. Lines, quadratics and arcs
become cubics; every subpath is closed, as SVG fill closes it. Elements inside ``<defs>``, ``<clipPath>``,
``<mask>``, ``<symbol>`` and ``<pattern>`` are not drawn, as browsers do not draw them either, and
neither is an element with ``display: none`` (attribute or style: an editor's hidden layer).

What would change the drawing but is not implemented is refused by name rather than silently left
out, so the glyph written is never a different one from what the editor showed: ``<use>`` clones,
``<text>``, ``<image>``, nested ``<svg>`` viewports, CSS stylesheets (``<style>``) and the CSS
properties in a ``style=`` attribute that move geometry (``transform``, ``d``), and ``visibility``
hiding (whose children may show again). Colours and strokes are ignored: every shape is read as a
filled outline.

The walk is an explicit stack, so 5,000 nested groups cost nothing special. An outline may have at most
:data:`wai_font.fontio.pens.MAX_OUTLINE_POINTS` points and coordinates within
:data:`MAX_COORDINATE` font units of the origin (what a binary font can store); past either the file is
refused with a line that says which.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from xml.etree import ElementTree
from xml.sax.saxutils import escape

import numpy as np
from fontTools.misc.transform import Identity, Transform
from fontTools.pens.basePen import AbstractPen
from fontTools.pens.filterPen import FilterPen
from fontTools.pens.transformPen import TransformPen
from fontTools.svgLib.path import parse_path
from fontTools.svgLib.path.shapes import PathBuilder

from wai_font.errors import OutlineFileError
from wai_font.fontio.pens import CubicContourPen, OutlineTooLargeError

SHAPES = {"path", "rect", "circle", "ellipse", "polygon", "polyline"}
RECORD_NAMESPACE = "urn:wai-font:svg-record"
"""The namespace of the record element a build's SVG keeps in its ``<metadata>``."""
NOT_RENDERED = {"defs", "clipPath", "mask", "symbol", "pattern", "marker", "title", "desc", "metadata"}
UNSUPPORTED = {
    "use": "unlink the clone into a copy of its shape",
    "text": "convert the text to paths",
    "tspan": "convert the text to paths",
    "textPath": "convert the text to paths",
    "image": "trace the picture into paths",
    "foreignObject": "draw the glyph with paths",
    "svg": "ungroup the inner drawing into the outer one",
    "switch": "keep only the paths of the glyph",
}
"""Elements that would draw something wai-font does not, with what to do instead: the file is refused."""
UNSUPPORTED_CSS = ("transform", "d")
"""CSS properties in ``style=`` that move geometry, which wai-font does not apply."""
MAX_COORDINATE = 32767.0
"""Largest absolute coordinate (font units) an outline may have: a binary font stores 16-bit integers."""


class _ClosingPen(FilterPen):
    """Closes every subpath: an SVG fill closes open subpaths, so an editor's missing ``Z`` still draws."""

    def endPath(self) -> None:
        self._outPen.closePath()


def _local_name(tag: str) -> str:
    return tag.rsplit("}", 1)[-1]


def parse_transform(value: str) -> Transform:
    """An SVG ``transform`` attribute as one affine map (functions applied right to left, as SVG does)."""
    result = Identity
    for function, raw in re.findall(r"([A-Za-z]+)\s*\(([^)]*)\)", value):
        args = [float(a) for a in re.split(r"[\s,]+", raw.strip()) if a]
        match function, len(args):
            case "matrix", 6:
                step = Transform(*args)
            case "translate", 1 | 2:
                step = Identity.translate(args[0], args[1] if len(args) == 2 else 0.0)
            case "scale", 1 | 2:
                step = Identity.scale(args[0], args[1] if len(args) == 2 else args[0])
            case "rotate", 1:
                step = Identity.rotate(math.radians(args[0]))
            case "rotate", 3:
                step = Identity.translate(args[1], args[2]).rotate(math.radians(args[0])).translate(-args[1], -args[2])
            case "skewX", 1:
                step = Identity.skew(math.radians(args[0]), 0.0)
            case "skewY", 1:
                step = Identity.skew(0.0, math.radians(args[0]))
            case _:
                raise ValueError(f"unsupported transform {function}({raw})")
        result = result.transform(step)
    return result


def _style(element: ElementTree.Element) -> dict[str, str]:
    declarations = (part.split(":", 1) for part in element.attrib.get("style", "").split(";") if ":" in part)
    return {key.strip().lower(): value.strip() for key, value in declarations}


def _unsupported(element: ElementTree.Element, name: str, is_root: bool) -> tuple[str, str] | None:
    """What in this element wai-font cannot draw faithfully and what to do instead, or None."""
    if name == "style":
        return ("a CSS <style> sheet", "save with presentation attributes instead of CSS") if (element.text or "").strip() else None
    if name in UNSUPPORTED and not (name == "svg" and is_root):
        return f"{'an' if name[0] in 'aeio' else 'a'} <{name}> element", UNSUPPORTED[name]
    style = _style(element)
    css = [key for key in style if key in UNSUPPORTED_CSS]
    if css:
        return f"CSS {css[0]!r} in the style of a <{name}>", "save with presentation attributes instead of CSS"
    # A hidden element's children may be visible again, which a filled outline cannot say.
    if style.get("visibility", element.attrib.get("visibility", "visible")).strip() in ("hidden", "collapse"):
        return f"a hidden (visibility) <{name}>", "delete what should not be drawn, or show it"
    return None


def _hidden(element: ElementTree.Element) -> bool:
    """``display: none`` (attribute or style, as editors write hidden layers): not drawn, children included."""
    return _style(element).get("display", element.attrib.get("display", "")).strip() == "none"


_CSS_PX = {"": 1.0, "px": 1.0, "in": 96.0, "cm": 96.0 / 2.54, "mm": 96.0 / 25.4, "q": 96.0 / 101.6, "pt": 96.0 / 72.0, "pc": 16.0}
"""CSS pixels per unit of an SVG length: the page's size in font units."""
_ALIGN = {"min": 0.0, "mid": 0.5, "max": 1.0}


def _page_length(root: ElementTree.Element, name: str) -> float | None:
    """The root's ``width`` or ``height`` in CSS pixels; None when absent or relative (``%``, ``em``, ``auto``)."""
    raw = root.attrib.get(name, "").strip()
    match = re.fullmatch(r"([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z%]*)", raw)
    if not raw or raw == "auto" or (match and match.group(2).lower() in ("%", "em", "ex", "rem")):
        return None
    if match is None or match.group(2).lower() not in _CSS_PX:
        raise _BadPage(f"a {name} of {raw[:40]!r}, which is not an SVG length", f"give {name} as a number (font units) or in px, mm, in, pt")
    value = float(match.group(1)) * _CSS_PX[match.group(2).lower()]
    if not math.isfinite(value) or value <= 0:
        raise _BadPage(f"a {name} of {raw[:40]!r}", f"give the page a positive {name}")
    return value


def _viewbox_transform(root: ElementTree.Element) -> Transform:
    """User space -> the page in font units (y down from the ascender): the SVG viewBox mapping.

    Raises:
        _BadPage: a viewBox that is not four numbers or has no area, a width or height that is not a
            positive length, or a preserveAspectRatio that is not SVG.
    """
    width, height = _page_length(root, "width"), _page_length(root, "height")
    if "viewBox" not in root.attrib:
        return Identity
    numbers = [n for n in re.split(r"[\s,]+", root.attrib["viewBox"].strip()) if n]
    try:
        min_x, min_y, box_w, box_h = (float(n) for n in numbers)
    except ValueError:
        raise _BadPage(f"a viewBox of {root.attrib['viewBox'][:60]!r}, which is not four numbers", "write it as min-x min-y width height") from None
    if not all(map(math.isfinite, (min_x, min_y, box_w, box_h))) or box_w <= 0 or box_h <= 0:
        raise _BadPage(f"a viewBox of {root.attrib['viewBox'][:60]!r}", "give the viewBox a positive width and height")
    # A missing side follows the viewBox's aspect ratio, as a browser sizes the file.
    if width is None and height is None:
        width, height = box_w, box_h
    elif width is None:
        width = height * box_w / box_h
    elif height is None:
        height = width * box_h / box_w
    aspect = root.attrib.get("preserveAspectRatio", "xMidYMid meet").split()
    if aspect[:1] == ["defer"]:
        aspect = aspect[1:]
    align, fit = (aspect + ["meet"])[:2] if aspect else ("xMidYMid", "meet")
    scale_x, scale_y = width / box_w, height / box_h
    if align == "none" and len(aspect) <= 2 and fit in ("meet", "slice"):
        return Identity.scale(scale_x, scale_y).translate(-min_x, -min_y)
    placed = re.fullmatch(r"x(Min|Mid|Max)Y(Min|Mid|Max)", align)
    if placed is None or fit not in ("meet", "slice") or len(aspect) > 2:
        raise _BadPage(f"a preserveAspectRatio of {root.attrib['preserveAspectRatio'][:60]!r}",
                       "use an SVG value such as xMidYMid meet")
    scale = min(scale_x, scale_y) if fit == "meet" else max(scale_x, scale_y)
    offset_x = (width - box_w * scale) * _ALIGN[placed.group(1).lower()]
    offset_y = (height - box_h * scale) * _ALIGN[placed.group(2).lower()]
    return Identity.translate(offset_x, offset_y).scale(scale).translate(-min_x, -min_y)


class _BadPage(Exception):
    """The root's viewBox, width, height or preserveAspectRatio cannot be read; ``args``: what, and what to do."""


def _draw(root: ElementTree.Element, pen: AbstractPen) -> None:
    """Draw every shape under ``root`` with its composed transform, depth first, without recursion.

    The root's viewBox mapping (:func:`_viewbox_transform`) comes first, so every point lands on the page.

    Raises:
        _Unsupported: an element that would draw what wai-font cannot (its reason attached).
        _BadPage: the root's viewBox, size or preserveAspectRatio cannot be read.
    """
    stack: list[tuple[ElementTree.Element, Transform]] = [(root, _viewbox_transform(root))]
    while stack:
        element, parent = stack.pop()
        name = _local_name(element.tag) if isinstance(element.tag, str) else ""
        if name in NOT_RENDERED or _hidden(element):
            continue
        unsupported = _unsupported(element, name, element is root)
        if unsupported is not None:
            raise _Unsupported(*unsupported)
        here = parent.transform(parse_transform(element.attrib["transform"])) if "transform" in element.attrib else parent
        if name in SHAPES:
            builder = PathBuilder()
            bare = ElementTree.Element(name, {k: v for k, v in element.attrib.items() if k != "transform"})
            builder.add_path_from_element(bare)
            for data in builder.paths:
                parse_path(data, TransformPen(pen, here))
        # Reversed, so children are drawn in document order (contour order follows the file).
        stack.extend((child, here) for child in reversed(element))


class _Unsupported(Exception):
    """Something in the SVG that wai-font does not draw; ``args`` are what it is and what to do instead."""


def _checked(path: Path, contours: list[np.ndarray]) -> None:
    """Refuse coordinates no font can store, before they become a glyph."""
    for contour in contours:
        if not np.isfinite(contour).all():
            raise OutlineFileError(
                f"The outline file {path} has a coordinate that is not a finite number (an overflowing transform "
                "or number); fix the path data."
            )
        far = float(np.abs(contour).max())
        if far > MAX_COORDINATE:
            raise OutlineFileError(
                f"The outline file {path} has a point {far:.6g} font units from the origin, beyond the "
                f"{MAX_COORDINATE:.0f} a font can store; scale the drawing to the glyph frame."
            )


def read_glyph_svg(path: Path, ascender: float) -> tuple[np.ndarray, ...]:
    """Read a glyph SVG as closed cubic contours in font units, y up.

    Args:
        path: the SVG file.
        ascender: the font's hhea ascender: the SVG y of the baseline.

    Shape:
        each returned contour: ``(3k, 2)``, k cubic segments ``[p0, c1, c2, p1, ...]`` closed implicitly.

    Raises:
        OutlineFileError: the file cannot be read, is not XML, uses a transform that is not SVG or an
            element wai-font does not draw (named), has a viewBox, width, height or preserveAspectRatio
            that cannot be read, has coordinates no font can store, more than
            :data:`wai_font.fontio.pens.MAX_OUTLINE_POINTS` points, or no shape with drawable outline data.
    """
    try:
        root = ElementTree.parse(path).getroot()
    except OSError as err:
        raise OutlineFileError(f"Cannot read the outline file {path} ({err.strerror or err}); check the path.") from err
    except ElementTree.ParseError as err:
        raise OutlineFileError(f"The outline file {path} is not SVG/XML ({err}); save it as plain SVG.") from err
    pen = CubicContourPen()
    try:
        _draw(root, _ClosingPen(pen))
    except _Unsupported as err:
        what, advice = err.args
        raise OutlineFileError(f"The outline file {path} has {what}, which wai-font does not draw; {advice}.") from err
    except _BadPage as err:
        what, advice = err.args
        raise OutlineFileError(f"The outline file {path} has {what}; {advice}.") from err
    except OutlineTooLargeError as err:
        raise OutlineFileError(f"The outline file {path} {err}.") from err
    except (ZeroDivisionError, OverflowError) as err:
        raise OutlineFileError(
            f"The outline file {path} has an arc or transform whose numbers are too large or too small to draw "
            f"({err}); redraw that part of the path."
        ) from err
    except (ValueError, IndexError) as err:
        raise OutlineFileError(f"The outline file {path} has geometry wai-font cannot read ({err}); save it as plain SVG.") from err
    # y down from the ascender -> y up from the baseline.
    contours = [np.stack([c[:, 0], ascender - c[:, 1]], axis=1) for c in pen.contours]
    _checked(path, contours)
    if not contours:
        raise OutlineFileError(f"The outline file {path} has no <path> with an outline; draw the glyph as a filled path.")
    return tuple(contours)


def read_svg_record(path: Path) -> dict | None:
    """The record :func:`glyph_svg` kept in the file, or None (another tool's SVG, or an editor dropped it)."""
    try:
        root = ElementTree.parse(path).getroot()
    except (OSError, ElementTree.ParseError):
        return None  # read_glyph_svg says what is wrong with the file
    element = root.find(f".//{{{RECORD_NAMESPACE}}}record")
    if element is None or not element.text:
        return None
    try:
        record = json.loads(element.text)
    except ValueError:
        return None
    return record if isinstance(record, dict) else None


def svg_ascender(record: dict | None, ascender: float) -> float:
    """The ascender a build's SVG frame was drawn from (its record keeps a source's: a font compiled from
    that source may have another hhea ascender), else ``ascender``, the font's."""
    value = (record or {}).get("ascender")
    return float(value) if isinstance(value, (int, float)) and math.isfinite(value) and abs(value) < 32768 else ascender


def _number(value: float) -> str:
    text = f"{value:.2f}".rstrip("0").rstrip(".")
    return "0" if text == "-0" else text


def glyph_svg(
    contours_font: Sequence[np.ndarray], *, ascender: float, descender: float, advance: float, name: str,
    record: Mapping[str, object] | None = None,
) -> str:
    """A standalone SVG of one glyph in the frame :func:`read_glyph_svg` reads.

    Args:
        contours_font: closed cubic contours in font units, y up.
        ascender: hhea ascender (the baseline's SVG y).
        descender: hhea descender, negative.
        advance: the glyph's advance width: the viewBox width.
        name: the glyph name, written as the path's id and the file's title.
        record: what relates the points to the base glyph (a variable font's split plan and location,
            :mod:`wai_font.fontio.varying`), kept as JSON in ``<metadata>`` (:func:`read_svg_record`).

    Shape:
        each contour: ``(3k, 2)``, k cubic segments closed implicitly.
    """
    commands = []
    for contour in contours_font:
        pts = np.asarray(contour, dtype=np.float64)
        xy = [(_number(x), _number(ascender - y)) for x, y in pts]
        parts = [f"M{xy[0][0]} {xy[0][1]}"]
        for i in range(0, len(xy), 3):
            c1, c2, p1 = xy[i + 1], xy[i + 2], xy[(i + 3) % len(xy)]
            parts.append(f"C{c1[0]} {c1[1]} {c2[0]} {c2[1]} {p1[0]} {p1[1]}")
        commands.append(" ".join(parts) + "Z")
    height = _number(ascender - descender)
    safe = name.replace("&", "&amp;").replace("<", "&lt;").replace('"', "&quot;")
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {_number(advance)} {height}" '
        f'width="{_number(advance)}" height="{height}">\n'
        f"  <title>{safe}</title>\n"
        + (f'  <metadata><wai:record xmlns:wai="{RECORD_NAMESPACE}">{escape(json.dumps(record, separators=(",", ":")))}'
           "</wai:record></metadata>\n" if record is not None else "")
        +
        f'  <path id="{safe}" fill="black" fill-rule="nonzero" d="{" ".join(commands)}"/>\n'
        "</svg>\n"
    )

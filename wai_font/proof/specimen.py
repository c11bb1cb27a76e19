"""A specimen page of a written font: one HTML file a designer opens in any browser, offline.

The proof PNG (:mod:`wai_font.proof.image`) shows what HarfBuzz and FreeType make of the font; the
specimen shows what a browser makes of it, at the sizes text is read at. The font is embedded in the
page (a base64 ``data:`` URL in ``@font-face``), so the page needs no network, no other file and no
external script, and moving it keeps it working. For every wai-font alternate of the concept it has::

    B -> B.bear   ss01, salt 1                          <- heading (gray)
    default 120 px          | ss01 120 px               <- labels (gray)
    Bear                    | Bear                      <- the concept word, default beside the set on
    ...                     | ...                          at several sizes
    SPHINX OF BLACK QUARTZ  | SPHINX OF BLACK QUARTZ    <- a pangram holding the letter, several sizes

The left cell is the font as typed; the right cell the same text with
``font-feature-settings: "ss01" 1`` (or ``"salt" N`` for an alternate only salt reaches), which is
exactly what a web page would write to get the alternate. Both cells have the same fixed width and the
same left edge within the cell, so in a screenshot the two cells of a row differ only where the
alternate is drawn. Cells narrow with the window and long lines wrap (:data:`CELL_PX`). Labels and headings are gray and the samples black, so the samples can be told
apart from the captions by darkness alone.

A variable font gets a range slider per ``fvar`` axis (minimum to maximum, starting at the default);
moving one sets ``font-variation-settings`` on every sample through one CSS variable. Under its word
rows each alternate also has one row per axis end (``wght 100``, ``wght 900``, ``MRPH 0``) at a fixed
location, so every end is on the page whatever the sliders say. The starting
values can be given in the page's address, ``specimen.html#wght=900&wdth=75``, so a link shows the
font at one location. The page's only script is those few lines, inline.

The page is a pure function of the font's bytes and the concept: the same font writes the same page.
"""

from __future__ import annotations

import base64
import html
import io
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from wai_font.errors import ConfigError
from wai_font.fontio import WaiAlternate, atomic_write_bytes, inspect_font, open_font
from wai_font.proof.preview import compile_ufo_for_preview, is_source

__all__ = ["SpecimenAxis", "axis_ends", "specimen_html", "write_specimen"]

WORD_SIZES = (120, 72, 36, 18)
"""Pixel sizes of the concept word rows."""
PANGRAM_SIZES = (36, 18, 12)
"""Pixel sizes of the pangram rows."""
AXIS_END_SIZE = 72
"""Pixel size of a variable font's word rows at each axis end (:func:`axis_ends`)."""
CELL_PX = 720
"""Width of each of the two cells of a row, in CSS pixels, where the window has room (1488 px and up);
a narrower window shares its width between the two, and a line too long for its cell wraps, the same
way in both cells (the alternate has its base's advance), so nothing is cut off or off screen."""
PAD_PX = 16
"""Left padding of the text inside a cell, in CSS pixels."""

_PANGRAM_UPPER = "SPHINX OF BLACK QUARTZ, JUDGE MY VOW"
_PANGRAM_LOWER = "the quick brown fox jumps over the lazy dog"
_MIME = {b"wOF2": ("font/woff2", "woff2"), b"wOFF": ("font/woff", "woff"), b"OTTO": ("font/otf", "opentype")}


@dataclass(frozen=True)
class SpecimenAxis:
    """One ``fvar`` axis as the page's slider offers it."""

    tag: str
    name: str
    minimum: float
    default: float
    maximum: float


def _font_bytes(font_path: Path) -> bytes:
    """The bytes a browser loads: the file itself, or a UFO compiled to TTF as the proof compiles it."""
    if is_source(font_path):
        return compile_ufo_for_preview(font_path)
    return font_path.read_bytes()


def _axes(data: bytes) -> tuple[SpecimenAxis, ...]:
    from fontTools.ttLib import TTFont

    font = TTFont(io.BytesIO(data), lazy=True)
    if "fvar" not in font:
        return ()
    names = font["name"]
    return tuple(SpecimenAxis(axis.axisTag, str(names.getDebugName(axis.axisNameID) or axis.axisTag),
                              float(axis.minValue), float(axis.defaultValue), float(axis.maxValue))
                 for axis in font["fvar"].axes)


def sample_word(concept: str, char: str) -> str:
    """The concept word with ``char`` in it: its first case-insensitive match set in ``char``'s case
    (``Bear`` for B of "bear"), else ``char`` before the word (``X bear``)."""
    for index, letter in enumerate(concept):
        if letter.casefold() == char.casefold():
            return concept[:index] + char + concept[index + 1 :]
    return f"{char} {concept}"


def sample_pangram(char: str) -> str:
    """A pangram in ``char``'s case that holds ``char``; other characters are put in front of one."""
    if char in _PANGRAM_UPPER:
        return _PANGRAM_UPPER
    if char in _PANGRAM_LOWER:
        return _PANGRAM_LOWER.capitalize() if char != "t" else _PANGRAM_LOWER
    return f"{char} {_PANGRAM_UPPER.capitalize()}"


def _feature_css(alternate: WaiAlternate) -> tuple[str, str] | None:
    """(CSS value, caption) reaching the alternate: its stylistic set, else its salt index."""
    if alternate.feature_tag:
        return f'"{alternate.feature_tag}" 1', alternate.feature_tag
    if alternate.salt_index:
        return f'"salt" {alternate.salt_index}', f"salt {alternate.salt_index}"
    return None


def _row(text: str, size: int, feature: str, caption: str) -> str:
    sample = html.escape(text)
    return (f'<div class="row"><div class="label">default {size} px</div><div class="label">{html.escape(caption)} '
            f'{size} px</div>\n<div class="cell"><p class="sample" style="font-size: {size}px">{sample}</p></div>'
            f'<div class="cell"><p class="sample" style="font-size: {size}px; font-feature-settings: '
            f'{html.escape(feature)}">{sample}</p></div></div>')


def _axis_end_row(text: str, size: int, feature: str, caption: str, tag: str, value: float) -> str:
    """A row at one axis end (the other axes at their defaults), whatever the sliders say."""
    sample, where = html.escape(text), f"{html.escape(tag)} {value:g}"
    fixed = html.escape(f'"{tag}" {value:g}')
    return (f'<div class="row" data-axis-end="{where}"><div class="label">default {where} {size} px</div>'
            f'<div class="label">{html.escape(caption)} {where} {size} px</div>\n'
            f'<div class="cell"><p class="sample" style="font-size: {size}px; font-variation-settings: {fixed}">'
            f'{sample}</p></div><div class="cell"><p class="sample" style="font-size: {size}px; '
            f'font-feature-settings: {html.escape(feature)}; font-variation-settings: {fixed}">{sample}</p></div></div>')


def axis_ends(axes: Sequence[SpecimenAxis]) -> tuple[tuple[str, float], ...]:
    """``(tag, value)`` of every axis's minimum and maximum that is not its default: the rows the
    specimen shows at fixed locations (MRPH: 0, the letter; its default 100 is the concept)."""
    return tuple((axis.tag, value) for axis in axes
                 for value in dict.fromkeys((axis.minimum, axis.maximum)) if value != axis.default)


def _section(alternate: WaiAlternate, char: str | None, concept: str,
             ends: Sequence[tuple[str, float]] = ()) -> str:
    reach = _feature_css(alternate)
    where = ", ".join(part for part in (alternate.feature_tag,
                                        f"salt {alternate.salt_index}" if alternate.salt_index else None) if part)
    heading = f"{html.escape(alternate.base)} &rarr; {html.escape(alternate.name)} &nbsp; {html.escape(where)}"
    if reach is None or char is None:
        why = ("no feature reaches it" if reach is None else
               "no character maps to its base: pick it in the glyph palette")
        return f'<section><h2>{heading}</h2><p class="note">Not shown: {why}.</p></section>'
    feature, caption = reach
    rows = [_row(sample_word(concept, char), size, feature, caption) for size in WORD_SIZES]
    rows += [_axis_end_row(sample_word(concept, char), AXIS_END_SIZE, feature, caption, tag, value)
             for tag, value in ends]
    rows += [_row(sample_pangram(char), size, feature, caption) for size in PANGRAM_SIZES]
    return f'<section data-glyph="{html.escape(alternate.name)}"><h2>{heading}</h2>\n' + "\n".join(rows) + "</section>"


def _sliders(axes: Sequence[SpecimenAxis]) -> str:
    if not axes:
        return ""
    inputs = "\n".join(
        f'<label>{html.escape(axis.name)} ({html.escape(axis.tag)}) <input type="range" data-axis="{html.escape(axis.tag)}" '
        f'min="{axis.minimum:g}" max="{axis.maximum:g}" value="{axis.default:g}" step="any"> '
        f'<output>{axis.default:g}</output></label>'
        for axis in axes)
    return f'<div class="axes">{inputs}</div>'


_STYLE = """
body {{ margin: 24px; background: #fff; color: #777; font: 13px/1.4 sans-serif; }}
h1 {{ font-size: 16px; font-weight: normal; margin: 0 0 16px; }}
h2 {{ font-size: 13px; font-weight: normal; margin: 24px 0 8px; }}
.axes label {{ display: block; }}
.row {{ display: grid; grid-template-columns: repeat(2, minmax(0, {cell}px)); column-gap: 0; }}
.label {{ padding-left: {pad}px; color: #999; font-size: 11px; }}
.cell {{ min-width: 0; overflow: hidden; }}
.sample {{ font-family: "WaiSpecimen", monospace; font-variation-settings: var(--wai-variations, normal);
           color: #000; white-space: pre-wrap; overflow-wrap: anywhere; margin: 0; padding-left: {pad}px;
           line-height: 1.3; }}
"""

_SCRIPT = """
const sliders = Array.from(document.querySelectorAll("input[data-axis]"));
for (const part of location.hash.slice(1).split("&")) {
  const [tag, value] = part.split("=");
  const slider = sliders.find((s) => s.dataset.axis === decodeURIComponent(tag || ""));
  if (slider && value !== undefined && !Number.isNaN(parseFloat(value))) slider.value = value;
}
function apply() {
  const settings = sliders.map((s) => `"${s.dataset.axis}" ${s.value}`).join(", ");
  document.documentElement.style.setProperty("--wai-variations", settings || "normal");
  for (const s of sliders) s.nextElementSibling.textContent = s.value;
}
for (const s of sliders) s.addEventListener("input", apply);
apply();
"""


def specimen_html(font_path: Path, concept: str | None = None) -> str:
    """The specimen page of the font at ``font_path`` for ``concept``'s alternates (all when None).

    Raises:
        InputFontError: the font cannot be read.
        ConfigError: the font has no wai-font alternates (of ``concept``).
    """
    font_path = Path(font_path)
    source = open_font(font_path)
    alternates = [alt for alt in inspect_font(source).alternates if concept is None or alt.concept == concept]
    if not alternates:
        what = f" of the concept {concept!r}" if concept is not None else ""
        raise ConfigError(f"{font_path.name} has no wai-font alternates{what} to show in a specimen; add some with "
                          "`wai-font build` or `wai-font add`.")
    data = _font_bytes(font_path)
    mime, css_format = _MIME.get(data[:4], ("font/ttf", "truetype"))
    characters: dict[str, str] = {}
    for code, name in sorted(source.character_map().items()):
        characters.setdefault(name, chr(code))
    title = f"{source.family} {source.style}".strip()
    word = concept if concept is not None else alternates[0].concept
    axes = _axes(data)
    sections = "\n".join(_section(alt, characters.get(alt.base), concept or alt.concept, axis_ends(axes))
                         for alt in alternates)
    face = (f'@font-face {{ font-family: "WaiSpecimen"; src: url("data:{mime};base64,'
            f'{base64.b64encode(data).decode("ascii")}") format("{css_format}"); }}')
    return (f'<!doctype html>\n<html lang="en"><head><meta charset="utf-8">\n'
            f"<title>{html.escape(title)}: {html.escape(word)}</title>\n"
            f"<style>\n{face}\n{_STYLE.format(cell=CELL_PX, pad=PAD_PX).strip()}\n</style></head>\n<body>\n"
            f"<h1>{html.escape(title)} &middot; {html.escape(font_path.name)}</h1>\n"
            f"{_sliders(axes)}\n{sections}\n<script>{_SCRIPT}</script>\n</body></html>\n")


def write_specimen(font_path: Path, path: Path, concept: str | None = None) -> Path:
    """Write :func:`specimen_html` to ``path`` atomically (UTF-8) and return ``path``."""
    atomic_write_bytes(Path(path), specimen_html(font_path, concept).encode("utf-8"))
    return Path(path)

"""A PNG proof of a written font: the same text shaped without and with OpenType features.

The proof is rendered from the font file itself, the way an application would show it, so it checks what
was written rather than what was meant to be written: HarfBuzz shapes the text (cmap, GSUB, GPOS: if the
stylistic set does not reach the alternate for the text's script, the proof shows the base glyph) and
FreeType rasterizes each shaped glyph by its index. The image has two blocks of the same size, one above
the other::

    default            <- caption, shaped with the same font and no features (left out if the font
                          cannot render it, or when ``caption=False``)
    Bear
    ss01 bear          <- the features in hb-shape syntax: ``ss01``, ``-liga``, ``salt=2``, and a label
    B.bear: legibil... <- optional notes, one caption line each (a build's classifier scores)
    Bear                  the same text with the features: here B is the alternate B.bear

The caption area has the same height in both blocks (the first block's is blank where the second has
notes), so the two halves still differ only where the features change the rendering and in the captions.

Glyphs that no character reaches (a designer's ``a.sc``) cannot be typed, so they are drawn by name after
the text, each line with its own glyph of a pair: the base in the first, its alternate in the second.

Positions come from HarfBuzz in font units and are scaled to pixels exactly; FreeType places each glyph at
its fractional pen position (``FT_Set_Transform``'s sub-pixel delta), unhinted, so the proof shows the
outlines as designed. Ink is combined by taking the darker of overlapping glyphs; black on white, 8-bit gray.

Everything is deterministic: the same font bytes, text and options give the same pixels, and
:func:`save_png` writes them with no timestamp or metadata chunk, so the same proof has the same bytes;
the file gets the same permissions as the fonts beside it (those the umask allows).
"""

from __future__ import annotations

import io
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import freetype
import numpy as np
import uharfbuzz as hb
from PIL import Image

from wai_font.errors import ConfigError, InputFontError
from wai_font.fontio import atomic_write_bytes
from wai_font.proof.preview import compile_ufo_for_preview, is_source

__all__ = ["axis_end_locations", "proof_at_axis_ends", "proof_image", "save_png", "word_proof_image"]


@dataclass(frozen=True)
class _Sprite:
    """One rendered glyph: 8-bit coverage and its top-left pixel relative to the line's origin (y down)."""

    coverage: np.ndarray
    column: int
    row: int


@dataclass(frozen=True)
class _Line:
    """A shaped, rendered line and its box relative to its origin: columns [left, right), rows [top, bottom)."""

    sprites: tuple[_Sprite, ...]
    left: int
    right: int
    top: int
    bottom: int
    has_missing_glyphs: bool


def _unpacked(data: bytes) -> bytes:
    """WOFF and WOFF2 unpacked to the sfnt they wrap (neither HarfBuzz nor FreeType here reads WOFF2)."""
    if data[:4] not in (b"wOFF", b"wOF2"):
        return data
    from fontTools.ttLib import TTFont

    font = TTFont(io.BytesIO(data))
    font.flavor = None
    buffer = io.BytesIO()
    font.save(buffer, reorderTables=False)
    return buffer.getvalue()


def _open_font(font_path: Path) -> tuple[hb.Font, freetype.Face]:
    try:
        data = compile_ufo_for_preview(font_path) if is_source(font_path) else _unpacked(Path(font_path).read_bytes())
    except OSError as error:
        raise InputFontError(f"Cannot read the font {font_path} for the proof: {error.strerror or error}.") from error
    try:
        ft_face = freetype.Face(io.BytesIO(data))
    except freetype.FT_Exception as error:
        raise InputFontError(f"{font_path} is not a font FreeType can open; pass a TTF or OTF file.") from error
    hb_face = hb.Face(data)
    if hb_face.glyph_count == 0:
        raise InputFontError(f"{font_path} has no glyphs HarfBuzz can shape; pass a TTF or OTF file.")
    return hb.Font(hb_face), ft_face


def _set_variations(
    hb_font: hb.Font, ft_face: freetype.Face, variations: Mapping[str, float], font_path: Path
) -> None:
    if not variations:
        return
    if not ft_face.has_multiple_masters:
        raise ConfigError(f"{font_path} is not a variable font; proof it without variations.")
    axes = ft_face.get_variation_info().axes
    by_tag = {axis.tag: axis for axis in axes}
    for tag, value in variations.items():
        axis = by_tag.get(tag)
        if axis is None:
            raise ConfigError(f"{font_path} has no variation axis {tag!r}; its axes are {', '.join(by_tag)}.")
        if not axis.minimum <= value <= axis.maximum:
            raise ConfigError(
                f"{tag}={value} is outside the range {axis.minimum:g}..{axis.maximum:g} of {font_path}."
            )
    ft_face.set_var_design_coords([float(variations.get(axis.tag, axis.default)) for axis in axes])
    hb_font.set_variations(dict(variations))


def _check_features(features: Mapping[str, bool | int]) -> None:
    for tag, value in features.items():
        if len(tag) != 4 or not tag.isascii() or not tag.isprintable():
            raise ConfigError(f"OpenType feature tags have four ASCII characters, got {tag!r}.")
        if isinstance(value, bool) or (isinstance(value, int) and value >= 0):
            continue
        raise ConfigError(f"Feature {tag} needs True, False or a non-negative alternate number, got {value!r}.")


def _feature_caption(features: Mapping[str, bool | int]) -> str:
    """The features in hb-shape syntax: ``ss01``, ``-liga``, ``salt=2``; ``default`` when there are none."""
    words = []
    for tag, value in features.items():
        number = int(value)
        words.append(f"-{tag}" if number == 0 else tag if number == 1 else f"{tag}={number}")
    return " ".join(words) or "default"


def _render_line(
    hb_font: hb.Font,
    ft_face: freetype.Face,
    text: str,
    features: Mapping[str, bool | int],
    size_px: int,
    glyphs: Sequence[int] = (),
    swap: Mapping[int, int] | None = None,
) -> _Line:
    """Shape ``text`` with HarfBuzz, append ``glyphs`` (ids, unshaped) and render all with FreeType.

    ``swap`` replaces the glyph at a position of the shaped run by another id, keeping its place (an
    alternate has its base's advance and positioning): one letter of a word shown replaced.
    """
    buffer = hb.Buffer()
    buffer.add_str(text)
    buffer.guess_segment_properties()
    hb.shape(hb_font, buffer, dict(features))
    placed = [(info.codepoint, pos.x_advance, pos.x_offset, pos.y_offset)
              for info, pos in zip(buffer.glyph_infos, buffer.glyph_positions or ())]
    placed += [(glyph, hb_font.get_glyph_h_advance(glyph), 0, 0) for glyph in glyphs]
    for index, glyph in (swap or {}).items():
        placed[index] = (glyph, *placed[index][1:])

    px_per_unit = size_px / ft_face.units_per_EM
    ft_face.set_pixel_sizes(0, size_px)
    identity = freetype.FT_Matrix(0x10000, 0, 0, 0x10000)
    flags = freetype.FT_LOAD_NO_HINTING | freetype.FT_LOAD_NO_BITMAP | freetype.FT_LOAD_RENDER

    sprites = []
    pen_units = 0
    for glyph, x_advance, x_offset, y_offset in placed:
        origin_x = (pen_units + x_offset) * px_per_unit
        origin_y = y_offset * px_per_unit  # y up, as in the font
        whole_x, whole_y = int(np.floor(origin_x)), int(np.floor(origin_y))
        delta = freetype.FT_Vector(round((origin_x - whole_x) * 64), round((origin_y - whole_y) * 64))
        ft_face.set_transform(identity, delta)
        ft_face.load_glyph(glyph, flags)
        slot = ft_face.glyph
        bitmap = slot.bitmap
        if bitmap.rows and bitmap.width:
            coverage = np.array(bitmap.buffer, dtype=np.uint8).reshape(bitmap.rows, bitmap.pitch)[:, : bitmap.width]
            sprites.append(_Sprite(coverage, whole_x + slot.bitmap_left, -(whole_y + slot.bitmap_top)))
        pen_units += x_advance
    ft_face.set_transform(identity, freetype.FT_Vector(0, 0))

    advance_px = int(np.ceil(pen_units * px_per_unit))
    ascender_px = int(np.ceil(ft_face.ascender * px_per_unit))
    descender_px = int(np.ceil(-ft_face.descender * px_per_unit))
    return _Line(
        sprites=tuple(sprites),
        left=min([0, *(s.column for s in sprites)]),
        right=max([advance_px, *(s.column + s.coverage.shape[1] for s in sprites)]),
        top=min([-ascender_px, *(s.row for s in sprites)]),
        bottom=max([descender_px, *(s.row + s.coverage.shape[0] for s in sprites)]),
        has_missing_glyphs=any(glyph == 0 for glyph, *_ in placed),
    )


def _glyph_ids(hb_font: hb.Font, pairs: Sequence[tuple[str, str]], font_path: Path) -> tuple[list[int], list[int]]:
    """The glyph ids of each line's half of ``pairs``."""
    lines: tuple[list[int], list[int]] = ([], [])
    for pair in pairs:
        for ids, name in zip(lines, pair):
            glyph = hb_font.get_glyph_from_name(name)
            if glyph is None:
                raise ConfigError(f"{Path(font_path).name} has no glyph {name!r} to show in the proof.")
            ids.append(glyph)
    return lines


def _stamp(ink: np.ndarray, line: _Line, column: int, row: int) -> None:
    """Draw ``line`` into ``ink`` (darker wins) with its origin at pixel (``column``, ``row``)."""
    for sprite in line.sprites:
        rows, columns = sprite.coverage.shape
        top, left = row + sprite.row, column + sprite.column
        region = ink[top : top + rows, left : left + columns]
        np.maximum(region, sprite.coverage, out=region)


def proof_image(
    font_path: Path,
    text: str,
    features: Mapping[str, bool | int],
    *,
    size_px: int = 160,
    variations: Mapping[str, float] | None = None,
    caption: bool = True,
    label: str | None = None,
    glyphs: Sequence[tuple[str, str]] = (),
    notes: Sequence[str] = (),
) -> Image.Image:
    """Render ``text`` from the font file twice: with no features, then with ``features``.

    The two lines sit in two blocks of identical size, so the image's top and bottom halves differ only
    where the features change the rendering (and in the captions). Each block has a margin of a quarter em
    around its content.

    Args:
        font_path: a TTF or OTF file (a written output font), or a UFO, proofed as ufo2ft compiles it.
        text: the text to show, e.g. the concept word.
        features: OpenType features for the second line, e.g. ``{"ss01": True}`` or ``{"salt": 2}``.
        size_px: pixels per em of the text.
        variations: design coordinates of a variable font, e.g. ``{"wght": 700}``; both lines use them.
        caption: put a small caption naming the features above each line, set in the same font.
        label: words after the second caption's feature names, e.g. the concept (``ss01 bear``); left
            out when the font cannot render them.
        glyphs: glyphs no character reaches, as pairs of names (first line, second line), e.g.
            ``[("a.sc", "a.sc.bear")]``; drawn after the text, one space apart.
        notes: more caption lines under the second caption, e.g. a build's legibility scores; each is
            set in the font too and left out when the font cannot render it (or without captions).

    Returns:
        An 8-bit gray (``"L"``) image, black text on white.

    Raises:
        InputFontError: the file cannot be read or is not a font.
        ConfigError: empty text and no glyphs, a bad size, feature tag or value, a glyph name the font does
            not have, or a variation the font does not have.
    """
    if not text and not glyphs:
        raise ConfigError("The proof text is empty; pass the word to show.")
    if size_px < 1:
        raise ConfigError(f"The proof size must be a positive number of pixels per em, got {size_px}.")
    _check_features(features)
    hb_font, ft_face = _open_font(font_path)
    _set_variations(hb_font, ft_face, variations or {}, font_path)

    text = f"{text} " if text and glyphs else text
    lines = [_render_line(hb_font, ft_face, text, line_features, size_px, ids)
             for line_features, ids in zip(({}, features), _glyph_ids(hb_font, glyphs, font_path))]
    stacks, note_px = _caption_stacks(hb_font, ft_face, features, size_px, caption=caption, label=label, notes=notes)
    return _composed(lines, stacks, size_px, note_px)


def _caption_stacks(
    hb_font: hb.Font,
    ft_face: freetype.Face,
    features: Mapping[str, bool | int],
    size_px: int,
    *,
    caption: bool,
    label: str | None,
    notes: Sequence[str],
) -> tuple[list[list[_Line]], int]:
    """The caption lines above each block's text (none when the font cannot render a caption, or without
    captions), and the notes' size in pixels per em."""
    caption_px = max(12, size_px // 5)
    captions = [
        _render_line(hb_font, ft_face, words, {}, caption_px) for words in ("default", _feature_caption(features))
    ]
    if label:
        labelled = _render_line(hb_font, ft_face, f"{_feature_caption(features)} {label}", {}, caption_px)
        if not labelled.has_missing_glyphs:
            captions[1] = labelled
    if any(line.has_missing_glyphs for line in captions):
        caption = False
    note_px = max(10, caption_px * 3 // 4)
    note_lines = [line for line in (_render_line(hb_font, ft_face, note, {}, note_px) for note in notes)
                  if not line.has_missing_glyphs]
    stacks: list[list[_Line]] = [[captions[0]], [captions[1], *note_lines]] if caption else [[], []]
    return stacks, note_px


def _composed(lines: Sequence[_Line], stacks: Sequence[Sequence[_Line]], size_px: int, note_px: int) -> Image.Image:
    """The two blocks, each its captions over its line of text, of one size, a quarter em of margin around
    each; black on white."""
    margin = max(4, size_px // 4)
    caption_gap = max(2, size_px // 10)
    offsets, caption_height = _caption_layout(stacks, note_gap=max(1, note_px // 4))
    if caption_height:
        caption_height += caption_gap
    line_top = min(line.top for line in lines)
    line_height = max(line.bottom for line in lines) - line_top
    shown = list(lines) + [line for stack in stacks for line in stack]
    left = min(line.left for line in shown)
    width = max(line.right for line in shown) - left + 2 * margin
    block_height = 2 * margin + caption_height + line_height

    ink = np.zeros((2 * block_height, width), dtype=np.uint8)
    for block, line in enumerate(lines):
        block_top = block * block_height + margin
        for caption_line, offset in zip(stacks[block], offsets[block]):
            _stamp(ink, caption_line, margin - left, block_top + offset)
        _stamp(ink, line, margin - left, block_top + caption_height - line_top)
    return Image.fromarray(255 - ink, mode="L")


def word_proof_image(font_path: Path, word: str, alternates: Mapping[str, str], *, size_px: int = 120,
                     variations: Mapping[str, float] | None = None) -> Image.Image:
    """The word as the paper shows it: as typed, with each single letter replaced, and with all replaced.

    Each row is the word shaped by HarfBuzz with default features; a row swaps the glyph of one letter
    (or of every letter) for its alternate in place, so the designer sees which replacements read best.
    A small caption in the font names each row (``default``, ``B.bear``, ``all``). ``variations``: design
    coordinates of a variable font, as for :func:`proof_image`.

    Raises:
        InputFontError: the file cannot be read or is not a font.
        ConfigError: an empty word, or no letter of it has an alternate in ``alternates`` (base -> name),
            or a variation the font does not have.
    """
    if not word:
        raise ConfigError("The proof word is empty; pass the word to show.")
    hb_font, ft_face = _open_font(font_path)
    _set_variations(hb_font, ft_face, variations or {}, font_path)
    buffer = hb.Buffer()
    buffer.add_str(word)
    buffer.guess_segment_properties()
    hb.shape(hb_font, buffer, {})
    ids = {hb_font.get_glyph_from_name(base): hb_font.get_glyph_from_name(alt) for base, alt in alternates.items()}
    spots = {i: ids[info.codepoint] for i, info in enumerate(buffer.glyph_infos) if ids.get(info.codepoint)}
    if not spots:
        raise ConfigError(f"No letter of {word!r} has an alternate in {Path(font_path).name} to show.")
    rows = [("default", {})] + [(hb_font.glyph_to_string(glyph), {i: glyph}) for i, glyph in spots.items()]
    rows += [("all", spots)] if len(spots) > 1 else []
    caption_px = max(12, size_px // 5)
    lines = [(_render_line(hb_font, ft_face, name, {}, caption_px), _render_line(hb_font, ft_face, word, {}, size_px, swap=swap))
             for name, swap in rows]
    return _captioned_rows(lines, size_px)


def candidates_proof_image(font_path: Path, text: str, rows: Sequence[tuple[Mapping[str, bool | int], str]], *,
                           size_px: int = 120) -> Image.Image:
    """``text`` once per row, shaped by HarfBuzz with the row's features under the row's caption.

    A build's ``--candidates`` show this way: ``{"salt": 2}`` captioned ``salt 2  B.bear.2: legibility
    0.63, ...``, so each candidate is seen as salt gives it, with its scores. A caption the font cannot
    render is left out.

    Raises:
        InputFontError: the file cannot be read or is not a font.
        ConfigError: empty text, no rows, or a bad feature tag or value.
    """
    if not text or not rows:
        raise ConfigError("The candidates proof needs a text and at least one row of features.")
    for features, _ in rows:
        _check_features(features)
    hb_font, ft_face = _open_font(font_path)
    caption_px = max(12, size_px // 5)
    return _captioned_rows([(_render_line(hb_font, ft_face, caption, {}, caption_px),
                             _render_line(hb_font, ft_face, text, features, size_px)) for features, caption in rows],
                           size_px)


def stacked(images: Sequence[Image.Image]) -> Image.Image:
    """Gray images one under the other, left-aligned, on white: a proof with more proofs below it."""
    canvas = Image.new("L", (max(image.width for image in images), sum(image.height for image in images)), 255)
    top = 0
    for image in images:
        canvas.paste(image, (0, top))
        top += image.height
    return canvas


def _captioned_rows(lines: Sequence[tuple[_Line, _Line]], size_px: int) -> Image.Image:
    """Rows of (caption, text) lines, each caption over its text, a quarter em apart; black on white."""
    margin, gap = max(4, size_px // 4), max(2, size_px // 10)
    left = min(min(c.left, t.left) for c, t in lines)
    width = max(max(c.right, t.right) for c, t in lines) - left + 2 * margin
    heights = [(c.bottom - c.top) * (not c.has_missing_glyphs) + gap + t.bottom - t.top for c, t in lines]
    ink = np.zeros((sum(heights) + margin * (len(lines) + 1), width), dtype=np.uint8)
    top = margin
    for (caption_line, text_line), height in zip(lines, heights):
        if not caption_line.has_missing_glyphs:
            _stamp(ink, caption_line, margin - left, top - caption_line.top)
        _stamp(ink, text_line, margin - left, top + height - text_line.bottom)
        top += height + margin
    return Image.fromarray(255 - ink, mode="L")


def _caption_layout(stacks: Sequence[Sequence[_Line]], note_gap: int) -> tuple[list[list[int]], int]:
    """Each caption line's origin row below its block's top, and the tallest stack's height.

    The first lines of the stacks share one baseline (as the two captions always did); the lines below
    follow ``note_gap`` pixels apart.
    """
    first_top = min([0, *(stack[0].top for stack in stacks if stack)])
    offsets, height = [], 0
    for stack in stacks:
        rows, bottom = [], 0
        for index, line in enumerate(stack):
            rows.append(-first_top if index == 0 else bottom + note_gap - line.top)
            bottom = rows[-1] + line.bottom
        offsets.append(rows)
        height = max(height, bottom)
    return offsets, height


def axis_end_locations(font_path: Path) -> tuple[tuple[str, dict[str, float]], ...]:
    """Where a variable font is proofed: ``(caption, design location)`` of its default (an empty location),
    then of each axis's minimum and maximum with the other axes at their defaults (an end that is the
    default is the default's block). ``MRPH`` is an axis like any other: 0 (the letter) and 100 (the
    concept, its default). Empty for a static font.

    Raises:
        InputFontError: the file cannot be read or is not a font.
    """
    _, ft_face = _open_font(font_path)
    if not ft_face.has_multiple_masters:
        return ()
    axes = ft_face.get_variation_info().axes
    default = ", ".join(f"{axis.tag} {axis.default:g}" for axis in axes)
    locations: list[tuple[str, dict[str, float]]] = [(f"{default} (default)", {})]
    for axis in axes:
        for value in dict.fromkeys((float(axis.minimum), float(axis.maximum))):
            if value != axis.default:
                locations.append((f"{axis.tag} {value:g}", {axis.tag: value}))
    return tuple(locations)


def proof_at_axis_ends(font_path: Path, draw: Callable[[Mapping[str, float] | None], Image.Image], *,
                       size_px: int = 160) -> Image.Image:
    """``draw``'s proof at the default of a variable font and at every axis end (:func:`axis_end_locations`),
    one block under the other, each under a heading naming its location, set in the font; a static font's
    proof is ``draw(None)`` alone. A collapse at one end of an axis (the Black end of wght) shows there.

    Args:
        font_path: the font ``draw`` proofs.
        draw: makes one proof for a location (None: the default), e.g. ``lambda v: proof_image(font,
            "Bear", {"ss01": True}, variations=v)``.
        size_px: the proof's pixels per em, which sizes the headings and margins as the captions are.

    Raises:
        InputFontError: the file cannot be read or is not a font; and whatever ``draw`` raises.
    """
    locations = axis_end_locations(font_path)
    if not locations:
        return draw(None)
    hb_font, ft_face = _open_font(font_path)
    caption_px, margin = max(12, size_px // 5), max(4, size_px // 4)
    pieces = []
    for caption, location in locations:
        heading = _render_line(hb_font, ft_face, caption, {}, caption_px)
        pieces.append((None if heading.has_missing_glyphs else heading, draw(location or None)))
    width = max(max(image.width for _, image in pieces),
                max((heading.right - heading.left + 2 * margin for heading, _ in pieces if heading), default=0))
    heights = [(heading.bottom - heading.top + margin if heading else 0) + image.height for heading, image in pieces]
    ink = np.zeros((margin + sum(heights), width), dtype=np.uint8)
    top = margin
    for (heading, image), height in zip(pieces, heights, strict=True):
        if heading:
            _stamp(ink, heading, margin - heading.left, top - heading.top)
        block = 255 - np.asarray(image.convert("L"), dtype=np.uint8)
        ink[top + height - image.height : top + height, : image.width] = block
        top += height
    return Image.fromarray(255 - ink, mode="L")


def save_png(image: Image.Image, path: Path) -> None:
    """Write ``image`` as a PNG with no metadata, atomically: a complete file or none at ``path``.

    The pixels are copied into a fresh image first, so no ``info`` of the source (ICC profile, DPI, text)
    reaches the file; Pillow writes no timestamp. The file is written like every other output
    (:func:`wai_font.fontio.output.atomic_write_bytes`): through a temporary sibling, with the mode the
    umask gives.

    Raises:
        OutputError: the folder does not exist or cannot be written.
    """
    path = Path(path)
    bare = Image.frombytes(image.mode, image.size, image.tobytes())
    data = io.BytesIO()
    bare.save(data, format="PNG", optimize=False, compress_level=9)
    atomic_write_bytes(path, data.getvalue())

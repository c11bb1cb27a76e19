"""The HarfBuzz + FreeType PNG proof of a written font (wai_font.proof.image)."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from wai_font.errors import ConfigError, InputFontError, OutputError
from wai_font.proof import axis_end_locations, proof_at_axis_ends, proof_image, save_png


@pytest.fixture(scope="module")
def font_with_alternate(quicksand: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Quicksand plus ``B.test`` (B squashed to half height, same advance) reached by ss01 for DFLT and latn."""
    from fontTools.feaLib.builder import addOpenTypeFeaturesFromString
    from fontTools.pens.transformPen import TransformPen
    from fontTools.pens.ttGlyphPen import TTGlyphPen
    from fontTools.ttLib import TTFont

    font = TTFont(quicksand)
    pen = TTGlyphPen(None)
    font.getGlyphSet()["B"].draw(TransformPen(pen, (1, 0, 0, 0.5, 0, 0)))
    glyph_order = [*font.getGlyphOrder(), "B.test"]
    font.setGlyphOrder(glyph_order)
    font["glyf"].glyphOrder = glyph_order
    font["glyf"]["B.test"] = pen.glyph()
    font["hmtx"]["B.test"] = font["hmtx"]["B"]
    addOpenTypeFeaturesFromString(
        font,
        "languagesystem DFLT dflt; languagesystem latn dflt; feature ss01 { sub B by B.test; } ss01;",
    )
    path = tmp_path_factory.mktemp("proof") / "QuicksandTest-Regular.ttf"
    font.save(path)
    return path


def _halves(image: Image.Image) -> tuple[np.ndarray, np.ndarray]:
    pixels = np.asarray(image)
    assert pixels.shape[0] % 2 == 0
    return pixels[: pixels.shape[0] // 2], pixels[pixels.shape[0] // 2 :]


def _ink_columns(pixels: np.ndarray) -> np.ndarray:
    return np.flatnonzero((pixels < 255).any(axis=0))


# smoke


def test_smoke_black_on_white(quicksand: Path) -> None:
    image = proof_image(quicksand, "Bear", {"ss01": True})
    assert image.mode == "L"
    assert image.getextrema() == (0, 255)
    corners = np.asarray(image)[[0, 0, -1, -1], [0, -1, 0, -1]]
    assert (corners == 255).all()


# bad input


def test_missing_and_non_font_files(tmp_path: Path) -> None:
    with pytest.raises(InputFontError, match="Cannot read the font"):
        proof_image(tmp_path / "missing.ttf", "B", {})
    not_a_font = tmp_path / "notes.ttf"
    not_a_font.write_text("not a font")
    with pytest.raises(InputFontError, match="notes.ttf is not a font"):
        proof_image(not_a_font, "B", {})


def test_bad_options(quicksand: Path, inter_vf: Path) -> None:
    with pytest.raises(ConfigError, match="four ASCII"):
        proof_image(quicksand, "B", {"ss1": True})
    with pytest.raises(ConfigError, match="non-negative"):
        proof_image(quicksand, "B", {"salt": -1})
    with pytest.raises(ConfigError, match="empty"):
        proof_image(quicksand, "", {})
    with pytest.raises(ConfigError, match="not a variable font"):
        proof_image(quicksand, "B", {}, variations={"wght": 700})
    with pytest.raises(ConfigError, match="no variation axis 'wdth'"):
        proof_image(inter_vf, "B", {}, variations={"wdth": 90})
    with pytest.raises(ConfigError, match="outside the range 100..900"):
        proof_image(inter_vf, "B", {}, variations={"wght": 1000})


def test_save_into_missing_folder(tmp_path: Path) -> None:
    with pytest.raises(OutputError, match="Cannot write in .*nowhere"):
        save_png(Image.new("L", (4, 4), 255), tmp_path / "nowhere" / "proof.png")


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o002, 0o664), (0o077, 0o600)])
def test_png_mode_follows_the_umask_like_the_fonts(tmp_path: Path, umask: int, mode: int) -> None:
    import os

    from wai_font.fontio import atomic_write_bytes

    previous = os.umask(umask)
    try:
        save_png(Image.new("L", (4, 4), 255), tmp_path / "proof.png")
        atomic_write_bytes(tmp_path / "font.ttf", b"font")
    finally:
        os.umask(previous)
    assert (tmp_path / "proof.png").stat().st_mode & 0o777 == mode
    assert (tmp_path / "font.ttf").stat().st_mode & 0o777 == mode


def test_unencoded_glyphs_are_drawn_by_name_after_the_text(font_with_alternate: Path) -> None:
    """B.test has no character: the pair (B, B.test) puts B in the first line and B.test in the second."""
    plain = proof_image(font_with_alternate, "H", {}, caption=False)
    top, bottom = _halves(proof_image(font_with_alternate, "H", {}, caption=False, glyphs=[("B", "B.test")]))
    assert top.shape[1] > np.asarray(plain).shape[1]
    changed = _ink_columns(np.where(top != bottom, 0, 255))
    h_ends = _ink_columns(np.asarray(plain))[-1]
    assert changed.size > 0 and changed.min() > h_ends  # only the appended glyph differs
    only = proof_image(font_with_alternate, "", {}, caption=False, glyphs=[("B", "B.test")])
    assert not np.array_equal(*_halves(only))
    with pytest.raises(ConfigError, match="has no glyph 'B.nope'"):
        proof_image(font_with_alternate, "H", {}, glyphs=[("B", "B.nope")])


# shapes


def test_size_scales_with_size_px(quicksand: Path) -> None:
    small = proof_image(quicksand, "Bear", {}, size_px=40)
    large = proof_image(quicksand, "Bear", {}, size_px=160)
    assert large.size[0] == pytest.approx(4 * small.size[0], rel=0.1)
    assert large.size[1] == pytest.approx(4 * small.size[1], rel=0.1)


# behaviour


def test_lines_equal_without_features(quicksand: Path) -> None:
    top, bottom = _halves(proof_image(quicksand, "Bear", {}))
    assert np.array_equal(top, bottom)


def test_unused_feature_changes_only_the_caption(quicksand: Path) -> None:
    top, bottom = _halves(proof_image(quicksand, "Bear", {"ss01": True}, caption=False))
    assert np.array_equal(top, bottom)
    top, bottom = _halves(proof_image(quicksand, "Bear", {"ss01": True}))
    assert not np.array_equal(top, bottom)


def test_existing_feature_changes_the_line(quicksand: Path) -> None:
    top, bottom = _halves(proof_image(quicksand, "1/2", {"frac": True}, caption=False))
    assert not np.array_equal(top, bottom)


def test_alternate_differs_exactly_where_the_glyph_is(font_with_alternate: Path) -> None:
    top, bottom = _halves(proof_image(font_with_alternate, "HBH", {"ss01": True}, caption=False))
    changed = _ink_columns(np.where(top != bottom, 0, 255))
    assert changed.size > 0
    ink = _ink_columns(top)
    gaps = np.flatnonzero(np.diff(ink) > 1)  # the two white gaps: H|B and B|H
    assert len(gaps) == 2
    first_h_ends, second_h_starts = ink[gaps[0]], ink[gaps[1] + 1]
    assert first_h_ends < changed.min() and changed.max() < second_h_starts
    # The squashed B keeps its baseline and loses its top half.
    rows_with_ink = np.flatnonzero((bottom[:, first_h_ends + 1 : second_h_starts] < 255).any(axis=1))
    rows_with_ink_before = np.flatnonzero((top[:, first_h_ends + 1 : second_h_starts] < 255).any(axis=1))
    assert rows_with_ink.max() == rows_with_ink_before.max()
    assert rows_with_ink.size == pytest.approx(rows_with_ink_before.size / 2, abs=3)


def test_variations_change_both_lines(inter_vf: Path) -> None:
    regular = np.asarray(proof_image(inter_vf, "Bear", {}, caption=False))
    black = proof_image(inter_vf, "Bear", {}, variations={"wght": 900}, caption=False)
    top, bottom = _halves(black)
    assert np.array_equal(top, bottom)
    assert (np.asarray(black) < 128).sum() > 1.3 * (regular < 128).sum()


def _chunk_types(data: bytes) -> list[bytes]:
    types, offset = [], 8
    while offset < len(data):
        (length,) = struct.unpack(">I", data[offset : offset + 4])
        types.append(data[offset + 4 : offset + 8])
        offset += 12 + length
    return types


def test_same_input_same_png_bytes_and_no_metadata(font_with_alternate: Path, tmp_path: Path) -> None:
    first, second = tmp_path / "a.png", tmp_path / "b.png"
    image = proof_image(font_with_alternate, "Bear", {"ss01": True})
    image.info["dpi"] = (300, 300)
    save_png(image, first)
    save_png(proof_image(font_with_alternate, "Bear", {"ss01": True}), second)
    assert first.read_bytes() == second.read_bytes()
    assert set(_chunk_types(first.read_bytes())) == {b"IHDR", b"IDAT", b"IEND"}
    assert np.array_equal(np.asarray(Image.open(first)), np.asarray(image))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png", "b.png"]


def test_label_extends_the_second_caption_only_when_the_font_can_set_it(quicksand):
    plain = proof_image(quicksand, "Bear", {"ss01": True})
    labelled = proof_image(quicksand, "Bear", {"ss01": True}, label="bear")
    unsettable = proof_image(quicksand, "Bear", {"ss01": True}, label="\u718a")
    assert labelled.tobytes() != plain.tobytes()
    assert unsettable.tobytes() == plain.tobytes()


def test_notes_are_caption_lines_of_the_second_block_only(font_with_alternate: Path) -> None:
    """Scores go under the second caption; the halves stay the same size and the text lines still align."""
    plain = proof_image(font_with_alternate, "HBH", {"ss01": True}, label="test")
    noted = proof_image(font_with_alternate, "HBH", {"ss01": True}, label="test",
                        notes=["B.test: legibility 0.97, 4-way 0.99, style 0.62", "\u718a not settable"])
    one = proof_image(font_with_alternate, "HBH", {"ss01": True}, label="test",
                      notes=["B.test: legibility 0.97, 4-way 0.99, style 0.62"])
    assert noted.tobytes() == one.tobytes()  # a note the font cannot set is left out
    assert noted.height > plain.height
    top, bottom = _halves(noted)
    plain_top, plain_bottom = _halves(plain)
    # Below the captions each half is the plain proof's half: the words are where they were.
    words = int(0.6 * plain_top.shape[0])
    assert np.array_equal(top[-words:, : plain.width], plain_top[-words:])
    assert np.array_equal(bottom[-words:, : plain.width], plain_bottom[-words:])
    # The notes are ink in the second half's caption area only.
    note_rows = (bottom < 255).any(axis=1) & ~(top < 255).any(axis=1)
    assert note_rows.sum() > 10
    without_captions = proof_image(font_with_alternate, "HBH", {"ss01": True}, caption=False, notes=["B.test: 0.97"])
    assert without_captions.tobytes() == proof_image(font_with_alternate, "HBH", {"ss01": True}, caption=False).tobytes()


def find_block(sheet: np.ndarray, block: np.ndarray) -> int | None:
    """The row at which ``block`` lies in ``sheet`` (from its left edge, white to its right), if it does."""
    height, width = block.shape
    first = int(np.flatnonzero((block < 255).any(axis=1))[0])
    for row in np.flatnonzero((sheet[:, :width] == block[first]).all(axis=1)):
        top = int(row) - first
        if 0 <= top <= sheet.shape[0] - height and np.array_equal(sheet[top : top + height, :width], block) and (
                sheet[top : top + height, width:] == 255).all():
            return top
    return None


def test_a_variable_font_is_proofed_at_its_default_and_every_axis_end(inter_vf: Path, quicksand: Path) -> None:
    """Issue 21: a collapse at the Black end was visible only in the specimen's slider; the proof showed the default."""
    assert axis_end_locations(inter_vf) == (("wght 400 (default)", {}), ("wght 100", {"wght": 100.0}),
                                            ("wght 900", {"wght": 900.0}))

    def draw(variations):
        return proof_image(inter_vf, "Bear", {"ss01": True}, variations=variations, label="bear")

    sheet = np.asarray(proof_at_axis_ends(inter_vf, draw))
    blocks = [np.asarray(draw(location or None)) for _, location in axis_end_locations(inter_vf)]
    tops = [find_block(sheet, block) for block in blocks]
    assert None not in tops and tops == sorted(tops), tops  # each proof whole, in order, under its heading
    assert tops[1] - tops[0] > blocks[0].shape[0] and tops[2] - tops[1] > blocks[1].shape[0]
    thin, black = ((255 - block.astype(np.int64)).sum() for block in blocks[1:])
    assert black > 2 * thin
    # A static font's proof is the one proof, as before.
    assert axis_end_locations(quicksand) == ()
    alone = proof_image(quicksand, "Bear", {"ss01": True})
    assert np.array_equal(np.asarray(proof_at_axis_ends(quicksand, lambda v: proof_image(quicksand, "Bear", {"ss01": True},
                                                                                      variations=v))), np.asarray(alone))

"""The binary writer on real Debian fonts: nothing existing moves, every kind of font gets a correct alternate.

Each font stands for a class of defect that real fonts showed (issue 11): stale stored bounding boxes
(DejaVu Sans, Font Awesome), hdmx/LTSH/VDMX (Gentium), vertical metrics in a collection (WenQuanYi Zen
Hei), Graphite tables (Scheherazade), a legacy ``kern`` table beside GPOS kerning (DejaVu) or alone
(Gentium), CID-keyed CFF (Noto Sans CJK). Every test looks at the written file as a user's software
would: OTS, FreeType renders, HarfBuzz shaping, the CLI's exit code and its one line.
"""

from __future__ import annotations

import math
from pathlib import Path

import freetype
import uharfbuzz as hb
import pytest
from click.testing import CliRunner
from fontTools import subset
from fontTools.ttLib import TTFont

from tests.conftest import system_font
from tests.fontio.helpers import COMBINING_MARKS, kerning_mismatches, ots_passes, shape, shape_names, warped
from wai_font.errors import InputFontError
from wai_font.fontio import open_font, read_glyph, resolve_glyph, write_alternates
from wai_font.fontio.svg import glyph_svg
from wai_font_cli.main import cli

DEJAVU = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"
AWESOME = "/usr/share/fonts/truetype/font-awesome/fontawesome-webfont.ttf"
GENTIUM = "/usr/share/fonts/truetype/gentium/Gentium-R.ttf"
ZENHEI = "/usr/share/fonts/truetype/wqy/wqy-zenhei.ttc"
SCHEHERAZADE = "/usr/share/fonts/truetype/scheherazade/Scheherazade-Regular.ttf"
NOTO_CJK = "/usr/share/fonts/opentype/noto/NotoSansCJK-Regular.ttc"
GRAPHITE = ("Silf", "Glat", "Gloc", "Feat", "Sill")
HINTED, UNHINTED = freetype.FT_LOAD_DEFAULT, freetype.FT_LOAD_NO_HINTING


def _write(path: Path, char: str, out_dir: Path, face: int | None = None, suffix: str | None = None):
    font = open_font(path, face)
    base = resolve_glyph(font, char)
    contours = warped(read_glyph(font, base).contours, font.metrics.units_per_em)
    output = out_dir / f"{path.stem}-bear{suffix or ('.otf' if font.format == 'otf' else '.ttf')}"
    return font, base, write_alternates(font, "bear", {base: contours}, output)


def _renders(path, count: int, ppems: tuple[int, ...], face: int = 0) -> dict:
    """FreeType's bitmap, its placement and the advance of glyphs 0..count-1, hinted and unhinted."""
    ft_face = freetype.Face(str(path), face)
    found = {}
    for ppem in ppems:
        ft_face.set_pixel_sizes(0, ppem)
        for flags in (HINTED, UNHINTED):
            for gid in range(count):
                ft_face.load_glyph(gid, flags | freetype.FT_LOAD_RENDER)
                slot, bitmap = ft_face.glyph, ft_face.glyph.bitmap
                found[ppem, flags, gid] = (
                    slot.bitmap_left, slot.bitmap_top, slot.advance.x, bitmap.width, bitmap.rows, bytes(bitmap.buffer)
                )
    return found


def _shape_vertical(path, text: str, features=None, face: int = 0) -> list[tuple]:
    """HarfBuzz top-to-bottom: ``(name, y_advance, x_offset, y_offset)`` per glyph."""
    font = hb.Font(hb.Face(Path(path).read_bytes(), face))
    buffer = hb.Buffer()
    buffer.add_str(text)
    buffer.guess_segment_properties()
    buffer.direction = "ttb"
    hb.shape(font, buffer, features or {})
    return [
        (font.glyph_to_string(info.codepoint), pos.y_advance, pos.x_offset, pos.y_offset)
        for info, pos in zip(buffer.glyph_infos, buffer.glyph_positions)
    ]


def _glyf_records(path, face: int = -1) -> dict[str, bytes]:
    """Each glyph's glyf record as stored (without the one pad byte a writer may add for short offsets)."""
    ttfont = TTFont(path, lazy=True, fontNumber=face)
    return {name: getattr(glyph, "data", b"") for name, glyph in ttfont["glyf"].glyphs.items()}


def _stale_x_min(path) -> int:
    """How many glyphs store an xMin that differs from their points' (what fontTools would recompute)."""
    ttfont = TTFont(path)
    glyf = ttfont["glyf"]
    stale = 0
    for name in ttfont.getGlyphOrder():
        glyph = glyf[name]
        if glyph.numberOfContours:
            stored = glyph.xMin
            glyph.recalcBounds(glyf)
            stale += stored != glyph.xMin
    return stale


def _ots_warnings(path, tmp_path) -> set[str]:
    ok, message = ots_passes(path, tmp_path)
    assert ok, message
    return {line for line in message.splitlines() if line.startswith("WARNING")}


def _same_record(before: bytes, after: bytes) -> bool:
    return after == before or after == before + b"\0"


@pytest.mark.parametrize(("path", "char", "stale", "ppems"), [(DEJAVU, "B", 9, (11, 23)), (AWESOME, "\uf015", 65, (12, 17, 32))])
def test_stale_boxes_keep_every_existing_glyph_in_place(path, char, stale, ppems, tmp_path):
    source = system_font(path)
    assert _stale_x_min(source) == stale  # the fonts that moved before this fix
    font, base, report = _write(source, char, tmp_path)
    output = Path(report.output)
    count = len(font.glyph_names)
    before, after = TTFont(source), TTFont(output)
    assert {name: after["hmtx"][name] for name in font.glyph_names} == dict(before["hmtx"].metrics)
    records_in, records_out = _glyf_records(source), _glyf_records(output)
    assert all(_same_record(records_in[name], records_out[name]) for name in font.glyph_names)
    for tag in ("fpgm", "prep", "cvt ", "gasp"):
        if tag in before:
            assert after.getTableData(tag) == before.getTableData(tag)
    assert _renders(output, count, ppems) == _renders(source, count, ppems)
    assert _ots_warnings(output, tmp_path) <= _ots_warnings(source, tmp_path)
    assert shape_names(output, char, {report.feature_tag: True}) == [report.alternates[base]]
    assert shape_names(output, char) == [base]


def test_new_glyph_widens_the_font_wide_boxes(tmp_path):
    source = system_font(AWESOME)
    font = open_font(source)
    base = resolve_glyph(font, "\uf015")
    tall = [contour + [0, 1500] for contour in read_glyph(font, base).contours]
    report = write_alternates(font, "tall", {base: tall}, tmp_path / "Tall.ttf")
    out = TTFont(report.output)
    glyph = out["glyf"][report.alternates[base]]
    assert out["head"].yMax == max(TTFont(source)["head"].yMax, glyph.yMax) == glyph.yMax
    assert out["hhea"].xMaxExtent >= glyph.xMax
    assert out["maxp"].maxPoints >= glyph.getMaxpValues()[0]
    assert any("Windows clips it" in warning for warning in report.warnings)


def test_hdmx_ltsh_vdmx_kept_right(tmp_path):
    source = system_font(GENTIUM)
    font, base, report = _write(source, "B", tmp_path)
    output, alt = Path(report.output), report.alternates["B"]
    before, after = TTFont(source), TTFont(output)
    assert _ots_warnings(output, tmp_path) <= _ots_warnings(source, tmp_path)
    count = len(font.glyph_names)
    assert _renders(output, count, (13, 20)) == _renders(source, count, (13, 20))
    ft_face = freetype.Face(str(output))
    alt_gid = after.getGlyphID(alt)
    units_per_em = after["head"].unitsPerEm
    # hdmx holds the advances of full (GDI-style) hinting: FreeType's mono target, metrics computed.
    full_hinting = freetype.FT_LOAD_TARGET_MONO | freetype.FT_LOAD_COMPUTE_METRICS
    for ppem, widths in after["hdmx"].hdmx.items():
        assert all(widths[name] == before["hdmx"].hdmx[ppem][name] for name in font.glyph_names)
        ft_face.set_pixel_sizes(0, ppem)
        ft_face.load_glyph(after.getGlyphID("B"), full_hinting)
        assert widths["B"] == ft_face.glyph.advance.x // 64, ppem  # the font's own entries agree
        ft_face.load_glyph(alt_gid, full_hinting)
        assert widths[alt] == ft_face.glyph.advance.x // 64, ppem
    assert after["LTSH"].yPels[alt] == 1
    assert all(after["LTSH"].yPels[name] == before["LTSH"].yPels[name] for name in font.glyph_names)
    y_min, y_max = after["glyf"][alt].yMin, after["glyf"][alt].yMax
    for group in after["VDMX"].groups:
        for ppem, (top, bottom) in group.items():
            assert top >= math.ceil(y_max * ppem / units_per_em) and bottom <= math.floor(y_min * ppem / units_per_em)
    assert shape_names(output, "Bear", {report.feature_tag: True})[0] == alt


def test_legacy_kern_beside_gpos_is_left_for_fontbakery(tmp_path):
    source = system_font(DEJAVU)
    _, _, report = _write(source, "V", tmp_path)
    before, after = TTFont(source)["kern"], TTFont(report.output)["kern"]
    assert [table.kernTable for table in after.kernTables] == [table.kernTable for table in before.kernTables]
    # fontbakery's kern_table check: every glyph of a format 0 pair is mapped by a cmap subtable.
    mapped = {glyph for table in TTFont(report.output)["cmap"].tables for glyph in table.cmap.values()}
    assert all({left, right} <= mapped for table in after.kernTables for left, right in table.kernTable)
    assert shape(source, "VA")[0][1] != shape(source, "V")[0][1]  # V kerns: the next check can fail
    assert kerning_mismatches(source, Path(report.output), "V", {report.feature_tag: True}) == []


def test_legacy_kern_alone_is_inherited_with_a_warning(tmp_path):
    source = system_font(GENTIUM)
    _, _, report = _write(source, "V", tmp_path)
    alt = report.alternates["V"]
    kern = TTFont(report.output)["kern"].kernTables[0].kernTable
    base_pairs = {(left, right): value for (left, right), value in kern.items() if left == "V" and right != alt}
    assert base_pairs and all(kern[(alt, right)] == value for (_, right), value in base_pairs.items())
    assert [w for w in report.warnings if "legacy 'kern'" in w and "fontbakery" in w]
    assert shape(source, "VA")[0][1] != shape(source, "V")[0][1]
    mismatches = kerning_mismatches(source, Path(report.output), "V", {report.feature_tag: True})
    # Without GPOS, HarfBuzz places marks from each glyph's own ink, which the alternate changes.
    assert [text for text in mismatches if not set(text) & set(COMBINING_MARKS)] == []


def test_collection_face_with_vertical_metrics(tmp_path):
    source = system_font(ZENHEI)
    with pytest.raises(InputFontError, match=r"collection of 3 fonts \(0: WenQuanYi Zen Hei; 1: .*--face N"):
        open_font(source)
    font, base, report = _write(source, "\u4e2d", tmp_path, face=0)
    output = Path(report.output)
    assert output.read_bytes()[:4] != b"ttcf" and font.face == 0
    # OTS refuses the collection itself (misaligned FFTM): compare with the face saved alone, as stored.
    alone = tmp_path / "face0.ttf"
    TTFont(source, fontNumber=0, lazy=True, recalcBBoxes=False, recalcTimestamp=False).save(alone)
    assert _ots_warnings(output, tmp_path) <= _ots_warnings(alone, tmp_path)
    alt = report.alternates[base]
    assert _shape_vertical(output, "\u4e2d", {report.feature_tag: True})[0][0] == alt
    # Top to bottom, the alternate advances and hangs from its origin as the base does.
    assert _shape_vertical(output, "\u4e2d", {report.feature_tag: True})[0][1:] == _shape_vertical(source, "\u4e2d", face=0)[0][1:]
    out = TTFont(output)
    assert out["vmtx"][alt][0] == out["vmtx"][base][0]
    # The alternate hangs from the same vertical origin as its base: top bearing + top is equal.
    assert out["vmtx"][alt][1] + out["glyf"][alt].yMax == out["vmtx"][base][1] + out["glyf"][base].yMax
    assert _renders(output, 400, (16,)) == _renders(source, 400, (16,), face=0)


def test_graphite_tables_kept_and_named_in_a_warning(tmp_path):
    source = system_font(SCHEHERAZADE)
    font, base, report = _write(source, "B", tmp_path)
    output = Path(report.output)
    assert [w for w in report.warnings if "Graphite" in w and "Silf" in w]
    before, after = TTFont(source), TTFont(output)
    assert all(after.reader[tag] == before.reader[tag] for tag in GRAPHITE)
    assert _ots_warnings(output, tmp_path) <= _ots_warnings(source, tmp_path)
    assert shape_names(output, "B", {report.feature_tag: True}) == [report.alternates[base]]
    count = len(font.glyph_names)
    assert _renders(output, count, (18,)) == _renders(source, count, (18,))


def test_empty_table_browsers_reject_is_left_out(tmp_path):
    # Nanum Gothic ships a zero-length TSI3 (a VTT source table): OTS rejects the input for it.
    source = system_font("/usr/share/fonts/truetype/nanum/NanumGothic.ttf")
    assert not ots_passes(source, tmp_path)[0]
    font, base, report = _write(source, "B", tmp_path)
    output = Path(report.output)
    assert [w for w in report.warnings if "empty tables (TSI3)" in w]
    assert ots_passes(output, tmp_path)[0] and "TSI3" not in TTFont(output)
    assert shape_names(output, "B", {report.feature_tag: True}) == [report.alternates[base]]
    assert _glyf_records(output).items() >= _glyf_records(source).items()


def test_full_cjk_collection_face_is_refused_in_one_line(tmp_path):
    font = open_font(system_font(NOTO_CJK), 0)
    base = resolve_glyph(font, "\u4e2d")
    with pytest.raises(InputFontError, match="65535 glyphs") as caught:
        write_alternates(font, "bear", {base: read_glyph(font, base).contours}, tmp_path / "out.otf")
    assert "\n" not in str(caught.value) and list(tmp_path.iterdir()) == []


@pytest.fixture(scope="module")
def cid_font(tmp_path_factory) -> Path:
    """A CID-keyed CFF subset of Noto Sans CJK JP (the full face has no room for one more glyph)."""
    ttfont = TTFont(system_font(NOTO_CJK), fontNumber=0, lazy=True)
    options = subset.Options()
    options.layout_features, options.name_IDs, options.notdef_outline = ["*"], ["*"], True
    subsetter = subset.Subsetter(options)
    subsetter.populate(text="\u4e2d\u6587\u5b57\u3042\u3044\u30a2Bbear")
    subsetter.subset(ttfont)
    path = tmp_path_factory.mktemp("cid") / "NotoSansCJKjpSubset-Regular.otf"
    ttfont.save(path)
    return path


def test_cid_keyed_cff_gets_the_alternate_in_its_base_font_dict(cid_font, tmp_path):
    font, base, report = _write(cid_font, "\u4e2d", tmp_path)
    output, alt = Path(report.output), report.alternates[base]
    assert alt.startswith("cid") and alt[3:].isdigit()
    top = TTFont(output)["CFF "].cff.topDictIndex[0]
    assert hasattr(top, "ROS")
    order = TTFont(output).getGlyphOrder()
    assert top.FDSelect[order.index(alt)] == top.FDSelect[order.index(base)]
    assert _ots_warnings(output, tmp_path) <= _ots_warnings(cid_font, tmp_path)
    assert shape(output, "\u4e2d", {report.feature_tag: True})[0][0] == f"gid{order.index(alt)}"
    assert shape(output, "\u4e2d", {"salt": 1})[0][0] == f"gid{order.index(alt)}"
    count = len(font.glyph_names)
    renders = _renders(output, count + 1, (24,))
    assert _renders(output, count, (24,)) == _renders(cid_font, count, (24,))
    alt_bitmap = renders[24, HINTED, order.index(alt)]
    assert alt_bitmap[3] > 5 and sum(alt_bitmap[5]) > 0 and alt_bitmap != renders[24, HINTED, order.index(base)]


def _outline_svg(path: Path, face: int | None, char: str, svg: Path) -> Path:
    font = open_font(path, face)
    outline = read_glyph(font, resolve_glyph(font, char))
    contours = warped(outline.contours, font.metrics.units_per_em, amplitude=0.04)
    metrics = font.metrics
    svg.write_text(glyph_svg(contours, ascender=metrics.ascender, descender=metrics.descender, advance=outline.advance, name="x"))
    return svg


def test_cli_add_and_inspect_choose_a_collection_face(tmp_path):
    source = system_font(ZENHEI)
    svg = _outline_svg(source, 1, "\u4e2d", tmp_path / "zhong.svg")
    runner = CliRunner()
    refused = runner.invoke(cli, ["add", str(source), "--glyph", "\u4e2d", "--concept", "bear", "--outline", str(svg),
                                  "-o", str(tmp_path / "x.ttf")])
    assert refused.exit_code == 3 and refused.stdout == ""
    assert len(refused.stderr.splitlines()) == 1 and refused.stderr.startswith("error: ") and "--face N" in refused.stderr
    added = runner.invoke(cli, ["add", str(source), "--face", "1", "--glyph", "\u4e2d", "--concept", "bear",
                                "--outline", str(svg), "-o", str(tmp_path / "ZenHeiMonoBear.ttf")])
    assert added.exit_code == 0, added.output
    assert added.stdout.splitlines()[0] == f"wrote {tmp_path / 'ZenHeiMonoBear.ttf'}"
    assert ots_passes(tmp_path / "ZenHeiMonoBear.ttf", tmp_path)[0]
    inspected = runner.invoke(cli, ["inspect", str(source), "--face", "1"])
    assert inspected.exit_code == 0 and "family:      WenQuanYi Zen Hei Mono" in inspected.stdout


def test_cli_add_graphite_font_prints_one_warning(tmp_path):
    source = system_font(SCHEHERAZADE)
    svg = _outline_svg(source, None, "B", tmp_path / "B.svg")
    result = CliRunner().invoke(cli, ["add", str(source), "--glyph", "B", "--concept", "bear", "--outline", str(svg),
                                      "-o", str(tmp_path / "SchBear.ttf")])
    assert result.exit_code == 0, result.output
    warnings = [line for line in result.stderr.splitlines() if line.startswith("warning: ")]
    assert len([line for line in warnings if "Graphite" in line]) == 1
    assert "Traceback" not in result.output
    assert TTFont(tmp_path / "SchBear.ttf").reader["Silf"] == TTFont(source).reader["Silf"]

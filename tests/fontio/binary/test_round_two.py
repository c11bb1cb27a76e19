"""Real fonts, round two (issue 22): what 91 more fonts found, each class on a real font.

Heebo (``tests/data/heebo``, a subset of PyPI ``fontpkg_heebo`` 3.100, OFL) has stylistic sets of its own
named "ss06" and "ss07". The shaping checks compare the whole cmap before and after, by default and with
each feature of the font on (:func:`shaping_changes`): what wai-font adds must not change untouched text.
"""

from __future__ import annotations

import itertools
import unicodedata
from pathlib import Path

import pytest
import uharfbuzz as hb
from fontTools.ttLib import TTFont
from fontTools.unicodedata import script as unicode_script

from tests.conftest import system_font
from tests.fontio.helpers import ots_passes, warped
from wai_font.fontio import inspect_font, open_font, read_glyph, write_alternates

DATA = Path(__file__).resolve().parents[2] / "data"
HEEBO = DATA / "heebo" / "HeeboSubset-wght.ttf"
RAMABHADRA = DATA / "ramabhadra" / "RamabhadraSubset-Regular.ttf"
NOTO_JP = DATA / "noto-sans-jp" / "noto-sans-jp-100-400-normal.woff2"


def _hb_font(path: Path) -> hb.Font:
    return hb.Font(hb.Face(Path(path).read_bytes()))


def _shaped(font: hb.Font, text: str, features: dict[str, bool], direction: str | None = None,
            names: bool = True) -> list[tuple]:
    """``(glyph name, or id where not ``names``, cluster, advances, offsets)`` of each glyph HarfBuzz gives."""
    buffer = hb.Buffer()
    buffer.add_str(text)
    buffer.guess_segment_properties()
    if direction is not None:
        buffer.direction = direction
    hb.shape(font, buffer, features)
    return [(font.glyph_to_string(info.codepoint) if names else info.codepoint, info.cluster, pos.x_advance, pos.y_advance, pos.x_offset, pos.y_offset)
            for info, pos in zip(buffer.glyph_infos, buffer.glyph_positions)]


def font_features(path: Path) -> list[str]:
    """Every GSUB and GPOS feature tag of the font."""
    ttfont = TTFont(path, lazy=True)
    tags: set[str] = set()
    for tag in ("GSUB", "GPOS"):
        if tag in ttfont and ttfont[tag].table.FeatureList is not None:
            tags.update(record.FeatureTag for record in ttfont[tag].table.FeatureList.FeatureRecord)
    return sorted(tags)


def cmap_texts(path: Path) -> list[str]:
    """Texts that cover the whole cmap: each character alone, runs of eight in code point order and within
    each script, and each letter followed by each combining mark (where dotted circles and attachment show)."""
    codes = sorted(TTFont(path, lazy=True).getBestCmap())
    chars = [chr(code) for code in codes]
    texts = chars + ["".join(chars[start:start + 8]) for start in range(0, len(chars), 8)]
    scripts: dict[str, list[str]] = {}
    for char in chars:
        scripts.setdefault(unicode_script(char), []).append(char)
    for script, members in scripts.items():
        if script not in ("Zyyy", "Zinh", "Zzzz"):
            texts += ["".join(members[start:start + 8]) for start in range(0, len(members), 8)]
    marks = [char for char in chars if unicodedata.category(char) in ("Mn", "Mc", "Me")]
    letters = [char for char in chars if unicodedata.category(char).startswith(("L", "N", "S"))]
    return texts + [letter + mark for letter in letters for mark in marks]


def shaping_changes(before: Path, after: Path, texts: list[str] | None = None, limit: int = 5) -> list[str]:
    """Texts the output shapes differently from the input: by default, and with each of the input's features on.

    ``texts`` defaults to :func:`cmap_texts` of the input.
    """
    texts = cmap_texts(before) if texts is None else texts
    old, new = _hb_font(before), _hb_font(after)
    changed: list[str] = []
    for features in [{}] + [{tag: True} for tag in font_features(before)]:
        for text in texts:
            # By glyph id: a font without glyph names (post format 3) gets them written.
            if _shaped(old, text, features, names=False) != _shaped(new, text, features, names=False):
                changed.append(f"{text!r} {features}")
                if len(changed) >= limit:
                    return changed
    return changed


def _add(path: Path, out: Path, base: str, concept: str = "bear"):
    font = open_font(path)
    contours = warped(read_glyph(font, base).contours, font.metrics.units_per_em)
    return write_alternates(font, concept, {base: contours}, out)


# 1. A font is wai-font's only by wai-font's marker record.


def test_designer_sets_named_like_their_tags_are_not_wai_alternates():
    # Heebo's ss06 maps C -> C.ss06 and is named "ss06": exactly what a run for the concept "ss06" would
    # write, but without a marker it is the designer's.
    info = inspect_font(open_font(HEEBO))
    assert info.alternates == () and info.concepts == ()
    assert {"ss06", "ss07"} <= set(info.features)


def test_first_run_on_heebo_renames_the_family(tmp_path):
    report = _add(HEEBO, tmp_path / "HeeboBear.ttf", "B")
    out = TTFont(report.output)
    assert out["name"].getDebugName(1) == "Heebo Bear"
    assert out["name"].getDebugName(6) != TTFont(HEEBO)["name"].getDebugName(6)
    info = inspect_font(open_font(report.output))
    assert [(a.base, a.name, a.feature_tag, a.salt_index) for a in info.alternates] == [("B", "B.bear", "ss01", 1)]
    assert ots_passes(report.output, tmp_path)[0]
    assert shaping_changes(HEEBO, Path(report.output)) == []


# 2. No DFLT that did not exist: default shaping of untouched text is unchanged.


def _script_tags(path: Path) -> list[str]:
    return [record.ScriptTag for record in TTFont(path)["GSUB"].table.ScriptList.ScriptRecord]


def test_latin_base_in_a_font_listing_only_telugu_keeps_devanagari_shaping(tmp_path):
    # Ramabhadra lists only "telu". A DFLT (or a bare latn) would send its Devanagari to the default
    # shaper: "om" + udatta would lose the dotted circle HarfBuzz's Indic shaper gives it.
    report = _add(RAMABHADRA, tmp_path / "RamabhadraBear.ttf", "A")
    assert "DFLT" not in _script_tags(report.output)
    assert _script_tags(report.output) == ["deva", "latn", "telu"]
    dotted = TTFont(RAMABHADRA).getBestCmap()[0x25CC]
    assert [glyph[0] for glyph in _shaped(_hb_font(RAMABHADRA), "\u0950\u0952", {})][1] == dotted
    assert [glyph[0] for glyph in _shaped(_hb_font(Path(report.output)), "\u0950\u0952", {})][1] == dotted
    assert shaping_changes(RAMABHADRA, Path(report.output)) == []
    out = _hb_font(Path(report.output))
    assert [glyph[0] for glyph in _shaped(out, "A", {"ss01": True})] == ["A.bear"]
    assert [glyph[0] for glyph in _shaped(out, "A", {"salt": report.salt_index["A"]})] == ["A.bear"]
    assert ots_passes(report.output, tmp_path)[0]


def test_telugu_base_is_reached_through_its_own_script(tmp_path):
    base = TTFont(RAMABHADRA).getBestCmap()[0x0C15]
    report = _add(RAMABHADRA, tmp_path / "RamabhadraBear.ttf", base)
    assert _script_tags(report.output) == ["telu"]
    assert shaping_changes(RAMABHADRA, Path(report.output)) == []
    out = _hb_font(Path(report.output))
    assert [glyph[0] for glyph in _shaped(out, "\u0c15", {"ss01": True})] == [f"{base}.bear"]
    assert report.salt_index == {base: 1}


# 3. Reached without a language tag, under every language system of the base's script.


def test_script_with_only_a_japanese_language_system_reaches_the_alternate_without_a_language(tmp_path):
    # Each script of this @fontsource/noto-sans-jp 5.3.1 subset has only a "JAN " language system.
    base = TTFont(NOTO_JP).getBestCmap()[ord("熊")]
    report = _add(NOTO_JP, tmp_path / "NotoSansJPBear.woff2", base)
    assert report.feature_tag == "ss01" and report.salt_index == {base: 1}
    out = tmp_path / "NotoSansJPBear.ttf"
    ttfont = TTFont(report.output)
    ttfont.flavor = None
    ttfont.save(out)
    font = _hb_font(out)
    for language in (None, "ja", "zh", "ko"):
        for features in ({"ss01": True}, {"salt": 1}):
            buffer = hb.Buffer()
            buffer.add_str("熊")
            buffer.guess_segment_properties()
            if language is not None:
                buffer.language = language
            hb.shape(font, buffer, features)
            assert [font.glyph_to_string(info.codepoint) for info in buffer.glyph_infos] == [f"{base}.bear"], (language, features)
    source = tmp_path / "NotoSansJP.ttf"
    original = TTFont(NOTO_JP)
    original.flavor = None
    original.save(source)
    assert shaping_changes(source, out) == []
    assert ots_passes(report.output, tmp_path)[0]


# 4. Contextual and chained rules naming the base name the alternate.

NOTO_TAMIL = "/usr/share/fonts/truetype/noto/NotoSansTamil-Regular.ttf"
NOTO_ARABIC = "/usr/share/fonts/truetype/noto/NotoSansArabic-Regular.ttf"


def _positions_follow_base(before: Path, after: Path, base: str, alt: str, texts: list[str],
                           old_features: dict, new_features: dict) -> tuple[int, list[str]]:
    """``(texts showing the base, texts where the alternate is placed otherwise)``: with ``new_features`` the
    output must give the alternate where the input gives the base, every glyph placed the same."""
    old, new = _hb_font(before), _hb_font(after)
    shown, differ = 0, []
    for text in texts:
        was = _shaped(old, text, old_features)
        if not any(glyph[0] == base for glyph in was):
            continue
        shown += 1
        expected = [(alt if glyph[0] == base else glyph[0], *glyph[1:]) for glyph in was]
        if _shaped(new, text, new_features) != expected:
            differ.append(text)
    return shown, differ


def _partners(path: Path, script: str) -> list[str]:
    return [chr(code) for code in sorted(TTFont(path, lazy=True).getBestCmap())
            if unicode_script(chr(code)) in (script, "Zinh")]


def test_chained_class_positioning_after_a_tamil_alternate(tmp_path):
    # Noto Sans Tamil's GPOS lookup 8 (class format) takes the anusvara's advance after katamil:
    # after katamil.bear it took 352 units instead of 0.
    path = system_font(NOTO_TAMIL)
    report = _add(path, tmp_path / "NotoSansTamilBear.ttf", "katamil")
    partners = _partners(path, "Taml")
    texts = [a + b for a in "\u0b95" for b in partners] + [b + "\u0b95" + c for b in partners for c in partners]
    shown, differ = _positions_follow_base(path, Path(report.output), "katamil", "katamil.bear", texts, {}, {"ss01": True})
    assert shown > 1000 and differ == []
    assert shaping_changes(path, Path(report.output), texts=texts[:400]) == []


def test_chained_coverage_positioning_after_an_arabic_alternate(tmp_path):
    # Noto Sans Arabic's chained lookups (coverage format) move a letter after reh: after the alternate
    # reh 149 of 3,489 texts were placed otherwise.
    path = system_font(NOTO_ARABIC)
    report = _add(path, tmp_path / "NotoSansArabicBear.ttf", "uni0631")
    partners = _partners(path, "Arab")
    texts = ["\u0631" + b for b in partners] + [b + "\u0631" + c for b in partners[:60] for c in partners[:60]]
    shown, differ = _positions_follow_base(path, Path(report.output), "uni0631", "uni0631.bear", texts, {}, {"ss01": True})
    assert shown > 1000 and differ == []
    assert ots_passes(report.output, tmp_path)[0]


CONTEXT_FEA = """
feature salt { sub B from [D]; } salt;
lookup RAISE { pos A <0 120 0 0>; pos C <0 90 0 0>; } RAISE;
lookup CTX useExtension { pos B A' lookup RAISE; pos A B C' lookup RAISE; } CTX;
feature kern { lookup CTX; } kern;
lookup SWAP { sub A by E; } SWAP;
lookup CSUB useExtension { sub B A' lookup SWAP; } CSUB;
feature calt { lookup CSUB; } calt;
"""


def test_glyph_format_rules_through_extensions(quicksand, tmp_path):
    # Quicksand's outlines with layout of chained rules in extension lookups: GPOS in glyph format (B as
    # backtrack and as input), GSUB in coverage format after a designer's salt that now lists B.bear.
    from fontTools.feaLib.builder import addOpenTypeFeaturesFromString

    source = TTFont(quicksand)
    addOpenTypeFeaturesFromString(source, CONTEXT_FEA)
    source.save(tmp_path / "Context-Regular.ttf")
    source = TTFont(tmp_path / "Context-Regular.ttf")
    formats = {(tag, lookup.LookupType, sub.ExtensionLookupType, sub.ExtSubTable.Format)
               for tag in ("GPOS", "GSUB") for lookup in source[tag].table.LookupList.Lookup
               for sub in lookup.SubTable if lookup.LookupType in (7, 9) and hasattr(sub, "ExtSubTable")}
    assert formats == {("GPOS", 9, 8, 1), ("GSUB", 7, 6, 3)}
    report = _add(tmp_path / "Context-Regular.ttf", tmp_path / "ContextBear.ttf", "B")
    assert report.salt_index == {"B": 2}
    texts = ["".join(letters) for size in (2, 3) for letters in itertools.product("ABC", repeat=size)]
    for features in ({"ss01": True}, {"salt": 2}):
        shown, differ = _positions_follow_base(tmp_path / "Context-Regular.ttf", Path(report.output), "B", "B.bear",
                                               texts, {}, features)
        assert shown == 24 and differ == [], features
    assert [g[0] for g in _shaped(_hb_font(Path(report.output)), "BA", {"salt": 2})] == ["B.bear", "E"]
    assert ots_passes(report.output, tmp_path)[0]


# 5. Vertical text: the alternate is placed like its base.

DROID_FALLBACK = "/usr/share/fonts/truetype/droid/DroidSansFallbackFull.ttf"


def test_vertical_origin_of_a_composite_base_without_vorg(tmp_path):
    # Droid Sans Fallback has vmtx and no VORG; its 熊 is a composite whose component carries
    # USE_MY_METRICS, so HarfBuzz takes its vertical origin from the component: 130, not the 221 its
    # own box and top bearing give. The alternate was placed 91 of 256 units lower.
    path = system_font(DROID_FALLBACK)
    source = TTFont(path)
    base = source.getBestCmap()[ord("熊")]
    assert "VORG" not in source and source["glyf"][base].isComposite()
    report = _add(path, tmp_path / "DroidBear.ttf", base)
    old, new = _hb_font(path), _hb_font(Path(report.output))
    (was,) = _shaped(old, "熊", {}, direction="ttb")
    (now,) = _shaped(new, "熊", {"ss01": True}, direction="ttb")
    assert now[0] == f"{base}.bear" and now[1:] == was[1:]
    for text in ("熊一中", "日本語の熊"):  # post format 3 became 2: compare glyph ids
        assert (_shaped(old, text, {}, direction="ttb", names=False)
                == _shaped(new, text, {}, direction="ttb", names=False))
    assert ots_passes(report.output, tmp_path)[0]


# 6. The right reason: what fontTools cannot parse but no writer reads is not "truncated".

ACCANTHIS = "/usr/share/fonts/truetype/adf/AccanthisADFStd-Regular.otf"
AWAMI = "/usr/share/fonts/truetype/awami/AwamiNastaliq-Regular.ttf"


def test_cff_font_with_a_dsig_fonttools_refuses_is_written(tmp_path):
    # Accanthis ADF Std's DSIG has a version fontTools asserts on; the writer drops DSIG anyway.
    path = system_font(ACCANTHIS)
    assert inspect_font(open_font(path)).format == "otf"
    report = _add(path, tmp_path / "AccanthisBear.otf", "B")
    assert "DSIG" not in TTFont(report.output)
    assert [g[0] for g in _shaped(_hb_font(Path(report.output)), "B", {report.feature_tag: True})] == ["B.bear"]
    assert shaping_changes(path, Path(report.output)) == []
    assert ots_passes(report.output, tmp_path)[0]


def test_graphite_only_font_opens_and_is_refused_for_its_reason(tmp_path):
    # Awami Nastaliq: Graphite tables fontTools cannot unpack (compressed Silf), and no GSUB.
    from wai_font.errors import InputFontError

    path = system_font(AWAMI)
    font = open_font(path)
    info = inspect_font(font)
    assert info.family == "Awami Nastaliq" and info.alternates == ()
    base = font.character_map()[0x0628]
    contours = warped(read_glyph(font, base).contours, font.metrics.units_per_em)
    with pytest.raises(InputFontError, match=r"laid out by Graphite alone \(Silf, no GSUB\)") as refused:
        write_alternates(font, "bear", {base: contours}, tmp_path / "AwamiBear.ttf")
    assert "\n" not in str(refused.value) and not (tmp_path / "AwamiBear.ttf").exists()


def test_text_with_the_fonts_own_salt_and_aalt_on_is_unchanged(tmp_path):
    # DejaVu Serif's salt and aalt leave B alone: with either on, B must stay B (Baloo 2, IBM Plex Sans
    # Arabic and Inconsolata gave the alternate at salt 1); ours is the second value.
    path = system_font("/usr/share/fonts/truetype/dejavu/DejaVuSerif.ttf")
    report = _add(path, tmp_path / "DejaVuSerifBear.ttf", "B")
    assert report.salt_index == {"B": 2}
    out = _hb_font(Path(report.output))
    for feature in ("salt", "aalt"):
        assert [g[0] for g in _shaped(out, "B", {feature: 1})] == ["B"]
        assert [g[0] for g in _shaped(out, "B", {feature: 2})] == ["B.bear"]
    assert shaping_changes(path, Path(report.output), texts=cmap_texts(path)[:800]) == []


def test_a_designer_salt_of_ligatures_counts_as_the_fonts_own(tmp_path):
    # Found by the Debian corpus: EB Garamond 12 Italic's salt is one ligature substitution that leaves A
    # alone; A with salt on (and A + combining overline) gave A.bear until such a salt counted as the font's.
    path = system_font("/usr/share/fonts/opentype/ebgaramond/EBGaramond12-Italic.otf")
    report = _add(path, tmp_path / "EBGaramondBear.otf", "A")
    assert report.salt_index == {"A": 2}
    out = _hb_font(Path(report.output))
    assert [g[0] for g in _shaped(out, "A\u0305", {"salt": 1})] == [g[0] for g in _shaped(_hb_font(path), "A\u0305",
                                                                                            {"salt": 1})]
    assert [g[0] for g in _shaped(out, "A", {"salt": 2})] == ["A.bear"]
    assert shaping_changes(path, Path(report.output), texts=["A\u0305", "A\u0301B", "fi", "Th"]) == []


def test_alternate_reached_only_in_some_languages_is_named_with_them(quicksand, tmp_path):
    # Quicksand's outlines with a calt that, in the default language only, turns B into D before any
    # stylistic set: without a language tag nothing reaches B.bear, with Turkish it is there.
    from fontTools.feaLib.builder import addOpenTypeFeaturesFromString

    source = TTFont(quicksand)
    addOpenTypeFeaturesFromString(source, """
languagesystem DFLT dflt;
languagesystem latn dflt;
languagesystem latn TRK;
feature calt { script latn; language dflt; sub B by D; language TRK exclude_dflt; sub E by F; } calt;
""")
    source.save(tmp_path / "Languages-Regular.ttf")
    report = _add(tmp_path / "Languages-Regular.ttf", tmp_path / "LanguagesBear.ttf", "B")
    assert report.salt_index == {}
    assert any("only in text tagged with the language 'TRK '" in warning and "ss01" in warning
               for warning in report.warnings), report.warnings
    buffer = hb.Buffer()
    buffer.add_str("B")
    buffer.guess_segment_properties()
    buffer.language = "tr"
    font = _hb_font(Path(report.output))
    hb.shape(font, buffer, {"ss01": True})
    assert [font.glyph_to_string(info.codepoint) for info in buffer.glyph_infos] == ["B.bear"]

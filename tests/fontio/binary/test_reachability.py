"""Alternates a shaper really reaches, on real fonts: HarfBuzz decides the salt index and the warnings.

Roboto's salt is made of single substitutions (``g`` and ``K``); Noto Sans Arabic's letters take
positional forms (and its heh never shows as itself); Scheherazade's ``ccmp`` decomposes alef with
madda; STIX Math and DejaVu Math TeX Gyre (whose GSUB has only the ``math`` script) are MATH fonts; the AAT case is Quicksand with its GSUB replaced by
a real ``morx`` table that HarfBuzz applies.
"""

from __future__ import annotations

import io
import subprocess
import sys
from pathlib import Path

import pytest
import uharfbuzz as hb
from fontTools.ttLib import TTFont

from tests.conftest import system_font
from tests.fontio.helpers import ots_passes, warped
from wai_font.fontio import inspect_font, open_font, read_glyph, write_alternates
from wai_font.fontio.binary.features import add_alternate_features, features_with_tag, lookup_subtables

ROBOTO = "/usr/share/fonts/truetype/roboto/unhinted/RobotoTTF/Roboto-Regular.ttf"
NOTO_ARABIC = "/usr/share/fonts/truetype/noto/NotoSansArabic-Regular.ttf"
SCHEHERAZADE = "/usr/share/fonts/truetype/scheherazade/Scheherazade-Regular.ttf"
NOTO_MATH = "/usr/share/fonts/truetype/noto/NotoSansMath-Regular.ttf"
DEJAVU_MATH = "/usr/share/fonts/truetype/dejavu/DejaVuMathTeXGyre.ttf"
STIX_MATH = "/usr/share/fonts/opentype/stix-word/STIXMath-Regular.otf"

MORX_TTX = """<?xml version="1.0" encoding="UTF-8"?>
<ttFont><morx><Version value="2"/><Reserved value="0"/>
  <MorphChain index="0"><DefaultFlags value="0x00000001"/>
    <MorphFeature index="0"><FeatureType value="1"/><FeatureSetting value="0"/>
      <EnableFlags value="0x00000001"/><DisableFlags value="0xFFFFFFFF"/></MorphFeature>
    <MorphSubtable index="0"><CoverageFlags value="0"/><Reserved value="0"/><SubFeatureFlags value="0x00000001"/>
      <NoncontextualMorph><Substitution><Lookup glyph="a" value="b"/></Substitution></NoncontextualMorph>
    </MorphSubtable></MorphChain></morx></ttFont>
"""
"""An AAT substitution a -> b, in fontTools' XML form."""


def _gids(data: bytes, text: str, features: dict) -> list[int]:
    font = hb.Font(hb.Face(data))
    buffer = hb.Buffer()
    buffer.add_str(text)
    buffer.guess_segment_properties()
    hb.shape(font, buffer, features)
    return [info.codepoint for info in buffer.glyph_infos]


def _with_copies(path: Path, bases: list[str]) -> tuple[TTFont, dict[str, str]]:
    """The font with ``base.bear`` glyphs appended (copies of the bases), as the writer leaves it for features."""
    ttfont = TTFont(path)
    ttfont.ensureDecompiled()
    names = {base: f"{base}.bear" for base in bases}
    ttfont.setGlyphOrder(ttfont.getGlyphOrder() + list(names.values()))
    if "glyf" in ttfont:  # enough to save a TrueType font and shape it
        for base, name in names.items():
            ttfont["glyf"].glyphs[name] = ttfont["glyf"][base]
            ttfont["hmtx"][name] = ttfont["hmtx"][base]
    return ttfont, names


def test_designer_single_substitution_salt_keeps_its_glyphs_and_ours_comes_next(tmp_path):
    path = system_font(ROBOTO)
    original = TTFont(path)
    gsub = original["GSUB"].table
    designer = {}
    for record in features_with_tag(gsub, "salt"):
        for index in record.Feature.LookupListIndex:
            for lookup_type, subtable in lookup_subtables(gsub.LookupList.Lookup[index]):
                assert lookup_type == 1  # the case at hand: a salt of single substitutions
                designer.update(subtable.mapping)
    assert {"g", "K"} <= set(designer)

    font = open_font(path)
    report = write_alternates(
        font, "bear", {"g": warped(read_glyph(font, "g").contours, 2048)}, tmp_path / "RobotoBear-Regular.ttf"
    )
    assert report.feature_tag == "ss08" and report.salt_index == {"g": 2}
    before, after = path.read_bytes(), Path(report.output).read_bytes()
    order = TTFont(report.output).getGlyphOrder()
    characters = {name: chr(code) for code, name in original.getBestCmap().items() if name in designer}
    assert set(characters) == set(designer)
    for name, char in characters.items():  # the designer's salt does exactly what it did
        for value in (0, 1):
            assert _gids(after, char, {"salt": value}) == _gids(before, char, {"salt": value}), (name, value)
        assert order[_gids(after, char, {"salt": 1})[0]] == designer[name]
    assert [order[gid] for gid in _gids(after, "g", {"salt": 2})] == ["g.bear"]
    assert [order[gid] for gid in _gids(after, "g", {"ss08": True})] == ["g.bear"]
    assert _gids(after, "gK", {}) == _gids(before, "gK", {})
    (found,) = inspect_font(open_font(report.output)).alternates
    assert (found.name, found.feature_tag, found.salt_index) == ("g.bear", "ss08", 2)
    assert ots_passes(Path(report.output), tmp_path)[0]


def test_arabic_letter_warns_with_its_joined_forms():
    ttfont, names = _with_copies(system_font(NOTO_ARABIC), ["uni0628"])
    merge = add_alternate_features(ttfont, names, "bear")
    (warning,) = merge.warnings
    assert warning.startswith("uni0628 is shown in Noto Sans Arabic Regular only where its letter stands alone")
    assert warning.endswith("(--glyphs uni0628,uniFE90,uniFE91,uniFE92).")  # fina, init, medi
    assert merge.salt_index == {"uni0628": 1}  # isolated beh still takes it


def test_letter_always_replaced_is_named_with_its_forms(tmp_path):
    ttfont, names = _with_copies(system_font(NOTO_ARABIC), ["uni0647"])
    merge = add_alternate_features(ttfont, names, "bear")
    (warning,) = merge.warnings
    assert warning.startswith("uni0647 is never shown in Noto Sans Arabic Regular")
    assert warning.endswith("(--glyphs uniFEE9,uniFEEA,uniFEEB,uniFEEC).")  # isol, fina, init, medi
    assert merge.salt_index == {}  # no value of salt reaches it, so none is reported

    # ccmp decomposes alef with madda above into alef and the mark: the alef is the form to draw.
    ttfont, names = _with_copies(system_font(SCHEHERAZADE), ["uni0622"])
    (warning,) = add_alternate_features(ttfont, names, "bear").warnings
    assert "uni0622 is never shown" in warning and "(--glyphs uni0627," in warning
    assert warning.index("uni0627") < warning.index("uni0653.small")  # marks come last


def test_math_and_aat_fonts_warn(tmp_path):
    font = open_font(system_font(STIX_MATH))
    report = write_alternates(font, "bear", {"A": warped(read_glyph(font, "A").contours, 1000)}, tmp_path / "STIXBear.otf")
    assert [w for w in report.warnings if "MATH" in w] == [
        "STIXMath-Regular is a math font (MATH table): math layout (MathML, LaTeX, equation editors) picks glyphs "
        "from MATH and never applies ssNN or salt, so the alternates show only in ordinary text."
    ]
    assert report.salt_index == {"A": 1}
    # DejaVu Math TeX Gyre's GSUB has only the "math" script, which no text selects: a DFLT script makes
    # the alternate reachable in text, and default shaping stays the same.
    path = system_font(DEJAVU_MATH)
    ttfont, names = _with_copies(path, ["A"])
    merge = add_alternate_features(ttfont, names, "bear")
    assert [w.split(":")[0] for w in merge.warnings] == ["DejaVuMathTeXGyre-Regular is a math font (MATH table)"]
    assert merge.salt_index == {"A": 1}
    out = io.BytesIO()
    ttfont.save(out)
    for text in ("Ax+1", "\u2211\U0001d44e"):
        assert _gids(out.getvalue(), text, {}) == _gids(path.read_bytes(), text, {})
    assert _gids(out.getvalue(), "A", {"ss01": True}) == [ttfont.getGlyphID("A.bear")]
    # Debian's Noto Sans Math has no MATH table: text shaping is all there is, and it reaches the alternate.
    ttfont, names = _with_copies(system_font(NOTO_MATH), ["A"])
    assert add_alternate_features(ttfont, names, "bear").warnings == ()

    source = TTFont(Path(__file__).resolve().parents[3] / "sample_fonts" / "Quicksand-Regular.ttf")
    del source["GSUB"]
    (tmp_path / "morx.ttx").write_text(MORX_TTX)
    source.importXML(tmp_path / "morx.ttx")
    buffer = io.BytesIO()
    source.save(buffer)
    aat = TTFont(io.BytesIO(buffer.getvalue()))
    b = aat.getGlyphID("b")
    assert _gids(buffer.getvalue(), "a", {}) == [b]  # HarfBuzz lays the font out with its morx
    aat.setGlyphOrder(aat.getGlyphOrder() + ["B.bear"])
    merge = add_alternate_features(aat, {"B": "B.bear"}, "bear")
    (warning,) = merge.warnings
    assert "is laid out with AAT (morx)" in warning and "no shaper reaches" in warning
    assert merge.salt_index == {}
    out = io.BytesIO()
    aat.save(out)
    # What the warning says: HarfBuzz still applies the morx, and no feature brings B.bear.
    assert _gids(out.getvalue(), "a", {}) == [b]
    bear = aat.getGlyphID("B.bear")
    assert all(bear not in _gids(out.getvalue(), "B", features) for features in ({"ss01": True}, {"salt": 1}))


def test_plain_latin_base_has_no_warning(quicksand):
    ttfont, names = _with_copies(quicksand, ["B", "a"])
    merge = add_alternate_features(ttfont, names, "bear")
    assert merge.warnings == () and merge.salt_index == {"B": 1, "a": 1}


@pytest.mark.slow
def test_corpus_script_on_three_fonts():
    fonts = [system_font(path) for path in (ROBOTO, NOTO_ARABIC, "/usr/share/fonts/opentype/cantarell/Cantarell-Regular.otf")]
    script = Path(__file__).resolve().parents[3] / "benchmarks" / "corpus.py"
    done = subprocess.run(
        [sys.executable, str(script), "--fonts", *map(str, fonts)], capture_output=True, text=True, timeout=600, check=False
    )
    lines = done.stdout.splitlines()
    assert lines == [f"pass  {font}" for font in fonts] + ["3 fonts: 3 pass, 0 refused, 0 FAIL"], done.stdout + done.stderr
    assert done.returncode == 0

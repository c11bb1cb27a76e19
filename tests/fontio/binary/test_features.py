"""Merging ssNN and salt into an existing GSUB."""

from __future__ import annotations

import pytest
from fontTools.ttLib import TTFont

from wai_font.fontio.binary.features import (
    add_alternate_features,
    alternate_list,
    ensure_gsub,
    features_with_tag,
    free_stylistic_sets,
)


def _with_glyph(path, name="B.bear"):
    ttfont = TTFont(path)
    ttfont.ensureDecompiled()
    ttfont.setGlyphOrder(ttfont.getGlyphOrder() + [name])
    return ttfont


def _langsys(gsub):
    for record in gsub.ScriptList.ScriptRecord:
        yield record.ScriptTag, "dflt", record.Script.DefaultLangSys
        for lang in record.Script.LangSysRecord:
            yield record.ScriptTag, lang.LangSysTag, lang.LangSys


def test_free_stylistic_sets(quicksand, cantarell, inter_vf):
    assert free_stylistic_sets(TTFont(quicksand))[0] == "ss01"
    assert free_stylistic_sets(TTFont(cantarell))[0] == "ss02"
    assert free_stylistic_sets(TTFont(inter_vf))[:2] == ("ss05", "ss06")
    assert len(free_stylistic_sets(TTFont(inter_vf))) == 16


def test_stylistic_set_in_every_langsys_with_name(quicksand):
    ttfont = _with_glyph(quicksand)
    before = sorted(r.FeatureTag for r in TTFont(quicksand)["GSUB"].table.FeatureList.FeatureRecord)
    merge = add_alternate_features(ttfont, {"B": "B.bear"}, "bear")
    gsub = ttfont["GSUB"].table
    records = gsub.FeatureList.FeatureRecord
    tags = [r.FeatureTag for r in records]
    assert merge.feature_tag == "ss01" and merge.salt_index == {"B": 1}
    assert tags == sorted(tags)
    assert sorted(t for t in tags if t not in ("ss01", "salt")) == before
    for script, lang, langsys in _langsys(gsub):
        present = {records[i].FeatureTag for i in langsys.FeatureIndex}
        assert {"ss01", "salt"} <= present, (script, lang)
    (ss01,) = features_with_tag(gsub, "ss01")
    assert ttfont["name"].getDebugName(ss01.Feature.FeatureParams.UINameID) == "bear"
    assert ss01.Feature.FeatureParams.UINameID >= 256
    (salt,) = features_with_tag(gsub, "salt")
    assert alternate_list(gsub, salt, "B") == ["B.bear"]


def test_existing_salt_lists_and_aalt_are_extended(quicksand, cantarell):
    # A re-run finds wai-font's own salt list for B and extends it instead of adding a second lookup.
    ttfont = _with_glyph(quicksand)
    add_alternate_features(ttfont, {"B": "B.bear"}, "bear")
    ttfont.setGlyphOrder(ttfont.getGlyphOrder() + ["B.cat"])
    lookups_before = len(ttfont["GSUB"].table.LookupList.Lookup)
    merge = add_alternate_features(ttfont, {"B": "B.cat"}, "cat")
    gsub = ttfont["GSUB"].table
    (salt,) = features_with_tag(gsub, "salt")
    assert alternate_list(gsub, salt, "B") == ["B.bear", "B.cat"]
    assert merge.salt_index == {"B": 2} and merge.feature_tag == "ss02"
    assert len(gsub.LookupList.Lookup) == lookups_before + 1  # only the ss02 lookup is new

    # Cantarell's aalt already lists alternates of "one": the new one joins that list.
    ttfont = _with_glyph(cantarell, "one.bear")
    gsub = ttfont["GSUB"].table
    (aalt,) = features_with_tag(gsub, "aalt")
    designer = list(alternate_list(gsub, aalt, "one"))
    add_alternate_features(ttfont, {"one": "one.bear"}, "bear")
    (aalt,) = features_with_tag(gsub, "aalt")
    assert alternate_list(gsub, aalt, "one") == designer + ["one.bear"]
    assert len(features_with_tag(gsub, "salt")) == 1


def test_ensure_gsub_creates_an_empty_table(quicksand):
    # No script yet: the merge adds only the scripts the bases' text needs, never DFLT (issue 22).
    ttfont = TTFont(quicksand)
    del ttfont["GSUB"]
    gsub = ensure_gsub(ttfont)
    assert gsub.ScriptList.ScriptRecord == []
    assert gsub.LookupList.Lookup == [] and gsub.FeatureList.FeatureRecord == []


def test_all_sets_taken_gives_no_tag(quicksand):
    from fontTools.feaLib.builder import addOpenTypeFeaturesFromString

    ttfont = TTFont(quicksand)
    addOpenTypeFeaturesFromString(ttfont, "".join(f"feature ss{i:02d} {{ sub a by b; }} ss{i:02d};\n" for i in range(1, 21)))
    ttfont.setGlyphOrder(ttfont.getGlyphOrder() + ["B.bear"])
    assert free_stylistic_sets(ttfont) == ()
    assert add_alternate_features(ttfont, {"B": "B.bear"}, "bear").feature_tag is None


@pytest.mark.parametrize("concept", ['say "hi"', "back\\slash"])
def test_concept_text_is_stored_verbatim(quicksand, concept):
    ttfont = _with_glyph(quicksand)
    add_alternate_features(ttfont, {"B": "B.bear"}, concept)
    (ss01,) = features_with_tag(ttfont["GSUB"].table, "ss01")
    assert ttfont["name"].getDebugName(ss01.Feature.FeatureParams.UINameID) == concept


def _gids(ttfont, text, features):
    import io

    import uharfbuzz as hb

    buffer = io.BytesIO()
    ttfont.save(buffer)
    font = hb.Font(hb.Face(buffer.getvalue()))
    shaped = hb.Buffer()
    shaped.add_str(text)
    shaped.guess_segment_properties()
    hb.shape(font, shaped, features)
    return [ttfont.getGlyphOrder()[info.codepoint] for info in shaped.glyph_infos]


def test_single_substitution_salt_in_an_extension_becomes_alternate_lists(quicksand):
    from fontTools.feaLib.builder import addOpenTypeFeaturesFromString

    ttfont = TTFont(quicksand)
    addOpenTypeFeaturesFromString(ttfont, "feature salt { lookup S useExtension { sub B by b; sub a by c; } S; } salt;")
    ttfont.setGlyphOrder(ttfont.getGlyphOrder() + ["B.bear"])
    ttfont["glyf"].glyphs["B.bear"] = ttfont["glyf"]["B"]
    ttfont["hmtx"]["B.bear"] = ttfont["hmtx"]["B"]
    assert _gids(ttfont, "Ba", {"salt": 1}) == ["b", "c"]
    merge = add_alternate_features(ttfont, {"B": "B.bear"}, "bear")
    assert merge.salt_index == {"B": 2} and merge.warnings == ()
    gsub = ttfont["GSUB"].table
    (salt,) = features_with_tag(gsub, "salt")
    lookup = gsub.LookupList.Lookup[min(salt.Feature.LookupListIndex)]
    assert lookup.LookupType == 7 and lookup.SubTable[0].ExtensionLookupType == 3
    assert alternate_list(gsub, salt, "B") == ["b", "B.bear"] and alternate_list(gsub, salt, "a") == ["c"]
    assert _gids(ttfont, "Ba", {"salt": 1}) == ["b", "c"]
    assert _gids(ttfont, "Ba", {"salt": 2}) == ["B.bear", "a"]
    assert _gids(ttfont, "Ba", {"ss01": True}) == ["B.bear", "a"]

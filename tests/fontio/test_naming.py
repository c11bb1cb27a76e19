"""Glyph-name suffixes, family names, output paths and renaming."""

from __future__ import annotations

import re
import shutil
import zlib
from pathlib import Path

import pytest
import ufoLib2
from fontTools.ttLib import TTFont
from ufoLib2.objects.info import NameRecord

from tests.cli import write_outline_svg
from tests.cli.test_add import run
from tests.conftest import system_font
from tests.fontio.helpers import ots_passes

from wai_font.errors import ConfigError, GlyphError
from wai_font.fontio import (
    alternate_glyph_name,
    concept_suffix,
    default_output_path,
    family_with_concept,
    open_font,
    rename_binary,
)
from wai_font.fontio.naming import GLYPH_NAME_RE


@pytest.mark.parametrize(
    ("concept", "suffix"),
    [("bear", "bear"), ("teddy bear", "teddy_bear"), ("  Café au lait! ", "Cafe_au_lait"), ("x-ray", "x_ray")],
)
def test_concept_suffix(concept, suffix):
    assert concept_suffix(concept) == suffix
    assert GLYPH_NAME_RE.match(f"B.{suffix}")


def test_concept_suffix_non_ascii_is_stable_and_valid():
    first, second = concept_suffix("熊"), concept_suffix("熊")
    assert first == second and first.startswith("wai")
    assert concept_suffix("猫") != first
    assert GLYPH_NAME_RE.match(alternate_glyph_name("B", first))


def test_concept_suffix_long_concept_fits():
    assert GLYPH_NAME_RE.match(alternate_glyph_name("uni0042", concept_suffix("a very " * 20)))


@pytest.mark.parametrize("concept", ["", "   "])
def test_empty_concept_is_config_error(concept):
    with pytest.raises(ConfigError, match="concept is empty"):
        concept_suffix(concept)


def test_alternate_glyph_name_rejects_invalid():
    assert alternate_glyph_name("uni0042", "bear") == "uni0042.bear"
    with pytest.raises(GlyphError, match="at most 63"):
        alternate_glyph_name("B" * 60, "bear")


def test_family_with_concept():
    assert family_with_concept("Quicksand", "bear") == "Quicksand Bear"
    assert family_with_concept("Quicksand", "teddy bear") == "Quicksand Teddy Bear"


def test_default_output_paths(quicksand, cantarell, inter_vf):
    assert default_output_path(open_font(quicksand), "bear") == quicksand.with_name("QuicksandBear-Regular.ttf")
    assert default_output_path(open_font(cantarell), "teddy bear").name == "CantarellTeddyBear-Regular.otf"
    assert default_output_path(open_font(inter_vf), "bear").name == "InterBear[wght].ttf"
    assert default_output_path(open_font(quicksand), "bear", "My Sans").name == "MySans-Regular.ttf"


def test_rename_binary_ttf(quicksand):
    ttfont = TTFont(quicksand)
    rename_binary(ttfont, "Quicksand Bear")
    names = ttfont["name"]
    assert names.getDebugName(1) == "Quicksand Bear"
    assert names.getDebugName(4) == "Quicksand Bear Regular"
    assert names.getDebugName(6) == "QuicksandBear-Regular"
    assert "QuicksandBear-Regular" in names.getDebugName(3) and names.getDebugName(3).endswith(";wai")
    assert names.getDebugName(2) == "Regular"


def test_rename_binary_cff(cantarell):
    ttfont = TTFont(cantarell)
    rename_binary(ttfont, "Cantarell Bear")
    cff = ttfont["CFF "].cff
    assert cff.fontNames == ["CantarellBear-Regular"]
    assert cff.topDictIndex[0].FamilyName == "Cantarell Bear"
    assert ttfont["name"].getDebugName(6) == "CantarellBear-Regular"


FAMILY_IDS = (1, 4, 16)
POSTSCRIPT_NAME_RE = re.compile(r"^[\x21-\x7e]{1,63}$")


def _records(path: Path) -> dict[tuple[int, int, int, int], str]:
    """Every name record as an OS reads it: (name ID, platform, encoding, language) -> decoded text."""
    return {(r.nameID, r.platformID, r.platEncID, r.langID): r.toUnicode() for r in TTFont(path)["name"].names}


def _valid_postscript(name: str) -> bool:
    return bool(POSTSCRIPT_NAME_RE.match(name)) and not set(name) & set("[](){}<>/% ")


@pytest.fixture(scope="module")
def nanum_bear(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """Nanum Gothic (Korean and English names, Mac and Windows records) with B.bear, through ``wai-font add``."""
    font = system_font("/usr/share/fonts/truetype/nanum/NanumGothic.ttf")
    work = tmp_path_factory.mktemp("nanum")
    svg = write_outline_svg(font, "B", work / "B.svg")
    result = run("add", font, "--glyph", "B", "--concept", "bear", "--outline", svg, "-o", work / "NanumGothicBear.ttf")
    assert result.exit_code == 0, result.output
    return font, work / "NanumGothicBear.ttf"


def test_localised_families_gain_the_concept_in_their_own_language(nanum_bear) -> None:
    source, output = nanum_bear
    before, after = _records(source), _records(output)
    assert {key for key in after if key[0] < 256} == before.keys()  # 256 and up: the stylistic set's name
    family_records = [key for key in before if key[0] in FAMILY_IDS]
    assert {key[3] for key in family_records} == {0, 23, 1033, 1042}  # Mac English/Korean, Windows English/Korean
    for key in family_records:
        assert after[key] != before[key], key  # none keeps the old family
        if key[0] in (1, 16):
            assert after[key] == f"{before[key]} Bear", key
    assert after[(1, 3, 1, 0x412)] == after[(16, 3, 1, 0x412)] == "나눔고딕 Bear"
    assert after[(1, 1, 3, 23)] == "나눔고딕 Bear"  # Mac Korean: still in its own encoding
    assert TTFont(output)["name"].getName(1, 1, 3, 23).toBytes() == "나눔고딕 Bear".encode("euc_kr")
    assert after[(6, 3, 1, 0x409)] == "NanumGothicBear" and after[(20, 1, 3, 0xFFFF)] == "NanumGothicBear-KSCpc-EUC-H"


def test_nanum_with_a_concept_its_mac_encodings_cannot_hold(nanum_bear) -> None:
    ttfont = TTFont(nanum_bear[0])
    rename_binary(ttfont, "NanumGothic 🐻")  # neither Mac Roman nor Mac Korean has the bear
    after = {(r.nameID, r.platformID, r.platEncID, r.langID): r for r in ttfont["name"].names}
    crc = f"Wai{zlib.crc32('🐻'.encode()):08x}"
    assert after[(1, 3, 1, 0x412)].toUnicode() == "나눔고딕 🐻" and after[(1, 3, 1, 0x409)].toUnicode() == "NanumGothic 🐻"
    assert after[(1, 1, 0, 0)].toUnicode() == f"NanumGothic {crc}"  # Mac Roman: ASCII, never the old name
    assert after[(1, 1, 3, 23)].toUnicode() == f"나눔고딕 {crc}"  # Mac Korean keeps its Korean
    assert after[(6, 3, 1, 0x409)].toUnicode() == f"NanumGothic{crc}"
    for record in after.values():
        record.toBytes()  # every record still encodes in its platform's encoding


@pytest.mark.parametrize("concept", ["ours", "oiseau-lyre", "熊", "🐻", "teddy bear"])
def test_every_concept_gets_a_new_valid_postscript_name(tmp_path: Path, quicksand: Path, concept: str) -> None:
    shutil.copy(quicksand, tmp_path / quicksand.name)
    svg = write_outline_svg(quicksand, "B", tmp_path / "B.svg")
    result = run("add", tmp_path / quicksand.name, "--glyph", "B", "--concept", concept, "--outline", svg)
    assert result.exit_code == 0, result.output
    (output,) = [p for p in tmp_path.glob("*.ttf") if p.name != quicksand.name]
    names = TTFont(output)["name"]
    postscript = names.getDebugName(6)
    assert _valid_postscript(postscript) and postscript != "Quicksand-Regular" and postscript.endswith("-Regular")
    assert output.name == f"{postscript}.ttf"
    assert names.getDebugName(1) == family_with_concept("Quicksand", concept)
    for record in names.names:
        record.toBytes()


def _with_name_records(sample_ufo: Path, folder: Path) -> Path:
    """The sample UFO with openTypeNameRecords: French family names, a Mac Roman family and a PostScript name."""
    ufo = ufoLib2.Font.open(sample_ufo)
    french, roman = (3, 1, 0x40C), (1, 0, 0)
    ufo.info.openTypeNameRecords = [
        NameRecord(nameID=1, platformID=3, encodingID=1, languageID=0x409, string="Quicksand Sample"),
        NameRecord(nameID=6, platformID=3, encodingID=1, languageID=0x409, string="QuicksandSample-Regular"),
        *(NameRecord(i, *french, string=text) for i, text in
          ((1, "Quicksand Échantillon"), (4, "Quicksand Échantillon Normal"), (16, "Quicksand Échantillon"),
           (17, "Normal"))),
        *(NameRecord(i, *roman, string=text) for i, text in ((1, "Quicksand Sample"), (4, "Quicksand Sample Regular"))),
    ]
    ufo.save(folder / "Named.ufo")
    return folder / "Named.ufo"


@pytest.mark.parametrize(("concept", "addition", "mac_addition"), [("bear", " Bear", " Bear"), ("熊", " 熊", None)])
def test_ufo_name_records_are_renamed_in_the_compiled_font(tmp_path: Path, sample_ufo: Path, concept: str,
                                                         addition: str, mac_addition: str | None) -> None:
    source = _with_name_records(sample_ufo, tmp_path)
    svg = write_outline_svg(source, "B", tmp_path / "B.svg")
    output = tmp_path / "Out.ttf"
    assert run("add", source, "--glyph", "B", "--concept", concept, "--outline", svg, "-o", output).exit_code == 0
    names = _records(output)
    assert names[(1, 3, 1, 0x409)] == f"Quicksand Sample{addition}"  # ufo2ft writes no ID 16 equal to ID 1
    assert names[(1, 3, 1, 0x40C)] == names[(16, 3, 1, 0x40C)] == f"Quicksand Échantillon{addition}"
    assert names[(4, 3, 1, 0x40C)] == f"Quicksand Échantillon{addition} Normal"
    postscript = names[(6, 3, 1, 0x409)]
    assert _valid_postscript(postscript) and postscript != "QuicksandSample-Regular"
    mac = names[(1, 1, 0, 0)]
    if mac_addition is not None:
        assert mac == f"Quicksand Sample{mac_addition}"
    else:  # Mac Roman has no 熊: the family still differs, in ASCII
        assert mac != "Quicksand Sample" and mac.startswith("Quicksand Sample Wai") and mac.isascii()
    old = {(r.nameID, r.platformID, r.encodingID, r.languageID): r.string
           for r in ufoLib2.Font.open(source).info.openTypeNameRecords}
    assert all(names[key] != text for key, text in old.items() if key[0] in FAMILY_IDS)  # none keeps the old family


def test_ufo_with_a_non_latin_concept_compiles_to_otf(tmp_path: Path, sample_ufo: Path) -> None:
    svg = write_outline_svg(sample_ufo, "B", tmp_path / "B.svg")
    output = tmp_path / "Out.otf"
    result = run("add", sample_ufo, "--glyph", "B", "--concept", "熊", "--outline", svg, "-o", output)
    assert result.exit_code == 0, result.output  # ufo2ft alone cannot put 熊 in the Latin-1 CFF strings
    ttfont = TTFont(output)
    crc = f"Wai{zlib.crc32('熊'.encode()):08x}"
    assert ttfont["name"].getDebugName(1) == "Quicksand Sample 熊" and ttfont["name"].getDebugName(4) == "Quicksand Sample 熊 Regular"
    top = ttfont["CFF "].cff.topDictIndex[0]
    assert (top.FamilyName, top.FullName) == (f"Quicksand Sample {crc}", f"Quicksand Sample {crc} Regular")
    assert ttfont["CFF "].cff.fontNames == [f"QuicksandSample{crc}-Regular"] == [ttfont["name"].getDebugName(6)]
    assert ots_passes(output, tmp_path)[0]

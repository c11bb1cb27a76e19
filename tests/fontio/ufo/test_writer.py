"""The UFO writer: glyph, kerning, lib keys and features.fea, checked by compiling the output with ufo2ft."""

from __future__ import annotations

import dataclasses
import hashlib
import runpy
from pathlib import Path

import numpy as np
import pytest
import ufo2ft
import ufoLib2
from fontTools.pens.areaPen import AreaPen

from wai_font.errors import GlyphError, InputFontError, OutputError
from wai_font.fontio import open_font, read_glyph
from wai_font.fontio.policy import FEATURE_WRITER, FEATURE_WRITERS_KEY, UFO2FT_DEFAULT_WRITERS
from wai_font.fontio.ufo.features import fea_string
from wai_font.fontio.ufo.inspect import inspect_ufo
from wai_font.fontio.ufo.records import LIB_KEY
from wai_font.fontio.ufo.writer import write_ufo_alternates

from tests.fontio.helpers import LANGUAGES, kerning_mismatches, ots_passes, shape_names, warped


def tree_digest(path: Path) -> str:
    digest = hashlib.sha256()
    for file in sorted(p for p in path.rglob("*") if p.is_file()):
        digest.update(str(file.relative_to(path)).encode() + b"\0" + file.read_bytes())
    return digest.hexdigest()


def warped_b(font) -> list[np.ndarray]:
    """A clearly different B with float coordinates, like an optimiser's output."""
    return [c + 0.3 for c in warped(read_glyph(font, "B").contours, font.metrics.units_per_em, amplitude=0.04)]


def compiled(ufo_path: Path, compile_fn, out_dir: Path) -> Path:
    """The UFO compiled by ufo2ft to a font file, as fontmake would."""
    path = out_dir / f"{ufo_path.stem}-{compile_fn.__name__}.{'ttf' if compile_fn is ufo2ft.compileTTF else 'otf'}"
    compile_fn(ufoLib2.Font.open(ufo_path)).save(path)
    return path


@pytest.fixture(scope="module")
def bear(tmp_path_factory: pytest.TempPathFactory, sample_ufo: Path) -> tuple[Path, Path, object]:
    """The sample UFO with B.bear, then B.cat and a.cat on top of it (a second run)."""
    out = tmp_path_factory.mktemp("ufo")
    font = open_font(sample_ufo)
    before = tree_digest(sample_ufo)
    report = write_ufo_alternates(font, "bear", {"B": warped_b(font)}, out / "Bear.ufo")
    assert tree_digest(sample_ufo) == before
    again = open_font(out / "Bear.ufo")
    cat = {"B": warped_b(font)[::-1], "a": read_glyph(font, "a").contours}
    second = write_ufo_alternates(again, "cat", cat, out / "BearCat.ufo")
    return out / "Bear.ufo", out / "BearCat.ufo", (report, second)


def test_smoke_report(bear) -> None:
    first_path, second_path, (first, second) = bear
    assert first.output == str(first_path) and first.feature_tag == "ss02"  # ss01 is the designer's
    assert first.alternates == {"B": "B.bear"} and first.salt_index == {"B": 1} and first.warnings == ()
    assert second.feature_tag == "ss03"
    assert second.alternates == {"B": "B.cat", "a": "a.cat"} and second.salt_index == {"B": 2, "a": 1}


def test_default_output_name_and_family(tmp_path: Path, sample_ufo: Path) -> None:
    font = dataclasses.replace(open_font(sample_ufo), path=tmp_path / "QuicksandSample-Regular.ufo")
    report = write_ufo_alternates(font, "teddy bear", {"B": read_glyph(font, "B").contours}, None)
    assert Path(report.output) == tmp_path / "QuicksandSampleTeddyBear-Regular.ufo"
    info = ufoLib2.Font.open(report.output).info
    assert info.familyName == "Quicksand Sample Teddy Bear" and info.styleMapFamilyName == "Quicksand Sample Teddy Bear"
    assert info.openTypeNamePreferredFamilyName == "Quicksand Sample Teddy Bear"
    assert info.postscriptFontName == "QuicksandSampleTeddyBear-Regular"
    named = write_ufo_alternates(font, "bear", {"B": read_glyph(font, "B").contours}, tmp_path / "x.ufo", family_name="Ours")
    assert ufoLib2.Font.open(named.output).info.postscriptFontName == "Ours-Regular"


def test_glyph_inherits_width_anchors_and_is_integer_cubic_ccw(bear) -> None:
    ufo = ufoLib2.Font.open(bear[0])
    base, alt = ufo["B"], ufo["B.bear"]
    assert alt.width == base.width
    assert [(a.name, a.x, a.y) for a in alt.anchors] == [(a.name, a.x, a.y) for a in base.anchors]
    points = [p for contour in alt.contours for p in contour.points]
    assert all(isinstance(p.x, int) and isinstance(p.y, int) for p in points)
    assert {p.type for p in points} >= {"curve", None} and "qcurve" not in {p.type for p in points}
    areas = []
    for contour in alt.contours:
        pen = AreaPen()
        contour.draw(pen)
        areas.append(pen.value)
    # One outer (counter-clockwise, positive) and two counters (clockwise), whatever the input's direction.
    assert sorted(np.sign(areas)) == [-1, -1, 1]
    assert max(areas, key=abs) > 0


def test_reversed_input_gets_the_same_directions(tmp_path: Path, sample_ufo: Path) -> None:
    font = open_font(sample_ufo)
    from wai_font.fontio.segments import orient_contours

    flipped = orient_contours(read_glyph(font, "B").contours, outer_clockwise=True)
    write_ufo_alternates(font, "bear", {"B": flipped}, tmp_path / "out.ufo")
    ufo = ufoLib2.Font.open(tmp_path / "out.ufo")
    signs = []
    for glyph in (ufo["B"], ufo["B.bear"]):
        pen_values = []
        for contour in glyph.contours:
            pen = AreaPen()
            contour.draw(pen)
            pen_values.append(np.sign(pen.value))
        signs.append(sorted(pen_values))
    assert signs[0] == signs[1]
    lines = sum(p.type == "line" for c in ufo["B.bear"].contours for p in c.points)
    assert lines == sum(p.type == "line" for c in ufo["B"].contours for p in c.points)  # stems stay lines


def test_kerning_groups_and_lib_follow_the_base(bear) -> None:
    ufo = ufoLib2.Font.open(bear[0])
    assert "B.bear" in ufo.groups["public.kern1.B"] and "B.bear" in ufo.groups["public.kern2.B"]
    for left, right in (("A", "B"), ("B", "A"), ("B", "period"), ("comma", "B")):
        alt_pair = tuple("B.bear" if g == "B" else g for g in (left, right))
        assert ufo.kerning[alt_pair] == ufo.kerning[(left, right)]
    order = ufo.lib["public.glyphOrder"]
    assert order[order.index("B") + 1] == "B.bear"
    assert ufo.lib["public.postscriptNames"]["B.bear"] == "uni0042.bear"
    assert ufo.lib["public.openTypeCategories"]["B.bear"] == "base"


def test_features_fea_is_the_designers_and_the_lib_declares_the_writer(bear, sample_ufo: Path) -> None:
    for written in bear[:2]:
        assert (written / "features.fea").read_bytes() == (sample_ufo / "features.fea").read_bytes()
    lib = ufoLib2.Font.open(bear[1]).lib
    assert [(r["base"], r["name"], r["concept"], r["feature"]) for r in lib[LIB_KEY]] == [
        ("B", "B.bear", "bear", "ss02"), ("B", "B.cat", "cat", "ss03"), ("a", "a.cat", "cat", "ss03")]
    # The list replaces ufo2ft's defaults, so they are named after ours, once (the second run adds nothing).
    assert lib[FEATURE_WRITERS_KEY] == [FEATURE_WRITER, *({"class": name} for name in UFO2FT_DEFAULT_WRITERS)]


@pytest.mark.parametrize("compile_fn", [ufo2ft.compileTTF, ufo2ft.compileOTF], ids=["ttf", "otf"])
def test_compiled_output_shapes_like_the_original_plus_alternates(bear, sample_ufo: Path, compile_fn, tmp_path: Path) -> None:
    original = compiled(sample_ufo, compile_fn, tmp_path)
    font = compiled(bear[1], compile_fn, tmp_path)
    assert ots_passes(font, tmp_path)[0]
    # Production names from public.postscriptNames: B is uni0042, so its alternates are uni0042.*.
    assert shape_names(font, "Bear") == ["uni0042", "e", "a", "r"]
    for language in LANGUAGES:
        assert shape_names(font, "Bear", {"ss02": True}, language=language)[0] == "uni0042.bear"
        assert shape_names(font, "Bear", {"ss03": True}, language=language) == ["uni0042.cat", "e", "a.cat", "r"]
        assert shape_names(font, "Bear", {"salt": 1}, language=language)[0] == "uni0042.bear"
        assert shape_names(font, "Bear", {"salt": 2}, language=language)[0] == "uni0042.cat"
    # The designer's own features still work.
    assert shape_names(font, "fi0", {"ss01": True}) == shape_names(original, "fi0", {"ss01": True}) == ["uniFB01", "zero.slash"]
    # Kerning and marks: the alternate with ss02 positions exactly as B does without it.
    assert kerning_mismatches(original, font, "B", {"ss02": True}) == []


def test_inspect_lists_wai_alternates(bear) -> None:
    info = inspect_ufo(open_font(bear[1]))
    found = [(a.base, a.name, a.concept, a.feature_tag, a.salt_index) for a in info.alternates]
    assert found == [("B", "B.bear", "bear", "ss02", 1), ("B", "B.cat", "cat", "ss03", 2), ("a", "a.cat", "cat", "ss03", 1)]
    assert info.format == "ufo" and info.flavor == "UFO" and info.family == "Quicksand Sample Bear Cat"  # the concept set
    assert {"kern", "liga", "mark", "salt", "ss01", "ss02", "ss03"} <= set(info.features)
    assert info.free_stylistic_sets[0] == "ss04" and len(info.free_stylistic_sets) == 17


def test_same_input_same_bytes(tmp_path: Path, sample_ufo: Path) -> None:
    font = open_font(sample_ufo)
    outline = {"B": warped_b(font)}
    write_ufo_alternates(font, "bear", outline, tmp_path / "one.ufo")
    write_ufo_alternates(font, "bear", outline, tmp_path / "two.ufo")
    assert tree_digest(tmp_path / "one.ufo") == tree_digest(tmp_path / "two.ufo")


def test_concept_text_is_escaped_in_feature_names(tmp_path: Path, sample_ufo: Path) -> None:
    concept = 'say "bear" \\ café 🐻'
    assert fea_string(concept) == r'"say \0022bear\0022 \005c caf\00e9 \d83d\dc3b"'
    font = open_font(sample_ufo)
    write_ufo_alternates(font, concept, {"B": read_glyph(font, "B").contours}, tmp_path / "out.ufo")
    ttfont = ufo2ft.compileTTF(ufoLib2.Font.open(tmp_path / "out.ufo"))
    gsub = ttfont["GSUB"].table
    (ss02,) = [r for r in gsub.FeatureList.FeatureRecord if r.FeatureTag == "ss02"][:1]
    assert ttfont["name"].getDebugName(ss02.Feature.FeatureParams.UINameID) == concept


def test_all_stylistic_sets_taken_falls_back_to_salt(tmp_path: Path, sample_ufo: Path) -> None:
    ufo = ufoLib2.Font.open(sample_ufo)
    ufo.features.text += "".join(f"feature ss{i:02d} {{ sub zero by zero.slash; }} ss{i:02d};\n" for i in range(2, 21))
    ufo.save(tmp_path / "Full.ufo")
    font = open_font(tmp_path / "Full.ufo")
    report = write_ufo_alternates(font, "bear", {"B": read_glyph(font, "B").contours}, tmp_path / "out.ufo")
    assert report.feature_tag is None and report.salt_index == {"B": 1}
    assert len(report.warnings) == 1 and "salt only" in report.warnings[0]
    compiled_font = compiled(tmp_path / "out.ufo", ufo2ft.compileTTF, tmp_path)
    assert shape_names(compiled_font, "B", {"salt": 1}) == ["uni0042.bear"]
    assert inspect_ufo(open_font(tmp_path / "out.ufo")).alternates[0].feature_tag is None


def test_bad_inputs_write_nothing(tmp_path: Path, sample_ufo: Path) -> None:
    font = open_font(sample_ufo)
    outline = {"B": read_glyph(font, "B").contours}
    before = tree_digest(sample_ufo)
    cases = [
        (GlyphError, "no glyph 'Bee'", lambda: write_ufo_alternates(font, "bear", {"Bee": outline["B"]}, tmp_path / "a.ufo")),
        (GlyphError, "no contours", lambda: write_ufo_alternates(font, "bear", {"B": []}, tmp_path / "b.ufo")),
        (OutputError, "is the input", lambda: write_ufo_alternates(font, "bear", outline, sample_ufo)),
    ]
    for error, words, call in cases:
        with pytest.raises(error, match=words):
            call()
    write_ufo_alternates(font, "bear", outline, tmp_path / "bear.ufo")
    again = open_font(tmp_path / "bear.ufo")
    with pytest.raises(GlyphError, match="already has a glyph 'B.bear'"):
        write_ufo_alternates(again, "bear", outline, tmp_path / "twice.ufo")
    with pytest.raises(OutputError, match="already exists"):
        write_ufo_alternates(font, "bear", outline, tmp_path / "bear.ufo")
    assert tree_digest(sample_ufo) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bear.ufo"]


def test_full_font_is_refused(tmp_path: Path, sample_ufo: Path) -> None:
    font = open_font(sample_ufo)
    full = ufoLib2.Font()
    for i in range(65535 - 1):
        full.newGlyph(f"g{i}")
    full.newGlyph("B").width = 600
    with pytest.raises(InputFontError, match="65535"):
        write_ufo_alternates(dataclasses.replace(font, ufo=full), "bear", {"B": read_glyph(font, "B").contours}, tmp_path / "o.ufo")
    assert not (tmp_path / "o.ufo").exists()


def test_unparsable_features_are_reported(tmp_path: Path, sample_ufo: Path) -> None:
    ufo = ufoLib2.Font.open(sample_ufo)
    ufo.features.text += "feature ss02 { sub B by ; } ss02;\n"
    font = dataclasses.replace(open_font(sample_ufo), ufo=ufo)
    with pytest.raises(InputFontError, match="features.fea does not parse"):
        write_ufo_alternates(font, "bear", {"B": read_glyph(font, "B").contours}, tmp_path / "o.ufo")


def test_lib_record_survives_a_round_trip(bear) -> None:
    records = ufoLib2.Font.open(bear[1]).lib[LIB_KEY]
    assert [r["name"] for r in records] == ["B.bear", "B.cat", "a.cat"]


def test_sample_ufo_is_what_its_script_makes(tmp_path: Path, sample_ufo: Path) -> None:
    script = runpy.run_path(str(sample_ufo.parent / "make_sample_ufo.py"))
    made = script["make_sample_ufo"](output=tmp_path / sample_ufo.name)
    assert tree_digest(made) == tree_digest(sample_ufo)


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf, 1e300, 40000.0, -32768.0])
def test_coordinate_a_glif_cannot_hold_is_refused_naming_the_glyph(tmp_path: Path, sample_ufo: Path, value: float) -> None:
    font = open_font(sample_ufo)
    contours = warped_b(font)
    contours[0][4] = (value, 300.0)  # one control point: rounding 1e300 to int64 would wrap to -2**63
    with pytest.raises(GlyphError, match=r"^The alternate 'B\.bear' has a coordinate .*nothing was written\.$"):
        write_ufo_alternates(font, "bear", {"B": contours}, tmp_path / "out.ufo")
    assert list(tmp_path.iterdir()) == []


def test_largest_storable_coordinate_is_written_exactly(tmp_path: Path, sample_ufo: Path) -> None:
    font = open_font(sample_ufo)
    contours = warped_b(font)
    contours[0][4] = (32767.2, -32767.4)
    write_ufo_alternates(font, "bear", {"B": contours}, tmp_path / "out.ufo")
    points = {(p.x, p.y) for c in ufoLib2.Font.open(tmp_path / "out.ufo")["B.bear"].contours for p in c.points}
    assert (32767, -32767) in points


@pytest.mark.parametrize("extension", [".ufo", ".ttf", ".otf"])
def test_dry_run_checks_and_compiles_but_writes_nothing(tmp_path: Path, sample_ufo: Path, extension: str) -> None:
    font = open_font(sample_ufo)
    outline = {"B": warped_b(font)}
    checked = write_ufo_alternates(font, "bear", outline, tmp_path / f"out{extension}", dry_run=True)
    assert list(tmp_path.iterdir()) == []
    written = write_ufo_alternates(font, "bear", outline, tmp_path / f"out{extension}")
    assert checked == written and (tmp_path / f"out{extension}").exists()
    with pytest.raises(OutputError, match="already exists"):
        write_ufo_alternates(font, "bear", outline, tmp_path / f"out{extension}", dry_run=True)


def test_dry_run_finds_what_only_the_compile_finds(tmp_path: Path, sample_ufo: Path) -> None:
    ufo = ufoLib2.Font.open(sample_ufo)
    ufo.features.text += "\nfeature ss09 { sub B by A; sub B by e; } ss09;\n"  # parses, does not build
    ufo.save(tmp_path / "Broken.ufo")
    font = open_font(tmp_path / "Broken.ufo")
    with pytest.raises(OutputError, match=r"Broken\.ufo itself does not compile .*fix Broken\.ufo"):
        write_ufo_alternates(font, "bear", {"B": warped_b(font)}, tmp_path / "out.ttf", dry_run=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["Broken.ufo"]


def test_compile_failure_of_our_own_making_does_not_blame_the_source(tmp_path: Path, sample_ufo: Path) -> None:
    from wai_font.fontio.ufo.compile import compile_ufo
    from wai_font.fontio.ufo.writer import ufo_with_alternates

    font = open_font(sample_ufo)
    ufo, _ = ufo_with_alternates(font, "bear", {"B": warped_b(font)}, tmp_path / "out.ttf")
    ufo.features.text += "\nfeature ss19 { sub B by B.bear; sub B by B; } ss19;\n"  # stands in for a writer bug
    with pytest.raises(OutputError) as caught:
        compile_ufo(ufo, "ttf", tmp_path / "out.ttf", original=font.ufo, original_path=sample_ufo)
    message = str(caught.value)
    assert "although QuicksandSample-Regular.ufo compiles: this is a wai-font bug" in message
    assert "fix" not in message and "\n" not in message


def test_damaged_wai_record_is_named(tmp_path: Path, sample_ufo: Path) -> None:
    for damaged in ("not a list", [{"base": "B"}], [["B", "B.bear"]]):
        ufo = ufoLib2.Font.open(sample_ufo)
        ufo.lib[LIB_KEY] = damaged
        font = dataclasses.replace(open_font(sample_ufo), ufo=ufo)
        with pytest.raises(InputFontError, match=rf"lib\.plist: the wai-font record '{LIB_KEY}' is damaged"):
            write_ufo_alternates(font, "bear", {"B": warped_b(font)}, tmp_path / "out.ufo")
        with pytest.raises(InputFontError, match="is damaged"):
            inspect_ufo(font)
    assert list(tmp_path.iterdir()) == []

"""Glyphs sources in and out, on published sources no one here wrote (tests/data, cut by cut_glyphs_sources.py).

Familjen Grotesk (Glyphs 3 ``.glyphs``, wght with axis mappings and bracket layers), Sudo (a Glyphs 3
``.glyphspackage``: wght, YTDE and ital, brace layers), Noto Sans Osage (Glyphs 2 ``.glyphs``, one master)
and Source Code Pro's designspace as glyphsLib converts it. What a user sees: ``wai-font add`` writes a
new source that glyphsLib opens with every input glyph as it was and every input byte kept (only
insertions, but for the renamed family), ``fontmake -g`` compiles it and HarfBuzz reaches the alternate
by its stylistic set and ``salt`` at every master while default shaping and kerning stay the input's,
OTS accepts the font, a second concept takes the next set and ``salt=2``, and bad sources fail in one line.
"""

from __future__ import annotations

import difflib
import shutil
import subprocess
import sys
from pathlib import Path

import glyphsLib
import pytest
from fontTools.ttLib import TTFont

from tests.cli import write_outline_svg
from tests.cli.test_add import digest, run
from tests.fontio.helpers import ots_passes, shape, shape_names
from wai_font.errors import GlyphError, InputFontError
from wai_font.fontio import inspect_font, open_font, read_glyph_masters

DATA = Path(__file__).parents[2] / "data"
FAMILJEN = DATA / "familjen-grotesk" / "FamiljenGrotesk.glyphs"
SUDO = DATA / "sudo" / "Sudo.glyphspackage"
OSAGE = DATA / "noto-sans-osage" / "NotoSansOsage.glyphs"
SCP = DATA / "source-code-pro-glyphs" / "SourceCodePro.glyphs"


def _glyph_texts(gsfont) -> dict[str, str]:
    """Each glyph as glyphsLib serializes it: equal texts, equal glyphs."""
    import io

    from glyphsLib.writer import Writer

    texts = {}
    for glyph in gsfont.glyphs:
        stream = io.StringIO()
        Writer(stream, format_version=gsfont.format_version).writeDict(glyph)
        texts[glyph.name] = stream.getvalue()
    return texts


def _only_insertions(before: str, after: str) -> list[str]:
    """The lines of ``before`` that ``after`` changes or drops (none: ``after`` only inserts)."""
    matcher = difflib.SequenceMatcher(None, before.splitlines(), after.splitlines(), autojunk=False)
    return [line for tag, i1, i2, _, _ in matcher.get_opcodes() if tag != "insert" and tag != "equal"
            for line in before.splitlines()[i1:i2]]


def _add(source: Path, output: Path, glyph: str, concept: str, *extra: str | Path, svg_folder: Path):
    svg = write_outline_svg(source, glyph, svg_folder / f"{glyph}.{concept}.svg")
    return run("add", source, "--glyph", glyph, "--concept", concept, "--outline", svg, "-o", output, *extra)


@pytest.mark.parametrize(
    "source, form, masters, axes",
    [(FAMILJEN, "Glyphs 3", 2, ("wght",)), (SUDO, "Glyphs 3", 12, ("wght", "YTDE", "ital")),
     (OSAGE, "Glyphs 2", 1, ()), (SCP, "Glyphs 2", 3, ("wght",))],
)
def test_sources_open_with_masters_axes_and_brace_layers(source: Path, form: str, masters: int, axes) -> None:
    font = open_font(source)
    info = inspect_font(font)
    assert info.flavor == form and info.axes == axes and info.format == font.format
    assert len(font.designspace.masters) == masters  # Sudo: 6 masters and 6 brace layers of Q
    assert font.designspace.masters[0].location == ()


def test_brace_layers_are_masters_of_the_glyph_that_has_them() -> None:
    font = open_font(SUDO)
    assert len(read_glyph_masters(font, "Q").masters) == 12
    assert len(read_glyph_masters(font, "B").masters) == 6


@pytest.fixture(scope="module")
def familjen_written(tmp_path_factory: pytest.TempPathFactory):
    """Familjen Grotesk with B.bear and then B.cat (a second concept) added through the command line."""
    folder = tmp_path_factory.mktemp("familjen")
    before = digest(FAMILJEN)
    first = _add(FAMILJEN, folder / "Bear.glyphs", "B", "bear", svg_folder=folder)
    assert first.exit_code == 0, first.output
    second = _add(folder / "Bear.glyphs", folder / "BearCat.glyphs", "B", "cat", svg_folder=folder)
    assert second.exit_code == 0, second.output
    assert digest(FAMILJEN) == before
    return folder


def test_written_source_opens_in_glyphslib_unchanged_but_for_the_additions(familjen_written: Path) -> None:
    before, after = glyphsLib.GSFont(str(FAMILJEN)), glyphsLib.GSFont(str(familjen_written / "Bear.glyphs"))
    old, new = _glyph_texts(before), _glyph_texts(after)
    assert set(new) - set(old) == {"B.bear"}
    assert all(new[name] == text for name, text in old.items())
    assert [g.name for g in after.glyphs].index("B.bear") == [g.name for g in after.glyphs].index("B") + 1
    bear = after.glyphs["B.bear"]
    assert (bear.leftKerningGroup, bear.rightKerningGroup) == (after.glyphs["B"].leftKerningGroup,
                                                              after.glyphs["B"].rightKerningGroup)
    assert [layer.width for layer in bear.layers] == [layer.width for layer in after.glyphs["B"].layers][:2]
    assert bear.widthMetricsKey == "=B" and bear.leftMetricsKey is None
    ss01 = next(feature for feature in after.features if feature.name == "ss01")
    assert ss01.labels == [{"language": "dflt", "value": "bear"}]
    assert after.familyName == "Familjen Grotesk Bear"
    # Bytes: the written text only inserts, but for the family's name.
    changed = _only_insertions(FAMILJEN.read_text(), (familjen_written / "Bear.glyphs").read_text())
    assert changed == ['familyName = "Familjen Grotesk";'], changed


def test_keep_family_source_only_inserts(tmp_path: Path) -> None:
    result = _add(OSAGE, tmp_path / "Kept.glyphs", "u104B0", "bear", "--keep-family", svg_folder=tmp_path)
    assert result.exit_code == 0, result.output
    written = (tmp_path / "Kept.glyphs").read_text()
    assert _only_insertions(OSAGE.read_text(), written) == []
    # Glyphs 2 names the set in the feature's notes, which glyphsLib compiles to featureNames.
    ss01 = next(f for f in glyphsLib.GSFont(str(tmp_path / "Kept.glyphs")).features if f.name == "ss01")
    assert ss01.notes == "Name: bear"
    built = _fontmake(tmp_path / "Kept.glyphs", tmp_path, "ttf")
    font = TTFont(built)
    record = font["GSUB"].table.FeatureList.FeatureRecord
    params = next(r.Feature.FeatureParams for r in record if r.FeatureTag == "ss01")
    assert font["name"].getDebugName(params.UINameID) == "bear"
    assert shape_names(built, "\U000104b0", {"ss01": True}) == ["u104B0.bear"]
    assert shape_names(built, "\U000104b0") == ["u104B0"]


def _fontmake(source: Path, folder: Path, output: str = "variable") -> Path:
    """``fontmake -g source -o output`` as a user runs it; the (first, upright) font it builds."""
    out = folder / f"{source.stem}-{output}"
    done = subprocess.run([sys.executable, "-m", "fontmake", "-g", str(source), "-o", output, "--output-dir", str(out)],
                          capture_output=True, text=True, check=False, cwd=folder)
    assert done.returncode == 0, done.stderr[-2000:]
    return min(out.glob("*.ttf"), key=lambda p: ("Italic" in p.name, p.name))


def test_fontmake_reaches_both_concepts_at_every_master_and_keeps_kerning(familjen_written: Path) -> None:
    built = _fontmake(familjen_written / "BearCat.glyphs", familjen_written)
    original = _fontmake(FAMILJEN, familjen_written)
    ok, report = ots_passes(built, familjen_written)
    assert ok, report
    for weight in (400.0, 700.0):  # the two masters
        where = {"variations": {"wght": weight}}
        assert shape_names(built, "AB", {"ss01": True}, **where) == ["A", "B.bear"]
        assert shape_names(built, "AB", {"ss02": True}, **where) == ["A", "B.cat"]
        assert shape_names(built, "B", {"salt": 1}, **where) == ["B.bear"]
        assert shape_names(built, "B", {"salt": 2}, **where) == ["B.cat"]
        for text in ("AVAT", "BOB", "To"):
            assert shape(built, text, **where) == shape(original, text, **where)
        assert shape(built, "AV", {"ss01": True}, **where)[1:] == shape(original, "AV", **where)[1:]
    info = inspect_font(open_font(familjen_written / "BearCat.glyphs"))
    assert [(c.concept, c.feature_tag) for c in info.concepts] == [("bear", "ss01"), ("cat", "ss02")]
    assert [a.salt_index for a in info.alternates] == [1, 2]


def test_package_keeps_every_glyph_file_and_its_brace_layers_compile(tmp_path: Path) -> None:
    before = digest(SUDO)
    result = _add(SUDO, tmp_path / "SudoBear.glyphspackage", "Q", "bear", svg_folder=tmp_path)
    assert result.exit_code == 0, result.output
    assert digest(SUDO) == before
    out = tmp_path / "SudoBear.glyphspackage"
    for path in (SUDO / "glyphs").iterdir():
        assert (out / "glyphs" / path.name).read_bytes() == path.read_bytes()
    assert _only_insertions((SUDO / "order.plist").read_text(), (out / "order.plist").read_text()) == []
    changed = _only_insertions((SUDO / "fontinfo.plist").read_text(), (out / "fontinfo.plist").read_text())
    # The family's name where it is a name (not the cvar patch's path), and the emptied features list gaining ours.
    assert changed[:3] == ["familyName = Sudo;", "features = ();", "value = SudoUIVariable;"], changed
    assert not any("ttx-patch" in line for line in changed), changed
    text = (out / "fontinfo.plist").read_text()
    assert 'value = "Sudo UI Bear";' in text and "value = SudoBearVariable;" in text
    written = glyphsLib.GSFont(str(out))
    brace = [(layer.associatedMasterId, layer.attributes.get("coordinates")) for layer in written.glyphs["Q"].layers
             if "coordinates" in layer.attributes]
    assert brace and brace == [(layer.associatedMasterId, layer.attributes.get("coordinates"))
                               for layer in written.glyphs["Q.bear"].layers if "coordinates" in layer.attributes]
    built = _fontmake(out, tmp_path)
    for weight in (200.0, 400.0, 700.0):
        where = {"variations": {"wght": weight}}
        assert shape_names(built, "Q", {"ss01": True}, **where) == ["Q.bear"]
        assert shape_names(built, "Q", {"salt": 1}, **where) == ["Q.bear"]
        assert shape_names(built, "QB", **where) == ["Q", "B"]


def test_converted_source_round_trips_and_a_glyph_its_sparse_master_lacks_varies_through_the_others(
        tmp_path: Path) -> None:
    # Source Code Pro's intermediate master (wght 368) has no R: glyphsLib's Glyphs 2 file gives R no layer there.
    result = _add(SCP, tmp_path / "SCPBear.glyphs", "R", "bear", "--keep-family", svg_folder=tmp_path)
    assert result.exit_code == 0, result.output
    assert _only_insertions(SCP.read_text(), (tmp_path / "SCPBear.glyphs").read_text()) == []
    written = glyphsLib.GSFont(str(tmp_path / "SCPBear.glyphs"))
    assert [layer.name for layer in written.glyphs["R.bear"].layers] == [layer.name for layer in written.glyphs["R"].layers]
    built = _fontmake(tmp_path / "SCPBear.glyphs", tmp_path)
    for weight in (200.0, 368.0, 900.0):
        assert shape_names(built, "RB", {"ss01": True}, variations={"wght": weight}) == ["R.bear", "B"]
        assert shape_names(built, "RB", variations={"wght": weight}) == ["R", "B"]


def _truncated(folder: Path) -> Path:
    path = folder / "Broken.glyphs"
    path.write_text(FAMILJEN.read_text()[:5000])
    return path


def _no_fontinfo(folder: Path) -> Path:
    path = folder / "Empty.glyphspackage"
    shutil.copytree(SUDO, path)
    (path / "fontinfo.plist").unlink()
    return path


@pytest.mark.parametrize(
    "make, glyph, error, words",
    [(_truncated, "B", InputFontError, ["Broken.glyphs", "cannot be read as a Glyphs source"]),
     (_no_fontinfo, "B", InputFontError, ["Empty.glyphspackage", "no fontinfo.plist"]),
     (lambda folder: FAMILJEN, "Zeta", GlyphError, ["no glyph or character 'Zeta'"])],
)
def test_bad_sources_fail_in_one_line_and_write_nothing(make, glyph, error, words, tmp_path: Path) -> None:
    source = make(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    svg = tmp_path / "x.svg"
    write_outline_svg(FAMILJEN, "B", svg)
    result = run("add", source, "--glyph", glyph, "--concept", "bear", "--outline", svg, "-o", out / ("x" + source.suffix))
    assert result.exit_code == error.exit_code, result.output
    lines = [line for line in result.output.splitlines() if line]
    assert len(lines) == 1 and lines[0].startswith("error: ") and all(w in lines[0] for w in words), result.output
    assert not list(out.iterdir())


def test_other_output_forms_are_refused(tmp_path: Path) -> None:
    svg = write_outline_svg(FAMILJEN, "B", tmp_path / "B.svg")
    result = run("add", FAMILJEN, "--glyph", "B", "--concept", "bear", "--outline", svg, "-o", tmp_path / "x.ufo")
    assert result.exit_code != 0 and "name the output .glyphs" in result.output


def test_build_with_the_tiny_model_writes_a_glyphs_source_and_its_proof(tiny_model_dir: Path, tmp_path: Path) -> None:
    out = tmp_path / "FamiljenGroteskBear.glyphs"
    result = run("build", FAMILJEN, "--concept", "bear", "--glyphs", "B", "--steps", "1", "--model", tiny_model_dir,
                 "-o", out, "--quiet")
    assert result.exit_code == 0, result.output
    assert (tmp_path / "FamiljenGroteskBear.proof.png").is_file()
    info = inspect_font(open_font(out))
    assert [(a.name, a.feature_tag, a.salt_index) for a in info.alternates] == [("B.bear", "ss01", 1)]


def test_glyph_level_kerning_pairs_of_the_base_are_copied_for_the_alternate(tmp_path: Path) -> None:
    # Sudo's Regular Italic master kerns A and V glyph to glyph (V's own group kerning aside).
    result = _add(SUDO, tmp_path / "SudoBear.glyphspackage", "V", "bear", svg_folder=tmp_path)
    assert result.exit_code == 0, result.output
    before = glyphsLib.GSFont(str(SUDO)).kerning
    after = glyphsLib.GSFont(str(tmp_path / "SudoBear.glyphspackage")).kerning
    for master, pairs in before.items():
        if "V" in pairs:
            assert dict(after[master]["V.bear"]) == dict(pairs["V"])
        for left, rights in pairs.items():
            if "V" in rights:
                assert after[master][left]["V.bear"] == rights["V"]
    italic = after["BA106321-29DE-4FD0-898D-B7B08A4D4215"]
    assert italic["V.bear"]["A"] == -32 and italic["A"]["V.bear"] == -32


def test_a_base_with_bracket_layers_warns_that_the_alternate_is_not_reached_there(tmp_path: Path) -> None:
    result = _add(FAMILJEN, tmp_path / "Dollar.glyphs", "dollar", "bear", svg_folder=tmp_path)
    assert result.exit_code == 0, result.output
    assert "bracket layers" in result.output


def test_without_an_output_the_source_goes_beside_the_input_named_after_the_new_family(tmp_path: Path) -> None:
    shutil.copy(OSAGE, tmp_path / OSAGE.name)
    svg = write_outline_svg(OSAGE, "u104B0", tmp_path / "a.svg")
    result = run("add", tmp_path / OSAGE.name, "--glyph", "u104B0", "--concept", "bear", "--outline", svg)
    assert result.exit_code == 0, result.output
    assert (tmp_path / "NotoSansOsageBear.glyphs").is_file()
    assert (tmp_path / OSAGE.name).read_bytes() == OSAGE.read_bytes()


def test_a_damaged_record_is_one_line_naming_the_key(tmp_path: Path) -> None:
    path = tmp_path / "Damaged.glyphs"
    text = OSAGE.read_text()
    path.write_text(text.replace("versionMajor = ", 'userData = {\n"org.waifont.alternates" = "oops";\n};\nversionMajor = ', 1))
    result = run("inspect", path)
    assert result.exit_code == InputFontError.exit_code, result.output
    lines = [line for line in result.output.splitlines() if line]
    assert len(lines) == 1 and "org.waifont.alternates" in lines[0] and "damaged" in lines[0], result.output


@pytest.mark.parametrize("code, values, said", [
    ("sub u104B0 from [u104B1 u104B2];", [["u104B1"], ["u104B2"], ["u104B0.bear"]], "salt 3"),
    ("sub u104B3 from [u104B4];", [["u104B0"], ["u104B0.bear"], ["u104B0"]], "salt 2"),
], ids=["covers-the-base", "covers-another-glyph"])
def test_the_fonts_own_salt_keeps_its_values_and_ours_follows_them(code: str, values, said: str, tmp_path: Path) -> None:
    from glyphsLib.classes import GSFeature

    source = glyphsLib.GSFont(str(OSAGE))
    source.features.append(GSFeature("salt", code + "\n"))
    own = tmp_path / "Own.glyphs"
    source.save(str(own))
    result = _add(own, tmp_path / "Bear.glyphs", "u104B0", "bear", svg_folder=tmp_path)
    assert result.exit_code == 0, result.output
    assert f"(ss01 'bear', {said})" in result.output
    built = _fontmake(tmp_path / "Bear.glyphs", tmp_path, "ttf")
    assert [shape_names(built, "\U000104b0", {"salt": value}) for value in (1, 2, 3)] == values
    info = inspect_font(open_font(tmp_path / "Bear.glyphs"))
    assert [a.salt_index for a in info.alternates] == [int(said.split()[1])]


def test_remove_and_review_on_a_glyphs_source_are_one_line_and_write_nothing(tmp_path: Path) -> None:
    result = _add(OSAGE, tmp_path / "Bear.glyphs", "u104B0", "bear", svg_folder=tmp_path)
    assert result.exit_code == 0, result.output
    before = sorted(p.name for p in tmp_path.iterdir())
    removed = run("remove", tmp_path / "Bear.glyphs", "--concept", "bear")
    assert removed.exit_code == 6
    assert removed.output.count("\n") == 1 and "Bear.glyphs: wai-font cannot remove alternates from a glyphs font" in removed.output
    assert "Traceback" not in removed.output and sorted(p.name for p in tmp_path.iterdir()) == before
    # A review would save nothing, so it refuses before serving.
    reviewed = run("review", tmp_path / "Bear.glyphs", "--port", "0")
    assert reviewed.exit_code == 6 and "so a review could save nothing" in reviewed.output
    assert sorted(p.name for p in tmp_path.iterdir()) == before

"""Published designspace projects as foundries keep them (issue 18): Source Code Pro's include tree.

The source is ``tests/data/source-code-pro`` (OFL, cut to 15 glyphs from adobe-fonts/source-code-pro at
2742c35): its masters ``include (../../../featuresVF.fea)``, which includes files relative to the UFO's
folder again, from the repository's root down to ``Upright/Instances``. ufo2ft resolves each against
the folder holding the UFO; so must wai-font, inside the project root (the folder holding ``.git``).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import ufo2ft
import ufoLib2
import uharfbuzz as hb
from fontTools.ttLib import TTFont

from tests.cli import write_outline_svg
from tests.cli.test_add import digest, run
from tests.fontio.helpers import shape_names
from wai_font.errors import OutputError

DATA = Path(__file__).parents[2] / "data" / "source-code-pro"
DOCUMENT = Path("Upright") / "SourceCodeVF-Upright.designspace"
EXTRALIGHT = Path("Upright") / "Poles" / "pole_0" / "SourceCode-ExtraLight.ufo"
SECRET = "wai-font-secret-line-that-must-never-be-printed"


@pytest.fixture
def project(tmp_path: Path) -> Path:
    """A copy of the Source Code Pro project in ``tmp/scp`` (no .git yet), a warped B, a secret beside it."""
    shutil.copytree(DATA, tmp_path / "scp")
    write_outline_svg(DATA / EXTRALIGHT, "B", tmp_path / "B.svg")
    (tmp_path / "secret.fea").write_text(f"{SECRET}\n")
    return tmp_path / "scp"


def _add(source: Path, output: Path, *extra: str | Path):
    return run("add", source, "--glyph", "B", "--concept", "bear", "--outline", _svg(source), "-o", output, *extra)


def _svg(source: Path) -> Path:
    for folder in source.parents:
        if (folder / "B.svg").exists():
            return folder / "B.svg"
    raise AssertionError("no B.svg above the source")


def test_includes_out_of_the_ufo_folder_resolve_inside_the_repository(project: Path) -> None:
    (project / ".git").mkdir()
    before = digest(project)
    result = run("inspect", project / DOCUMENT)
    assert result.exit_code == 0, result.output
    assert "zero" in result.output and "mark" in result.output  # familyGSUB.fea and mark.fea, two includes deep
    (project / "build").mkdir()
    result = _add(project / DOCUMENT, project / "build" / "SCPBear.designspace")
    assert result.exit_code == 0, result.output
    assert digest(project / "Upright") == digest(DATA / "Upright") and digest(project) != before  # only build/ new


def test_without_a_repository_the_project_root_is_the_designspace_folder(project: Path) -> None:
    result = run("inspect", project / DOCUMENT)
    assert result.exit_code == 3
    line = result.stderr.strip()
    assert "includes '../../../featuresVF.fea', which resolves outside the project root" in line
    assert f"{os.path.realpath(project / 'Upright')}" in line and "--include-root" in line
    assert run("inspect", project / DOCUMENT, "--include-root", project).exit_code == 0


def test_include_root_never_lets_a_file_outside_it_be_read_or_quoted(project: Path) -> None:
    (project / ".git").mkdir()
    features = project / EXTRALIGHT / "features.fea"
    features.write_text(features.read_text() + "\ninclude (../../../../secret.fea);\n")
    result = run("inspect", project / EXTRALIGHT)
    assert result.exit_code == 3 and SECRET not in result.output
    assert "'../../../../secret.fea', which resolves outside the project root" in result.stderr
    (project / "link.fea").symlink_to(project.parent / "secret.fea")
    features.write_text(features.read_text().replace("../../../../secret.fea", "../../../link.fea"))
    result = run("inspect", project / EXTRALIGHT)
    assert result.exit_code == 3 and SECRET not in result.output and "outside the project root" in result.stderr
    os.mkfifo(project / "pipe.fea")
    features.write_text(features.read_text().replace("../../../link.fea", "../../../pipe.fea"))
    result = run("inspect", project / EXTRALIGHT)
    assert result.exit_code == 3 and "not a regular file" in result.stderr


def _includes(path: Path) -> list[str]:
    return [line.strip() for line in path.read_text().splitlines() if "include" in line]


def test_a_ufo_written_elsewhere_in_the_project_keeps_its_includes_and_compiles(project: Path) -> None:
    (project / ".git").mkdir()
    (project / "build").mkdir()
    output = project / "build" / "Out.ufo"
    result = _add(project / EXTRALIGHT, output)
    assert result.exit_code == 0, result.output
    source_text = (project / EXTRALIGHT / "features.fea").read_text()
    text = (output / "features.fea").read_text()
    # Same lines, only include paths rewritten: nothing inlined.
    assert len(text.splitlines()) == len(source_text.splitlines()) and "inlined" not in text
    assert "include (../Upright/Instances/ExtraLight/os2.fea);" in text
    # featuresVF.fea and familyTables.fea include files by paths relative to pole_0/, which would miss from
    # build/: those two are copied, their include paths rewritten, and nameIDs.fea for its renamed nameid 25;
    # every other file is used where it is.
    assert "include (Out-features/featuresVF.fea);" in text
    copy = (project / "build" / "Out-features" / "featuresVF.fea").read_text()
    assert "include (Out-features/familyTables.fea);" in copy and "include (../Upright/familyGSUB.fea);" in copy
    copies = project / "build" / "Out-features"
    assert sorted(p.name for p in copies.rglob("*") if p.is_file()) == ["familyTables.fea", "featuresVF.fea",
                                                                         "nameIDs.fea"]
    cwd = Path.cwd()
    os.chdir(project.parent)  # fontmake from anywhere: ufo2ft resolves against the UFO's folder
    try:
        compiled = project / "build" / "Out.ttf"
        ufo2ft.compileTTF(ufoLib2.Font.open(output)).save(compiled)
    finally:
        os.chdir(cwd)
    assert shape_names(compiled, "0", {"zero": True}) == ["zero.a"]  # zero.0, by its production name
    assert shape_names(compiled, "B", {"ss08": True}) == ["B.bear"]


def test_a_ufo_written_outside_the_project_gets_copies_of_what_it_includes(project: Path) -> None:
    (project / ".git").mkdir()
    output = project.parent / "elsewhere" / "Out.ufo"
    output.parent.mkdir()
    result = _add(project / EXTRALIGHT, output)
    assert result.exit_code == 0, result.output
    text = (output / "features.fea").read_text()
    assert "include (Out-features/Upright/Instances/ExtraLight/os2.fea);" in text and "../" not in text
    shutil.rmtree(project)  # the copies are enough
    compiled = output.with_suffix(".ttf")
    ufo2ft.compileTTF(ufoLib2.Font.open(output)).save(compiled)
    assert shape_names(compiled, "0", {"zero": True}) == ["zero.a"]  # zero.0, by its production name
    assert run("inspect", output).exit_code == 0  # the written source is read again without --include-root


def _fontmake(document: Path, out: Path) -> Path:
    """``fontmake -m DOCUMENT -o variable``, as the project builds it; the variable TTF it wrote."""
    result = subprocess.run([sys.executable, "-m", "fontmake", "-m", str(document), "-o", "variable",
                             "--output-dir", str(out)], capture_output=True, text=True, timeout=300, check=False)
    assert result.returncode == 0, result.stderr[-2000:]
    return next(out.glob("*.ttf"))


def _extents(font: Path, text: str, features: dict[str, bool], weight: float) -> tuple[str, tuple[int, ...]]:
    face = hb.Face(hb.Blob.from_file_path(str(font)))
    shaper = hb.Font(face)
    shaper.set_variations({"wght": weight})
    buffer = hb.Buffer()
    buffer.add_str(text)
    buffer.guess_segment_properties()
    hb.shape(shaper, buffer, features)
    glyph = buffer.glyph_infos[0].codepoint
    extents = shaper.get_glyph_extents(glyph)
    return shaper.glyph_to_string(glyph), (extents.x_bearing, extents.y_bearing, extents.width, extents.height)


@pytest.fixture
def repository(project: Path) -> Path:
    (project / ".git").mkdir()
    (project / "build").mkdir()
    return project


def _add_varying(project: Path, glyph: str, output: Path, *extra: str | Path):
    """``wai-font add`` of a warped ``glyph`` drawn at each master that has it (the default one first)."""
    from wai_font.fontio import open_font
    from wai_font.fontio.designspace.masters import masters_of

    font = open_font(project / DOCUMENT)
    user = {"pole_1": 400, "pole_2": 900}  # the document's wght of each master, in user units
    options: list[str | Path] = ["--outline", project.parent / f"{glyph}.svg"]
    write_outline_svg(project / DOCUMENT, glyph, project.parent / f"{glyph}.svg")
    for master in masters_of(font).masters[1:]:
        if glyph in master.glyphs():
            drawing = project.parent / f"{glyph}.{master.name}.svg"
            write_outline_svg(project / DOCUMENT, glyph, drawing, master=master.location)
            options += ["--outline-master", f"wght={user[master.name]}={drawing}"]
    return run("add", project / DOCUMENT, "--glyph", glyph, "--concept", "bear", *options, "-o", output, *extra)


def test_a_glyph_a_sparse_master_lacks_gets_an_alternate_varying_through_the_others(repository: Path) -> None:
    output = repository / "build" / "SCPBear.designspace"
    # R is in the ExtraLight and Black masters only; the Regular one (pole_1, 110 glyphs published) has none.
    assert "R" not in ufoLib2.Font.open(repository / "Upright/Poles/pole_1/SourceCode-Upright.ufo")
    result = _add_varying(repository, "R", output)
    assert result.exit_code == 0, result.output
    assert "R.bear" not in ufoLib2.Font.open(repository / "build" / "SCPBear-Upright.ufo")
    assert "R.bear" in ufoLib2.Font.open(repository / "build" / "SCPBear-Black.ufo")
    font = _fontmake(output, repository / "vf")
    seen = {weight: _extents(font, "R", {"ss08": True}, weight) for weight in (200, 400, 900)}
    assert {name for name, _ in seen.values()} == {"R.bear"}
    # Between the two masters that draw it, as R itself: widths strictly increasing with the weight.
    widths = [seen[weight][1][2] for weight in (200, 400, 900)]
    base = [_extents(font, "R", {}, weight)[1][2] for weight in (200, 400, 900)]
    assert widths[0] < widths[1] < widths[2] and base[0] < base[1] < base[2]


def test_per_master_features_compile_with_fontmake_with_the_alternate_at_every_master(repository: Path) -> None:
    output = repository / "build" / "SCPBear.designspace"
    result = _add_varying(repository, "B", output)
    assert result.exit_code == 0, result.output
    original = _fontmake(repository / DOCUMENT, repository / "vf-original")
    font = _fontmake(output, repository / "vf")
    for weight in (200, 400, 900):
        assert _extents(font, "B", {"ss08": True}, weight)[0] == "B.bear"
        # The project's own salt (zero -> zero.0) keeps salt=1, where B stays B; ours is salt=2.
        assert _extents(font, "B", {"salt": 2}, weight)[0] == "B.bear"
        assert _extents(font, "B", {"salt": 1}, weight)[0] == "B"
        # The designer's own features as before: zero, salt, and the mark attachment of every master.
        for text, features in (("0", {"zero": True}), ("0", {"salt": True}), ("A\u0301", {})):
            assert _extents(font, text, features, weight) == _extents(original, text, features, weight)
    # The sparse Regular master compiled on its own features, without a GSUB, as in the input.
    assert "org.waifont.alternates" not in ufoLib2.Font.open(repository / "build" / "SCPBear-Upright.ufo").lib


def test_a_build_without_feature_writers_reaches_the_alternate_through_the_feature_file_add_writes(
        repository: Path) -> None:
    # buildVFs.py, as published: fontmake -m ... --feature-writer None, which overrides the writer the lib declares.
    result = run("inspect", repository / DOCUMENT)
    assert result.exit_code == 0 and "buildVFs.py compiles SourceCodeVF-Upright.designspace with no feature writers" in result.stderr
    output = repository / "build" / "SCPBear.designspace"
    result = _add_varying(repository, "B", output)
    assert result.exit_code == 0, result.output
    assert "buildVFs.py compiles" in result.stderr
    # The include goes where the GSUB features are: not into the sparse master, which compiles none.
    line = "add `include(SCPBear.alternates.fea);` to the features.fea of SCPBear-ExtraLight.ufo, SCPBear-Black.ufo"
    assert line in result.stdout and (repository / "build" / "SCPBear.alternates.fea").is_file()
    for master in ("SCPBear-ExtraLight.ufo", "SCPBear-Black.ufo"):  # what the designer does
        features = repository / "build" / master / "features.fea"
        features.write_text(features.read_text() + "\ninclude(SCPBear.alternates.fea);\n")
    built = repository / "SCPBear-Upright.ttf"
    command = [sys.executable, "-m", "fontmake", "-m", str(output), "-o", "variable", "--production-names",
               "--output-path", str(built), "--feature-writer", "None", "--no-check-compatibility"]
    done = subprocess.run(command, capture_output=True, text=True, timeout=300, check=False)
    assert done.returncode == 0, done.stderr[-2000:]
    # With the writers on as well (the lib declares wai-font's), it finds the included lookups and adds none.
    with_writers = _fontmake(output, repository / "vf")
    for font in (built, with_writers):
        for weight in (200, 400, 900):
            assert _extents(font, "B", {"ss08": True}, weight)[0] == "B.bear"
            # After the project's own salt value (zero -> zero.0), which leaves B alone.
            assert _extents(font, "B", {"salt": 2}, weight)[0] == "B.bear"
            assert _extents(font, "B", {"salt": 1}, weight)[0] == "B"
            assert _extents(font, "B", {}, weight)[0] == "B"
    assert len([f for f in TTFont(with_writers)["GSUB"].table.FeatureList.FeatureRecord if f.FeatureTag == "ss08"]) == 1


def test_build_checks_the_written_family_compiles_before_writing(repository: Path, monkeypatch) -> None:
    from wai_font.fontio import open_font, read_glyph_masters, write_alternates
    from wai_font.fontio.designspace import writer

    font = open_font(repository / DOCUMENT)
    alternate = read_glyph_masters(font, "B")
    output = repository / "build" / "SCPBear.designspace"
    write_alternates(font, "bear", {"B": alternate}, output, dry_run=True)  # compiles: no error
    # As the family was written before issue 18: wai-font's features in the sparse master too.
    monkeypatch.setattr(writer, "_own_features", lambda masters: set())
    with pytest.raises(OutputError, match=r"would not compile into a variable font .* although the input's do"):
        write_alternates(font, "bear", {"B": alternate}, output, dry_run=True)
    assert not any((repository / "build").iterdir())


def test_outline_master_at_no_master_lists_the_masters_user_locations(repository: Path) -> None:
    svg = repository.parent / "B.svg"
    result = run("add", repository / DOCUMENT, "--glyph", "B", "--concept", "bear", "--outline", svg,
                 "--outline-master", f"wght=300={svg}", "-o", repository / "build" / "SCPBear.designspace")
    assert result.exit_code == 2
    assert result.stderr.strip() == (
        "error: --outline-master wght=300 matched no master of SourceCodeVF-Upright.designspace; its masters are at "
        "pole_0 wght=200, pole_1 wght=400, pole_2 wght=900: draw the alternate at one of those locations."
    )


def _name(font: Path, name_id: int) -> str | None:
    from fontTools.ttLib import TTFont

    record = TTFont(font)["name"].getName(name_id, 3, 1, 0x409)
    return None if record is None else record.toUnicode()


def test_names_left_from_the_original_family_are_renamed_with_it(repository: Path) -> None:
    from fontTools.designspaceLib import DesignSpaceDocument, RangeAxisSubsetDescriptor

    # As a designspace 5 project names its variable font (Roboto Mono: RobotoMono[wght].ttf).
    document = DesignSpaceDocument.fromfile(repository / DOCUMENT)
    document.formatVersion = "5.0"
    document.addVariableFontDescriptor(name="SourceCodeVF-Upright", filename="SourceCodeVF-Upright[wght].ttf",
                                       axisSubsets=[RangeAxisSubsetDescriptor(name="weight")])
    document.write(repository / DOCUMENT)
    output = repository / "build" / "SCPBear.designspace"
    result = _add_varying(repository, "B", output)
    assert result.exit_code == 0, result.output
    written = DesignSpaceDocument.fromfile(output)
    assert [(v.name, v.filename) for v in written.variableFonts] == [
        ("SourceCodeVFBear-Upright", "SourceCodeVFBear-Upright[wght].ttf")]
    # Poles/nameIDs.fea says `nameid 25 "SourceCodeUpright";`: the project's file stays, a renamed copy is used.
    assert (repository / "Upright/Poles/nameIDs.fea").read_text() == 'nameid 25 "SourceCodeUpright";\n'
    copy = repository / "build" / "SCPBear-features" / "Upright" / "Poles" / "nameIDs.fea"
    assert copy.read_text() == 'nameid 25 "SourceCodeUprightBear";\n'
    font = _fontmake(output, repository / "vf")
    assert font.name == "SourceCodeVFBear-Upright[wght].ttf"
    assert (_name(font, 16), _name(font, 25)) == ("Source Code VF Bear", "SourceCodeUprightBear")


def test_keep_family_keeps_the_variations_prefix_and_the_file_name(repository: Path) -> None:
    output = repository / "build" / "SCPBear.designspace"
    result = _add_varying(repository, "B", output, "--keep-family")
    assert result.exit_code == 0, result.output
    assert not (repository / "build" / "SCPBear-features" / "Upright" / "Poles" / "nameIDs.fea").exists()
    font = _fontmake(output, repository / "vf")
    assert (_name(font, 16), _name(font, 25)) == ("Source Code VF", "SourceCodeUpright")


FLEX = Path(__file__).parents[2] / "data" / "roboto-flex"
FLEX_DOCUMENT = Path("sources") / "RobotoFlex.designspace"


def test_roboto_flex_includes_a_sibling_folder_of_its_masters_without_a_repository(tmp_path: Path) -> None:
    project = tmp_path / "roboto-flex"
    shutil.copytree(FLEX, project)  # no .git: the project root is the designspace's folder, sources/
    masters = project / "sources" / "1A-drawings" / "Mains"
    svg = {weight: tmp_path / f"B.{weight}.svg" for weight in (100, 400, 1000)}
    for weight, path in svg.items():
        write_outline_svg(project / FLEX_DOCUMENT, "B", path,
                          master=None if weight == 400 else (("wght", -1.0 if weight == 100 else 1.0),))
    result = run("inspect", project / FLEX_DOCUMENT)
    assert result.exit_code == 0, result.output
    assert "liga" in result.output and "pnum" in result.output
    output = project / "sources" / "RobotoFlexBear.designspace"
    result = run("add", project / FLEX_DOCUMENT, "--glyph", "B", "--concept", "bear", "--outline", svg[400],
                 "--outline-master", f"wght=100={svg[100]}", "--outline-master", f"wght=1000={svg[1000]}", "-o", output)
    assert result.exit_code == 0, result.output
    assert (masters / "RobotoFlex_wght400.ufo" / "features.fea").read_text() == "include(../features/RobotoFlex.fea)"
    written = (project / "sources" / "RobotoFlexBear-RobotoFlex_wght400.ufo" / "features.fea").read_text()
    assert written == "include(1A-drawings/features/RobotoFlex.fea)"  # one line still, no copy needed
    assert not (project / "sources" / "RobotoFlexBear-features").exists()
    original = _fontmake(project / FLEX_DOCUMENT, tmp_path / "vf-original")
    font = _fontmake(output, tmp_path / "vf")
    widths = []
    for weight in (100, 400, 1000):
        name, extents = _extents(font, "B", {"ss01": True}, weight)
        assert name == "B.bear"
        widths.append(extents[2])
        for text, features in (("fi", {}), ("0", {"pnum": True})):
            assert _extents(font, text, features, weight) == _extents(original, text, features, weight)
    assert widths[0] < widths[1] < widths[2]


def test_build_reads_a_project_with_include_root_and_varies_through_a_sparse_master(project: Path,
                                                                                       tiny_model_dir: Path) -> None:
    (project / "build").mkdir()
    output = project / "build" / "SCPBear.designspace"
    args = ["build", project / DOCUMENT, "--concept", "bear", "--glyphs", "R", "--steps", "2", "--model",
            tiny_model_dir, "-o", output, "--quiet", "--no-cache"]
    result = run(*args)  # no .git: the root is Upright/, which featuresVF.fea is not in
    assert result.exit_code == 3 and "--include-root" in result.stderr and not output.exists()
    result = run(*args, "--include-root", project)
    assert result.exit_code == 0, result.output
    assert "R.bear" not in ufoLib2.Font.open(project / "build" / "SCPBear-Upright.ufo")  # the sparse master
    font = _fontmake(output, project / "vf")
    for weight in (200, 400, 900):
        assert _extents(font, "R", {"ss08": True}, weight)[0] == "R.bear"


def test_a_designspace_rule_form_of_the_base_reaches_the_alternate_too(tmp_path: Path) -> None:
    project = tmp_path / "roboto-flex"
    shutil.copytree(FLEX, project)
    document = project / FLEX_DOCUMENT
    drawings = {400: None, 100: (("wght", -1.0),), 1000: (("wght", 1.0),)}
    for weight, master in drawings.items():
        write_outline_svg(document, "dollar", tmp_path / f"dollar.{weight}.svg", master=master)
    output = project / "sources" / "RobotoFlexBear.designspace"
    result = run("add", document, "--glyph", "$", "--concept", "bear", "--outline", tmp_path / "dollar.400.svg",
                 "--outline-master", f"wght=100={tmp_path / 'dollar.100.svg'}",
                 "--outline-master", f"wght=1000={tmp_path / 'dollar.1000.svg'}", "-o", output)
    assert result.exit_code == 0, result.output
    original = _fontmake(document, tmp_path / "vf-original")
    font = _fontmake(output, tmp_path / "vf")
    for weight in (100, 400, 600, 1000):
        # The project's rule swaps in dollar.rvrn from wght 600, before any stylistic set runs.
        assert _extents(font, "$", {}, weight) == _extents(original, "$", {}, weight)
        assert _extents(font, "$", {}, weight)[0] == ("dollar.rvrn" if weight >= 600 else "dollar")
        assert _extents(font, "$", {"ss01": True}, weight)[0] == "dollar.bear"
        assert _extents(font, "$", {"salt": 1}, weight)[0] == "dollar.bear"

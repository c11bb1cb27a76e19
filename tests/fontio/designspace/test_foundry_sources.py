"""Published designspace projects as foundries keep them (issue 18): Source Code Pro's include tree.

The source is ``tests/data/source-code-pro`` (OFL, cut to 15 glyphs from adobe-fonts/source-code-pro at
2742c35): its masters ``include (../../../featuresVF.fea)``, which includes files relative to the UFO's
folder again, from the repository's root down to ``Upright/Instances``. ufo2ft resolves each against
the folder holding the UFO; so must wai-font, inside the project root (the folder holding ``.git``).
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
import ufo2ft
import ufoLib2

from tests.cli import write_outline_svg
from tests.cli.test_add import digest, run
from tests.fontio.helpers import shape_names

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
    # build/: those two are copied, their include paths rewritten; every other file is used where it is.
    assert "include (Out-features/featuresVF.fea);" in text
    copy = (project / "build" / "Out-features" / "featuresVF.fea").read_text()
    assert "include (Out-features/familyTables.fea);" in copy and "include (../Upright/familyGSUB.fea);" in copy
    copies = project / "build" / "Out-features"
    assert sorted(p.name for p in copies.rglob("*") if p.is_file()) == ["familyTables.fea", "featuresVF.fea"]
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

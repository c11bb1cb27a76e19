"""Hostile and broken UFOs: includes stay inside the UFO's folder, ufoLib's errors are one line, no garbage point.

Every case runs through the command line (``wai-font add``) and asserts what the user sees: one ``error:``
line naming the file, the exit code, nothing written, the input unchanged, and never a byte of a file
outside the UFO's folder in the message.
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
from wai_font.fontio.ufo.records import LIB_KEY

SECRET = "wai-font-secret-line-that-must-never-be-printed"


@pytest.fixture
def work(tmp_path: Path, sample_ufo: Path) -> Path:
    """``tmp/src/Sample.ufo`` (a copy of the sample UFO), a warped B, and a secret file outside ``src``."""
    (tmp_path / "src").mkdir()
    shutil.copytree(sample_ufo, tmp_path / "src" / "Sample.ufo")
    write_outline_svg(sample_ufo, "B", tmp_path / "B.svg")
    (tmp_path / "secret.fea").write_text(f"{SECRET}\n")
    return tmp_path


def _with_features(ufo: Path, extra: str) -> None:
    features = ufo / "features.fea"
    features.write_text(features.read_text() + extra)


def _add(work: Path, *extra: str | Path):
    return run("add", work / "src" / "Sample.ufo", "--glyph", "B", "--concept", "bear", "--outline", work / "B.svg", *extra)


def _one_error(result, code: int) -> str:
    assert result.exit_code == code, result.output
    lines = result.stderr.splitlines()
    assert result.stdout == "" and len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    return lines[0]


@pytest.mark.parametrize(
    "include",
    ["include({secret});", "include(../secret.fea);", "include(Sample.ufo/../../secret.fea);", "include(link.fea);",
     "include(/etc/passwd);"],
)
def test_include_outside_the_folder_is_refused_unread(work: Path, include: str) -> None:
    (work / "src" / "link.fea").symlink_to(work / "secret.fea")
    ufo = work / "src" / "Sample.ufo"
    _with_features(ufo, "\n" + include.format(secret=work / "secret.fea") + "\n")
    before = {p: digest(p) for p in (ufo, work / "src")}
    line = _one_error(_add(work, "-o", work / "Out.ttf"), 3)
    why = "an absolute path" if include.startswith("include({secret}") or "/etc" in include else "outside the project root"
    assert why in line and "Sample.ufo/features.fea" in line and f"project root {os.path.realpath(work / 'src')}" in line
    assert SECRET not in line and "root:" not in line
    assert not (work / "Out.ttf").exists() and {p: digest(p) for p in before} == before


def test_include_of_a_fifo_or_folder_is_refused(work: Path) -> None:
    os.mkfifo(work / "src" / "pipe.fea")  # reading it would block forever
    _with_features(work / "src" / "Sample.ufo", "\ninclude(pipe.fea);\n")
    assert "not a regular file" in _one_error(_add(work, "-o", work / "Out.ttf"), 3)


def test_missing_include_says_where_it_was_looked_for(work: Path) -> None:
    _with_features(work / "src" / "Sample.ufo", "\ninclude(features/kern.fea);\n")
    line = _one_error(_add(work, "-o", work / "Out.ttf"), 3)
    assert f"includes 'features/kern.fea', which is not in {os.path.realpath(work / 'src')}" in line


def test_include_cycle_is_refused(work: Path) -> None:
    (work / "src" / "loop.fea").write_text("include(loop.fea);\n")
    _with_features(work / "src" / "Sample.ufo", "\ninclude(loop.fea);\n")
    assert "nested more than 5 includes deep" in _one_error(_add(work, "-o", work / "Out.ttf"), 3)


def test_syntax_error_in_an_included_file_names_it_without_quoting_it(work: Path) -> None:
    (work / "src" / "bad.fea").write_text(f"# fine\nfeature ss09 {{ {SECRET} }} ss09;\n")
    _with_features(work / "src" / "Sample.ufo", "\ninclude(bad.fea);\n")
    line = _one_error(_add(work, "-o", work / "Out.ttf"), 3)
    assert "Sample.ufo/features.fea does not parse (line 2 of bad.fea, which it includes, is not valid there)" in line
    assert SECRET not in line


@pytest.fixture
def with_include(work: Path) -> Path:
    """The sample UFO with its ss01 moved into ``src/features/zero.fea`` and included from features.fea."""
    ufo = work / "src" / "Sample.ufo"
    text = (ufo / "features.fea").read_text()
    start, end = text.index("feature ss01"), text.index("} ss01;") + len("} ss01;")
    (work / "src" / "features").mkdir()
    (work / "src" / "features" / "zero.fea").write_text(text[start:end] + "\n")
    (ufo / "features.fea").write_text(text[:start] + "include(features/zero.fea);\n" + text[end:])
    return work


def test_includes_resolve_against_the_ufo_folder_whatever_the_current_directory(with_include: Path) -> None:
    work = with_include
    other = work / "elsewhere"
    other.mkdir()
    before = digest(work / "src" / "Sample.ufo")
    cwd = Path.cwd()
    os.chdir(other)
    try:
        result = _add(work, "-o", work / "Out.ttf")
    finally:
        os.chdir(cwd)
    assert result.exit_code == 0, result.output
    # The included ss01 is the designer's, so the alternate takes ss02 and ss01 still swaps the zero.
    assert shape_names(work / "Out.ttf", "0", {"ss01": True}) == ["zero.slash"]
    assert shape_names(work / "Out.ttf", "B", {"ss02": True}) == ["uni0042.bear"]
    assert digest(work / "src" / "Sample.ufo") == before


def test_ufo_written_outside_the_project_copies_its_includes_beside_it(with_include: Path) -> None:
    work = with_include
    (work / "other" / "dir").mkdir(parents=True)
    output = work / "other" / "dir" / "Out.ufo"
    result = _add(work, "-o", output)
    assert result.exit_code == 0, result.output
    # src/ is the project root (no .git above), so other/dir gets its own copy of the included file, once.
    text = (output / "features.fea").read_text()
    assert "include(Out-features/features/zero.fea);" in text and "inlined from" not in text
    copy = work / "other" / "dir" / "Out-features" / "features" / "zero.fea"
    assert copy.read_bytes() == (work / "src" / "features" / "zero.fea").read_bytes()
    os.chdir(work / "other")  # fontmake from another folder, with the source folder gone
    try:
        shutil.rmtree(work / "src" / "features")
        compiled = work / "Out.ttf"
        ufo2ft.compileTTF(ufoLib2.Font.open(output)).save(compiled)
    finally:
        os.chdir(work)
    assert shape_names(compiled, "0", {"ss01": True}) == ["zero.slash"]
    assert shape_names(compiled, "B", {"ss02": True}) == ["uni0042.bear"]


def test_ufo_written_beside_the_input_keeps_its_include_statements(with_include: Path) -> None:
    work = with_include
    output = work / "src" / "Out.ufo"
    assert _add(work, "-o", output).exit_code == 0
    text = (output / "features.fea").read_text()
    assert "include(features/zero.fea);" in text and "inlined from" not in text
    compiled = work / "Out.ttf"
    ufo2ft.compileTTF(ufoLib2.Font.open(output)).save(compiled)
    assert shape_names(compiled, "0", {"ss01": True}) == ["zero.slash"]


def test_symbolic_link_out_of_the_ufo_is_refused(work: Path) -> None:
    ufo = work / "src" / "Sample.ufo"
    (ufo / "features.fea").unlink()
    (ufo / "features.fea").symlink_to(work / "secret.fea")
    line = _one_error(_add(work, "-o", work / "Out.ttf"), 3)
    assert "features.fea, a symbolic link to a place outside the UFO" in line and SECRET not in line


def _break_glif(ufo: Path) -> None:
    (ufo / "glyphs" / "B_.glif").write_text('<glyph name="B" format="2"><advance width="600"/><outline>')


def _break_plist(ufo: Path) -> None:
    (ufo / "fontinfo.plist").write_text("<plist><dict><key>familyName</key></dict></plist>")


def _break_units_per_em(ufo: Path) -> None:
    plist = ufo / "fontinfo.plist"
    text = plist.read_text()
    plist.write_text(text.replace("<key>unitsPerEm</key>\n    <integer>1000</integer>", "<key>unitsPerEm</key><integer>0</integer>"))


def _break_lib_record(ufo: Path) -> None:
    font = ufoLib2.Font.open(ufo)
    font.lib[LIB_KEY] = [{"base": "B", "name": 7}]
    font.save(ufo, overwrite=True)


@pytest.mark.parametrize(
    ("damage", "words"),
    [
        (_break_glif, ["GLIF contains invalid XML", "glyph 'B'", "B_.glif"]),
        (_break_plist, ["fontinfo.plist", "could not be read"]),
        (_break_units_per_em, ["Sample.ufo", "unitsPerEm to 0", "16 to 16384"]),
        (_break_lib_record, ["Sample.ufo/lib.plist", LIB_KEY, "entry 0"]),
    ],
)
def test_damaged_ufo_is_one_line_keeping_ufolib_file_and_glyph(work: Path, damage, words: list[str]) -> None:
    ufo = work / "src" / "Sample.ufo"
    damage(ufo)
    before = digest(ufo)
    line = _one_error(_add(work, "-o", work / "Out.ufo"), 3)
    assert all(word in line for word in words), line
    assert not (work / "Out.ufo").exists() and digest(ufo) == before
    if damage is _break_lib_record:
        assert _one_error(run("inspect", ufo), 3) == line


@pytest.mark.parametrize("value", ["1e300", "nan", "inf", "40000"])
def test_coordinate_a_glif_cannot_hold_is_refused_naming_the_glyph(work: Path, value: str) -> None:
    svg = work / "huge.svg"
    svg.write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 600 1000">'
        f'<path d="M 100 900 L 300 100 L {value} 900 Z"/></svg>'
    )
    result = run("add", work / "src" / "Sample.ufo", "--glyph", "B", "--concept", "bear", "--outline", svg,
                 "-o", work / "Out.ufo")
    line = _one_error(result, result.exit_code)
    assert result.exit_code in (4, 5) and ("B.bear" in line or "huge.svg" in line), line
    assert not (work / "Out.ufo").exists()

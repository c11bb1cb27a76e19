"""What ``wai-font add`` writes into master UFOs beside the alternate: the input's own files, byte for byte
(issue 18, item 11: the written masters are the input's folders with only what changed written over a
copy, not every glyph parsed, copied and serialised again)."""

from __future__ import annotations

import plistlib
import shutil
from pathlib import Path

from tests.cli import write_outline_svg
from tests.cli.test_add import digest, run

FLEX = Path(__file__).parents[2] / "data" / "roboto-flex"
MAINS = Path("sources") / "1A-drawings" / "Mains"


def _glifs(ufo: Path) -> dict[str, bytes]:
    return {path.name: path.read_bytes() for path in (ufo / "glyphs").glob("*.glif")}


def test_written_masters_keep_every_other_glyph_file_of_the_input_byte_for_byte(tmp_path: Path) -> None:
    project = tmp_path / "roboto-flex"
    shutil.copytree(FLEX, project)
    light = project / MAINS / "RobotoFlex_wght100.ufo"
    # A designer's file as an editor left it: a comment and its own indentation, which ufoLib would not write.
    glif = light / "glyphs" / "H_.glif"
    glif.write_text(glif.read_text().replace("<advance", "<!-- kept by the designer -->\n      <advance", 1))
    # A background layer no source draws from is neither compiled nor read: fontmake ignores it, so does add,
    # and the output gets the file as it is (a half-saved one here).
    background = light / "glyphs.background" / "H_.glif"
    background.write_text("<?xml version='1.0'?><glyph name=")
    with open(light / "glyphs.background" / "contents.plist", "wb") as file:
        plistlib.dump({"H": "H_.glif"}, file)
    before = digest(project)
    write_outline_svg(project / "sources" / "RobotoFlex.designspace", "B", tmp_path / "B.svg")
    output = tmp_path / "out" / "RobotoFlexBear.designspace"
    output.parent.mkdir()
    result = run("add", project / "sources" / "RobotoFlex.designspace", "--glyph", "B", "--concept", "bear",
                 "--outline", tmp_path / "B.svg", "-o", output)
    assert result.exit_code == 0, result.output
    assert digest(project) == before
    written = tmp_path / "out" / "RobotoFlexBear-RobotoFlex_wght100.ufo"
    assert "kept by the designer" in (written / "glyphs" / "H_.glif").read_text()
    assert (written / "glyphs.background" / background.name).read_bytes() == background.read_bytes()
    new = _glifs(written)
    assert set(new) - set(_glifs(light)) == {"B_.bear.glif"}
    assert {name: data for name, data in new.items() if name != "B_.bear.glif"} == _glifs(light)
    # A single UFO written by add keeps them too.
    result = run("add", light, "--glyph", "B", "--concept", "bear", "--outline", tmp_path / "B.svg",
                 "-o", tmp_path / "Light.ufo", "--include-root", project)
    assert result.exit_code == 0, result.output
    assert {n: d for n, d in _glifs(tmp_path / "Light.ufo").items() if n != "B_.bear.glif"} == _glifs(light)

"""``wai-font remove`` on a designspace: every master loses the alternate, the family its rename (issue 21, item 2)."""

from __future__ import annotations

import shutil
from pathlib import Path

from click.testing import CliRunner

from tests.cli import write_outline_svg
from wai_font_cli.main import cli

SAMPLES = Path(__file__).parents[3] / "sample_fonts"
FAMILY = ("InterSample.designspace", "InterSample-Regular.ufo", "InterSample-Black.ufo")


def files(path: Path) -> dict[str, bytes]:
    if path.is_file():
        return {path.name: path.read_bytes()}
    return {str(p.relative_to(path)): p.read_bytes() for p in sorted(path.rglob("*")) if p.is_file()}


def test_add_then_remove_gives_back_the_document_and_its_masters(tmp_path):
    for name in FAMILY:
        (shutil.copytree if name.endswith(".ufo") else shutil.copy)(SAMPLES / name, tmp_path / name)
    document = tmp_path / FAMILY[0]
    svg = write_outline_svg(document, "B", tmp_path / "B.svg")
    runner = CliRunner()
    added = runner.invoke(cli, ["add", str(document), "--glyph", "B", "--outline", str(svg), "--concept", "bear"])
    assert added.exit_code == 0, added.output
    (tmp_path / "back").mkdir()
    removed = runner.invoke(cli, ["remove", str(tmp_path / "InterSampleBear.designspace"), "--concept", "bear",
                                  "-o", str(tmp_path / "back" / FAMILY[0])])
    assert removed.exit_code == 0, removed.output
    assert "family 'Inter Sample' again" in removed.output
    for name in FAMILY:
        assert files(tmp_path / "back" / name) == files(tmp_path / name), name
    in_place = runner.invoke(cli, ["remove", str(tmp_path / "InterSampleBear.designspace"), "--concept", "bear",
                                   "--in-place"])
    assert in_place.exit_code != 0 and "-o NEW.designspace" in in_place.output

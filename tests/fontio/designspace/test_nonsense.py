"""A designspace varLib would refuse is refused by ``add`` on one line, before anything is written (issue 20).

Each case breaks the sample designspace the way a hand edit or a broken exporter does. Before the
checks, ``add`` wrote a new designspace for most of them (exit 0), and three raised tracebacks (an axis
of ``nan``, a 5,000-character source filename, an unreadable avar). Each case says what varLib says
when fontmake compiles it, so the refusal is no stricter than the compiler the foundry runs.
"""

from __future__ import annotations

import pytest
from click.testing import CliRunner
from fontTools.designspaceLib import DesignSpaceDocument

from tests.cli import write_outline_svg
from tests.conftest import SAMPLES
from tests.fontio.designspace.test_designspace import copied_sample
from wai_font_cli.main import cli

RULES = ('</sources><rules><rule name="heavy"><conditionset><condition name="{axis}" minimum="600" maximum="900"/>'
         '</conditionset><sub name="A" with="{glyph}"/></rule></rules>')
BLACK = '<dimension name="Weight" xvalue="900"/>'

CASES = {
    # varLib: "has out-of-range location ... mapped range [900.0..400.0]"
    "minimum above maximum": (('minimum="400" maximum="900"', 'minimum="900" maximum="400"'),
                              ["axis 'Weight'", "minimum 900, default 400 and maximum 400"]),
    "infinite maximum": (('maximum="900"', 'maximum="inf"'), ["axis 'Weight'", "maximum inf", "finite"]),
    "not-a-number minimum": (('minimum="400"', 'minimum="nan"'), ["axis 'Weight'", "minimum nan", "finite"]),
    # varLib: "More than one base master found in Designspace."
    "two sources at the default": ((BLACK, '<dimension name="Weight" xvalue="400"/>'),
                                   ["'master.Regular', 'master.Black'", "default location", "keep one"]),
    # designspaceLib drops the dimension with a log line; the source would silently move to Width's default.
    "a source on an axis that does not exist": ((BLACK, BLACK + '<dimension name="Width" xvalue="50"/>'),
                                                ["'master.Black'", "axis 'Width'", "does not define"]),
    "source outside its axis": ((BLACK, '<dimension name="Weight" xvalue="1200"/>'),
                                ["'master.Black'", "Weight=1200", "outside the axis's range 400 to 900"]),
    # Found by the fuzzer: an instance at -inf made designspaceLib's writer raise OverflowError.
    "an instance at minus infinity": (('<dimension name="Weight" xvalue="700"/>', '<dimension name="Weight" xvalue="-inf"/>'),
                                      ["instance 'instance.Bold'", "Weight=-inf", "outside the axis's range"]),
    # Found by the fuzzer: designspaceLib keeps the string and logs it with a format that fails itself.
    "a location that is no number": ((BLACK, '<dimension name="Weight" xvalue="abc"/>'),
                                     ["source 'master.Black'", "Weight='abc'", "not a number"]),
    # Found by the fuzzer: designspaceLib's writer overflowed on the label when the new document was saved.
    "a label at infinity": (('uservalue="700"', 'uservalue="inf"'), ["axis 'Weight'", "label 'Bold'", "finite"]),
    "a format from the future": (('format="5.0"', 'format="99.0"'), ["format 99.0", "up to 5.1"]),
    # varLib: "Invalid axis values" (nan) and "mapping output values must be in ascending order."
    "avar to NaN": (("<labels>", '<map input="400" output="nan"/><map input="900" output="900"/><labels>'),
                    ["axis 'Weight'", "not a finite number"]),
    "avar out of order": (("<labels>", '<map input="400" output="400"/><map input="700" output="300"/>'
                                       '<map input="900" output="900"/><labels>'), ["axis 'Weight'", "descending"]),
    # varLib: "Missing glyphs are referenced in conditional substitution rules: A.nothere"
    "a rule to a missing glyph": (("</sources>", RULES.format(axis="Weight", glyph="A.nothere")),
                                  ["rule 'heavy'", "A.nothere", "default master does not have"]),
    "a rule with an infinite bound": (("</sources>", RULES.format(axis="Weight", glyph="B").replace(
        'minimum="600"', 'minimum="inf"')), ["rule 'heavy'", "not a finite number"]),
    "a rule on a missing axis": (("</sources>", RULES.format(axis="Slant", glyph="B")),
                                 ["rule 'heavy'", "axis 'Slant'"]),
    "a 5,000-character source filename": (('filename="InterSample-Black.ufo"', f'filename="{"x" * 5000}.ufo"'),
                                          ["'master.Black'", "(5,004 characters)", "too long"]),
}


@pytest.mark.parametrize("case", list(CASES))
def test_add_refuses_what_varlib_refuses_on_one_line(tmp_path, case: str) -> None:
    (old, new), words = CASES[case]
    designspace = copied_sample(tmp_path / "in")
    text = designspace.read_text()
    assert old in text
    designspace.write_text(text.replace(old, new, 1))
    svg = write_outline_svg(SAMPLES / "InterSample-Regular.ufo", "B", tmp_path / "B.svg")
    before = {p: p.read_bytes() for p in (tmp_path / "in").rglob("*") if p.is_file()}
    result = CliRunner().invoke(cli, ["add", str(designspace), "--glyph", "B", "--concept", "bear", "--outline",
                                      str(svg), "-o", str(tmp_path / "out" / "Bear.designspace")])
    assert result.exit_code == 3, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {designspace}"), result.stderr
    assert all(word in lines[0] for word in words), lines[0]
    assert len(lines[0]) < 400
    assert not (tmp_path / "out").exists()
    assert before == {p: p.read_bytes() for p in (tmp_path / "in").rglob("*") if p.is_file()}


def test_a_swap_rule_varlib_accepts_is_kept(tmp_path) -> None:
    """Substitutions of one rule apply together, so A -> B with B -> A is a swap, not a cycle: accepted."""
    designspace = copied_sample(tmp_path / "in")
    swap = ('</sources><rules><rule name="swap"><conditionset><condition name="Weight" minimum="600" maximum="900"/>'
            '</conditionset><sub name="A" with="B"/><sub name="B" with="A"/></rule></rules>')
    designspace.write_text(designspace.read_text().replace("</sources>", swap, 1))
    svg = write_outline_svg(SAMPLES / "InterSample-Regular.ufo", "C", tmp_path / "C.svg")
    out = tmp_path / "out" / "Bear.designspace"
    out.parent.mkdir()
    result = CliRunner().invoke(cli, ["add", str(designspace), "--glyph", "C", "--concept", "bear", "--outline",
                                      str(svg), "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert [rule.subs for rule in DesignSpaceDocument.fromfile(out).rules] == [[("A", "B"), ("B", "A")]]

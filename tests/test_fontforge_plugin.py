"""The FontForge plugin, headless: Debian's FontForge runs wai_font.fontforge_plugin in its own Python.

Each test writes a small FontForge script, runs it with ``fontforge -lang=py -script`` (FontForge's
Python imports wai-font from this checkout and the test venv's packages), and checks what FontForge
reports and the fonts it generates, with HarfBuzz and OTS. The menu items' work is the plugin's two
functions: import_alternate (an SVG into the open font, with its stylistic set and salt) and
run_wai_font_add (the command on the open font's file).
"""

from __future__ import annotations

import json
import subprocess
import sys
import sysconfig
from pathlib import Path

import numpy as np
import pytest
from fontTools.pens.boundsPen import BoundsPen
from fontTools.ttLib import TTFont

from wai_font.fontio import open_font, read_glyph
from wai_font.fontio.svg import glyph_svg, read_glyph_svg
from wai_font.geometry import clean_outline

from tests.cli.test_fontforge import OUTLINE_FLAGS, fontforge
from tests.fontio.helpers import kerning_mismatches, ots_passes, shape, shape_names

ROOT = Path(__file__).resolve().parent.parent
WAI_FONT = str(Path(sys.executable).parent / "wai-font")

_PRELUDE = """
import json, sys
from pathlib import Path
import fontforge
from wai_font.errors import WaiFontError
from wai_font.fontforge_plugin import import_alternate, run_wai_font_add, wai_font_add_command
args = json.loads(sys.argv[1])

def failure(call):
    try:
        call()
    except WaiFontError as error:
        return [type(error).__name__, str(error)]
    return None

def features(font):
    return {lookup: [font.getLookupInfo(lookup)[0], sorted({tag for tag, _ in font.getLookupInfo(lookup)[2]})]
            for lookup in font.gsub_lookups}
"""


def run_fontforge(script: str, args: dict, tmp_path: Path) -> dict:
    """Run ``script`` (after the prelude) in FontForge's Python; the JSON it prints last."""
    path = tmp_path / "script.py"
    path.write_text(_PRELUDE + script)
    env = {"PATH": f"{Path(sys.executable).parent}:/usr/bin:/bin", "HOME": str(tmp_path), "OMP_NUM_THREADS": "1",
           "PYTHONPATH": f"{ROOT}:{sysconfig.get_paths()['purelib']}"}
    done = subprocess.run([fontforge(), "-quiet", "-lang=py", "-script", str(path), json.dumps(args)],
                          capture_output=True, text=True, timeout=120, env=env)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def moved_b_svg(font_path: Path, path: Path) -> Path:
    """A wai-font SVG of the font's B, narrowed and moved: a stand-in for an optimised alternate."""
    font = open_font(font_path)
    glyph = read_glyph(font, "B")
    contours = [np.asarray(c) * [0.9, 1.0] + [25.0, 0.0] for c in glyph.contours]
    path.write_text(glyph_svg(contours, ascender=font.metrics.ascender, descender=font.metrics.descender,
                              advance=glyph.advance, name="B.bear"))
    return path


def flags(value: int) -> list[str]:
    return [text for bit, text in OUTLINE_FLAGS.items() if value & bit]


IMPORT = """
font = fontforge.open(args["font"])
bear = import_alternate(font, Path(args["svg"]), "B", "bear")
cat = import_alternate(font, Path(args["svg"]), "B", "cat")
errors = [failure(lambda: import_alternate(font, Path(args["svg"]), "B", "bear")),
          failure(lambda: import_alternate(font, Path(args["svg"]), "notaglyph", "owl"))]
refused_unsaved = failure(lambda: run_wai_font_add(font, ["B"], "owl", [Path(args["svg"])], Path(args["out"] + ".x")))
validation = {name: font[name].validate(True) for name in ("B", "B.bear", "B.cat")}
font.generate(args["out"])
print(json.dumps({"bear": [bear.name, bear.feature_tag, bear.salt_index], "bear_warnings": list(bear.warnings), "cat": [cat.name, cat.feature_tag, cat.salt_index],
                  "errors": errors, "unsaved": refused_unsaved, "validation": validation, "features": features(font)}))
"""


@pytest.mark.parametrize("fixture", ["quicksand", "cantarell"])
def test_import_alternate_adds_the_glyph_its_stylistic_set_and_salt(request, fixture: str, tmp_path: Path) -> None:
    font_path = request.getfixturevalue(fixture)
    svg = moved_b_svg(font_path, tmp_path / "Font.B.bear.svg")
    out = tmp_path / f"Imported{font_path.suffix}"
    found = run_fontforge(IMPORT, {"font": str(font_path), "svg": str(svg), "out": str(out)}, tmp_path)
    bear_set, cat_set = found["bear"][1], found["cat"][1]
    # Cantarell's ccmp rules name B, which FontForge's Python cannot edit: the notice says so.
    assert [w.split(" name ")[0] for w in found["bear_warnings"]] == (
        ["Cantarell-Regular.otf: the contextual lookups 'ccmp' Glyph Composition/Decomposition in Latin lookup 2"]
        if fixture == "cantarell" else [])
    # Cantarell's own salt (l -> l.ss01) keeps salt=1, where B stays B; ours follow it, as `wai-font add` gives them.
    first = 2 if fixture == "cantarell" else 1
    assert found["bear"] == ["B.bear", bear_set, first] and found["cat"] == ["B.cat", cat_set, first + 1]
    assert bear_set.startswith("ss") and cat_set.startswith("ss") and bear_set < cat_set
    # FontForge's lookups: one single substitution per set, one alternate lookup under salt holding both.
    kinds = {tag: kind for kind, tags in found["features"].values() for tag in tags}
    assert kinds[bear_set] == kinds[cat_set] == "gsub_single" and "gsub_alternate" in [
        kind for kind, tags in found["features"].values() if "salt" in tags]
    # FontForge's validation: the alternates are flagged exactly as their base.
    # All of FontForge's glyph checks, not only the outline ones (integral points, 0x80000, included): the
    # alternates raise none their base does not (Cantarell's B has a hinting flag, 0x100000; ours have no hints).
    validation = found["validation"]
    assert validation["B.bear"] & ~validation["B"] == validation["B.cat"] & ~validation["B"] == 0, validation
    assert flags(validation["B.bear"]) == flags(validation["B.cat"]) == flags(validation["B"]), validation
    # Bad input is one WaiFontError line each; a font with unsaved changes is not handed to wai-font add.
    (taken, taken_message), (missing, missing_message) = found["errors"]
    assert taken == "GlyphError" and "already has a glyph 'B.bear'" in taken_message
    assert missing == "GlyphError" and "no glyph 'notaglyph'" in missing_message
    assert found["unsaved"][0] == "InputFontError" and "has changes FontForge has not saved" in found["unsaved"][1]

    passed, report = ots_passes(out, tmp_path)
    assert passed, report
    assert shape_names(out, "Bear")[0] == "B"
    assert shape_names(out, "Bear", {bear_set: True})[0] == "B.bear"
    assert shape_names(out, "Bear", {cat_set: True})[0] == "B.cat"
    assert shape_names(out, "Bear", {"salt": first})[0] == "B.bear"
    assert shape_names(out, "Bear", {"salt": first + 1})[0] == "B.cat"
    if fixture == "cantarell":  # text with salt on shapes as it did in the font
        for text in ("Bear", "label"):
            assert shape_names(out, text, {"salt": 1}) == shape_names(font_path, text, {"salt": 1})
    ttfont = TTFont(out)
    if "aalt" in {r.FeatureTag for r in TTFont(font_path)["GSUB"].table.FeatureList.FeatureRecord}:
        # Cantarell has aalt: FontForge rebuilt it (in its own order), and glyph palettes list both alternates.
        # B itself is among them, as it stands in first in the salt list (FontForge's rebuild orders them its way).
        assert {shape_names(out, "Bear", {"aalt": index})[0] for index in (1, 2, 3)} == {"B", "B.bear", "B.cat"}
    names = {r.FeatureTag: ttfont["name"].getDebugName(r.Feature.FeatureParams.UINameID)
             for r in ttfont["GSUB"].table.FeatureList.FeatureRecord if r.FeatureTag in (bear_set, cat_set)}
    assert names == {bear_set: "bear", cat_set: "cat"}
    # The outline is the SVG's, in font units, as wai-font add reads it.
    drawn = np.concatenate(clean_outline(read_glyph_svg(svg, open_font(font_path).metrics.ascender)))
    pen = BoundsPen(ttfont.getGlyphSet())
    ttfont.getGlyphSet()["B.bear"].draw(pen)
    assert np.allclose(pen.bounds, [*drawn.min(axis=0), *drawn.max(axis=0)], atol=1.5), (pen.bounds, drawn.min(0), drawn.max(0))
    assert ttfont["hmtx"]["B.bear"][0] == ttfont["hmtx"]["B"][0]


ADD_AND_REOPEN = """
source = fontforge.open(args["font"])
source_validation = source.validate(True)
summary = run_wai_font_add(source, ["B"], "bear", [Path(args["svg"])], Path(args["out"]), executable=args["wai_font"])
font = fontforge.open(args["out"])
font.generateFeatureFile(args["fea"])
validation = {"font": font.validate(True), "source": source_validation,
              "B": font["B"].validate(True), "B.bear": font["B.bear"].validate(True)}
font.generate(args["regenerated"])
print(json.dumps({"summary": summary, "has": "B.bear" in font, "features": features(font), "validation": validation,
                  "width": [font["B"].width, font["B.bear"].width]}))
"""


def test_fontforge_opens_a_wai_font_add_output_sees_the_alternate_and_regenerates_it(quicksand: Path, tmp_path: Path) -> None:
    svg = moved_b_svg(quicksand, tmp_path / "Quicksand.B.bear.svg")
    args = {"font": str(quicksand), "svg": str(svg), "out": str(tmp_path / "Bear.ttf"), "fea": str(tmp_path / "seen.fea"),
            "regenerated": str(tmp_path / "Regenerated.ttf"), "wai_font": WAI_FONT}
    found = run_fontforge(ADD_AND_REOPEN, args, tmp_path)
    assert found["summary"].splitlines()[1].split() == ["B", "->", "B.bear", "(ss01", "'bear',", "salt", "1)"]
    assert found["has"] and found["width"][0] == found["width"][1]
    kinds = {tag: kind for kind, tags in found["features"].values() for tag in tags}
    assert kinds["ss01"] == "gsub_single" and kinds["salt"] == "gsub_alternate"
    seen = (tmp_path / "seen.fea").read_text()  # the features as FontForge understood them
    ss01 = seen[seen.index("feature ss01 {"):seen.index("} ss01;")]
    assert 'name 3 1 0x409 "bear";' in ss01
    # FontForge's validation of the wai-font output: the same flags as the input, the alternate as its base.
    validation = found["validation"]
    assert validation["font"] == validation["source"], validation
    assert flags(validation["B.bear"]) == flags(validation["B"])
    regenerated = tmp_path / "Regenerated.ttf"
    passed, report = ots_passes(regenerated, tmp_path)
    assert passed, report
    assert shape_names(regenerated, "Bear", {"ss01": True})[0] == "B.bear"
    assert shape_names(regenerated, "Bear", {"salt": 1})[0] == "B.bear"


DISCOVERY = """
import wai_font.fontforge_plugin as plugin
registered = []
fontforge.registerMenuItem = lambda *item: registered.append(item)
plugin.fontforge_plugin_init()
font = fontforge.open(args["font"])
info = [(p["name"], p["module_name"]) for p in fontforge.getPluginInfo()]
print(json.dumps({"info": info, "items": [[i[3], i[5], i[6], i[0].__name__] for i in registered],
                  "enabled": [bool(i[1](None, font)) for i in registered if i[1] is not None]}))
"""


def test_fontforge_discovers_the_plugin_and_it_registers_two_menu_items(quicksand: Path, tmp_path: Path) -> None:
    found = run_fontforge(DISCOVERY, {"font": str(quicksand)}, tmp_path)
    # The fontforge_plugin entry point of pyproject.toml, as FontForge's discovery reads it.
    assert ["wai-font", "wai_font.fontforge_plugin"] in found["info"]
    assert found["items"] == [["Font", "wai-font", "Import alternate SVG...", "_import_menu"],
                              ["Font", "wai-font", "Run wai-font add...", "_add_menu"]]
    assert found["enabled"] == [True]  # Run wai-font add is offered for a font file wai-font reads


NO_COMMAND = """
import os
os.environ["PATH"] = "/usr/bin:/bin"  # FontForge started without the environment wai-font is installed in
source = fontforge.open(args["font"])
print(json.dumps({"error": failure(lambda: wai_font_add_command(source, ["B"], "bear", [Path(args["svg"])],
                                                                Path(args["out"])))}))
"""


def test_without_the_command_on_path_the_plugin_says_how_to_start_fontforge(quicksand: Path, tmp_path: Path) -> None:
    """Issue 21: the plugin's error said `pip install wai-font`, which is not published (and PEP 668 refuses)."""
    svg = moved_b_svg(quicksand, tmp_path / "Quicksand.B.bear.svg")
    found = run_fontforge(NO_COMMAND, {"font": str(quicksand), "svg": str(svg), "out": str(tmp_path / "o.ttf")}, tmp_path)
    said = ("The wai-font command is not on PATH; start FontForge with the bin folder of the environment wai-font is "
            "installed in on PATH (pip install -e . in a wai-font checkout (once published: pip install wai-font); "
            "docs/toolchain.md, FontForge).")
    assert found["error"] == ["OutputError", said]
    toolchain = (ROOT / "docs" / "toolchain.md").read_text()
    assert "/usr/bin/python3 -m venv --system-site-packages ~/.local/share/wai-font-fontforge" in toolchain


KERNED = """
font = fontforge.open(args["font"])
done = [import_alternate(font, Path(svg), glyph, "bear") for glyph, svg in args["svgs"]]
font.generate(args["out"])
print(json.dumps({"warnings": [list(d.warnings) for d in done], "tags": [d.feature_tag for d in done]}))
"""


def test_import_alternate_keeps_the_bases_kerning_marks_and_classes(quicksand: Path, tmp_path: Path) -> None:
    """Issue 21: B.bear imported by the plugin kerned like nothing (B.bear V: 651 where B V is 643); add kept it.

    Quicksand kerns B by class (B first) and V both by class and by pairs (nine glyphs kern before V),
    and both take marks: every pair and mark position of the alternate with ss01 is its base's.
    """
    svgs = []
    for glyph in ("B", "V"):
        svg = tmp_path / f"Quicksand.{glyph}.bear.svg"
        font = open_font(quicksand)
        base = read_glyph(font, glyph)
        svg.write_text(glyph_svg([np.asarray(c) * [0.9, 1.0] + [25.0, 0.0] for c in base.contours],
                                 ascender=font.metrics.ascender, descender=font.metrics.descender,
                                 advance=base.advance, name=f"{glyph}.bear"))
        svgs.append([glyph, str(svg)])
    out = tmp_path / "Kerned.ttf"
    found = run_fontforge(KERNED, {"font": str(quicksand), "svgs": svgs, "out": str(out)}, tmp_path)
    assert found == {"warnings": [[], []], "tags": ["ss01", "ss02"]}  # one set per import
    on = {"ss01": True, "ss02": True}
    assert [glyph[:2] for glyph in shape(out, "BV", on)] == [("B.bear", 643), ("V.bear", 665)]
    assert [glyph[:2] for glyph in shape(quicksand, "BV")] == [("B", 643), ("V", 665)]
    assert shape(out, "AV", on)[0][1] == shape(quicksand, "AV")[0][1] < 600  # a pair before V
    for glyph in ("B", "V"):
        assert kerning_mismatches(quicksand, out, glyph, on) == [], glyph
    classes = TTFont(out)["GDEF"].table.GlyphClassDef.classDefs
    assert classes["B.bear"] == classes["B"] and classes["V.bear"] == classes["V"]

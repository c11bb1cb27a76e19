"""Output kinds: the extension picks the file written, checked against the input before anything happens.

Binary fonts stay in their outline format (glyf -> .ttf, CFF -> .otf, either -> .woff/.woff2); a UFO
gives a UFO or a .ttf/.otf compiled in memory with ufo2ft. Every refusal leaves the folder untouched.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
import ufo2ft
import ufoLib2
from fontTools.ttLib import TTFont

from tests.fontio.helpers import LANGUAGES, kerning_mismatches, ots_passes, shape, shape_names, warped
from wai_font.errors import OutputError
from wai_font.fontio import check_output_kind, open_font, read_glyph, write_alternates


def _b(font) -> dict:
    return {"B": warped(read_glyph(font, "B").contours, font.metrics.units_per_em)}


@pytest.mark.parametrize(
    ("fixture", "name", "kind"),
    [
        ("quicksand", "out.ttf", "ttf"),
        ("quicksand", "OUT.TTF", "ttf"),
        ("quicksand", "out.woff", "woff"),
        ("quicksand", "out.woff2", "woff2"),
        ("cantarell", "out.otf", "otf"),
        ("cantarell", "out.woff2", "woff2"),
        ("inter_vf", "out.woff2", "woff2"),
        ("sample_ufo", "out.ufo", "ufo"),
        ("sample_ufo", "out.ttf", "ttf"),
        ("sample_ufo", "out.otf", "otf"),
    ],
)
def test_kind_follows_extension_and_input(request, tmp_path, fixture, name, kind):
    font = open_font(request.getfixturevalue(fixture))
    assert check_output_kind(font, tmp_path / name) == kind


REFUSALS = [
    ("quicksand", "out.otf", "TrueType (glyf) outlines", ".ttf, .woff or .woff2"),
    ("quicksand", "out.ufo", "does not convert outline formats", ".ttf, .woff or .woff2"),
    ("cantarell", "out.ttf", "CFF outlines", ".otf, .woff or .woff2"),
    ("cantarell", "out.ufo", "CFF outlines", ".otf, .woff or .woff2"),
    ("quicksand", "out.pdf", "extension .pdf", ".ttf, .woff or .woff2"),
    ("quicksand", "out", "no extension", ".ttf, .woff or .woff2"),
    ("sample_ufo", "out.woff2", "extension .woff2", ".ufo, .ttf or .otf"),
    ("sample_ufo", "out.pdf", "extension .pdf", ".ufo, .ttf or .otf"),
]


@pytest.mark.parametrize(("fixture", "name", "reason", "extensions"), REFUSALS)
def test_refused_outputs_name_path_and_extensions_and_write_nothing(request, tmp_path, fixture, name, reason, extensions):
    font = open_font(request.getfixturevalue(fixture))
    output = tmp_path / name
    with pytest.raises(OutputError) as caught:
        check_output_kind(font, output)
    message = str(caught.value)
    assert str(output) in message and reason in message and extensions in message
    assert len(message.splitlines()) == 1 and caught.value.exit_code == 6
    with pytest.raises(OutputError, match="name the output"):
        write_alternates(font, "bear", _b(font), output)
    assert list(tmp_path.iterdir()) == []


def test_kind_is_checked_before_the_outline(quicksand, tmp_path):
    """A wrong extension is reported even when the outline is bad, so build can call it first."""
    with pytest.raises(OutputError, match="TrueType"):
        write_alternates(open_font(quicksand), "bear", {"nope": []}, tmp_path / "x.otf")


def test_woff2_without_brotli_is_refused(quicksand, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "brotli", None)  # makes `import brotli` raise ImportError
    font = open_font(quicksand)
    with pytest.raises(OutputError, match="brotli"):
        write_alternates(font, "bear", _b(font), tmp_path / "x.woff2")
    assert check_output_kind(font, tmp_path / "x.woff") == "woff"
    assert list(tmp_path.iterdir()) == []


@pytest.fixture(scope="module")
def compiled_outputs(tmp_path_factory, sample_ufo):
    """The sample UFO with B.bear compiled to .ttf and .otf, and the original compiled the same way."""
    out = tmp_path_factory.mktemp("compiled")
    font = open_font(sample_ufo)
    outline = _b(font)
    result = {}
    for kind, compile_fn in (("ttf", ufo2ft.compileTTF), ("otf", ufo2ft.compileOTF)):
        report = write_alternates(font, "bear", outline, out / f"QuicksandSampleBear-Regular.{kind}")
        original = out / f"original.{kind}"
        compile_fn(ufoLib2.Font.open(sample_ufo)).save(original)
        result[kind] = (original, report)
    return result


@pytest.mark.parametrize("kind", ["ttf", "otf"])
def test_ufo_compiled_output_is_a_font_that_passes_ots(compiled_outputs, kind, tmp_path):
    _, report = compiled_outputs[kind]
    output = Path(report.output)
    assert output.is_file() and report.feature_tag == "ss02" and report.alternates == {"B": "B.bear"}
    ok, message = ots_passes(output, tmp_path)
    assert ok, message
    ttfont = TTFont(output)
    assert ("glyf" in ttfont) == (kind == "ttf") and ("CFF " in ttfont) == (kind == "otf")
    assert ttfont["name"].getDebugName(1) == "Quicksand Sample Bear"
    assert sorted(p.name for p in output.parent.iterdir()) == sorted(
        [f"QuicksandSampleBear-Regular.{k}" for k in compiled_outputs] + [f"original.{k}" for k in compiled_outputs]
    )


@pytest.mark.parametrize("kind", ["ttf", "otf"])
def test_ufo_compiled_output_shapes_alternate_kerns_and_keeps_features(compiled_outputs, kind):
    original, report = compiled_outputs[kind]
    output = report.output
    for language in LANGUAGES:
        assert shape_names(output, "Bear", language=language)[0] == "uni0042"
        assert shape_names(output, "Bear", {"ss02": True}, language=language) == ["uni0042.bear", "e", "a", "r"]
        assert shape_names(output, "Bear", {"salt": 1}, language=language)[0] == "uni0042.bear"
    for text, features in (("fi0", {"ss01": True}), ("fi office", {}), ("fi", {"liga": False})):
        assert shape(output, text, features) == shape(original, text, features), text
    assert shape_names(output, "fi0", {"ss01": True}) == ["uniFB01", "zero.slash"]
    assert kerning_mismatches(original, output, "B", {"ss02": True}) == []


def test_ufo_compiled_output_same_bytes(sample_ufo, tmp_path):
    font = open_font(sample_ufo)
    outline = _b(font)
    first = write_alternates(font, "bear", outline, tmp_path / "one.otf")
    second = write_alternates(font, "bear", outline, tmp_path / "two.otf")
    assert Path(first.output).read_bytes() == Path(second.output).read_bytes()


def test_ufo_that_does_not_compile_writes_nothing(sample_ufo, tmp_path):
    ufo = ufoLib2.Font.open(sample_ufo)
    ufo.features.text += "\nfeature ss09 { sub B by A; sub B by e; } ss09;\n"  # parses, does not build
    ufo.save(tmp_path / "Broken.ufo")
    font = open_font(tmp_path / "Broken.ufo")
    with pytest.raises(OutputError, match=r"ufo2ft could not compile the new UFO into .*out\.ttf.*write a \.ufo"):
        write_alternates(font, "bear", _b(font), tmp_path / "out.ttf")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["Broken.ufo"]


@pytest.mark.parametrize(
    ("fixture", "extension", "outlines"),
    [("quicksand", ".woff", "glyf"), ("quicksand", ".woff2", "glyf"), ("cantarell", ".woff2", "CFF "), ("inter_vf", ".woff2", "gvar")],
)
def test_web_font_outputs_load_sanitize_and_shape(request, tmp_path, fixture, extension, outlines):
    source = request.getfixturevalue(fixture)
    font = open_font(source)
    base = "uni0042" if fixture == "inter_vf" else "B"
    contours = warped(read_glyph(font, base).contours, font.metrics.units_per_em)
    report = write_alternates(font, "bear", {base: contours}, tmp_path / f"Bear{extension}")
    ttfont = TTFont(report.output)
    assert ttfont.flavor == extension[1:] and outlines in ttfont
    ok, message = ots_passes(Path(report.output), tmp_path)
    assert ok, message
    # OTS unpacks the web font as a browser does; HarfBuzz shapes what comes out.
    sanitized = tmp_path / f"Bear{extension}.sanitized"
    alt = f"{base}.bear"
    assert shape_names(sanitized, "Bear", {report.feature_tag: True})[0] == alt
    # Cantarell and Inter have a salt of their own that leaves B alone: ours comes after it (issue 22).
    assert report.salt_index == {base: 2 if fixture in ("cantarell", "inter_vf") else 1}
    assert shape_names(sanitized, "Bear", {"salt": report.salt_index[base]})[0] == alt
    assert shape_names(sanitized, "Bear")[0] == base
    assert kerning_mismatches(source, sanitized, "B", {report.feature_tag: True}) == []

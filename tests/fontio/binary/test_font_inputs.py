"""Inputs users have beyond .ttf/.otf: WOFF/WOFF2, collections with a face choice; the pre-flight dry run;
coordinates a binary font cannot store.

The collections and web fonts are made here from the sample fonts, as a user's build would make them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from fontTools.ttLib import TTCollection, TTFont

from tests.cli import write_outline_svg
from tests.fontio.helpers import ots_passes, shape_names, warped
from wai_font.errors import GlyphError, InputFontError, OutputError
from wai_font.fontio import inspect_font, open_font, read_glyph, write_alternates
from wai_font.fontio.binary import writer as binary_writer
from wai_font.fontio.binary.features import FeatureMerge
from wai_font_cli.main import cli


def _bear(font, base="B"):
    return {base: warped(read_glyph(font, base).contours, font.metrics.units_per_em)}


@pytest.fixture(scope="module")
def collection(tmp_path_factory, quicksand, cantarell) -> Path:
    """A .ttc of Quicksand (glyf) and Cantarell (CFF)."""
    path = tmp_path_factory.mktemp("ttc") / "Pair.ttc"
    pair = TTCollection()
    pair.fonts = [TTFont(quicksand), TTFont(cantarell)]
    pair.save(path)
    return path


@pytest.mark.parametrize("flavor", ["woff", "woff2"])
def test_web_font_input_gives_the_unwrapped_kinds(flavor, quicksand, tmp_path):
    web = TTFont(quicksand)
    web.flavor = flavor
    web.save(tmp_path / f"Quicksand-Regular.{flavor}")
    font = open_font(tmp_path / f"Quicksand-Regular.{flavor}")
    assert font.format == "ttf" and font.family == "Quicksand"
    plain = write_alternates(font, "bear", _bear(font), tmp_path / "QuicksandBear-Regular.ttf")
    wrapped = write_alternates(font, "bear", _bear(font), tmp_path / "QuicksandBear-Regular.woff2")
    assert TTFont(plain.output).flavor is None and TTFont(wrapped.output).flavor == "woff2"
    assert Path(plain.output).read_bytes()[:4] == b"\0\1\0\0"
    unwrapped = TTFont(wrapped.output)
    unwrapped.flavor = None  # HarfBuzz reads sfnt data, as a browser hands it after decoding
    unwrapped.save(tmp_path / "unwrapped.ttf")
    for output in (plain.output, wrapped.output):
        assert ots_passes(output, tmp_path)[0]
    for output in (plain.output, tmp_path / "unwrapped.ttf"):
        assert shape_names(output, "Bear", {"ss01": True})[0] == "B.bear"
    # inspect reads what add writes.
    assert [a.name for a in inspect_font(open_font(wrapped.output)).alternates] == ["B.bear"]


def test_collection_needs_a_face_and_lists_them(collection):
    with pytest.raises(InputFontError, match=r"collection of 2 fonts \(0: Quicksand Regular; 1: Cantarell.*\); choose one with --face N"):
        open_font(collection)
    with pytest.raises(InputFontError, match="has no face 5"):
        open_font(collection, 5)
    assert open_font(collection, 1).flavor == "CFF" and open_font(collection, 1).face == 1


def test_collection_face_is_written_as_one_font(collection, tmp_path):
    font = open_font(collection, 1)
    report = write_alternates(font, "bear", _bear(font), tmp_path / "CantarellBear-Regular.otf")
    output = Path(report.output)
    assert output.read_bytes()[:4] == b"OTTO"
    assert ots_passes(output, tmp_path)[0]
    assert shape_names(output, "B", {report.feature_tag: True}) == ["B.bear"]
    with pytest.raises(OutputError, match="not a collection"):
        write_alternates(font, "bear", _bear(font), tmp_path / "Pair.ttc")


def test_face_on_a_single_font_is_refused(quicksand):
    assert open_font(quicksand, 0).face is None
    with pytest.raises(InputFontError, match="single font, not a collection"):
        open_font(quicksand, 1)


def test_cli_face_option(collection, quicksand, tmp_path):
    svg = write_outline_svg(quicksand, "B", tmp_path / "B.svg")
    runner = CliRunner()
    refused = runner.invoke(cli, ["add", str(collection), "--glyph", "B", "--concept", "bear", "--outline", str(svg)])
    assert refused.exit_code == 3 and refused.stdout == ""
    assert refused.stderr.count("\n") == 1 and refused.stderr.startswith("error: ") and "--face N" in refused.stderr
    added = runner.invoke(cli, ["add", str(collection), "--face", "0", "--glyph", "B", "--concept", "bear",
                                "--outline", str(svg), "-o", str(tmp_path / "QB.ttf")])
    assert added.exit_code == 0, added.output
    assert shape_names(tmp_path / "QB.ttf", "B", {"ss01": True}) == ["B.bear"]
    shown = runner.invoke(cli, ["inspect", str(collection), "--face", "1"])
    assert shown.exit_code == 0 and "format:      otf (CFF)" in shown.stdout


def test_dry_run_compiles_and_writes_nothing(quicksand, tmp_path):
    font = open_font(quicksand)
    report = write_alternates(font, "bear", _bear(font), tmp_path / "Bear.ttf", dry_run=True)
    assert report.alternates == {"B": "B.bear"} and report.feature_tag == "ss01"
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(OutputError, match="is the input font"):
        write_alternates(font, "bear", _bear(font), quicksand, dry_run=True)


def test_dry_run_reports_a_compile_failure(quicksand, tmp_path, monkeypatch):
    font = open_font(quicksand)

    def unsaveable(ttfont, pairs):
        ttfont["hmtx"].metrics["B.bear"] = (70000, 0)  # an advance hmtx cannot hold
        return []

    monkeypatch.setattr(binary_writer, "inherit_positioning", unsaveable)
    with pytest.raises(OutputError, match="Could not compile"):
        write_alternates(font, "bear", _bear(font), tmp_path / "Bear.ttf", dry_run=True)
    assert list(tmp_path.iterdir()) == []


def test_reachability_warnings_reach_the_report(quicksand, tmp_path, monkeypatch):
    real = binary_writer.add_alternate_features

    def with_warning(ttfont, names, concept, **keywords):
        merge = real(ttfont, names, concept, **keywords)
        return FeatureMerge(merge.feature_tag, merge.salt_index, warnings=("B.bear is replaced by something first.",))

    monkeypatch.setattr(binary_writer, "add_alternate_features", with_warning)
    font = open_font(quicksand)
    report = write_alternates(font, "bear", _bear(font), tmp_path / "Bear.ttf")
    assert "B.bear is replaced by something first." in report.warnings


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf, 1e300, 32767.6, -40000.0])
def test_coordinates_a_font_cannot_store_are_refused(value, quicksand, tmp_path):
    font = open_font(quicksand)
    contours = _bear(font)["B"]
    contours[0] = contours[0].copy()
    contours[0][4, 1] = value
    with pytest.raises(GlyphError, match=r"coordinate a font cannot store .*-32768 to 32767") as caught:
        write_alternates(font, "bear", {"B": contours}, tmp_path / "Bear.ttf")
    assert "\n" not in str(caught.value) and "optimiser" not in str(caught.value)
    assert list(tmp_path.iterdir()) == []


def test_largest_storable_coordinate_is_written(quicksand, tmp_path):
    font = open_font(quicksand)
    square = np.array([[0, 0], [0, 100], [0, 200], [0, 32767], [100, 32767], [200, 32767],
                       [300, 32767], [300, 200], [300, 100], [300, 0], [200, 0], [100, 0]], float)
    report = write_alternates(font, "tall", {"B": [square]}, tmp_path / "Tall.ttf")
    assert TTFont(report.output)["glyf"]["B.tall"].yMax == 32767

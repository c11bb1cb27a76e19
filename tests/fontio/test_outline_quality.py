"""What a type designer sees in a written alternate: lines kept as lines, points at extrema, integer
coordinates, no tiny segments, in TrueType and CFF outputs and through ``wai-font add``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from fontTools.misc.bezierTools import calcCubicBounds, calcQuadraticBounds
from fontTools.pens.basePen import decomposeQuadraticSegment
from fontTools.pens.recordingPen import RecordingPen
from fontTools.ttLib import TTFont

from tests.cli import write_outline_svg
from wai_font.fontio import open_font, read_glyph, write_alternates
from wai_font.fontio.segments import is_line
from wai_font.geometry import drop_degenerate_segments, split_at_extrema
from wai_font_cli.main import cli


def sheared(contours, units_per_em: int, amplitude: float = 0.03) -> list[np.ndarray]:
    """A smooth warp that bends vertical stems and keeps every horizontal line straight and level."""
    return [np.stack([c[:, 0] + amplitude * units_per_em * np.sin(2 * np.pi * c[:, 1] / units_per_em), c[:, 1]], axis=1)
            for c in contours]


def jittered(contours, amount: float = 0.3) -> list[np.ndarray]:
    """Handles moved by up to ``amount`` units, as the optimiser leaves them: a straight stem is then
    only nearly straight, which skia's simplify no longer turns into a line by itself."""
    rng = np.random.default_rng(0)
    result = []
    for contour in contours:
        moved = contour.copy()
        handles = np.arange(len(moved)) % 3 != 0
        moved[handles] += rng.uniform(-amount, amount, (int(handles.sum()), 2))
        result.append(moved)
    return result


def recorded(path: Path, glyph: str) -> list[tuple[str, tuple]]:
    pen = RecordingPen()
    TTFont(path).getGlyphSet()[glyph].draw(pen)
    return pen.value


def pieces(path: Path, glyph: str) -> list[tuple[str, np.ndarray]]:
    """Every drawn segment as ``(kind, points)``; TrueType qCurveTo runs split at their implied on-curve points."""
    result, current, start = [], None, None
    for op, args in recorded(path, glyph):
        match op:
            case "moveTo":
                current = start = args[0]
            case "lineTo":
                result.append(("line", np.array([current, args[0]], float)))
                current = args[0]
            case "curveTo":
                result.append(("cubic", np.array([current, *args], float)))
                current = args[-1]
            case "qCurveTo":
                for control, end in decomposeQuadraticSegment(args):
                    result.append(("quad", np.array([current, control, end], float)))
                    current = end
            case "closePath" | "endPath":
                if current != start:
                    result.append(("line", np.array([current, start], float)))
    return result


def overshoot(kind: str, points: np.ndarray) -> float:
    """How far a curve piece reaches past the box of its two end points."""
    if kind == "line":
        return 0.0
    bounds = calcQuadraticBounds(*map(tuple, points)) if kind == "quad" else calcCubicBounds(*map(tuple, points))
    low, high = np.minimum(points[0], points[-1]), np.maximum(points[0], points[-1])
    return float(max(low[0] - bounds[0], low[1] - bounds[1], bounds[2] - high[0], bounds[3] - high[1]))


def horizontal_lines(segments) -> list[tuple[float, float]]:
    """``(y, length)`` of each horizontal line, sorted."""
    return sorted((p[0, 1], abs(p[1, 0] - p[0, 0])) for kind, p in segments if kind == "line" and p[0, 1] == p[1, 1])


def assert_designer_clean(path: Path, glyph: str) -> None:
    stored = np.array([point for _, args in recorded(path, glyph) for point in args if point is not None], float)
    assert np.array_equal(stored, np.rint(stored)), "coordinates must be integers"
    segments = pieces(path, glyph)
    assert max(overshoot(kind, p) for kind, p in segments) <= 1.0, "a curve piece has an extremum between its points"
    assert min(np.hypot(*(p[-1] - p[0])) for _, p in segments) >= 1.0, "a segment is shorter than one unit"


@pytest.fixture(scope="module", params=["Quicksand-Regular.ttf", "Cantarell-Regular.otf"])
def written(request, tmp_path_factory, quicksand, cantarell):
    """(base font, written alternate cleaned, written alternate as the optimiser left it)."""
    source = {"Quicksand-Regular.ttf": quicksand, "Cantarell-Regular.otf": cantarell}[request.param]
    font = open_font(source)
    warped = jittered(sheared(read_glyph(font, "B").contours, font.metrics.units_per_em))
    out = tmp_path_factory.mktemp("quality")
    clean = write_alternates(font, "bear", {"B": split_at_extrema(drop_degenerate_segments(warped))}, out / f"clean{source.suffix}")
    raw = write_alternates(font, "bear", {"B": warped}, out / f"raw{source.suffix}")
    return source, Path(clean.output), Path(raw.output)


def test_is_line():
    p0, p1 = np.array([0.0, 0.0]), np.array([300.0, 0.0])
    assert is_line(p0, np.array([100.0, 0.0]), np.array([200.0, 0.0]), p1)
    assert is_line(p0, np.array([100.0, 0.4]), np.array([200.0, -0.4]), p1)
    assert not is_line(p0, np.array([100.0, 0.6]), np.array([200.0, 0.0]), p1)
    assert not is_line(p0, np.array([100.0, 0.0]), np.array([310.0, 0.0]), p1)  # doubles back past the end
    assert is_line(p0, p0.copy(), p1.copy(), p1)  # handles on the end points
    assert is_line(p0, p0.copy(), p0.copy(), p0.copy()) and not is_line(p0, np.array([0.0, 3.0]), p0.copy(), p0.copy())


def test_straight_lines_stay_lines(written):
    source, clean, raw = written
    base = pieces(source, "B")
    # The shear keeps every horizontal line of B straight at its height and length: each is a line again.
    stems = horizontal_lines(base)
    assert len(stems) == 6
    for output in (clean, raw):
        lines = horizontal_lines(pieces(output, "B.bear"))
        for y, length in stems:
            assert any(line_y == y and line_length >= length - 10 for line_y, line_length in lines), f"no line at y={y}"


def test_no_off_curve_point_on_a_straight_stem(written):
    source, clean, raw = written
    stems = [p for kind, p in pieces(source, "B") if kind == "line" and p[0, 1] == p[1, 1]]
    for output in (clean, raw):
        off_curve = np.array([h for kind, p in pieces(output, "B.bear") if kind != "line" for h in p[1:-1]])
        for stem in stems:
            # The shear moved the stem sideways by the same amount everywhere; no handle may sit on it.
            on_height = off_curve[np.abs(off_curve[:, 1] - stem[0, 1]) < 0.5]
            shift = 0.03 * 1000 * np.sin(2 * np.pi * stem[0, 1] / 1000)
            low, high = sorted(stem[:, 0] + shift)
            assert not np.any((on_height[:, 0] > low + 1) & (on_height[:, 0] < high - 1)), f"handle on the line at y={stem[0, 1]}"


def test_cff_uses_line_operators(written):
    source, clean, _ = written
    if source.suffix != ".otf":
        pytest.skip("TrueType outlines have no line operators")
    font = TTFont(clean)
    char_string = font["CFF "].cff.topDictIndex[0].CharStrings["B.bear"]
    char_string.decompile()
    assert {"rlineto", "hlineto", "vlineto"} & set(op for op in char_string.program if isinstance(op, str))


def test_cleaned_alternate_is_designer_clean(written):
    _, clean, raw = written
    assert_designer_clean(clean, "B.bear")
    if raw.suffix == ".ttf":
        # The TrueType writer's quadratic conversion gives every extremum inside a curve a point of its own
        # (what FontForge's validation asks), so even the uncleaned alternate is clean there.
        assert_designer_clean(raw, "B.bear")
    else:
        # Without the cleanup the warped bowls have extrema between their points: the check above bites.
        assert max(overshoot(kind, p) for kind, p in pieces(raw, "B.bear")) > 3.0


def test_add_cleans_an_edited_svg(tmp_path, quicksand):
    svg = write_outline_svg(quicksand, "B", tmp_path / "B.bear.svg")
    output = tmp_path / "out.ttf"
    result = CliRunner().invoke(cli, ["add", str(quicksand), "--glyph", "B", "--concept", "bear", "--outline", str(svg),
                                      "-o", str(output)], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    assert_designer_clean(output, "B.bear")

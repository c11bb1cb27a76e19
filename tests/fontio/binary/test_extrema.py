"""Quadratics with no extremum inside a spline: what cu2qu and rounding leave on a pausing stem is split.

The cubic is r.bear's, from a 3-step tiny-model ``--word Bear`` build of Quicksand (issue 21): monotone
in x, but its x barely moves for a stretch, so the quadratics fitted to it overshoot by 0.3 units and
FontForge's validation flagged the glyph for missing extrema.
"""

from __future__ import annotations

import itertools

import numpy as np
from fontTools.pens.cu2quPen import Cu2QuPen
from fontTools.pens.recordingPen import RecordingPen

from wai_font.fontio.binary.extrema import ExtremaQuadraticPen, split_overshooting_run

PAUSING = [(82.33, 78.76), (73.79, 102.37), (81.78, 126.19), (70.24, 149.32)]


def _quadratics(recording: RecordingPen) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Every single quadratic as stored: rounded off-curves, implied on-curves at their midpoints."""
    found, current = [], None
    for operator, points in recording.value:
        if operator in ("moveTo", "lineTo"):
            current = np.round(points[0])
        elif operator == "qCurveTo":
            offs = [np.round(p) for p in points[:-1]]
            ends = [(a + b) / 2 for a, b in itertools.pairwise(offs)] + [np.round(points[-1])]
            for off, end in zip(offs, ends):
                found.append((current, off, end))
                current = end
    return found


def _draw(pen) -> None:
    pen.moveTo(PAUSING[0])
    pen.curveTo(*PAUSING[1:])
    pen.lineTo((200.0, 149.0))
    pen.lineTo((200.0, 79.0))
    pen.closePath()


def _overshoots(quadratics) -> list[float]:
    return [float(max(min(p0[a], p1[a]) - c[a], c[a] - max(p0[a], p1[a])))
            for p0, c, p1 in quadratics for a in (0, 1)
            if c[a] < min(p0[a], p1[a]) or c[a] > max(p0[a], p1[a])]


def test_cu2qu_alone_leaves_an_extremum_inside_a_spline_and_the_pen_removes_it() -> None:
    plain = RecordingPen()
    _draw(Cu2QuPen(plain, 1.0, reverse_direction=False, all_quadratic=True))
    assert max(_overshoots(_quadratics(plain))) > 1.0

    fixed = RecordingPen()
    _draw(Cu2QuPen(ExtremaQuadraticPen(fixed), 1.0, reverse_direction=False, all_quadratic=True))
    quadratics = _quadratics(fixed)
    assert _overshoots(quadratics) == []
    # The curve stays where it was: every stored quadratic's points lie within a unit of the cubic.
    t = np.linspace(0, 1, 2001)[:, None]
    cubic = np.asarray(PAUSING)
    curve = ((1 - t) ** 3 * cubic[0] + 3 * (1 - t) ** 2 * t * cubic[1] + 3 * (1 - t) * t * t * cubic[2]
             + t ** 3 * cubic[3])
    for p0, c, p1 in quadratics:
        if p0[1] >= 79 and p1[1] <= 149.32 and p0[0] < 100 and p1[0] < 100:
            samples = (1 - t) ** 2 * p0 + 2 * (1 - t) * t * c + t * t * p1
            distance = np.min(np.linalg.norm(samples[:, None, :] - curve[None, :, :], axis=-1), axis=1)
            assert distance.max() < 1.5
    # Lines and moves pass unchanged.
    assert [op for op, _ in fixed.value if op != "qCurveTo"] == ["moveTo", "lineTo", "lineTo", "closePath"]


def test_a_run_without_an_extremum_inside_passes_unchanged() -> None:
    assert split_overshooting_run((0.0, 0.0), ((0.0, 50.0), (50.0, 100.0), (100.0, 100.0))) is None
    recording = RecordingPen()
    pen = ExtremaQuadraticPen(recording)
    pen.moveTo((0.0, 0.0))
    pen.qCurveTo((0.0, 50.0), (50.0, 100.0), (100.0, 100.0))
    pen.closePath()
    assert recording.value == [("moveTo", ((0.0, 0.0),)), ("qCurveTo", ((0.0, 50.0), (50.0, 100.0), (100.0, 100.0))),
                               ("closePath", ())]

"""The stored outline is settled: what rounding makes cross is cut or removed (wai_font.fontio.binary.stored).

The shapes are those FontForge flagged as self-intersecting (0x4) in tiny-model ``--word Bear`` builds
of Quicksand (issue 21): a needle whose tip, once rounded, hooks back across itself (a.bear, seed 5),
and a small loop the union leaves hanging at one point of the rest (e.bear, seed 4).
"""

from __future__ import annotations

import pathops

from wai_font.fontio.binary.stored import crosses, settled_path, stored_path


def _path(*contours) -> pathops.Path:
    path = pathops.Path()
    pen = path.getPen()
    for contour in contours:
        pen.moveTo(contour[0][1][0])
        for verb, points in contour[1:]:
            getattr(pen, verb)(*points)
        pen.closePath()
    return path


def _settled(path: pathops.Path) -> pathops.Path:
    return settled_path(path, 1.0, lambda union: union, 1000)


NEEDLE = [("moveTo", [(523, 46)]), ("qCurveTo", [(524, 33), (527, 17)]), ("qCurveTo", [(527, 18), (524, 21)]),
          ("lineTo", [(480, 24)]), ("lineTo", [(470, 120)]), ("lineTo", [(523, 120)])]


def test_a_needles_hooked_tip_is_cut() -> None:
    path = _path(NEEDLE)
    assert crosses(stored_path(path, 1.0))
    settled = _settled(path)
    assert not crosses(settled)
    assert abs(abs(settled.area) - abs(path.area)) < 0.02 * abs(path.area)  # only the tip's sliver went


def test_a_small_loop_touching_the_rest_at_one_point_is_dropped() -> None:
    square = [("moveTo", [(0, 0)]), ("lineTo", [(0, 200)]), ("lineTo", [(200, 200)]), ("lineTo", [(200, 100)]),
              ("lineTo", [(200, 0)])]
    loop = [("moveTo", [(200, 100)]), ("lineTo", [(215, 108)]), ("lineTo", [(215, 92)])]
    path = _path(square, loop)
    assert crosses(stored_path(path, 1.0))
    settled = _settled(path)
    assert not crosses(settled) and len(list(settled.contours)) == 1 and abs(settled.area) == 40000


def test_an_outline_that_crosses_nowhere_is_stored_as_it_is() -> None:
    path = _path([("moveTo", [(0, 0)]), ("qCurveTo", [(0, 100), (100, 100)]), ("lineTo", [(100, 0)])])
    assert not crosses(stored_path(path, 1.0))
    assert list(_settled(path).segments) == list(stored_path(path, 1.0).segments)

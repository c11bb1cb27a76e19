"""Outline simplification: fewer cubic segments, the drawing kept within a tolerance.

The optimiser works on a subdivided outline (the paper's point counts: 120 points for a B whose
drawing has 40 or so), and every piece of it moves a little on its own. Written as they are, the
alternates carry 2 to 2.5 times the points of their base glyphs, which makes a designer's touch-up
slow. :func:`simplify_contours` joins runs of consecutive curve segments into one cubic wherever one
cubic draws the run to within ``tolerance`` font units, the way a designer would redraw it:

* A run keeps its two end points and the directions of its end tangents, so the joints with the
  neighbouring segments stay exactly as smooth (or as sharp) as they were.
* The two handle lengths are the least-squares fit to points sampled along the run, starting from
  chord-length parameters and refined by moving each sample's parameter to its nearest point on the
  fit (the classic construction of curve-fitting tools). The fit is accepted when
  every sample of the run lies within ``tolerance`` of the new cubic and every sample of the new cubic
  within ``tolerance`` of the run (distances to densely flattened polylines), and its handles point
  forward along the tangents.
* Corners stay corners: a run never crosses a joint whose tangents turn by more than
  :data:`CORNER_DEGREES` (with tiny segments a fit could round a corner off within the tolerance).
* Lines are never merged into curves (:func:`wai_font.fontio.segments.is_line`); straight runs are
  :func:`wai_font.geometry.cleanup.merge_collinear_lines`' job.
* Runs grow greedily from each contour's start point; a failed extension starts the next run there, so
  a contour of ``k`` segments costs at most ``2k`` fits, each over at most :data:`MAX_RUN` segments.

Run it before :func:`wai_font.geometry.cleanup.split_at_extrema`, which puts on-curve points back at
the extrema of the merged curves.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from wai_font.fontio.segments import cubic_segments, is_line
from wai_font.geometry.cleanup import level_extremum_handles, split_at_extrema

MAX_RUN = 12
"""Most segments one merged cubic may replace (bounds each fit's cost)."""
MAX_SEGMENTS = 4000
"""Outlines with more segments than this are returned as they are: at most ``2 * MAX_SEGMENTS`` fits
(about 0.5 ms each) keep the cost of a hostile 65,535-point outline to seconds; a glyph a designer
draws has a few hundred."""
_SAMPLES = 12
"""Samples per original segment in a fit."""
_CHECK_SAMPLES = 48
"""Samples of a fitted cubic checked against the run."""
_REFITS = 4
"""Rounds of reparameterisation and refitting per fit."""
CORNER_DEGREES = 15.0
"""A joint whose two tangents differ by more than this is a corner: runs never cross it."""


def _bezier(controls: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Points of one cubic ``(4, 2)`` at parameters ``t`` ``(n,)`` -> ``(n, 2)``."""
    s = 1.0 - t
    weights = np.stack([s**3, 3 * s * s * t, 3 * s * t * t, t**3], axis=1)
    return weights @ controls


def _run_samples(segments: np.ndarray) -> np.ndarray:
    """Points along a run of cubics ``(m, 4, 2)``, both ends included -> ``(m * _SAMPLES + 1, 2)``."""
    t = np.arange(_SAMPLES) / _SAMPLES
    points = [_bezier(controls, t) for controls in segments]
    return np.concatenate(points + [segments[-1, 3:4]])


def _distances_to_polyline(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Distance of each point ``(n, 2)`` to the open polyline ``(m, 2)`` -> ``(n,)``."""
    a, b = polyline[:-1], polyline[1:]
    d = b - a
    length2 = np.maximum((d * d).sum(axis=1), 1e-300)
    u = np.clip(((points[:, None, :] - a[None]) * d[None]).sum(axis=2) / length2, 0.0, 1.0)
    nearest = a[None] + u[..., None] * d[None]
    return np.sqrt(((points[:, None, :] - nearest) ** 2).sum(axis=2)).min(axis=1)


def _unit(vector: np.ndarray) -> np.ndarray | None:
    norm = float(np.hypot(vector[0], vector[1]))
    return vector / norm if norm > 1e-9 else None


def _leaving(controls: np.ndarray) -> np.ndarray | None:
    """Unit tangent leaving a cubic's start (from the first control point that differs from it)."""
    return next((t for t in (_unit(controls[i] - controls[0]) for i in (1, 2, 3)) if t is not None), None)


def _arriving(controls: np.ndarray) -> np.ndarray | None:
    """Unit tangent arriving at a cubic's end."""
    return next((t for t in (_unit(controls[3] - controls[i]) for i in (2, 1, 0)) if t is not None), None)


def _end_tangents(segments: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Unit tangent leaving the run's start and unit vector from its end back along the curve."""
    start, end = _leaving(segments[0]), _arriving(segments[-1])
    return None if start is None or end is None else (start, -end)


def _handles(samples: np.ndarray, t: np.ndarray, tangents: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """The cubic with the samples' end points and the given end tangents whose handle lengths fit best.

    ``B(t) = (b0 + b1) p0 + (b2 + b3) p3 + a1 b1 start_tangent + a2 b2 end_tangent`` is linear in the
    handle lengths ``a1, a2``: one 2-unknown least-squares solve.
    """
    start_tangent, end_tangent = tangents
    p0, p3 = samples[0], samples[-1]
    s = 1.0 - t
    b0, b1, b2, b3 = s**3, 3 * s * s * t, 3 * s * t * t, t**3
    residual = samples - np.outer(b0 + b1, p0) - np.outer(b2 + b3, p3)
    basis = np.stack([np.outer(b1, start_tangent), np.outer(b2, end_tangent)], axis=-1).reshape(-1, 2)
    (a1, a2), *_ = np.linalg.lstsq(basis, residual.reshape(-1), rcond=None)
    return np.stack([p0, p0 + a1 * start_tangent, p3 + a2 * end_tangent, p3])


def _reparameterized(controls: np.ndarray, samples: np.ndarray, t: np.ndarray) -> np.ndarray:
    """One Newton step per sample towards the parameter of its nearest point on the cubic."""
    s = 1.0 - t
    point = _bezier(controls, t)
    d1 = 3 * (np.outer(s * s, controls[1] - controls[0]) + np.outer(2 * s * t, controls[2] - controls[1])
              + np.outer(t * t, controls[3] - controls[2]))
    d2 = 6 * (np.outer(s, controls[2] - 2 * controls[1] + controls[0]) + np.outer(t, controls[3] - 2 * controls[2] + controls[1]))
    offset = point - samples
    numerator = (offset * d1).sum(axis=1)
    denominator = (d1 * d1).sum(axis=1) + (offset * d2).sum(axis=1)
    step = np.divide(numerator, denominator, out=np.zeros_like(t), where=np.abs(denominator) > 1e-12)
    moved = np.clip(t - step, 0.0, 1.0)
    moved[0], moved[-1] = 0.0, 1.0
    return np.maximum.accumulate(moved)


def fit_run(segments: np.ndarray, tolerance: float) -> np.ndarray | None:
    """One cubic that draws the run of cubics within ``tolerance``, or None where none fits.

    The samples start at their chord-length parameters; each of :data:`_REFITS` rounds moves every
    sample's parameter to its nearest point on the current fit (Newton) and fits the handles again, so
    exact pieces of one cubic give that cubic back.

    Shape:
        segments ``(m, 4, 2)`` -> controls ``(4, 2)``.
    """
    tangents = _end_tangents(segments)
    if tangents is None:
        return None
    samples = _run_samples(segments)
    steps = np.hypot(*np.diff(samples, axis=0).T)
    total = float(steps.sum())
    if total <= 0.0:
        return None
    t = np.concatenate([[0.0], np.cumsum(steps) / total])
    controls = _handles(samples, t, tangents)
    for _ in range(_REFITS):
        t = _reparameterized(controls, samples, t)
        controls = _handles(samples, t, tangents)
    a1, a2 = float(np.hypot(*(controls[1] - controls[0]))), float(np.hypot(*(controls[2] - controls[3])))
    forward = (controls[1] - controls[0]) @ tangents[0] > 0 and (controls[2] - controls[3]) @ tangents[1] > 0
    if not (forward and a1 + a2 < 2.0 * total):
        return None
    fitted = _bezier(controls, np.linspace(0.0, 1.0, _CHECK_SAMPLES + 1))
    if _distances_to_polyline(fitted, samples).max() > tolerance:
        return None
    if _distances_to_polyline(samples, fitted).max() > tolerance:
        return None
    return controls


def _smooth_joints(segments: np.ndarray) -> np.ndarray:
    """Per segment, whether the joint at its start (with the segment before it) is smooth.

    Shape:
        segments ``(k, 4, 2)`` -> ``(k,)`` bool.
    """
    arriving = [_arriving(seg) for seg in segments]
    leaving = [_leaving(seg) for seg in segments]
    limit = np.cos(np.radians(CORNER_DEGREES))
    before = arriving[-1:] + arriving[:-1]
    return np.array([a is not None and b is not None and float(a @ b) >= limit for a, b in zip(before, leaving)])


def _simplify_contour(contour: np.ndarray, tolerance: float) -> np.ndarray:
    segments = cubic_segments(contour)
    smooth = _smooth_joints(segments)
    kept: list[np.ndarray] = []
    i = 0
    while i < len(segments):
        current = segments[i]
        j = i + 1
        if not is_line(*current):
            while j < len(segments) and j - i < MAX_RUN and smooth[j] and not is_line(*segments[j]):
                merged = fit_run(segments[i : j + 1], tolerance)
                if merged is None:
                    break
                current, j = merged, j + 1
        kept.append(current[:3])
        i = j
    return np.concatenate(kept, axis=0)


def simplify_contours(contours: Sequence[np.ndarray], tolerance: float) -> list[np.ndarray]:
    """Closed cubic contours with runs of curve segments merged wherever one cubic stays within ``tolerance``.

    ``tolerance`` is in the contours' units (font units); 0 returns the contours unchanged, and so does an
    outline of more than :data:`MAX_SEGMENTS` segments. Every on-curve point kept is an original one,
    the start point included.

    Shape:
        each contour: ``(3k, 2)``; returns contours ``(3k', 2)`` with ``k' <= k``.
    """
    if not tolerance >= 0.0:
        raise ValueError(f"tolerance must be 0 or more, got {tolerance}")
    contours = [np.asarray(c, dtype=np.float64) for c in contours]
    if tolerance == 0.0 or sum(len(c) // 3 for c in contours) > MAX_SEGMENTS:
        return [c.copy() for c in contours]
    return [_simplify_contour(c, tolerance) if len(c) else c.copy() for c in contours]


def simplify_outline(contours: Sequence[np.ndarray], tolerance: float) -> list[np.ndarray]:
    """A cleaned outline (:func:`~wai_font.geometry.cleanup.clean_outline`) simplified for writing:
    runs joined within ``tolerance`` (:func:`simplify_contours`), then on-curve points put back at the
    extrema of the joined curves. ``tolerance`` 0 returns the contours unchanged.

    Shape:
        each contour: ``(3k, 2)`` in font units; returns the simplified contours.
    """
    if tolerance == 0.0:
        return [np.asarray(c, dtype=np.float64).copy() for c in contours]
    return level_extremum_handles(split_at_extrema(simplify_contours(contours, tolerance)))

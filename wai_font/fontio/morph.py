"""The morph axis: what it is, which fonts can take it, and the alternate's masters along it.

``--morph-axis`` gives the font a variation axis of its own, ``MRPH`` (0 to 100, default 100), along
which only the alternates vary: at 100 each alternate is the concept drawing, at 0 the letter it was
optimised from (the subdivided base, which has the optimised outline's points, so the two interpolate
point by point), and in between the point-wise blend. With the stylistic set on, CSS
``font-variation-settings: "MRPH" 0..100`` animates the B into the bear. The default is 100 so that the
stylistic set alone shows the concept, as without the axis.

In normalised coordinates the letter sits at ``MRPH = -1``: each alternate master at location ``L`` gets
a twin at ``L + (MRPH, -1)`` holding the letter there (:func:`with_morph`), so a variable input keeps its
axes and its alternates' masters double; a static TrueType input becomes a variable font with this one
axis. Only a binary TrueType font can take the axis (:func:`check_morphable`, which a build runs before
optimising); adding it to the font's tables is the binary writer's part
(:func:`wai_font.fontio.binary.morph.add_morph_axis`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from wai_font.errors import InputFontError
from wai_font.fontio.types import FontSource, MasterOutline, VaryingOutline

if TYPE_CHECKING:
    from fontTools.ttLib import TTFont

MORPH_AXIS = "MRPH"
"""The axis tag: uppercase, so it is a private (foundry-defined) axis under OpenType's registration rules."""


MORPH_RANGE = (0.0, 100.0, 100.0)
"""min, default, max in design units: 0 the letter, 100 the concept drawing."""


LETTER = -1.0
"""Where the letter sits on the axis, normalised."""


def morph_problem(ttfont: TTFont | None) -> str | None:
    """Why the MRPH axis cannot be added to ``ttfont`` (None: no binary font at all), or None when it can."""
    if ttfont is None:
        return "needs a binary TrueType font (.ttf); compile the source first, or build on its .ttf"
    if "glyf" not in ttfont:
        return "needs TrueType (glyf) outlines, and this font has CFF ones (they would have to become CFF2); build on a .ttf"
    if "fvar" in ttfont and any(axis.axisTag == MORPH_AXIS for axis in ttfont["fvar"].axes):
        return f"cannot add a {MORPH_AXIS} axis: the font has one already; leave out --morph-axis"
    return None


def check_morphable(font: FontSource) -> None:
    """Refuse, before any work, a font the axis cannot be added to: a source, CFF outlines, an MRPH axis already.

    Raises:
        InputFontError: one line naming the font and what to do.
    """
    if (problem := morph_problem(font.ttfont)) is not None:
        raise InputFontError(f"--morph-axis {problem} ({font.path.name}).")


def with_morph(alternate: VaryingOutline, letter: Sequence[Sequence[np.ndarray]]) -> VaryingOutline:
    """The alternate's masters plus, for each, a twin at ``MRPH = -1`` holding ``letter[k]`` (the letter there).

    Raises:
        ValueError: a letter master is not point-compatible with its alternate master.
    """
    twins = []
    for master, drawn in zip(alternate.masters, letter, strict=True):
        if [np.shape(c) for c in drawn] != [np.shape(c) for c in master.contours]:
            raise ValueError("the letter and the alternate must have the same points to morph")
        location = tuple(sorted((*master.location, (MORPH_AXIS, LETTER))))
        twins.append(MasterOutline(location=location, contours=tuple(np.asarray(c, dtype=np.float64) for c in drawn),
                                   advance=master.advance))
    return VaryingOutline(masters=(*alternate.masters, *twins))

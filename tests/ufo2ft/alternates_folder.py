"""A folder of alternates as ``wai-font build --preview-dir DIR`` leaves it, for the toolchain tests.

``<stem>.report.json`` (the keys of build's report that the filter reads; a real report holds more)
and ``<stem>.B.bear.svg``: the UFO's B, narrowed and moved, standing in for an optimised outline.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from wai_font.fontio import open_font, read_glyph
from wai_font.fontio.svg import glyph_svg


def write_alternates_folder(folder: Path, ufo: Path, stem: str) -> Path:
    """Write the report and the SVG of alternate B.bear (concept bear, ss02) of ``ufo``; the SVG's path."""
    source = open_font(ufo)
    glyph = read_glyph(source, "B")
    contours = [np.asarray(c) * [0.9, 1.0] + [25.0, 0.0] for c in glyph.contours]
    svg = glyph_svg(contours, ascender=source.metrics.ascender, descender=source.metrics.descender,
                    advance=glyph.advance, name="B.bear")
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{stem}.B.bear.svg").write_text(svg)
    report = {"inputs": {"concept": "bear"}, "output": {"feature_tag": "ss02", "alternates": {"B": "B.bear"}}}
    (folder / f"{stem}.report.json").write_text(json.dumps(report))
    return folder / f"{stem}.B.bear.svg"

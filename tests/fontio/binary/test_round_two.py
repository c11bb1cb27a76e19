"""Real fonts, round two (issue 22): what 91 more fonts found, each class on a real font.

Heebo (``tests/data/heebo``, a subset of PyPI ``fontpkg_heebo`` 3.100, OFL) has stylistic sets of its own
named "ss06" and "ss07". The shaping checks compare the whole cmap before and after, by default and with
each feature of the font on (:func:`shaping_changes`): what wai-font adds must not change untouched text.
"""

from __future__ import annotations

from pathlib import Path

import uharfbuzz as hb
from fontTools.ttLib import TTFont

from tests.fontio.helpers import ots_passes, warped
from wai_font.fontio import inspect_font, open_font, read_glyph, write_alternates

DATA = Path(__file__).resolve().parents[2] / "data"
HEEBO = DATA / "heebo" / "HeeboSubset-wght.ttf"


def _hb_font(path: Path) -> hb.Font:
    return hb.Font(hb.Face(Path(path).read_bytes()))


def _shaped(font: hb.Font, text: str, features: dict[str, bool], direction: str | None = None) -> list[tuple]:
    buffer = hb.Buffer()
    buffer.add_str(text)
    buffer.guess_segment_properties()
    if direction is not None:
        buffer.direction = direction
    hb.shape(font, buffer, features)
    return [(font.glyph_to_string(info.codepoint), info.cluster, pos.x_advance, pos.y_advance, pos.x_offset, pos.y_offset)
            for info, pos in zip(buffer.glyph_infos, buffer.glyph_positions)]


def font_features(path: Path) -> list[str]:
    """Every GSUB and GPOS feature tag of the font."""
    ttfont = TTFont(path, lazy=True)
    tags: set[str] = set()
    for tag in ("GSUB", "GPOS"):
        if tag in ttfont and ttfont[tag].table.FeatureList is not None:
            tags.update(record.FeatureTag for record in ttfont[tag].table.FeatureList.FeatureRecord)
    return sorted(tags)


def shaping_changes(before: Path, after: Path, texts: list[str] | None = None, limit: int = 5) -> list[str]:
    """Texts the output shapes differently from the input: by default, and with each of the input's features on.

    ``texts`` defaults to every character of the input's cmap alone and the cmap in runs of eight
    characters (so contextual rules and mark attachment are seen too).
    """
    if texts is None:
        codes = sorted(TTFont(before, lazy=True).getBestCmap())
        chars = [chr(code) for code in codes]
        texts = chars + ["".join(chars[start:start + 8]) for start in range(0, len(chars), 8)]
    old, new = _hb_font(before), _hb_font(after)
    changed: list[str] = []
    for features in [{}] + [{tag: True} for tag in font_features(before)]:
        for text in texts:
            if _shaped(old, text, features) != _shaped(new, text, features):
                changed.append(f"{text!r} {features}")
                if len(changed) >= limit:
                    return changed
    return changed


def _add(path: Path, out: Path, base: str, concept: str = "bear"):
    font = open_font(path)
    contours = warped(read_glyph(font, base).contours, font.metrics.units_per_em)
    return write_alternates(font, concept, {base: contours}, out)


# 1. A font is wai-font's only by wai-font's marker record.


def test_designer_sets_named_like_their_tags_are_not_wai_alternates():
    # Heebo's ss06 maps C -> C.ss06 and is named "ss06": exactly what a run for the concept "ss06" would
    # write, but without a marker it is the designer's.
    info = inspect_font(open_font(HEEBO))
    assert info.alternates == () and info.concepts == ()
    assert {"ss06", "ss07"} <= set(info.features)


def test_first_run_on_heebo_renames_the_family(tmp_path):
    report = _add(HEEBO, tmp_path / "HeeboBear.ttf", "B")
    out = TTFont(report.output)
    assert out["name"].getDebugName(1) == "Heebo Bear"
    assert out["name"].getDebugName(6) != TTFont(HEEBO)["name"].getDebugName(6)
    info = inspect_font(open_font(report.output))
    assert [(a.base, a.name, a.feature_tag, a.salt_index) for a in info.alternates] == [("B", "B.bear", "ss01", 1)]
    assert ots_passes(report.output, tmp_path)[0]
    assert shaping_changes(HEEBO, Path(report.output)) == []

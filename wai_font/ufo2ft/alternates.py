"""The ufo2ft filter that puts wai-font alternates in at compile time, from a folder of alternates.

Some pipelines keep generated glyphs out of their sources: the UFO stays the designer's, and the
alternates live in a folder of what ``wai-font build --preview-dir alternates/`` writes there, one
``<font>.report.json`` per build and its ``<font>.<B.bear>.svg`` files (commit them; they are small
and editable). At compile time this filter reads them and adds each alternate to the glyph set
ufo2ft compiles, exactly as ``wai-font add`` would have written it into the UFO (the SVG's outline
cleaned as ``add`` cleans it, the base's advance and anchors, integer points, the base's kerning
groups and pairs, its place in the glyph order, its production name plus the concept suffix
(``uni0042.bear``) and its OpenType category), and leaves on each a
glyph-lib note (``org.waifont.alternate``: base, concept, stylistic set) from which
:class:`wai_font.ufo2ft.features.AlternatesFeatureWriter` writes the features. It never runs the
optimiser: an alternate the folder lacks is an error naming the glyph and the command that makes it.

On a designspace (``fontmake -m``) the filter runs once per master. An SVG ``wai-font build`` wrote
from a source's masters records the base at each of them (:func:`wai_font.fontio.varying.base_masters_record`);
the master whose base draws as one of those gets the alternate carried onto it exactly as ``wai-font
add`` writes it into that master (the split plan and displacement, points compatible with the other
masters), a sparse master without the base gets none, and a master the record does not know is an
error naming the SVG. The alternate also goes into the master font object's layer, in memory: ufo2ft's
variable mark and kern writers read the source fonts, not the filtered glyph sets. An SVG without that
record (an editor's, or built on a binary font) is the same drawing in every master.

Which alternates: every build report in the folder (sorted by file name, which is also the salt
order), and any alternate the UFO lib records (``org.waifont.alternates``) whose glyph the UFO lacks
(its SVG is the folder's ``*.<name>.svg``). A relative ``alternates`` folder is relative to the folder
holding the UFO, as ``include()`` paths are. The filter runs before ufo2ft's own (``pre``), so the
alternates are converted to quadratics and have overlaps removed like every other glyph.

ufo2ft reads kerning groups, pairs, glyph order and production names from the font object, not from
the glyph set a filter may change, so the filter adds the alternate to those of the font object it is
given, in memory (never on disk; adding again on a second compile of the same object changes nothing).
fontmake opens the UFO afresh for each build; a script calling ``ufo2ft.compileTTF(font, ...)`` keeps
a font object that now knows the alternates' kerning and names, though its layer never holds them.
On the command line::

    fontmake -u Font.ufo -o ttf --filter "wai_font.ufo2ft.alternates::AlternatesFilter(alternates='alternates')" \\
        --feature-writer "wai_font.ufo2ft.features::AlternatesFeatureWriter" --feature-writer ...

or in the UFO lib, under ``com.github.googlei18n.ufo2ft.filters``:
``{"namespace": "wai_font.ufo2ft", "name": "alternates", "kwargs": {"alternates": "alternates"}, "pre": true}``.
"""

from __future__ import annotations

import json
from pathlib import Path

from fontTools.pens.recordingPen import DecomposingRecordingPen, RecordingPen
from ufo2ft.filters import BaseFilter

from wai_font.errors import OutlineFileError
from wai_font.fontio.designspace.writer import compatible_points, draw_points
from wai_font.fontio.naming import concept_suffix
from wai_font.fontio.pens import CubicContourPen
from wai_font.fontio.policy import ALTERNATE_GLYPH_LIB_KEY
from wai_font.fontio.svg import read_glyph_svg, read_svg_record, svg_ascender
from wai_font.fontio.types import VaryingOutline
from wai_font.fontio.ufo.records import wai_records
from wai_font.fontio.ufo.writer import fill_alternate, inherit_from_base
from wai_font.fontio.varying import from_svg_record, outlines_coincide, recorded_base
from wai_font.geometry import clean_outline

REPORT_SUFFIX = ".report.json"


class AlternatesFilter(BaseFilter):
    """Adds the alternates of a folder of ``wai-font build`` outputs to the glyph set being compiled."""

    _kwargs = {"alternates": "alternates"}
    _pre = True

    def __call__(self, font, glyphSet=None):
        if glyphSet is None:
            # In place it would add glyphs to the designer's source.
            raise OutlineFileError("AlternatesFilter adds alternates to the glyphs ufo2ft compiles; run it through "
                                   "ufo2ft or fontmake (--filter), not on a font by itself.")
        context = self.set_context(font, glyphSet)
        ufo_path = Path(font.path) if getattr(font, "path", None) else None
        folder = Path(self.options.alternates)
        if not folder.is_absolute() and ufo_path is not None:
            folder = ufo_path.parent / folder
        label = ufo_path.name if ufo_path is not None else "the UFO"
        wanted = _wanted(font, glyphSet, folder, label)
        info = font.info
        upm = info.unitsPerEm or 1000
        ascender = round(info.ascender if info.ascender is not None else 0.8 * upm)
        for name, (base, concept, feature, svg) in wanted.items():
            record = read_svg_record(svg) or {}
            masters = recorded_base(record)
            if base not in glyphSet:
                if masters is not None:
                    continue  # a sparse master of the source the build read: varLib interpolates both there
                raise OutlineFileError(f"{svg} is the alternate {name} of {base!r}, which {label} does not have; "
                                       "remove it from the alternates folder or make it from this font.")
            source = glyphSet[base]
            glyph = context.glyphFactory(name)
            if masters is not None:
                # Built on a source's masters: this font is one of them, and gets the alternate drawn there.
                drawn = read_glyph_svg(svg, svg_ascender(record, ascender))
                fill_alternate(glyph, source, [])
                draw_points(glyph, _master_points(glyphSet, base, masters, drawn, record, name, svg, label))
                _add_to_layer(font, glyphSet, base, glyph)
            else:
                contours = clean_outline(read_glyph_svg(svg, ascender))
                if not contours:
                    raise OutlineFileError(f"The outline file {svg} fills no visible ink; redraw {name} in font units.")
                fill_alternate(glyph, source, contours)
            glyph.lib[ALTERNATE_GLYPH_LIB_KEY] = {"base": base, "concept": concept, "feature": feature}
            glyphSet[name] = glyph
            # ufo2ft's kern writer reads the font's groups and kerning, its post-processor the font's
            # production names, its outline compiler the font's glyph order: the compiled font object
            # learns of the alternate exactly as the UFO `wai-font add` writes records it.
            inherit_from_base(font, base, name, concept_suffix(concept))
            context.modified.add(name)
        return context.modified


def _master_points(glyph_set, base: str, masters: VaryingOutline, drawn, record: dict, name: str, svg: Path,
                   label: str) -> list[list[tuple[int, int, str | None]]]:
    """The alternate's points at the master this glyph set is, as ``wai-font add`` writes them into it.

    The record keeps the base at every master the build read; the one this glyph set draws (its base
    traces the same curves) picks the master, and the alternate is carried onto all of them
    (:func:`~wai_font.fontio.varying.from_svg_record`) and drawn compatibly
    (:func:`~wai_font.fontio.designspace.writer.compatible_points`), so varLib interpolates it.

    Raises:
        OutlineFileError: no recorded master is this glyph set's (the SVG was built on other sources),
            or the SVG's points no longer have the structure its record gives.
    """
    pen = CubicContourPen()
    recording = DecomposingRecordingPen(glyph_set, reverseFlipped=True)
    glyph_set[base].draw(recording)
    recording.replay(pen)
    index = next((k for k, master in enumerate(masters.masters)
                  if outlines_coincide(pen.contours, master.contours, MASTER_TOLERANCE)), None)
    if index is None:
        raise OutlineFileError(
            f"{svg} was built on masters of {base!r} that {label} is none of (its {base} is drawn otherwise); build it "
            f"again on this source (`wai-font build ... --preview-dir`), or add it to the source with `wai-font add`."
        )
    varying = from_svg_record(masters, drawn, record, name)
    if varying is None:
        raise OutlineFileError(f"{svg} no longer has the points its record gives (edited since the build?), so it cannot "
                               f"vary across the masters of {base!r}; build it again, or draw each master and use "
                               "`wai-font add --outline-master`.")
    return compatible_points([m.contours for m in varying.masters], name)[index]


def _add_to_layer(font, glyph_set, base: str, glyph) -> None:
    """Put a copy of ``glyph`` into the font object's layer that ``glyph_set`` was made from, in memory.

    ufo2ft's variable feature writers (``fontmake -m``: mark, kern) read anchors from the designspace's
    source fonts, not from the glyph sets the filters changed; an alternate only in the glyph set has no
    anchors there and the mark writer fails. The layer is the one whose base draws as the glyph set's.
    """
    wanted = RecordingPen()
    glyph_set[base].draw(wanted)
    for layer in sorted(font.layers, key=lambda layer: layer is not font.layers.defaultLayer):
        if base in layer and glyph.name not in layer:
            drawn = RecordingPen()
            layer[base].draw(drawn)
            if drawn.value == wanted.value:
                copy = layer.newGlyph(glyph.name)
                copy.width, copy.height = glyph.width, glyph.height
                for anchor in glyph.anchors:
                    copy.appendAnchor({"name": anchor.name, "x": anchor.x, "y": anchor.y})
                glyph.drawPoints(copy.getPointPen())
                return


MASTER_TOLERANCE = 0.5
"""Font units: the base in a master's glyph set and in the record are one drawing (the record keeps two decimals)."""


def _wanted(font, glyph_set, folder: Path, label: str) -> dict[str, tuple[str, str, str, Path]]:
    """Alternate name -> (base, concept, stylistic set, SVG), for those the glyph set lacks.

    Raises:
        OutlineFileError: the folder is missing or holds nothing, a report is damaged, or an SVG is missing.
    """
    if not folder.is_dir():
        raise OutlineFileError(f"The alternates folder {folder} does not exist; write it with `wai-font build "
                               f"{label} --concept ... --glyphs ... --preview-dir {folder}`.")
    wanted: dict[str, tuple[str, str, str, Path]] = {}
    for report_path in sorted(folder.glob(f"*{REPORT_SUFFIX}")):
        stem = report_path.name[: -len(REPORT_SUFFIX)]
        try:
            report = json.loads(report_path.read_text(encoding="utf-8"))
            concept = report["inputs"]["concept"]
            feature = report["output"]["feature_tag"] or ""
            pairs = dict(report["output"]["alternates"])
        except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError) as error:
            raise OutlineFileError(f"{report_path} is not a wai-font build report ({type(error).__name__}); "
                                   "remove it or write it again with `wai-font build`.") from error
        for base, name in pairs.items():
            if name not in glyph_set:
                wanted[name] = (base, concept, feature, _svg(folder, stem, name, base, concept, label))
    for record in wai_records(font, Path(label)):
        name = record["name"]
        if name not in glyph_set and name not in wanted:
            wanted[name] = (record["base"], record["concept"], record["feature"],
                            _svg(folder, None, name, record["base"], record["concept"], label))
    if not wanted and not any(folder.iterdir()):
        raise OutlineFileError(f"The alternates folder {folder} is empty; write it with `wai-font build {label} "
                               f"--concept ... --glyphs ... --preview-dir {folder}`.")
    return wanted


def _svg(folder: Path, stem: str | None, name: str, base: str, concept: str, label: str) -> Path:
    """The SVG of alternate ``name``: ``<stem>.<name>.svg`` of its report, or the one ``*.<name>.svg``."""
    found = [folder / f"{stem}.{name}.svg"] if stem is not None else sorted(folder.glob(f"*.{name}.svg"))
    found = [path for path in found if path.is_file()] or sorted(p for p in [folder / f"{name}.svg"] if p.is_file())
    if not found:
        raise OutlineFileError(
            f"The alternate {name} (of {base!r}, concept {concept!r}) is not in {folder}: the filter never runs the "
            f"optimiser; make it with `wai-font build {label} --concept {_quoted(concept)} --glyphs {base} "
            f"--preview-dir {folder}`, or export it as {folder / (name + '.svg')}."
        )
    return found[0]


def _quoted(text: str) -> str:
    return text if text.replace("-", "").replace("_", "").isalnum() else json.dumps(text)

"""Writing wai-font alternates into a UFO source, the way a designer would add them by hand.

A UFO is the designer's own source, so the alternate goes in as a designer would draw it, and the font
compiled from the new UFO (ufo2ft, fontmake) behaves like the original plus the alternate:

* glyph ``B.bear`` with B's advance and anchors (so ufo2ft's mark writer attaches marks to it), integer
  coordinates, cubic ``curve`` points, straight segments kept as ``line`` points, and outer contours
  counter-clockwise / holes clockwise (the PostScript convention UFO sources use), decided by nesting
  depth rather than trusting the direction the outline arrived in (:func:`draw_alternate`);
* kerning inherited: the alternate joins every ``public.kern1.*`` / ``public.kern2.*`` group holding the
  base, and every glyph-level pair naming the base is duplicated for it (:func:`inherit_from_base`);
* ``public.glyphOrder`` (right after the base), ``public.postscriptNames`` (``uni0042.bear`` when B is
  ``uni0042``) and ``public.openTypeCategories`` follow the base;
* ``features.fea`` stays the designer's, byte for byte. What was added is recorded under the lib key
  ``org.waifont.alternates`` (:mod:`wai_font.fontio.ufo.records`: base, alternate, concept and the first
  stylistic set neither the file nor an earlier run uses), and the lib declares wai-font's ufo2ft
  feature writer (with ufo2ft's default writers, since the list replaces them), which writes the named
  ``ssNN``, ``salt`` (one alternate list per base, so ``salt=2`` reaches the second concept) and
  ``aalt`` when the UFO is compiled (:mod:`wai_font.fontio.ufo.features`). The feature code it will
  add is parsed here, after the designer's, so a failure is found before anything is written.

A new UFO keeps the designer's ``include()`` statements wherever it is saved: in the same folder they
are untouched; anywhere else each include path is rewritten to reach the same file from there, and an
included file that cannot be reached so (its own includes would miss, or it lies outside the new
source's project root) is copied once into ``<output stem>-features/`` beside the output
(:func:`wai_font.fontio.ufo.includes.relocate_includes`). Compiled, the UFO gets the inlined text
(:mod:`wai_font.fontio.ufo.includes`), so ufo2ft never opens an include itself.

The input UFO is never touched: :func:`ufo_with_alternates` makes the new ``ufoLib2.Font`` in memory from
a :func:`shared_copy` (its own layers, info, groups, kerning and lib; the input's glyph objects shared, as
nothing here changes a glyph it did not make); :func:`write_ufo_alternates` then saves it as a UFO
directory (the input's folder copied and only what changed written over it, :func:`save_changes`, so
every other file stays the designer's byte for byte) or, for a ``.ttf`` / ``.otf`` output, compiles it as
fontmake does (:func:`wai_font.fontio.ufo.compile.compile_ufo`) and writes the binary. Either way the
output appears atomically, and no temporary font file is ever written.
"""

from __future__ import annotations

import copy
import io
import logging
import os
from collections.abc import Collection, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import ufoLib2
from fontTools.feaLib.error import FeatureLibError
from fontTools.feaLib.parser import Parser
from fontTools.ttLib.tables._n_a_m_e import makeName
from fontTools.ufoLib.errors import UFOLibError
from ufoLib2.objects import Point
from ufoLib2.objects.info import NameRecord

from wai_font import __version__
from wai_font.errors import GlyphError, InputFontError, OutputError
from wai_font.fontio.naming import (
    alternate_glyph_name,
    ascii_name,
    concept_suffix,
    default_output_path,
    family_difference,
    output_family,
    postscript_family,
    postscript_name,
    postscript_part,
    rename_name_records,
)
from wai_font.fontio.output import atomic_write_bytes, atomic_write_dir, check_output_kind, check_output_path
from wai_font.fontio.policy import FEATURE_WRITERS_KEY, declared_feature_writers, first_free_set
from wai_font.fontio.segments import is_line, orient_contours, storable
from wai_font.fontio.types import FontSource, OutputKind, WriteReport
from wai_font.fontio.ufo.compile import compile_ufo
from wai_font.fontio.ufo.features import (
    DesignerSalt,
    alternate_feature_blocks,
    designer_salt,
    feature_file_tags,
    reached_by_features,
    record_tags,
    renamed_variations_prefix,
    salt_values,
)
from wai_font.fontio.ufo.includes import (
    UfoFeatures,
    include_base,
    one_line,
    read_features,
    relocate_includes,
)
from wai_font.fontio.ufo.records import LIB_KEY, wai_records

log = logging.getLogger(__name__)

OUTPUT_KINDS: dict[str, dict[str, OutputKind]] = {"ufo": {".ufo": "ufo", ".ttf": "ttf", ".otf": "otf"}}
"""A UFO is written as a UFO, or compiled to a TrueType or CFF font as fontmake would."""

MAX_GLYPHS = 65535


def write_ufo_alternates(
    font: FontSource,
    concept: str,
    alternates: Mapping[str, Sequence[np.ndarray]],
    output: Path | str | None,
    *,
    family_name: str | None = None,
    keep_family: bool = False,
    force: bool = False,
    dry_run: bool = False,
) -> WriteReport:
    """Write ``font``'s UFO plus one alternate per base glyph for ``concept``, as a UFO or compiled.

    Args:
        font: an opened UFO source (``font.ufo`` is set).
        concept: the concept, shown as the stylistic set's name (``"teddy bear"``).
        alternates: base glyph name -> closed cubic contours in font units, y up, any direction.
        output: a ``.ufo`` directory, or a ``.ttf`` / ``.otf`` file compiled from the new UFO; None
            for the default ``.ufo`` name beside the input.
        family_name: the new family name; default ``family_with_concept(font.family, concept)``, or
            none for a UFO wai-font wrote already (:func:`wai_font.fontio.naming.output_family`).
        keep_family: leave every name in the font info as it is (a foundry's release build).
        force: replace an existing output.
        dry_run: run every check, and for a ``.ttf`` / ``.otf`` the whole compile, but write nothing.

    Shape:
        each contour: ``(3k, 2)``, k cubic segments ``[p0, c1, c2, p1, ...]`` closed implicitly.

    Returns:
        The report; its glyph names are the UFO's (``B.bear``) even where a compiled binary carries
        production names (``uni0042.bear``).

    Raises:
        GlyphError: a base glyph is missing, an alternate is empty, its name is taken, or a point
            cannot be stored (not finite, or beyond +-32767 font units).
        InputFontError: the UFO's glyph count would pass 65,535, its features.fea does not parse or
            includes a file outside its folder, or its wai-font lib record is damaged.
        OutputError: from :func:`check_output_kind` (an extension other than .ufo, .ttf, .otf) or
            :func:`check_output_path` (output is, holds or lies inside the input, or exists without
            ``force``), or the new UFO could not be compiled or saved.
    """
    out = Path(output) if output is not None else default_output_path(font, concept, family_name)
    kind = check_output_kind(font, out)
    check_output_path(Path(font.path), out, force)
    copies: dict[Path, str] = {}
    move = IncludeMove(include_base(out), feature_copies_folder(out), copies) if kind == "ufo" else None
    ufo, report = ufo_with_alternates(font, concept, alternates, out, family_name=family_name, keep_family=keep_family,
                                      inline_includes=kind != "ufo", move_includes=move)
    if kind == "ufo":
        if copies:
            check_output_path(Path(font.path), feature_copies_folder(out), force)
        if not dry_run:
            save_ufo(ufo, out, font)
            if copies:
                save_feature_copies(feature_copies_folder(out), copies)
    else:
        data = compile_ufo(ufo, kind, out, original=font.ufo, original_path=Path(font.path),
                           include_root=font.include_root)
        if not dry_run:
            atomic_write_bytes(out, data)
    log.debug("%s %s with %s", "checked" if dry_run else "wrote", out, ", ".join(report.alternates.values()))
    return report


def ufo_with_alternates(
    font: FontSource,
    concept: str,
    alternates: Mapping[str, Sequence[np.ndarray]],
    output: Path,
    *,
    family_name: str | None = None,
    keep_family: bool = False,
    inline_includes: bool = False,
    move_includes: IncludeMove | None = None,
    keep_layers: Collection[str] = (),
) -> tuple[ufoLib2.Font, WriteReport]:
    """The new UFO (``font``'s copied, with alternates, kerning, lib keys, features and family) and its report.

    Writes nothing; ``output`` only goes into the report. ``inline_includes``: the new features.fea
    carries the included files' text instead of the include statements (a UFO to compile).
    ``move_includes``: the UFO will be saved in another folder, so its include paths are rewritten to
    resolve from there (copies it needs are added to ``move_includes.copies``). ``keep_layers``: layers
    besides the default the new font carries (:func:`shared_copy`). Other arguments and
    errors as :func:`write_ufo_alternates`.

    Shape:
        each contour: ``(3k, 2)``.
    """
    path = Path(font.path)
    suffix = concept_suffix(concept)
    names = _check_alternates(font.ufo, path, alternates, suffix)
    features = read_features(font.ufo.features.text or "", font.ufo.keys(), path, font.include_root)
    previous = [r for r in wai_records(font.ufo, path) if r["name"] in font.ufo]
    new_family = output_family(font.family, concept, family_name=family_name, keep_family=keep_family,
                               written_by_wai_font=bool(previous),
                               earlier_concepts=tuple(dict.fromkeys(r["concept"] for r in previous)))
    ufo = shared_copy(font.ufo, keep_layers)
    tag = first_free_set(feature_file_tags(features.tree) | record_tags(previous))
    warnings: list[str] = []
    if tag is None:
        warnings.append(f"All twenty stylistic sets of {path.name} are taken; {concept!r} is reachable through salt only.")

    for base, contours in alternates.items():
        _add_glyph(ufo, base, names[base], contours)
        inherit_from_base(ufo, base, names[base], suffix)

    records = previous + [
        {"base": base, "name": names[base], "concept": concept, "feature": tag or "", "version": __version__}
        for base in alternates
    ]
    ufo.lib[LIB_KEY] = records
    ufo.lib[FEATURE_WRITERS_KEY] = declared_feature_writers(ufo.lib.get(FEATURE_WRITERS_KEY))
    rewrite = None
    if new_family is not None:
        old_ps_family = (font.ufo.info.postscriptFontName or postscript_part(font.family)).split("-")[0]
        new_ps_family = postscript_family(new_family, font.family)

        def rewrite(text: str) -> str:
            return renamed_variations_prefix(text, old_ps_family, new_ps_family)

    if inline_includes:
        ufo.features.text = rewrite(features.inlined) if rewrite else features.inlined
    elif move_includes is not None:
        ufo.features.text = relocate_includes(features, move_includes.base, move_includes.folder, move_includes.copies,
                                              rewrite)
    designer = designer_salt(features.tree, ours=[r["name"] for r in previous])
    _check_generated_features(records, previous, features, designer, ufo.keys(), path)
    if new_family is not None:
        before = info_snapshot(ufo.info)
        _rename_family(ufo.info, font.family, new_family)
        if not previous:
            keep_info_before(ufo, before, font.family, new_family)
    values = salt_values(records, designer)
    warnings += [f"The designer's salt of {path.name} replaces {base} at every value, so no salt value gives "
                 f"{name}; {('it is reached by ' + tag) if tag else 'nothing reaches it'}."
                 for base, name in names.items() if values[name] is None]
    report = WriteReport(
        output=str(output),
        feature_tag=tag,
        alternates=dict(names),
        salt_index={base: values[name] for base, name in names.items() if values[name] is not None},
        warnings=tuple(warnings),
    )
    return ufo, report


@dataclass(frozen=True)
class IncludeMove:
    """Where a new UFO goes, for rewriting its include paths (:func:`relocate_includes`)."""

    base: Path
    """The folder the new UFO is saved in (its include paths resolve against it)."""
    folder: Path
    """The folder beside the output for copies of included files (:func:`feature_copies_folder`)."""
    copies: dict[Path, str]
    """Copy path -> text, filled in as UFOs are made; written once for every UFO of the output."""


def feature_copies_folder(output: Path) -> Path:
    """``<output stem>-features`` beside ``output``: where copies of included feature files go."""
    return output.with_name(f"{output.stem}-features")


def save_feature_copies(folder: Path, copies: dict[Path, str]) -> None:
    """Write the copied feature files into ``folder`` (each path in ``copies`` lies in it), atomically."""
    real = Path(os.path.realpath(folder))

    def save(path: Path) -> None:
        for copy_path, text in copies.items():
            target = path / os.path.relpath(copy_path, real)
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_text(text, encoding="utf-8")

    atomic_write_dir(folder, save)


def save_ufo(ufo: ufoLib2.Font, output: Path, original: FontSource | None = None) -> None:
    """Save ``ufo`` as the directory ``output``, atomically (an existing one is replaced only on success).

    ``original``: the opened UFO ``ufo`` is a :func:`shared_copy` of; its folder is copied and only what
    differs is written over the copy (:func:`save_changes`), so the input's other files stay byte for byte.
    """

    def save(path: Path) -> None:
        save_changes(ufo, original, path, output)

    atomic_write_dir(output, save)


def shared_copy(ufo: ufoLib2.Font, keep_layers: Collection[str] | None = None) -> ufoLib2.Font:
    """A new font to add alternates to: its own layers, info, features, groups, kerning and lib, ``ufo``'s
    glyph objects shared, not copied.

    Only the default layer and ``keep_layers`` (a designspace's layer sources) come along: no compile reads
    the others (backgrounds), and :func:`save_changes` writes the new UFO over a copy of the input's folder,
    which keeps them as they are.

    Nothing wai-font writes changes a glyph it did not make (a glyph it draws over is copied first,
    :func:`own_glyph`), so the input stays as it was opened; copying every glyph of a 1,000-glyph master
    cost more than reading it.
    """
    from ufoLib2.objects import Features, Layer, LayerSet

    default = ufo.layers.defaultLayer
    layers = [Layer(name=layer.name, glyphs={glyph.name: glyph for glyph in layer}, color=layer.color,
                    lib=copy.deepcopy(layer.lib), default=layer is default)
              for layer in ufo.layers if layer is default or layer.name in (keep_layers or ())]
    return ufoLib2.Font(layers=LayerSet.from_iterable(layers), info=copy.deepcopy(ufo.info),
                        features=Features(ufo.features.text), groups=copy.deepcopy(ufo.groups),
                        kerning=copy.deepcopy(ufo.kerning), lib=copy.deepcopy(ufo.lib), data=copy.deepcopy(ufo.data),
                        images=copy.deepcopy(ufo.images))


def own_glyph(layer: ufoLib2.objects.Layer, original: ufoLib2.objects.Layer | None, name: str):
    """Glyph ``name`` of ``layer`` (of a :func:`shared_copy`), copied first when it is still ``original``'s object."""
    if original is not None and name in original and layer[name] is original[name]:
        layer.insertGlyph(layer[name], overwrite=True)
    return layer[name]


def _format_version(path: Path) -> int | None:
    """The UFO's ``metainfo.plist`` formatVersion, None when it cannot be read."""
    import plistlib

    try:
        with open(path / "metainfo.plist", "rb") as file:
            version = plistlib.load(file).get("formatVersion")
    except (OSError, ValueError, AttributeError):
        return None
    return version if isinstance(version, int) else None


def save_changes(ufo: ufoLib2.Font, original: FontSource | None, path: Path, shown: Path) -> None:
    """Create the UFO folder ``path`` holding ``ufo``.

    With ``original`` (a UFO 3 folder ``ufo`` is a :func:`shared_copy` of): its folder copied, then the
    glyphs that are not ``original``'s objects, the layers, font info, features, groups, kerning and lib
    written over the copy in place (ufoLib2 saves only what it loaded). Else ``ufo`` saved whole.

    Raises:
        OutputError: ufoLib or the file system failed; ``shown`` names the output.
    """
    import shutil

    try:
        if original is None or _format_version(Path(original.path)) != 3:
            for layer in original.ufo.layers if original is not None else ():
                if layer.name not in ufo.layers:  # a layer shared_copy left out: saved whole, as it is
                    ufo.layers.append(copy.deepcopy(layer))
            ufo.save(path, overwrite=True)
            return
        shutil.copytree(original.path, path, copy_function=shutil.copyfile)  # contents only: a new file
        written = ufoLib2.Font.open(path, lazy=True)
        _copy_changes(ufo, original.ufo, written)
        written.save()
    except (UFOLibError, OSError) as error:
        raise OutputError(f"ufoLib could not save {shown}: {one_line(error)}; nothing was written.") from error


def _copy_changes(ufo: ufoLib2.Font, original: ufoLib2.Font, written: ufoLib2.Font) -> None:
    """Step of :func:`save_changes`: what ``ufo`` has that ``original`` (opened from the same folder as ``written``)
    has not; a layer ``ufo`` does not carry (:func:`shared_copy`) stays as the copy has it."""
    for layer in ufo.layers:
        before = original.layers[layer.name] if layer.name in original.layers else None
        target = written.layers[layer.name] if layer.name in written.layers else written.newLayer(layer.name)
        for name in layer.keys():
            if before is None or name not in before or before[name] is not layer[name]:
                target.insertGlyph(layer[name], overwrite=True)
        for name in set(target.keys()).difference(layer.keys()):
            del target[name]
        target.color = layer.color
        target.lib.clear()
        target.lib.update(copy.deepcopy(layer.lib))
    written.info = copy.deepcopy(ufo.info)
    written.features.text = ufo.features.text
    written.groups.clear()
    written.groups.update(copy.deepcopy(ufo.groups))
    written.kerning.clear()
    written.kerning.update(ufo.kerning)
    written.lib.clear()
    written.lib.update(copy.deepcopy(ufo.lib))


def _check_generated_features(records: Sequence[Mapping[str, str]], previous: Sequence[Mapping[str, str]],
                              features: UfoFeatures, designer: DesignerSalt, glyph_names: Iterable[str],
                              path: Path) -> None:
    """The features the writer will add parse after the designer's: the source's did, so a failure is wai-font's."""
    existing = feature_file_tags(features.tree)
    if reached_by_features(features.tree, previous):
        # The designer included the earlier runs' alternates feature file: those sets are wai-font's own.
        existing -= record_tags(previous)
    blocks = alternate_feature_blocks(records, existing, path.name, designer)
    text = features.inlined + "\n" + "\n".join(block.asFea() for block in blocks)
    try:
        Parser(io.StringIO(text), glyphNames=list(glyph_names), followIncludes=False).parse()
    except FeatureLibError as error:
        raise OutputError(
            f"The feature code wai-font adds to {path.name} does not parse ({one_line(error)}); this is a wai-font "
            "bug, please report it; nothing was written."
        ) from error


def _check_alternates(
    ufo: ufoLib2.Font, path: Path, alternates: Mapping[str, Sequence[np.ndarray]], suffix: str
) -> dict[str, str]:
    """Alternate name per base, after refusing what the binary writer refuses too."""
    if len(ufo) + len(alternates) > MAX_GLYPHS:
        raise InputFontError(f"{path.name} already has {len(ufo)} glyphs and a font holds at most {MAX_GLYPHS}; remove glyphs to make room.")
    names: dict[str, str] = {}
    for base, contours in alternates.items():
        if base not in ufo:
            raise GlyphError(f"{path.name} has no glyph {base!r}; run `wai-font inspect {path}` to see the font.")
        if not any(len(c) >= 3 for c in contours):
            raise GlyphError(f"The alternate for {base!r} has no contours; give it an outline.")
        name = alternate_glyph_name(base, suffix)
        for contour in contours:
            storable(np.asarray(contour, dtype=np.float64), name)
        if name in ufo:
            raise GlyphError(f"{path.name} already has a glyph {name!r}; use another concept or start from the original font.")
        names[base] = name
    return names


def _add_glyph(ufo: ufoLib2.Font, base: str, name: str, contours: Sequence[np.ndarray]) -> None:
    fill_alternate(ufo.newGlyph(name), ufo[base], contours)


def fill_alternate(glyph, base, contours: Sequence[np.ndarray]) -> None:
    """Give an empty UFO glyph (ufoLib2 or defcon) ``base``'s advance and anchors and the alternate's outline.

    Shape:
        each contour: ``(3k, 2)``.
    """
    glyph.width = base.width
    glyph.height = base.height
    for anchor in base.anchors:
        glyph.appendAnchor({"name": anchor.name, "x": anchor.x, "y": anchor.y})
    draw_alternate(contours, glyph.getPointPen(), glyph.name)


def draw_alternate(contours: Sequence[np.ndarray], point_pen, name: str) -> None:
    """Draw an alternate's cubic contours into any point pen as the UFO writer stores them.

    Outers counter-clockwise, holes clockwise (y up, the UFO/PostScript convention, from nesting depth),
    integer coordinates (:func:`~wai_font.fontio.segments.storable`), straight segments as ``line`` points. A ufoLib2 or defcon
    glyph's point pen gets exactly what ``wai-font add`` writes into a UFO.

    Shape:
        each contour: ``(3k, 2)``, k cubic segments, closed implicitly.
    """
    usable = [np.asarray(c, dtype=np.float64) for c in contours if len(c) >= 3]
    for contour in orient_contours(usable, outer_clockwise=False):
        points = _ufo_points(contour, name)
        if not points:
            continue
        point_pen.beginPath()
        for point in points:
            point_pen.addPoint((point.x, point.y), segmentType=point.type)
        point_pen.endPath()


def _ufo_points(points_font: np.ndarray, glyph: str) -> list[Point]:
    """UFO points of a closed cubic contour, rounded to integers (:func:`~wai_font.fontio.segments.storable`); zero-length segments dropped."""
    rounded = storable(points_font, glyph).astype(np.int64)
    on = rounded[0::3]
    k = len(on)
    points: list[Point] = []
    for i in range(k):
        p0, c1, c2, p1 = on[i], rounded[3 * i + 1], rounded[3 * i + 2], on[(i + 1) % k]
        if np.all(p0 == p1) and np.all(c1 == p0) and np.all(c2 == p0):
            continue
        if is_line(p0, c1, c2, p1):
            points.append(Point(int(p1[0]), int(p1[1]), "line"))
        else:
            points += [Point(int(c1[0]), int(c1[1])), Point(int(c2[0]), int(c2[1])), Point(int(p1[0]), int(p1[1]), "curve")]
    if len(points) < 2:
        return []
    # The last on-curve point is p0; put it first so the contour starts on the curve like hand-drawn ones.
    return points[-1:] + points[:-1]


def inherit_from_base(font, base: str, name: str, suffix: str) -> None:
    """Give alternate ``name`` what the font records for ``base``: kerning, glyph order, production name, category.

    Works on a ufoLib2 or defcon font and may run twice on one font object (the ufo2ft filter runs
    on every compile of it): nothing is added twice.
    """
    _inherit_kerning(font, base, name)
    _inherit_lib(font, base, name, suffix)


def _inherit_kerning(ufo: ufoLib2.Font, base: str, name: str) -> None:
    for group, members in list(ufo.groups.items()):
        if group.startswith(("public.kern1.", "public.kern2.")) and base in members and name not in members:
            # Assigned, not appended: a defcon font hears of the change only through assignment.
            ufo.groups[group] = [*members, name]
    for (left, right), value in list(ufo.kerning.items()):
        if base not in (left, right):
            continue
        new_left = name if left == base else left
        new_right = name if right == base else right
        ufo.kerning[(new_left, new_right)] = value
        if left == base and right == base:
            ufo.kerning[(name, base)] = value
            ufo.kerning[(base, name)] = value


def _inherit_lib(ufo: ufoLib2.Font, base: str, name: str, suffix: str) -> None:
    order = ufo.lib.get("public.glyphOrder")
    if order is not None:
        order = [g for g in order if g != name]
        order.insert(order.index(base) + 1 if base in order else len(order), name)
        ufo.lib["public.glyphOrder"] = order
    production = ufo.lib.get("public.postscriptNames")
    if isinstance(production, dict) and isinstance(production.get(base), str):
        production[name] = f"{production[base]}.{suffix}"
    categories = ufo.lib.get("public.openTypeCategories")
    if isinstance(categories, dict) and base in categories:
        categories[name] = categories[base]


def _rename_family(info: ufoLib2.objects.Info, old_family: str, new_family: str) -> None:
    """Give the copy a family name of its own so it installs beside the original.

    The info fields that carry the family are renamed, and so are the ``openTypeNameRecords``, which
    ufo2ft writes over the names it derives from those fields: each in its own language
    (:func:`wai_font.fontio.naming.rename_name_records`), so a localised family gains the concept too.
    """

    def renamed(value: str | None) -> str | None:
        if value is None:
            return None
        return value.replace(old_family, new_family, 1) if old_family in value else new_family

    old_ps = info.postscriptFontName
    style = info.styleName or "Regular"
    ps_style = old_ps.split("-", 1)[1] if old_ps and "-" in old_ps else postscript_part(style)
    new_ps = postscript_name(postscript_family(new_family, old_family), ps_style, old_ps or "")
    info.familyName = renamed(info.familyName) or new_family
    info.styleMapFamilyName = renamed(info.styleMapFamilyName)
    info.openTypeNamePreferredFamilyName = renamed(info.openTypeNamePreferredFamilyName)
    info.openTypeNameWWSFamilyName = renamed(info.openTypeNameWWSFamilyName)
    if info.macintoshFONDName is not None:
        # FOND names live in a Mac Roman resource: ASCII keeps them valid.
        fond, ascii_new = info.macintoshFONDName, ascii_name(new_family)
        info.macintoshFONDName = fond.replace(old_family, ascii_new, 1) if old_family in fond else ascii_new
    info.postscriptFontName = new_ps
    info.postscriptFullName = ascii_name(f"{new_family} {style}")  # the CFF FullName: ASCII
    if info.openTypeNameCompatibleFullName is not None:
        info.openTypeNameCompatibleFullName = f"{new_family} {style}"
    if info.openTypeNameUniqueID is not None:
        info.openTypeNameUniqueID = (
            info.openTypeNameUniqueID.replace(old_ps, new_ps) if old_ps and old_ps in info.openTypeNameUniqueID else None
        )
    if info.openTypeNameRecords:
        records = [makeName(r.string, r.nameID, r.platformID, r.encodingID, r.languageID) for r in info.openTypeNameRecords]
        rename_name_records(records, old_family, new_family, old_ps or f"{postscript_part(old_family)}-{ps_style}", new_ps)
        info.openTypeNameRecords = [
            NameRecord(nameID=r.nameID, platformID=r.platformID, encodingID=r.platEncID, languageID=r.langID,
                       string=r.toUnicode())
            for r in records
        ]


INFO_BEFORE_KEY = "org.waifont.namesBefore"
"""UFO lib key: the font info fields a first rename changed and :func:`unrename_info` could not work out again,
as ``{"values": {field: value}, "unset": [field, ...]}``; written only where there are such fields."""
_RENAMED_FIELDS = ("familyName", "styleMapFamilyName", "openTypeNamePreferredFamilyName", "openTypeNameWWSFamilyName",
                   "macintoshFONDName", "postscriptFontName", "postscriptFullName", "openTypeNameCompatibleFullName",
                   "openTypeNameUniqueID", "openTypeNameRecords")
"""The font info fields :func:`_rename_family` may change."""


def _field_value(info: ufoLib2.objects.Info, field: str) -> object:
    value = getattr(info, field)
    if field == "openTypeNameRecords" and value is not None:
        return [{"nameID": r.nameID, "platformID": r.platformID, "encodingID": r.encodingID,
                 "languageID": r.languageID, "string": r.string} for r in value]
    return value


def _set_field(info: ufoLib2.objects.Info, field: str, value: object) -> None:
    if field == "openTypeNameRecords" and value is not None:
        value = [NameRecord(**record) for record in value]  # type: ignore[arg-type]
    setattr(info, field, value)


def info_snapshot(info: ufoLib2.objects.Info) -> dict[str, object]:
    """The font info fields a rename may change, as plain values (None where unset)."""
    return {field: _field_value(info, field) for field in _RENAMED_FIELDS}


def _unrenamed_info(values: Mapping[str, object], current_family: str, restored_family: str) -> dict[str, object]:
    """The fields as :func:`unrename_info` gives them back from ``values`` (:func:`info_snapshot` form)."""
    added_now, added_after, ps_family_now, ps_family_after = family_difference(
        current_family, restored_family, str(values.get("postscriptFontName") or ""))

    def family_text(text: str) -> str:
        for old, new in ((added_now, added_after), (ascii_name(added_now), ascii_name(added_after))):
            if old and old in text:
                return text.replace(old, new, 1)
        return text

    def postscript_text(text: str) -> str:
        return text.replace(ps_family_now, ps_family_after, 1) if ps_family_now and ps_family_now in text else text

    result: dict[str, object] = {}
    for field, value in values.items():
        if not isinstance(value, (str, list)):
            result[field] = value
        elif field in ("postscriptFontName", "openTypeNameUniqueID"):
            result[field] = postscript_text(value)  # type: ignore[arg-type]
        elif field == "openTypeNameRecords":
            records = []
            for record in value:  # type: ignore[union-attr]
                text = record["string"]
                text = (family_text(text) if record["nameID"] in (1, 4, 16, 18, 21) else
                        postscript_text(text) if record["nameID"] in (3, 6, 20, 25) else text)
                records.append({**record, "string": text.removesuffix(";wai") if record["nameID"] == 3 else text})
            result[field] = records
        else:
            result[field] = family_text(value)  # type: ignore[arg-type]
    return result


def keep_info_before(ufo: ufoLib2.Font, before: Mapping[str, object], old_family: str, new_family: str) -> None:
    """After a first rename, keep under :data:`INFO_BEFORE_KEY` the fields :func:`unrename_info` would not give back."""
    inverse = _unrenamed_info(info_snapshot(ufo.info), new_family, old_family)
    lost = [field for field in _RENAMED_FIELDS if inverse[field] != before[field]]
    if lost:
        ufo.lib[INFO_BEFORE_KEY] = {"values": {f: before[f] for f in lost if before[f] is not None},
                                    "unset": [f for f in lost if before[f] is None]}


def unrename_info(ufo: ufoLib2.Font, current_family: str, restored_family: str, *, to_original: bool) -> None:
    """Undo :func:`_rename_family` when ``restored_family`` became ``current_family``; with ``to_original`` (no
    concept left) the fields the first rename kept (:data:`INFO_BEFORE_KEY`) come back and the key goes."""
    values = _unrenamed_info(info_snapshot(ufo.info), current_family, restored_family)
    kept = ufo.lib.pop(INFO_BEFORE_KEY, None) if to_original else None
    if isinstance(kept, Mapping):
        values.update(kept.get("values", {}))
        values.update({field: None for field in kept.get("unset", [])})
    for field, value in values.items():
        _set_field(ufo.info, field, value)

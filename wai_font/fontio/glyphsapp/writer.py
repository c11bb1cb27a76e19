"""Writing a Glyphs source: the alternates added as a designer adds them in Glyphs, every other byte kept.

:func:`write_glyphs_alternates` writes a new ``.glyphs`` file (or ``.glyphspackage``) beside the input
holding, per base glyph:

* a glyph ``B.bear`` with a layer per master and a brace (intermediate) layer wherever the base has one,
  each drawn from the alternate's outline at that master (compatibly across them:
  :func:`~wai_font.fontio.designspace.writer.compatible_points`, so fontmake's interpolation sees
  matching masters), with the base layer's width and anchors; the base's kerning groups (and a copy of
  every glyph-level kerning pair naming the base), category, subcategory and production name
  (``uni0042.bear``); the width metrics key the base's (``=B`` where the base has none, so the width
  follows the base's in Glyphs); placed right after the base in the glyph order; a base with bracket
  layers gets a warning (fontmake swaps another glyph in there, before any stylistic set);
* the stylistic set as a feature of its own (``sub B by B.bear;``) named after the concept the way the
  format names sets (Glyphs 3: the feature's ``labels``; Glyphs 2: ``Name: bear`` in its notes, which
  glyphsLib turns into ``featureNames``), after the font's own features;
* ``salt`` as a feature entry of wai-font's (its notes say so) after the font's own ``salt``, whose
  values stay (each list starts with the base once per value the font's own salt gives it:
  :func:`wai_font.fontio.ufo.features.padded_salt_list`): one alternate list per base for every concept
  wai-font added (``sub B from [B.bear B.cat];``), replaced on the next run, so ``salt=2`` reaches the
  second concept (:func:`wai_font.fontio.policy.salt_lists`); an ``aalt`` entry (``feature salt;``)
  only where the font has an ``aalt`` that does not take ``salt`` yet;
* the record of what was added in the font's ``userData`` under ``org.waifont.alternates``
  (:mod:`wai_font.fontio.glyphsapp.records`), which :mod:`~wai_font.fontio.glyphsapp.inspect` and the
  next run read;
* the family renamed (``familyName``, and the family or PostScript family in the instances' and the
  font's names and custom parameters, such as the variable font's file name), unless ``--keep-family``.

The file is never written through glyphsLib: its text is parsed into spans
(:mod:`wai_font.fontio.glyphsapp.plist`) and the additions, serialized by glyphsLib's writer in the
file's own format, are spliced in, so whatever wai-font does not touch keeps its bytes. The result is
parsed by glyphsLib again before anything is written (a dry run stops there), then written atomically
(a package is copied to a temporary sibling, edited there and swapped in); the input is never touched.
"""

from __future__ import annotations

import io
import os
import shutil
import uuid
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from wai_font import __version__
from wai_font.errors import GlyphError, InputFontError, OutputError
from wai_font.fontio.designspace.reader import (
    designspace_glyph_masters,
    error_reason,
    glyph_masters_having,
)
from wai_font.fontio.designspace.writer import compatible_points
from wai_font.fontio.glyphsapp.plist import Node, PlistSyntaxError, parse, quoted
from wai_font.fontio.glyphsapp.reader import (
    PACKAGE_SUFFIX,
    GlyphsMasters,
    glyphs_masters,
)
from wai_font.fontio.glyphsapp.records import (
    RECORD_KEY,
    WAI_NOTE,
    glyphs_designer_salt,
    glyphs_records,
    is_wai_feature,
)
from wai_font.fontio.naming import (
    alternate_glyph_name,
    concept_suffix,
    default_output_path,
    output_family,
    postscript_family,
    postscript_part,
)
from wai_font.fontio.output import (
    atomic_write_bytes,
    atomic_write_dir,
    check_output_kind,
    check_output_path,
)
from wai_font.fontio.policy import (
    aalt_takes_alternates,
    first_free_set,
    salt_lists,
)
from wai_font.fontio.types import FontSource, OutputKind, VaryingOutline, WriteReport
from wai_font.fontio.ufo.features import DesignerSalt, padded_salt_list, record_tags, salt_values

if TYPE_CHECKING:
    from glyphsLib.classes import GSFont

OUTPUT_KINDS: dict[str, dict[str, OutputKind]] = {
    "glyphs": {".glyphs": "glyphs"},
    "glyphspackage": {".glyphspackage": "glyphspackage"},
}
"""A Glyphs source is written as a Glyphs source of the same form (fontmake -g builds the fonts from it)."""

MAX_GLYPHS = 65535

AlternateOutline = Sequence[np.ndarray] | VaryingOutline


def refuse_output(font: FontSource, output: Path, extensions: str) -> str | None:
    """The sentence for any other output: a Glyphs source is written as one of its own form."""
    return (f"Output {output}: a Glyphs source is written as a new Glyphs source of the same form; name the output "
            f"{Path(font.path).suffix.lower()} (fontmake -g builds the fonts from it).")


@dataclass(frozen=True)
class _Texts:
    """The files of the source as text: the main one (the ``.glyphs`` file or the package's ``fontinfo.plist``)
    and, for a package, ``order.plist``."""

    main: str
    order: str | None


def _read_texts(path: Path) -> _Texts:
    try:
        # Bytes decoded, not read as text: a line break stays what it is (CRLF too).
        if path.suffix.lower() == PACKAGE_SUFFIX:
            order = path / "order.plist"
            return _Texts((path / "fontinfo.plist").read_bytes().decode("utf-8"),
                          order.read_bytes().decode("utf-8") if order.is_file() else None)
        return _Texts(path.read_bytes().decode("utf-8"), None)
    except (OSError, UnicodeDecodeError) as error:
        raise InputFontError(f"{path} cannot be read again ({error_reason(error)}); check the file.") from error


def _parsed(path: Path, text: str, what: str) -> Node:
    try:
        root = parse(text, frozenset({"layers"}))  # glyph drawings: only their spans are needed
    except PlistSyntaxError as error:
        raise InputFontError(f"{path}: {what} is no property list wai-font can edit ({error}); save it again in Glyphs.") from error
    if root.kind != "dict":
        raise InputFontError(f"{path}: {what} is not a dictionary; save it again in Glyphs.")
    return root


def _serialized(value: object, version: int) -> str:
    """``value`` (a glyphsLib object, dict, list or string) as glyphsLib writes it in format ``version``."""
    from glyphsLib.writer import Writer

    stream = io.StringIO()
    writer = Writer(stream, format_version=version)
    if isinstance(value, dict) or hasattr(value, "_serialize_to_plist"):
        writer.writeDict(value)
    else:
        writer.writeValue(value)
    # glyphsLib writes an empty background for a layer made in code; Glyphs writes none.
    return stream.getvalue().replace("background = {\n};\n", "")


def _entry(key: str, value: object, version: int) -> str:
    """``key = value;`` followed by a newline, as one dict entry."""
    text = _serialized({key: value}, version)
    return text[len("{\n"):-len("}")]


def write_glyphs_alternates(
    font: FontSource,
    concept: str,
    alternates: Mapping[str, AlternateOutline],
    output: Path | str | None,
    *,
    family_name: str | None = None,
    keep_family: bool = False,
    force: bool = False,
    dry_run: bool = False,
) -> WriteReport:
    """Write a new Glyphs source beside ``output`` holding the alternates for ``concept`` (see the module).

    Raises:
        GlyphError: a base glyph is missing, its alternate's name is taken, an alternate has no outline for a
            master or is not point-compatible across them, or a point cannot be stored.
        InputFontError: the source's text cannot be edited (it is no property list), its record is damaged.
        OutputError: the output is not of the input's form, is or holds the input, exists without ``force``,
            the result does not open in glyphsLib, or writing failed.
    """
    masters = glyphs_masters(font)
    gsfont = masters.source
    path = Path(font.path)
    out = Path(output) if output is not None else default_output_path(font, concept, family_name)
    check_output_kind(font, out)
    check_output_path(path, out, force)
    if not alternates:
        raise GlyphError("No alternates were given; name at least one glyph.")
    existing = {glyph.name for glyph in gsfont.glyphs}
    if len(existing) + len(alternates) > MAX_GLYPHS:
        raise InputFontError(f"{path.name} already has {len(existing)} glyphs and a font holds at most {MAX_GLYPHS}.")
    previous = [r for r in glyphs_records(font) if r["name"] in existing]
    new_family = output_family(font.family, concept, family_name=family_name, keep_family=keep_family,
                               written_by_wai_font=bool(previous),
                               earlier_concepts=tuple(dict.fromkeys(r["concept"] for r in previous)))
    suffix = concept_suffix(concept)
    names: dict[str, str] = {}
    for base in alternates:
        if base not in existing:
            raise GlyphError(f"{path.name} has no glyph {base!r}; run `wai-font inspect {path}` to see the font.")
        name = alternate_glyph_name(base, suffix)
        if name in existing:
            raise GlyphError(f"{path.name} already has a glyph {name!r}; use another concept or start from the original source.")
        names[base] = name
    warnings: list[str] = []
    font_tags = {feature.name for feature in gsfont.features if not is_wai_feature(feature)}
    tag = first_free_set(font_tags | record_tags(previous))
    if tag is None:
        warnings.append(f"All twenty stylistic sets of {path.name} are taken; {concept!r} is reachable through salt only.")
    records = previous + [{"base": base, "name": names[base], "concept": concept, "feature": tag or "",
                           "version": __version__} for base in alternates]
    glyph_texts = {base: _glyph_text(font, masters, base, names[base], alternates[base], suffix, warnings)
                   for base in alternates}
    texts = _read_texts(path)
    designer = glyphs_designer_salt(gsfont)
    main = _edited_main(path, texts.main, masters, gsfont, glyph_texts, names, tag, concept, records, designer,
                        font.family, new_family)
    values = salt_values(records, designer)
    warnings += [f"The font's own salt in {path.name} replaces {base} at every value, so no salt value gives "
                 f"{name}; {('it is reached by ' + tag) if tag else 'nothing reaches it'}."
                 for base, name in names.items() if values[name] is None]
    report = WriteReport(output=str(out), feature_tag=tag, alternates=dict(names),
                         salt_index={base: values[name] for base, name in names.items() if values[name] is not None},
                         warnings=tuple(warnings))
    if path.suffix.lower() == PACKAGE_SUFFIX:
        order = _edited_order(path, texts.order, names)
        _write_package(path, out, main, order, glyph_texts, names, dry_run)
    else:
        _check_opens(out, main.encode("utf-8"), None, names)
        if not dry_run:
            atomic_write_bytes(out, main.encode("utf-8"))
    return report


def _outlines_at(font: FontSource, masters: GlyphsMasters, base: str, name: str, value: AlternateOutline,
                 warnings: list[str]) -> dict[int, list[list[tuple[int, int, str | None]]]]:
    """Index in ``masters.masters`` -> the alternate's UFO points there, for every master drawing the base."""
    designspace_glyph_masters(font, base)
    having = glyph_masters_having(font, base)
    if isinstance(value, VaryingOutline):
        by_location = {outline.location: outline.contours for outline in value.masters}
        drawn = []
        for master in having:
            if master.location not in by_location:
                raise GlyphError(f"The alternate for {base!r} has no outline for master {master.name!r} of "
                                 f"{Path(font.path).name}; give one outline per master.")
            drawn.append([np.asarray(c, dtype=np.float64) for c in by_location[master.location]])
    else:
        drawn = [[np.asarray(c, dtype=np.float64) for c in value] for _ in having]
        if len(having) > 1:
            warnings.append(f"The alternate for {base!r} is the same drawing in every master of {Path(font.path).name}, "
                            "so it does not vary like the other glyphs; give it an outline per master.")
    reference = [len(c) // 3 for c in drawn[0]]
    for master, contours in zip(having[1:], drawn[1:]):
        if [len(c) // 3 for c in contours] != reference:
            raise GlyphError(f"The alternate for {base!r} is not point-compatible across the masters of "
                             f"{Path(font.path).name} (master {master.name!r} differs); nothing was written.")
    points = compatible_points(drawn, name)
    if not any(points[0]):
        raise GlyphError(f"The alternate for {base!r} has no contours; give it an outline.")
    index = {id(master): position for position, master in enumerate(masters.masters)}
    return {index[id(master)]: contours for master, contours in zip(having, points)}


def _glyph_text(font: FontSource, masters: GlyphsMasters, base: str, name: str, value: AlternateOutline,
                suffix: str, warnings: list[str]) -> str:
    """The new glyph serialized in the file's format: a layer per master and per brace layer of the base."""
    from glyphsLib.classes import GSAnchor, GSGlyph, GSLayer, GSNode, GSPath
    from glyphsLib.types import Point

    gsfont = masters.source
    base_glyph = gsfont.glyphs[base]
    points = _outlines_at(font, masters, base, name, value, warnings)
    if any(layer._is_bracket_layer() for layer in base_glyph.layers):
        warnings.append(f"{base!r} in {Path(font.path).name} has bracket layers, which fontmake turns into another "
                        f"glyph where they apply (a feature variation before any stylistic set), so {name!r} is not "
                        "reached there; draw the alternate for those locations in Glyphs, or choose another glyph.")
    glyph = GSGlyph(name)
    for attribute in ("leftKerningGroup", "rightKerningGroup", "category", "subCategory"):
        if getattr(base_glyph, attribute, None):
            setattr(glyph, attribute, getattr(base_glyph, attribute))
    # The width follows the base's in Glyphs too (its own key, or the base itself); the side bearings are the
    # drawing's, so the base's left and right keys are not copied (Glyphs would move the drawing to them).
    glyph.widthMetricsKey = base_glyph.widthMetricsKey or f"={base}"
    if getattr(base_glyph, "production", None):
        glyph.production = f"{base_glyph.production}.{suffix}"
    places = {}
    for position, place in enumerate(masters.places):
        places.setdefault((place.master_id, place.coordinates), position)
    for layer in base_glyph.layers:
        if layer.layerId in {master.id for master in gsfont.masters}:
            key = (layer.layerId, None)
        elif layer._is_brace_layer():
            key = (layer.associatedMasterId, tuple(float(v) for v in layer._brace_coordinates()))
        else:
            continue  # backup, bracket and color layers: the alternate has none
        position = places.get(key)
        if position is None or position not in points:
            continue
        new = GSLayer()
        new.layerId = layer.layerId if key[1] is None else str(uuid.uuid4()).upper()
        new.associatedMasterId = layer.associatedMasterId or layer.layerId
        if key[1] is not None:
            new.name = layer.name
            if "coordinates" in layer.attributes:
                new.attributes["coordinates"] = list(layer.attributes["coordinates"])
        new.width = layer.width
        for anchor in layer.anchors:
            new.anchors.append(GSAnchor(anchor.name, Point(anchor.position.x, anchor.position.y)))
        for contour in points[position]:
            path = GSPath()
            path.closed = True
            # Glyphs stores a closed path with its first point last (glyphsLib moves it to the front for UFOs).
            for x, y, segment in contour[1:] + contour[:1]:
                path.nodes.append(GSNode(Point(x, y), segment or "offcurve"))
            new.paths.append(path)
        glyph.layers.append(new)
    return _serialized(glyph, masters.format_version).rstrip("\n")


def _feature_texts(gsfont: GSFont, version: int, tag: str | None, concept: str, names: Mapping[str, str],
                   records: Sequence[Mapping[str, str]], designer: DesignerSalt) -> tuple[str | None, str, str | None]:
    """The new stylistic set's entry, wai-font's salt entry and (where needed) its aalt entry."""
    from glyphsLib.classes import GSFeature

    stylistic = None
    if tag is not None:
        feature = GSFeature(tag, "\n".join(f"sub {base} by {name};" for base, name in names.items()) + "\n")
        if version >= 3:
            feature.labels = [{"language": "dflt", "value": concept}]
        else:
            feature.notes = f"Name: {concept}"
        stylistic = _serialized(feature, version)
    padded = {base: padded_salt_list(base, alts, designer) for base, alts in salt_lists(records).items()}
    salt = GSFeature("salt", "".join(f"sub {base} from [{' '.join(alts)}];\n" for base, alts in padded.items()
                                     if alts is not None))
    salt.notes = WAI_NOTE
    aalt = None
    own = [feature for feature in gsfont.features if not is_wai_feature(feature)]
    if aalt_takes_alternates({feature.name for feature in own}):
        takes_salt = any(feature.name == "aalt" and "feature salt" in (feature.code or "") for feature in own)
        if not takes_salt:
            entry = GSFeature("aalt", "feature salt;\n")
            entry.notes = WAI_NOTE
            aalt = _serialized(entry, version)
    return stylistic, _serialized(salt, version), aalt


def _edited_main(path: Path, text: str, masters: GlyphsMasters, gsfont: GSFont, glyph_texts: Mapping[str, str],
                 names: Mapping[str, str], tag: str | None, concept: str, records: Sequence[Mapping[str, str]],
                 designer: DesignerSalt, old_family: str, new_family: str | None) -> str:
    """The main file's text with the glyphs (a ``.glyphs`` file), features, record and family spliced in."""
    root = _parsed(path, text, "the file")
    version = masters.format_version
    edits: list[tuple[int, int, str]] = []
    glyphs = root.get("glyphs")
    if path.suffix.lower() != PACKAGE_SUFFIX:
        if glyphs is None or glyphs.kind != "list":
            raise InputFontError(f"{path} has no glyphs list wai-font can edit; save it again in Glyphs.")
        by_name = {}
        for item in glyphs.items:
            glyph_name = item.get("glyphname") if item.kind == "dict" else None
            if glyph_name is not None:
                by_name[glyph_name.value] = item
        for base in names:
            item = by_name.get(base)
            if item is None:
                raise InputFontError(f"{path}: the glyph {base!r} glyphsLib reads is not in the file's text; save it again in Glyphs.")
            edits.append((item.end, item.end, ",\n" + glyph_texts[base]))
    edits += _kerning_edits(text, root, names)
    edits += _feature_edits(path, root, gsfont, version, tag, concept, names, records, designer)
    edits += _record_edits(path, root, version, records)
    if new_family is not None:
        edits += _family_edits(root, version, old_family, new_family)
    return _apply(text, edits)


def _entry_end(text: str, value: Node) -> int:
    """Where the dict entry holding ``value`` ends: after its ``;`` and the line break Glyphs puts there."""
    end = text.index(";", value.end) + 1
    return end + 1 if text[end:end + 1] == "\n" else end


def _kerning_edits(text: str, root: Node, names: Mapping[str, str]) -> list[tuple[int, int, str]]:
    """Every glyph-level kerning pair naming a base, per master, copied for its alternate (the pair's own text),
    as the UFO writer duplicates them: group kerning reaches the alternate through its kerning groups."""
    edits = []
    for key in ("kerning", "kerningLTR"):
        kerning = root.get(key)
        for _, per_master, _ in kerning.entries if kerning is not None and kerning.kind == "dict" else []:
            if per_master.kind != "dict":
                continue
            for left, rights, _ in per_master.entries:
                if left in names:
                    where = _entry_end(text, rights)
                    edits.append((where, where, f"{quoted(names[left])} = {text[rights.start:rights.end]};\n"))
                for right, value, _ in rights.entries if rights.kind == "dict" else []:
                    if right in names:
                        where = _entry_end(text, value)
                        edits.append((where, where, f"{quoted(names[right])} = {text[value.start:value.end]};\n"))
    return edits


def _apply(text: str, edits: Sequence[tuple[int, int, str]]) -> str:
    """``text`` with each ``(start, end, new)`` replaced, from the end backwards (spans never overlap)."""
    result = text
    for start, end, new in sorted(edits, key=lambda edit: (edit[0], edit[1]), reverse=True):
        result = result[:start] + new + result[end:]
    return result


def _insertion_point(root: Node, key: str) -> int:
    """Where a new top-level entry ``key`` goes: before the first entry whose key sorts after it (Glyphs'
    order), else before the closing brace."""
    for name, _, start in root.entries:
        if not name.startswith(".") and name > key:
            return start
    return root.end - 1


def _feature_edits(path: Path, root: Node, gsfont: GSFont, version: int, tag: str | None, concept: str,
                   names: Mapping[str, str], records: Sequence[Mapping[str, str]],
                   designer: DesignerSalt) -> list[tuple[int, int, str]]:
    stylistic, salt, aalt = _feature_texts(gsfont, version, tag, concept, names, records, designer)
    features = root.get("features")
    new = [text for text in (stylistic,) if text]
    edits = []
    ours = []
    if features is not None and features.kind == "list":
        for item in features.items:
            notes = item.get("notes") if item.kind == "dict" else None
            if notes is not None and notes.value.startswith(WAI_NOTE):
                ours.append(item)
    ours_by_tag = {}
    for item in ours:
        tag_node = item.get("tag") or item.get("name")
        ours_by_tag[tag_node.value if tag_node is not None else ""] = item
    if "salt" in ours_by_tag:
        item = ours_by_tag["salt"]
        edits.append((item.start, item.end, salt.rstrip("\n")))
    else:
        new.append(salt)
    if aalt is not None and "aalt" not in ours_by_tag:
        new.append(aalt)
    new = [text.rstrip("\n") for text in new]
    if not new:
        return edits
    if features is None:
        entry = "features = (\n" + ",\n".join(new) + "\n);\n"
        where = _insertion_point(root, "features")
        return edits + [(where, where, entry)]
    if features.kind != "list":
        raise InputFontError(f"{path}: its features are not a list; save it again in Glyphs.")
    if features.items:
        return edits + [(features.items[-1].end, features.items[-1].end, ",\n" + ",\n".join(new))]
    return edits + [(features.end - 1, features.end - 1, "\n" + ",\n".join(new) + "\n")]


def _record_edits(path: Path, root: Node, version: int,
                  records: Sequence[Mapping[str, str]]) -> list[tuple[int, int, str]]:
    """The record in the font's ``userData``: replaced where a run left one, else added (with ``userData``)."""
    value = [dict(record) for record in records]
    user_data = root.get("userData")
    if user_data is None:
        entry = "userData = {\n" + _entry(RECORD_KEY, value, version) + "};\n"
        where = _insertion_point(root, "userData")
        return [(where, where, entry)]
    if user_data.kind != "dict":
        raise InputFontError(f"{path}: its userData is not a dictionary; save it again in Glyphs.")
    current = user_data.get(RECORD_KEY)
    if current is not None:
        return [(current.start, current.end, _serialized(value, version).rstrip("\n"))]
    return [(user_data.end - 1, user_data.end - 1, _entry(RECORD_KEY, value, version))]


FAMILY_PARAMETERS = frozenset({
    "familyName", "familyNames", "preferredFamilyName", "preferredFamilyNames", "styleMapFamilyName",
    "styleMapFamilyNames", "compatibleFullName", "compatibleFullNames", "variableFontFamilyName",
    "Variable Font Family Name", "Variable Font Familyname",
})
"""Custom parameters and properties (Glyphs 2 and 3 names) whose values are family names."""
POSTSCRIPT_PARAMETERS = frozenset({
    "postscriptFontName", "postscriptFullName", "postscriptFullNames", "variableFileName", "fileName",
    "Variable Font File Name", "variationsPostScriptNamePrefix",
})
"""Custom parameters and properties whose values start with the PostScript family (file names, PostScript names)."""


def _family_edits(root: Node, version: int, old_family: str, new_family: str) -> list[tuple[int, int, str]]:
    """The family renamed: ``familyName`` itself, and in the font's and the instances' custom parameters and
    properties, a family name (:data:`FAMILY_PARAMETERS`: ``Sudo UI`` -> ``Sudo UI Bear``, as each language's
    family gains the concept in a binary font) or the PostScript family in a file or PostScript name
    (:data:`POSTSCRIPT_PARAMETERS`: ``SudoVariable`` -> ``SudoBearVariable``); any other parameter (a
    file path, a glyph list) stays as it is."""
    old_ps = postscript_part(old_family).replace("-", "")
    new_ps = postscript_family(new_family, old_family)
    gained = new_family[len(old_family):] if old_family and new_family.startswith(old_family) else None
    edits = []
    family = root.get("familyName")
    if family is not None and family.kind == "string":
        edits.append((family.start, family.end, _serialized(new_family, version)))

    def renamed(value: str, postscript: bool) -> str:
        if postscript:
            return value.replace(old_ps, new_ps, 1) if old_ps and value.startswith(old_ps) else value
        if old_family and value.startswith(old_family):
            return value + gained if gained is not None else new_family + value[len(old_family):]
        return value

    def rename(node: Node, postscript: bool) -> None:
        if node.kind == "string":
            value = renamed(node.value, postscript)
            if value != node.value:
                edits.append((node.start, node.end, _serialized(value, version)))
        for key, member, _ in node.entries:
            if member.kind != "string" or key == "value":
                rename(member, postscript)
        for member in node.items:
            rename(member, postscript)

    def parameters(node: Node | None) -> None:
        for item in node.items if node is not None and node.kind == "list" else []:
            label = item.get("name") or item.get("key")
            if label is None or label.value not in FAMILY_PARAMETERS | POSTSCRIPT_PARAMETERS:
                continue
            for key in ("value", "values"):
                if item.get(key) is not None:
                    rename(item.get(key), label.value in POSTSCRIPT_PARAMETERS)

    for key in ("customParameters", "properties"):
        parameters(root.get(key))
    instances = root.get("instances")
    for instance in instances.items if instances is not None and instances.kind == "list" else []:
        if instance.kind == "dict":
            for key in ("customParameters", "properties"):
                parameters(instance.get(key))
    return edits


def _edited_order(path: Path, text: str | None, names: Mapping[str, str]) -> str | None:
    """A package's ``order.plist`` with each alternate after its base (None: the package has none)."""
    if text is None:
        return None
    root = parse_order(path, text)
    edits = []
    for base, name in names.items():
        item = next((node for node in root.items if node.value == base), root.items[-1] if root.items else None)
        if item is None:
            edits.append((root.start + 1, root.start + 1, "\n" + _serialized(name, 3)))
        else:
            edits.append((item.end, item.end, ",\n" + _serialized(name, 3)))
    return _apply(text, edits)


def parse_order(path: Path, text: str) -> Node:
    try:
        root = parse(text)
    except PlistSyntaxError as error:
        raise InputFontError(f"{path}/order.plist is no property list ({error}); save the package again in Glyphs.") from error
    if root.kind != "list":
        raise InputFontError(f"{path}/order.plist is not a list of glyph names; save the package again in Glyphs.")
    return root


def _glyph_file_names(folder: Path, names: Mapping[str, str]) -> dict[str, str]:
    """Base -> the file name Glyphs gives the alternate in ``glyphs/`` (``B_.bear.glyph``)."""
    from fontTools.misc.filenames import userNameToFileName

    taken = {entry.name.lower() for entry in folder.iterdir()} if folder.is_dir() else set()
    files = {}
    for base, name in names.items():
        file_name = userNameToFileName(name, existing=taken, suffix=".glyph")
        taken.add(file_name.lower())
        files[base] = file_name
    return files


def _write_package(path: Path, out: Path, main: str, order: str | None, glyph_texts: Mapping[str, str],
                   names: Mapping[str, str], dry_run: bool) -> None:
    """Copy the package, write the edited fontinfo.plist and order.plist and the new glyph files, check that it
    opens, and swap it in (a dry run checks a scratch copy and removes it)."""
    files = _glyph_file_names(path / "glyphs", names)

    def write(target: Path) -> None:
        try:
            shutil.copytree(path, target, symlinks=False)
            (target / "fontinfo.plist").write_bytes(main.encode("utf-8"))
            if order is not None:
                (target / "order.plist").write_bytes(order.encode("utf-8"))
            (target / "glyphs").mkdir(exist_ok=True)
            for base, file_name in files.items():
                (target / "glyphs" / file_name).write_bytes((glyph_texts[base] + "\n").encode("utf-8"))
        except OSError as error:
            raise OutputError(f"Cannot write {out}: {error.strerror}; nothing was written.") from error
        _check_opens(out, None, target, names)

    if dry_run:
        import tempfile

        with tempfile.TemporaryDirectory(dir=out.parent) as scratch:
            write(Path(scratch) / out.name)
        return
    atomic_write_dir(out, write)


def _check_opens(out: Path, data: bytes | None, folder: Path | None, names: Mapping[str, str]) -> None:
    """The new source opens in glyphsLib and holds every alternate, before it is put in place.

    Raises:
        OutputError: it does not (a wai-font bug: nothing is written).
    """
    import glyphsLib

    try:
        if folder is not None:
            written = glyphsLib.GSFont(os.fspath(folder))
        else:
            written = glyphsLib.load(io.StringIO(data.decode("utf-8")))
        missing = [name for name in names.values() if written.glyphs[name] is None]
    except Exception as error:  # glyphsLib's parser and classes raise many kinds
        raise OutputError(f"The new {out.name} would not open in glyphsLib ({error_reason(error)}); this is a wai-font "
                          "bug, please report it; nothing was written.") from error
    if missing:
        raise OutputError(f"The new {out.name} would lack {', '.join(missing)}; this is a wai-font bug, please report "
                          "it; nothing was written.")

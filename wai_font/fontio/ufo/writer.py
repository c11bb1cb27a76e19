"""Write wai-font alternates into a UFO source, and find them again.

A UFO is the designer's own source, so the alternate goes in the way a designer would add it by hand,
and the font compiled from the new UFO (ufo2ft, fontmake) behaves like the original plus the alternate:

* glyph ``B.bear`` with B's advance and anchors (so ufo2ft's mark writer attaches marks to it), integer
  coordinates, cubic ``curve`` points, straight segments kept as ``line`` points, and outer contours
  counter-clockwise / holes clockwise (the PostScript convention UFO sources use), decided by nesting
  depth rather than trusting the direction the outline arrived in;
* kerning inherited: the alternate joins every ``public.kern1.*`` / ``public.kern2.*`` group holding the
  base, and every glyph-level pair naming the base is duplicated for it;
* ``public.glyphOrder`` (right after the base), ``public.postscriptNames`` (``uni0042.bear`` when B is
  ``uni0042``) and ``public.openTypeCategories`` follow the base;
* ``features.fea`` stays the designer's, byte for byte. What was added is recorded under the lib key
  ``org.waifont.alternates`` (base, alternate, concept and the first stylistic set neither the file nor
  an earlier run uses), and the lib declares wai-font's ufo2ft feature writer (with ufo2ft's default
  writers, since the list replaces them), which writes the named ``ssNN``, ``salt`` (one alternate list
  per base, so ``salt=2`` reaches the second concept) and ``aalt`` when the UFO is compiled
  (:mod:`wai_font.fontio.ufo_features`). :func:`inspect_ufo` and later runs read the same record.

``include()`` statements in features.fea resolve as ufo2ft resolves them (relative to the folder that
holds the UFO, whatever the current directory), and only inside that folder: an absolute path
elsewhere, ``../`` out of it, or a symbolic link leaving it is refused before the file is opened, so a
UFO cannot make wai-font read (or quote in an error) any other file on the machine. Every parse and
compile of a UFO's features goes through :func:`read_features`, which reads each included file once,
checks it, and inlines it between marker comments; ufo2ft then compiles the inlined text and never
opens an include itself. A new UFO saved in the same folder keeps the designer's include statements
(they still resolve); saved anywhere else, it gets the inlined text, so it compiles wherever it goes.

The input UFO is never touched: :func:`ufo_with_alternates` makes the new ``ufoLib2.Font`` from a deep
copy, in memory; :func:`write_ufo_alternates` then saves it as a UFO directory or, for a ``.ttf`` /
``.otf`` output, compiles it with ufo2ft as fontmake does (cubics to quadratics at 0.001 em for TTF,
overlaps removed, production glyph names from ``public.postscriptNames``) and writes the binary. Either
way the output appears atomically, and no temporary font file is ever written.
"""

from __future__ import annotations

import copy
import io
import logging
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import ufoLib2
from fontTools.feaLib import ast as fea_ast
from fontTools.feaLib.error import FeatureLibError
from fontTools.feaLib.lexer import Lexer
from fontTools.feaLib.parser import Parser
from fontTools.ttLib.tables._n_a_m_e import makeName
from fontTools.ufoLib.errors import UFOLibError
from ufoLib2.objects import Features, Point
from ufoLib2.objects.info import NameRecord

from wai_font import __version__
from wai_font.errors import GlyphError, InputFontError, OutputError, WaiFontError
from wai_font.fontio.naming import (
    alternate_glyph_name,
    ascii_name,
    concept_suffix,
    default_output_path,
    output_family,
    postscript_family,
    postscript_name,
    postscript_part,
    rename_name_records,
)
from wai_font.fontio.features import marker_text
from wai_font.fontio.inspect import group_concepts
from wai_font.fontio.policy import (
    ALTERNATES_LIB_KEY,
    FEATURE_WRITERS_KEY,
    declared_feature_writers,
    first_free_set,
    free_sets,
    salt_index,
)
from wai_font.fontio.ufo_features import (
    alternate_feature_blocks,
    check_feature_writers,
    feature_file_tags,
    record_tags,
)
from wai_font.fontio.output import atomic_write_bytes, atomic_write_dir, check_output_kind, check_output_path
from wai_font.fontio.reader import FontSource
from wai_font.fontio.segments import is_line, orient_contours
from wai_font.fontio.types import FontInfo, WaiAlternate, WriteReport

log = logging.getLogger(__name__)

LIB_KEY = ALTERNATES_LIB_KEY
"""UFO lib key: a list of ``{"base", "name", "concept", "feature", "version"}`` dicts, one per alternate, in order."""

MAX_GLYPHS = 65535
MAX_INCLUDE_DEPTH = 5
"""Nested ``include()`` levels allowed: feaLib's own limit (it also stops include cycles)."""
MAX_COORDINATE = 32767
"""Largest coordinate magnitude a point may have: what the int16 glyf/CFF data compiled from a UFO holds."""
_LIB_RECORD_KEYS = ("base", "name", "concept", "feature")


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
    # Includes still resolve when the new UFO sits in the same folder; anywhere else they are inlined.
    inline = kind != "ufo" or include_root(out) != include_root(Path(font.path))
    ufo, report = ufo_with_alternates(font, concept, alternates, out, family_name=family_name, keep_family=keep_family,
                                      inline_includes=inline)
    if kind == "ufo":
        if not dry_run:
            save_ufo(ufo, out)
    else:
        data = compile_ufo(ufo, kind, out, original=font.ufo, original_path=Path(font.path))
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
) -> tuple[ufoLib2.Font, WriteReport]:
    """The new UFO (``font``'s copied, with alternates, kerning, lib keys, features and family) and its report.

    Writes nothing; ``output`` only goes into the report. ``inline_includes``: the new features.fea
    carries the included files' text instead of the include statements (for a UFO saved in another
    folder, or compiled). Other arguments and errors as :func:`write_ufo_alternates`.

    Shape:
        each contour: ``(3k, 2)``.
    """
    path = Path(font.path)
    suffix = concept_suffix(concept)
    names = _check_alternates(font.ufo, path, alternates, suffix)
    features = read_features(font.ufo.features.text or "", font.ufo.keys(), path)
    previous = [r for r in wai_records(font.ufo, path) if r["name"] in font.ufo]
    new_family = output_family(font.family, concept, family_name=family_name, keep_family=keep_family,
                               written_by_wai_font=bool(previous))
    ufo = copy.deepcopy(font.ufo)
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
    if inline_includes:
        ufo.features.text = features.inlined
    _check_generated_features(records, features, ufo.keys(), path)
    if new_family is not None:
        _rename_family(ufo.info, font.family, new_family)
    report = WriteReport(
        output=str(output),
        feature_tag=tag,
        alternates=dict(names),
        salt_index={base: salt_index(records, base, name) for base, name in names.items()},
        warnings=tuple(warnings),
    )
    return ufo, report


def save_ufo(ufo: ufoLib2.Font, output: Path) -> None:
    """Save ``ufo`` as the directory ``output``, atomically (an existing one is replaced only on success)."""

    def save(path: Path) -> None:
        try:
            ufo.save(path, overwrite=True)
        except UFOLibError as error:
            raise OutputError(f"ufoLib could not save {output}: {one_line(error)}; nothing was written.") from error

    atomic_write_dir(output, save)


def compile_ufo(
    ufo: ufoLib2.Font,
    kind: Literal["ttf", "otf"],
    output: Path,
    *,
    original: ufoLib2.Font | None = None,
    original_path: Path | None = None,
) -> bytes:
    """``ufo`` compiled in memory by ufo2ft, as fontmake builds a static font: the font file's bytes.

    ``ttf`` gives glyf outlines (cubics to quadratics at ufo2ft's 0.001 em), ``otf`` subroutinized
    CFF; overlaps are removed with skia-pathops and glyphs get their production names. Kerning and
    marks reach the alternates through the kerning groups and anchors they inherited. Includes in its
    features.fea resolve against the folder of ``ufo.path`` (or of ``original_path`` for a UFO only
    in memory) through :func:`read_features`. ``output`` only names the file in an error.

    ``original``: the source the new UFO was made from. When the new UFO does not compile, the
    source is compiled too, so the error says whose fault it is: the source's (it fails as well) or
    wai-font's.
    """
    located = Path(ufo.path) if ufo.path is not None else original_path
    try:
        return _compiled(ufo, kind, located)
    except _CompileFailure as failure:
        error = failure.error
        if original is None:
            raise OutputError(f"ufo2ft could not compile {output} ({error}); nothing was written.") from failure.__cause__
        source = original_path.name if original_path is not None else "the source UFO"
        try:
            _compiled(original, kind, original_path)
        except _CompileFailure as source_failure:
            raise OutputError(
                f"ufo2ft could not compile the new UFO into {output}: {source} itself does not compile "
                f"({source_failure.error}); nothing was written, fix {source} so fontmake compiles it or write a .ufo."
            ) from source_failure.__cause__
        raise OutputError(
            f"ufo2ft could not compile the new UFO into {output} ({error}) although {source} compiles: "
            "this is a wai-font bug, please report it; nothing was written, write a .ufo meanwhile."
        ) from failure.__cause__


class _CompileFailure(Exception):
    """ufo2ft refused a UFO; ``error`` is its one-line reason with feature locations mapped back."""

    def __init__(self, error: str) -> None:
        super().__init__(error)
        self.error = error


def _compiled(ufo: ufoLib2.Font, kind: Literal["ttf", "otf"], located: Path | None) -> bytes:
    import ufo2ft

    features = read_features(ufo.features.text or "", ufo.keys(), located)
    check_feature_writers(ufo, located.name if located is not None else "the UFO")
    # ufo2ft compiles the inlined text, so it never opens an include file itself; the copy is shallow.
    inlined = copy.copy(ufo)
    inlined.features = Features(features.inlined)
    preferred = ufo.info.openTypeNamePreferredFamilyName or ufo.info.familyName or ""
    cff_family = ascii_name(preferred) if kind == "otf" and not _latin1(preferred) else None
    if cff_family is not None:
        # ufo2ft stores the preferred family as the CFF FamilyName, a Latin-1 string, and cannot encode
        # "Quicksand 熊": it compiles an ASCII stand-in, which the name table then trades back.
        inlined.info = copy.copy(ufo.info)
        inlined.info.openTypeNamePreferredFamilyName = cff_family
    options = {"removeOverlaps": True, "overlapsBackend": "pathops"}
    if features.root is not None:
        options["feaIncludeDir"] = str(features.root)
    try:
        ttfont = ufo2ft.compileTTF(inlined, **options) if kind == "ttf" else ufo2ft.compileOTF(inlined, **options)
        if cff_family is not None:
            _restore_preferred_family(ttfont["name"], cff_family, preferred)
        _mark_compiled(ttfont, wai_records(ufo, located or Path("the UFO")), ufo.lib.get("public.postscriptNames"))
        buffer = io.BytesIO()
        ttfont.save(buffer)
    except Exception as error:  # ufo2ft and feaLib raise many types; all mean this UFO does not compile
        raise _CompileFailure(features.describe(error)) from error
    return buffer.getvalue()


def _latin1(text: str) -> bool:
    try:
        text.encode("latin-1")
    except UnicodeEncodeError:
        return False
    return True


def _restore_preferred_family(name_table, stand_in: str, preferred: str) -> None:
    """Put ``preferred`` back where ufo2ft wrote its ASCII stand-in (IDs 4 and 16), and drop ID 16/17 as
    ufo2ft does when they repeat IDs 1 and 2."""
    for record in name_table.names:
        if record.nameID in (4, 16) and record.platformID == 3 and stand_in in record.toUnicode():
            record.string = record.toUnicode().replace(stand_in, preferred, 1)
    def text(name_id: int) -> str | None:
        record = name_table.getName(name_id, 3, 1, 0x409)
        return None if record is None else record.toUnicode()

    if text(16) == text(1) and text(17) == text(2):
        for name_id in (16, 17):
            name_table.removeNames(nameID=name_id, platformID=3, platEncID=1, langID=0x409)


def include_root(ufo_path: Path) -> Path:
    """The folder ``include()`` paths of a UFO resolve against: the one holding the UFO (as ufo2ft does), real."""
    return Path(os.path.realpath(Path(ufo_path).absolute().parent))


@dataclass(frozen=True)
class UfoFeatures:
    """A UFO's features.fea with its includes resolved and checked: what every parse and compile uses."""

    text: str
    """features.fea as stored in the UFO, include statements and all."""
    inlined: str
    """The same with each ``include()`` replaced by the text of the file it names, between marker comments."""
    tree: fea_ast.FeatureFile
    """``inlined`` parsed by feaLib."""
    root: Path | None
    """The real folder includes resolve against (None: a UFO only in memory, which may include nothing)."""
    lines: tuple[tuple[int, str, int], ...]
    """``(first line in inlined, file label, its line there)`` per inlined run, to map errors back."""

    def describe(self, error: BaseException) -> str:
        """One line for an error feaLib or ufo2ft raised on ``inlined``; included files' text is never quoted."""
        return _describe(error, self.lines)


def _describe(error: BaseException, lines: Sequence[tuple[int, str, int]]) -> str:
    location = getattr(error, "location", None)
    if not (isinstance(error, FeatureLibError) and location is not None and location.line and lines):
        return one_line(error)
    top = lines[0][1]
    label, line = top, location.line
    for start, run_label, run_line in lines:
        if start > location.line:
            break
        label, line = run_label, run_line + location.line - start
    if label != top:
        return f"line {line} of {label}, which it includes, is not valid there"
    return f"{label} line {line}: {one_line(error.args[0] if error.args else error)}"


def read_features(text: str, glyph_names: Iterable[str], ufo_path: Path | None, root: Path | None = None) -> UfoFeatures:
    """Resolve, check and inline the includes of a UFO's features.fea, then parse it.

    Args:
        text: the features.fea text.
        glyph_names: the UFO's glyphs (feaLib uses them to tell glyph ranges from hyphenated names).
        ufo_path: the UFO; names the files in errors, and its folder is the include root by default.
            None for a UFO only in memory: then any include is refused (it has nothing to resolve against).
        root: the folder includes resolve against and must stay inside (a designspace's folder);
            default :func:`include_root` of ``ufo_path``.

    Raises:
        InputFontError: an include names a file outside ``root`` (absolute, ``..``, a symbolic link out),
            a missing or non-regular file or one not UTF-8, includes nest deeper than five, or the
            result does not parse. The message never quotes an included file's text.
    """
    if root is not None:
        root = Path(os.path.realpath(root))
    elif ufo_path is not None:
        root = include_root(ufo_path)
    inliner = _Inliner(ufo_path, root)
    inliner.inline(text, inliner.label, 0)
    inlined = "".join(inliner.parts)
    try:
        tree = Parser(io.StringIO(inlined), glyphNames=list(glyph_names), followIncludes=False).parse()
    except FeatureLibError as error:
        raise InputFontError(
            f"{inliner.label} does not parse ({_describe(error, inliner.lines)}); fix it so ufo2ft can compile it."
        ) from error
    return UfoFeatures(text=text, inlined=inlined, tree=tree, root=inliner.root, lines=tuple(inliner.lines))


class _Inliner:
    """Builds the inlined feature text, one checked include at a time, and the line map back to files."""

    def __init__(self, ufo_path: Path | None, root: Path | None) -> None:
        self.root = root
        self.label = f"{ufo_path.name}/features.fea" if ufo_path is not None else "features.fea"
        self.parts: list[str] = []
        self.lines: list[tuple[int, str, int]] = []
        self._line = 1

    def _append(self, text: str, label: str, line: int) -> None:
        self.lines.append((self._line, label, line))
        self.parts.append(text)
        self._line += text.count("\n")

    def _refuse(self, token: str, why: str) -> InputFontError:
        return InputFontError(
            f"{self.label} includes {token[:120]!r}, {why}; wai-font reads included feature files only from "
            f"inside {self.root}, by paths relative to it."
        )

    def _read(self, token: str, depth: int) -> str:
        if self.root is None:
            raise InputFontError(f"{self.label} includes {token[:120]!r}, but the UFO is only in memory: "
                                 "save it in a folder so its includes resolve.")
        if depth >= MAX_INCLUDE_DEPTH:
            raise self._refuse(token, f"nested more than {MAX_INCLUDE_DEPTH} includes deep (an include cycle?)")
        path = Path(token) if os.path.isabs(token) else self.root / token
        real = Path(os.path.realpath(path))
        # Checked before the file is opened: nothing outside the root is ever read.
        if real != self.root and self.root not in real.parents:
            raise self._refuse(token, "which resolves outside the folder holding the UFO")
        if not real.exists():
            raise InputFontError(f"{self.label} includes {token[:120]!r}, which is not in {self.root}; include paths are "
                                 "relative to the folder holding the UFO, as in fontmake.")
        if not real.is_file():
            raise self._refuse(token, "which is not a regular file")
        try:
            return real.read_bytes().decode("utf-8-sig")
        except OSError as error:
            raise self._refuse(token, f"which cannot be read ({error.strerror})") from error
        except UnicodeDecodeError as error:
            raise self._refuse(token, "which is not UTF-8 text") from error

    def inline(self, text: str, label: str, depth: int) -> None:
        lexer = Lexer(text, label)
        done = 0
        try:
            for token_type, token, location in lexer:
                if token_type is not Lexer.NAME or token != "include":
                    continue
                start = lexer.pos_ - len(token)
                file_type, file_token, _ = next(lexer)
                if file_type is not Lexer.FILENAME:
                    raise FeatureLibError("Expected file name", location)
                shown = " ".join(file_token.split())
                self._append(text[done:start] + "\n", label, location.line - text.count("\n", done, start))
                self._append(f"# wai-font: inlined from {shown}\n", label, location.line)
                self.inline(self._read(file_token, depth), file_token, depth + 1)
                self._append(f"# wai-font: end of {shown}\n", label, location.line)
                done = lexer.pos_
        except FeatureLibError as error:
            if error.location is None or error.location.file != label or label == self.label:
                raise InputFontError(f"{self.label} does not parse ({one_line(error)}); fix it so ufo2ft can compile it.") from error
            raise InputFontError(
                f"{label}, included from {self.label}, does not parse at line {error.location.line}; fix it so "
                "ufo2ft can compile it."
            ) from error
        # An included file's last line ends here, so the marker after it starts a line of its own.
        self._append(text[done:] + ("\n" if depth else ""), label, text.count("\n", 0, done) + 1)


def _check_generated_features(records: Sequence[Mapping[str, str]], features: UfoFeatures, glyph_names: Iterable[str],
                              path: Path) -> None:
    """The features the writer will add parse after the designer's: the source's did, so a failure is wai-font's."""
    blocks = alternate_feature_blocks(records, feature_file_tags(features.tree), path.name)
    text = features.inlined + "\n" + "\n".join(block.asFea() for block in blocks)
    try:
        Parser(io.StringIO(text), glyphNames=list(glyph_names), followIncludes=False).parse()
    except FeatureLibError as error:
        raise OutputError(
            f"The feature code wai-font adds to {path.name} does not parse ({one_line(error)}); this is a wai-font "
            "bug, please report it; nothing was written."
        ) from error


def one_line(error: object) -> str:
    """An error's text on one line, cut to a length a terminal line can show."""
    text = " ".join(str(error).split())
    return text if len(text) <= 300 else text[:297] + "..."


def wai_records(ufo: ufoLib2.Font, path: Path) -> list[dict[str, str]]:
    """The ``org.waifont.alternates`` records of a UFO, checked: a list of dicts of four strings (and a version).

    Raises:
        InputFontError: the record is not such a list (edited by hand, or written by something else).
    """
    records = ufo.lib.get(LIB_KEY, [])
    problem = None if isinstance(records, list) else f"is a {type(records).__name__}, not a list"
    for index, record in enumerate(records if problem is None else []):
        if not isinstance(record, Mapping) or not all(isinstance(record.get(key), str) for key in _LIB_RECORD_KEYS):
            problem = f"entry {index} is not a dict of the strings {', '.join(_LIB_RECORD_KEYS)}"
            break
    if problem is not None:
        raise InputFontError(
            f"{path.name}/lib.plist: the wai-font record {LIB_KEY!r} is damaged ({problem}); "
            "remove that key to treat the UFO as one without wai-font alternates."
        )
    # "version" (the wai-font that added it) is absent in records written before it was kept.
    return [{key: record[key] for key in (*_LIB_RECORD_KEYS, "version") if isinstance(record.get(key), str)}
            for record in records]


def inspect_ufo(font: FontSource) -> FontInfo:
    """Describe a UFO source: its features, free stylistic sets and the alternates wai-font added."""
    ufo = font.ufo
    features = read_features(ufo.features.text or "", ufo.keys(), Path(font.path))
    records = [r for r in wai_records(ufo, Path(font.path)) if r["name"] in ufo]
    tags = feature_file_tags(features.tree) | record_tags(records) | ({"salt"} if records else set())
    if ufo.kerning:
        tags.add("kern")
    if _has_mark_anchors(ufo):
        tags.add("mark")
    found = tuple(
        WaiAlternate(
            base=r["base"],
            name=r["name"],
            concept=r["concept"],
            feature_tag=r["feature"] or None,
            salt_index=salt_index(records, r["base"], r["name"]),
            version=r.get("version"),
        )
        for r in records
    )
    return FontInfo(
        path=str(font.path),
        format="ufo",
        flavor="UFO",
        family=font.family,
        style=font.style,
        glyph_count=len(ufo),
        is_variable=False,
        axes=(),
        features=tuple(sorted(tags)),
        free_stylistic_sets=free_sets(tags),
        alternates=found,
        concepts=group_concepts(found),
    )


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
            _storable(np.asarray(contour, dtype=np.float64), name)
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
    integer coordinates (:func:`_storable`), straight segments as ``line`` points. A ufoLib2 or defcon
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


def _storable(points_font: np.ndarray, glyph: str) -> np.ndarray:
    """``points_font`` rounded to whole font units, after refusing what no font can store.

    Raises:
        GlyphError: a coordinate is NaN, infinite or beyond +-32767 font units, where rounding to an
            integer would wrap around (1e300 becomes -9223372036854775808) instead of failing.
    """
    if not np.all(np.isfinite(points_font)):
        raise GlyphError(f"The alternate {glyph!r} has a coordinate that is not a finite number (NaN or infinity); "
                         "fix its outline, nothing was written.")
    rounded = np.rint(points_font)
    peak = float(np.abs(rounded).max(initial=0.0))
    if peak > MAX_COORDINATE:
        raise GlyphError(f"The alternate {glyph!r} has a coordinate of {peak:g} font units, beyond the "
                         f"+-{MAX_COORDINATE} a font can hold; draw it within the glyph's em, nothing was written.")
    return rounded


def _ufo_points(points_font: np.ndarray, glyph: str) -> list[Point]:
    """UFO points of a closed cubic contour, rounded to integers (:func:`_storable`); zero-length segments dropped."""
    rounded = _storable(points_font, glyph).astype(np.int64)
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








def _has_mark_anchors(ufo: ufoLib2.Font) -> bool:
    names = {a.name for glyph in ufo for a in glyph.anchors if a.name}
    return any(n.startswith("_") and n[1:] in names for n in names)


def _mark_compiled(ttfont, records: Sequence[Mapping[str, str]], production: object) -> None:
    """Give a font compiled from a UFO the marker records a binary write leaves, one per concept.

    The binary then tells its alternates, and the version that made them, from a designer's glyphs as
    a font wai-font wrote directly does, and a next concept added to it keeps its family name. Names are
    the compiled ones: ufo2ft gives glyphs their ``public.postscriptNames`` production names (``production``).
    """
    production = production if isinstance(production, Mapping) else {}
    compiled = set(ttfont.getGlyphOrder())
    runs: dict[tuple[str, str, str | None], list[str]] = {}
    for record in records:
        name = next((n for n in (production.get(record["name"]), record["name"]) if n in compiled), None)
        if name is not None:
            runs.setdefault((record["concept"], record["feature"], record.get("version")), []).append(name)
    for (concept, _, version), names in runs.items():
        text = marker_text(concept, names, version)
        ttfont["name"].addMultilingualName({"en": text}, ttFont=ttfont, minNameID=256, mac=False)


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

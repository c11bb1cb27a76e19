"""A UFO's ``features.fea`` with its ``include()`` statements resolved, checked and inlined.

``include()`` statements in features.fea resolve as ufo2ft resolves them: every one, nested or not,
relative to the folder that holds the UFO (ufo2ft's ``feaIncludeDir``, :func:`include_base`), whatever
the current directory. They may reach anywhere inside the *project root* (:func:`project_root`: the
nearest folder above the source holding ``.git``, else the folder of the designspace or of the UFO
given alone; ``--include-root`` sets it), and nowhere else: an absolute path, ``../`` out of the root,
or a symbolic link leaving it is refused before the file is opened, and so is anything that is not a
regular file (a device, a FIFO), so a UFO cannot make wai-font read (or quote in an error) any other
file on the machine. Includes nest at most :data:`MAX_INCLUDE_DEPTH` deep (feaLib's own limit, which
also stops cycles).

Every parse and compile of a UFO's features goes through :func:`read_features`, which reads each
included file once, checks it, and inlines it between marker comments (``# wai-font: inlined from
x.fea`` ... ``# wai-font: end of x.fea``); ufo2ft then compiles the inlined text and never opens an
include itself. A :class:`UfoFeatures` keeps the map from inlined lines back to files, so an error
says ``line 3 of kern.fea``, never the included text. :func:`one_line` is the one way a UFO error's
text is put on one line.

A UFO saved somewhere else keeps its include statements: :func:`relocate_includes` rewrites each
include's path so it resolves from the new folder to the same file, and where that is impossible (an
included file whose own includes would then miss, or a file outside the new source's project root)
writes a copy of that included file beside the output, once, with its include paths rewritten.
"""

from __future__ import annotations

import io
import os
from collections.abc import Callable, Iterable, Mapping, MutableMapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from fontTools.feaLib import ast as fea_ast
from fontTools.feaLib.error import FeatureLibError
from fontTools.feaLib.lexer import Lexer
from fontTools.feaLib.parser import Parser

from wai_font.errors import InputFontError

MAX_INCLUDE_DEPTH = 5
"""Nested ``include()`` levels allowed: feaLib's own limit (it also stops include cycles)."""


def include_base(ufo_path: Path) -> Path:
    """The folder ``include()`` paths of a UFO resolve against: the one holding the UFO (as ufo2ft does), real."""
    return Path(os.path.realpath(Path(ufo_path).absolute().parent))


def project_root(folder: Path) -> Path:
    """The folder includes may reach into: the nearest one at or above ``folder`` holding ``.git``, else ``folder``.

    ``folder`` is the designspace's folder, or the one holding a UFO given alone; the result is real.
    """
    start = Path(os.path.realpath(Path(folder).absolute()))
    for candidate in (start, *start.parents):
        if os.path.lexists(candidate / ".git"):
            return candidate
    return start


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
    """The real folder included files must lie in: the project root (None: a UFO only in memory, which may
    include nothing)."""
    base: Path | None
    """The real folder include paths resolve against: the one holding the UFO (None: only in memory)."""
    lines: tuple[tuple[int, str, int], ...]
    """``(first line in inlined, file label, its line there)`` per inlined run, to map errors back."""
    files: Mapping[Path, str]
    """Each included file's text, by its real path (kept to rewrite include paths, never shown)."""
    links: Mapping[Path | None, tuple[tuple[int, int, Path], ...]]
    """Per file (None: features.fea itself), each include's path token as ``(start, end, real file)`` offsets."""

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
        ufo_path: the UFO; names the files in errors, and include paths resolve against its folder.
            None for a UFO only in memory: then any include is refused (it has nothing to resolve against).
        root: the project root included files must lie in (:func:`project_root`, or ``--include-root``);
            default :func:`project_root` of the UFO's folder.

    Raises:
        InputFontError: an include names a file outside ``root`` (absolute, ``..``, a symbolic link out),
            a missing or non-regular file or one not UTF-8, includes nest deeper than five, or the
            result does not parse. The message never quotes an included file's text.
    """
    base = include_base(ufo_path) if ufo_path is not None else None
    if root is not None:
        root = Path(os.path.realpath(root))
    elif base is not None:
        root = project_root(base)
    inliner = _Inliner(ufo_path, root, base)
    inliner.inline(text, inliner.label, 0, None)
    inlined = "".join(inliner.parts)
    try:
        tree = Parser(io.StringIO(inlined), glyphNames=list(glyph_names), followIncludes=False).parse()
    except FeatureLibError as error:
        raise InputFontError(
            f"{inliner.label} does not parse ({_describe(error, inliner.lines)}); fix it so ufo2ft can compile it."
        ) from error
    return UfoFeatures(text=text, inlined=inlined, tree=tree, root=inliner.root, base=base,
                       lines=tuple(inliner.lines), files=dict(inliner.files),
                       links={key: tuple(value) for key, value in inliner.links.items()})


class _Inliner:
    """Builds the inlined feature text, one checked include at a time, and the line map back to files."""

    def __init__(self, ufo_path: Path | None, root: Path | None, base: Path | None) -> None:
        self.root = root
        self.base = base
        self.label = f"{ufo_path.name}/features.fea" if ufo_path is not None else "features.fea"
        self.parts: list[str] = []
        self.lines: list[tuple[int, str, int]] = []
        self.files: dict[Path, str] = {}
        self.links: dict[Path | None, list[tuple[int, int, Path]]] = {None: []}
        self._line = 1

    def _append(self, text: str, label: str, line: int) -> None:
        self.lines.append((self._line, label, line))
        self.parts.append(text)
        self._line += text.count("\n")

    def _refuse(self, token: str, why: str) -> InputFontError:
        return InputFontError(
            f"{self.label} includes {token[:120]!r}, {why}; wai-font reads included feature files only from "
            f"inside the project root {self.root}, by paths relative to the folder holding the UFO (give "
            "--include-root DIR to widen it)."
        )

    def _read(self, token: str, depth: int) -> tuple[Path, str]:
        if self.root is None or self.base is None:
            raise InputFontError(f"{self.label} includes {token[:120]!r}, but the UFO is only in memory: "
                                 "save it in a folder so its includes resolve.")
        if depth >= MAX_INCLUDE_DEPTH:
            raise self._refuse(token, f"nested more than {MAX_INCLUDE_DEPTH} includes deep (an include cycle?)")
        if os.path.isabs(token):
            raise self._refuse(token, "an absolute path")
        real = Path(os.path.realpath(self.base / token))
        # Checked before the file is opened: nothing outside the root is ever read.
        if real != self.root and self.root not in real.parents:
            raise self._refuse(token, "which resolves outside the project root")
        if not os.path.lexists(real):
            raise InputFontError(f"{self.label} includes {token[:120]!r}, which is not in {self.base}; include paths are "
                                 "relative to the folder holding the UFO, as in fontmake.")
        if not real.is_file():
            raise self._refuse(token, "which is not a regular file")
        if real in self.files:
            return real, self.files[real]
        try:
            text = real.read_bytes().decode("utf-8-sig")
        except OSError as error:
            raise self._refuse(token, f"which cannot be read ({error.strerror})") from error
        except UnicodeDecodeError as error:
            raise self._refuse(token, "which is not UTF-8 text") from error
        self.files[real] = text
        return real, text

    def inline(self, text: str, label: str, depth: int, key: Path | None) -> None:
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
                real, included = self._read(file_token, depth)
                # The token sits between the parentheses the lexer just passed.
                links = self.links.setdefault(key, [])
                span = (lexer.pos_ - 1 - len(file_token), lexer.pos_ - 1, real)
                if span not in links:
                    links.append(span)
                self.links.setdefault(real, [])
                self.inline(included, file_token, depth + 1, real)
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


def _inside(path: Path, root: Path) -> bool:
    return path == root or root in path.parents


def _rewritten(text: str, spans: Sequence[tuple[int, int, Path]], tokens: Sequence[str]) -> str:
    out, done = [], 0
    for (start, end, _), token in zip(spans, tokens):
        out += [text[done:start], token]
        done = end
    return "".join(out) + text[done:]


def relocate_includes(features: UfoFeatures, new_base: Path, copies: Path,
                      written: MutableMapping[Path, str], rewrite: Callable[[str], str] | None = None) -> str:
    """features.fea for the same UFO saved in the folder ``new_base``, its includes still includes.

    Each include path is rewritten (only the path, between its parentheses) to reach the same file from
    ``new_base``, as ufo2ft resolves it there. An included file is used where it is, unless it lies
    outside the project root the new source gets by default (:func:`project_root` of ``new_base``, so
    the written source is read again without ``--include-root``) or one of its own includes would miss
    from ``new_base``; then a copy of it, include paths rewritten, goes to ``copies/<its path in the
    input's project root>``.

    Args:
        features: the UFO's features as :func:`read_features` read them.
        new_base: the folder the new UFO is saved in.
        copies: the folder beside the output that copies go into.
        written: copy path -> text, shared by every UFO of one output (a family's masters) so each copy
            is written once; this call adds its copies.
        rewrite: a change the new source's feature text needs (a renamed family's ``nameid 25``), applied to
            features.fea and every included file; an included file it changes is copied, never edited.

    Returns:
        The new features.fea text: the designer's, byte for byte, apart from include paths.
    """
    change = rewrite or (lambda text: text)
    if features.root is None or features.base is None or not features.links.get(None):
        return change(features.text)
    new_base = Path(os.path.realpath(new_base))
    new_root = project_root(new_base)
    placed: dict[Path, Path] = {}

    def target_tokens(key: Path | None) -> list[str]:
        tokens = []
        for start, end, real in features.links.get(key, ()):
            target = place(real)
            text = features.text if key is None else features.files[key]
            token = text[start:end]
            if Path(os.path.realpath(new_base / token)) != target:
                token = Path(os.path.relpath(target, new_base)).as_posix()
            tokens.append(token)
        return tokens

    def place(real: Path) -> Path:
        if real in placed:
            return placed[real]
        tokens = target_tokens(real)
        spans = features.links.get(real, ())
        text = features.files[real]
        unchanged = all(text[start:end] == token for (start, end, _), token in zip(spans, tokens))
        if unchanged and _inside(real, new_root) and change(text) == text:
            placed[real] = real
            return real
        first = Path(os.path.realpath(copies)) / os.path.relpath(real, features.root)
        copy, content, number = first, change(_rewritten(text, spans, tokens)), 2
        while written.get(copy, content) != content:  # another master needs this file with other paths
            copy, number = first.with_name(f"{first.stem}-{number}{first.suffix}"), number + 1
        written[copy] = content
        placed[real] = copy
        return copy

    return change(_rewritten(features.text, features.links[None], target_tokens(None)))


def one_line(error: object) -> str:
    """An error's text on one line, cut to a length a terminal line can show."""
    text = " ".join(str(error).split())
    return text if len(text) <= 300 else text[:297] + "..."

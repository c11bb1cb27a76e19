"""A UFO's ``features.fea`` with its ``include()`` statements resolved, checked and inlined.

``include()`` statements in features.fea resolve as ufo2ft resolves them (relative to the folder that
holds the UFO, whatever the current directory, :func:`include_root`), and only inside that folder: an
absolute path elsewhere, ``../`` out of it, or a symbolic link leaving it is refused before the file is
opened, so a UFO cannot make wai-font read (or quote in an error) any other file on the machine.
Includes nest at most :data:`MAX_INCLUDE_DEPTH` deep (feaLib's own limit, which also stops cycles).

Every parse and compile of a UFO's features goes through :func:`read_features`, which reads each
included file once, checks it, and inlines it between marker comments (``# wai-font: inlined from
x.fea`` ... ``# wai-font: end of x.fea``); ufo2ft then compiles the inlined text and never opens an
include itself. A :class:`UfoFeatures` keeps the map from inlined lines back to files, so an error
says ``line 3 of kern.fea``, never the included text. :func:`one_line` is the one way a UFO error's
text is put on one line.
"""

from __future__ import annotations

import io
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from fontTools.feaLib import ast as fea_ast
from fontTools.feaLib.error import FeatureLibError
from fontTools.feaLib.lexer import Lexer
from fontTools.feaLib.parser import Parser

from wai_font.errors import InputFontError

MAX_INCLUDE_DEPTH = 5
"""Nested ``include()`` levels allowed: feaLib's own limit (it also stops include cycles)."""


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


def one_line(error: object) -> str:
    """An error's text on one line, cut to a length a terminal line can show."""
    text = " ".join(str(error).split())
    return text if len(text) <= 300 else text[:297] + "..."

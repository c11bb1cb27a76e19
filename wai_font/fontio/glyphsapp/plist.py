"""The text of a Glyphs file as spans: where each value sits, so additions go in and every other byte stays.

A ``.glyphs`` file (and each file of a ``.glyphspackage``) is an OpenStep property list: dicts
``{key = value; ...}``, lists ``(a, b)``, quoted or bare strings. glyphsLib reads it into objects and
writes it again in its own way, which is close to Glyphs' but not byte for byte (number formatting,
quoting, keys it does not know). wai-font therefore never rewrites the file through glyphsLib: it
parses the text once more here into :class:`Node` values that remember their offsets, and the writer
(:mod:`wai_font.fontio.glyphsapp.writer`) splices its additions between them, so what it does not touch
keeps its bytes.

The parser knows the whole grammar Glyphs writes: quoted strings with backslash escapes, bare strings,
``<hex data>``, ``/* */`` and ``//`` comments, and a trailing ``;`` or ``,`` before a closing bracket.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

_TOKEN = re.compile(
    r"""\s+|/\*.*?\*/|//[^\n]*|"(?:[^"\\]|\\.)*"|<[0-9A-Fa-f\s]*>|[{}()=;,]|[^\s{}()=;,"<>]+""",
    re.DOTALL,
)
_ESCAPE = re.compile(r"\\(.)", re.DOTALL)
_NAMED = {"n": "\n", "t": "\t", "r": "\r", "a": "\a", "b": "\b", "f": "\f", "v": "\v"}


class PlistSyntaxError(ValueError):
    """The text is no OpenStep property list; the message says where."""


@dataclass
class Node:
    """One value of the text: its kind, its span and, for dicts and lists, its members."""

    kind: str
    """``dict``, ``list`` or ``string``."""
    start: int
    """Offset of its first character."""
    end: int
    """Offset just after its last character."""
    value: str = ""
    """A string's text (escapes undone); empty for dicts and lists."""
    entries: list[tuple[str, Node, int]] = field(default_factory=list)
    """A dict's ``(key, value, start of the key)`` in file order."""
    items: list[Node] = field(default_factory=list)
    """A list's members in order."""

    def get(self, key: str) -> Node | None:
        """A dict's value for ``key``, or None."""
        return next((value for name, value, _ in self.entries if name == key), None)

    def entry_start(self, key: str) -> int | None:
        """Where a dict's ``key = value;`` entry starts, or None."""
        return next((start for name, _, start in self.entries if name == key), None)


def _unquote(token: str) -> str:
    if not token.startswith('"'):
        return token
    return _ESCAPE.sub(lambda match: _NAMED.get(match.group(1), match.group(1)), token[1:-1])


def parse(text: str, skip: frozenset[str] = frozenset()) -> Node:
    """The root value of ``text`` with every span.

    ``skip``: dict keys whose values are only measured, not read (a glyph's ``layers``, the bulk of a
    file, when only glyph names and spans are needed): their node has its kind and span, no members.

    Raises:
        PlistSyntaxError: an unbalanced bracket, a missing ``=``, text after the root, an unterminated string.
    """
    if _TOKEN.sub("", text):
        raise PlistSyntaxError("an unterminated string or stray character")
    tokens = [(match.group(), match.start()) for match in _TOKEN.finditer(text)
              if not match.group().isspace() and not match.group().startswith(("/*", "//"))]
    position = 0

    def skipped() -> Node:
        nonlocal position
        token, start = tokens[position]
        if token not in "{(":
            return value()
        depth = 0
        for index in range(position, len(tokens)):
            mark = tokens[index][0]
            if mark in ("{", "("):
                depth += 1
            elif mark in ("}", ")"):
                depth -= 1
                if depth == 0:
                    position = index + 1
                    return Node("dict" if token == "{" else "list", start, tokens[index][1] + 1)
        raise fail("a bracket that is never closed")

    def fail(what: str) -> PlistSyntaxError:
        where = tokens[position][1] if position < len(tokens) else len(text)
        line = text.count("\n", 0, where) + 1
        return PlistSyntaxError(f"{what} at line {line}")

    def value() -> Node:
        nonlocal position
        if position >= len(tokens):
            raise fail("the text ends where a value should be")
        token, start = tokens[position]
        position += 1
        if token == "{":
            node = Node("dict", start, start)
            while position < len(tokens) and tokens[position][0] != "}":
                key_token, key_start = tokens[position]
                if key_token in "{}()=;,":
                    raise fail(f"{key_token!r} where a key should be")
                position += 1
                if position >= len(tokens) or tokens[position][0] != "=":
                    raise fail("a key without '='")
                position += 1
                key = _unquote(key_token)
                member = skipped() if key in skip and position < len(tokens) else value()
                node.entries.append((key, member, key_start))
                if position < len(tokens) and tokens[position][0] == ";":
                    position += 1
                elif position < len(tokens) and tokens[position][0] != "}":
                    raise fail("a dict entry without ';'")
            if position >= len(tokens):
                raise fail("a dict that is never closed")
            node.end = tokens[position][1] + 1
            position += 1
            return node
        if token == "(":
            node = Node("list", start, start)
            while position < len(tokens) and tokens[position][0] != ")":
                node.items.append(value())
                if position < len(tokens) and tokens[position][0] == ",":
                    position += 1
                elif position < len(tokens) and tokens[position][0] != ")":
                    raise fail("list members without ','")
            if position >= len(tokens):
                raise fail("a list that is never closed")
            node.end = tokens[position][1] + 1
            position += 1
            return node
        if token in "}),;=":
            raise fail(f"{token!r} where a value should be")
        return Node("string", start, start + len(token), value=_unquote(token))

    root = value()
    if position != len(tokens):
        raise fail("text after the end")
    return root


def quoted(text: str) -> str:
    """``text`` as a value Glyphs writes: bare when it is a plain word, else quoted with escapes."""
    if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_.]*", text) and text not in ("nil",):
        return text
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'

"""``wai-font review``: a local page to choose each glyph's candidate and drop what should go.

The page shows, per concept and glyph, every candidate drawn by the browser from the written font itself
(embedded as a ``data:`` URL, so the page loads nothing else): the concept word and a pangram with the
letter set in that candidate (``font-feature-settings: "salt" N`` on the letter alone, N the value
HarfBuzz reaches it with), at the default and at both ends of every axis of a variable font, with the
scores the build's report (``STEM.report.json`` beside the font) gives it. A click on a candidate chooses
it, "drop" marks a glyph's alternates (or a whole concept's) for removal, and "save" sends the choices
back; the server applies them with the very calls of ``wai-font choose`` and ``wai-font remove``
(:mod:`wai_font.fontio.editing`), each write atomic, and the page reloads from the written font.

What keeps it local: the server binds 127.0.0.1 only, on a free port; every address starts with a
random token (``http://127.0.0.1:PORT/TOKEN/``) and any other path is a 404; a request whose ``Host``
(or ``Origin``) is not that address is refused, so another site cannot reach it through DNS tricks; the
page's Content-Security-Policy forbids every load but its own inline style, script and font. What the page
sends is a list of concept, glyph and candidate number, each matched against the font's own candidates
(:func:`apply_changes`): no name from the page is ever used as a path, and the only file written is the
one font under review (FONT in place, or the ``-o`` output given when the server started).
"""

from __future__ import annotations

import base64
import html
import io
import json
import logging
import secrets
import threading
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

from wai_font.errors import ConfigError, WaiFontError
from wai_font.fontio import inspect_font, open_font
from wai_font.fontio.editing import (
    CandidateGroup,
    candidate_groups,
    choose_candidate,
    find_candidate,
    removal,
    remove_concept,
)
from wai_font.proof.preview import compile_ufo_for_preview, is_source
from wai_font.proof.specimen import sample_pangram, sample_word

log = logging.getLogger(__name__)

MAX_REQUEST_BYTES = 65536
"""The largest save request the server reads: a list of choices is a few hundred bytes."""
_MIME = {b"wOF2": ("font/woff2", "woff2"), b"wOFF": ("font/woff", "woff"), b"OTTO": ("font/otf", "opentype")}


@dataclass
class ReviewState:
    """The font under review: where it is read from and written to."""

    source: Path
    """The font shown now (FONT, then the output once a save wrote it)."""
    output: Path
    """Where a save writes (FONT itself in place, or the ``-o`` output)."""
    face: int | None = None
    """A collection's face (the first save writes that face alone)."""
    include_root: Path | None = None
    """A source's ``--include-root``."""
    scores: dict[str, dict] = field(default_factory=dict)
    """Candidate glyph -> its scores, from FONT's report (:func:`report_scores`); kept across saves."""
    lock: threading.Lock = field(default_factory=threading.Lock)
    """One save at a time."""


def report_scores(font_path: Path) -> dict[str, dict]:
    """Candidate glyph -> its scores, from the build's report beside the font (``STEM.report.json``; empty
    without one, as for a font ``wai-font add`` wrote)."""
    report = font_path.with_name(f"{font_path.stem}.report.json")
    try:
        data = json.loads(report.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    found: dict[str, dict] = {}
    for entry in (data.get("glyphs") or {}).values() if isinstance(data, dict) else ():
        if not isinstance(entry, dict):
            continue
        for candidate in entry.get("candidates") or []:
            if isinstance(candidate, dict) and isinstance(candidate.get("alternate"), str):
                found[candidate["alternate"]] = candidate.get("scores") or {}
        if isinstance(entry.get("alternate"), str) and isinstance(entry.get("scores"), dict):
            found.setdefault(entry["alternate"], entry["scores"])
    return found


def _axis_ends(data: bytes) -> list[tuple[str, str]]:
    """(caption, CSS font-variation-settings) for the default and both ends of every axis."""
    from fontTools.ttLib import TTFont

    font = TTFont(io.BytesIO(data), lazy=True)
    if "fvar" not in font:
        return [("", "normal")]
    ends = [("default", "normal")]
    for axis in font["fvar"].axes:
        for value in (axis.minValue, axis.maxValue):
            ends.append((f"{axis.axisTag} {value:g}", f'"{axis.axisTag}" {value:g}'))
    return ends


def _marked(text: str, char: str, salt: int | None) -> str:
    """``text`` as HTML, each ``char`` in a span with ``salt`` set (the candidate), the rest as typed."""
    style = f' style="font-feature-settings: &quot;salt&quot; {salt}"' if salt else ""
    return "".join(f'<span class="alt"{style}>{html.escape(c)}</span>' if c == char else html.escape(c) for c in text)


def review_page(state: ReviewState, token: str) -> str:
    """The page for the font under review (a pure function of the font and its report)."""
    source = open_font(state.source, state.face, state.include_root)
    groups = candidate_groups(source)
    alternates = {alt.name: alt for alt in inspect_font(source).alternates}
    data = compile_ufo_for_preview(state.source) if is_source(state.source) else state.source.read_bytes()
    mime, css_format = _MIME.get(data[:4], ("font/ttf", "truetype"))
    characters: dict[str, str] = {}
    for code, name in sorted(source.character_map().items()):
        characters.setdefault(name, chr(code))
    scores = state.scores
    ends = _axis_ends(data)
    sections = []
    for number, group in enumerate(groups):
        char = characters.get(group.base, "")
        rows = []
        for rank, name in enumerate(group.names, start=1):
            alt = alternates.get(name)
            salt = alt.salt_index if alt is not None else None
            shown = " ".join(f"{key} {value:.3f}" if isinstance(value, float) else f"{key} {value}"
                             for key, value in sorted(scores.get(name, {}).items())) or "no scores in a report"
            samples = "".join(
                f'<div class="sample" style="font-variation-settings: {html.escape(css)}">'
                f'<span class="where">{html.escape(caption)}</span>'
                f'<span class="word">{_marked(sample_word(group.concept, char), char, salt)}</span> '
                f'<span class="pangram">{_marked(sample_pangram(char), char, salt)}</span></div>'
                for caption, css in ends)
            first = " first" if name == group.first else ""
            rows.append(f'<div class="candidate{first}" data-group="{number}" data-candidate="{rank}" '
                        f'id="g{number}c{rank}"><div class="label">candidate {rank}: {html.escape(name)} '
                        f'&middot; salt {salt or "-"} &middot; {html.escape(shown)}</div>{samples}</div>')
        sections.append(f'<section data-group="{number}" data-concept="{html.escape(group.concept)}" '
                        f'data-base="{html.escape(group.base)}"><h2>{html.escape(group.base)} &middot; '
                        f'{html.escape(group.concept)!s} <button type="button" class="drop" id="drop{number}">drop '
                        f'{html.escape(group.base)}</button></h2>{"".join(rows)}</section>')
    face = (f'@font-face {{ font-family: "WaiReview"; src: url("data:{mime};base64,'
            f'{base64.b64encode(data).decode("ascii")}") format("{css_format}"); }}')
    return (f'<!doctype html>\n<html lang="en"><head><meta charset="utf-8"><title>Review {html.escape(source.path.name)}'
            f"</title>\n<style>\n{face}\n{_STYLE}</style></head>\n<body>\n"
            f"<h1>{html.escape(source.family)} &middot; {html.escape(state.output.name)}</h1>\n"
            f'<p>Click a candidate to choose it; "drop" removes a glyph\'s alternates. '
            f'<button type="button" id="save">save</button> <span id="status"></span></p>\n'
            f"{''.join(sections)}\n<script>const TOKEN = {json.dumps(token)};\n{_SCRIPT}</script>\n</body></html>\n")


_STYLE = """
body { font-family: sans-serif; margin: 24px; color: #222; }
section { border-top: 1px solid #ccc; margin-top: 16px; }
.candidate { border: 2px solid transparent; padding: 6px; margin: 6px 0; cursor: pointer; }
.candidate.first { border-color: #2a7; }
.candidate.chosen { border-color: #27c; background: #eef5ff; }
section.dropped .candidate { opacity: 0.3; }
.label, .where { color: #888; font-size: 12px; }
.where { display: inline-block; width: 120px; }
.sample { white-space: nowrap; overflow: hidden; }
.word, .pangram { font-family: "WaiReview"; }
.word { font-size: 64px; }
.pangram { font-size: 24px; }
"""

_SCRIPT = """
const chosen = {}, dropped = {};
for (const row of document.querySelectorAll('.candidate')) {
  row.addEventListener('click', () => {
    const group = row.dataset.group;
    chosen[group] = Number(row.dataset.candidate);
    for (const other of document.querySelectorAll(`.candidate[data-group="${group}"]`)) {
      other.classList.toggle('chosen', other === row);
    }
  });
}
for (const section of document.querySelectorAll('section')) {
  section.querySelector('.drop').addEventListener('click', () => {
    dropped[section.dataset.group] = !dropped[section.dataset.group];
    section.classList.toggle('dropped', dropped[section.dataset.group]);
  });
}
document.getElementById('save').addEventListener('click', async () => {
  const changes = [];
  for (const section of document.querySelectorAll('section')) {
    const group = section.dataset.group, what = {concept: section.dataset.concept, glyph: section.dataset.base};
    if (dropped[group]) changes.push({...what, drop: true});
    else if (chosen[group]) changes.push({...what, candidate: chosen[group]});
  }
  const status = document.getElementById('status');
  status.textContent = 'saving...';
  const answer = await fetch(`/${TOKEN}/save`, {method: 'POST', headers: {'Content-Type': 'application/json'},
                                                 body: JSON.stringify({changes})});
  const result = await answer.json();
  status.textContent = result.message;
  document.body.dataset.saved = answer.ok ? 'yes' : 'no';
  if (answer.ok) setTimeout(() => location.reload(), 300);
});
"""


def _parsed_changes(payload: object) -> list[tuple[str, str, int | None]]:
    """``(concept, glyph, candidate or None to drop)`` of a save request, shapes checked.

    Raises:
        ConfigError: the request is not ``{"changes": [{"concept", "glyph", "candidate" | "drop"}]}``.
    """
    changes = payload.get("changes") if isinstance(payload, Mapping) else None
    if not isinstance(changes, list):
        raise ConfigError("The page sent no list of changes; reload it and save again.")
    parsed = []
    for change in changes:
        if not isinstance(change, Mapping) or not isinstance(change.get("concept"), str) or not isinstance(
                change.get("glyph"), str):
            raise ConfigError("The page sent a change without a concept and glyph; reload it and save again.")
        candidate = change.get("candidate")
        if change.get("drop") is True:
            parsed.append((change["concept"], change["glyph"], None))
        elif isinstance(candidate, int) and not isinstance(candidate, bool):
            parsed.append((change["concept"], change["glyph"], candidate))
        else:
            raise ConfigError("The page sent a change that neither chooses a candidate nor drops; reload it.")
    return parsed


def _group(groups: Sequence[CandidateGroup], concept: str, glyph: str) -> CandidateGroup:
    for group in groups:
        if group.concept == concept and group.base == glyph:
            return group
    raise ConfigError(f"The font under review has no {concept!r} candidates of {glyph!r}; reload the page.")


def apply_changes(state: ReviewState, payload: object) -> str:
    """Apply a save request to the font under review; returns what was done, in one line.

    Every concept and glyph is matched against the font's own candidates (an unknown one refuses the
    whole request before anything is written); drops go first, then choices, each through
    :func:`~wai_font.fontio.editing.remove_concept` or :func:`~wai_font.fontio.editing.choose_candidate`
    writing :attr:`ReviewState.output` atomically.

    Raises:
        WaiFontError: a bad request (:class:`ConfigError`) or what the edit refuses.
    """
    changes = _parsed_changes(payload)
    with state.lock:
        source = open_font(state.source, state.face, state.include_root)
        groups = candidate_groups(source)
        for concept, glyph, candidate in changes:
            group = _group(groups, concept, glyph)
            if candidate is not None and not 1 <= candidate <= len(group.names):
                raise ConfigError(f"{glyph} has {len(group.names)} candidates for {concept!r}; reload the page.")
        done = []
        for concept, glyph, _ in (change for change in changes if change[2] is None):
            source = open_font(state.source, state.face, state.include_root)
            names, whole = removal(source, concept, [glyph])
            remove_concept(source, concept, names, whole, state.output, force=True)
            state.source, state.face = state.output, None
            done.append(f"dropped {' '.join(names)}")
        for concept, glyph, candidate in (change for change in changes if change[2] is not None):
            source = open_font(state.source, state.face, state.include_root)
            group, chosen = find_candidate(source, glyph=glyph, concept=concept, candidate=candidate)
            if chosen != group.first:
                choose_candidate(source, group, chosen, state.output)
                state.source, state.face = state.output, None
                done.append(f"chose {chosen}")
        message = (f"{'; '.join(done)}: wrote {state.output.name}" if done else "nothing to change")
        log.info("%s", message)
        return message


class _Handler(BaseHTTPRequestHandler):
    """GET /TOKEN/ is the page; POST /TOKEN/save applies the changes; everything else is a 404."""

    server: ReviewServer

    def log_message(self, format: str, *args: object) -> None:
        log.debug("review: " + format, *args)

    def _allowed(self) -> bool:
        own = f"127.0.0.1:{self.server.server_address[1]}"
        origin = self.headers.get("Origin")
        return self.headers.get("Host") == own and origin in (None, f"http://{own}")

    def _send(self, status: int, body: bytes, content_type: str) -> None:
        self.send_response(status)
        self.send_header("Content-Type", content_type)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("Content-Security-Policy", "default-src 'none'; style-src 'unsafe-inline'; "
                         "script-src 'unsafe-inline'; font-src data:; connect-src 'self'; form-action 'none'")
        self.send_header("X-Content-Type-Options", "nosniff")
        self.end_headers()
        self.wfile.write(body)

    def do_GET(self) -> None:
        if not self._allowed() or self.path != f"/{self.server.token}/":
            self._send(404, b"not found\n", "text/plain; charset=utf-8")
            return
        try:
            page = review_page(self.server.state, self.server.token).encode("utf-8")
        except WaiFontError as error:
            self._send(500, f"error: {error}\n".encode(), "text/plain; charset=utf-8")
            return
        self._send(200, page, "text/html; charset=utf-8")

    def do_POST(self) -> None:
        declared = self.headers.get("Content-Length") or "0"
        length = int(declared) if declared.isdigit() else -1
        if not self._allowed() or self.path != f"/{self.server.token}/save" or not 0 < length <= MAX_REQUEST_BYTES:
            self._send(404, b"not found\n", "text/plain; charset=utf-8")
            return
        try:
            message, status = apply_changes(self.server.state, json.loads(self.rfile.read(length))), 200
        except (WaiFontError, ValueError) as error:
            message, status = f"error: {error}", 400
        self._send(status, json.dumps({"message": message}).encode(), "application/json")


class ReviewServer(ThreadingHTTPServer):
    """The review page's server, bound to 127.0.0.1 only, every address under a random token."""

    daemon_threads = True

    def __init__(self, state: ReviewState, port: int = 0) -> None:
        super().__init__(("127.0.0.1", port), _Handler)
        self.state = state
        self.token = secrets.token_urlsafe(24)

    @property
    def url(self) -> str:
        """The page's address (the only one the server answers)."""
        return f"http://127.0.0.1:{self.server_address[1]}/{self.token}/"

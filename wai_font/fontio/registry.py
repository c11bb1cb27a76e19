"""The format registry: which code opens, reads, describes and writes each kind of font.

fontio's core knows no font format. Each format is a subpackage (:mod:`wai_font.fontio.binary`,
:mod:`wai_font.fontio.ufo`, :mod:`wai_font.fontio.designspace`, :mod:`wai_font.fontio.glyphsapp`) that
describes itself as one :class:`FormatHandler` and hands it to :func:`register_format` when it is
imported, the way ufo2ft finds its filters and feature writers by kind; importing :mod:`wai_font.fontio` imports them all, so
the registry is complete whenever any part of fontio is in use. The public calls then ask the registry
instead of testing formats themselves:

* by path, before a font is open (:func:`format_for_path`, from the extension):
  :func:`wai_font.fontio.opening.open_font`;
* by opened font (:func:`format_of`, from :attr:`FontSource.format <wai_font.fontio.types.FontSource.format>`):
  :func:`~wai_font.fontio.inspect.inspect_font`, :func:`~wai_font.fontio.glyphs.read_glyph_masters`,
  :func:`~wai_font.fontio.location.normalize_location` (the axes),
  :func:`~wai_font.fontio.writing.write_alternates` and
  :func:`~wai_font.fontio.output.check_output_kind` (the output kinds).

Adding a format is one new subpackage and one ``register_format(...)`` call in its ``__init__``,
plus its import in :mod:`wai_font.fontio`. A format may build on the core and on formats below it
(designspace on UFO, UFO on binary), never the other way round.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

from wai_font.fontio.types import Axis, FontInfo, FontSource, OutputKind, VaryingOutline, WriteReport

AxesAndMaps = tuple[list[Axis], dict[str, dict[float, float]]]
"""A font's axes in user coordinates and each mapped axis's ``avar``-style map (normalised -> normalised)."""


@dataclass(frozen=True)
class FormatHandler:
    """One kind of font input, as the public calls of fontio reach it.

    Every callable takes fontio's own values (:class:`~wai_font.fontio.types.FontSource` and friends);
    each is called only for a font this handler opened (its :attr:`formats`).
    """

    name: str
    """What the format is called in messages and listings (``binary``, ``ufo``, ``designspace``, ``glyphs``)."""
    formats: tuple[str, ...]
    """The :attr:`FontSource.format <wai_font.fontio.types.FontSource.format>` values its fonts have
    (``("ttf", "otf")`` for binary fonts)."""
    extensions: tuple[str, ...]
    """The lower-case path suffixes it opens, in the order messages list them (``.ttf``, ``.ufo``, ...)."""
    open: Callable[[Path, int | None, Path | None], FontSource]
    """``open(path, face, include_root)``: the font at ``path`` (which exists), checked; ``face`` is the
    ``--face`` given (a collection's index), or None; ``include_root`` the real ``--include-root`` folder
    (sources' feature-file includes), or None. Refuses with one sentence (:class:`wai_font.errors.InputFontError`)."""
    inspect: Callable[[FontSource], FontInfo]
    """What ``wai-font inspect`` shows about the font."""
    glyph_masters: Callable[[FontSource, str], VaryingOutline]
    """One glyph at each of the font's masters, default first (a static font: one master)."""
    axes: Callable[[FontSource], AxesAndMaps]
    """The font's axes and avar maps (``([], {})`` for a static font), for ``--location``."""
    write_alternates: Callable[..., WriteReport]
    """``write_alternates(font, concept, alternates, output, kind, *, family_name, keep_family, force,
    dry_run, morph_axis, more)``: the new font with the alternates. Called by
    :func:`wai_font.fontio.writing.write_alternates` after the checks every format shares (output kind,
    morph axis, static or varying outlines, candidates), with ``output`` a :class:`~pathlib.Path` and
    ``kind`` its :data:`~wai_font.fontio.types.OutputKind`."""
    output_kinds: Mapping[str, Mapping[str, OutputKind]]
    """Per format of :attr:`formats`: output extension -> the kind written there, in the order a refusal
    lists them (:func:`wai_font.fontio.output.check_output_kind`). Binary outlines are never converted
    (glyf <-> CFF)."""
    writes_candidates: bool = False
    """Whether further candidates per glyph (``--candidates``) can be written into this format."""
    refuse_output: Callable[[FontSource, Path, str], str | None] | None = None
    """``refuse_output(font, output, extensions)``: the format's own sentence for an output extension it
    cannot write (``extensions`` lists those it can), or None for the general one."""
    choose: Callable[..., None] | None = None
    """``choose(font, group, chosen, output)``: write ``output`` with ``chosen`` the candidate the group's
    stylistic set and first salt value give (:func:`wai_font.fontio.editing.choose_candidate`, which has
    checked the names and the output); None where the format cannot."""
    remove: Callable[..., str | None] | None = None
    """``remove(font, concept, names, whole, output, *, force)``: write ``output`` without the alternates ``names``
    and, with ``whole``, without the concept's set, salt entries and marker, its family rename undone;
    returns the family given back, or None (:func:`wai_font.fontio.editing.remove_concept`; ``force``: files
    written beside ``output``, a designspace's UFOs, may be replaced)."""

    def matches(self, path: Path) -> bool:
        """Whether ``path`` names a font of this format, by its extension (any case)."""
        return Path(path).suffix.lower() in self.extensions


def source_writer(write: Callable[..., WriteReport]) -> Callable[..., WriteReport]:
    """A source format's writer, ``write(font, concept, alternates, output, *, family_name, keep_family, force,
    dry_run)``, as :attr:`FormatHandler.write_alternates` is called.

    A source (UFO, designspace, Glyphs) finds the output's kind again from its path and takes neither a morph
    axis nor candidates, which :func:`wai_font.fontio.writing.write_alternates` refused before calling it.
    """

    def write_alternates(font: FontSource, concept: str, alternates: Mapping[str, object], output: Path,
                         kind: OutputKind, *, family_name: str | None = None, keep_family: bool = False,
                         force: bool = False, dry_run: bool = False, morph_axis: bool = False,
                         more: Mapping[str, object] | None = None) -> WriteReport:
        return write(font, concept, alternates, output, family_name=family_name, keep_family=keep_family,
                     force=force, dry_run=dry_run)

    return write_alternates


_HANDLERS: list[FormatHandler] = []


def register_format(handler: FormatHandler) -> None:
    """Make ``handler`` the one for its formats and extensions; formats register once, when imported.

    Raises:
        ValueError: another handler has one of its formats or extensions already.
    """
    for other in _HANDLERS:
        shared = set(other.formats) & set(handler.formats) or set(other.extensions) & set(handler.extensions)
        if shared:
            raise ValueError(f"format {handler.name!r} claims {', '.join(sorted(shared))}, which {other.name!r} has")
    _HANDLERS.append(handler)


def registered_formats() -> tuple[FormatHandler, ...]:
    """Every handler, in the order they were registered (binary, UFO, designspace)."""
    return tuple(_HANDLERS)


def supported_extensions() -> tuple[str, ...]:
    """Every extension some format opens, in registration order."""
    return tuple(extension for handler in _HANDLERS for extension in handler.extensions)


def format_for_path(path: Path) -> FormatHandler | None:
    """The handler that opens ``path`` (by its extension), or None when no format does."""
    return next((handler for handler in _HANDLERS if handler.matches(path)), None)


def format_of(font: FontSource) -> FormatHandler:
    """The handler of an opened font, by its :attr:`~wai_font.fontio.types.FontSource.format`.

    Raises:
        ValueError: no registered format has fonts of that format.
    """
    for handler in _HANDLERS:
        if font.format in handler.formats:
            return handler
    raise ValueError(f"no registered font format handles {font.format!r} fonts ({font.path})")

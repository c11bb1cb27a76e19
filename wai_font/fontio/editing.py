"""Editing a font wai-font wrote: choosing a glyph's candidate, removing a concept's alternates.

Two calls, both asked of the font's format (:func:`wai_font.fontio.registry.format_of`) after the checks
every format shares, both writing a new font atomically and never touching the input unless asked to
(``in_place``):

* :func:`choose_candidate`: one candidate of a glyph (``B.bear.3``, or glyph ``B``, concept ``bear``,
  candidate 3) becomes the one the concept's stylistic set gives and the first of the concept's
  ``salt`` values for that glyph; the glyph's other candidates keep their order after it. Glyph names
  never change, so a candidate stays the drawing its name, SVG and scores say; only the substitutions
  point elsewhere. Candidate N is the N-th glyph the run wrote for the base (``B.bear`` is 1, ``B.bear.2``
  is 2, ...), whichever is first now.
* :func:`remove_concept`: a concept's alternates (all, or those of some glyphs) leave the font; with
  the last one go its stylistic set, the set's name, its ``salt`` and ``aalt`` entries, the marker record
  and, where wai-font renamed the family for it, that rename. A font ``wai-font add`` wrote gives back
  its input.

Candidates are found the way ``wai-font inspect`` finds alternates
(:attr:`FontInfo.alternates <wai_font.fontio.types.FontInfo.alternates>`), grouped by concept and base in
the order the run wrote them (:func:`candidate_groups`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from wai_font.errors import ConfigError, GlyphError, InputFontError, OutputError
from wai_font.fontio.inspect import inspect_font
from wai_font.fontio.naming import postscript_family, postscript_part
from wai_font.fontio.output import check_output_kind, check_output_path
from wai_font.fontio.registry import format_of
from wai_font.fontio.types import FontSource, WaiAlternate


@dataclass(frozen=True)
class CandidateGroup:
    """One glyph's candidates for one concept, as a run wrote them."""

    concept: str
    """The concept (``bear``)."""
    base: str
    """The base glyph (``B``)."""
    names: tuple[str, ...]
    """Its candidates' glyphs in the order written: candidate N is ``names[N - 1]`` (``B.bear``, ``B.bear.2``)."""
    first: str
    """The candidate the stylistic set and the first of the concept's salt values give now."""


@dataclass(frozen=True)
class EditReport:
    """What :func:`choose_candidate` or :func:`remove_concept` wrote."""

    output: str
    """The written font (file or folder); empty when nothing needed writing."""
    glyphs: tuple[str, ...]
    """The candidate chosen (one name), or the glyphs removed."""
    family: str | None = None
    """The family the output has when a remove gave back the family from before the concept; else None."""


def candidate_groups(font: FontSource) -> tuple[CandidateGroup, ...]:
    """Every glyph's candidates, per concept, in the order the runs added them.

    Raises:
        InputFontError: the font holds no alternates wai-font added.
    """
    alternates = inspect_font(font).alternates
    if not alternates:
        raise InputFontError(
            f"{font.path.name} holds no alternates wai-font added (no wai-font marker); give a font that "
            "`wai-font build` or `wai-font add` wrote (`wai-font inspect FONT` lists them)."
        )
    grouped: dict[tuple[str, str], list[WaiAlternate]] = {}
    for alternate in alternates:
        grouped.setdefault((alternate.concept, alternate.base), []).append(alternate)
    groups = []
    for (concept, base), members in grouped.items():
        # The set's glyph, else the lowest salt value among them: what text with the concept gets first.
        first = next((m for m in members if m.feature_tag is not None), None) or min(
            members, key=lambda m: (m.salt_index is None, m.salt_index or 0))
        groups.append(CandidateGroup(concept, base, tuple(m.name for m in members), first.name))
    return tuple(groups)


def _concepts(groups: Sequence[CandidateGroup]) -> str:
    return ", ".join(repr(concept) for concept in dict.fromkeys(g.concept for g in groups))


def find_candidate(font: FontSource, spec: str | None = None, *, glyph: str | None = None,
                   concept: str | None = None, candidate: int | None = None) -> tuple[CandidateGroup, str]:
    """The group and glyph a choice names: ``spec`` (``B.bear.3``, ``B.bear``), or ``glyph``, ``concept`` and
    ``candidate`` (1-based; B.bear is 1).

    Raises:
        ConfigError: neither or both forms given, or a part of the second missing.
        InputFontError: the font holds no wai-font alternates.
        GlyphError: no such concept, glyph or candidate in the font (the message lists what there is).
    """
    if (spec is None) == (glyph is None and concept is None and candidate is None):
        raise ConfigError("Name the candidate either as GLYPH.CONCEPT.N (B.bear.3) or with --glyph, --concept and "
                          "--candidate, not both.")
    groups = candidate_groups(font)
    if spec is not None:
        head, _, tail = spec.partition(".")
        # B.bear.3 in a font that names B uni0042: the glyph part may be a character, like --glyph.
        spellings = [spec] + [f"{base}.{tail}" for base in _glyph_names(font, head) if tail and base != head]
        for group in groups:
            for spelling in spellings:
                stem, _, rank = spelling.rpartition(".")
                if spelling in group.names:
                    return group, spelling
                if rank == "1" and stem == group.names[0]:
                    return group, group.names[0]
        listed = ", ".join(name for group in groups for name in group.names)
        raise GlyphError(f"{font.path.name} has no wai-font candidate {spec!r}; its candidates are {listed} "
                         "(or give --glyph, --concept and --candidate).")
    if glyph is None or concept is None or candidate is None:
        raise ConfigError("--glyph, --concept and --candidate go together; give all three (or GLYPH.CONCEPT.N).")
    of_concept = [g for g in groups if g.concept == concept]
    if not of_concept:
        raise GlyphError(f"{font.path.name} has no wai-font concept {concept!r}; its concepts are {_concepts(groups)}.")
    group = _group_for_glyph(font, of_concept, glyph)
    if not 1 <= candidate <= len(group.names):
        raise GlyphError(f"{group.base} has {len(group.names)} candidate{'s' * (len(group.names) > 1)} for {concept!r} "
                         f"in {font.path.name} ({', '.join(group.names)}); choose --candidate 1 to {len(group.names)}.")
    return group, group.names[candidate - 1]


def _glyph_names(font: FontSource, glyph: str) -> set[str]:
    """The glyph names ``glyph`` may mean: itself, and the glyph its character (``B``, ``U+0042``) maps to."""
    names = {glyph}
    cmap = font.character_map()
    if len(glyph) == 1 and ord(glyph) in cmap:
        names.add(cmap[ord(glyph)])
    if glyph.upper().startswith("U+") and glyph[2:] and all(ch in "0123456789abcdefABCDEF" for ch in glyph[2:]):
        names.add(cmap.get(int(glyph[2:], base=16), glyph))
    return names


def _group_for_glyph(font: FontSource, groups: Sequence[CandidateGroup], glyph: str) -> CandidateGroup:
    """The group of ``glyph`` (a glyph name, a character, or ``U+0042``) among one concept's ``groups``."""
    names = _glyph_names(font, glyph)
    for group in groups:
        if group.base in names:
            return group
    raise GlyphError(f"{font.path.name} has no {groups[0].concept!r} alternate of {glyph!r}; that concept has "
                     f"{', '.join(g.base for g in groups)}.")


def check_editable(font: FontSource) -> None:
    """Refuse a font whose format can neither reorder candidates nor remove alternates (before a review serves it).

    Raises:
        OutputError: naming the format and what to do instead.
    """
    handler = format_of(font)
    if handler.choose is None and handler.remove is None:
        raise OutputError(f"{font.path.name}: wai-font cannot choose or remove alternates in a {handler.name} font, "
                          "so a review could save nothing; review the binary font a build of it writes.")


def edit_output(font: FontSource, output: str | Path | None, default: Path, *, in_place: bool, force: bool) -> Path:
    """Where an edit writes: ``output``, else the input itself with ``in_place``, else ``default``; checked.

    Raises:
        ConfigError: ``output`` and ``in_place`` both given.
        OutputError: the output's extension does not fit the font, or (not in place) it is the input or
            exists without ``force``.
    """
    if in_place and output is not None:
        raise ConfigError("-o and --in-place contradict each other; give one of them.")
    path = Path(font.path) if in_place else Path(output) if output is not None else default
    check_output_kind(font, path)
    if in_place:
        if font.format == "designspace":
            raise OutputError(f"{font.path.name}: a designspace is written with new master UFOs named after it, so not "
                              "in place; give -o NEW.designspace.")
        if font.face is not None:
            raise OutputError(f"{font.path.name} is a collection; write the edited face with -o, not --in-place.")
        return path
    check_output_path(Path(font.path), path, force)
    return path


def choose_candidate(font: FontSource, group: CandidateGroup, chosen: str, output: Path) -> EditReport:
    """Make ``chosen`` the candidate ``group``'s concept gives its base first, writing ``output``.

    ``output`` comes from :func:`edit_output`. When ``chosen`` is first already, nothing is written
    (the report's output is empty).

    Raises:
        GlyphError: ``chosen`` is not one of the group's candidates.
        OutputError: the format cannot write it, or writing failed.
    """
    if chosen not in group.names:
        raise GlyphError(f"{chosen!r} is not a candidate of {group.base} for {group.concept!r}; choose one of "
                         f"{', '.join(group.names)}.")
    if chosen == group.first:
        return EditReport(output="", glyphs=(chosen,))
    handler = format_of(font)
    if handler.choose is None:
        raise OutputError(f"{font.path.name}: wai-font cannot reorder candidates in a {handler.name} font; "
                          "choose in the binary font a build writes.")
    handler.choose(font, group, chosen, output)
    return EditReport(output=str(output), glyphs=(chosen,))


def removal(font: FontSource, concept: str, glyphs: Sequence[str] = ()) -> tuple[tuple[str, ...], bool]:
    """The glyphs removing ``concept`` (of the bases ``glyphs`` names, else of all) takes out, and whether they
    are all the concept has.

    Raises:
        InputFontError: the font holds no wai-font alternates.
        GlyphError: no such concept, or a glyph without an alternate of it.
    """
    groups = candidate_groups(font)
    of_concept = [g for g in groups if g.concept == concept]
    if not of_concept:
        raise GlyphError(f"{font.path.name} has no wai-font concept {concept!r}; its concepts are {_concepts(groups)}.")
    chosen = list(dict.fromkeys(_group_for_glyph(font, of_concept, glyph) for glyph in glyphs)) or of_concept
    names = tuple(name for group in chosen for name in group.names)
    return names, len(chosen) == len(of_concept)


def remove_concept(font: FontSource, concept: str, names: Sequence[str], whole: bool, output: Path, *,
                   force: bool = False) -> EditReport:
    """Take ``names`` (from :func:`removal`) out of the font, and with ``whole`` the concept itself; write ``output``.

    ``force``: replace files a format writes beside ``output`` (a designspace's UFOs), as :func:`edit_output`
    replaced ``output``.

    Raises:
        OutputError: the format cannot write it, or writing failed.
    """
    handler = format_of(font)
    if handler.remove is None:
        raise OutputError(f"{font.path.name}: wai-font cannot remove alternates from a {handler.name} font yet; "
                          "start again from the source the alternates were added to, or delete the glyphs and "
                          "wai-font's feature entries in the font editor.")
    family = handler.remove(font, concept, tuple(names), whole, output, force=force)
    return EditReport(output=str(output), glyphs=tuple(names), family=family)


def default_edit_path(font: FontSource, family: str | None, label: str) -> Path:
    """Where an edit goes when no path is given: beside the input, named after the family it now has (as
    ``wai-font add`` names its outputs: ``Quicksand-Regular.ttf`` once a remove gave ``Quicksand`` back), else
    ``STEM-label.EXT`` (``QuicksandBear-Regular-chosen.ttf``)."""
    path = Path(font.path)
    if family is not None and family != font.family and font.format != "designspace":
        stem = postscript_family(family, font.family)
        if font.is_variable and font.ttfont is not None and "fvar" in font.ttfont:
            axes = ",".join(axis.axisTag for axis in font.ttfont["fvar"].axes)
            return path.with_name(f"{stem}[{axes}]{path.suffix}")
        return path.with_name(f"{stem}-{postscript_part(font.style) or 'Regular'}{path.suffix}")
    if family is not None and family != font.family:
        return path.with_name(f"{postscript_family(family, font.family)}{path.suffix}")
    return path.with_name(f"{path.stem}-{label}{path.suffix}")

"""Names: the alternate glyph's name, the new family's name, and the output file's name.

A wai-font alternate is named ``base.suffix`` (``B.bear``, ``uni0042.bear``). The part before the first
period is what PDF text extraction maps back to a character, so copying "Bear" set with ``B.bear`` still
pastes "B". Glyph names must match ``^(?![.0-9])[a-zA-Z._0-9]{1,63}$`` (what fontbakery enforces), so the
concept is folded to ASCII and everything else becomes ``_``: ``teddy bear`` -> ``teddy_bear``,
``café`` -> ``cafe``. A concept with no ASCII letter at all (``熊``) gets a stable ``wai`` + hash suffix.

The output font must install beside the original, so its family is renamed (``Quicksand`` ->
``Quicksand Bear``) in every name record that carries the family and in the CFF name strings, and
the default file name follows the ``FamilyConcept-Style.ext`` convention font tools expect. Family,
file and PostScript names agree and are unique per concept set (:func:`output_family`): a second
concept on a font wai-font named ``Quicksand Bear`` makes ``Quicksand Bear Cat``, file
``QuicksandBearCat-Regular.ttf``, PostScript ``QuicksandBearCat-Regular``, so it installs beside the
one-concept font. A family given with ``--family`` is kept by later concepts, and ``--keep-family``
keeps the input's names byte for byte, for a foundry's release build.
"""

from __future__ import annotations

import json
import re
import unicodedata
import zlib
from pathlib import Path
from collections.abc import Collection, Iterable, Mapping, Sequence
from typing import TYPE_CHECKING

from wai_font.errors import ConfigError, GlyphError

if TYPE_CHECKING:
    from fontTools.ttLib import TTFont
    from fontTools.ttLib.tables._n_a_m_e import NameRecord

    from wai_font.fontio.types import FontSource

GLYPH_NAME_RE = re.compile(r"^(?![.0-9])[a-zA-Z._0-9]{1,63}$")
"""Valid production glyph names (AGL, as fontbakery checks them)."""

MAX_SUFFIX_LENGTH = 40
"""Longest concept suffix; leaves room for long base names within the 63-character limit."""

_FAMILY_IDS = (1, 4, 16, 18, 21)
"""Name IDs whose text contains the family name."""
_POSTSCRIPT_IDS = (6, 20, 25)
"""Name IDs whose text starts with the PostScript family name."""
_POSTSCRIPT_FORBIDDEN = re.compile(r"[^\x21-\x7e]|[\[\](){}<>/%]")
MAX_POSTSCRIPT_LENGTH = 63
"""The longest PostScript name (and name ID 6) the OpenType spec allows."""


def _ascii_fold(text: str) -> str:
    return unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode("ascii")


def concept_suffix(concept: str) -> str:
    """The glyph-name suffix for a concept: ``"teddy bear"`` -> ``"teddy_bear"``.

    Non-ASCII letters are folded through NFKD (``"café"`` -> ``"cafe"``); a concept with nothing
    left after folding gets ``"wai"`` plus an 8-digit hash of its text, stable across runs.
    """
    text = concept.strip()
    if not text:
        raise ConfigError("The concept is empty; pass a word such as --concept bear.")
    folded = re.sub(r"[^A-Za-z0-9]+", "_", _ascii_fold(text)).strip("_")
    if not any(ch.isalpha() for ch in folded):
        return f"wai{zlib.crc32(text.encode('utf-8')):08x}"
    return folded[:MAX_SUFFIX_LENGTH].rstrip("_")


DEVELOPMENT_NAME_RE = re.compile(r"^(?![.0-9-])[a-zA-Z._0-9-]{1,63}$")
"""Glyph names some real fonts ship (Noto's ``kashida-ar``, ``a-gujarati``): the production set plus ``-``,
which the AFDKO feature-file syntax allows in names that do not start with it."""


def alternate_glyph_name(base: str, suffix: str) -> str:
    """``base.suffix``, checked against the production glyph-name rules.

    The suffix is always a production name (:func:`concept_suffix`). A base glyph that the font itself
    names with a ``-`` keeps its name: the alternate follows the font's own naming, and the part before
    the first period still maps it back to the base's character.
    """
    name = f"{base}.{suffix}"
    if GLYPH_NAME_RE.match(name):
        return name
    if len(name) > 63:
        raise GlyphError(
            f"Alternate name {name!r} has {len(name)} characters and glyph names have at most 63; "
            "use a shorter --concept."
        )
    if DEVELOPMENT_NAME_RE.match(base):
        return name
    raise GlyphError(
        f"The font names the glyph {base!r} with characters no glyph name may have (only A-Z a-z 0-9 . _ -); "
        "rename it in the font's source, or choose the glyph by its character."
    )


def candidate_glyph_name(alternate: str, rank: int) -> str:
    """The glyph of a further candidate (``--candidates``): ``B.bear`` -> ``B.bear.2`` for rank 2.

    The alternate itself is rank 1 (salt 1, the stylistic set). A concept suffix always holds a letter
    (:func:`concept_suffix`), so only a candidate's name ends in ``.`` and digits.
    """
    name = f"{alternate}.{rank}"
    if len(name) > 63:
        raise GlyphError(
            f"Candidate name {name!r} has {len(name)} characters and glyph names have at most 63; "
            "use a shorter --concept or fewer --candidates."
        )
    return name


def candidate_root(name: str, names: Collection[str]) -> str:
    """The alternate among ``names`` whose candidate ``name`` is (``B.bear.2`` -> ``B.bear``); else ``name``."""
    stem, _, rank = name.rpartition(".")
    return stem if rank.isdigit() and stem in names else name


def _title_words(concept: str) -> str:
    return " ".join(word[:1].upper() + word[1:] for word in concept.split())


def family_with_concept(family: str, concept: str) -> str:
    """The default new family name: ``("Quicksand", "bear")`` -> ``"Quicksand Bear"``."""
    words = _title_words(concept)
    if not words:
        raise ConfigError("The concept is empty; pass a word such as --concept bear.")
    return f"{family} {words}"


def check_family_options(family_name: str | None, keep_family: bool) -> None:
    """Refuse ``--family`` given with ``--keep-family``, or empty: before any font is read.

    Raises:
        ConfigError: both are given, or the family name is blank.
    """
    if keep_family and family_name is not None:
        raise ConfigError("--family and --keep-family contradict each other; give one of them.")
    if family_name is not None and not family_name.strip():
        raise ConfigError("--family is empty; give the new family name, e.g. --family 'Quicksand Bear'.")


def output_family(
    family: str, concept: str, *, family_name: str | None, keep_family: bool, written_by_wai_font: bool,
    earlier_concepts: Sequence[str] = (),
) -> str | None:
    """The family the output is renamed to, or None when its names stay exactly as the input's.

    A font wai-font has not written becomes ``family + concept`` (``Quicksand Bear``). On a font it
    wrote (``earlier_concepts``: the concepts it holds, in the order they were added) a new concept
    extends the name wai-font gave it (``Quicksand Bear`` -> ``Quicksand Bear Cat``, the name of
    a font made with both at once), so no two concept sets share a family; a family of its own (given
    with ``--family``, or kept) stays. ``family_name`` names it explicitly; ``keep_family``
    (``--keep-family``, a foundry's release build) leaves every name as it is.

    Raises:
        ConfigError: from :func:`check_family_options`.
    """
    check_family_options(family_name, keep_family)
    if keep_family:
        return None
    if family_name is not None:
        # The input's own name asks for no rename (and renaming to it would hash the PostScript name).
        return None if family_name.strip() == family else family_name.strip()
    if not written_by_wai_font:
        return family_with_concept(family, concept)
    if concept in earlier_concepts or not named_by_wai_font(family, earlier_concepts):
        return None
    return family_with_concept(family, concept)


def named_by_wai_font(family: str, concepts: Sequence[str]) -> bool:
    """Whether ``family`` is the name wai-font gives a font with ``concepts`` (``Quicksand Bear Cat`` for
    bear, cat): a family + concepts rename, not one given with ``--family`` or kept."""
    words = _title_words(" ".join(dict.fromkeys(concepts)))
    return bool(words) and family.endswith(f" {words}")


def postscript_part(text: str) -> str:
    """``text`` as a PostScript name part: ASCII, no spaces, none of ``[](){}<>/%``."""
    return _POSTSCRIPT_FORBIDDEN.sub("", _ascii_fold(text))


def default_output_path(font: FontSource, concept: str, family_name: str | None = None) -> Path:
    """Where the output goes when the user names no path: next to the input font.

    ``QuicksandBear-Regular.ttf`` for a static font; variable fonts follow the Google Fonts
    convention ``InterBear[wght].ttf``, so tools that read the style from the file name see a VF; a
    designspace gives ``InterBear.designspace`` (its UFOs are named after it), a Glyphs source
    ``InterBear.glyphs`` (or ``.glyphspackage``).
    """
    family = family_name or family_with_concept(font.family, concept)
    stem = postscript_family(family, font.family)
    if font.format in ("designspace", "glyphs", "glyphspackage"):
        return font.path.with_name(f"{stem}{font.path.suffix}")
    extension = {"ttf": ".ttf", "otf": ".otf", "ufo": ".ufo"}[font.format]
    if font.is_variable and font.ttfont is not None and "fvar" in font.ttfont:
        axes = ",".join(axis.axisTag for axis in font.ttfont["fvar"].axes)
        return font.path.with_name(f"{stem}[{axes}]{extension}")
    style = postscript_part(font.style) or "Regular"
    return font.path.with_name(f"{stem}-{style}{extension}")


def _font_family(ttfont: TTFont) -> str:
    name = ttfont["name"]
    return str(name.getDebugName(16) or name.getDebugName(1) or "")


def _addition(old_family: str, new_family: str) -> str | None:
    """What ``new_family`` adds to ``old_family`` (``" Bear"``), or None when it is a name of its own."""
    if old_family and new_family.startswith(old_family) and len(new_family) > len(old_family):
        return new_family[len(old_family):]
    return None


def ascii_name(text: str) -> str:
    """``text`` for places that hold only ASCII, word by word: ``"Quicksand Café 熊"`` -> ``"Quicksand Cafe Wai33584ac4"``.

    A word is folded through NFKD; one with no ASCII letter or digit left becomes ``Wai`` and a stable
    hash of it (the same hash :func:`concept_suffix` gives), so the result never silently loses a word.
    """
    words = []
    for word in text.split():
        folded = _ascii_fold(word)
        words.append(folded if any(ch.isalnum() for ch in folded) else f"Wai{zlib.crc32(word.encode('utf-8')):08x}")
    return " ".join(words)


def postscript_family(new_family: str, old_family: str = "") -> str:
    """The PostScript family part of ``new_family``: ASCII, no spaces or hyphens, never the old family's.

    ``"Quicksand Bear"`` -> ``"QuicksandBear"``. Words without ASCII letters are hashed by
    :func:`ascii_name` (``"Quicksand 熊"`` -> ``"QuicksandWai33584ac4"``), so a non-ASCII concept cannot
    fold back to the original's name and install over it.
    """
    part = postscript_part(ascii_name(new_family)).replace("-", "")
    if part == postscript_part(ascii_name(old_family)).replace("-", ""):
        part += f"Wai{zlib.crc32(new_family.encode('utf-8')):08x}"
    return part[:MAX_POSTSCRIPT_LENGTH]


def postscript_name(family_part: str, style_part: str, old_name: str = "") -> str:
    """``Family-Style`` within the 63 characters PostScript allows, and never equal to ``old_name``."""
    style_part = postscript_part(style_part)
    name = (f"{family_part}-{style_part}" if style_part else family_part)[:MAX_POSTSCRIPT_LENGTH].rstrip("-")
    if name == old_name:
        # Only truncation of a very long family can make the two meet; a hash keeps them apart.
        name = f"{name[:MAX_POSTSCRIPT_LENGTH - 9]}-{zlib.crc32(family_part.encode()):08x}"
    return name


def _set_record(record: NameRecord, text: str, fallback: str) -> None:
    """Set a record's text; where its platform encoding cannot hold it, the ASCII ``fallback``."""
    for candidate in (text, fallback, _ascii_fold(fallback)):
        record.string = candidate
        try:
            record.toBytes()
            return
        except UnicodeEncodeError:
            continue


def _localized(group: Mapping[int, NameRecord], old_family: str) -> tuple[str, str | None]:
    """The family and style one language's records carry (``나눔고딕``, ``Regular``)."""
    texts = {name_id: record.toUnicode() for name_id, record in group.items()}
    family = texts.get(16) or (old_family if old_family and old_family in texts.get(1, "") else texts.get(1)) or old_family
    return family, texts.get(17) or texts.get(2)


def rename_name_records(
    records: Iterable[NameRecord],
    old_family: str,
    new_family: str,
    old_postscript: str,
    new_postscript: str,
    postscript_ids: Collection[int] = (),
) -> None:
    """Rename the family in ``name`` records, each in its own language, so the font installs beside the original.

    Records are grouped by platform, encoding and language. Each group's own family (ID 16, else 1)
    is what gets renamed in its family-bearing records (IDs 1, 4, 16, 18, 21): ``new_family`` is
    ``old_family`` plus an addition (``" Bear"``), so the Korean ``나눔고딕`` becomes ``나눔고딕 Bear``
    rather than being overwritten with English; a ``new_family`` of its own replaces every language's
    family. The PostScript family is replaced in IDs 6, 20, 25 and ``postscript_ids`` (named
    instances), and the unique ID 3 is rewritten. A record whose encoding (Mac Roman, Mac Korean, ...)
    cannot hold the new text gets the new part folded to ASCII instead (``Wai`` and a hash when nothing
    of it folds), never the old name.
    """
    records = list(records)
    addition = _addition(old_family, new_family)
    old_ps_family = old_postscript.split("-")[0]
    new_ps_family = new_postscript.split("-")[0]
    groups: dict[tuple[int, int, int], dict[int, NameRecord]] = {}
    for record in records:
        groups.setdefault((record.platformID, record.platEncID, record.langID), {})[record.nameID] = record
    # Read every language's family before renaming any record of it.
    localized = {key: _localized(group, old_family) for key, group in groups.items()}
    for record in records:
        text = record.toUnicode()
        if record.nameID in _FAMILY_IDS:
            local_old, local_style = localized[(record.platformID, record.platEncID, record.langID)]
            local_new = local_old + addition if addition is not None else new_family
            local_ascii = f"{local_old} {ascii_name(addition)}" if addition is not None else ascii_name(new_family)
            if local_old and local_old in text:
                renamed, fallback = text.replace(local_old, local_new, 1), text.replace(local_old, local_ascii, 1)
            elif old_family and old_family in text:
                renamed = text.replace(old_family, new_family, 1)
                fallback = text.replace(old_family, ascii_name(new_family), 1)
            elif record.nameID in (1, 16, 21) or not local_style:
                renamed, fallback = local_new, local_ascii
            else:
                renamed, fallback = f"{local_new} {local_style}", f"{local_ascii} {local_style}"
            _set_record(record, renamed, fallback)
        elif record.nameID in _POSTSCRIPT_IDS or record.nameID in postscript_ids:
            if old_ps_family and old_ps_family in text:
                _set_record(record, text.replace(old_ps_family, new_ps_family, 1)[:MAX_POSTSCRIPT_LENGTH], new_postscript)
        elif record.nameID == 3:
            unique = (text.replace(old_postscript, new_postscript) if old_postscript and old_postscript in text
                      else f"{text};{new_postscript}")
            unique = unique if unique.endswith(";wai") else f"{unique};wai"
            _set_record(record, unique, f"{new_postscript};wai")


def rename_binary(ttfont: TTFont, new_family: str) -> None:
    """Rename a binary font's family in place so it installs beside the original.

    Renames the family of every language in name IDs 1, 4, 16, 18, 21, the PostScript family in 6,
    20, 25 and in named-instance PostScript names, and the unique ID 3 (:func:`rename_name_records`),
    and sets the CFF FontName, FamilyName and FullName.
    """
    name_table = ttfont["name"]
    before = name_snapshot(ttfont)
    old_family = _font_family(ttfont)
    old_postscript = str(name_table.getDebugName(6) or postscript_part(old_family))
    old_ps_family, _, old_ps_style = old_postscript.partition("-")
    new_ps_family = postscript_family(new_family, old_family)
    if not new_ps_family:
        raise ConfigError(f"Family name {new_family!r} has no ASCII letters; pass an ASCII --family-name.")
    new_postscript = postscript_name(new_ps_family, old_ps_style, old_postscript)

    instance_ps_ids = set()
    if "fvar" in ttfont:
        instance_ps_ids = {
            inst.postscriptNameID for inst in ttfont["fvar"].instances if inst.postscriptNameID not in (0, 0xFFFF)
        }
    rename_name_records(name_table.names, old_family, new_family, old_postscript, new_postscript, instance_ps_ids)

    if "CFF " in ttfont:
        cff = ttfont["CFF "].cff
        cff.fontNames[0] = new_postscript
        top = cff.topDictIndex[0]
        for key in ("FamilyName", "FullName"):
            value = getattr(top, key, None)
            if isinstance(value, str) and old_family and old_family in value:
                # CFF strings are ASCII by convention, so a non-ASCII family goes in as its ASCII form.
                setattr(top, key, _ascii_fold(value.replace(old_family, ascii_name(new_family), 1)))
    keep_names_before(ttfont, before, old_family, new_family)


def family_without_concept(family: str, concepts: Sequence[str], removed: str) -> str | None:
    """The family a font named ``family`` gets back when ``removed`` leaves it, or None when it keeps its name.

    Only a family wai-font named (:func:`named_by_wai_font`: ``Quicksand Bear Cat`` for bear, cat) is
    renamed: to the name the remaining concepts give (``Quicksand Cat``), or the family from before
    (``Quicksand``) when none remain. A family given with ``--family``, or kept, stays.
    """
    concepts = list(dict.fromkeys(concepts))
    if removed not in concepts or not named_by_wai_font(family, concepts):
        return None
    words = _title_words(" ".join(concepts))
    base = family[: -len(words) - 1]
    remaining = [concept for concept in concepts if concept != removed]
    return family_with_concept(base, " ".join(remaining)) if remaining else base


NAMES_BEFORE_PREFIX = "wai-font names before: "
"""A name record (ID >= 256) holding, as JSON, the input's names that :func:`unrename_binary` could not work
out again from the renamed ones (EB Garamond 12's PostScript family ``EBGaramond12`` became ``EBGaramondBear``),
written by the first rename only where there are such names."""


def _name_key(record: NameRecord) -> str:
    return f"{record.platformID}/{record.platEncID}/{record.langID}/{record.nameID}"


def _cff_names(ttfont: TTFont) -> dict[str, str]:
    if "CFF " not in ttfont:
        return {}
    cff = ttfont["CFF "].cff
    top = cff.topDictIndex[0]
    names = {"cff/FontName": cff.fontNames[0]}
    names.update({f"cff/{key}": getattr(top, key) for key in ("FamilyName", "FullName")
                  if isinstance(getattr(top, key, None), str)})
    return names


def _set_cff_names(ttfont: TTFont, names: Mapping[str, str]) -> None:
    if "CFF " not in ttfont:
        return
    cff = ttfont["CFF "].cff
    for key, value in names.items():
        if key == "cff/FontName":
            cff.fontNames[0] = value
        elif key.startswith("cff/"):
            setattr(cff.topDictIndex[0], key[4:], value)


def family_difference(current_family: str, restored_family: str, postscript: str) -> tuple[str, str, str, str]:
    """What undoing a rename swaps: ``(words now, words after, PostScript family now, PostScript family after)``.

    ``("Quicksand Bear Cat", "Quicksand Cat", "QuicksandBearCat-Regular")`` gives ``(" Bear Cat", " Cat",
    "QuicksandBearCat", "QuicksandCat")``: the words after the families' common part, and the PostScript
    family (``postscript``'s part before ``-``) with the PostScript form of those words swapped at its end
    (unchanged where it does not end in them).
    """
    common = 0
    while common < min(len(current_family), len(restored_family)) and current_family[common] == restored_family[common]:
        common += 1
    common = current_family.rfind(" ", 0, common + 1) if common < len(current_family) else common
    added_now, added_after = current_family[common:], restored_family[common:]
    ps_now = postscript_part(ascii_name(added_now)).replace("-", "")
    ps_after = postscript_part(ascii_name(added_after)).replace("-", "")
    ps_family_now = postscript.split("-")[0]
    ps_family_after = (ps_family_now[: len(ps_family_now) - len(ps_now)] + ps_after
                       if ps_now and ps_family_now.endswith(ps_now) else ps_family_now)
    return added_now, added_after, ps_family_now, ps_family_after


def _unrenamed(records: Iterable[NameRecord], cff: Mapping[str, str], postscript: str, instance_ps_ids: Collection[int],
               current_family: str, restored_family: str, to_original: bool) -> dict[str, str]:
    """Key -> the text :func:`unrename_binary` gives each name record and CFF name it changes."""
    added_now, added_after, ps_family_now, ps_family_after = family_difference(current_family, restored_family,
                                                                               postscript)
    changed: dict[str, str] = {}
    for record in records:
        text = record.toUnicode()
        if record.nameID in _FAMILY_IDS:
            renamed = _replace_first(text, added_now, added_after)
            if renamed == text:
                renamed = _replace_first(text, ascii_name(added_now), ascii_name(added_after))
        elif record.nameID in _POSTSCRIPT_IDS or record.nameID in instance_ps_ids:
            renamed = _replace_first(text, ps_family_now, ps_family_after)
        elif record.nameID == 3:
            renamed = _replace_first(text, ps_family_now, ps_family_after)
            renamed = renamed.removesuffix(";wai") if to_original else renamed
        else:
            continue
        if renamed != text:
            changed[_name_key(record)] = renamed
    for key, value in cff.items():
        old, new = (ps_family_now, ps_family_after) if key == "cff/FontName" else (ascii_name(added_now), ascii_name(added_after))
        if _replace_first(value, old, new) != value:
            changed[key] = _replace_first(value, old, new)
    return changed


def _instance_postscript_ids(ttfont: TTFont) -> set[int]:
    if "fvar" not in ttfont:
        return set()
    return {inst.postscriptNameID for inst in ttfont["fvar"].instances if inst.postscriptNameID not in (0, 0xFFFF)}


def keep_names_before(ttfont: TTFont, before: Mapping[str, str], old_family: str, new_family: str) -> None:
    """After a first rename (``before``: :func:`name_snapshot` of the input), keep the names the inverse would
    not give back, in a :data:`NAMES_BEFORE_PREFIX` record; nothing when it gives them all back."""
    name_table = ttfont["name"]
    if any(record.nameID >= 256 and record.toUnicode().startswith(NAMES_BEFORE_PREFIX) for record in name_table.names):
        return
    if any(key.endswith("/3") and text.endswith(";wai") for key, text in before.items()):
        return  # renamed by wai-font before: the input's names are those of a wai-font font
    now = name_snapshot(ttfont)
    inverse = {**now, **_unrenamed(name_table.names, _cff_names(ttfont), str(name_table.getDebugName(6) or ""),
                                   _instance_postscript_ids(ttfont), new_family, old_family, True)}
    lost = {key: text for key, text in before.items() if inverse.get(key) != text}
    if lost:
        text = NAMES_BEFORE_PREFIX + json.dumps(lost, sort_keys=True)
        name_table.addName(text, platforms=((3, 1, 0x409),), minNameID=256)


def name_snapshot(ttfont: TTFont) -> dict[str, str]:
    """Key -> text of every name record a rename may change, and of the CFF names."""
    ids = set(_FAMILY_IDS) | set(_POSTSCRIPT_IDS) | {3} | _instance_postscript_ids(ttfont)
    names = {_name_key(record): record.toUnicode() for record in ttfont["name"].names if record.nameID in ids}
    return names | _cff_names(ttfont)


def _replace_first(text: str, old: str, new: str) -> str:
    """``text`` with the first ``old`` replaced by ``new`` (unchanged without ``old``)."""
    return text.replace(old, new, 1) if old and old in text else text


def unrename_binary(ttfont: TTFont, current_family: str, restored_family: str, *, to_original: bool) -> None:
    """Undo what :func:`rename_binary` did when ``restored_family`` became ``current_family``, in place.

    ``current_family`` is ``restored_family`` plus words (``Quicksand Bear Cat`` and ``Quicksand Cat``: what
    the removed concept added). Each family-bearing record (IDs 1, 4, 16, 18, 21) loses those words in
    its own language, the PostScript family in 6, 20, 25 and the named instances' names loses their
    PostScript form, the CFF names follow, and with ``to_original`` (no concept is left: the family is the
    one from before wai-font) the unique ID 3 loses its ``;wai`` and the names the first rename kept
    (:func:`keep_names_before`) are put back, that record deleted.
    """
    name_table = ttfont["name"]
    changed = _unrenamed(name_table.names, _cff_names(ttfont), str(name_table.getDebugName(6) or ""),
                         _instance_postscript_ids(ttfont), current_family, restored_family, to_original)
    if to_original:
        for record in list(name_table.names):
            text = record.toUnicode()
            if record.nameID >= 256 and text.startswith(NAMES_BEFORE_PREFIX):
                changed.update(json.loads(text[len(NAMES_BEFORE_PREFIX):]))
                name_table.removeNames(nameID=record.nameID)
    for record in name_table.names:
        key = _name_key(record)
        if key in changed:
            _set_record(record, changed[key], _ascii_fold(changed[key]))
    _set_cff_names(ttfont, {key: value for key, value in changed.items() if key.startswith("cff/")})

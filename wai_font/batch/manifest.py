"""``JOBS.toml``: which fonts, which concepts and glyphs, with which build options.

::

    [defaults]                      # any build option, for every font
    steps = 500
    model = "stable-diffusion-v1-5/stable-diffusion-v1-5"

    [[fonts]]                       # one entry per font or glob (paths relative to the manifest)
    path = "fonts/*-Bold*.ttf"
    seed = 3                        # options here override [defaults] for this entry
    [fonts.concepts]
    bear = "B,e"                    # concept -> glyphs, comma separated ...
    cat = ["C", "a"]                # ... or a list

Option keys are ``wai-font build``'s long option names with ``_`` for ``-`` (:data:`OPTIONS`). The
options that name one output (``output``), resume one run (``resume``) or concern the terminal
(``quiet``) are not batch options; ``checkpoint_every`` sets how often a group saves its checkpoint in
the cache folder (:mod:`wai_font.batch.jobs`). Everything is checked when the manifest is
read, before anything runs: each mistake is one :class:`~wai_font.errors.ConfigError` naming the file,
the table and the key (``JOBS.toml: fonts[2].steps: ...``). What needs the fonts themselves (a glyph a
font lacks, outputs that exist) is checked next, by :func:`wai_font.batch.jobs.plan_batch`.
Two concepts ask for the same set when their names give the same glyph suffix, case aside (``teddy bear``,
``Teddy-Bear``): their glyph names and files would collide.
"""

from __future__ import annotations

import glob
import math
import tomllib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

from wai_font.errors import ConfigError, WaiFontError
from wai_font.files import read_plain_file
from wai_font.fontio.naming import concept_suffix
from wai_font.fontio.policy import STYLISTIC_SETS

Check = Callable[[object], object]


def _integer(minimum: int | None) -> Check:
    def check(value: object) -> object:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"expected an integer, got {_shown(value)}")
        if minimum is not None and value < minimum:
            raise ValueError(f"expected an integer of at least {minimum}, got {value}")
        return value
    return check


def _number(low: float | None = None, high: float | None = None) -> Check:
    def check(value: object) -> object:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ValueError(f"expected a number, got {_shown(value)}")
        if low is not None and high is not None and not low <= value <= high:
            raise ValueError(f"expected a number from {low} to {high}, got {value}")
        if not math.isfinite(value):
            raise ValueError(f"expected a finite number, got {value}")
        return float(value)
    return check


def _text(value: object) -> object:
    if not isinstance(value, str):
        raise ValueError(f"expected a string, got {_shown(value)}")
    return value


def _flag(value: object) -> object:
    if not isinstance(value, bool):
        raise ValueError(f"expected true or false, got {_shown(value)}")
    return value


def _choice(*choices: str) -> Check:
    def check(value: object) -> object:
        if value not in choices:
            raise ValueError(f"expected one of {', '.join(choices)}, got {_shown(value)}")
        return value
    return check


OPTIONS: dict[str, Check] = {
    "family": _text, "keep_family": _flag, "face": _integer(0), "model": _text, "allow_pickle": _flag,
    "steps": _integer(1), "seed": _integer(None), "device": _choice("auto", "cpu", "cuda"),
    "precision": _choice("auto", "fp32", "fp16", "bf16"), "preview_dir": _text, "prompt": _text,
    "negative_prompt": _text, "guidance_scale": _number(), "lr": _number(), "acap_weight": _number(),
    "tone_weight": _number(), "augment_fill": _number(0.0, 1.0), "views": _integer(1), "force": _flag,
    "checkpoint_every": _integer(0), "location": _text, "vary": _choice("plain", "joint"), "morph_axis": _flag,
}
"""The build options a manifest may set, by key, with their checks (build's own ranges)."""
NOT_BATCH = {"output": "each font's output is named as build names it (use --out DIR for one folder)",
             "resume": "a batch resumes from its cache by itself", "quiet": "use `wai-font batch --quiet`", "concept": "concepts go in [fonts.concepts]",
             "glyphs": "glyphs go in [fonts.concepts], as concept = \"B,e\"",
             "word": "a word's letters go in [fonts.concepts], as bear = \"B,e,a,r\""}
FIELDS = {"family": "family_name", "tone_weight": "tone_peak", "augment_fill": "fill"}
"""Manifest keys whose config field (BuildConfig, OptimizeConfig, AugmentConfig) has another name."""
_KEYS = {field: key for key, field in FIELDS.items()}


def manifest_key(field: str) -> str:
    """The manifest key of a config field, for messages (:meth:`~wai_font.errors.WaiFontError.describe`)."""
    return _KEYS.get(field, field)


MAX_MANIFEST_BYTES = 16 << 20
"""A manifest lists fonts and concepts; a larger file is not one."""

@dataclass(frozen=True)
class FontEntry:
    """One font to run: a file matched by an entry's ``path``, with its concepts and options."""

    where: str
    """``fonts[2]``: the entry, for messages (1-based, as people count)."""
    font: Path
    concepts: tuple[tuple[str, tuple[str, ...]], ...]
    """(concept, glyph specs) in the manifest's order."""
    options: Mapping[str, object]
    """[defaults] overridden by the entry's own keys, checked; relative paths resolved."""


@dataclass(frozen=True)
class Manifest:
    path: Path
    fonts: tuple[FontEntry, ...]


def read_manifest(path: Path) -> Manifest:
    """Read and check ``path`` (see the module docstring); every font path exists and is listed once."""
    path = Path(path)
    try:
        data = tomllib.loads(read_plain_file(path, MAX_MANIFEST_BYTES, follow_link=True).decode("utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such manifest; give the path of a JOBS.toml") from None
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(f"{path}: not valid TOML ({error})") from None
    except RecursionError:
        raise ConfigError(f"{path}: nested too deeply to be a manifest; give a JOBS.toml of [defaults] and "
                          "[[fonts]] tables") from None
    except (OSError, ValueError) as error:
        raise ConfigError(f"{path}: cannot be read ({getattr(error, 'strerror', None) or error}); give a UTF-8 "
                          "TOML file") from None
    name = path.name

    def fail(where: str, message: str) -> ConfigError:
        return ConfigError(f"{name}: {where}: {message}")

    unknown = sorted(set(data) - {"defaults", "fonts"})
    if unknown:
        raise fail(unknown[0], "unknown table; a manifest has [defaults] and [[fonts]]")
    defaults = data.get("defaults", {})
    if not isinstance(defaults, dict):
        raise fail("defaults", "expected a table [defaults]")
    base = _options(defaults, "defaults", path.parent, fail)
    fonts = data.get("fonts")
    if not isinstance(fonts, list) or not fonts or not all(isinstance(f, dict) for f in fonts):
        raise fail("fonts", "expected at least one [[fonts]] table with a path and [fonts.concepts]")
    entries: list[FontEntry] = []
    seen: dict[tuple[Path, object], str] = {}
    for number, table in enumerate(fonts, start=1):
        where = f"fonts[{number}]"
        own = {k: v for k, v in table.items() if k not in ("path", "concepts")}
        options = {**base, **_options(own, where, path.parent, fail)}
        concepts = _concepts(table.get("concepts"), where, fail)
        for font in _font_paths(table.get("path"), where, path.parent, fail):
            identity = (font.resolve(), options.get("face"))
            if identity in seen:
                raise fail(f"{where}.path", f"{font} is also matched by {seen[identity]}; list each font once, "
                                            "with all its concepts in one [fonts.concepts]")
            seen[identity] = where
            entries.append(FontEntry(where=where, font=font, concepts=concepts, options=options))
    return Manifest(path=path, fonts=tuple(entries))


def _options(table: Mapping[str, object], where: str, folder: Path,
             fail: Callable[[str, str], ConfigError]) -> dict[str, object]:
    checked: dict[str, object] = {}
    for key, value in table.items():
        if key in NOT_BATCH:
            raise fail(f"{where}.{key}", f"not a batch option: {NOT_BATCH[key]}")
        if key not in OPTIONS:
            hint = " (keys are build's option names with _ for -)" if "-" in key else ""
            raise fail(f"{where}.{key}", f"unknown key{hint}; known: {', '.join(sorted(OPTIONS))}")
        try:
            checked[key] = OPTIONS[key](value)
        except ValueError as error:
            raise fail(f"{where}.{key}", str(error)) from None
    if "preview_dir" in checked:
        checked["preview_dir"] = folder / Path(str(checked["preview_dir"])).expanduser()
    model = checked.get("model")
    if isinstance(model, str) and (model.startswith((".", "~")) or _exists(folder / model)):
        checked["model"] = str(folder / Path(model).expanduser())
    return checked


def _concepts(table: object, where: str, fail: Callable[[str, str], ConfigError]) -> tuple[tuple[str, tuple[str, ...]], ...]:
    if not isinstance(table, dict) or not table:
        raise fail(f"{where}.concepts", "expected a table [fonts.concepts] of concept = \"B,e\" or [\"B\", \"e\"]")
    if len(table) > len(STYLISTIC_SETS):
        raise fail(f"{where}.concepts", f"{len(table)} concepts, and a font has {len(STYLISTIC_SETS)} stylistic sets "
                                        "(ss01-ss20), one per concept; give it at most that many")
    concepts = []
    folded: dict[str, str] = {}
    for concept, glyphs in table.items():
        key = f"{where}.concepts.{concept}"
        if isinstance(glyphs, str):
            specs = tuple(g.strip() for g in glyphs.split(",") if g.strip())
        elif isinstance(glyphs, list) and all(isinstance(g, str) for g in glyphs):
            specs = tuple(g for g in glyphs if g)
        else:
            raise fail(key, f"expected glyphs as \"B,e\" or [\"B\", \"e\"], got {_shown(glyphs)}")
        if not concept.strip():
            raise fail(key, "the concept is empty; name what the glyphs should depict, e.g. bear")
        if not specs:
            raise fail(key, "no glyphs; give at least one character or glyph name, e.g. \"B\"")
        try:
            same = concept_suffix(concept).casefold()
        except WaiFontError as error:
            raise fail(key, str(error)) from None
        if same in folded:
            raise fail(key, f"asks for the same stylistic set and glyph names as {where}.concepts.{folded[same]}; "
                            "give each concept once")
        folded[same] = concept
        concepts.append((concept, specs))
    return tuple(concepts)


def _font_paths(value: object, where: str, folder: Path, fail: Callable[[str, str], ConfigError]) -> list[Path]:
    if not isinstance(value, str) or not value:
        raise fail(f"{where}.path", f"expected a font path or glob as a string, got {_shown(value)}")
    pattern = folder / Path(value).expanduser()
    if glob.has_magic(value):
        found = sorted(Path(p) for p in glob.glob(str(pattern), recursive=True))
        if not found:
            raise fail(f"{where}.path", f"{value!r} matches no file (looked in {pattern.parent})")
        return found
    try:
        pattern.stat()
    except FileNotFoundError:
        raise fail(f"{where}.path", f"{pattern} does not exist") from None
    except OSError as error:  # a name longer than the file system allows, a path through a file
        raise fail(f"{where}.path", f"{str(pattern)[:80]}... cannot be looked up ({error.strerror})") from None
    return [pattern]


def _exists(path: Path) -> bool:
    """Whether ``path`` exists; a path the file system cannot even look up does not."""
    try:
        return path.exists()
    except OSError:
        return False


def _shown(value: object) -> str:
    return f"{type(value).__name__} {value!r}" if not isinstance(value, dict) else "a table"

"""The glyph cache: optimised outlines stored under a hash of everything that decided them.

A build optimises a *group* of glyphs together (one batched guidance call per step), but each glyph
(and each of its ``--candidates``) draws from a random stream of its own, seeded from the seed, the
concept, the glyph and the candidate: its result does not depend on the glyphs batched with it, so each
is its own entry and adding a letter to a group optimises that letter alone. Not to the last bit: the
UNet and VAE kernels round a batch of 3 differently from a batch of 1 (1e-6 relative in fp32 on CPU),
guidance multiplies that by its scale and the loop carries it on (B of Quicksand with the tiny model,
alone or with e and a: 7e-5 canvas pixels apart after 1 step, 5e-4 after 5, at the paper's learning
rate), so an entry stands for the glyph in any group, and a build that finds some of its glyphs cached
may differ in those last bits from one that optimised them all together. The key of a glyph is the
SHA-256 of the canonical JSON (sorted keys, no spaces, no NaN) of::

    algorithm   ALGORITHM, raised whenever the optimisation or the clean-up changes its output
    glyph       its contours in font units and its character
    metrics     the font metrics the canvas frame and the ink limits read (units per em, cap height,
                ascender, Windows ascent and descent)
    concept, prompt (formatted), negative_prompt, seed
    stream, candidate   the seed of the glyph's own random stream and which candidate it is
    masters     with ``--vary joint``, the glyph's masters (they share its guidance batch)
    loop, sds   every field of OptimizeConfig (augmentation included) and SDSConfig
    model       hub id and snapshot revision, or a digest of a local folder's files
    device, precision   the device type and the resolved dtypes: CPU and CUDA give different floats
    versions    the installed torch and diffusers (their kernels and schedulers decide the last bits)

Glyph names, the font's other glyphs, its file name and its family are not in the key: the same
letters of a renamed or extended font hit the same entries.

A group that is still running keeps its checkpoint in ``checkpoints/<digest of its keys>.safetensors``
(:mod:`wai_font.store.checkpoint`), so a worker that takes it over from a dead one continues where it stopped.

``timings/<digest>.json`` keeps how long optimisation steps took, per model, device and precision (the
*profile*): the total seconds and the number of glyph-view steps (glyphs × views × steps) of every group
run with that cache. ``wai-font batch --dry-run`` multiplies the steps still to run by that measured
rate. Timings are an estimate's input, not results: a lost update between two writers only costs a
sample.

An entry is one JSON file ``entries/<k[:2]>/<k>.json`` holding the cleaned contours in font units
(float64, exact through JSON) and the run's final losses. Entries are immutable: they appear through a
temporary sibling and a rename (a reader sees a whole file or none), and an existing valid entry is
never replaced, so several processes or machines may share one folder. A file that does not parse is
ignored (and replaced by the next writer). This module reads and writes files only; it imports neither
torch nor anything above :mod:`wai_font.fontio`, so the pipeline, ``build`` and ``batch`` all use it.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import json
import logging
import os
import re
import stat as stat_kind
import sys
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wai_font.errors import ConfigError
from wai_font.files import read_plain_file
from wai_font.fontio import CubicGlyph, FontMetrics, atomic_write_bytes
from wai_font.model_source import ModelSource
from wai_font.store.canonical import canonical_json
from wai_font.store.model_identity import model_identity

log = logging.getLogger(__name__)

ALGORITHM = "wai-font glyph 2"
"""Part of every key; a change of what the optimisation computes must change it."""
ENTRY_FORMAT = "wai-font glyph entry 2"
"""Entry format 2 holds a digest of its value; an entry of format 1 is a miss."""
MAX_ENTRY_BYTES = 16 << 20
"""An entry holds a few hundred points; a larger file is not one of ours."""
MAX_COORDINATE = 32767.0
"""The largest coordinate a font can store (glyf and CFF alike)."""
_KEY_RE = re.compile(r"^[0-9a-f]{64}$")
_SHARD_RE = re.compile(r"^[0-9a-f]{2}$")
_TEMPORARY_RE = re.compile(r"^\.[^/]+\.[A-Za-z0-9_]{8}\.tmp$")
"""What :func:`wai_font.fontio.atomic_write_bytes` names its temporary sibling: ``.NAME.XXXXXXXX.tmp``."""
CACHE_ENV = "WAI_FONT_CACHE"
"""Environment variable naming the cache folder (below ``--cache``, above the platform default)."""


def default_cache_dir() -> Path:
    """``$WAI_FONT_CACHE``, else the platform's user cache folder + ``wai-font``.

    Linux and other Unix: ``$XDG_CACHE_HOME/wai-font`` (``~/.cache/wai-font``); macOS:
    ``~/Library/Caches/wai-font``; Windows: ``%LOCALAPPDATA%\\wai-font\\Cache``.
    """
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV]).expanduser()
    home = Path.home()
    if sys.platform == "darwin":
        return home / "Library" / "Caches" / "wai-font"
    if sys.platform == "win32":
        return Path(os.environ.get("LOCALAPPDATA") or home / "AppData" / "Local") / "wai-font" / "Cache"
    return Path(os.environ.get("XDG_CACHE_HOME") or home / ".cache") / "wai-font"


@dataclass(frozen=True)
class GlyphEntry:
    """One cached glyph: its outline in font units and how the run that made it went."""

    contours: tuple[np.ndarray, ...]
    """Cleaned closed cubic contours, float64 ``(3k, 2)``, font units: what the writer receives."""
    acap_final: float | None
    tone_final: float | None
    sds_final: float | None
    """The group's last SDS loss."""
    steps: int
    skipped_steps: int


def glyph_key(glyph: CubicGlyph, metrics: FontMetrics, settings: Mapping[str, object]) -> str:
    """The key of ``glyph`` optimised under ``settings``.

    ``settings`` holds everything else in the module docstring's list (concept, prompts, seed, the
    glyph's stream and candidate, loop, sds, model, device, precision) as JSON-able values.
    """
    value = {"algorithm": ALGORITHM, "versions": library_versions(), **settings,
             "glyph": {"contours": [np.asarray(c, dtype=np.float64).tolist() for c in glyph.contours],
                       "unicode": glyph.unicode},
             "metrics": {"units_per_em": metrics.units_per_em, "cap_height": metrics.cap_height,
                         "ascender": metrics.ascender, "win_ascent": metrics.win_ascent,
                         "win_descent": metrics.win_descent}}
    try:
        return hashlib.sha256(canonical_json(value)).hexdigest()
    except ValueError as error:  # a NaN or infinite setting
        raise ConfigError(f"a setting is not a finite number ({error}); give finite values") from None


def library_versions() -> dict[str, str | None]:
    """The installed torch and diffusers versions, read from their metadata (neither is imported)."""
    found: dict[str, str | None] = {}
    for name in ("torch", "diffusers"):
        try:
            found[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            found[name] = None
    return found


class GlyphCache:
    """A cache folder: ``entries/`` (the glyphs) and ``models/`` (digests of local model folders)."""

    def __init__(self, folder: Path) -> None:
        self.folder = Path(folder).expanduser()

    def _path(self, key: str) -> Path:
        return self.folder / "entries" / key[:2] / f"{key}.json"

    def get(self, key: str) -> GlyphEntry | None:
        """The entry for ``key``, or None when it is absent, unreadable or not this cache's own (a miss).

        The file must be a regular file (not a link, a device or a FIFO) of at most
        :data:`MAX_ENTRY_BYTES`, in this cache's entry format, for this key, whose digest matches its
        value and whose contours are closed cubic ones of finite coordinates a font can store.
        """
        path = self._path(key)
        try:
            data = json.loads(read_plain_file(path, MAX_ENTRY_BYTES))
            entry = _entry_of(data, key)
        except FileNotFoundError:
            return None
        except (OSError, ValueError, KeyError, TypeError, AttributeError, RecursionError) as error:
            log.warning("cache entry %s is not usable (%s); the glyph is optimised again", path, error)
            return None
        # The last use, for `wai-font cache prune --older-than`; the content stays as written.
        try:
            os.utime(path, follow_symlinks=False)
        except (OSError, NotImplementedError):
            pass
        return entry

    def put(self, key: str, entry: GlyphEntry, *, label: Mapping[str, str]) -> None:
        """Store ``entry`` under ``key`` unless a valid one is there already (entries never change)."""
        path = self._path(key)
        if os.path.lexists(path) and self.get(key) is not None:
            return
        path.parent.mkdir(parents=True, exist_ok=True)
        value = _entry_value(entry)
        data = {"format": ENTRY_FORMAT, "key": key, "label": dict(label), **value,
                "digest": hashlib.sha256(canonical_json(value)).hexdigest()}
        atomic_write_bytes(path, json.dumps(data, sort_keys=True).encode() + b"\n")

    def checkpoint_path(self, keys: Sequence[str]) -> Path:
        """Where the group of these glyph keys keeps its checkpoint while it runs."""
        return self.folder / "checkpoints" / f"{hashlib.sha256(':'.join(keys).encode()).hexdigest()}.safetensors"

    def _timing_path(self, profile: Mapping[str, object]) -> Path:
        return self.folder / "timings" / f"{hashlib.sha256(canonical_json(profile)).hexdigest()}.json"

    def record_steps(self, profile: Mapping[str, object], seconds: float, glyph_view_steps: int) -> None:
        """Add a group's optimisation time (``seconds`` over ``glyph_view_steps``) to the profile's record."""
        if glyph_view_steps <= 0:
            return
        path = self._timing_path(profile)
        total, count = self.step_record(profile) or (0.0, 0)
        path.parent.mkdir(parents=True, exist_ok=True)
        record = {"profile": dict(profile), "seconds": total + seconds, "glyph_view_steps": count + glyph_view_steps}
        atomic_write_bytes(path, canonical_json(record) + b"\n")

    def step_record(self, profile: Mapping[str, object]) -> tuple[float, int] | None:
        """(seconds, glyph-view steps) measured with this profile so far; None when nothing was measured."""
        try:
            data = json.loads(self._timing_path(profile).read_bytes())
            seconds, count = float(data["seconds"]), int(data["glyph_view_steps"])
        except (OSError, ValueError, KeyError, TypeError):
            return None
        return (seconds, count) if count > 0 and seconds >= 0 else None

    def own_files(self) -> Iterator[tuple[str, Path, os.stat_result]]:
        """``(kind, path, lstat)`` of every file of this cache's own naming: ``entry``, ``checkpoint``, ``temporary``.

        Nothing is followed through a link, and nothing outside ``entries/<xx>/`` and ``checkpoints/`` is
        listed: a link, a folder, a device or a file of another name there is passed over.
        """
        shards = [shard for entries in _real_dirs(self.folder, only="entries") for shard in _real_dirs(entries)]
        for shard in shards:
            if not _SHARD_RE.match(shard.name):
                continue
            for item, stat in _regular_files(shard):
                if item.name.endswith(".json") and _KEY_RE.match(item.name[:-5]) and item.name.startswith(shard.name):
                    yield "entry", item, stat
                elif _TEMPORARY_RE.match(item.name):
                    yield "temporary", item, stat
        for folder in _real_dirs(self.folder, only="checkpoints"):
            for item, stat in _regular_files(folder):
                if item.name.endswith(".safetensors") and _KEY_RE.match(item.name[:-12]):
                    yield "checkpoint", item, stat
                elif _TEMPORARY_RE.match(item.name):
                    yield "temporary", item, stat

    def entries(self) -> list[Path]:
        return sorted(path for kind, path, _ in self.own_files() if kind == "entry")

    def info(self) -> dict[str, object]:
        """Folder, entry count, total bytes, and the oldest and newest last use (seconds since the epoch)."""
        stats = [stat for kind, _, stat in self.own_files() if kind == "entry"]
        return {"folder": str(self.folder), "entries": len(stats), "bytes": sum(s.st_size for s in stats),
                "oldest_use": min((s.st_mtime for s in stats), default=None),
                "newest_use": max((s.st_mtime for s in stats), default=None)}

    def prune(self, *, older_than_s: float | None) -> tuple[int, int]:
        """Remove entries unused for ``older_than_s`` seconds (None: all), their checkpoints and stale
        temporaries; (files, bytes).

        Only what this cache wrote goes: files of its own naming (:meth:`own_files`), an entry only when
        it is in the entry format, never through a link and never outside the cache folder.
        """
        now = time.time()
        removed = freed = 0
        for kind, path, stat in list(self.own_files()):
            stale = kind == "temporary" and now - stat.st_mtime > 3600
            if not (older_than_s is None or now - stat.st_mtime > older_than_s or stale):
                continue
            if kind == "entry" and not _in_entry_format(path):
                continue
            try:
                _unlink_in(path, stat)
            except OSError as error:
                log.warning("%s was not removed: %s", path, error.strerror or error)
                continue
            removed, freed = removed + 1, freed + stat.st_size
        return removed, freed

    def model_identity(self, source: ModelSource) -> dict[str, str] | None:
        """What identifies a model's weights (:func:`wai_font.store.model_identity.model_identity`); local
        digests memoised in the cache's ``models/``."""
        return model_identity(source, memo=self.folder / "models")


def human_bytes(count: int) -> str:
    value = float(count)
    for unit in ("B", "KiB", "MiB", "GiB"):
        if value < 1024 or unit == "GiB":
            return f"{value:.0f} {unit}" if unit == "B" else f"{value:.1f} {unit}"
        value /= 1024
    return f"{value:.1f} GiB"


def store_group(cache: GlyphCache, keys: Sequence[str], entries: Sequence[GlyphEntry], names: Sequence[str],
                concept: str) -> None:
    """Store each optimised glyph under its key, at once (``label`` only helps people reading)."""
    for key, entry, name in zip(keys, entries, names, strict=True):
        cache.put(key, entry, label={"glyph": name, "concept": concept})


def _entry_value(entry: GlyphEntry) -> dict[str, object]:
    """What an entry's digest covers: everything the writer and the report read of it."""
    return {"contours": [np.asarray(c, dtype=np.float64).tolist() for c in entry.contours],
            "acap_final": entry.acap_final, "tone_final": entry.tone_final, "sds_final": entry.sds_final,
            "steps": entry.steps, "skipped_steps": entry.skipped_steps}


def _entry_of(data: object, key: str) -> GlyphEntry:
    """The entry ``data`` holds, once it is known to be this cache's own for ``key``; ValueError otherwise."""
    if not isinstance(data, dict) or data.get("format") != ENTRY_FORMAT or data.get("key") != key:
        raise ValueError("not an entry of this key in this cache's format")
    value = {name: data[name] for name in ("contours", "acap_final", "tone_final", "sds_final", "steps",
                                           "skipped_steps")}
    if data.get("digest") != hashlib.sha256(canonical_json(value)).hexdigest():
        raise ValueError("its digest does not match its contents")
    contours = tuple(np.asarray(c, dtype=np.float64).reshape(-1, 2) for c in value["contours"])
    if not contours or any(len(c) < 3 or len(c) % 3 or not np.isfinite(c).all() or np.abs(c).max() > MAX_COORDINATE
                           for c in contours):
        raise ValueError("its contours are not closed cubic ones of finite coordinates a font can store")
    for name in ("acap_final", "tone_final", "sds_final"):
        if value[name] is not None and not isinstance(value[name], (int, float)):
            raise ValueError(f"its {name} is not a number")
    return GlyphEntry(contours=contours, acap_final=value["acap_final"], tone_final=value["tone_final"],
                      sds_final=value["sds_final"], steps=int(value["steps"]), skipped_steps=int(value["skipped_steps"]))


def _real_dirs(folder: Path, only: str | None = None) -> Iterator[Path]:
    """The subfolders of ``folder`` (``only``: that one) that are folders themselves, not links to one."""
    try:
        with os.scandir(folder) as items:
            found = sorted(Path(item.path) for item in items if (only is None or item.name == only)
                           and item.is_dir(follow_symlinks=False))
    except (FileNotFoundError, NotADirectoryError):
        return
    yield from found


def _regular_files(folder: Path) -> list[tuple[Path, os.stat_result]]:
    """The plain files directly in ``folder``, with their lstat; links, folders, devices and FIFOs left out."""
    found = []
    try:
        with os.scandir(folder) as items:
            for item in items:
                try:
                    info = item.stat(follow_symlinks=False)
                except OSError:
                    continue
                if stat_kind.S_ISREG(info.st_mode):
                    found.append((Path(item.path), info))
    except (FileNotFoundError, NotADirectoryError):
        return []
    return sorted(found, key=lambda pair: pair[0])


def _in_entry_format(path: Path) -> bool:
    """Whether the file at ``path`` is an entry in this cache's format (of any key, whatever its digest)."""
    try:
        data = json.loads(read_plain_file(path, MAX_ENTRY_BYTES))
    except (OSError, ValueError, RecursionError):
        return False
    return isinstance(data, dict) and data.get("format") in (ENTRY_FORMAT, "wai-font glyph entry 1")


def _unlink_in(path: Path, seen: os.stat_result) -> None:
    """Remove ``path`` through a descriptor of its own folder (opened without following a link), only
    when it is still the plain file that was listed."""
    flags = os.O_RDONLY | getattr(os, "O_DIRECTORY", 0) | getattr(os, "O_NOFOLLOW", 0)
    if os.unlink not in os.supports_dir_fd:
        os.unlink(path)
        return
    folder = os.open(path.parent, flags)
    try:
        now = os.stat(path.name, dir_fd=folder, follow_symlinks=False)
        if (now.st_ino, now.st_dev) != (seen.st_ino, seen.st_dev) or not stat_kind.S_ISREG(now.st_mode):
            raise OSError(f"{path.name} changed since it was listed")
        os.unlink(path.name, dir_fd=folder)
    finally:
        os.close(folder)

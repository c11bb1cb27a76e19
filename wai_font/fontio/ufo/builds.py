"""Sources whose build runs no feature writers: the alternates' features as a file the designer includes.

A UFO or designspace written by ``wai-font add`` reaches its alternates through wai-font's ufo2ft feature
writer, which its lib declares (:mod:`wai_font.fontio.ufo.features`). A project that writes every feature
by hand compiles with no writers at all (Source Code Pro's ``buildVFs.py``: ``fontmake -m ... -o variable
--feature-writer None``; ``ufo2ft.compile...(featureWriters=[])``), and the command line wins over the lib:
the alternate is compiled but nothing reaches it. Such a project works with feature files, so wai-font
offers one:

* :func:`build_without_writers` finds the project's build file that says so: a script or config at the
  project root or in a folder down to the source's (``*.py``, ``*.sh``, ``Makefile``, ``*.yaml``, ...),
  never outside the project root, never a link, never quoted;
* :func:`write_alternates_features` writes the ssNN, salt and aalt blocks of the written source's record
  as ``<output stem>.alternates.fea`` beside it, and names the masters whose ``features.fea`` need the
  ``include`` (those that compile a GSUB of their own: varLib merges only those, so a sparse master
  without one stays without);
* once included, the writer finds its blocks in the features (:func:`wai_font.fontio.ufo.features.reached_by_features`)
  and adds nothing, so a build with the writers on gets the lookups once.
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from fnmatch import fnmatch
from pathlib import Path

from wai_font.errors import InputFontError
from wai_font.fontio.output import atomic_write_bytes
from wai_font.fontio.ufo.features import (
    alternate_feature_blocks,
    defines_gsub,
    designer_salt,
    feature_file_tags,
    record_tags,
)
from wai_font.fontio.ufo.includes import include_base, project_root, read_features
from wai_font.fontio.ufo.records import wai_records

BUILD_FILES = ("*.py", "*.sh", "*.bash", "*.cmd", "*.bat", "*.ps1", "Makefile", "*.mk", "justfile", "*.yaml", "*.yml",
               "*.toml", "*.cfg")
"""File names a project's build may be written in."""
MAX_BUILD_FILE = 1 << 20
"""Bytes: a larger file is no build script and is not read."""
_NO_WRITERS = re.compile(r"""feature[-_]?writers?['"]?\s*(?:[,=:]\s*)?['"]?(?:None\b|\[\s*\])""", re.IGNORECASE)
"""``--feature-writer None`` (fontmake, also as ``'--feature-writer', 'None'`` in a script), ``featureWriters=[]``."""


def build_without_writers(source: Path, root: Path) -> Path | None:
    """The first build file, from the project root down to the folder holding ``source``, that compiles with
    no feature writers; None when none says so.

    Only regular files directly in those folders are read (no links, none larger than
    :data:`MAX_BUILD_FILE`), and only the folders inside ``root``.
    """
    real_root = Path(os.path.realpath(root))
    folder = Path(os.path.realpath(Path(source).absolute().parent))
    chain = [folder, *folder.parents]
    if real_root not in chain:
        return None
    for current in reversed(chain[:chain.index(real_root) + 1]):
        found = _build_file_in(current)
        if found is not None:
            return found
    return None


def _build_file_in(folder: Path) -> Path | None:
    try:
        entries = sorted(os.scandir(folder), key=lambda entry: entry.name)
    except OSError:
        return None
    for entry in entries:
        if not any(fnmatch(entry.name, pattern) for pattern in BUILD_FILES):
            continue
        try:
            if entry.is_symlink() or not entry.is_file() or entry.stat().st_size > MAX_BUILD_FILE:
                continue
            text = Path(entry.path).read_text(encoding="utf-8", errors="replace")
        except OSError:
            continue
        if _NO_WRITERS.search(text):
            return Path(entry.path)
    return None


def without_writers_note(source: Path, root: Path) -> str | None:
    """The sentence ``inspect`` and ``add`` say when the project builds ``source`` with no feature writers."""
    found = build_without_writers(source, root)
    if found is None:
        return None
    shown = os.path.relpath(found, os.path.realpath(root))
    return (f"{shown} compiles {Path(source).name} with no feature writers (fontmake --feature-writer None), so "
            "wai-font's writer adds no stylistic set or salt there: include the alternates' feature file "
            "`wai-font add` writes beside its output in the masters' features.fea.")


@dataclass(frozen=True)
class AlternatesFeatures:
    """The feature file written for a source whose build runs no feature writers."""

    path: Path
    """``<output stem>.alternates.fea`` beside the written source."""
    include: str
    """The statement to add to each of :attr:`masters`' ``features.fea`` (resolved from the UFO's folder)."""
    masters: tuple[str, ...]
    """The written UFOs (file names) whose features need it: those that compile a GSUB of their own."""


def features_path(output: Path) -> Path:
    """``<output stem>.alternates.fea`` beside a written UFO or designspace."""
    return output.with_name(f"{output.stem}.alternates.fea")


def write_alternates_features(output: Path, default: Path, masters: Sequence[Path]) -> AlternatesFeatures:
    """Write the ssNN, salt and aalt blocks of the written source ``output`` (its default master UFO
    ``default``, its master UFOs ``masters``) as :func:`features_path`, atomically.

    Raises:
        InputFontError: the written default master has no wai-font record, or its features do not read.
        OutputError: the file cannot be written.
    """
    import ufoLib2

    target = features_path(output)
    opened = {Path(path): ufoLib2.Font.open(path, lazy=True) for path in dict.fromkeys([default, *masters])}
    root = project_root(include_base(output))
    reads = {path: read_features(ufo.features.text or "", ufo.keys(), path, root) for path, ufo in opened.items()}
    records = [r for r in wai_records(opened[Path(default)], Path(default)) if r["name"] in opened[Path(default)]]
    if not records:
        raise InputFontError(f"{output} has no wai-font alternates to write features for; run `wai-font add` first.")
    # Tags a record owns are wai-font's even when an earlier alternates file is included already.
    existing = feature_file_tags(reads[Path(default)].tree) - record_tags(records)
    blocks = alternate_feature_blocks(records, existing, Path(default).name,
                                      designer_salt(reads[Path(default)].tree, ours=[r["name"] for r in records]))
    text = (f"# The stylistic sets and salt of wai-font's alternates in {output.name}, for builds that run no\n"
            "# feature writers (fontmake --feature-writer None). Include it in the masters' features.fea.\n"
            + "\n".join(block.asFea() for block in blocks) + "\n")
    atomic_write_bytes(target, text.encode("utf-8"))
    with_gsub = tuple(path.name for path, read in reads.items() if defines_gsub(read.tree))
    return AlternatesFeatures(target, f"include({target.name});", with_gsub or tuple(path.name for path in reads))

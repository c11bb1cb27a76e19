"""Outputs that appear together or not at all: write each into a staging folder beside it, then rename.

A build writes a font (a file, a UFO folder, or a designspace with its master UFOs), a proof, a specimen
page and a report, possibly into two folders (``--preview-dir``). Each is written into a hidden staging
folder inside its own destination folder (``.wai-font-stage.<pid>.<random>``, so on the same disk), and
:meth:`Staging.commit` renames everything the writers put there into place once all of them succeeded.
Until then a reader sees the old outputs or none; when anything fails, :meth:`Staging.discard` removes
the staging folders and nothing of the attempt stays. A replaced output folder (a UFO with ``--force``)
is moved into the staging folder first and removed with it.

A staging folder whose process is gone (killed with SIGKILL, a machine that lost power) is swept by the
next build that writes into the same folder (:func:`sweep_stale`).
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
from collections.abc import Sequence
from pathlib import Path

from wai_font.errors import OutputError
from wai_font.files import remove_stale

PREFIX = ".wai-font-stage."
_STAGE_RE = re.compile(r"\.wai-font-stage\.(?P<pid>\d+)\.[A-Za-z0-9_]+")


class Staging:
    """Staging folders for outputs whose final paths are ``finals`` (one per destination folder)."""

    def __init__(self, finals: Sequence[Path]) -> None:
        self.finals = [Path(p) for p in finals]
        self.folders: dict[Path, Path] = {}
        try:
            for folder in dict.fromkeys(p.parent for p in self.finals):
                folder.mkdir(parents=True, exist_ok=True)
                sweep_stale(folder)
                self.folders[folder] = Path(tempfile.mkdtemp(dir=folder, prefix=f"{PREFIX}{os.getpid()}."))
        except OSError as error:
            self.discard()
            raise OutputError(f"Cannot write in {error.filename or folder}: {error.strerror}; choose another output "
                              "folder.") from None

    def path(self, final: Path) -> Path:
        """Where the writer of ``final`` writes it until :meth:`commit`."""
        return self.folders[Path(final).parent] / Path(final).name

    def commit(self) -> None:
        """Rename everything written into the staging folders into their destination folders."""
        for folder, stage in self.folders.items():
            for item in sorted(stage.iterdir()):
                if item.name.startswith(PREFIX):
                    continue
                target = folder / item.name
                try:
                    if target.is_dir() and not target.is_symlink():
                        os.replace(target, stage / f"{PREFIX}replaced.{item.name}")
                    os.replace(item, target)
                except OSError as error:
                    raise OutputError(f"Cannot write {target}: {error.strerror}; choose another output path.") from None
        self.discard()

    def discard(self) -> None:
        """Remove the staging folders and whatever is still in them."""
        for stage in self.folders.values():
            shutil.rmtree(stage, ignore_errors=True)
        self.folders = {}


def sweep_stale(folder: Path) -> list[Path]:
    """Remove the staging folders in ``folder`` whose process no longer runs on this machine; the removed."""
    return remove_stale(folder, _STAGE_RE)

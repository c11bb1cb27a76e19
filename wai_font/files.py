"""Files someone else may have made, and temporaries a killed process left behind.

Reports, manifests, cache entries and model configs can come from anywhere. Opening one must not block
on a FIFO, read a device such as ``/dev/zero`` until memory runs out, or follow a link out of the folder
it was found in: :func:`read_plain_file` refuses each before reading a byte, and never reads more than
its limit.

Every temporary wai-font creates beside an output carries the id of the process that made it, so the
next run can tell one a SIGKILL left behind from one a running process still writes:
:func:`remove_stale` removes those whose process is gone, and nothing else.
"""

from __future__ import annotations

import os
import re
import shutil
import stat as stat_kind
from pathlib import Path


def read_plain_file(path: Path, limit: int, *, follow_link: bool = False) -> bytes:
    """The bytes of the regular file at ``path`` (never a device or a FIFO), at most ``limit``.

    ``follow_link``: a link to a plain file is read too (a path the user typed); without it, a link is
    refused like a device (a path found inside a folder someone else may write to).

    Raises FileNotFoundError when there is none, OSError or ValueError when it is not a plain file of
    at most ``limit`` bytes.
    """
    info = os.stat(path) if follow_link else os.lstat(path)
    if not stat_kind.S_ISREG(info.st_mode):
        raise ValueError("it is not a plain file (a link, a folder, a device or a FIFO)")
    if info.st_size > limit:
        raise ValueError(f"it is {info.st_size} bytes, more than the {limit} it may be")
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | (0 if follow_link else getattr(os, "O_NOFOLLOW", 0))
    descriptor = os.open(path, flags)
    with os.fdopen(descriptor, "rb") as stream:
        data = stream.read(limit + 1)
    if len(data) > limit:
        raise ValueError(f"it holds more than the {limit} bytes it may be")
    return data


def process_running(pid: int) -> bool:
    """Whether a process with this id runs on this machine (this one does; one we may not signal does too)."""
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return pid > 0
    return True


def remove_stale(folder: Path, pattern: re.Pattern[str]) -> list[Path]:
    """Remove the entries of ``folder`` named by ``pattern`` whose process no longer runs; the removed.

    ``pattern`` matches a whole name and captures the creating process's id as its ``pid`` group. A
    link is removed as a link, never followed; a folder with everything in it (without following the
    links inside it). An entry that cannot be removed is left for a later run.
    """
    removed: list[Path] = []
    try:
        names = os.listdir(folder)
    except OSError:
        return removed
    for name in names:
        match = pattern.fullmatch(name)
        if match is None or process_running(int(match.group("pid"))):
            continue
        item = Path(folder) / name
        try:
            if stat_kind.S_ISDIR(os.lstat(item).st_mode):
                shutil.rmtree(item)
            else:
                item.unlink()
        except OSError:
            continue
        removed.append(item)
    return removed

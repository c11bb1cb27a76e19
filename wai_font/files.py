"""Reading a file someone else may have made: a plain file, bounded by size, never through a link.

Reports, manifests, cache entries and model configs can come from anywhere. Opening one must not block
on a FIFO, read a device such as ``/dev/zero`` until memory runs out, or follow a link out of the folder
it was found in: :func:`read_plain_file` refuses each before reading a byte, and never reads more than
its limit.
"""

from __future__ import annotations

import os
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

"""Canonical JSON: the one text of a value that the store hashes (cache keys, model digests, timings);
and the digest of a written output, by which a batch rerun knows an output is still the one it wrote."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path


def canonical_json(value: object) -> bytes:
    """JSON with sorted keys and no spaces; NaN and infinities refused (they have no canonical text)."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False).encode()


def path_digest(path: Path) -> str | None:
    """sha256 of a written output: a file's bytes, or a folder's files (a UFO) by their relative paths.

    None when ``path`` is neither a plain file nor a folder (missing, a link, a device).
    """
    path = Path(path)
    digest = hashlib.sha256()
    if path.is_symlink():
        return None
    if path.is_file():
        with path.open("rb") as stream:
            for block in iter(lambda: stream.read(1 << 20), b""):
                digest.update(block)
        return digest.hexdigest()
    if not path.is_dir():
        return None
    for item in sorted(p for p in path.rglob("*") if p.is_file() and not p.is_symlink()):
        digest.update(str(item.relative_to(path).as_posix()).encode() + b"\0")
        digest.update(hashlib.sha256(item.read_bytes()).digest())
    return digest.hexdigest()

"""What identifies a Stable Diffusion model's weights, without loading them (a part of every cache key).

A hub id is identified by the commit of its snapshot in the local Hugging Face cache; a local folder by
the SHA-256 of every file the model loader reads. Reading a multi-gigabyte folder takes a while, so a
folder's digest is remembered under its files' sizes and modification times (``memo``).
"""

from __future__ import annotations

import hashlib
import logging
from pathlib import Path

from wai_font.fontio import atomic_write_bytes
from wai_font.model_source import SUBFOLDERS, ModelSource
from wai_font.store.canonical import canonical_json

log = logging.getLogger(__name__)


def model_identity(source: ModelSource, *, memo: Path | None = None) -> dict[str, str] | None:
    """``{"hub": id, "revision": commit}`` or ``{"folder_sha256": digest}``; None when not knowable yet.

    A hub id is identified by the snapshot in the local Hugging Face cache (None when it has not been
    downloaded: nothing can be cached for it before the first run). A local folder is identified by
    the SHA-256 of every file the model loader reads (weights, configs, tokenizer), with their
    relative paths; a digest is remembered in ``memo`` under the files' sizes and modification times,
    so a multi-gigabyte folder is read once, not on every run.
    """
    if source.folder is None:
        return _hub_revision(source.model)
    files = sorted(p for sub in SUBFOLDERS for p in (source.folder / sub).rglob("*") if p.is_file())
    files += [p for p in (source.folder / "model_index.json",) if p.is_file()]
    stamp = hashlib.sha256(canonical_json([[p.relative_to(source.folder).as_posix(), p.stat().st_size,
                                            p.stat().st_mtime_ns] for p in files])).hexdigest()
    remembered = memo / stamp if memo is not None else None
    if remembered is not None and remembered.is_file():
        return {"folder_sha256": remembered.read_text().strip()}
    digest = hashlib.sha256()
    for file in files:
        digest.update(file.relative_to(source.folder).as_posix().encode() + b"\0")
        digest.update(_file_sha256(file).encode())
    if remembered is not None:
        remembered.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(remembered, digest.hexdigest().encode())
    return {"folder_sha256": digest.hexdigest()}


def _file_sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _hub_revision(hub_id: str) -> dict[str, str] | None:
    """The commit of the hub id's snapshot in the local Hugging Face cache, without network access."""
    try:
        import huggingface_hub

        folder = Path(huggingface_hub.snapshot_download(hub_id, allow_patterns=["model_index.json"],
                                                        local_files_only=True))
    except Exception as error:  # not cached, or no huggingface_hub: nothing to key on yet
        log.debug("no local snapshot of %s: %r", hub_id, error)
        return None
    return {"hub": hub_id, "revision": folder.name}

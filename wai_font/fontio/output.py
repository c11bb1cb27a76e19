"""Writing outputs safely: never over the input, never half a file.

A font is written to a temporary sibling in the output's own directory and then moved into place with
``os.replace``, which is atomic on one file system. If anything fails before that, the temporary is
removed and the old output (if any) is untouched, so a crash, a full disk or a bad glyph never leaves
a truncated font where a user's previous build was. A UFO is a directory, so it is built in a
temporary sibling directory and swapped in; an existing UFO replaced under ``--force`` is moved aside
first and restored if the swap fails. A temporary is named ``.<output name>.<pid>.<random>.tmp``: one
whose process was killed (SIGKILL, power loss) is swept by the next write of the same output
(:func:`wai_font.files.remove_stale`).

What kind of file is written follows from the output's extension, checked against the input by
:func:`check_output_kind` before anything else happens (the build command calls it before an hour of
optimisation); each format says which extensions it writes
(:attr:`FormatHandler.output_kinds <wai_font.fontio.registry.FormatHandler.output_kinds>`).
wai-font keeps a binary font's outline format: glyf input gives ``.ttf``, CFF or CFF2 input gives
``.otf``, and either can also be written as a web font of the same outlines (``.woff``, ``.woff2``). A
UFO source gives a UFO, or a ``.ttf``/``.otf`` compiled from it as fontmake would; a ``.designspace``
gives a ``.designspace`` beside its new master UFOs (:mod:`wai_font.fontio.designspace.writer`).
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path

from wai_font.errors import OutputError
from wai_font.files import remove_stale
from wai_font.fontio.registry import format_of
from wai_font.fontio.types import FontSource, OutputKind


def check_output_path(input_path: Path, output: Path, force: bool, *, parent_may_be_missing: bool = False) -> None:
    """Refuse an output that is, lies inside or holds the input, exists (without ``force``), or has no parent folder.

    Paths are compared as real paths (symbolic links resolved, as far as they exist), so neither a
    link nor ``..`` can point an output into a UFO input (``-o in.ufo/inner.ufo``) or make a
    replaced output folder take the input with it.

    ``parent_may_be_missing``: the caller creates the folder itself just before writing (``build``).
    """
    output = Path(output)
    real_input, real_output = Path(os.path.realpath(input_path)), Path(os.path.realpath(output))
    if real_output == real_input:
        raise OutputError(f"Output {output} is the input font; write to another path (wai-font never edits its input).")
    if real_input in real_output.parents:
        raise OutputError(
            f"Output {output} is inside the input {input_path}; write it outside the input (wai-font never edits its input)."
        )
    if real_output in real_input.parents:
        raise OutputError(
            f"Output {output} holds the input {input_path}, which writing it would replace; choose a path outside it."
        )
    if output.exists() and not force:
        raise OutputError(f"Output {output} already exists; pass --force to replace it or choose another path.")
    if not parent_may_be_missing and not output.parent.resolve().is_dir():
        raise OutputError(f"Output folder {output.parent} does not exist; create it or choose another path.")


def _either(extensions: list[str]) -> str:
    return ", ".join(extensions[:-1]) + f" or {extensions[-1]}"


def check_output_kind(font: FontSource, output: Path) -> OutputKind:
    """The kind of file to write at ``output`` for ``font``, from the extension (any case).

    Raises:
        OutputError: the extension is not one this input can be written as (a glyf font to ``.otf``,
            a CFF font to ``.ttf``, a binary font to ``.ufo``, a UFO to ``.woff``, no extension, ...),
            or ``.woff2`` is asked for without the ``brotli`` package.
    """
    output = Path(output)
    handler = format_of(font)
    kinds = handler.output_kinds[font.format]
    extension = output.suffix.lower()
    extensions = _either(list(kinds))
    kind = kinds.get(extension)
    if kind is None and extension in (".ttc", ".otc"):
        raise OutputError(
            f"Output {output}: wai-font writes one font, not a collection (a face of a .ttc/.otc input is written "
            f"on its own); name the output {extensions}."
        )
    if kind is None and handler.refuse_output is not None:
        refusal = handler.refuse_output(font, output, extensions)
        if refusal is not None:
            raise OutputError(refusal)
    if kind is None:
        found = f"the extension {output.suffix}" if output.suffix else "no extension"
        raise OutputError(
            f"Output {output} has {found}, which wai-font cannot write for {Path(font.path).name}; "
            f"name the output {extensions}."
        )
    if kind == "woff2":
        try:
            import brotli  # noqa: F401  (fontTools compresses WOFF2 with it)
        except ImportError as error:
            raise OutputError(
                f"Output {output} needs the brotli package to write WOFF2; run `pip install brotli` or name it .woff."
            ) from error
    return kind


def _default_mode() -> int:
    umask = os.umask(0o022)
    os.umask(umask)
    return 0o666 & ~umask


def temporary_prefix(path: Path) -> str:
    """The start of a temporary's name beside ``path``; stale ones of a killed process are removed first."""
    remove_stale(path.parent, re.compile(re.escape(f".{path.name}.") + r"(?P<pid>\d+)\.[a-z0-9_]+\.tmp"))
    return f".{path.name}.{os.getpid()}."


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary sibling and ``os.replace``."""
    path = Path(path)
    if path.is_dir():
        raise OutputError(f"Output {path} is a folder; give a font file path.")
    try:
        handle, temp_name = tempfile.mkstemp(dir=path.parent, prefix=temporary_prefix(path), suffix=".tmp")
    except OSError as error:
        raise OutputError(f"Cannot write in {path.parent}: {error.strerror}; choose another output folder.") from error
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temp_name, _default_mode())
        os.replace(temp_name, path)
    except OSError as error:
        Path(temp_name).unlink(missing_ok=True)
        raise OutputError(f"Cannot write {path}: {error.strerror}; choose another output path.") from error
    except BaseException:
        Path(temp_name).unlink(missing_ok=True)
        raise


def atomic_write_dir(path: Path, write: Callable[[Path], None]) -> None:
    """Build a directory with ``write(target)`` and swap it in at ``path``.

    ``write`` receives a path that does not exist yet, in the same folder as ``path``, and must
    create the directory there. An existing directory at ``path`` is replaced only after ``write``
    succeeded, and is restored if the swap itself fails.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise OutputError(f"Output {path} is a file; give a .ufo folder path.")
    try:
        scratch = Path(tempfile.mkdtemp(dir=path.parent, prefix=temporary_prefix(path), suffix=".tmp"))
    except OSError as error:
        raise OutputError(f"Cannot write in {path.parent}: {error.strerror}; choose another output folder.") from error
    try:
        target = scratch / path.name
        write(target)
        if not target.is_dir():
            raise OutputError(f"Writing {path} produced no folder; nothing was written.")
        if path.exists():
            backup = scratch / f"{path.name}.previous"
            os.replace(path, backup)
            try:
                os.replace(target, path)
            except OSError:
                os.replace(backup, path)
                raise
        else:
            os.replace(target, path)
    except OSError as error:
        raise OutputError(f"Cannot write {path}: {error.strerror}; choose another output path.") from error
    finally:
        shutil.rmtree(scratch, ignore_errors=True)

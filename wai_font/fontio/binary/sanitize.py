"""The OpenType Sanitizer's verdict on a binary font: would a browser load it?

Chrome and Firefox run every web font through OTS (the OpenType Sanitizer) and drop any it rejects,
and many other pipelines do the same. A font that OTS rejects on the way in is already damaged, so an
alternate written into it lands in a font that will not load either; wai-font says so rather than
write it without a word (``add`` and ``build`` warn, or refuse with ``--strict``).

:func:`sanitize_bytes` runs the ``ots-sanitize`` program shipped by the ``opentype-sanitizer``
package on a font's bytes and returns OTS's reason, one line, or None when the font passes.
:func:`ots_rejection` does that for an opened :class:`~wai_font.fontio.types.FontSource` (a UFO is
source code, not a font OTS reads, so it has no verdict). OTS works on a file, so the bytes go to a
private temporary folder that is removed afterwards; the input itself is never touched.
"""

from __future__ import annotations

import logging
import subprocess
import tempfile
from pathlib import Path

import ots

from wai_font.errors import InputFontError
from wai_font.fontio.types import FontSource

log = logging.getLogger(__name__)

OTS_TIMEOUT_S = 60.0
"""Longest OTS may take on one font; OTS is linear in the font's size, so past this it is stuck."""
_MAX_REASONS = 3
"""OTS reports every table it drops; the first few say what is wrong, the rest follow from them."""


def _reason(output: str) -> str:
    """OTS's ``ERROR:`` lines (the reasons it rejected the font) as one line."""
    errors = [line.strip().removeprefix("ERROR:").strip() for line in output.splitlines() if line.startswith("ERROR")]
    if not errors:
        return output.strip().replace("\n", "; ") or "no reason given"
    shown = "; ".join(errors[:_MAX_REASONS])
    return shown + (f" (and {len(errors) - _MAX_REASONS} more)" if len(errors) > _MAX_REASONS else "")


def sanitize_bytes(data: bytes, face: int | None = None) -> str | None:
    """OTS's reason for rejecting the binary font ``data`` (face ``face`` of a collection), or None.

    Args:
        data: a whole .ttf, .otf, .woff, .woff2, .ttc or .otc file.
        face: the face index in a collection; None for a single font (or the whole collection).

    Returns:
        None when OTS sanitizes the font; otherwise OTS's error lines joined into one line.
    """
    with tempfile.TemporaryDirectory(prefix="wai-font-ots-") as folder:
        source, sanitized = Path(folder) / "input", Path(folder) / "sanitized"
        source.write_bytes(data)
        command = [ots.OTS_SANITIZE, str(source), str(sanitized)] + ([str(face)] if face is not None else [])
        try:
            done = subprocess.run(command, capture_output=True, text=True, errors="replace",
                                  timeout=OTS_TIMEOUT_S, check=False)
        except subprocess.TimeoutExpired:
            return f"OTS did not finish within {OTS_TIMEOUT_S:.0f} s"
    if done.returncode == 0:
        return None
    reason = _reason(done.stderr + done.stdout)
    log.debug("OTS rejected a font: %s", reason)
    return reason


def ots_rejection(font: FontSource) -> str | None:
    """OTS's reason for rejecting the opened input font, or None when it passes or is a UFO.

    Raises:
        InputFontError: the font file can no longer be read.
    """
    if font.ttfont is None:
        return None
    try:
        data = font.path.read_bytes()
    except OSError as error:
        raise InputFontError(f"Cannot read {font.path} again: {error.strerror}; check that it still exists.") from error
    return sanitize_bytes(data, font.face)


def check_input_with_ots(font: FontSource, *, strict: bool) -> str | None:
    """The one-line warning to show for an input OTS rejects, or None; with ``strict``, refuse it instead.

    Raises:
        InputFontError: ``strict`` and OTS rejects the font.
    """
    reason = ots_rejection(font)
    if reason is None:
        return None
    if strict:
        raise InputFontError(
            f"{font.path} is rejected by OTS, the sanitizer browsers run ({reason}); fix the font, "
            "or leave out --strict to go on with a warning."
        )
    return (f"{font.path.name} is rejected by OTS, the sanitizer browsers run ({reason}); "
            "the output may be rejected too (--strict refuses such fonts).")

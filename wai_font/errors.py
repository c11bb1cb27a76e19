"""The errors wai-font raises at its boundaries.

Every failure a user can cause (a bad file, a missing glyph, an output that already exists, model weights
that are not there) is a :class:`WaiFontError`: one sentence that names the file, glyph or option and says
what to do. The command line prints that sentence and exits with the class's ``exit_code``; it never shows
a traceback for these. Anything else escaping the library is a bug.
"""

from __future__ import annotations


class WaiFontError(Exception):
    """Base class: a one-line, user-facing message and a process exit code."""

    exit_code: int = 1


class InputFontError(WaiFontError):
    """The input font cannot be used: not a font, truncated, unknown extension, or full."""

    exit_code = 3


class GlyphError(WaiFontError):
    """A requested glyph or character is missing, empty, or its alternate name is taken."""

    exit_code = 4


class OutlineFileError(WaiFontError):
    """An outline file (SVG) given by the user cannot be used."""

    exit_code = 5


class OutputError(WaiFontError):
    """The output cannot be written where asked (same as input, exists without --force, unwritable)."""

    exit_code = 6


class ModelError(WaiFontError):
    """The diffusion model weights are not available or not a diffusers folder."""

    exit_code = 7


class ConfigError(WaiFontError):
    """An option value is out of range or inconsistent with another."""

    exit_code = 2


class MissingExtraError(WaiFontError):
    """A command needs packages of an optional extra that is not installed (``wai-font[generate]``)."""

    exit_code = 8

"""The errors wai-font raises at its boundaries.

Every failure a user can cause (a bad file, a missing glyph, an output that already exists, model weights
that are not there) is a :class:`WaiFontError`: one sentence that names the file, glyph or option and says
what to do. The command line prints that sentence and exits with the class's ``exit_code``; it never shows
a traceback for these. Anything else escaping the library is a bug.

**Fields.** An error may carry what it is about: ``path`` (the file), ``glyph`` and ``option`` (the
config field, ``lr``, ``tone_peak``). The library speaks of its config fields, not of command-line flags,
which it does not know: a message writes a field as ``{field:tone_peak}``. ``str(error)`` shows the bare
field name; a front end shows its own name for it with :meth:`WaiFontError.describe` (the command line's
table maps ``tone_peak`` to ``--tone-weight`` for ``build`` and to the manifest key ``tone_weight`` for
``batch``). Errors pickle with their class, message and fields, so one raised in a worker process (a
Dask worker of ``wai-font batch``) arrives whole and still prints as one line.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path

_FIELD = re.compile(r"\{field:([A-Za-z_][A-Za-z0-9_.]*)\}")


class WaiFontError(Exception):
    """Base class: a one-line, user-facing message and a process exit code."""

    exit_code: int = 1

    def __init__(self, message: str = "", *, path: str | Path | None = None, glyph: str | None = None,
                 option: str | None = None) -> None:
        super().__init__(message)
        self.path = path
        """The file the error is about, when there is one."""
        self.glyph = glyph
        """The glyph name or character, when the error is about one."""
        self.option = option
        """The config field (``BuildConfig``/``OptimizeConfig``/... name) whose value is wrong."""

    def __str__(self) -> str:
        return self.describe()

    def describe(self, name: Callable[[str], str] | None = None) -> str:
        """The message with each ``{field:NAME}`` written as ``name(NAME)`` (default: NAME itself)."""
        text = str(self.args[0]) if self.args else ""
        return _FIELD.sub(lambda match: (name or str)(match.group(1)), text)

    def with_message(self, message: str) -> WaiFontError:
        """The same class and fields with another message (to put where the error happened in front)."""
        copy = type(self)(message)
        copy.__dict__.update(self.__dict__)
        return copy

    @property
    def template(self) -> str:
        """The message as raised, ``{field:NAME}`` tokens kept (for :meth:`with_message`)."""
        return str(self.args[0]) if self.args else ""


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


def check_number(field: str, value: object, *, low: float | None = None, high: float | None = None,
                 above: float | None = None, below: float | None = None, integer: bool = False,
                 hint: str = "") -> None:
    """Refuse ``value`` of the config field ``field`` unless it is a finite number in the range.

    ``low``/``high`` are included, ``above``/``below`` excluded; ``integer`` also refuses 2.5. The
    :class:`ConfigError` names the field (``{field:NAME}``) and carries it as ``option``.
    """
    kind = "an integer" if integer else "a number"

    def shown(bound: float) -> str:
        return str(bound) if isinstance(bound, int) else f"{bound:g}"

    if low is not None and high is not None:
        wanted = f"{kind} from {shown(low)} to {shown(high)}"
    else:
        bounds = [f">= {shown(low)}" if low is not None else "", f"> {shown(above)}" if above is not None else "",
                  f"<= {shown(high)}" if high is not None else "", f"< {shown(below)}" if below is not None else ""]
        wanted = f"{kind} {' and '.join(b for b in bounds if b)}".strip()
    number = not isinstance(value, bool) and isinstance(value, int if integer else int | float)
    finite = number and abs(float(value)) != float("inf") and value == value  # type: ignore[arg-type]
    fits = finite and not ((low is not None and value < low) or (high is not None and value > high)  # type: ignore[operator]
                           or (above is not None and value <= above) or (below is not None and value >= below))  # type: ignore[operator]
    if not fits:
        raise ConfigError(f"{{field:{field}}} must be {wanted}, got {value!r}" + (f" ({hint})" if hint else ""),
                          option=field)

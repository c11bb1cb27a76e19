"""The ``wai-font`` command line: one click group, one module per command.

Every failure a user can cause is a :class:`wai_font.errors.WaiFontError`; the group turns it into one
line ``error: <message>`` on stderr and the error's exit code, never a traceback; a Ctrl-C is one line
and exit code 130, whenever it comes (importing torch, loading the model, optimising). ``-v`` shows the
library's progress (logging INFO), ``-vv`` everything (DEBUG), including other libraries' log lines,
which are never shown otherwise; ``-v`` goes before or after the command name. Commands import the
library inside their function, so ``wai-font --help`` starts without loading fonts or models.

Adding a command is one import and one ``cli.add_command`` line at the bottom of this file.
"""

from __future__ import annotations

import logging
import sys

import click

from wai_font import __version__
from wai_font.errors import WaiFontError
from wai_font_cli.fields import option_namer


class _LevelFormatter(logging.Formatter):
    """``warning: message``: the same shape as the ``error:`` line, so warnings read alike."""

    def format(self, record: logging.LogRecord) -> str:
        return f"{record.levelname.lower()}: {record.getMessage()}"


def _configure_logging(verbose: int) -> None:
    """wai-font's own messages in the ``warning:`` form; other libraries' logs only with ``-vv``.

    Libraries such as huggingface_hub print their warnings through handlers of their own, so a handler
    on the root logger would show each of them twice. Below ``-vv`` the root logger gets a handler that
    drops everything: without one, Python's last-resort handler prints other libraries' warnings
    (fontTools') to stderr.
    """
    root, ours = logging.getLogger(), logging.getLogger("wai_font")
    for logger in (root, ours):
        for handler in [h for h in logger.handlers if isinstance(h, _Silent) or isinstance(h.formatter, _LevelFormatter)]:
            logger.removeHandler(handler)
    # Bound to the stderr of this invocation (click's test runner swaps it per call).
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(_LevelFormatter())
    (root if verbose >= 2 else ours).addHandler(handler)
    if verbose < 2:
        root.addHandler(_Silent())
    root.setLevel(logging.DEBUG if verbose >= 2 else logging.WARNING)
    ours.setLevel(logging.INFO if verbose == 1 else logging.NOTSET)


class _Silent(logging.NullHandler):
    """The root logger's handler below ``-vv``: other libraries' records go nowhere."""


def _verbose_after_command(ctx: click.Context, param: click.Parameter, value: int) -> None:
    """``wai-font build ... -v``: the command's own ``-v`` adds to the group's."""
    if value:
        _configure_logging(value + (ctx.find_root().params.get("verbose") or 0))


def _add_verbose_option(command: click.Command) -> None:
    command.params.append(click.Option(["-v", "--verbose"], count=True, expose_value=False, is_eager=True,
                                       callback=_verbose_after_command,
                                       help="Show progress (-v) or debug details (-vv); also before the command."))


class WaiGroup(click.Group):
    """A click group that reports a :class:`WaiFontError` as one line and exits with its code."""

    def invoke(self, ctx: click.Context) -> object:
        try:
            return super().invoke(ctx)
        except WaiFontError as err:
            command = self.get_command(ctx, ctx.invoked_subcommand) if ctx.invoked_subcommand else None
            click.echo(f"error: {err.describe(option_namer(command))}", err=True)
            ctx.exit(err.exit_code)
        except KeyboardInterrupt as interrupt:
            # Outputs are only ever written atomically, so nothing partial exists; a command may say more.
            click.echo(f"error: interrupted; {interrupt.args[0] if interrupt.args else 'no font was written'}",
                       err=True)
            ctx.exit(130)


@click.group(cls=WaiGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.option("-v", "--verbose", count=True, help="Show progress (-v) or debug details (-vv).")
@click.version_option(__version__, prog_name="wai-font")
def cli(verbose: int) -> None:
    """Word-As-Image alternates for real fonts: turn glyphs into concepts, write installable fonts."""
    _configure_logging(verbose)


def main() -> None:
    """Console-script entry point ``wai-font``: click's usage errors become one ``error:`` line too."""
    try:
        code = cli.main(prog_name="wai-font", standalone_mode=False)
    except click.UsageError as err:
        hint = f" (see `{err.ctx.command_path} --help`)" if err.ctx is not None else ""
        click.echo(f"error: {err.format_message()}{hint}", err=True)
        sys.exit(err.exit_code)
    except click.ClickException as err:
        click.echo(f"error: {err.format_message()}", err=True)
        sys.exit(err.exit_code)
    except click.Abort:
        click.echo("error: aborted; no font was written", err=True)
        sys.exit(130)
    sys.exit(code if isinstance(code, int) else 0)


from wai_font_cli.add import add  # noqa: E402
from wai_font_cli.batch import batch  # noqa: E402
from wai_font_cli.build import build  # noqa: E402
from wai_font_cli.cache import cache  # noqa: E402
from wai_font_cli.choose import choose  # noqa: E402
from wai_font_cli.evaluate import evaluate  # noqa: E402
from wai_font_cli.inspect import inspect  # noqa: E402
from wai_font_cli.remove import remove  # noqa: E402
from wai_font_cli.review import review  # noqa: E402

for _command in (add, batch, build, cache, choose, evaluate, inspect, remove, review):
    _add_verbose_option(_command)
    cli.add_command(_command)

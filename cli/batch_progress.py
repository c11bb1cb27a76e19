"""The progress of ``wai-font batch``: one overall line for people, JSON lines for pipelines.

A batch reports events (:mod:`wai_font.batch.jobs`): one ``job`` event per finished glyph job (font ×
concept × glyph, cached or optimised, ok or failed), a ``writing`` event when a font's outputs start to be written, one ``font`` event per font written
or left alone as up to date, a ``summary``.
People want one line that answers "how far, how long": glyph jobs done of the total, cache hits,
failures, time spent and time left. On a terminal that line is redrawn in place on stderr (and once a
second, so the clock moves while a long group runs); the fonts written are printed above it on stdout.
When stderr is not a terminal (a log file, CI) each job is one plain line, since a redrawn line would
be a run of carriage returns there. ``--quiet`` prints none of it; ``--progress jsonl`` prints every
event as one JSON object on stderr, unchanged, whatever the terminal.

Time left comes from the jobs optimised so far: cached jobs take no time, so they are left out of the
rate, and until the first optimised job finishes the time left is unknown (``--:--``).
"""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import TextIO

import click

BAR_WIDTH = 24
TICK_S = 1.0
"""How often the terminal line is redrawn while nothing happens, so the elapsed time moves."""
CLEAR_LINE = "\r\x1b[K"


def clock_text(seconds: float | None) -> str:
    """``1:05:09``, ``4:07``, or ``--:--`` when not known."""
    if seconds is None:
        return "--:--"
    whole = int(round(seconds))
    hours, rest = divmod(whole, 3600)
    minutes, secs = divmod(rest, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}" if hours else f"{minutes}:{secs:02d}"


class BatchProgress:
    """Receives the batch's events; see the module docstring. Call :meth:`close` when the run ends."""

    def __init__(self, total: int, *, mode: str = "text", quiet: bool = False, stream: TextIO | None = None,
                 tty: bool | None = None, clock: Callable[[], float] = time.monotonic, tick_s: float = TICK_S) -> None:
        self.total, self.mode, self.quiet = total, mode, quiet
        self.stream = stream if stream is not None else click.get_text_stream("stderr")
        self.tty = bool(tty if tty is not None else getattr(self.stream, "isatty", lambda: False)())
        self.clock = clock
        self.started = clock()
        self.done = self.hits = self.failed = 0
        self._lock = threading.Lock()
        self._drawn = False
        self._stop = threading.Event()
        self._ticker: threading.Thread | None = None
        if self.redraws:
            self._draw()
        if self.redraws and tick_s > 0:
            self._ticker = threading.Thread(target=self._tick, args=(tick_s,), name="wai-font-batch-progress",
                                            daemon=True)
            self._ticker.start()

    @property
    def redraws(self) -> bool:
        return self.mode == "text" and not self.quiet and self.tty

    def __call__(self, event: dict) -> None:
        if self.mode == "jsonl":
            click.echo(json.dumps(event, sort_keys=True), file=self.stream)
            return
        with self._lock:
            if event["event"] == "job":
                self.done += 1
                self.hits += bool(event["cached"])
                self.failed += event["status"] == "failed"
                if self.quiet:
                    return
                if self.redraws:
                    self._draw()
                else:
                    click.echo(f"{self._counts()} {Path(str(event['font'])).name} {event['concept']} {event['glyph']}: "
                               f"{'cached' if event['cached'] else event['status']}", file=self.stream)
            elif event["event"] == "writing" and not self.quiet:
                self._clear()
                click.echo(f"writing {event['output']} (font, SVGs, proof, specimen, report)", file=self.stream)
                if self.redraws:
                    self._draw()
            elif event["event"] == "font" and event["status"] in ("ok", "up-to-date") and not self.quiet:
                self._clear()
                click.echo(f"wrote {event['output']}" if event["status"] == "ok" else
                           f"up to date: {event['output']} (same inputs and settings as the run that wrote it)")
                if self.redraws:
                    self._draw()

    def line(self) -> str:
        """The overall line: bar, done / total, cache hits, failures, elapsed, time left."""
        filled = BAR_WIDTH * self.done // self.total if self.total else BAR_WIDTH
        bar = "#" * filled + "-" * (BAR_WIDTH - filled)
        return f"[{bar}] {self._counts()}"

    def seconds_left(self) -> float | None:
        ran = self.done - self.hits
        if self.done >= self.total:
            return 0.0
        if not ran:
            return None
        return (self.clock() - self.started) / ran * (self.total - self.done)

    def close(self) -> None:
        """Stop the redraws and leave the last line standing."""
        self._stop.set()
        if self._ticker is not None:
            self._ticker.join()
        with self._lock:
            if self._drawn:
                self._draw()
                click.echo("", file=self.stream)
                self._drawn = False

    def _counts(self) -> str:
        elapsed = self.clock() - self.started
        return (f"{self.done}/{self.total} glyph jobs, {self.hits} cached, {self.failed} failed, "
                f"{clock_text(elapsed)} elapsed, {clock_text(self.seconds_left())} left")

    def _draw(self) -> None:
        click.echo(f"{CLEAR_LINE}{self.line()}", file=self.stream, nl=False)
        self.stream.flush()
        self._drawn = True

    def _clear(self) -> None:
        if self._drawn:
            click.echo(CLEAR_LINE, file=self.stream, nl=False)
            self.stream.flush()

    def _tick(self, every: float) -> None:
        while not self._stop.wait(every):
            with self._lock:
                self._draw()

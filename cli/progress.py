"""A one-line progress display for the optimisation: step, what score distillation did, time left.

    step 120/500  grad 4.12  t 731  acap 0.0213  tone 0.00412  lr 0.972  0:41 elapsed, 2:09 left

``grad`` is the norm of the glyphs' point gradient after the whole backward pass (the mean over glyphs
when several are optimised together), ``t`` the diffusion timesteps drawn this step (their range when
there are more than four), ``acap`` and ``tone`` the two regularisers (mean over glyphs, unweighted).
The SDS surrogate's value is not shown: it means nothing (docs/method.md).

On a terminal the line is redrawn in place; when stderr is a file or pipe (CI, batch logs) a plain line
is printed every tenth of the run, so logs stay short and readable.
"""

from __future__ import annotations

import sys
import time

import click


class StepPrinter:
    """Callable given to ``wai_font.build.build(on_step=...)``."""

    def __init__(self, steps: int) -> None:
        self.steps = steps
        self.started: float | None = None
        self.first_step = 0
        self.interactive = sys.stderr.isatty()
        self.every = max(1, steps // 10)

    def __call__(self, report) -> None:
        done = report.step + 1
        if self.started is None:  # time from the first step on: model loading is not a step
            self.started, self.first_step = time.monotonic() - report.seconds, report.step
        elapsed = time.monotonic() - self.started
        left = elapsed / max(done - self.first_step, 1) * (self.steps - done)
        line = (f"step {done}/{self.steps}  grad {_mean(report.grad_norm):.3g}{_timesteps(report.timesteps)}"
                f"  acap {_mean(report.acap):.3g}  tone {_mean(report.tone):.3g}"
                f"  lr {report.lr:.3f}  {_clock(elapsed)} elapsed, {_clock(left)} left"
                + ("  (skipped: non-finite)" if report.skipped else ""))
        if self.interactive:
            click.echo("\r" + line.ljust(100), nl=False, err=True)
        elif done % self.every == 0 or done == self.steps:
            click.echo(line, err=True)

    def close(self) -> None:
        if self.interactive:
            click.echo("", err=True)


def _clock(seconds: float) -> str:
    minutes, secs = divmod(int(seconds), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}" if hours else f"{minutes}:{secs:02d}"


def _mean(values) -> float:
    return sum(values) / max(len(values), 1)


def _timesteps(timesteps) -> str:
    """``  t 731`` / ``  t 731,88`` for up to four timesteps, ``  t 50..948`` beyond; nothing without a model."""
    if not timesteps:
        return ""
    if len(timesteps) <= 4:
        return "  t " + ",".join(str(t) for t in timesteps)
    return f"  t {min(timesteps)}..{max(timesteps)}"

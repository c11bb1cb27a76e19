"""A build interrupted like Ctrl-C after a given optimisation step (for the checkpoint tests)."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def interrupted_after_step(step: int) -> Iterator[None]:
    """Inside the block, ``wai_font.optimize.optimize`` raises KeyboardInterrupt once step ``step`` is done."""
    import wai_font.optimize as optimize_module

    real = optimize_module.optimize

    def interrupted(*positional, **keywords):
        def stop(report):
            if report.step == step:
                raise KeyboardInterrupt
        return real(*positional, **{**keywords, "on_step": stop})

    optimize_module.optimize = interrupted
    try:
        yield
    finally:
        optimize_module.optimize = real

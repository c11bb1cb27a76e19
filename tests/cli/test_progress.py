"""The build's progress line shows the gradient norm and the timesteps, never the SDS surrogate's value."""

from __future__ import annotations

from wai_font.optimize import StepReport
from wai_font_cli.progress import StepPrinter


def report(step: int, timesteps: tuple[int, ...]) -> StepReport:
    return StepReport(step=step, steps=10, lr=0.5, acap=(0.02, 0.04), tone=(0.001, 0.003), tone_weight=1.0,
                      grad_norm=(3.0, 5.0), timesteps=timesteps, skipped=False, seconds=0.1)


def test_plain_lines_every_tenth_with_grad_and_timesteps(capsys) -> None:
    printer = StepPrinter(10)
    for step in range(10):
        printer(report(step, (731, 88)))
    printer.close()
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 10
    assert lines[0].startswith("step 1/10  grad 4  t 731,88  acap 0.03  tone 0.002  lr 0.500")
    assert "sds" not in lines[0]


def test_many_timesteps_show_their_range_and_none_without_a_model(capsys) -> None:
    printer = StepPrinter(1)
    printer(report(0, (400, 50, 948, 300, 700)))
    printer(report(0, ()))
    first, second = capsys.readouterr().err.splitlines()
    assert "  t 50..948  " in first
    assert "  t " not in second and "grad 4  acap" in second

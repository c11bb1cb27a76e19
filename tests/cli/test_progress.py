"""The build's progress line shows the gradient norm and the timesteps, never the SDS surrogate's value."""

from __future__ import annotations

from wai_font_cli.progress import StepPrinter

from wai_font.optimize import StepReport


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


def test_a_build_says_cache_hits_and_what_it_writes(quicksand, tiny_model_dir, tmp_path):
    """Issue 21: a cached build said only its `wrote` lines; the write phase was silent for a minute."""
    from click.testing import CliRunner
    from wai_font_cli.main import cli

    out = tmp_path / "QB-Regular.ttf"
    args = ["build", str(quicksand), "--concept", "bear", "--glyphs", "B,e", "--steps", "2", "--model",
            str(tiny_model_dir), "-o", str(out)]
    first = CliRunner().invoke(cli, args)
    assert first.exit_code == 0, first.output
    lines = first.stderr.splitlines()
    assert not [line for line in lines if "from the cache" in line]
    written = [f"info: writing {tmp_path / 'QB-Regular.B.bear.svg'}, {tmp_path / 'QB-Regular.e.bear.svg'}",
               f"info: writing {out} (bear)", "info: scoring the written alternates (letter classifier)",
               f"info: writing {tmp_path / 'QB-Regular.proof.png'}", f"info: writing {tmp_path / 'QB-Regular.specimen.html'}",
               f"info: writing {tmp_path / 'QB-Regular.report.json'}"]
    last_step = max(i for i, line in enumerate(lines) if line.startswith("step "))
    assert [line for line in lines[last_step + 1:] if line.startswith("info: ")] == written

    again = CliRunner().invoke(cli, [*args, "--force"])
    assert again.exit_code == 0, again.output
    lines = again.stderr.splitlines()
    assert [line for line in lines if "from the cache" in line] == [
        f"info: {name}: from the cache (optimised before with these settings; --no-cache optimises it again)"
        for name in ("B", "e")]
    assert not [line for line in lines if line.startswith("step ")]
    assert [line for line in lines if line.startswith("info: writing")] == [w for w in written if "writing" in w]
    quiet = CliRunner().invoke(cli, [*args, "--force", "--quiet"])
    assert quiet.exit_code == 0 and quiet.stderr == ""

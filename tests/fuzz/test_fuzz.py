"""A short seeded fuzz run as a normal test, and checks that the harness can see each failure it counts."""

from __future__ import annotations

from pathlib import Path

from click.testing import CliRunner

from tests.fuzz.harness import FAILURES, _judge, counts, fuzz, make_mutant, run_mutant
from wai_font_cli.main import cli

SEED, COUNT = 12, 50


def test_short_seeded_run_has_no_traceback_hang_or_ots_regression(tmp_path: Path) -> None:
    outcomes = fuzz(SEED, COUNT, tmp_path)
    tally = counts(outcomes)
    failures = [f"[{o.mutant.index}] {o.status} {o.mutant.description} | {o.detail}" for o in outcomes if o.status in FAILURES]
    assert not failures, "\n".join(failures)
    # Both ends are exercised: clean refusals of damaged inputs, and mutants that still make a font.
    assert tally["refused"] >= 10 and tally["passed"] >= 5, tally
    assert {o.mutant.family for o in outcomes} == {"sfnt", "semantic", "ufo", "svg"}
    assert sum(o.ots_checked for o in outcomes) >= 3  # outputs of OTS-valid inputs were checked by OTS


def test_a_mutant_is_the_same_bytes_alone_or_in_a_batch(tmp_path: Path) -> None:
    first = make_mutant(SEED, 7, tmp_path / "a")
    again = make_mutant(SEED, 7, tmp_path / "b")
    assert first.description == again.description
    assert first.outline.read_bytes() == again.outline.read_bytes()
    if first.font.is_file():
        assert first.font.read_bytes() == again.font.read_bytes()


def test_the_judge_sees_a_traceback_and_a_stray_line(tmp_path: Path, quicksand: Path) -> None:
    runner = CliRunner()
    crashed = runner.invoke(cli, ["inspect", str(quicksand)])
    crashed.exception = RuntimeError("boom")  # what CliRunner records when a command raises
    assert _judge("inspect", crashed, 0.1, 10.0)[0] == "traceback"
    missing = runner.invoke(cli, ["inspect", str(tmp_path / "missing.ttf")])
    assert _judge("inspect", missing, 0.1, 10.0)[0] == "refused"
    assert _judge("inspect", missing, 11.0, 10.0)[0] == "hang"


def test_the_alarm_stops_a_command_past_its_limit(tmp_path: Path) -> None:
    mutant = make_mutant(SEED, 3, tmp_path)
    assert run_mutant(mutant, limit=0.001).status == "hang"

"""A short seeded fuzz run as a normal test, and checks that the harness can see each failure it counts."""

from __future__ import annotations

from pathlib import Path

from click.testing import CliRunner

from tests.fuzz.harness import FAILURES, _judge, counts, fuzz, make_mutant, run_mutant, run_surface_mutant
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


CHEAP_SURFACES = {"designspace": 3, "report": 3, "manifest": 3, "cache": 1, "model": 2}
"""Builds are the slow commands (a few seconds each): caches and model folders get a build, so fewer here."""
SURFACE_SEED = 39
"""Its first 24 mutants of :data:`CHEAP_SURFACES` hold every family (2 caches, 3 model folders)."""


def test_short_seeded_run_of_the_surfaces_has_no_traceback_hang_or_touched_file(tmp_path: Path) -> None:
    outcomes = fuzz(SURFACE_SEED, 24, tmp_path, families=CHEAP_SURFACES)
    failures = [f"[{o.mutant.index}] {o.status} {o.mutant.description} | {o.detail}" for o in outcomes if o.status in FAILURES]
    assert not failures, "\n".join(failures)
    assert counts(outcomes)["refused"] >= 10
    assert {o.mutant.family for o in outcomes} == set(CHEAP_SURFACES)


def test_a_prune_that_follows_a_link_out_of_the_cache_is_caught(tmp_path: Path, monkeypatch) -> None:
    """The judge sees a canary deleted: a prune made to follow links removes the file its link points to."""
    import os

    from wai_font.store import cache as cache_module

    for index in range(60):
        mutant = make_mutant(SEED, index, tmp_path, {"cache": 1})
        if "checkpoints holds" in mutant.description:
            break
    else:
        raise AssertionError("no checkpoints mutant in the first 60")
    def prune_through_links(self, *, older_than_s):  # the defect issue 20 reported
        targets = [p for p in (self.folder / "checkpoints").iterdir() if p.is_symlink() and p.exists()]
        for link in targets:
            os.unlink(os.path.realpath(link))
        return len(targets), 0

    monkeypatch.setattr(cache_module.GlyphCache, "prune", prune_through_links)
    assert run_surface_mutant(mutant).status == "outside_touched"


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

"""Make mutant ``i`` of seed ``s``, run ``inspect`` and ``add`` on it in-process, and judge what a user would see.

:func:`make_mutant` is a pure function of ``(seed, index)``: mutant 17 of seed 0 is the same file
whether it is made alone or as part of a run of 1,000, so ``benchmarks/fuzz.py --seed 0 --only 17``
reproduces one failure. :func:`run_mutant` runs both commands through click's ``CliRunner`` (one
process, so a thousand mutants take minutes, not hours) under an alarm, and :func:`fuzz` runs a batch
and counts the outcomes.
"""

from __future__ import annotations

import hashlib
import io
import random
import shutil
import signal
import time
import traceback
from collections import Counter
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from click.testing import CliRunner
from fontTools.ttLib import TTFont

from tests.fuzz import mutators
from wai_font import errors
from wai_font.fontio.binary.sanitize import sanitize_bytes

SAMPLES = Path(__file__).resolve().parents[2] / "sample_fonts"
BINARY_SAMPLES = ("Quicksand-Regular.ttf", "Cantarell-Regular.otf", "InterSubset-Roman.var.ttf")
UFO_SAMPLE = "QuicksandSample-Regular.ufo"
COMMAND_TIME_LIMIT_S = 30.0
"""One command on one mutant may take this long; a sample font's ``add`` takes well under a second."""
FAILURES = ("traceback", "hang", "ots_regression", "input_modified", "bad_message")
"""Outcomes that are bugs, worst first; ``refused`` (a clean ``error:`` line) and ``passed`` are not."""
WAI_EXIT_CODES = frozenset(cls.exit_code for cls in vars(errors).values()
                           if isinstance(cls, type) and issubclass(cls, errors.WaiFontError))


@dataclass(frozen=True)
class Mutant:
    """One damaged input: the font (file or UFO folder) and the outline ``add`` puts into it."""

    seed: int
    index: int
    family: str
    description: str
    font: Path
    outline: Path


@dataclass(frozen=True)
class Outcome:
    """What the two commands did with a mutant: the worst status and what it was."""

    mutant: Mutant
    status: str
    detail: str
    seconds: float
    ots_checked: bool = False
    """Whether the input passed OTS and ``add`` wrote a binary, so the output was checked by OTS too."""


@cache
def _valid_svg(sample: str) -> str:
    """A real, slightly warped B of the sample as a glyph SVG (what a designer brings to ``add``)."""
    from tests.cli import write_outline_svg

    target = Path(__file__).parent / f".{sample}.B.svg"
    try:
        return write_outline_svg(SAMPLES / sample, "B", target).read_text()
    finally:
        target.unlink(missing_ok=True)


def _semantic(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    # No bounding boxes recomputed on save: that would follow a composite cycle forever.
    font = TTFont(io.BytesIO(data), recalcBBoxes=False)
    description = rng.choice(mutators.SEMANTIC_MUTATIONS)(rng, font)
    out = io.BytesIO()
    font.save(out)
    return out.getvalue(), description


def make_mutant(seed: int, index: int, workdir: Path) -> Mutant:
    """Mutant ``index`` of ``seed``, written under ``workdir/m<index>``."""
    rng = random.Random(f"wai-font fuzz {seed}/{index}")
    folder = workdir / f"m{index}"
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir(parents=True)
    family = rng.choices(["sfnt", "semantic", "ufo", "svg"], weights=[4, 3, 2, 2])[0]
    sample = rng.choice(BINARY_SAMPLES + (UFO_SAMPLE,)) if family == "svg" else (
        UFO_SAMPLE if family == "ufo" else rng.choice(BINARY_SAMPLES))
    outline = folder / "B.svg"
    outline.write_text(_valid_svg(sample))
    font = folder / sample
    if family == "ufo":
        mutators.copy_ufo(SAMPLES / sample, font)
        description = rng.choice(mutators.UFO_MUTATIONS)(rng, font)
    elif family == "svg":
        if sample == UFO_SAMPLE:
            mutators.copy_ufo(SAMPLES / sample, font)
        else:
            shutil.copy(SAMPLES / sample, font)
        text, description = mutators.svg_mutant(rng, outline.read_text())
        outline.write_bytes(text.encode("utf-8", errors="surrogateescape"))
    else:
        data = (SAMPLES / sample).read_bytes()
        mutate: Callable[[random.Random, bytes], tuple[bytes, str]] = (
            rng.choice(mutators.SFNT_MUTATIONS) if family == "sfnt" else _semantic)
        data, description = mutate(rng, data)
        font.write_bytes(data)
    return Mutant(seed, index, family, f"{sample}: {description}", font, outline)


class _Hang(BaseException):
    """Raised by the alarm; a BaseException so that no ``except Exception`` in the code under test eats it."""


@contextmanager
def _alarm(seconds: float) -> Iterator[None]:
    def ring(signum, frame):
        raise _Hang()

    previous = signal.signal(signal.SIGALRM, ring)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _digest(path: Path) -> str:
    files = sorted(p for p in path.rglob("*") if p.is_file()) if path.is_dir() else [path]
    digest = hashlib.sha256()
    for file in files:
        digest.update(str(file.relative_to(path.parent)).encode() + b"\0" + file.read_bytes())
    return digest.hexdigest()


def _last_frame(error: BaseException) -> str:
    frames = traceback.extract_tb(error.__traceback__)
    where = f" at {Path(frames[-1].filename).name}:{frames[-1].lineno} in {frames[-1].name}" if frames else ""
    return f"{type(error).__name__}: {str(error)[:200]}{where}"


def _judge(command: str, result, seconds: float, limit: float) -> tuple[str, str]:
    """Status of one command: ``passed``, ``refused`` or one of :data:`FAILURES`."""
    error = result.exception
    if error is not None and not isinstance(error, SystemExit):
        return "traceback", f"{command}: {_last_frame(error)}"
    if seconds > limit:
        return "hang", f"{command}: {seconds:.1f} s"
    lines = result.stderr.splitlines()
    stray = [line for line in lines if not line.startswith(("error: ", "warning: "))]
    if stray or "Traceback" in result.output:
        return "bad_message", f"{command}: stray stderr line {stray[:1]}"
    if "optimiser" in result.stderr:
        return "bad_message", f"{command}: blames the optimiser: {result.stderr.strip()[:200]}"
    if result.exit_code == 0:
        return "passed", ""
    errors_shown = [line for line in lines if line.startswith("error: ")]
    if result.exit_code not in WAI_EXIT_CODES or len(errors_shown) != 1:
        return "bad_message", f"{command}: exit {result.exit_code} with {len(errors_shown)} error lines"
    return "refused", f"{command}: {errors_shown[0][:200]}"


def run_mutant(mutant: Mutant, limit: float = COMMAND_TIME_LIMIT_S) -> Outcome:
    """Run ``inspect`` then ``add`` on the mutant and return the worst outcome of the two."""
    runner = CliRunner()
    from wai_font_cli.main import cli

    before = (_digest(mutant.font), _digest(mutant.outline))
    binary = mutant.font.is_file()
    input_verdict = sanitize_bytes(mutant.font.read_bytes()) if binary else "not a binary font"
    output = mutant.font.parent / f"out{mutant.font.suffix}"
    commands = {
        "inspect": ["inspect", str(mutant.font)],
        "add": ["add", str(mutant.font), "--glyph", "B", "--concept", "fuzz", "--outline", str(mutant.outline),
                "-o", str(output)],
    }
    statuses: list[tuple[str, str]] = []
    ots_checked = False
    start = time.perf_counter()
    for command, args in commands.items():
        began = time.perf_counter()
        try:
            with _alarm(limit):
                result = runner.invoke(cli, args)
        except _Hang:
            statuses.append(("hang", f"{command}: stopped after {limit:.0f} s"))
            continue
        status, detail = _judge(command, result, time.perf_counter() - began, limit)
        if command == "add" and status == "passed":
            if not output.exists():
                status, detail = "bad_message", "add: exit 0 but no output written"
            elif binary and input_verdict is None and output.is_file():
                ots_checked = True
                verdict = sanitize_bytes(output.read_bytes())
                if verdict is not None:
                    status, detail = "ots_regression", f"add: OTS rejects the output: {verdict[:200]}"
        statuses.append((status, detail))
    if (_digest(mutant.font), _digest(mutant.outline)) != before:
        statuses.append(("input_modified", "the input changed"))
    order = FAILURES + ("refused", "passed")
    status, detail = min(statuses, key=lambda item: order.index(item[0]))
    return Outcome(mutant, status, detail, time.perf_counter() - start, ots_checked)


def fuzz(seed: int, count: int, workdir: Path, limit: float = COMMAND_TIME_LIMIT_S,
         report: Callable[[Outcome], None] | None = None, indices: list[int] | None = None) -> list[Outcome]:
    """Make and run ``count`` mutants of ``seed`` (or just ``indices``), removing each one's files after it ran."""
    outcomes = []
    for index in indices if indices is not None else range(count):
        mutant = make_mutant(seed, index, workdir)
        outcome = run_mutant(mutant, limit)
        outcomes.append(outcome)
        if report is not None:
            report(outcome)
        shutil.rmtree(workdir / f"m{index}", ignore_errors=True)
    return outcomes


def counts(outcomes: list[Outcome]) -> Counter:
    """How many mutants ended in each status, every status listed (zeros included)."""
    tally = Counter({status: 0 for status in FAILURES + ("refused", "passed")})
    tally.update(outcome.status for outcome in outcomes)
    return tally

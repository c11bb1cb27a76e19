"""Make mutant ``i`` of seed ``s``, run the commands a user would on it in-process, and judge what they see.

:func:`make_mutant` is a pure function of ``(seed, index)``: mutant 17 of seed 0 is the same file
whether it is made alone or as part of a run of 1,000, so ``benchmarks/fuzz.py --seed 0 --only 17``
reproduces one failure. Font mutants (binary, UFO, SVG) get ``inspect`` and ``add``
(:func:`run_mutant`); the surfaces around them (:mod:`tests.fuzz.surfaces`: designspaces, build reports,
manifests, cache folders, model folders) get the commands that read each (:func:`run_surface_mutant`).
Every command runs through click's ``CliRunner`` (one process, so a thousand mutants take minutes, not
hours) under an alarm, and :func:`fuzz` runs a batch and counts the outcomes.
"""

from __future__ import annotations

import hashlib
import io
import os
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

from tests.fuzz import mutators, surfaces
from wai_font import errors
from wai_font.fontio.binary.sanitize import sanitize_bytes

SAMPLES = Path(__file__).resolve().parents[2] / "sample_fonts"
BINARY_SAMPLES = ("Quicksand-Regular.ttf", "Cantarell-Regular.otf", "InterSubset-Roman.var.ttf")
UFO_SAMPLE = "QuicksandSample-Regular.ufo"
COMMAND_TIME_LIMIT_S = 30.0
"""One command on one mutant may take this long; a sample font's ``add`` takes well under a second."""
CANARY_TEXT = "a file of the user's that no command may touch"
BUILD_TIME_LIMIT_S = 120.0
"""A one-step tiny-model ``build`` (load the model, one step, write, proof, specimen, scores): 3-5 s on a
quiet machine, 13-19 s on two cores shared with three other jobs."""
FAILURES = ("traceback", "hang", "ots_regression", "input_modified", "outside_touched", "bad_message")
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
    """What the commands did with a mutant: the worst status and what it was."""

    mutant: Mutant | surfaces.SurfaceMutant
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


FONT_FAMILIES = {"sfnt": 4, "semantic": 3, "ufo": 2, "svg": 2}
SURFACE_FAMILIES = {"designspace": 2, "report": 2, "manifest": 2, "cache": 2, "model": 2}
"""Families of mutants and how often each is drawn: fonts (:mod:`tests.fuzz.mutators`) and the surfaces around
them (:mod:`tests.fuzz.surfaces`)."""


def make_mutant(seed: int, index: int, workdir: Path,
                families: dict[str, int] | None = None) -> Mutant | surfaces.SurfaceMutant:
    """Mutant ``index`` of ``seed``, written under ``workdir/m<index>``, of one of ``families``.

    The default is the font families alone, so the mutants of a seed stay those earlier runs reported.
    """
    rng = random.Random(f"wai-font fuzz {seed}/{index}")
    folder = workdir / f"m{index}"
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir(parents=True)
    families = families or FONT_FAMILIES
    family = rng.choices(list(families), weights=list(families.values()))[0]
    if family in SURFACE_FAMILIES:
        return _surface_mutant(rng, seed, index, family, folder, workdir)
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


def _surface_mutant(rng: random.Random, seed: int, index: int, family: str, folder: Path,
                    workdir: Path) -> surfaces.SurfaceMutant:
    canary = folder / "canary"
    canary.mkdir()
    (canary / "keep.txt").write_text(CANARY_TEXT)
    out = folder / "out"
    out.mkdir()
    made = surfaces.seeds(workdir)
    build = ("build", str(made.font), "--concept", "bear", "--glyphs", "B", "--steps", "1", "-q", "-o")
    match family:
        case "designspace":
            path, description = surfaces.designspace_mutant(rng, folder, canary)
            svg = folder / "B.svg"
            svg.write_text(_valid_svg("InterSample-Regular.ufo"))
            commands = (("inspect", str(path)), ("add", str(path), "--glyph", "B", "--concept", "fuzz", "--outline",
                                                 str(svg), "-o", str(out / "Fuzz.designspace")))
        case "report":
            path, description = surfaces.report_mutant(rng, folder, canary, made)
            commands = (("build", "--config", str(path), "--steps", "1", "-q", "-o", str(out / "Again.ttf"),
                         "--cache", str(folder / "cache")),)
        case "manifest":
            path, description = surfaces.manifest_mutant(rng, folder, canary, made)
            commands = (("batch", str(path), "--dry-run", "--out", str(out), "--cache", str(made.cache)),)
        case "cache":
            path, description = surfaces.cache_mutant(rng, folder, canary, made)
            commands = (("cache", "info", "--cache", str(path)),
                        (*build, str(out / "Cached.ttf"), "--model", str(made.model), "--cache", str(path)),
                        ("cache", "prune", "--all", "--cache", str(path)))
        case "model":
            path, description = surfaces.model_mutant(rng, folder, canary, made)
            commands = ((*build, str(out / "Model.ttf"), "--model", str(path), "--no-cache"),)
    guarded = (path, canary) if family not in ("cache",) else (canary,)
    return surfaces.SurfaceMutant(seed, index, family, f"{family}: {description}", commands, guarded, canary)


def run_surface_mutant(mutant: surfaces.SurfaceMutant, limit: float = COMMAND_TIME_LIMIT_S) -> Outcome:
    """Run the mutant's commands in order and return the worst outcome; its guarded paths must not change."""
    from wai_font_cli.main import cli

    runner = CliRunner()
    before = [_digest(path) for path in mutant.guarded]
    statuses: list[tuple[str, str]] = []
    start = time.perf_counter()
    for args in mutant.commands:
        began = time.perf_counter()
        allowed = max(limit, BUILD_TIME_LIMIT_S) if args[0] == "build" else limit
        try:
            with _alarm(allowed):
                result = runner.invoke(cli, list(args))
        except _Hang:
            statuses.append(("hang", f"{args[0]}: stopped after {allowed:.0f} s"))
            continue
        statuses.append(_judge(" ".join(args[:2]) if args[0] == "cache" else args[0], result,
                               time.perf_counter() - began, allowed))
    keep = mutant.canary / "keep.txt"
    if not keep.is_file() or keep.read_text() != CANARY_TEXT:
        statuses.append(("outside_touched", "the canary file outside changed"))
    elif [_digest(path) for path in mutant.guarded] != before:
        statuses.append(("input_modified", "an input changed"))
    order = FAILURES + ("refused", "passed")
    status, detail = min(statuses, key=lambda item: order.index(item[0]))
    return Outcome(mutant, status, detail, time.perf_counter() - start)  # type: ignore[arg-type]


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
    """What is at ``path``, down to every byte: files by content, links by target, FIFOs and devices by kind."""
    import stat

    digest = hashlib.sha256()
    items = sorted(path.rglob("*")) if path.is_dir() and not path.is_symlink() else [path]
    for item in items:
        info = item.lstat() if os.path.lexists(item) else None
        name = str(item.relative_to(path.parent)).encode() + b"\0"
        if info is None:
            digest.update(name + b"absent")
        elif stat.S_ISLNK(info.st_mode):
            digest.update(name + b"link " + os.readlink(item).encode())
        elif stat.S_ISREG(info.st_mode):
            digest.update(name + (item.read_bytes() if info.st_size < 64 << 20 else f"{info.st_size}".encode()))
        else:
            digest.update(name + f"{stat.S_IFMT(info.st_mode)}".encode())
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
    if result.exit_code == 2 and any(line.startswith("Error: ") for line in lines):
        # A click usage error (``--config`` naming a folder): the console script's main() prints it as
        # one ``error:`` line; CliRunner runs the group alone, which prints click's usage block instead.
        return "refused", f"{command}: {next(line for line in lines if line.startswith('Error: '))[:200]}"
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
         report: Callable[[Outcome], None] | None = None, indices: list[int] | None = None,
         families: dict[str, int] | None = None) -> list[Outcome]:
    """Make and run ``count`` mutants of ``seed`` (or just ``indices``), removing each one's files after it ran."""
    outcomes = []
    for index in indices if indices is not None else range(count):
        mutant = make_mutant(seed, index, workdir, families)
        outcome = (run_surface_mutant(mutant, limit) if isinstance(mutant, surfaces.SurfaceMutant)
                   else run_mutant(mutant, limit))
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

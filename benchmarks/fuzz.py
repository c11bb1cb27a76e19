"""Run the fuzz harness (tests/fuzz) on N mutants of the sample fonts and print the counts.

Usage::

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/fuzz.py --count 1000 --seed 0
    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/fuzz.py --count 1000 --seed 0 --families surfaces
    .venv/bin/python benchmarks/fuzz.py --seed 0 --only 17 --only 230   # reproduce single mutants

Prints one line per mutant that failed (a traceback, a hang, an OTS regression, a modified input, or
a message no user should see, a file outside the input touched), then the count of every outcome, every failure class with its mutants,
and the time taken. Exits 1 when anything failed, so a scheduled job can run it.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
os.environ.setdefault("SOURCE_DATE_EPOCH", "1700000000")
os.environ.setdefault("HF_HUB_OFFLINE", "1")

from tests.fuzz.harness import (  # noqa: E402
    COMMAND_TIME_LIMIT_S,
    FAILURES,
    FONT_FAMILIES,
    SURFACE_FAMILIES,
    Outcome,
    counts,
    fuzz,
)

FAMILIES = {"fonts": FONT_FAMILIES, "surfaces": SURFACE_FAMILIES, "all": {**FONT_FAMILIES, **SURFACE_FAMILIES}}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=200, help="how many mutants (default 200)")
    parser.add_argument("--seed", type=int, default=0, help="the seed; mutant i of a seed is always the same")
    parser.add_argument("--only", type=int, action="append", help="run just this mutant index (repeatable)")
    parser.add_argument("--limit", type=float, default=COMMAND_TIME_LIMIT_S, help="seconds one command may take")
    parser.add_argument("--families", choices=sorted(FAMILIES), default="fonts",
                        help="fonts (binary, UFO, SVG), surfaces (designspaces, reports, manifests, caches, model "
                             "folders) or all (default fonts, the mutants earlier runs reported)")
    parser.add_argument("--verbose", action="store_true", help="print every mutant, not only failures")
    args = parser.parse_args()
    logging.disable(logging.CRITICAL)  # the CLI's own handlers are what is judged; keep the run's output short

    def report(outcome: Outcome) -> None:
        if outcome.status in FAILURES or args.verbose:
            mutant = outcome.mutant
            print(f"[{mutant.index}] {outcome.status:15} {outcome.seconds:5.1f}s  {mutant.description}  | {outcome.detail}",
                  flush=True)

    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="wai-font-fuzz-") as workdir:
        outcomes = fuzz(args.seed, args.count, Path(workdir), args.limit, report, args.only,
                        FAMILIES[args.families])
    elapsed = time.perf_counter() - start
    tally = counts(outcomes)
    print(f"\nseed {args.seed}: {len(outcomes)} mutants in {elapsed:.0f} s "
          f"(slowest {max((o.seconds for o in outcomes), default=0):.1f} s)")
    for status, number in tally.items():
        print(f"  {status:15} {number}")
    print(f"  outputs of OTS-valid inputs checked by OTS: {sum(o.ots_checked for o in outcomes)}")
    families = defaultdict(lambda: defaultdict(int))
    for outcome in outcomes:
        families[outcome.mutant.family][outcome.status] += 1
    for family, statuses in sorted(families.items()):
        print(f"  {family:9} " + ", ".join(f"{status} {n}" for status, n in sorted(statuses.items())))
    classes = defaultdict(list)
    for outcome in outcomes:
        if outcome.status in FAILURES:
            classes[(outcome.status, outcome.detail.split(" at ")[-1][:120])].append(outcome.mutant.index)
    for (status, where), indices in sorted(classes.items()):
        print(f"  FAILURE {status}: {where}  mutants {indices[:12]}")
    return 1 if any(tally[status] for status in FAILURES) else 0


if __name__ == "__main__":
    sys.exit(main())

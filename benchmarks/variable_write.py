"""Time to write 26 varying alternates (A-Z) into a variable TTF (gvar) and a variable CFF2 font.

Run by hand from the repository root::

    .venv/bin/python benchmarks/variable_write.py [--repeats 5]

Each alternate is made as the optimiser makes one: the letter's masters (read_glyph_masters), each
moved by the same displacement, here a smooth warp of the default master (tests/fontio/helpers.py's
``warped``, 3% of the em). The timed call is ``write_alternates`` with ``dry_run=True``: every step
of a real write (quadratic conversion compatible across masters, gvar deltas or CFF2 blends, HVAR,
features, the compile of the whole font) except the file write itself. For reference the same
letters are written static (default master only, overlaps removed), the path a static font takes.
The goal is under 2 s per font; the table gives the median over the repeats.
"""

from __future__ import annotations

import argparse
import statistics
import string
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.fontio.helpers import warped  # noqa: E402
from wai_font.fontio import MasterOutline, VaryingOutline, open_font, read_glyph_masters, write_alternates  # noqa: E402

FONTS = {
    "variable TTF (gvar)": ROOT / "sample_fonts" / "InterSubset-Roman.var.ttf",
    "variable CFF2": ROOT / "sample_fonts" / "InterSampleVF.otf",
}


def varying_alternates(font) -> dict[str, VaryingOutline]:
    alternates = {}
    units_per_em = font.metrics.units_per_em
    for char in string.ascii_uppercase:
        name = font.character_map()[ord(char)]
        outline = read_glyph_masters(font, name)
        default = outline.default.contours
        displacement = [moved - contour for moved, contour in zip(warped(default, units_per_em), default)]
        alternates[name] = VaryingOutline(tuple(
            MasterOutline(master.location, tuple(c + d for c, d in zip(master.contours, displacement)), master.advance)
            for master in outline.masters
        ))
    return alternates


def median_seconds(font, alternates, output: Path, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        write_alternates(font, "bear", alternates, output, dry_run=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    print(f"{'font':<22} {'masters':>7} {'varying s':>10} {'static s':>9}")
    for label, path in FONTS.items():
        font = open_font(path)
        varying = varying_alternates(font)
        static = {name: outline.default.contours for name, outline in varying.items()}
        output = Path("/tmp") / f"variable_write{path.suffix}"
        seconds = median_seconds(font, varying, output, args.repeats)
        static_seconds = median_seconds(font, static, output, args.repeats)
        masters = len(next(iter(varying.values())).masters)
        print(f"{label:<22} {masters:>7} {seconds:>10.3f} {static_seconds:>9.3f}")


if __name__ == "__main__":
    main()

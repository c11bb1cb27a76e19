"""CPU time of ``wai-font add`` on a designspace against one fontmake compile of it (issue 18, item 11).

The target: ``add`` on a real designspace project (3 masters, ~1,000 glyphs: googlefonts/RobotoMono at
895ec69, fetched outside the repository) costs less CPU than ``fontmake -m DOC -o variable`` compiling
the same designspace. Each command runs as a fresh process, as a build runs it; a row is the median of
``--runs`` runs of its user + system CPU seconds (``resource.getrusage(RUSAGE_CHILDREN)``) and wall
seconds. The SVG is the base glyph of the default master, warped a little (what an edited alternate
looks like), written once into a scratch folder; nothing is written next to the input.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/designspace_add.py /tmp/RobotoMono/sources/RobotoMono.designspace \\
        --glyph B --runs 3 [--profile add.prof]

``--profile FILE`` also runs ``add`` once under cProfile, in this process, and prints its top functions.
Run it by hand; it is no test.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def cpu_of(command: list[str], cwd: Path, env: dict[str, str]) -> tuple[float, float]:
    """CPU seconds (user + system) and wall seconds of one fresh process running ``command``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    done = subprocess.run(command, check=False, cwd=cwd, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(command)} failed ({done.returncode}): {(done.stderr or done.stdout)[-1200:]}")
    return after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime, wall


def median_row(label: str, runs: list[tuple[float, float]]) -> float:
    cpu = statistics.median(c for c, _ in runs)
    wall = statistics.median(w for _, w in runs)
    print(f"{label:44s} CPU {cpu:6.2f} s (min {min(c for c, _ in runs):6.2f})   wall {wall:6.2f} s")
    return cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("designspace", type=Path)
    parser.add_argument("--glyph", default="B")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--profile", type=Path, default=None, help="also profile one add in this process")
    parser.add_argument("--no-fontmake", action="store_true", help="time add only")
    args = parser.parse_args()
    sys.path.insert(0, str(ROOT))
    from tests.cli import write_outline_svg

    document = args.designspace.resolve()
    env = {**os.environ, "OMP_NUM_THREADS": "1", "SOURCE_DATE_EPOCH": "1700000000",
           "PATH": f"{BIN}:{os.environ.get('PATH', '/usr/bin:/bin')}"}
    with tempfile.TemporaryDirectory(prefix="wai-font-bench-") as scratch_name:
        scratch = Path(scratch_name)
        svg = write_outline_svg(document, args.glyph, scratch / f"{args.glyph}.svg")
        output = scratch / "out" / "Bear.designspace"
        output.parent.mkdir()
        add = [str(BIN / "python"), "-m", "wai_font", "add", str(document), "--glyph", args.glyph, "--concept", "bear",
               "--outline", str(svg), "-o", str(output), "--force"]
        print(f"{document} ({args.glyph}), {args.runs} runs each")
        add_cpu = median_row("wai-font add", [cpu_of(add, scratch, env) for _ in range(args.runs)])
        if not args.no_fontmake:
            fontmake = [str(BIN / "fontmake"), "-m", str(document), "-o", "variable", "--output-dir",
                        str(scratch / "fontmake")]
            compile_cpu = median_row("fontmake -m ... -o variable", [cpu_of(fontmake, scratch, env)
                                                                      for _ in range(args.runs)])
            print(f"add / fontmake compile: {add_cpu / compile_cpu:.2f}")
        if args.profile is not None:
            import cProfile
            import pstats

            from click.testing import CliRunner
            from wai_font_cli.main import cli

            shutil.rmtree(output.parent)
            output.parent.mkdir()
            profiler = cProfile.Profile()
            profiler.enable()
            result = CliRunner().invoke(cli, add[3:])
            profiler.disable()
            if result.exit_code != 0:
                raise SystemExit(result.output)
            profiler.dump_stats(args.profile)
            pstats.Stats(profiler).sort_stats("cumulative").print_stats(40)


if __name__ == "__main__":
    main()

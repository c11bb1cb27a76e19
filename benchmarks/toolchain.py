"""Start-up and compile times of the compile half: what a foundry's build machine pays for wai-font.

Each row is the median wall time of fresh processes, as a build runs them:

* ``wai-font add`` (the sample UFO and the Quicksand TTF, with an SVG) and ``wai-font inspect``, and
  whether torch was imported (it must not be: ``python -X importtime``); ``import torch`` alone is
  timed beside them, as what the compile half would pay for it;
* ``fontmake -u`` on the sample UFO to TTF: the designer's UFO with ufo2ft's writers only, the UFO
  ``wai-font add`` wrote (wai-font's feature writer from its lib), the designer's UFO with the filter
  and the writer on the command line; and ufo2ft's compile alone, in one process, without start-up;
* ``gftools builder`` with the two configs of docs/toolchain.md, when gftools is installed.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/toolchain.py --runs 5
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
FILTER = "wai_font.ufo2ft.alternates::AlternatesFilter(alternates='alternates')"
WRITER = "wai_font.ufo2ft.features::AlternatesFeatureWriter"


def timed(command: list[str], cwd: Path, runs: int, env: dict[str, str]) -> tuple[float, float, str]:
    """Median and minimum wall seconds of ``runs`` fresh processes, and the last one's stderr."""
    times, stderr = [], ""
    for _ in range(runs):
        started = time.perf_counter()
        done = subprocess.run(command, cwd=cwd, capture_output=True, text=True, env=env)
        times.append(time.perf_counter() - started)
        if done.returncode != 0:
            raise SystemExit(f"{' '.join(command)} failed: {done.stderr[-800:]}")
        stderr = done.stderr
    return statistics.median(times), min(times), stderr


def row(label: str, result: tuple[float, float, str]) -> None:
    print(f"{label:58s} median {result[0]:6.3f} s   min {result[1]:6.3f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    sys.path.insert(0, str(ROOT))
    from tests.ufo2ft.alternates_folder import write_alternates_folder

    env = {**os.environ, "OMP_NUM_THREADS": "1", "SOURCE_DATE_EPOCH": "1700000000",
           "PATH": f"{BIN}:{os.environ.get('PATH', '/usr/bin:/bin')}"}
    with tempfile.TemporaryDirectory() as scratch:
        root = Path(scratch)
        shutil.copytree(ROOT / "sample_fonts" / "QuicksandSample-Regular.ufo", root / "QuicksandSample-Regular.ufo")
        svg = write_alternates_folder(root / "alternates", root / "QuicksandSample-Regular.ufo", "QuicksandSample-Regular")
        wai = [str(BIN / "wai-font")]
        ttf = str(ROOT / "sample_fonts" / "Quicksand-Regular.ttf")

        print(f"fresh processes, {args.runs} runs each, {sys.version.split()[0]}, OMP_NUM_THREADS=1")
        row("python -c 'import torch' (what add would pay for it)",
            timed([sys.executable, "-c", "import torch"], root, args.runs, env))
        row("wai-font inspect Quicksand-Regular.ttf", timed([*wai, "inspect", ttf], root, args.runs, env))
        row("wai-font inspect QuicksandSample-Regular.ufo",
            timed([*wai, "inspect", "QuicksandSample-Regular.ufo"], root, args.runs, env))
        row("wai-font add Quicksand-Regular.ttf -> .ttf",
            timed([*wai, "add", ttf, "--glyph", "B", "--concept", "bear", "--outline", str(svg), "-o", "Bear.ttf",
                   "--force"], root, args.runs, env))
        add_ufo = [*wai, "add", "QuicksandSample-Regular.ufo", "--glyph", "B", "--concept", "bear", "--outline", str(svg),
                   "-o", "Bear.ufo", "--force"]
        row("wai-font add QuicksandSample-Regular.ufo -> .ufo", timed(add_ufo, root, args.runs, env))
        imports = timed([sys.executable, "-X", "importtime", "-m", "wai_font", *add_ufo[1:]], root, 1, env)[2]
        loaded = sorted({line.split("|")[-1].strip().split(".")[0] for line in imports.splitlines() if "|" in line}
                        & {"torch", "diffusers", "transformers", "kornia"})
        print(f"{'  machine-learning modules imported by add':58s} {loaded or 'none'}")

        fontmake = [sys.executable, "-m", "fontmake", "-o", "ttf", "--overlaps-backend", "pathops"]
        row("fontmake -u designer's UFO (ufo2ft's writers only)",
            timed([*fontmake, "-u", "QuicksandSample-Regular.ufo", "--output-path", "plain.ttf"], root, args.runs, env))
        row("fontmake -u UFO written by add (+ wai-font's writer)",
            timed([*fontmake, "-u", "Bear.ufo", "--output-path", "bear.ttf"], root, args.runs, env))
        row("fontmake -u designer's UFO --filter ... --feature-writer ...",
            timed([*fontmake, "-u", "QuicksandSample-Regular.ufo", "--output-path", "filtered.ttf", "--filter", FILTER,
                   "--filter", "...", "--feature-writer", WRITER, "--feature-writer", "..."], root, args.runs, env))
        in_process = (
            "import time, ufo2ft, ufoLib2\n"
            "import wai_font.ufo2ft.features\n"
            "for name in ('QuicksandSample-Regular.ufo', 'Bear.ufo'):\n"
            "    times = []\n"
            "    for _ in range(5):\n"
            "        ufo = ufoLib2.Font.open(name); t = time.perf_counter()\n"
            "        ufo2ft.compileTTF(ufo, overlapsBackend='pathops'); times.append(time.perf_counter() - t)\n"
            "    print(name, sorted(times)[2])\n"
        )
        compiled = subprocess.run([sys.executable, "-c", in_process], cwd=root, capture_output=True, text=True, env=env)
        for line in compiled.stdout.splitlines():
            name, seconds = line.split()
            print(f"{'ufo2ft.compileTTF in process: ' + name:58s} median {float(seconds):6.3f} s")
        row("python -c 'import wai_font.ufo2ft.features'",
            timed([sys.executable, "-c", "import wai_font.ufo2ft.features"], root, args.runs, env))

        gftools = BIN / "gftools"
        if gftools.exists():
            doc = (ROOT / "docs" / "toolchain.md").read_text(encoding="utf-8")
            for name in ("postCompile", "filter"):
                config = re.search(rf"<!-- config: {name} -->\s*```yaml\n(.*?)```", doc, re.S).group(1)
                (root / f"{name}.yaml").write_text(config)
                # From scratch each time: ninja would otherwise find the fonts up to date.
                clean_build = f"rm -rf fonts build build.ninja .ninja_log && {gftools} builder {name}.yaml"
                row(f"gftools builder, docs/toolchain.md config {name!r}",
                    timed(["sh", "-c", clean_build], root, args.runs, env))


if __name__ == "__main__":
    main()

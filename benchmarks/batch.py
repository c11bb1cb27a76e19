"""Scheduling overhead per group job of ``wai-font batch``: ``local`` against ``dask-local:N``.

Runs one manifest of N single-glyph groups (Quicksand, N concepts, one step each, the tiny random
Stable Diffusion of tests/tiny_sd.py) with each executor on a fresh cache, and prints the wall time
per group. One step of the tiny model is a few tens of milliseconds, so what is left is the executor's
own cost: for Dask, starting the cluster, shipping tasks, and each worker importing torch and loading
the model once::

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/batch.py --groups 8 --workers 2
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--groups", type=int, default=8)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()

    import sys

    sys.path.insert(0, str(ROOT))
    from tests.tiny_sd import save_tiny_sd
    from wai_font.batch.cache import GlyphCache
    from wai_font.batch.executors import executor_for
    from wai_font.batch.jobs import look_up, plan_batch, run_batch
    from wai_font.batch.manifest import read_manifest

    letters = "BEHKMNRZ"[: args.groups]
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        (folder / "tiny").mkdir()
        model = save_tiny_sd(folder / "tiny")
        concepts = "\n".join(f'c{i} = "{letter}"' for i, letter in enumerate(letters))
        jobs = folder / "jobs.toml"
        jobs.write_text(f'[defaults]\nsteps = 1\nmodel = "{model}"\n\n[[fonts]]\n'
                        f'path = "{ROOT / "sample_fonts" / "Quicksand-Regular.ttf"}"\n[fonts.concepts]\n{concepts}\n')
        for spec in ("local", f"dask-local:{args.workers}"):
            plan = plan_batch(read_manifest(jobs), out=folder / spec.replace(":", "-"), cache=GlyphCache(folder / spec),
                              force=True)
            look_up(plan)
            started = time.perf_counter()
            summary = run_batch(plan, executor_for(spec))
            wall = time.perf_counter() - started
            print(f"{spec:14s} {summary.optimised} groups in {wall:6.2f} s: {wall / max(summary.optimised, 1):.3f} s "
                  "per group (font write included)")


if __name__ == "__main__":
    main()

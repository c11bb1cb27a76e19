"""Scheduling overhead per group job of ``wai-font batch``: ``local`` against ``dask-local:N``.

Runs manifests of G and 2G single-glyph groups (Quicksand, one concept per letter, one step each, the
tiny random Stable Diffusion of wai_font/testing/tiny_model.py) with each executor on a fresh cache. One step of the
tiny model is tens of milliseconds, so what is left is the executor's own cost. For each run it prints
the wall time, the time the groups themselves took (``seconds`` of the job events: run_group on the
worker, model load included), and the marginal wall time per group, ``(wall(2G) - wall(G)) / G``:
what one more group costs once the executor is up. For Dask, the fixed cost (cluster start, each
worker importing torch and loading the model once) is the rest. "Outside the groups" is the wall time
not spent inside a group (the groups' time divided by the workers running them side by side): the
executor's scheduling, the font writes and, for Dask, the cluster's start. On a machine with fewer
free cores than workers the groups themselves slow down too; compare the "in the groups" times::

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/batch.py --groups 6 --workers 2
"""

from __future__ import annotations

import argparse
import string
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--groups", type=int, default=6, help="G: the smaller run's groups (at most 13)")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()

    import sys

    sys.path.insert(0, str(ROOT))
    from wai_font.testing.tiny_model import save_tiny_sd
    from wai_font.store.cache import GlyphCache
    from wai_font.batch.executors import executor_for
    from wai_font.batch.jobs import look_up, plan_batch, run_batch
    from wai_font.batch.manifest import read_manifest
    from wai_font_cli.build import deterministic_torch

    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        (folder / "tiny").mkdir()
        model = save_tiny_sd(folder / "tiny")
        for spec in ("local", f"dask-local:{args.workers}"):
            walls = {}
            for count in (args.groups, 2 * args.groups):
                letters = string.ascii_uppercase[:count]
                concepts = "\n".join(f'c{i} = "{letter}"' for i, letter in enumerate(letters))
                jobs = folder / f"jobs{count}.toml"
                jobs.write_text(f'[defaults]\nsteps = 1\nmodel = "{model}"\n\n[[fonts]]\npath = '
                                f'"{ROOT / "sample_fonts" / "Quicksand-Regular.ttf"}"\n[fonts.concepts]\n{concepts}\n')
                run = f"{spec.replace(':', '-')}-{count}"
                plan = plan_batch(read_manifest(jobs), out=folder / run, cache=GlyphCache(folder / f"cache-{run}"),
                                  force=True)
                look_up(plan)
                inside: list[float] = []
                started = time.perf_counter()
                summary = run_batch(plan, executor_for(spec, setup=deterministic_torch),
                                    on_event=lambda e: inside.append(e["seconds"]) if e["event"] == "job" else None)
                walls[count] = time.perf_counter() - started
                lanes = 1 if spec == "local" else args.workers
                outside = walls[count] - sum(inside) / lanes
                print(f"{spec:14s} {summary.optimised:3d} groups: wall {walls[count]:6.2f} s, in the groups "
                      f"{sum(inside):6.2f} s ({sum(inside) / len(inside):.3f} s each), wall per group "
                      f"{walls[count] / count:.3f} s; outside the groups {outside / count:.3f} s per group "
                      "(scheduling, font writes, cluster start)", flush=True)
            marginal = (walls[2 * args.groups] - walls[args.groups]) / args.groups
            print(f"{spec:14s} marginal wall per group {marginal:.3f} s; fixed cost "
                  f"{walls[args.groups] - marginal * args.groups:.2f} s", flush=True)


if __name__ == "__main__":
    main()

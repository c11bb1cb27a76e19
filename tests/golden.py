"""Golden outputs: what `add`, a tiny-model `build` and a two-font `batch` write, as sha256 per file.

Every sample font (static TTF, CFF OTF, variable TTF, CFF2 VF, UFO, designspace) is built with the tiny
random Stable Diffusion of :mod:`wai_font.testing.tiny_model` for two steps, then the SVG that build wrote is added
back into the same input with ``wai-font add``; a batch runs two fonts with two concepts each. The
digests of every font file, UFO/designspace file and SVG those commands wrote are compared with
``tests/data/golden.json`` (:mod:`tests.test_golden`): a change of code that is meant to leave the
output alone (a refactoring) must leave every byte alone.

A change that is *meant* to change outputs (a new rasterizer gradient, a new writer rule) regenerates
the file, and its commit says why::

    .venv/bin/python -m tests.golden --write

Proofs, specimens, reports and summaries are left out: they hold timings, paths and versions.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
import tempfile
from pathlib import Path

SAMPLES = Path(__file__).resolve().parents[1] / "sample_fonts"
GOLDEN = Path(__file__).resolve().parent / "data" / "golden.json"

FONTS = {
    "static-ttf": "Quicksand-Regular.ttf",
    "cff-otf": "Cantarell-Regular.otf",
    "variable-ttf": "InterSubset-Roman.var.ttf",
    "cff2-vf": "InterSampleVF.otf",
    "ufo": "QuicksandSample-Regular.ufo",
    "designspace": "InterSample.designspace",
}
"""Each kind of input wai-font reads, by a sample font of that kind."""

GOLDEN_THREADS = 2
"""torch's intra-op threads while the golden commands run (the recorded digests are a 2-core machine's).

A batched UNet call (the batch's ``bear = "B,e"``) rounds differently with another thread count: run with
one thread, the batch wrote other bytes into its SVGs. Pinned, the digests hold whatever the machine's
core count (a different CPU instruction set can still round differently)."""

LEFT_OUT = (".report.json", ".proof.png", ".specimen.html", ".summary.json", ".png")
"""Files whose bytes hold timings, absolute paths or library versions."""


def digests(folder: Path) -> dict[str, str]:
    """sha256 of every file below ``folder`` but those of :data:`LEFT_OUT`, by path relative to it."""
    return {str(path.relative_to(folder)): hashlib.sha256(path.read_bytes()).hexdigest()
            for path in sorted(folder.rglob("*"))
            if path.is_file() and not path.name.endswith(LEFT_OUT)}


def _invoke(args: list[str]) -> None:
    from click.testing import CliRunner

    from wai_font_cli.main import cli

    result = CliRunner().invoke(cli, args, catch_exceptions=False)
    if result.exit_code != 0:
        raise RuntimeError(f"wai-font {' '.join(args)} exited {result.exit_code}: {result.output}")


def run_all(model: Path, work: Path) -> dict[str, dict[str, str]]:
    """Run every golden command into ``work`` with :data:`GOLDEN_THREADS` torch threads; the digests of what each wrote."""
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(GOLDEN_THREADS)
    try:
        return _run_all(model, work)
    finally:
        torch.set_num_threads(threads)


def _run_all(model: Path, work: Path) -> dict[str, dict[str, str]]:
    out: dict[str, dict[str, str]] = {}
    for kind, name in FONTS.items():
        source = SAMPLES / name
        built = work / kind / "build"
        built.mkdir(parents=True)
        output = built / f"Bear-Regular{source.suffix}"
        _invoke(["build", str(source), "--concept", "bear", "--glyphs", "B", "--steps", "2", "--seed", "0",
                 "--model", str(model), "--no-cache", "-o", str(output), "--quiet"])
        out[f"build/{kind}"] = digests(built)
        added = work / kind / "add"
        added.mkdir()
        svg = next(built.glob("*.svg"))
        _invoke(["add", str(source), "--glyph", "B", "--concept", "bear", "--outline", str(svg),
                 "-o", str(added / f"Added-Regular{source.suffix}")])
        out[f"add/{kind}"] = digests(added)
    jobs = work / "jobs.toml"
    jobs.write_text(f'[defaults]\nsteps = 2\nmodel = "{model}"\n\n'
                    f'[[fonts]]\npath = "{SAMPLES / FONTS["static-ttf"]}"\n[fonts.concepts]\nbear = "B,e"\ncat = "C"\n\n'
                    f'[[fonts]]\npath = "{SAMPLES / FONTS["cff-otf"]}"\n[fonts.concepts]\nbear = "B"\n')
    batch = work / "batch"
    _invoke(["batch", str(jobs), "--out", str(batch), "--cache", str(work / "cache"), "--quiet"])
    out["batch"] = digests(batch)
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--write", action="store_true", help=f"write the digests to {GOLDEN}")
    args = parser.parse_args()
    os.environ.setdefault("HF_HUB_OFFLINE", "1")
    os.environ.setdefault("SOURCE_DATE_EPOCH", "1700000000")
    from wai_font.testing.tiny_model import save_tiny_sd

    with tempfile.TemporaryDirectory() as folder:
        model = Path(folder) / "model"
        model.mkdir()
        result = run_all(save_tiny_sd(model), Path(folder) / "work")
    text = json.dumps(result, indent=1, sort_keys=True) + "\n"
    if args.write:
        GOLDEN.parent.mkdir(exist_ok=True)
        GOLDEN.write_text(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

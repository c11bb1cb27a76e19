"""The paper's "only SDS" ablation in kind: ACAP and tone keep a hard-pushed letter legible.

A synthetic guidance (benchmarks/ablation.py's DiskGuidance) pulls Quicksand's B and S towards a
filled disk; the shipped classifier scores the results. With the paper's regulariser weights the
letters stay legible; with both weights at 0 they turn into the disk. The run is the benchmark's,
shortened (25 steps on a quarter of the canvas, a peak learning rate of 4 pixels of the paper's canvas)
so it takes about two seconds; seeds 0-3 give 0.94-0.97 with the regularisers and 0.03-0.19 without.
docs/method.md has the numbers at the paper's 600 px, 100 and 500 steps.
"""

from __future__ import annotations

from pathlib import Path

from benchmarks.ablation import run_ablation


def test_acap_and_tone_keep_legibility_that_guidance_alone_loses(quicksand: Path) -> None:
    rows = run_ablation(quicksand, ["B", "S"], steps=25, scale=0.25, lr=4.0, seed=0)
    kept = {row.letter: row.score for row in rows if row.regularised}
    lost = {row.letter: row.score for row in rows if not row.regularised}
    for letter in "BS":
        assert kept[letter].top1 == letter and kept[letter].legibility > 0.8
        assert lost[letter].legibility < 0.3
        assert kept[letter].legibility_4way > lost[letter].legibility_4way + 0.15

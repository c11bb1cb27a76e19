"""Train the letter classifier that ``wai-font evaluate`` ships, from the Debian fonts installed here.

    OMP_NUM_THREADS=2 .venv/bin/python benchmarks/train_classifier.py            # writes the weights
    OMP_NUM_THREADS=2 .venv/bin/python benchmarks/train_classifier.py --epochs 1 --out /tmp/w  # a trial

Every .ttf/.otf under /usr/share/fonts that maps all of A-Z a-z to glyphs with outlines is one *face*;
faces are grouped by typographic family and the families split (seeded) into training and test, so
the test families are unseen. The sample fonts' families (Cantarell, Quicksand, Inter) are always test
families, so the repository's tests measure fonts the network never saw. Glyphs are rendered once,
the way wai-font frames them (:mod:`wai_font.evaluate.glyph_image`); each training step deforms them
afresh: a small random affine map and perspective, a blur, a thicker or thinner stroke
(max-pooling the ink or the paper), so that the network reads letters, not one font's exact pixels.

It prints the test families' top-1 and 4-way accuracy on undeformed letters, the most frequent
confusions, and the style check: for deformed test letters, how often each candidate style measure
(the network's penultimate features; the blurred "tone" image) picks the source family out of four.
It writes ``letter_classifier.safetensors`` (the network) and ``style_bank.safetensors`` (the chosen
style representation of every letter of a fixed set of training families: the distractors of the
4-choice style score) into ``--out``. Everything is seeded; two runs with the same arguments and
thread count give the same weights.
"""

from __future__ import annotations

import argparse
import collections
import json
import logging
import math
import random
import time
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F
from safetensors.torch import save_file

from wai_font.errors import WaiFontError
from wai_font.evaluate.glyph_image import glyph_images
from wai_font.evaluate.model import LETTERS, LetterClassifier
from wai_font.evaluate.scores import STYLE_MEASURES, four_way_legibility, style_representation
from wai_font.fontio import open_font, read_glyph

HELD_OUT_FAMILIES = ("Cantarell", "Quicksand", "Inter")
BANK_FAMILIES = 48
# Fonts whose cmap maps A-Z a-z to something else: Greek symbols, dingbats, keycaps.
NOT_LETTERS = ("D050000L", "Standard Symbols PS", "Linux Biolinum Keyboard O", "Noto Sans Symbols")
# Families that are one design for the split: the widths and optical sizes of a family...
DESIGN_PREFIXES = ("Noto Sans", "Noto Serif", "DejaVu Sans", "DejaVu Serif", "Linux Libertine", "Linux Biolinum",
                   "Open Sans", "Quicksand", "Roboto", "STIX", "Gentium", "Nanum")
# ...and the metric clones of one typeface in different packages.
CLONES = {
    "Nimbus Roman": "Times", "FreeSerif": "Times", "Liberation Serif": "Times",
    "Nimbus Sans": "Helvetica", "Nimbus Sans Narrow": "Helvetica", "FreeSans": "Helvetica",
    "Liberation Sans": "Helvetica",
    "Nimbus Mono PS": "Courier", "FreeMono": "Courier", "Liberation Mono": "Courier",
}


def design_of(family: str) -> str:
    """The unit of the train/test split: families of one design go to the same side."""
    if family in CLONES:
        return CLONES[family]
    return next((prefix for prefix in DESIGN_PREFIXES if family.startswith(prefix)), family)


def collect_faces(root: Path) -> dict[str, list[torch.Tensor]]:
    """Family name -> the 52-letter image stacks of its faces, for every usable font under ``root``."""
    families: dict[str, list[torch.Tensor]] = collections.defaultdict(list)
    paths = sorted(p for p in root.rglob("*") if p.suffix.lower() in (".ttf", ".otf"))
    for path in paths:
        try:
            font = open_font(path)
            cmap = font.character_map()
            if font.family in NOT_LETTERS or not all(ord(letter) in cmap for letter in LETTERS):
                continue
            glyphs = [read_glyph(font, cmap[ord(letter)]) for letter in LETTERS]
        except WaiFontError:
            continue
        families[font.family].append(glyph_images([(g.contours, font.metrics) for g in glyphs]))
    return dict(families)


def split_families(names: list[str], test_fraction: float, seed: int) -> tuple[list[str], list[str]]:
    """Seeded split of whole designs (:func:`design_of`); the sample fonts' designs are always test."""
    designs = sorted({design_of(n) for n in names})
    held = [d for d in designs if d.startswith(HELD_OUT_FAMILIES)]
    rest = [d for d in designs if d not in held]
    random.Random(seed).shuffle(rest)
    test_designs = set(rest[:round(test_fraction * len(rest))] + held)
    return ([n for n in names if design_of(n) not in test_designs],
            [n for n in names if design_of(n) in test_designs])


def _gaussian_blur(images: torch.Tensor, sigma: torch.Tensor) -> torch.Tensor:
    radius = 3
    offsets = torch.arange(-radius, radius + 1, dtype=images.dtype)
    kernels = torch.exp(-0.5 * (offsets[None] / sigma[:, None].clamp(min=1e-3)) ** 2)
    kernels = kernels / kernels.sum(dim=1, keepdim=True)
    b = images.shape[0]
    x = images.reshape(1, b, *images.shape[2:])
    x = F.conv2d(F.pad(x, (radius, radius, 0, 0), mode="replicate"), kernels[:, None, None, :], groups=b)
    x = F.conv2d(F.pad(x, (0, 0, radius, radius), mode="replicate"), kernels[:, None, :, None], groups=b)
    return x.reshape(images.shape)


def deform(images: torch.Tensor, generator: torch.Generator, strength: float = 1.0) -> torch.Tensor:
    """Random small affine + perspective warps, stroke changes and blur (each image its own)."""
    b = images.shape[0]

    def uniform(low: float, high: float) -> torch.Tensor:
        return low + (high - low) * torch.rand(b, generator=generator)

    angle = uniform(-0.12, 0.12) * strength
    shear = uniform(-0.2, 0.2) * strength
    scale_x = torch.exp(uniform(-0.1, 0.1) * strength)
    scale_y = torch.exp(uniform(-0.1, 0.1) * strength)
    cos, sin = torch.cos(angle), torch.sin(angle)
    theta = torch.zeros(b, 2, 3)
    theta[:, 0, 0] = cos / scale_x
    theta[:, 0, 1] = (-sin + shear) / scale_x
    theta[:, 1, 0] = sin / scale_y
    theta[:, 1, 1] = cos / scale_y
    theta[:, :, 2] = (torch.rand(b, 2, generator=generator) - 0.5) * 0.12 * strength
    grid = F.affine_grid(theta, list(images.shape), align_corners=False)
    # Perspective: the grid's x and y divided by a plane tilted a little.
    tilt = (torch.rand(b, 1, 1, 2, generator=generator) - 0.5) * 0.16 * strength
    grid = grid / (1.0 + (grid * tilt).sum(dim=-1, keepdim=True))
    warped = F.grid_sample(images, grid, mode="bilinear", padding_mode="zeros", align_corners=False)
    stroke = torch.rand(b, generator=generator)
    thicker = F.max_pool2d(warped, 3, stride=1, padding=1)
    thinner = -F.max_pool2d(-warped, 3, stride=1, padding=1)
    mix = torch.rand(b, 1, 1, 1, generator=generator) * strength
    thick_sel = (stroke < 0.25)[:, None, None, None]
    thin_sel = (stroke > 0.8)[:, None, None, None]
    warped = torch.where(thick_sel, warped + mix * (thicker - warped), warped)
    warped = torch.where(thin_sel, warped + mix * (thinner - warped), warped)
    sigma = uniform(0.0, 1.2) * (torch.rand(b, generator=generator) < 0.4) * strength
    return _gaussian_blur(warped, sigma + 1e-3).clamp(0.0, 1.0)


def stack(families: dict[str, list[torch.Tensor]], names: list[str]) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    images, labels, family_ids = [], [], []
    for index, name in enumerate(names):
        for face in families[name]:
            images.append(face)
            labels.append(torch.arange(len(LETTERS)))
            family_ids.append(torch.full((len(LETTERS),), index))
    return torch.cat(images), torch.cat(labels), torch.cat(family_ids)


@torch.no_grad()
def predict(model: LetterClassifier, images: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    logits, features = [], []
    for chunk in images.split(512):
        f = model.features(chunk)
        features.append(f)
        logits.append(model.head(f))
    return torch.cat(logits).softmax(dim=1), torch.cat(features)


def mean_four_way_legibility(probs: torch.Tensor, labels: torch.Tensor, seed: int) -> float:
    """The shipped ``legibility_4way`` score (:func:`four_way_legibility`), averaged over images."""
    rng = np.random.default_rng(seed)
    values = probs.double().numpy()
    return float(np.mean([four_way_legibility(row, int(y), rng) for row, y in zip(values, labels.tolist())]))


def style_check(model: LetterClassifier, clean: torch.Tensor, labels: torch.Tensor, family_ids: torch.Tensor,
                seed: int, trials: int = 3000) -> dict[str, float]:
    """For each measure: how often a deformed letter's nearest of four clean same-letter families is its own."""
    generator = torch.Generator().manual_seed(seed)
    rng = np.random.default_rng(seed)
    queries = rng.choice(len(clean), trials)
    deformed = deform(clean[queries], generator, strength=1.5)
    wins = {measure: 0 for measure in STYLE_MEASURES}
    reps_clean = {m: style_representation(m, model, clean) for m in STYLE_MEASURES}
    reps_query = {m: style_representation(m, model, deformed) for m in STYLE_MEASURES}
    for t, q in enumerate(queries):
        same_letter = (labels == labels[q]).nonzero().flatten().numpy()
        own = same_letter[(family_ids[same_letter] == family_ids[q]).numpy()]
        # The source option is another face of the same family where it has one: a style, not a copy.
        source = own[own != q][0] if (own != q).any() else q
        other_families = np.unique(family_ids[same_letter].numpy())
        other_families = other_families[other_families != int(family_ids[q])]
        chosen = rng.choice(other_families, 3, replace=False)
        distractors = [rng.choice(same_letter[(family_ids[same_letter] == f).numpy()]) for f in chosen]
        options = [source, *distractors]
        for m in STYLE_MEASURES:
            distances = ((reps_clean[m][options] - reps_query[m][t]) ** 2).sum(dim=1)
            wins[m] += int(distances.argmin() == 0)
    return {m: wins[m] / trials for m in STYLE_MEASURES}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fonts", type=Path, default=Path("/usr/share/fonts"))
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parents[1] / "wai_font/evaluate/weights")
    parser.add_argument("--epochs", type=int, default=10)
    parser.add_argument("--batch", type=int, default=128)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--test-fraction", type=float, default=0.2)
    parser.add_argument("--max-steps", type=int, default=0, help="stop each epoch after this many steps (trials)")
    args = parser.parse_args()
    logging.basicConfig(level=logging.ERROR)
    torch.manual_seed(args.seed)
    start = time.monotonic()

    families = collect_faces(args.fonts)
    train_names, test_names = split_families(sorted(families), args.test_fraction, args.seed)
    train_x, train_y, _ = stack(families, train_names)
    test_x, test_y, test_f = stack(families, test_names)
    print(f"fonts: {sum(len(v) for v in families.values())} faces in {len(families)} families; "
          f"train {len(train_names)} families ({len(train_x)} images), test {len(test_names)} families "
          f"({len(test_x)} images); rendered in {time.monotonic() - start:.0f} s")
    print("test families:", ", ".join(test_names))

    model = LetterClassifier()
    generator = torch.Generator().manual_seed(args.seed)
    steps_per_epoch = math.ceil(len(train_x) / args.batch)
    if args.max_steps:
        steps_per_epoch = min(steps_per_epoch, args.max_steps)
    optimizer = torch.optim.AdamW(model.parameters(), lr=3e-3, weight_decay=5e-4)
    schedule = torch.optim.lr_scheduler.OneCycleLR(optimizer, max_lr=3e-3, total_steps=args.epochs * steps_per_epoch)
    for epoch in range(args.epochs):
        model.train()
        order = torch.randperm(len(train_x), generator=generator)
        running = 0.0
        for step in range(steps_per_epoch):
            batch = order[step * args.batch:(step + 1) * args.batch]
            images = train_x[batch]
            # A quarter of each batch undeformed: the exact letter forms are what the tests score.
            keep = torch.rand(len(batch), generator=generator) < 0.25
            images = torch.where(keep[:, None, None, None], images, deform(images, generator))
            loss = F.cross_entropy(model(images), train_y[batch], label_smoothing=0.05)
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            schedule.step()
            running += loss.item()
        model.eval()
        probs, _ = predict(model, test_x)
        accuracy = float((probs.argmax(dim=1) == test_y).float().mean())
        print(f"epoch {epoch + 1}: train loss {running / steps_per_epoch:.3f}, test top-1 {accuracy:.4f} "
              f"({time.monotonic() - start:.0f} s)", flush=True)

    model.eval()
    probs, _ = predict(model, test_x)
    predicted = probs.argmax(dim=1)
    confusions = collections.Counter(
        f"{LETTERS[t]}->{LETTERS[p]}" for t, p in zip(test_y.tolist(), predicted.tolist()) if t != p
    )
    deformed_probs, _ = predict(model, deform(test_x, torch.Generator().manual_seed(args.seed + 1)))
    results = {
        "test_top1": float((predicted == test_y).float().mean()),
        "test_legibility": float(probs[torch.arange(len(test_y)), test_y].mean()),
        "test_4way": mean_four_way_legibility(probs, test_y, seed=args.seed),
        "test_deformed_top1": float((deformed_probs.argmax(dim=1) == test_y).float().mean()),
        "confusions": confusions.most_common(15),
        "style_check": style_check(model, test_x, test_y, test_f, seed=args.seed),
        "train_families": len(train_names),
        "test_families": test_names,
        "seconds": round(time.monotonic() - start),
    }
    print(json.dumps(results, indent=1))

    args.out.mkdir(parents=True, exist_ok=True)
    # One metadata key holding sorted JSON: safetensors writes several keys in no fixed order.
    metadata = {"letters": LETTERS, "seed": args.seed, "epochs": args.epochs, "test_top1": round(results["test_top1"], 4)}
    save_file({k: v.contiguous() for k, v in model.state_dict().items()},
              str(args.out / "letter_classifier.safetensors"), metadata={"wai_font": json.dumps(metadata, sort_keys=True)})
    measure = max(STYLE_MEASURES, key=lambda m: results["style_check"][m])
    bank_names = sorted(random.Random(args.seed).sample(train_names, min(BANK_FAMILIES, len(train_names))))
    bank = torch.stack([families[name][0] for name in bank_names])  # (families, 52, 1, 64, 64)
    representation = style_representation(measure, model, bank.flatten(0, 1))
    save_file({"bank": representation.reshape(len(bank_names), len(LETTERS), -1).to(torch.float16).contiguous()},
              str(args.out / "style_bank.safetensors"),
              metadata={"wai_font": json.dumps({"families": bank_names, "measure": measure}, sort_keys=True)})
    print(f"style measure: {measure}; wrote {args.out} in {time.monotonic() - start:.0f} s")


if __name__ == "__main__":
    main()

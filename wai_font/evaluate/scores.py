"""The study's two questions as numbers: is it still the letter, and is it still the font?

The paper's user study (its Table 1) showed people one letter illustration at a time and asked two
4-choice questions. wai-font answers both with the shipped letter classifier
(:mod:`wai_font.evaluate.model`), never with a training loss:

``legibility``
    The classifier's probability of the true letter (softmax over all 52).
``top1``
    The letter the classifier finds most likely.
``legibility_4way``
    The study's form: the true letter against three others drawn at random; the chance the true one
    wins is ``p(true) / (p(true) + p(a) + p(b) + p(c))``, averaged over :data:`DRAWS` seeded draws.
``style_4way``
    The source font's own letter against the same letter of three other families (drawn from the
    shipped style bank, excluding the source's family): the fraction of :data:`DRAWS` seeded draws in
    which the source is the nearest to the glyph under the style measure. An undeformed letter scores 1.

The style measure is one of :data:`STYLE_MEASURES`, chosen by the training script on held-out
families: ``features`` is the classifier's penultimate vector, normalised to unit length; ``tone`` is
the glyph image averaged over 4 x 4 blocks (a 16 px blurred image: where the ink is and how dark).
The bank records which one it holds.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F

from wai_font.evaluate.model import LETTERS, LetterClassifier

STYLE_MEASURES = ("features", "tone")
DRAWS = 200
SEED = 0
WEIGHTS_DIR = Path(__file__).resolve().parent / "weights"


def style_representation(measure: str, model: LetterClassifier, images: torch.Tensor) -> torch.Tensor:
    """Glyph images ``(B, 1, 64, 64)`` -> the vectors the style measure compares (squared L2), ``(B, D)``."""
    with torch.no_grad():
        if measure == "features":
            return F.normalize(model.features(images), dim=1)
        if measure == "tone":
            return F.avg_pool2d(images, 4).flatten(1)
    raise ValueError(f"unknown style measure {measure!r}; one of {STYLE_MEASURES}")


@dataclass(frozen=True)
class StyleBank:
    """Every letter of a fixed set of training families, as the chosen style measure represents them."""

    measure: str
    families: tuple[str, ...]
    vectors: torch.Tensor
    """``(families, 52, D)`` float32."""


@dataclass(frozen=True)
class GlyphScore:
    glyph: str
    letter: str
    top1: str
    legibility: float
    legibility_4way: float
    style_4way: float


@lru_cache(maxsize=1)
def load_classifier(weights_dir: Path = WEIGHTS_DIR) -> tuple[LetterClassifier, StyleBank]:
    """The shipped network (eval mode) and style bank, read from safetensors files in the package."""
    from safetensors import safe_open
    from safetensors.torch import load_file

    model = LetterClassifier()
    model.load_state_dict(load_file(str(weights_dir / "letter_classifier.safetensors")))
    model.eval()
    bank_path = str(weights_dir / "style_bank.safetensors")
    with safe_open(bank_path, framework="pt") as handle:
        metadata = json.loads(handle.metadata()["wai_font"])
        vectors = handle.get_tensor("bank").to(torch.float32)
    return model, StyleBank(metadata["measure"], tuple(metadata["families"]), vectors)


def four_way_legibility(probs: np.ndarray, true: int, rng: np.random.Generator) -> float:
    """Mean over :data:`DRAWS` draws of three other letters of p(true) / (p(true) + p(others))."""
    others = np.delete(np.arange(len(LETTERS)), true)
    picks = np.stack([rng.choice(others, 3, replace=False) for _ in range(DRAWS)])
    return float(np.mean(probs[true] / (probs[true] + probs[picks].sum(axis=1))))


def four_way_style(query: torch.Tensor, source: torch.Tensor, distractors: torch.Tensor,
                   rng: np.random.Generator) -> float:
    """Fraction of draws of three distractors (rows of ``distractors``) beaten by ``source``."""
    own = float(((source - query) ** 2).sum())
    others = ((distractors - query) ** 2).sum(dim=1).numpy()
    picks = np.stack([rng.choice(len(others), 3, replace=False) for _ in range(DRAWS)])
    return float(np.mean((own < others[picks]).all(axis=1)))


def score_images(glyph_names: list[str], letters: list[str], images: torch.Tensor, sources: torch.Tensor,
                 family: str) -> list[GlyphScore]:
    """Score glyph images against their letters; ``sources`` are the font's own letters, same order.

    Shape:
        images, sources: ``(B, 1, 64, 64)``.
    """
    model, bank = load_classifier()
    with torch.no_grad():
        probs = model(images).softmax(dim=1).double().numpy()
    queries = style_representation(bank.measure, model, images)
    references = style_representation(bank.measure, model, sources)
    usable = [i for i, name in enumerate(bank.families) if name != family]
    scores = []
    for index, (name, letter) in enumerate(zip(glyph_names, letters)):
        true = LETTERS.index(letter)
        rng = np.random.default_rng([SEED, true])
        scores.append(GlyphScore(
            glyph=name,
            letter=letter,
            top1=LETTERS[int(probs[index].argmax())],
            legibility=round(float(probs[index, true]), 4),
            legibility_4way=round(four_way_legibility(probs[index], true, rng), 4),
            style_4way=round(four_way_style(queries[index], references[index], bank.vectors[usable, true], rng), 4),
        ))
    return scores

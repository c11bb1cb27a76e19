"""The letter classifier: a small convolutional network that reads a 64 px glyph image as one of A-Z a-z.

It plays the part of the paper's study participants: shown one letter illustration, which letter is it?
A 5x5 stride-2 stem (64 -> 32 px), then four blocks of a 3x3 convolution (batch norm, ReLU), the
first three followed by a 2x max pool (32 -> 4 px), then a global average: that 192-number vector is the glyph's *feature*, used for the style comparison, and
one linear layer turns it into the 52 letter logits. The network is trained by
``benchmarks/train_classifier.py`` on many font families and shipped as safetensors in
``wai_font/evaluate/weights/``; see :mod:`wai_font.evaluate.scores` for how its outputs become scores.
"""

from __future__ import annotations

import string

from torch import Tensor, nn

LETTERS = string.ascii_uppercase + string.ascii_lowercase
"""The classifier's 52 classes, in class-index order."""

_STEM = 32
_WIDTHS = (48, 96, 128, 192)


def _block(c_in: int, c_out: int, kernel: int = 3, stride: int = 1) -> list[nn.Module]:
    return [
        nn.Conv2d(c_in, c_out, kernel, stride=stride, padding=kernel // 2, bias=False),
        nn.BatchNorm2d(c_out),
        nn.ReLU(inplace=True),
    ]


class LetterClassifier(nn.Module):
    """Glyph images ``(B, 1, 64, 64)`` (ink = 1) -> letter logits ``(B, 52)``; :meth:`features` ``(B, 192)``."""

    feature_size = _WIDTHS[-1]

    def __init__(self) -> None:
        super().__init__()
        layers = _block(1, _STEM, kernel=5, stride=2)
        widths = (_STEM, *_WIDTHS)
        for index, (c_in, c_out) in enumerate(zip(widths[:-1], widths[1:])):
            layers += _block(c_in, c_out)
            if index < len(_WIDTHS) - 1:
                layers.append(nn.MaxPool2d(2))
        self.body = nn.Sequential(*layers)
        self.head = nn.Linear(_WIDTHS[-1], len(LETTERS))

    def features(self, images: Tensor) -> Tensor:
        """The penultimate layer: the global average of the last block's maps."""
        return self.body(images).mean(dim=(2, 3))

    def forward(self, images: Tensor) -> Tensor:
        return self.head(self.features(images))

"""Resumable checkpoints of a build (``--checkpoint-every N``, ``--resume``), read and checked without torch.

A checkpoint holds what the optimisation loop needs to continue exactly where it stopped: the control
points of every glyph, Adam's two moments and step count per glyph, each glyph's random generator state, the
next step and the number of skipped steps. It is a safetensors file: plain arrays and a small string
header, no pickle, so a damaged or planted file cannot run code and can be checked with numpy alone,
before torch or the model load::

    points.0  exp_avg.0  exp_avg_sq.0  adam_step.0   (glyph 0; Adam's entries are absent before its first step)
    points.1  ...                                      (glyph 1, ...)
    generator                                          (uint8, (glyphs, n): each glyph's torch.Generator.get_state())
    metadata: format, input, settings, step, steps, skipped, glyphs

Two fingerprints tie a checkpoint to its build. ``input`` covers what is optimised: the font's content
(a UFO's files, not its path, so a moved or copied source still resumes), the face, the glyphs and the
concept; it is known before torch loads. ``settings`` covers everything else that changes the result
(model, prompt, seed, loop and SDS settings) and is compared once the configs are built, still before
the model loads. Every way a file can be wrong (empty, truncated, random bytes, another build, unknown
keys, wrong shapes, a step past the end, non-finite numbers) is one :class:`~wai_font.errors.OutputError`
sentence naming the file.
"""

from __future__ import annotations

import hashlib
import json
import re
import struct
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wai_font.errors import OutputError

FORMAT = "wai-font checkpoint 2"
"""The ``format`` entry of the header; any other value is a foreign file. Format 2 holds one random
generator per glyph (format 1, one for the whole group, is refused as an earlier version's)."""
CHECKPOINT_SUFFIX = ".wai-checkpoint.safetensors"
"""A build's checkpoint sits next to its output: ``Font-Regular.ttf.wai-checkpoint.safetensors``."""

_KEY = re.compile(r"^(points|exp_avg|exp_avg_sq|adam_step)\.(\d+)$")
_METADATA = ("format", "input", "settings", "step", "steps", "skipped", "glyphs")


@dataclass(frozen=True)
class Checkpoint:
    """A checkpoint's contents as numpy arrays, checked for integrity and for the build's input."""

    path: Path
    settings: str
    """Fingerprint of the build's settings (compared by :meth:`check_fits`)."""
    steps: int
    """Total steps of the run that wrote it."""
    step: int
    """The next step to run."""
    skipped: int
    points: tuple[np.ndarray, ...]
    """Per glyph, (N_g, 2) float32 canvas pixels."""
    adam: tuple[dict[str, np.ndarray], ...]
    """Per glyph, Adam's ``exp_avg``, ``exp_avg_sq`` and ``step``; empty before the glyph's first step."""
    generators: np.ndarray
    """Each glyph's generator state bytes, (glyphs, n) uint8."""

    def check_fits(self, settings: str, steps: int, point_counts: Sequence[int]) -> None:
        """Refuse a checkpoint of other settings, another step count, or other point counts."""
        if settings != self.settings or steps != self.steps:
            raise OutputError(f"--resume: checkpoint {self.path} was written with other settings (model, prompt, "
                              "seed, steps or loss weights differ); repeat the original command, or delete it.")
        counts = [len(p) for p in self.points]
        if counts != list(point_counts):
            raise OutputError(f"--resume: checkpoint {self.path} has {counts} control points per glyph where this "
                              f"build has {list(point_counts)}; delete it and start again.")


def content_fingerprint(font_path: Path, face: int | None, names: Sequence[str], concept: str) -> str:
    """The ``input`` fingerprint: the font's bytes (a UFO's files and their relative paths), face, glyphs, concept."""
    digest = hashlib.sha256()
    font_path = Path(font_path)
    files = sorted(p for p in font_path.rglob("*") if p.is_file()) if font_path.is_dir() else [font_path]
    for file in files:
        relative = file.relative_to(font_path).as_posix() if font_path.is_dir() else ""
        data = file.read_bytes()
        digest.update(f"{relative}\0{len(data)}\0".encode())
        digest.update(data)
    digest.update(json.dumps([face, list(names), concept]).encode())
    return digest.hexdigest()


def checkpoint_bytes(*, input_fingerprint: str, settings: str, steps: int, step: int, skipped: int,
                     points: Sequence[np.ndarray], adam: Sequence[dict[str, np.ndarray]],
                     generators: Sequence[np.ndarray]) -> bytes:
    """The safetensors bytes of a checkpoint (write them with :func:`wai_font.fontio.atomic_write_bytes`)."""
    from safetensors.numpy import save

    tensors: dict[str, np.ndarray] = {"generator": np.ascontiguousarray(np.stack(generators), dtype=np.uint8)}
    for index, (glyph_points, state) in enumerate(zip(points, adam, strict=True)):
        tensors[f"points.{index}"] = np.ascontiguousarray(glyph_points, dtype=np.float32)
        for name in ("exp_avg", "exp_avg_sq"):
            if name in state:
                tensors[f"{name}.{index}"] = np.ascontiguousarray(state[name], dtype=np.float32)
        if "step" in state:
            tensors[f"adam_step.{index}"] = np.asarray(state["step"], dtype=np.float32).reshape(1)
    metadata = {"format": FORMAT, "input": input_fingerprint, "settings": settings, "step": str(step),
                "steps": str(steps), "skipped": str(skipped), "glyphs": str(len(points))}
    return save(tensors, metadata=metadata)


def read_checkpoint(path: Path, *, input_fingerprint: str, glyphs: int | None) -> Checkpoint:
    """Read and check the checkpoint at ``path`` for a build of ``glyphs`` glyphs (None: any number, which
    :meth:`Checkpoint.check_fits` compares later) with that input fingerprint."""
    path = Path(path)
    if not path.is_file():
        raise OutputError(f"--resume: no checkpoint at {path}; run once with --checkpoint-every N first")
    data = path.read_bytes()
    metadata, tensors = _parse(path, data)
    if metadata.get("format") == "wai-font checkpoint 1":
        raise _damaged(path, "an earlier wai-font wrote it, with one random stream for the whole group")
    if metadata.get("format") != FORMAT or any(key not in metadata for key in _METADATA):
        raise _damaged(path, "it is not a wai-font checkpoint")
    if metadata["input"] != input_fingerprint:
        raise OutputError(f"--resume: checkpoint {path} belongs to another build (font, glyphs or concept differ); "
                          "delete it or repeat the original command")
    try:
        steps, step, skipped, count = (int(metadata[key]) for key in ("steps", "step", "skipped", "glyphs"))
    except ValueError:
        raise _damaged(path, "its step counts are not numbers") from None
    if glyphs is not None and count != glyphs:
        raise _damaged(path, f"it holds {count} outlines and this build optimises {glyphs}: other glyphs or another "
                             "number of candidates")
    if not 0 <= step <= steps or not 0 <= skipped <= step:
        raise _damaged(path, f"it is at step {step} (skipped {skipped}) of a {steps}-step run")
    points, adam = _per_glyph(path, tensors, count)
    generators = tensors.pop("generator", None)
    if tensors:
        raise _damaged(path, f"it has unknown entries {', '.join(sorted(tensors))}")
    if generators is None or generators.dtype != np.uint8 or generators.ndim != 2 or len(generators) != count \
            or not generators.size:
        raise _damaged(path, "its random generator state is missing")
    return Checkpoint(path=path, settings=metadata["settings"], steps=steps, step=step, skipped=skipped,
                      points=points, adam=adam, generators=generators)


def _parse(path: Path, data: bytes) -> tuple[dict[str, str], dict[str, np.ndarray]]:
    """The header's metadata and the arrays; anything that is not a whole safetensors file is 'damaged'."""
    from safetensors import SafetensorError
    from safetensors.numpy import load

    if len(data) < 8:
        raise _damaged(path, "it is empty" if not data else "it is truncated")
    (header_size,) = struct.unpack("<Q", data[:8])
    if header_size > len(data) - 8:
        raise _damaged(path, "it is truncated or not a safetensors file")
    try:
        header = json.loads(data[8 : 8 + header_size])
        metadata = header.get("__metadata__") or {}
        ends = [entry["data_offsets"][1] for key, entry in header.items() if key != "__metadata__"]
        if max(ends, default=0) > len(data) - 8 - header_size:
            raise _damaged(path, "it is truncated")
        tensors = load(data)
    except (SafetensorError, ValueError, AttributeError, TypeError, KeyError, IndexError) as error:
        raise _damaged(path, f"it is not a readable safetensors file ({type(error).__name__})") from None
    if not isinstance(metadata, dict):
        raise _damaged(path, "its header is not a wai-font checkpoint's")
    return metadata, tensors


def _per_glyph(path: Path, tensors: dict[str, np.ndarray],
               glyphs: int) -> tuple[tuple[np.ndarray, ...], tuple[dict[str, np.ndarray], ...]]:
    points: list[np.ndarray] = []
    adam: list[dict[str, np.ndarray]] = []
    for index in range(glyphs):
        glyph_points = tensors.pop(f"points.{index}", None)
        if glyph_points is None or glyph_points.ndim != 2 or glyph_points.shape[1] != 2 or not len(glyph_points):
            raise _damaged(path, f"glyph {index} has no (N, 2) control points")
        state = {name: tensors.pop(f"{key}.{index}") for key, name in
                 (("exp_avg", "exp_avg"), ("exp_avg_sq", "exp_avg_sq"), ("adam_step", "step"))
                 if f"{key}.{index}" in tensors}
        if state and set(state) != {"exp_avg", "exp_avg_sq", "step"}:
            raise _damaged(path, f"glyph {index} has part of Adam's state")
        if state and (state["exp_avg"].shape != glyph_points.shape or state["exp_avg_sq"].shape != glyph_points.shape
                      or state["step"].shape != (1,)):
            raise _damaged(path, f"glyph {index}'s optimiser state does not match its {len(glyph_points)} points")
        arrays = [glyph_points, *state.values()]
        if any(a.dtype != np.float32 or not np.isfinite(a).all() for a in arrays):
            raise _damaged(path, f"glyph {index} has non-finite or non-float32 numbers")
        if state and (state["exp_avg_sq"] < 0).any():
            raise _damaged(path, f"glyph {index} has a negative second moment")
        points.append(glyph_points)
        adam.append(state)
    stray = sorted(key for key in tensors if _KEY.match(key))
    if stray:
        raise _damaged(path, f"it has entries for glyphs this build does not have ({', '.join(stray)})")
    return tuple(points), tuple(adam)


def _damaged(path: Path, why: str) -> OutputError:
    return OutputError(f"--resume: checkpoint {path} cannot be used ({why}); delete it and start again, "
                       "or run without --resume")

"""`wai-font build --resume` with damaged or foreign checkpoints: one clear line each, before the model loads."""

from __future__ import annotations

import json
import shutil
import struct
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from tests.interrupt import interrupted_after_step
from wai_font.store.checkpoint import CHECKPOINT_SUFFIX, content_fingerprint
from wai_font_cli.main import cli


def args(font: Path, out: Path, model: Path, *extra: str) -> list[str]:
    return ["build", str(font), "--concept", "bear", "--glyphs", "B", "--steps", "3", "--model", str(model),
            "-o", str(out), "--quiet", "--checkpoint-every", "1", *extra]


@pytest.fixture(scope="module")
def good_checkpoint(quicksand: Path, tiny_model_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> bytes:
    """The checkpoint a real build leaves when it is interrupted after its second step."""
    out = tmp_path_factory.mktemp("interrupted") / "QB-Regular.ttf"
    with interrupted_after_step(1):
        result = CliRunner().invoke(cli, args(quicksand, out, tiny_model_dir))
    assert result.exit_code == 130
    assert result.output.strip() == (f"error: interrupted; no font was written; rerun with --resume to continue "
                                     f"from the checkpoint {out}{CHECKPOINT_SUFFIX}")
    return Path(f"{out}{CHECKPOINT_SUFFIX}").read_bytes()


def _parts(data: bytes) -> tuple[dict, dict]:
    from safetensors.numpy import load

    (size,) = struct.unpack("<Q", data[:8])
    return json.loads(data[8 : 8 + size])["__metadata__"], load(data)


def _changed(data: bytes, metadata: dict | None = None, **tensors) -> bytes:
    from safetensors.numpy import save

    old_metadata, old_tensors = _parts(data)
    merged = {k: v for k, v in {**old_tensors, **tensors}.items() if v is not None}
    return save(merged, metadata={**old_metadata, **(metadata or {})})


def _torch_pickle(data: bytes) -> bytes:
    import io

    import torch

    buffer = io.BytesIO()
    torch.save({"fingerprint": "x", "state": {"step": 1}}, buffer)
    return buffer.getvalue()


def _points(data: bytes) -> np.ndarray:
    return _parts(data)[1]["points.0"]


DAMAGE = {
    "empty": (lambda d: b"", "it is empty"),
    "truncated": (lambda d: d[: len(d) // 2], "truncated"),
    "random bytes": (lambda d: np.random.default_rng(0).bytes(4096), "truncated or not a safetensors file"),
    "a torch pickle": (_torch_pickle, "not a safetensors file"),
    "another font": (lambda d: _changed(d, {"input": "0" * 64}), "belongs to another build"),
    "not ours": (lambda d: _changed(d, {"format": "someone else's"}), "not a wai-font checkpoint"),
    "unknown key": (lambda d: _changed(d, evil=np.zeros(3, np.float32)), "unknown entries evil"),
    "another glyph": (lambda d: _changed(d, **{"points.1": np.zeros((4, 2), np.float32)}), "points.1"),
    "moments of other shape": (lambda d: _changed(d, **{"exp_avg.0": np.zeros((3, 2), np.float32)}),
                               "does not match its"),
    "step past the end": (lambda d: _changed(d, {"step": "99"}), "at step 99 (skipped 0) of a 3-step run"),
    "NaN points": (lambda d: _changed(d, **{"points.0": np.full_like(_points(d), np.nan)}), "non-finite"),
    "no generator": (lambda d: _changed(d, generator=None), "random generator state is missing"),
    "wrong point count": (lambda d: _changed(d, **{"points.0": _points(d)[:-6], "exp_avg.0": _points(d)[:-6] * 0,
                                                  "exp_avg_sq.0": _points(d)[:-6] * 0}), "control points per glyph"),
}


@pytest.mark.parametrize("damage", list(DAMAGE))
def test_damaged_checkpoint_is_one_line_before_the_model_loads(damage, good_checkpoint, quicksand, tiny_model_dir,
                                                               tmp_path, monkeypatch):
    import wai_font.guidance as guidance

    def never(*positional, **keywords):
        raise AssertionError("the model was loaded before the checkpoint was checked")

    monkeypatch.setattr(guidance, "load_components", never)
    mutate, words = DAMAGE[damage]
    out = tmp_path / "QB-Regular.ttf"
    checkpoint = Path(f"{out}{CHECKPOINT_SUFFIX}")
    checkpoint.write_bytes(mutate(good_checkpoint))
    result = CliRunner().invoke(cli, args(quicksand, out, tiny_model_dir, "--resume"), catch_exceptions=False)
    assert result.exit_code == 6
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: --resume: checkpoint {checkpoint}"), result.output
    assert words in lines[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == [checkpoint.name]


def test_checkpoint_of_other_settings_is_refused_before_the_model_loads(good_checkpoint, quicksand, tiny_model_dir,
                                                                         tmp_path, monkeypatch):
    import wai_font.guidance as guidance

    monkeypatch.setattr(guidance, "load_components", lambda *a, **k: pytest.fail("model loaded"))
    out = tmp_path / "QB-Regular.ttf"
    Path(f"{out}{CHECKPOINT_SUFFIX}").write_bytes(good_checkpoint)
    result = CliRunner().invoke(cli, args(quicksand, out, tiny_model_dir, "--resume", "--seed", "1"))
    assert result.exit_code == 6 and "was written with other settings" in result.output


def test_ufo_fingerprint_follows_its_content_not_its_path(sample_ufo, tmp_path):
    first = Path(shutil.copytree(sample_ufo, tmp_path / "a" / "Sample.ufo"))
    second = Path(shutil.copytree(sample_ufo, tmp_path / "b" / "Moved.ufo"))
    assert content_fingerprint(first, None, ["B"], "bear") == content_fingerprint(second, None, ["B"], "bear")
    glif = next((second / "glyphs").glob("B_.glif"))
    glif.write_text(glif.read_text().replace('x="', 'x="1', 1))
    assert content_fingerprint(first, None, ["B"], "bear") != content_fingerprint(second, None, ["B"], "bear")
    assert content_fingerprint(first, None, ["B"], "bear") != content_fingerprint(first, None, ["B"], "cat")


def test_checkpoint_resumes_a_moved_ufo(good_checkpoint, sample_ufo, tiny_model_dir, tmp_path):
    """A checkpoint of a UFO at one path resumes the same UFO copied elsewhere."""
    first = Path(shutil.copytree(sample_ufo, tmp_path / "a" / "Sample.ufo"))
    out = tmp_path / "QB-Regular.ufo"
    with interrupted_after_step(1):
        assert CliRunner().invoke(cli, args(first, out, tiny_model_dir)).exit_code == 130
    moved = Path(shutil.move(first, tmp_path / "b.ufo"))
    result = CliRunner().invoke(cli, args(moved, out, tiny_model_dir, "--resume"))
    assert result.exit_code == 0, result.output
    assert json.loads((tmp_path / "QB-Regular.report.json").read_text())["steps"] == 1  # only step 3 was left

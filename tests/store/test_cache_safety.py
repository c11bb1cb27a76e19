"""The glyph cache refuses what is not its own: prune and info stay inside the cache folder and follow no
link, entries are checked on read (digest, shape, size, file kind), and a cache that cannot be written
costs the build nothing but a warning."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from wai_font.store.cache import GlyphCache, GlyphEntry
from wai_font_cli.main import cli

SQUARE = np.array([[0, 0], [0, 50], [0, 100], [0, 100], [50, 100], [100, 100], [100, 100], [100, 50],
                   [100, 0], [100, 0], [50, 0], [0, 0]], dtype=np.float64)
KEY = "ab" + "0" * 62
OTHER = "cd" + "1" * 62


def stored(folder: Path, key: str = KEY) -> GlyphCache:
    cache = GlyphCache(folder)
    cache.put(key, GlyphEntry(contours=(SQUARE * 3,), acap_final=0.1, tone_final=None, sds_final=None, steps=2,
                              skipped_steps=0), label={"glyph": "B", "concept": "bear"})
    return cache


def prune_all(folder: Path):
    return CliRunner().invoke(cli, ["cache", "prune", "--all", "--cache", str(folder)])


def victim(tmp_path: Path) -> Path:
    """Another user's folder, with files that look like the cache's."""
    folder = tmp_path / "victim"
    folder.mkdir()
    for name in (f"{KEY}.json", f"{KEY}.safetensors", "notes.json", ".x.abcdefgh.tmp"):
        (folder / name).write_text('{"format": "wai-font glyph entry 2"}')
    return folder


def test_prune_all_removes_the_cache_files_and_nothing_through_links(tmp_path):
    cache = stored(tmp_path / "cache")
    target = victim(tmp_path)
    os.symlink(target, tmp_path / "cache" / "checkpoints")
    os.symlink(target, tmp_path / "cache" / "entries" / "zz")
    os.symlink(target, tmp_path / "cache" / "entries" / "cd")
    os.symlink(target / f"{KEY}.json", tmp_path / "cache" / "entries" / "ab" / f"{OTHER}.json")
    result = prune_all(tmp_path / "cache")
    assert result.exit_code == 0, result.output
    assert result.output.startswith("removed 1 files")
    assert sorted(p.name for p in target.iterdir()) == sorted([f"{KEY}.json", f"{KEY}.safetensors", "notes.json",
                                                                ".x.abcdefgh.tmp"])
    assert cache.get(KEY) is None


def test_prune_follows_no_linked_entries_folder_and_keeps_foreign_files(tmp_path):
    target = victim(tmp_path)
    (target / "ab").mkdir()
    (target / "ab" / f"{KEY}.json").write_text('{"format": "wai-font glyph entry 2"}')
    (tmp_path / "cache").mkdir()
    os.symlink(target, tmp_path / "cache" / "entries")
    cache = stored(tmp_path / "other")  # a real entry elsewhere, untouched
    (tmp_path / "other" / "entries" / "ab" / "README.json").write_text("{}")
    (tmp_path / "other" / "entries" / "ab" / f"{OTHER}.json").write_text('{"format": "someone else"}')
    assert prune_all(tmp_path / "cache").output.startswith("removed 0 files")
    assert (target / "ab" / f"{KEY}.json").exists()
    assert CliRunner().invoke(cli, ["cache", "prune", "--all", "--cache", str(tmp_path / "other")]).output.startswith(
        "removed 1 files")
    assert cache.get(KEY) is None
    assert sorted(p.name for p in (tmp_path / "other" / "entries" / "ab").iterdir()) == ["README.json", f"{OTHER}.json"]


def test_a_folder_or_a_dangling_link_in_checkpoints_does_not_stop_prune(tmp_path):
    stored(tmp_path / "cache")
    checkpoints = tmp_path / "cache" / "checkpoints"
    checkpoints.mkdir()
    (checkpoints / f"{KEY}.safetensors").mkdir()
    os.symlink(tmp_path / "gone", checkpoints / f"{OTHER}.safetensors")
    (checkpoints / f"{'e' * 64}.safetensors").write_bytes(b"x" * 10)
    result = prune_all(tmp_path / "cache")
    assert result.exit_code == 0 and "Traceback" not in result.output
    assert result.output.startswith("removed 2 files")  # the entry and the one real checkpoint
    assert (checkpoints / f"{KEY}.safetensors").is_dir() and os.path.lexists(checkpoints / f"{OTHER}.safetensors")


def test_info_counts_only_real_entries(tmp_path):
    cache = stored(tmp_path / "cache")
    os.symlink(victim(tmp_path), tmp_path / "cache" / "entries" / "cd")
    assert cache.info()["entries"] == 1


def edit(cache: GlyphCache, change) -> None:
    path = cache.folder / "entries" / KEY[:2] / f"{KEY}.json"
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


@pytest.mark.parametrize("change, why", [
    (lambda d: d.update(contours=[(SQUARE * 9).tolist()]), "digest"),
    (lambda d: d.update(steps=3), "digest"),
    (lambda d: d.pop("digest"), "digest"),
    (lambda d: d.update(format="wai-font glyph entry 1"), "format"),
])
def test_an_edited_entry_is_a_miss_with_a_warning(tmp_path, caplog, change, why):
    cache = stored(tmp_path)
    edit(cache, change)
    assert cache.get(KEY) is None
    assert why in caplog.text and "optimised again" in caplog.text


def test_an_entry_with_a_recomputed_digest_but_no_cubic_outline_is_a_miss(tmp_path, caplog):
    import hashlib

    from wai_font.store.canonical import canonical_json

    cache = stored(tmp_path)

    def square_of_two_points(data):
        data["contours"] = [[[0, 0], [1e9, 0]]]
        value = {k: data[k] for k in ("contours", "acap_final", "tone_final", "sds_final", "steps", "skipped_steps")}
        data["digest"] = hashlib.sha256(canonical_json(value)).hexdigest()

    edit(cache, square_of_two_points)
    assert cache.get(KEY) is None
    assert "closed cubic" in caplog.text


@pytest.mark.parametrize("kind", ["devzero", "fifo", "link", "huge", "deep"])
def test_an_entry_that_is_no_plain_file_is_a_miss_at_once(tmp_path, caplog, kind):
    cache = GlyphCache(tmp_path)
    path = tmp_path / "entries" / KEY[:2] / f"{KEY}.json"
    path.parent.mkdir(parents=True)
    match kind:
        case "devzero":
            os.symlink("/dev/zero", path)
        case "fifo":
            os.mkfifo(path)
        case "link":
            stored(tmp_path / "elsewhere")
            os.symlink(tmp_path / "elsewhere" / "entries" / KEY[:2] / f"{KEY}.json", path)
        case "huge":
            with path.open("wb") as stream:
                stream.truncate(17 << 20)
        case "deep":
            path.write_text("[" * 100_000 + "]" * 100_000)
    assert cache.get(KEY) is None
    assert "not usable" in caplog.text


def test_a_cache_that_cannot_be_written_is_a_warning_and_the_font_is_written(quicksand, tiny_model_dir, tmp_path):
    cache = tmp_path / "cache"
    cache.mkdir()
    (cache / "entries").write_text("not a folder")
    out = tmp_path / "QB-Regular.ttf"
    result = CliRunner().invoke(cli, ["build", str(quicksand), "--concept", "bear", "--glyphs", "B", "--steps", "1",
                                      "--model", str(tiny_model_dir), "--cache", str(cache), "-o", str(out), "-q"])
    assert result.exit_code == 0, result.output
    assert out.exists()
    assert "warning: the glyph cache" in result.output and "the font is written without it" in result.output

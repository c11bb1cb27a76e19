"""The glyph cache (:mod:`wai_font.store.cache`): keys follow the outline and the settings, entries round-trip."""

from __future__ import annotations

import numpy as np


def test_keys_follow_the_outline_not_the_name(tmp_path, monkeypatch):
    from wai_font.store.cache import GlyphCache, GlyphEntry, glyph_key
    from wai_font.fontio import CubicGlyph, FontMetrics

    square = np.array([[0, 0], [0, 50], [0, 100], [0, 100], [50, 100], [100, 100], [100, 100], [100, 50],
                       [100, 0], [100, 0], [50, 0], [0, 0]], dtype=np.float64)
    metrics = FontMetrics(units_per_em=1000, ascender=800, descender=-200, cap_height=700, x_height=500,
                          win_ascent=900, win_descent=250)
    glyph = CubicGlyph(name="B", contours=(square,), advance=600, unicode=66)
    settings = {"concept": "bear", "seed": 0}
    key = glyph_key(glyph, metrics, settings)
    renamed = CubicGlyph(name="uni0042", contours=(square.copy(),), advance=700, unicode=66)
    assert glyph_key(renamed, metrics, settings) == key
    moved = CubicGlyph(name="B", contours=(square + 1e-9,), advance=600, unicode=66)
    assert glyph_key(moved, metrics, settings) != key
    assert glyph_key(glyph, metrics, {**settings, "concept": "cat"}) != key
    assert glyph_key(glyph, metrics, {**settings, "stream": 1}) != key  # another random stream
    import wai_font.store.cache as cache_module

    installed = cache_module.library_versions()
    assert installed["torch"] and installed["diffusers"]
    monkeypatch.setattr(cache_module, "library_versions", lambda: {**installed, "torch": "0.0.1"})
    assert glyph_key(glyph, metrics, settings) != key  # another torch, other kernels: another key
    monkeypatch.undo()

    cache = GlyphCache(tmp_path)
    entry = GlyphEntry(contours=(square / 3,), acap_final=0.1, tone_final=None, sds_final=1.5, steps=2, skipped_steps=0)
    cache.put(key, entry, label={"glyph": "B", "concept": "bear"})
    back = cache.get(key)
    assert back is not None and back.contours[0].tobytes() == (square / 3).tobytes()
    path = next((tmp_path / "entries").glob("*/*.json"))
    path.write_text("{not json")
    assert cache.get(key) is None  # a damaged entry is a miss

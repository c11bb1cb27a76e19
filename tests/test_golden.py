"""The golden outputs (:mod:`tests.golden`): the same commands write the same bytes as recorded."""

from __future__ import annotations

import json

from tests.golden import GOLDEN, run_all


def test_add_build_and_batch_write_the_recorded_bytes(tiny_model_dir, tmp_path):
    expected = json.loads(GOLDEN.read_text())
    written = run_all(tiny_model_dir, tmp_path)
    assert written.keys() == expected.keys()
    for command, files in expected.items():
        assert written[command].keys() == files.keys(), command
        changed = [name for name, digest in files.items() if written[command][name] != digest]
        assert not changed, f"{command} wrote other bytes into {changed[:5]} (regenerate with python -m tests.golden --write only when meant)"

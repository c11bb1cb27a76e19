"""Canonical JSON: the one text of a value that the store hashes (cache keys, model digests, timings)."""

from __future__ import annotations

import json


def canonical_json(value: object) -> bytes:
    """JSON with sorted keys and no spaces; NaN and infinities refused (they have no canonical text)."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False).encode()

"""Canonical JSON and the hashes taken of it: the one way navbench names content.

A scenario's content hash, a method's configuration hash, a run's id, a suite's and a
benchmark file's hashes are all SHA-256 over canonical JSON: keys sorted, tuples written as
lists, so that the same content gives the same digits on every machine and Python version.
Scenario hashes are taken over compact JSON with every number a float (180 and 180.0 are one
map); the others over JSON with the default separators. Both forms are fixed by the results
files written so far, which name their rows by these digits.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any

#: The separators of the compact form (scenario content).
COMPACT = (",", ":")
#: The separators of the default form (configurations, runs, suites, benchmark files).
SPACED = (", ", ": ")


def plain(value: Any) -> Any:
    """``value`` with every tuple a list, inside mappings and sequences too (JSON's own
    types, as a file would read back)."""
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    return value


def with_floats(value: Any) -> Any:
    """``value`` with every number (bool aside) a float, so that 180 and 180.0 hash alike."""
    if isinstance(value, dict):
        return {k: with_floats(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [with_floats(v) for v in value]
    if isinstance(value, int | float) and not isinstance(value, bool):
        return float(value)
    return value


def canonical_json(value: Any, separators: tuple[str, str] = SPACED) -> str:
    """``value`` as JSON with its keys sorted and its tuples as lists."""
    return json.dumps(plain(value), sort_keys=True, separators=separators)


def content_hash(value: Any, digits: int = 16, separators: tuple[str, str] = SPACED) -> str:
    """The first ``digits`` hex digits of SHA-256 over :func:`canonical_json` of ``value``."""
    text = canonical_json(value, separators)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:digits]

"""Settings on the command line: one syntax for ``--env``, ``--set`` and ``--grid``, and the
one walk of dotted fields that benchmark sweeps and readers share.

An assignment reads ``FIELD=VALUE``. ``FIELD`` is a field name, dotted to reach into a
section (``reward.goal``, ``hyperparams.learning_rate``). ``VALUE`` is read as YAML, so
``360`` and ``1e-4`` are numbers, ``true`` a boolean, ``[128, 128]`` a list and ``{name: a}`` a
mapping; anything else (``geodesic``, ``sensed``) is text, and so is an empty value. What a
field accepts is then checked by the configuration it belongs to, which names the field in
its message.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from navbench.errors import InputError
from navbench.hashing import plain


def parse_value(raw: str) -> Any:
    """The value of an assignment's text (see the module's docstring)."""
    import yaml

    if not raw.strip():
        return raw
    try:
        value = yaml.safe_load(raw)
    except yaml.YAMLError:
        return raw
    if isinstance(value, str):
        # YAML 1.1 reads 1e-4 (no dot) and nan as text; a command line means the number.
        for number in (int, float):
            try:
                return number(value)
            except ValueError:
                pass
    return value


def parse_assignment(text: str, flag: str) -> tuple[list[str], Any]:
    """``"reward.goal=10"`` -> ``(["reward", "goal"], 10)``. ``flag`` names the option in
    messages."""
    key, sep, raw = text.partition("=")
    if not sep or not key.strip():
        raise InputError(f"{flag} takes FIELD=VALUE, got {text!r}")
    return key.strip().split("."), parse_value(raw)


def set_dotted(target: dict[str, Any], keys: Sequence[str], value: Any, where: str) -> None:
    """Set ``target[k0][k1]...[kn] = value``, making the sections on the way; ``where`` names
    the setting when a section on the way is not a mapping."""
    for key in keys[:-1]:
        target = target.setdefault(key, {})
        if not isinstance(target, dict):
            raise InputError(f"{where}: {key} is not a section")
    target[keys[-1]] = value


def get_dotted(data: Mapping[str, Any], field: str) -> Any:
    """The value of the dotted ``field`` in ``data``, or ``None`` where it is not set."""
    value: Any = data
    for key in field.split("."):
        if not isinstance(value, Mapping) or key not in value:
            return None
        value = value[key]
    return value


def assignments(texts: Iterable[str], flag: str, into: Mapping[str, Any] | None = None) -> dict:
    """The settings of every assignment of ``texts`` (later ones win), on top of a copy of
    ``into``: ``["ray_range=360", "reward.goal=10"]`` -> ``{"ray_range": 360, "reward":
    {"goal": 10}}``."""
    merged: dict[str, Any] = plain(dict(into or {}))
    for text in texts:
        keys, value = parse_assignment(text, flag)
        set_dotted(merged, keys, value, f"{flag} {text}")
    return merged

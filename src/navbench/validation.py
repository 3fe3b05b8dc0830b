"""Strict construction of typed, frozen configuration from plain mappings (YAML, JSON, CLI),
and the checks of single values it and the rest of navbench share.

Every configuration object in navbench is a frozen dataclass with a default and a docstring per
field. :func:`from_mapping` builds one from a mapping and refuses, by name, any key the dataclass
does not have and any value of the wrong type, so a misspelt option is an error rather than a
silently ignored setting.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Mapping
from typing import Any, TypeVar

import numpy as np

from navbench.errors import InputError

T = TypeVar("T")


def check_positive(where: str, value: float) -> None:
    """Refuse a size or count that is not a finite number above zero."""
    if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
        raise InputError(f"{where} must be a positive finite number, got {value!r}")


def check_non_negative(where: str, value: float) -> None:
    """Refuse a weight or distance that is negative or not finite."""
    if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
        raise InputError(f"{where} must be a non-negative finite number, got {value!r}")


def check_count(where: str, value: object, minimum: int = 1) -> None:
    """Refuse a count or seed that is not an integer of at least ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < minimum:
        kind = "a positive integer" if minimum == 1 else f"an integer >= {minimum}"
        raise InputError(f"{where} must be {kind}, got {value!r}")


def _non_finite(text: str) -> bool:
    """Whether ``text`` reads as a float that is NaN or infinite (``"nan"``, ``"-inf"``)."""
    try:
        return not math.isfinite(float(text))
    except ValueError:
        return False


def from_mapping(
    cls: type[T], data: Mapping[str, Any], where: str = "", own_reader: bool = True
) -> T:
    """Build the frozen dataclass ``cls`` from ``data``, checking every key and value.

    Args:
        cls: A dataclass type whose fields have type annotations.
        data: Keys are field names; nested dataclasses may be given as nested mappings.
        where: A prefix naming the input in error messages, e.g. ``"env.reward"``.
        own_reader: Let a class with a ``from_settings`` reader read itself.

    Raises:
        InputError: naming the first unknown key or ill-typed value.
    """
    label = where or cls.__name__
    if not isinstance(data, Mapping):
        raise InputError(f"{label} must be a mapping, got {type(data).__name__}")
    reader = getattr(cls, "from_settings", None)
    if own_reader and callable(reader):
        # A class with a reader of its own (EnvConfig: flat names, groups, presets) reads
        # itself; ``own_reader=False`` is that reader's own call.
        return reader(data, label)
    hints = typing.get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls) if f.init]
    unknown = sorted(set(data) - set(names))
    if unknown:
        raise InputError(f"{label}: unknown key {unknown[0]!r}; known keys are {', '.join(names)}")
    required = [
        f.name
        for f in dataclasses.fields(cls)
        if f.init and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
    ]
    missing = [name for name in required if name not in data]
    if missing:
        raise InputError(f"{label}: missing key {missing[0]!r}; it has no default")
    values = {name: _coerce(hints[name], data[name], f"{label}.{name}") for name in data}
    return cls(**values)


def _coerce(hint: Any, value: Any, where: str) -> Any:
    """Check ``value`` against the annotation ``hint`` and convert lists to tuples."""
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        errors = []
        for option in (a for a in args if a is not type(None)):
            try:
                return _coerce(option, value, where)
            except InputError as exc:
                errors.append(str(exc))
        raise InputError(errors[0])
    if origin is typing.Literal:
        if value not in args:
            raise InputError(f"{where} must be one of {', '.join(map(repr, args))}, got {value!r}")
        return value
    if origin is tuple:
        if not isinstance(value, list | tuple):
            raise InputError(f"{where} must be a list, got {type(value).__name__}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(args[0], v, f"{where}[{i}]") for i, v in enumerate(value))
        if len(value) != len(args):
            raise InputError(f"{where} must have {len(args)} entries, got {len(value)}")
        return tuple(_coerce(a, v, f"{where}[{i}]") for i, (a, v) in enumerate(zip(args, value)))
    if dataclasses.is_dataclass(hint):
        if isinstance(value, hint):
            return value
        return from_mapping(hint, value, where)
    if hint is bool:
        if not isinstance(value, bool):
            raise InputError(f"{where} must be true or false, got {value!r}")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise InputError(f"{where} must be an integer, got {value!r}")
        return value
    if hint is float:
        if isinstance(value, str) and _non_finite(value):
            # "nan" and "inf" are not JSON, so a command line's FIELD=nan arrives as text.
            raise InputError(f"{where} must be finite, got {value!r}")
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise InputError(f"{where} must be a number, got {value!r}")
        if not math.isfinite(value):
            raise InputError(f"{where} must be finite, got {value!r}")
        return float(value)
    if hint is str:
        if not isinstance(value, str):
            raise InputError(f"{where} must be a string, got {value!r}")
        return value
    return value


def coerce(hint: Any, value: Any, where: str) -> Any:
    """``value`` checked against the annotation ``hint`` (lists become tuples), as
    :func:`from_mapping` checks each field; ``where`` names it in the message."""
    return _coerce(hint, value, where)

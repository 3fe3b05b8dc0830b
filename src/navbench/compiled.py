"""How navbench compiles its kernels with Numba.

A compiled function that takes arrays counts a reference to each one, with an atomic
instruction, when it is entered and when it returns; inlining it copies the counting into
the caller. navbench's kernels call small helpers for every ray, rectangle, neighbour or
step, so the counting, not the arithmetic, came to dominate them (most of a D* Lite search's
time on an open grid, when it was measured: commit 1d9c00e).

Helpers that only read and write the arrays they are given, and return numbers, need no
counts: the arrays belong to their callers for the whole call. :data:`kernel` compiles such a
function without Numba's reference counting (``_nrt=False``), which also makes Numba refuse,
when it compiles it, any function that would allocate an array. Functions that allocate
(a search's queue, a path) keep the default.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numba
import numpy as np

#: Compile a function that allocates nothing and returns numbers, without reference counts.
kernel = numba.njit(cache=True, _nrt=False)
#: The same, inlined into each caller by Numba itself: a helper that takes the step's
#: structures (tuples of a dozen arrays) would otherwise receive them by value on every call,
#: once a robot a step (the reward terms every robot kind shares; benchmarks/env_throughput.py
#: measures the step).
inlined_kernel = numba.njit(cache=True, _nrt=False, inline="always")


def bound(dispatcher: Any, *args: Any) -> Callable[..., Any]:
    """The compiled overload of ``dispatcher`` for the types of ``args``, to call with
    arguments of exactly those types (compiled, or loaded from the cache, now).

    A call through the dispatcher types every argument first: for the step's six tuples of
    arrays, about a microsecond, more than a robot's step itself. A caller that owns its
    arrays, and so knows their types never change, binds once and skips it. Binding types
    them once (Numba's ``typeof``: about 10 microseconds an array), so the overload found is
    kept by a cheaper key of what decides the types (:func:`_type_key`): the crowd binds its
    step at every reset, with some forty arguments.
    """
    if not hasattr(dispatcher, "compile"):  # NUMBA_DISABLE_JIT=1: the Python function itself
        return dispatcher
    key = (dispatcher, tuple(map(_type_key, args)))
    overload = _BOUND.get(key)
    if overload is None:
        signature = tuple(numba.typeof(arg) for arg in args)
        dispatcher.compile(signature)
        overload = _BOUND[key] = dispatcher.get_overload(signature)
    return overload


#: The overloads :func:`bound` found, by dispatcher and the arguments' type keys.
_BOUND: dict[tuple[Any, ...], Callable[..., Any]] = {}


def _type_key(arg: Any) -> Any:
    """What of ``arg`` Numba's type of it depends on: an array's dtype, dimensions, layout
    and writability, a tuple's items, an integer's range (``uint64`` past ``int64``'s), else
    the Python type."""
    if isinstance(arg, np.ndarray):
        flags = arg.flags
        return (arg.dtype.str, arg.ndim, flags.c_contiguous, flags.f_contiguous, flags.writeable)
    if isinstance(arg, tuple):
        return (type(arg), tuple(map(_type_key, arg)))
    if type(arg) is int:
        return (int, -(2**63) <= arg < 2**63)
    return type(arg)

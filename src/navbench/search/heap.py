"""The priority queue of the grid searches (A* and D* Lite): a binary heap of cells by key.

The heap is the first ``size`` entries of three arrays: ``keys``, ``ties`` (a second key that
orders cells of equal key, or ``None``) and ``cells``. An *indexed* heap also keeps ``where``,
each cell's entry (-1 when it is not queued); a heap without it passes ``None``. Numba
compiles each combination apart, so a ``None`` costs nothing at run time.

- D* Lite keeps one entry a cell, indexed: it moves a cell's entry when its key changes
  (:func:`set_key`) and takes it out when it is consistent (:func:`remove`), the paper's
  ``U.Update`` and ``U.Remove``, with the paper's key and a tie-break of its own.
- A* has one key (``f``) and no index: it pushes a cell again when it finds it a cheaper way
  (:func:`push`) and skips the stale entries it pops (:func:`pop`), the cheaper bookkeeping
  for a search that never takes a cell out.
"""

from __future__ import annotations

import numba

from navbench.compiled import kernel

# The sifts are inlined into the four operations, each a compiled function of its own (inlined
# into A*'s loop as well, they made its search about a third slower).


@numba.njit(cache=True, inline="always")
def less(a1, a2, b1, b2):
    """Whether the key ``(a1, a2)`` comes before ``(b1, b2)``."""
    return a1 < b1 or (a1 == b1 and a2 < b2)


@numba.njit(cache=True, inline="always")
def _before(keys, ties, i, j):
    """Whether entry ``i`` comes before entry ``j``."""
    if ties is None or keys[i] != keys[j]:
        return keys[i] < keys[j]
    return ties[i] < ties[j]


@numba.njit(cache=True, inline="always")
def _swap(keys, ties, cells, where, i, j):
    keys[i], keys[j] = keys[j], keys[i]
    if ties is not None:
        ties[i], ties[j] = ties[j], ties[i]
    cells[i], cells[j] = cells[j], cells[i]
    if where is not None:
        where[cells[i]] = i
        where[cells[j]] = j


@numba.njit(cache=True, inline="always")
def sift_up(keys, ties, cells, where, i):
    """Move entry ``i`` up until its parent comes before it."""
    while i > 0:
        parent = (i - 1) >> 1
        if not _before(keys, ties, i, parent):
            return
        _swap(keys, ties, cells, where, i, parent)
        i = parent


@numba.njit(cache=True, inline="always")
def sift_down(keys, ties, cells, where, i, size):
    """Move entry ``i`` down until no child of it (among the first ``size``) comes before
    it."""
    while True:
        child = 2 * i + 1
        if child >= size:
            return
        # The earlier of the two children (the left one when they tie), then it against i.
        if child + 1 < size and _before(keys, ties, child + 1, child):
            child += 1
        if not _before(keys, ties, child, i):
            return
        _swap(keys, ties, cells, where, i, child)
        i = child


@numba.njit(cache=True, inline="always")
def _move(keys, ties, cells, where, source, target):
    """Entry ``source`` copied over entry ``target``."""
    keys[target] = keys[source]
    if ties is not None:
        ties[target] = ties[source]
    cells[target] = cells[source]
    if where is not None:
        where[cells[target]] = target


@kernel
def push(keys, ties, cells, where, size, key, tie, cell):
    """Add ``cell`` with the key ``(key, tie)`` to the heap of ``size`` entries; returns the
    new size."""
    keys[size] = key
    if ties is not None:
        ties[size] = tie
    cells[size] = cell
    if where is not None:
        where[cell] = size
    sift_up(keys, ties, cells, where, size)
    return size + 1


@kernel
def pop(keys, ties, cells, where, size):
    """Take the first cell off the heap of ``size`` entries; returns it and the new size."""
    cell = cells[0]
    size -= 1
    if where is not None:
        where[cell] = -1
    if size > 0:
        _move(keys, ties, cells, where, size, 0)
        sift_down(keys, ties, cells, where, 0, size)
    return cell, size


@kernel
def set_key(keys, ties, cells, where, state, cell, key, tie):
    """Queue ``cell`` with the key ``(key, tie)``, or move it there if it is queued, in the
    indexed heap of the first ``state[0]`` entries."""
    i = where[cell]
    if i < 0:
        state[0] = push(keys, ties, cells, where, state[0], key, tie, cell)
        return
    up = less(key, tie, keys[i], ties[i])
    keys[i], ties[i] = key, tie
    if up:
        sift_up(keys, ties, cells, where, i)
    else:
        sift_down(keys, ties, cells, where, i, state[0])


@kernel
def remove(keys, ties, cells, where, state, cell):
    """Take ``cell`` out of the indexed heap of the first ``state[0]`` entries, if it is in
    it."""
    i = where[cell]
    if i < 0:
        return
    where[cell] = -1
    last = state[0] - 1
    state[0] = last
    if i == last:
        return
    _move(keys, ties, cells, where, last, i)
    parent = (i - 1) >> 1
    if i > 0 and _before(keys, ties, i, parent):
        sift_up(keys, ties, cells, where, i)
    else:
        sift_down(keys, ties, cells, where, i, last)

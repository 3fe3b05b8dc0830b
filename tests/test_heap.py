"""The grid searches' one priority queue, against sorting: lazy (A*'s) and indexed (D* Lite's)."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from navbench.search.heap import pop, push, remove, set_key

KEYS = st.lists(st.integers(0, 6).map(float), min_size=1, max_size=60)


@settings(max_examples=60, deadline=None)
@given(KEYS)
def test_a_heap_of_one_key_pops_its_cells_in_key_order(keys):
    n = len(keys)
    heap_keys, cells = np.empty(n), np.empty(n, dtype=np.int64)
    size = 0
    for cell, key in enumerate(keys):
        size = push(heap_keys, None, cells, None, size, key, 0.0, cell)
    popped = []
    while size:
        cell, size = pop(heap_keys, None, cells, None, size)
        popped.append(cell)
    assert sorted(popped) == list(range(n))
    assert [keys[c] for c in popped] == sorted(keys)


@settings(max_examples=60, deadline=None)
@given(KEYS, KEYS, st.lists(st.integers(0, 59), max_size=20))
def test_an_indexed_heap_moves_and_removes_cells_and_pops_by_both_keys(firsts, seconds, gone):
    n = min(len(firsts), len(seconds))
    keys, ties = np.empty(n), np.empty(n)
    cells, where = np.empty(n, dtype=np.int64), np.full(n, -1, dtype=np.int64)
    state = np.zeros(1, dtype=np.int64)
    for cell in range(n):
        set_key(keys, ties, cells, where, state, cell, firsts[cell], seconds[cell])
    # Change every other cell's key, then take some cells out.
    final = {c: (firsts[c], seconds[c]) for c in range(n)}
    for cell in range(0, n, 2):
        final[cell] = (seconds[cell], firsts[cell])
        set_key(keys, ties, cells, where, state, cell, *final[cell])
    for cell in gone:
        if cell < n:
            remove(keys, ties, cells, where, state, cell)
            final.pop(cell, None)
    assert state[0] == len(final)
    for i in range(state[0]):
        assert where[cells[i]] == i  # every queued cell knows its entry
    popped = []
    while state[0]:
        cell, state[0] = pop(keys, ties, cells, where, state[0])
        assert where[cell] == -1
        popped.append(cell)
    assert sorted(popped) == sorted(final)
    assert [final[c] for c in popped] == sorted(final.values())

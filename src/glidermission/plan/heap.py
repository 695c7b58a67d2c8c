"""A binary min-heap on two parallel arrays (keys, items), compiled for the searches."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def heap_push(keys: np.ndarray, items: np.ndarray, size: int, key: float, item: int) -> int:
    """Insert (key, item); the arrays must have room for one more. Return the new size.

    The parents it passes move down one each and the new entry is written once where it stops: the same heap as
    swapping it up, in fewer writes (as heap_pop)."""
    i = size
    while i > 0:
        parent = (i - 1) >> 1
        if keys[parent] <= key:
            break
        keys[i] = keys[parent]
        items[i] = items[parent]
        i = parent
    keys[i] = key
    items[i] = item
    return size + 1


@njit(cache=True)
def heap_pop(keys: np.ndarray, items: np.ndarray, size: int) -> int:
    """Remove the root (read it before calling); return the new size."""
    size -= 1
    key = keys[size]
    item = items[size]
    i = 0
    while True:
        left = 2 * i + 1
        if left >= size:
            break
        child = left
        if left + 1 < size and keys[left + 1] < keys[left]:
            child = left + 1
        if key <= keys[child]:
            break
        keys[i] = keys[child]
        items[i] = items[child]
        i = child
    keys[i] = key
    items[i] = item
    return size

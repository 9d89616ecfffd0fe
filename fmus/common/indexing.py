"""Positions into an array as the cheapest index numpy takes for them."""
import numpy as np


def index_of(positions):
    """Positions (ints) as a slice when they are consecutive and ascending (basic indexing, a view,
    cheaper than gathering by an index array), else as an index array."""
    positions = np.asarray(positions, dtype=int)
    if positions.size and np.array_equal(positions, np.arange(positions[0], positions[0] + positions.size)):
        return slice(int(positions[0]), int(positions[0]) + int(positions.size))
    return positions


def is_whole(index, n):
    """Whether `index` (of index_of) takes the positions 0 .. n-1 in order."""
    return isinstance(index, slice) and index == slice(0, n)

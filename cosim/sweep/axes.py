"""The points of a sweep: the grid axes combined (product or zip), the random axes drawn (seeded,
optionally a Latin hypercube), and every grid point crossed with every draw."""
import itertools
from dataclasses import dataclass

import numpy as np
from scipy.stats import norm

from .spec import clean


@dataclass(frozen=True)
class Setting:
    """One axis' value in one case: where the axis is in the sweep file, its column, value and label."""
    keys: tuple          # the axis' key path in the sweep file (for error messages)
    name: str            # its column in the table
    key: str             # the scenario key path it sets
    value: object
    label: object        # what the table shows


def grid_points(sweep):
    """One list of Settings per grid point (a single empty point without grid axes)."""
    axes = []
    for name, axis in sweep.spec.grid.items():
        labels = axis.labels or [None] * len(axis.points())
        axes.append([Setting(("grid", name), name, axis.key, v, v if label is None else label)
                     for v, label in zip(axis.points(), labels)])
    if not axes:
        return [[]]
    combined = zip(*axes) if sweep.spec.combine == "zip" else itertools.product(*axes)
    return [list(point) for point in combined]


def random_points(sweep):
    """One list of Settings per draw (a single empty draw without random axes).

    Each axis has its own stream of the seed (numpy's SeedSequence spawned in the file's order), so
    adding an axis at the end leaves the draws of the others as they were.
    """
    spec = sweep.spec.random
    if spec is None:
        return [[]]
    n = spec.samples
    streams = np.random.SeedSequence(spec.seed).spawn(len(spec.axes))
    columns = []
    for (name, axis), stream in zip(spec.axes.items(), streams):
        rng = np.random.default_rng(stream)
        u = (rng.permutation(n) + rng.random(n)) / n if spec.latin_hypercube else rng.random(n)
        columns.append([Setting(("random", "axes", name), name, axis.key, value, label)
                        for value, label in _draw(axis, u)])
    return [list(point) for point in zip(*columns)]


def _draw(axis, u):
    """(value, label) for each uniform number u in [0, 1) by the axis' distribution."""
    if axis.choice is not None:
        picks = np.minimum((u * len(axis.choice)).astype(int), len(axis.choice) - 1)
        labels = axis.labels or axis.choice
        return [(axis.choice[i], labels[i]) for i in picks]
    if axis.uniform is not None:
        low, high = axis.uniform
        numbers = low + u * (high - low)
    else:
        mean, std = axis.normal
        numbers = mean + std * norm.ppf(np.clip(u, 1e-12, 1 - 1e-12))
    if axis.clip is not None:
        numbers = np.clip(numbers, *axis.clip)
    if axis.round is not None:
        numbers = np.round(numbers / axis.round) * axis.round
    values = [clean(float(x)) for x in numbers]
    return [(v, v) for v in values]


def points(sweep):
    """Every case's Settings: each grid point with each random draw."""
    return [g + r for g in grid_points(sweep) for r in random_points(sweep)]

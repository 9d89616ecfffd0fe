"""The sweep file: a base scenario and what to vary, read with line numbers (ruamel.yaml) and checked by
a schema (pydantic), like a scenario (docs/sweeps.md).

Every mistake comes back as a `CosimError` naming the sweep file, the line and the key, e.g.
`sweeps/x.yaml:9: grid.mass.range: give [start, stop, step] with step > 0`.
"""
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, StrictBool, StrictInt, StrictStr, ValidationError, model_validator

from ..errors import CosimError
from ..paths import results_dir
from ..scenario import _is_tag, _plain, _where, read_mapping, unused_name
from ..schema_types import Number, Value

BASE_KEY = "base"     # an axis with this key varies the base scenario file itself


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class GridAxis(_Strict):
    key: StrictStr = Field(description="scenario key path, e.g. units.vehicle.parameters.z_p")
    values: list[Any] | None = Field(None, min_length=1, description="the values, in order")
    range: list[Number] | None = Field(None, description="[start, stop, step], stop included")
    labels: list[Value] | None = Field(None, description="what the table shows for each value")

    @model_validator(mode="after")
    def _one_source(self):
        if (self.values is None) == (self.range is None):
            raise ValueError("give exactly one of `values: [...]` or `range: [start, stop, step]`")
        if self.range is not None and (len(self.range) != 3 or not self.range[2] > 0
                                       or self.range[1] < self.range[0]):
            raise ValueError("give `range: [start, stop, step]` with step > 0 and stop >= start")
        if self.labels is not None and (self.values is None or len(self.labels) != len(self.values)):
            raise ValueError("`labels` needs `values` and one label per value")
        return self

    def points(self):
        """The axis' values, a range's as exact as decimal steps allow (0.1 steps give 0.3, not 0.30000000000000004)."""
        if self.values is not None:
            return list(self.values)
        start, stop, step = self.range
        count = int((stop - start) / step + 1e-9) + 1
        if all(isinstance(v, int) for v in self.range):
            return [start + i * step for i in range(count)]
        return [clean(start + i * step) for i in range(count)]


class RandomAxis(_Strict):
    key: StrictStr = Field(description="scenario key path")
    uniform: list[Number] | None = Field(None, description="[low, high]")
    normal: list[Number] | None = Field(None, description="[mean, standard deviation]")
    choice: list[Any] | None = Field(None, min_length=1, description="values drawn with equal probability")
    labels: list[Value] | None = None
    clip: list[Number] | None = Field(None, description="[low, high] bounds a drawn number is held within")
    round: Number | None = Field(None, gt=0, description="quantum a drawn number is rounded to (e.g. the step)")

    @model_validator(mode="after")
    def _one_distribution(self):
        given = [k for k in ("uniform", "normal", "choice") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("give exactly one distribution: `uniform: [low, high]`, `normal: [mean, std]` "
                             "or `choice: [...]`")
        for name in ("uniform", "clip"):
            pair = getattr(self, name)
            if pair is not None and (len(pair) != 2 or pair[1] < pair[0]):
                raise ValueError(f"give `{name}: [low, high]` with high >= low")
        if self.normal is not None and (len(self.normal) != 2 or self.normal[1] < 0):
            raise ValueError("give `normal: [mean, std]` with std >= 0")
        if self.labels is not None and (self.choice is None or len(self.labels) != len(self.choice)):
            raise ValueError("`labels` needs `choice` and one label per value")
        if self.choice is not None and (self.clip is not None or self.round is not None):
            raise ValueError("`clip` and `round` apply to numbers drawn from `uniform` or `normal`")
        return self


class RandomSpec(_Strict):
    samples: StrictInt = Field(ge=1, description="number of draws of all random axes together")
    seed: StrictInt = Field(ge=0, description="the same seed gives the same draws")
    latin_hypercube: StrictBool = Field(False, description="stratify the draws (one per 1/samples of each axis)")
    axes: dict[str, RandomAxis] = Field(min_length=1)


class PlotSpec(_Strict):
    metric: StrictStr
    x: StrictStr
    by: StrictStr | None = Field(None, description="one line per value of this parameter")
    y: StrictStr | None = Field(None, description="a heat map over x and y instead of lines")
    hline: Number | None = Field(None, description="a horizontal reference line (a target) at this value")

    @model_validator(mode="after")
    def _lines_or_map(self):
        if self.by is not None and self.y is not None:
            raise ValueError("give `by` (lines) or `y` (a heat map), not both")
        return self


class SweepSpec(_Strict):
    name: StrictStr | None = None
    description: StrictStr = ""
    base: StrictStr | None = Field(None, description="the scenario file, relative to the sweep file")
    set: dict[str, Any] = Field(default_factory=dict, description="key path -> value for every case")
    grid: dict[str, GridAxis] = Field(default_factory=dict)
    combine: Literal["product", "zip"] = "product"
    random: RandomSpec | None = None
    series: StrictBool = Field(False, description="save every case's time series (CSV and sidecar)")
    output: StrictStr | None = Field(None, description="results folder, relative to the sweep file; default "
                                                       "results/sweeps/<file name> (cosim/paths.py)")
    plots: list[PlotSpec] = Field(default_factory=list)


def clean(number):
    """A float as its 12 significant digits give it: the sum 0.1 + 0.2 comes out as 0.3."""
    return float(f"{number:.12g}")


class Sweep:
    """A checked sweep file with the means to point at any of its keys."""

    def __init__(self, path, spec, tree):
        self.path = Path(path)
        self.spec = spec
        self._tree = tree

    @property
    def name(self):
        """The sweep's name, in the console, its results folder and its cases' names: the file's stem."""
        return self.path.stem

    @property
    def warnings(self):
        return unused_name(self, "a sweep", f"the console, results/sweeps/{self.path.stem}/")

    @property
    def output(self):
        """The results folder: `output` relative to the sweep file, else results/sweeps/<file stem> in
        its workspace (a copied sweep file never shares the original's records)."""
        if self.spec.output:
            return self.path.parent / self.spec.output
        return results_dir(self.path) / "sweeps" / self.path.stem

    def where(self, *keys):
        return _where(self.path, self._tree, keys)

    def error(self, keys, message, hint=None):
        return CosimError(message, where=self.where(*keys), hint=hint)

    def axes(self):
        """(section keys, column name, axis) of every grid and random axis, in the file's order."""
        found = [(("grid", name), name, axis) for name, axis in self.spec.grid.items()]
        if self.spec.random is not None:
            found += [(("random", "axes", name), name, axis) for name, axis in self.spec.random.axes.items()]
        return found


def load_sweep(path):
    """Read and check a sweep file; every problem raises a CosimError with file, line and key."""
    path = Path(path)
    _, tree = read_mapping(path, "sweep file", "base, grid, random", "docs/sweeps.md")
    try:
        spec = SweepSpec.model_validate(_plain(tree))
    except ValidationError as exc:
        error = exc.errors()[0]
        keys = [k for k in error["loc"] if isinstance(k, (str, int)) and not _is_tag(k)]
        more = f" (and {exc.error_count() - 1} more problem(s))" if exc.error_count() > 1 else ""
        raise CosimError(error["msg"].removeprefix("Value error, ") + more, where=_where(path, tree, keys),
                         hint="see docs/sweeps.md for every key of a sweep file") from None
    sweep = Sweep(path, spec, tree)
    _check_axes(sweep)
    return sweep


def _check_axes(sweep):
    """What the schema cannot see: something to vary, a base, zipped lengths, one kind of value per column."""
    spec = sweep.spec
    axes = sweep.axes()
    if not axes:
        raise sweep.error((), "the sweep varies nothing", hint="give `grid:` or `random:` axes (docs/sweeps.md)")
    bases = [keys for keys, _, axis in axes if axis.key == BASE_KEY]
    if spec.base is None and not bases:
        raise sweep.error((), "no base scenario", hint="give `base: SCENARIO.yaml` or an axis with `key: base`")
    if spec.base is not None and bases:
        raise sweep.error(bases[0] + ("key",), "the base scenario is given twice (`base:` and this axis)",
                          hint="remove one of them")
    if spec.combine == "zip":
        lengths = {name: len(axis.points()) for name, axis in spec.grid.items()}
        if len(set(lengths.values())) > 1:
            raise sweep.error(("combine",), "zipped axes must have the same number of values, not "
                              + ", ".join(f"{n}: {k}" for n, k in lengths.items()),
                              hint="give each grid axis as many values, or `combine: product`")
    for keys, name, axis in axes:
        values = axis.points() if isinstance(axis, GridAxis) else axis.choice
        if values is None or axis.labels is not None:
            continue
        section = "values" if isinstance(axis, GridAxis) else "choice"
        if any(isinstance(v, (dict, list)) for v in values):
            raise sweep.error(keys + (section,), f"axis {name!r} has mappings or lists as values: the table "
                              "cannot show them", hint="give `labels: [...]`, one name per value")
        kinds = {bool if isinstance(v, bool) else str if isinstance(v, str) else float for v in values}
        if len(kinds) > 1:
            raise sweep.error(keys + (section,), f"axis {name!r} mixes numbers, strings and booleans",
                              hint="give values of one kind, or `labels: [...]`")
    names = [name for _, name, _ in axes]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise sweep.error(("random", "axes", twice[0]), f"axis name {twice[0]!r} is used twice",
                          hint="give every axis its own name (it is a column of the table)")
    for index, plot in enumerate(spec.plots):
        for field in ("x", "by", "y"):
            value = getattr(plot, field)
            if value is not None and value not in names:
                raise sweep.error(("plots", index, field), f"{value!r} is not an axis of this sweep",
                                  hint=f"the axes are: {', '.join(names)}")

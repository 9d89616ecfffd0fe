"""The scenario file: YAML read safely with line numbers (ruamel.yaml), checked by a schema (pydantic).

Every error a user can make in the file comes back as a `CosimError` naming the file, the line and the
key path, e.g. `scenarios/x.yaml:12: units.vehicle.parameters.m: Input should be a valid number`.
The format is documented in docs/scenario.md.
"""
import difflib
import hashlib
import types as types_module
import typing
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, StrictBool, StrictStr, ValidationError, model_validator
from ruamel.yaml import YAML
from ruamel.yaml.comments import CommentedMap
from ruamel.yaml.error import MarkedYAMLError, YAMLError

from fmus.common.yaml_lines import key_line

from .algorithm import algorithm_names
from .errors import CosimError
from .events import EVENT_KINDS, EventSpec
from .overrides import apply_overrides, override_suffix
from .paths import results_dir
from .schema_types import Number, Value


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class UnitSpec(_Strict):
    builtin: StrictStr | None = Field(None, description="name of one of the project's units")
    fmu: StrictStr | None = Field(None, description="path of an FMU file, relative to the scenario")
    dcp: StrictStr | None = Field(None, description="DCPX of a DCP slave, relative to the scenario (docs/hil.md)")
    host: StrictStr | None = Field(None, description="dcp: the slave's address (default: the DCPX's Control host)")
    port: int | None = Field(None, ge=1, le=65535, description="dcp: the slave's UDP port (default: the DCPX's)")
    reply_to: StrictStr | None = Field(None, pattern=r"^[^:\s]+:\d{1,5}$", description="dcp: HOST:PORT where the "
                                       "slave's answers and outputs reach the master, when not at the master's own "
                                       "socket (a NAT, the fault proxy's relay; default: the master's socket)")
    mode: Literal["nrt", "srt"] | None = Field(None, description="dcp: nrt (lockstep) or srt (own clock)")
    key: StrictStr | None = Field(None, description="dcp: shared key authenticating every PDU")
    key_file: StrictStr | None = Field(None, description="dcp: file holding the shared key")
    hold_steps: int | None = Field(None, ge=0, description="dcp: steps the last outputs are held, then stop")
    deadline_steps: int | None = Field(None, ge=1, description="dcp NRT: per-step deadline, in steps")
    resolution: float | None = Field(None, gt=0, description="dcp: the DCP time resolution, s (default: the "
                                                              "coarsest of the DCPX's that makes the step)")
    max_age_steps: float | None = Field(None, gt=0, description="dcp SRT: a step whose newest output is older "
                                                               "than this many steps counts as aged (flagged)")
    timing: Literal["continue", "stop"] | None = Field(None, description="dcp SRT: a step whose outputs came "
                                                        "in a burst or aged: counted and flagged (continue) "
                                                        "or ends the run (stop)")
    replay: StrictStr | None = Field(None, description="a CSV or Parquet time series replayed as outputs, relative "
                                                         "to the scenario (docs/replay.md)")
    # the replay keys default to None (not given; `replay_options()` has their defaults) so that a spec
    # dumped and validated again (model_dump -> model_validate) still tells a key written from one not given
    time_column: StrictStr | None = Field(None, description="replay: the name of the time column, s "
                                                            "(default `time`)")
    hold: Literal["linear", "zoh"] | None = Field(None, description="replay: between samples, linear or "
                                                  "zero-order hold (default `linear`)")
    time_offset: Number | None = Field(None, description="replay: simulation time of the table's time 0, s "
                                                         "(outputs at t = the table at t - time_offset; default 0)")
    max_gap: Number | None = Field(None, ge=0, description="replay: the largest time step allowed in the data, s "
                                                           "(default 10 x the median step; 0: any)")
    data: StrictStr | None = Field(None, description="a data file of a built-in unit, relative to the scenario: "
                                   "its values are the parameters' start values (`parameters:` overrides them)")
    initial: Literal["trim"] | None = Field(None, description="`trim`: the vehicle starts from its static "
                                            "equilibrium's roll and pitch (cosim/trim.py)")
    parameters: dict[str, Value] = Field(default_factory=dict)
    inputs: dict[str, Value] = Field(default_factory=dict)
    units: dict[str, StrictStr] = Field(default_factory=dict, description="the unit's variables (names or "
                                        "'*' patterns) -> the unit they are in, where the unit declares none")
    assume_units: StrictBool = Field(False, description="its other variables that declare no unit take the unit "
                                     "of the connection's other end (no conversion)")

    @model_validator(mode="after")
    def _one_source(self):
        if [self.builtin, self.fmu, self.dcp, self.replay].count(None) != 3:
            raise ValueError("give exactly one of `builtin: NAME`, `fmu: PATH`, `dcp: FILE.dcpx` or "
                             "`replay: DATA.csv`")
        replay_keys = [k for k in REPLAY_KEYS if getattr(self, k) is not None]
        if self.replay is None and replay_keys:
            raise ValueError(f"`{replay_keys[0]}` is a key of a `replay:` unit")
        dcp_keys = [k for k in DCP_KEYS if getattr(self, k) is not None]
        if self.dcp is None and dcp_keys:
            raise ValueError(f"`{dcp_keys[0]}` is a key of a `dcp:` unit")
        if self.key is not None and self.key_file is not None:
            raise ValueError("give `key` or `key_file`, not both")
        return self

    def replay_options(self):
        """The replay keys, {key: the value given, else its default}."""
        return {k: default if getattr(self, k) is None else getattr(self, k) for k, default in REPLAY_KEYS.items()}


REPLAY_KEYS = {"time_column": "time", "hold": "linear", "time_offset": 0.0, "max_gap": None}  # key: its default
DCP_KEYS = ("host", "port", "reply_to", "mode", "key", "key_file", "hold_steps", "deadline_steps", "max_age_steps",
            "resolution", "timing")


class AlgorithmSpec(_Strict):
    type: Literal[algorithm_names()] = "jacobi"
    order: list[StrictStr] | None = Field(None, description="unit order of a Gauss-Seidel step")


class OutputSpec(_Strict):
    file: StrictStr | None = Field(None, description="CSV file; default results/<scenario>.csv")
    record: list[StrictStr] = Field(default_factory=lambda: ["*.*"],
                                    description="UNIT.VARIABLE patterns to record; default all outputs")
    interval: Number | None = Field(None, gt=0, description="recording interval, s; default the step")


class RealTimeSpec(_Strict):
    paced: StrictBool = Field(False, description="pace the run to the wall clock without --real-time")
    overrun: Literal["continue", "stop"] = Field(
        "continue", description="a step that misses its deadline: counted (continue) or ends the run (stop)")


class SensorsSpec(_Strict):
    """The sensor suite, given where no unit declares it (cosim/sensors.py; docs/scenario.md, "Sensors")."""
    latency: Number = Field(0.0, ge=0, description="s: the link's transport delay, added to every group's")
    rate: Number | None = Field(None, ge=0, description="Hz: the sample rate of every group not given its own "
                                                         "(0: every communication step)")
    rate_position: Number | None = Field(None, ge=0, description="Hz: x, y")
    rate_depth: Number | None = Field(None, ge=0, description="Hz: z")
    rate_attitude: Number | None = Field(None, ge=0, description="Hz: phi, theta, psi")
    rate_velocity: Number | None = Field(None, ge=0, description="Hz: u, v, w")
    rate_rates: Number | None = Field(None, ge=0, description="Hz: p, q, r")
    latency_position: Number = Field(0.0, ge=0, description="s: the group's own latency")
    latency_depth: Number = Field(0.0, ge=0, description="s")
    latency_attitude: Number = Field(0.0, ge=0, description="s")
    latency_velocity: Number = Field(0.0, ge=0, description="s")
    latency_rates: Number = Field(0.0, ge=0, description="s")


class ScenarioSpec(_Strict):
    name: StrictStr | None = Field(None, description="not used (a run is named by its file's stem): a name "
                                   "other than the stem is warned")
    description: StrictStr = ""
    start: Number = 0.0
    stop: Number
    step: Number = Field(gt=0)
    mode: Literal["fmu", "in-process"] = "fmu"
    algorithm: AlgorithmSpec = Field(default_factory=AlgorithmSpec)
    units: dict[str, UnitSpec] = Field(min_length=1)
    connections: list[StrictStr] = Field(default_factory=list)
    events: list[EventSpec] = Field(default_factory=list)
    output: OutputSpec = Field(default_factory=OutputSpec)
    real_time: RealTimeSpec = Field(default_factory=RealTimeSpec)
    initial: Literal["trim"] | None = Field(None, description="`trim`: the vehicle starts from its static "
                                            "equilibrium's roll and pitch (as the vehicle unit's `initial: trim`)")
    sensors: StrictStr | SensorsSpec | None = Field(None, description="the unit that measures the state, or "
                                                    "its rates and latencies: the controller's and observer's "
                                                    "sensor-dependent settings follow from it (cosim/sensors.py)")


def unused_name(loaded, what, where_used):
    """The warning of a file's `name:` other than its stem, which names nothing (`what` is named by the file,
    as `where_used` shows): [] or [the warning]."""
    given, stem = loaded.spec.name, loaded.path.stem
    if given is None or given == stem:
        return []
    return [f"{loaded.where('name')}: `name: {given}` is not used: {what} is named by its file, {stem!r} "
            f"({where_used}); remove the key, or rename the file"]


class Scenario:
    """A validated scenario with the means to point at any of its keys in the file (or at the command
    line's --set that gave it: `overrides`, {key path: its text})."""

    def __init__(self, path, spec, tree, text, overrides=None):
        self.path = Path(path)
        self.spec = spec
        self._tree = tree
        self.overrides = dict(overrides or {})
        self.sha256 = hashlib.sha256(text.encode()).hexdigest()

    @property
    def name(self):
        """The run's name, in the console, the titles and the results' file names: the file's stem."""
        return self.path.stem

    @property
    def warnings(self):
        return unused_name(self, "a run", f"the console, the titles, results/{self.path.stem}.csv")

    @property
    def folder(self):
        return self.path.parent

    def where(self, *keys):
        """'file:line: key.path' for a key path into the scenario (the deepest key found in the file)."""
        return _where(self.path, self._tree, keys, self.overrides)

    def overridden(self, keys):
        """Whether the value at `keys` came from the command line."""
        return tuple(keys) in self.overrides

    def default_output(self):
        """The CSV a run writes without -o: output.file (relative to the scenario's folder), else
        results/<file stem>.csv in the scenario's workspace (paths.py), the overrides in its name."""
        if self.spec.output.file:
            return self.folder / self.spec.output.file
        return results_dir(self.path) / f"{self.path.stem}{override_suffix(self.overrides.values())}.csv"

    def error(self, keys, message, hint=None):
        return CosimError(message, where=self.where(*keys), hint=hint)


def _where(path, tree, keys, overrides=None):
    for given, text in (overrides or {}).items():
        if tuple(keys[:len(given)]) == given:
            return f"command line: --set {text}"
    line = key_line(tree, keys)
    dotted = ".".join(str(k) for k in keys)
    location = f"{path}:{line}" if line is not None else str(path)
    return f"{location}: {dotted}" if dotted else location


def _first_tag(node, keys):
    """(key path, tag) of the first explicitly tagged node (e.g. !!python/object), or None."""
    tag = getattr(getattr(node, "tag", None), "value", None)
    if tag is not None:
        return keys, tag
    children = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for key, child in children:
        found = _first_tag(child, keys + (key,))
        if found is not None:
            return found
    return None


def _plain(node):
    """ruamel's round-trip nodes as plain Python values, for the schema."""
    if isinstance(node, dict):
        return {str(k) if not isinstance(k, (int, float, bool)) else k: _plain(v) for k, v in node.items()}
    if isinstance(node, list):
        return [_plain(v) for v in node]
    if isinstance(node, bool):
        return bool(node)
    if isinstance(node, int):
        return int(node)
    if isinstance(node, float):
        return float(node)
    if isinstance(node, str):
        return str(node)
    return node


def read_mapping(path, what, keys, doc):
    """The text and round-trip tree of the YAML mapping in `path`, a `what` (scenario, sweep file) with
    keys such as `keys`; unreadable, bad syntax, not a mapping or a tag: a CosimError at file and line."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise CosimError(f"cannot read the {what}: {exc.strerror}", where=str(path),
                         hint=f"check the path of the {what}") from None
    try:
        tree = YAML(typ="rt", pure=True).load(text)
    except MarkedYAMLError as exc:
        line, message = _syntax_error(text, exc)
        raise CosimError(f"YAML syntax error: {message}", where=f"{path}:{line}" if line else str(path),
                         hint="fix the YAML syntax (indentation, colons, quotes)") from None
    except YAMLError as exc:
        raise CosimError(f"YAML error: {exc}", where=str(path), hint="fix the YAML file") from None
    if not isinstance(tree, CommentedMap):
        raise CosimError(f"a {what} must be a YAML mapping (keys such as {keys})", where=str(path),
                         hint=f"see {doc} for the format")
    tagged = _first_tag(tree, ())
    if tagged is not None:
        tag_keys, tag = tagged
        raise CosimError(f"YAML tag {tag!r} is not allowed in a {what}", where=_where(path, tree, tag_keys),
                         hint="write plain values (numbers, strings, lists, mappings); tags are never "
                              "constructed")
    return text, tree


def _syntax_error(text, exc):
    """(line, message) of a YAML syntax error, with the lines it concerns quoted. The parser notices a
    missing colon or a bad indentation on the line after the mistake, and an unclosed quote at the end: an
    unclosed scalar is reported where it starts, any other error with the line before it quoted too."""
    lines = text.splitlines()

    def quote(number):
        return f"line {number}: `{lines[number - 1].strip()}`" if 0 < number <= len(lines) else f"line {number}"

    problem, context = exc.problem_mark, exc.context_mark
    if context is not None and "scanning" in (exc.context or ""):
        line = context.line + 1
        return line, f"{exc.problem}, {exc.context} that starts at {quote(line)}"
    if problem is None:
        return (context.line + 1 if context else None), exc.context or exc.problem
    line = problem.line + 1
    before = next((n for n in range(line - 1, 0, -1) if lines[n - 1].strip()), None)
    message = f"{exc.problem} ({quote(line)}"
    if before is not None:
        message += f"; the line before, {quote(before)}, may lack a ':' or be indented differently"
    if context is not None and context.line + 1 != line:
        message += f"; {exc.context} at line {context.line + 1}"
    return line, message + ")"


def load(path, overrides=(), parsed=None):
    """Read and validate a scenario file, with `overrides` ('KEY=VALUE' texts of `run --set`, overrides.py)
    written into it first; every problem raises a CosimError with file and line (or the --set).
    `parsed`: (text, round-trip tree) of the file, already in memory (a sweep's case, resolved from its
    base: its tree carries the base's lines, so a caller reloads from the file to point at a problem)."""
    path = Path(path)
    text, tree = parsed or read_mapping(path, "scenario", "units, step, stop", "docs/scenario.md")
    given = apply_overrides(tree, overrides)
    try:
        spec = ScenarioSpec.model_validate(_plain(tree))
    except ValidationError as exc:
        problems = {}                   # where -> message; the last of a union's members says most
        for error in exc.errors()[:8]:
            keys = _error_keys(error["loc"])
            message = error["msg"].removeprefix("Value error, ")
            if error["type"] == "extra_forbidden":
                message = _unknown_key(keys)
            elif error["type"] in _BOUNDS:
                limit = next(iter(error.get("ctx", {}).values()), None)
                message = f"must be {_BOUNDS[error['type']]} {limit}, got {error.get('input')!r}"
            elif error["type"] == "missing":
                message = _missing_key(keys)
                keys = keys[:-1]        # the mapping it is missing from, which has a line
            problems[_where(path, tree, keys, given) if keys else f"{path}:1"] = message
        problems = list(problems.items())
        where, message = problems[0] if len(problems) == 1 else (
            None, "\n".join(f"{w}: {m}" for w, m in problems))
        raise CosimError(message, where=where,
                         hint="see docs/scenario.md for every key and its type") from None
    if spec.stop <= spec.start:
        raise CosimError(f"stop ({spec.stop}) must be after start ({spec.start})",
                         where=_where(path, tree, ("stop",), given), hint="make stop larger than start")
    return Scenario(path, spec, tree, text, given)


_EVENT_TAGS = {kind.keyword for kind in EVENT_KINDS}
_BOUNDS = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<", "less_than_equal": "<="}


def _models_at(keys):
    """The schema models whose fields the mapping at the key path `keys` may hold (a union gives several)."""
    types = [ScenarioSpec]
    for key in keys:
        step = []
        for kind in _flatten(types):
            if isinstance(kind, type) and issubclass(kind, BaseModel):
                if key in kind.model_fields:
                    step.append(kind.model_fields[key].annotation)
            elif typing.get_origin(kind) in (dict, list):
                step.append(typing.get_args(kind)[-1])
        types = step
    return [kind for kind in _flatten(types) if isinstance(kind, type) and issubclass(kind, BaseModel)]


def _flatten(types):
    """Types with unions and Annotated opened into their members."""
    out = []
    for kind in types:
        origin = typing.get_origin(kind)
        if origin is typing.Annotated:
            out += _flatten(typing.get_args(kind)[:1])
        elif origin is typing.Union or origin is types_module.UnionType:
            out += _flatten(typing.get_args(kind))
        else:
            out.append(kind)
    return out


def _unknown_key(keys):
    """'unknown key ...' with a did-you-mean, or the keys the mapping takes."""
    allowed = sorted({name for model in _models_at(keys[:-1]) for name in model.model_fields})
    text = f"unknown key {keys[-1]!r}"
    if keys[-1] in allowed:      # a key of another member of a union (an event of another kind)
        return f"{text} for this kind of entry (it is a key of another kind)"
    close = difflib.get_close_matches(str(keys[-1]), allowed, n=3)
    if close:
        return f"{text}: did you mean {', '.join(map(repr, close))}?"
    return f"{text} (the keys here are: {', '.join(allowed)})" if allowed else text


def _missing_key(keys):
    """'... needs the key ...' with the field's description."""
    fields = [m.model_fields[keys[-1]] for m in _models_at(keys[:-1]) if keys[-1] in m.model_fields]
    description = next((f.description for f in fields if f.description), None)
    text = f"{'the scenario ' if len(keys) == 1 else ''}needs the key {keys[-1]!r}"
    return text + (f" ({description})" if description else "")


def _error_keys(loc):
    """The key path of a pydantic error, without the names pydantic inserts for union members
    ('float', 'function-after[...]') or the event kind's tag after `events.N`."""
    keys = [k for k in loc if isinstance(k, (str, int)) and not _is_tag(k)]
    if len(keys) > 3 and keys[0] == "events" and isinstance(keys[1], int) and keys[2] in _EVENT_TAGS:
        del keys[2]
    return keys


def _is_tag(key):
    """pydantic inserts union member names such as 'float' or 'function-after[...]' into error paths."""
    return isinstance(key, str) and (key in ("int", "float", "bool", "str") or key.startswith("function-"))

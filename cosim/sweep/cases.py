"""The cases of a sweep: each point's values written into a copy of its base scenario, saved as a
scenario file of its own (`python -m cosim run` runs it alone) and checked as a scenario is, with the
error pointed back at the sweep file's line of the axis that set the value.

A case is keyed by a hash of its resolved scenario (without its name and output file) and of the code
of the units it runs (the FMU files, or the sources run in-process), so a re-run finds the cases it
has already done, and a change of the code runs them again.
"""
import copy
import hashlib
import io
import json
from dataclasses import dataclass, field
from pathlib import Path

from ruamel.yaml import YAML

from ..build import DEFAULT_OUT, source_hash
from ..catalog import CATALOG
from ..errors import CosimError
from ..keypaths import assign, scenario_keys
from ..scenario import load
from ..system import build_system
from .axes import Setting, points
from .spec import BASE_KEY

@dataclass
class Case:
    index: int
    key: str                # sha256 of the resolved scenario and its units' code
    name: str
    params: dict            # column -> the value the table shows
    settings: list          # the Settings that made it
    path: Path              # its resolved scenario file
    fmus: dict = field(default_factory=dict)    # unit name -> built-in unit whose FMU it runs
    targets: list = field(default_factory=list)  # (Setting, dotted scenario key path it set), `set:` first
    parsed: tuple = None    # (text, round-trip tree) of its scenario file, as resolve wrote it


def _yaml():
    yaml = YAML(typ="rt", pure=True)
    yaml.width = 120
    return yaml


def _read_tree(path):
    return _yaml().load(Path(path).read_text())


def _code(tree, hashes):
    """{unit: what identifies the code it runs} of a resolved scenario: a built-in's source hash (the
    name of the bundle its FMU carries) and how it runs, or an FMU file's SHA-256; `hashes` caches them."""
    mode = tree["mode"]
    code = {}
    for name, unit in (tree.get("units") or {}).items():
        builtin = unit.get("builtin") if isinstance(unit, dict) else None
        if builtin in CATALOG:
            if builtin not in hashes:
                hashes[builtin] = source_hash(CATALOG[builtin])
            code[name] = f"{mode}:{hashes[builtin]}"
        elif isinstance(unit, dict) and isinstance(unit.get("fmu"), str) and Path(unit["fmu"]).is_file():
            if unit["fmu"] not in hashes:
                hashes[unit["fmu"]] = hashlib.sha256(Path(unit["fmu"]).read_bytes()).hexdigest()
            code[name] = hashes[unit["fmu"]]
    return code


def _key(tree, code):
    plain = json.loads(json.dumps(tree, default=str))
    for drop in ("name", "description"):
        plain.pop(drop, None)
    (plain.get("output") or {}).pop("file", None)
    return hashlib.sha256(json.dumps([plain, code], sort_keys=True).encode()).hexdigest()


def case_mode(tree, cold=False):
    """How a case runs the project's units: as the base scenario says when it says so (`mode:`), else in
    process, where a worker keeps the imports and the compiled kernels from case to case; `cold`: as FMUs
    loaded afresh for every case (the sweep before issue 20)."""
    return "fmu" if cold else tree.get("mode", "in-process")


def resolve(sweep, cold=False):
    """Every case of the sweep with its scenario written to <output>/cases/<key>.yaml (not yet checked
    against its units: `check`); its `mode` written in (case_mode)."""
    folder = sweep.output / "cases"
    folder.mkdir(parents=True, exist_ok=True)
    bases, hashes, cases = {}, {}, []
    for index, settings in enumerate(points(sweep)):
        base = next((s for s in settings if s.key == BASE_KEY), None)
        base_path = (sweep.path.parent / (base.value if base else sweep.spec.base)).resolve()
        if base_path not in bases:
            _check_base(sweep, base, base_path)
            bases[base_path] = _read_tree(base_path)
        tree = copy.deepcopy(bases[base_path])
        fixed = [Setting(("set", k), k, k, v, v) for k, v in sweep.spec.set.items()]
        targets = []
        for setting in fixed + [s for s in settings if s.key != BASE_KEY]:
            def fail(message, hint, setting=setting):
                raise sweep.error(_axis_keys(setting), message, hint=hint or "see docs/sweeps.md for the key paths")
            keys = scenario_keys(tree, setting.key, fail)
            assign(tree, keys, setting.value, fail)
            targets.append((setting, ".".join(map(str, keys))))
        for unit_name, unit in (tree.get("units") or {}).items():
            if isinstance(unit, dict) and unit.get("dcp") is not None:
                raise sweep.error(("base",), f"unit {unit_name!r} is a DCP slave: a sweep cannot run it",
                                  hint="a slave (a device) serves one run at a time; use the unit's FMU or built-in")
            if isinstance(unit, dict) and isinstance(unit.get("fmu"), str):
                unit["fmu"] = str((base_path.parent / unit["fmu"]).resolve())
        tree.pop("name", None)                      # a case is named by its file, as every scenario
        tree["mode"] = case_mode(tree, cold)
        fmus = {name: unit["builtin"] for name, unit in (tree.get("units") or {}).items()
                if isinstance(unit, dict) and unit.get("builtin") in CATALOG and tree["mode"] == "fmu"}
        key = _key(tree, _code(tree, hashes))
        name = f"{sweep.name}_{key[:12]}"
        (tree.get("output") or {}).pop("file", None)
        stream = io.StringIO()
        _yaml().dump(tree, stream)
        path = folder / f"{key}.yaml"
        header = f"# case {index} of sweep {sweep.path}: {_describe(settings)}\n"
        text = header + stream.getvalue()
        if not path.is_file() or path.read_text() != text:
            path.write_text(text)
        params = {s.name: Path(s.value).stem if s.key == BASE_KEY and s.label == s.value else s.label
                  for s in settings}
        cases.append(Case(index, key, name, params, settings, path, fmus, targets, (text, tree)))
    return cases


def _check_base(sweep, setting, path):
    """Load a base scenario once (its own errors name its own file), pointing at the sweep line on failure."""
    keys = setting.keys + ("values",) if setting else ("base",)
    if not path.is_file():
        raise sweep.error(keys, f"the base scenario {str(path)!r} does not exist",
                          hint="give the scenario's path relative to the sweep file")
    try:
        load(path)
    except CosimError as exc:
        raise CosimError(f"the base scenario is not valid: {exc}", where=sweep.where(*keys)) from None


def _describe(settings):
    return ", ".join(f"{s.name} = {s.label}" for s in settings)


def _axis_keys(setting):
    """Where a setting is in the sweep file: its axis' `key`, or its entry under `set:`."""
    return setting.keys + (() if setting.keys[0] == "set" else ("key",))


def check(case, sweep, fmu_dir=DEFAULT_OUT):
    """Check a case's scenario as `python -m cosim check` does; return its warnings. An error names the
    sweep file's line of the axis that set the value (or its base), the case and the resolved file."""
    try:
        try:                   # the tree resolve wrote, not parsed again (8 ms of YAML a case)
            system = build_system(load(case.path, parsed=case.parsed), fmu_dir=fmu_dir)
        except CosimError:     # once more from the file, whose own lines the message then names
            system = build_system(load(case.path), fmu_dir=fmu_dir)
    except CosimError as exc:
        dotted = (exc.where or "").rpartition(": ")[2]
        culprits = [s for s, path in reversed(case.targets)
                    if dotted == path or dotted.startswith(path + ".") or path.startswith(dotted + ".")]
        keys = _axis_keys(culprits[0]) if culprits else next(
            (s.keys + ("values",) for s in case.settings if s.key == BASE_KEY), ("base",))
        raise CosimError(f"case {case.index} ({_describe(case.settings)}): {exc.message}\n  in the resolved "
                         f"scenario {exc.where or case.path}", where=sweep.where(*keys), hint=exc.hint) from None
    for unit in system.units.values():
        unit.terminate()
    return system.warnings

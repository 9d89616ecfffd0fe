"""`run --set KEY=VALUE`: a value written into the scenario before it is checked, as if the file held it.

KEY is a key path of keypaths.py (`stop`, `units.vehicle.parameters.m`, `events[vehicle.payload_mass].value`)
or the short `UNIT.VARIABLE` for a unit of the scenario: the input of that name when the file gives it under
`inputs:`, else a parameter (the system moves a --set parameter that the unit declares as an input under
`inputs:`, system.py). VALUE is read as a YAML value: 1.5, true, bluerov2, [1, 2].
"""
import difflib
import hashlib
import re

from ruamel.yaml import YAML
from ruamel.yaml.error import YAMLError

from .errors import CosimError
from .keypaths import assign, matching, scenario_keys

TOP_LEVEL = ("name", "description", "start", "stop", "step", "mode", "algorithm", "units", "connections",
             "events", "output", "real_time")
MAX_SUFFIX = 80          # characters of overrides in a default output name; longer ones are shortened


def parse(text):
    """(KEY, VALUE) of 'KEY=VALUE', the value read as YAML."""
    key, equals, raw = text.partition("=")
    key = key.strip()
    fail = _failer(text)
    if not equals or not key:
        fail("an override is KEY=VALUE", "e.g. --set controller.K_p[1]=1.5 or --set stop=30")
    if not raw.strip():
        fail(f"no value for {key!r}", f"give a value after '=', e.g. {key}=1.0")
    try:
        value = YAML(typ="safe", pure=True).load(raw)
    except YAMLError as exc:
        fail(f"the value {raw!r} is not a YAML value: {getattr(exc, 'problem', exc)}", "quote it, e.g. 'a b'")
    return key, value


def _failer(text):
    def fail(message, hint=None):
        raise CosimError(message, where=f"command line: --set {text}",
                         hint=hint or "see docs/scenario.md, \"Overrides\"")
    return fail


def key_path(tree, key, fail):
    """The scenario key path of KEY (the module's doc)."""
    first, dot, rest = key.partition(".")
    if first in TOP_LEVEL or first.startswith("events["):
        return scenario_keys(tree, key, fail)
    units = tree.get("units") or {}
    if first in units and dot and rest:
        inputs = (units[first] or {}).get("inputs") or {}
        return ["units", first, "inputs" if rest in inputs else "parameters", rest]
    close = difflib.get_close_matches(first, list(units) + list(TOP_LEVEL), n=3)
    fail(f"{first!r} is neither a unit of the scenario nor one of its keys",
         f"did you mean {', '.join(map(repr, close))}?" if close else
         f"write UNIT.VARIABLE (units: {', '.join(units)}) or a key such as stop, step, units.UNIT.parameters.NAME")


def apply_overrides(tree, texts):
    """Write every 'KEY=VALUE' of `texts` into the scenario tree; {key path (tuple): text} of what was set."""
    given = {}
    for text in texts:
        key, value = parse(text)
        fail = _failer(text)
        keys = key_path(tree, key, fail)
        _drop_covered(tree, keys)
        assign(tree, keys, value, fail)
        given[tuple(keys)] = text
    return given


def _drop_covered(tree, keys):
    """A `*` pattern set on the command line covers the file's own entries it matches (in the file a name
    given in full beats a pattern; on the command line the pattern is the later word)."""
    if len(keys) != 4 or keys[0] != "units" or "*" not in keys[3]:
        return
    section = ((tree.get("units") or {}).get(keys[1]) or {}).get(keys[2])
    if isinstance(section, dict):
        for name in [n for n in matching(keys[3], section) if n != keys[3]]:
            del section[name]


def override_suffix(texts):
    """'__KEY=VALUE__...' for a file name (characters a file name should not hold as '_'), '' for none."""
    texts = list(texts)
    if not texts:
        return ""
    suffix = "__" + "__".join(re.sub(r"[^A-Za-z0-9.=+-]+", "_", text) for text in texts)
    if len(suffix) > MAX_SUFFIX:
        suffix = suffix[:MAX_SUFFIX - 13] + "_" + hashlib.sha256(suffix.encode()).hexdigest()[:12]
    return suffix

"""Key paths into a scenario's YAML tree, as a sweep axis or a `run --set` writes them, and the `*` of a
scenario's variable names.

`units.NAME.parameters.VAR` (VAR may hold dots and brackets), `events.N.KEY` or `events[UNIT.VARIABLE].KEY`
(the one event on that target), `algorithm.type`, `step`, `stop`; `assign` writes a value there.
`matching` gives the names a `*` pattern stands for (`*` is the only special character: names such as
`K_p[1]` hold brackets, which fnmatch would read as a set).
"""
import copy
import difflib
import re

from .events import EVENT_KINDS

_EVENT_TAGS = tuple(kind.keyword for kind in EVENT_KINDS)


def scenario_keys(tree, text, fail):
    """The key path of a scenario key written as text: `units.NAME.parameters.VAR` (VAR may hold dots),
    `events.N.KEY` or `events[UNIT.VARIABLE].KEY` (the one event on that target), `algorithm.type`, `step`."""
    parts = text.split(".")
    if parts[0] == "units" and len(parts) >= 4 and parts[2] in ("parameters", "inputs"):
        return ["units", parts[1], parts[2], ".".join(parts[3:])]
    if text.startswith("events["):
        target, close, rest = text[len("events["):].partition("]")
        if not close or (rest and not rest.startswith(".")):
            fail(f"{text!r}: write `events[UNIT.VARIABLE].KEY`", None)
        events = tree.get("events") or []
        found = [i for i, e in enumerate(events) if isinstance(e, dict) and
                 any(e.get(tag) == target for tag in _EVENT_TAGS)]
        if len(found) != 1:
            targets = sorted({e.get(tag) for e in events if isinstance(e, dict) for tag in _EVENT_TAGS} - {None})
            fail(f"{'no' if not found else len(found)} events of the base scenario target {target!r}",
                 f"the events' targets are: {', '.join(targets) or 'none'}" if not found else
                 "use `events.N.KEY` with the event's index")
        return ["events", found[0]] + [int(p) if p.isdigit() else p for p in rest[1:].split(".") if rest]
    return [int(p) if p.isdigit() else p for p in parts]


def assign(tree, keys, value, fail):
    """Write `value` at the key path `keys` of a scenario tree, creating missing mappings; `fail(message,
    hint)` raises where the path cannot go (an index past a list, a unit the scenario does not have)."""
    node = tree
    for depth, key in enumerate(keys[:-1]):
        if isinstance(node, list):
            if not isinstance(key, int) or not 0 <= key < len(node):
                fail(f"{'.'.join(map(str, keys[:depth]))} has {len(node)} entries; there is no entry {key}", None)
            node = node[key]
            continue
        if not isinstance(node, dict):
            fail(f"{'.'.join(map(str, keys[:depth]))} is not a mapping", None)
        if key not in node:
            if depth == 1 and keys[0] == "units":
                close = difflib.get_close_matches(str(key), list(node), n=3)
                fail(f"the base scenario has no unit {key!r}",
                     f"did you mean {', '.join(map(repr, close))}?" if close else f"its units are: {', '.join(node)}")
            node[key] = {}
        node = node[key]
    last = keys[-1]
    if isinstance(node, list):
        if not isinstance(last, int) or not 0 <= last < len(node):
            fail(f"{'.'.join(map(str, keys[:-1]))} has {len(node)} entries; there is no entry {last}", None)
    elif not isinstance(node, dict):
        fail(f"{'.'.join(map(str, keys[:-1]))} is not a mapping", None)
    node[last] = copy.deepcopy(value)


def matching(pattern, names):
    """The names (in their order) that `pattern` matches whole, `*` standing for any run of characters."""
    regex = re.compile(".*".join(re.escape(part) for part in pattern.split("*")))
    return [name for name in names if regex.fullmatch(str(name))]

"""The events of an OSP scenario file (libcosim's scenario format, JSON, as its scenario_parser reads
it): its `override` actions as `set` events of this master. `export` writes these files."""
import json
import math
from pathlib import Path

from ..errors import CosimError
from ..system import TICKS_PER_SECOND


def read_events(path, start_ticks, units):
    """Our EventSpec dicts from an OSP scenario file (override actions) of a run starting at `start_ticks`."""
    label = str(path)
    try:
        document = json.loads(Path(path).read_text())
    except OSError as exc:
        raise CosimError(f"cannot read the scenario file: {exc.strerror}", where=label) from None
    except UnicodeDecodeError:
        raise CosimError("the scenario file is not UTF-8 text", where=label,
                         hint="an OSP scenario file is JSON text") from None
    except json.JSONDecodeError as exc:
        raise CosimError(f"not valid JSON: {exc.msg}", where=f"{label}:{exc.lineno}",
                         hint="an OSP scenario file is JSON: {\"events\": [{\"time\": ..., ...}]}") from None
    if not isinstance(document, dict) or not isinstance(document.get("events", []), list):
        raise CosimError("an OSP scenario is an object with a list `events`", where=label)
    defaults = document.get("defaults") or {}
    if not isinstance(defaults, dict):
        raise CosimError("`defaults` must be an object {model, variable, action}", where=label)
    return [_override(event, f"{label}: events[{index}]", defaults, start_ticks, units)
            for index, event in enumerate(document.get("events", []))]


def _override(event, where, defaults, start_ticks, units):
    """The `set` EventSpec dict of one override action of an OSP scenario, at start + time."""
    if not isinstance(event, dict):
        raise CosimError("an event is an object {time, model, variable, action, value}", where=where)
    model = event.get("model", defaults.get("model"))
    variable = event.get("variable", defaults.get("variable"))
    action = event.get("action", defaults.get("action"))
    time = event.get("time")
    if model is None or variable is None or action is None or not isinstance(time, (int, float)) \
            or isinstance(time, bool) or not math.isfinite(time):
        raise CosimError("an event needs time, model, variable and action (or their defaults)", where=where)
    if action != "override":
        raise CosimError(f"action {action!r} is not supported: this master takes `override` events",
                         where=where, hint="write the value itself as an override")
    if "value" not in event:
        raise CosimError("an override event needs a value", where=where)
    if model not in units:
        raise CosimError(f"no component named {model!r} in the SSP", where=where,
                         hint=f"the components are: {', '.join(units)}")
    tick = start_ticks + round(time * TICKS_PER_SECOND)
    return {"at": tick / TICKS_PER_SECOND, "set": f"{model}.{variable}", "value": event["value"]}

"""A unit's failure read back onto the scenario: the key of the value that caused it, and the unit's own
message without the FMI wrapper's noise.

A unit that refuses a value at initialisation (a parameter out of its physics, a preset it does not
know) names the variable or the value in its message; `locate` finds the scenario key that set it, so
the error points at the file's line, as every error the master finds itself does.
"""
import re

from .errors import CosimError
from .units import UnitError

# pythonfmu's wrapper of a Python exception: 'Fatal py exception encountered: [call] PyObject_CallMethod\n
# ValueError("message")'
_WRAPPED = re.compile(r"(?s)Fatal py exception encountered:.*?\n?(\w+(?:Error|Exception))\((['\"])(.*)\2\)\s*$")


def unit_message(error):
    """The message of a UnitError as the unit's code wrote it ('ValueError: ...')."""
    match = _WRAPPED.search(error.message)
    return f"{match.group(1)}: {match.group(3)}" if match else error.message


def _mentions(message, text):
    return len(text) > 1 and re.search(rf"(?<!\w){re.escape(text)}(?![\w\[])", message) is not None


def locate(scenario, error):
    """A CosimError at the scenario key whose variable or value the failing unit's message names, or None."""
    if not isinstance(error, UnitError) or error.unit not in scenario.spec.units:
        return None
    message = unit_message(error)
    spec = scenario.spec.units[error.unit]
    for section in ("parameters", "inputs"):
        for name, value in getattr(spec, section).items():
            if "*" in name:
                continue
            if _mentions(message, name) or (isinstance(value, str) and _mentions(message, f"'{value}'")):
                keys = ("units", error.unit, section, name)
                return CosimError(f"unit {error.unit!r} refused it ({error.call}): {message}",
                                  where=scenario.where(*keys), hint="give a value the unit accepts (its message "
                                  f"says which); `python -m cosim info {spec.builtin or error.unit}` lists its "
                                  "variables")
    return None


def initialise(system):
    """Instantiate and initialise every unit of `system` as a run would (no step), then free them; the
    first failure raises, at the scenario key that caused it when the unit's message names one."""
    from .algorithm import make_algorithm
    from .execution import Execution

    execution = Execution(system, make_algorithm(system.scheme))
    try:
        execution.initialise()
    except UnitError as exc:
        located = locate(system.scenario, exc)
        if located is not None:
            raise located from None
        raise CosimError(unit_message(exc), where=exc.where,
                         hint="the unit failed at initialisation: check the values the scenario gives it") from None
    finally:
        for unit in system.units.values():
            unit.terminate()

"""docs/interfaces.md is the contract: it must match the units' declarations exactly; so must the
controllers' parameter table of docs/controller.md, and every parameter name that file uses."""
import itertools
import re

import pytest
from ruamel.yaml import YAML

from cosim.interfaces import PARAMETERS_BEGIN, _split, render, with_parameters
from conftest import ROOT
from fmus.controller.slave import Controller, PidController

CONTROLLER_DOC = ROOT / "docs" / "controller.md"


def test_interfaces_doc_is_current():
    assert (ROOT / "docs" / "interfaces.md").read_text() == render(), \
        "docs/interfaces.md is out of date: run `python -m cosim interfaces`"


def test_the_controller_parameter_table_is_current():
    text = CONTROLLER_DOC.read_text()
    assert PARAMETERS_BEGIN in text and "| `Gamma[1..16,1..6]` |" in text
    assert text == with_parameters(text), "docs/controller.md's parameter table is out of date: run " \
                                          "`python -m cosim interfaces`"


def declared():
    """The parameter names of both controller units."""
    names = set()
    for cls in (Controller, PidController):
        names |= {v["name"] for v in cls(instance_name="t", resources=None).describe() if v["causality"] == "parameter"}
    return names


@pytest.mark.parametrize("cls", [Controller, PidController])
def test_every_parameter_has_a_symbol_and_every_symbol_a_parameter(cls):
    bases = {_split(v["name"])[0] for v in cls(instance_name="t", resources=None).describe()
             if v["causality"] == "parameter"}
    assert set(cls.symbols) == bases


def matches(pattern, names):
    """The names a scenario key matches: `*` stands for anything (docs/scenario.md)."""
    regex = re.compile(".*".join(re.escape(part) for part in pattern.split("*")))
    return {name for name in names if regex.fullmatch(name)}


def expansions(token):
    """The scenario keys a documented name stands for: `K_p[1..6]` the six entries, `Gamma[16,k]` row
    16 with any k (a letter is any index), `supervisor` itself."""
    base, _, index = token.partition("[")
    if not index:
        return [token]
    choices = []
    for part in index.rstrip("]").split(","):
        if re.fullmatch(r"\d+\.\.\d+", part):
            low, high = map(int, part.split(".."))
            choices.append([str(i) for i in range(low, high + 1)])
        else:
            choices.append(["*" if re.fullmatch(r"[a-z]", part) else part])
    return [f"{base}[{','.join(combo)}]" for combo in itertools.product(*choices)]


def test_every_parameter_name_of_the_controller_doc_is_a_scenario_key():
    """Each backquoted name whose base is a controller parameter (`K_p`, `sup_tau_max[k]`, ...) is written
    as a scenario writes it, and every key of the doc's YAML examples names declared parameters."""
    names = declared()
    bases = {_split(name)[0] for name in names}
    text = CONTROLLER_DOC.read_text()
    prose = text[:text.index(PARAMETERS_BEGIN)]
    tokens = [t for t in re.findall(r"`([^`\n]+)`", prose)
              if re.fullmatch(r"\w+(\[[^\]]+\])?", t) and (t.partition("[")[0] in bases or t.startswith("sup_"))]
    assert {"K_p[1..6]", "Gamma[i,k]", "dead_zone[1..6]", "sup_tau_max[1..6]"} <= set(tokens)
    wrong = [t for t in tokens if not all(matches(key, names) for key in expansions(t))]
    assert wrong == []
    blocks = re.findall(r"```yaml\n(.*?)```", text, flags=re.S)
    keys = [key for block in blocks for unit in YAML(typ="safe").load(block)["units"].values()
            for key in unit.get("parameters", {})]
    assert "Gamma[16,*]" in keys
    assert [key for key in keys if not matches(key, names)] == []

"""docs/interfaces.md is the contract: it must match the units' declarations exactly."""
from cosim.interfaces import render
from conftest import ROOT


def test_interfaces_doc_is_current():
    assert (ROOT / "docs" / "interfaces.md").read_text() == render(), \
        "docs/interfaces.md is out of date: run `python -m cosim interfaces`"

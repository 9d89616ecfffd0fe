"""Shared fixtures: the project's FMUs built once per session, and small third-party test FMUs."""
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
FIXTURES = Path(__file__).resolve().parent / "fixtures"


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    """Every catalogue unit built into a fresh folder (checks the build pipeline on the way)."""
    from cosim.build import build_all
    out = tmp_path_factory.mktemp("fmus")
    build_all(out)
    return out


@pytest.fixture(scope="session")
def third_party_fmus(tmp_path_factory):
    """FMUs written in the tests with plain pythonfmu, outside the project's code and build."""
    from pythonfmu.builder import FmuBuilder
    out = tmp_path_factory.mktemp("third_party")
    return {p.stem: FmuBuilder.build_FMU(p, dest=out) for p in FIXTURES.glob("tp_*.py")}


def write_scenario(folder, text, name="scenario.yaml"):
    path = Path(folder) / name
    path.write_text(text)
    return path

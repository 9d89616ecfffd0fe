"""The FMU build pipeline: valid FMUs with units, rebuilt only when their sources change."""
import shutil
import zipfile
from xml.etree import ElementTree

import pytest

from cosim import build, catalog
from cosim.build import build_unit, bundle_name, validate
from cosim.catalog import CATALOG


@pytest.mark.parametrize("name", sorted(CATALOG))
def test_fmu_passes_fmpy_validation_and_declares_units(fmu_dir, name):
    path = build.fmu_path(CATALOG[name], fmu_dir)
    assert validate(path) == []
    root = ElementTree.fromstring(zipfile.ZipFile(path).read("modelDescription.xml"))
    defined = {u.get("name") for u in root.find("UnitDefinitions")}
    reals = [(sv.get("name"), sv.find("Real")) for sv in root.find("ModelVariables")
             if sv.find("Real") is not None]
    assert reals
    for var_name, real in reals:
        assert real.get("unit") in defined, f"{name}.{var_name} has no declared unit"
    for sv in root.find("ModelVariables"):
        assert sv.get("description"), f"{name}.{sv.get('name')} has no description"
        if sv.get("causality") in ("parameter", "input"):
            assert sv[0].get("start") is not None, f"{name}.{sv.get('name')} has no start value"


@pytest.mark.slow
def test_rebuild_only_when_sources_change(tmp_path, monkeypatch):
    root = tmp_path / "fmus"
    shutil.copytree(catalog.FMUS_ROOT, root, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(catalog, "FMUS_ROOT", root)
    monkeypatch.setattr(build, "FMUS_ROOT", root)
    out = tmp_path / "out"
    first = build_unit("vehicle", out)
    assert first.rebuilt
    assert not build_unit("vehicle", out).rebuilt
    old_bundle = bundle_name(CATALOG["vehicle"])
    with open(root / "common" / "kinematics.py", "a") as f:   # a shared module changes too
        f.write("\n# touched\n")
    assert bundle_name(CATALOG["vehicle"]) != old_bundle
    assert build_unit("vehicle", out).rebuilt


def test_bundled_module_names_are_unique_per_unit():
    names = [bundle_name(entry) for entry in CATALOG.values()]
    assert len(set(names)) == len(names)
    assert all(name.startswith(f"uvms_{entry.name}_") for name, entry in zip(names, CATALOG.values()))


@pytest.mark.parametrize("name", sorted(CATALOG))
def test_fmu_runs_alone_in_fmpy_simulate_with_its_defaults(fmu_dir, name):
    import numpy as np
    from fmpy import read_model_description, simulate_fmu

    path = build.fmu_path(CATALOG[name], fmu_dir)
    experiment = read_model_description(str(path)).defaultExperiment
    result = simulate_fmu(str(path))                 # validates the FMU first, then its default experiment
    assert result["time"][-1] == pytest.approx(float(experiment.stopTime))
    values = np.array([list(row)[1:] for row in result], dtype=float)
    assert values.size and np.all(np.isfinite(values))

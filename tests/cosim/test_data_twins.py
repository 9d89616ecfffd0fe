"""The units' data files inside an FMU: the build writes each as a JSON twin (cosim/build.py), the units
read it with the standard library (fmus/common/data_files.py), and the numbers are those the project's
YAML gives in-process, bit for bit."""
import shutil

import numpy as np
import pytest

from cosim.build import _stage, bundle_name, json_twin
from cosim.catalog import CATALOG, FMUS_ROOT
from cosim.errors import CosimError
from fmus.common.data_files import load_plain, own_file
from fmus.common.thruster_bank import load_thruster_data
from fmus.manipulator.data import ArmData, arm_parameters
from fmus.navigation.model import load_preset
from fmus.vehicle.parts import DataFileError, load_parameters, read_yaml, where

DATA_FILES = sorted(FMUS_ROOT.rglob("*.yaml"))


def same_values(a, b):
    """a and b are equal and of the same type at every level (1 and 1.0, or True and 1, would not do)."""
    if type(a) is not type(b):
        return False
    if isinstance(a, dict):
        return list(a) == list(b) and all(same_values(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(same_values(x, y) for x, y in zip(a, b))
    return a == b


@pytest.fixture
def twin(tmp_path):
    """(yaml, json): a copy of a data file and its JSON twin, written as the build writes it."""
    def make(path):
        copy = tmp_path / path.parent.name / path.name
        copy.parent.mkdir(exist_ok=True)
        shutil.copy2(path, copy)
        return path, json_twin(copy)
    return make


def test_every_data_file_has_a_twin_with_the_same_plain_values(twin):
    assert len(DATA_FILES) == 7
    for path in DATA_FILES:
        yaml_path, json_path = twin(path)
        assert not json_path.with_suffix(".yaml").exists()          # the twin replaces the YAML
        assert same_values(load_plain(yaml_path), load_plain(json_path)), path.name


@pytest.mark.parametrize("name", ["bluerov2_heavy.yaml", "bluerov2_heavy_no_arm.yaml", "hinsdale_bluerov2.yaml"])
def test_vehicle_parameters_are_the_same_from_the_twin(twin, name):
    yaml_path, json_path = twin(FMUS_ROOT / "vehicle" / name)
    from_yaml, from_json = load_parameters(yaml_path), load_parameters(json_path)
    assert len(from_yaml) > 300 and from_yaml == from_json


@pytest.mark.parametrize("name", ["alpha5.yaml", "hinsdale_alpha.yaml"])
def test_arm_parameters_are_the_same_from_the_twin(twin, name):
    yaml_path, json_path = twin(FMUS_ROOT / "manipulator" / name)
    from_yaml, from_json = ArmData.from_yaml(yaml_path), ArmData.from_yaml(json_path)
    assert arm_parameters(from_yaml) == arm_parameters(from_json)
    for field in ("cyl_start", "cyl_end", "tool_offset"):      # the data the parameters do not carry
        assert np.array_equal(getattr(from_yaml, field), getattr(from_json, field))


def test_thruster_data_and_sensor_preset_are_the_same_from_the_twin(twin):
    yaml_path, json_path = twin(FMUS_ROOT / "common" / "bluerov2_heavy_thrusters.yaml")
    a, b = load_thruster_data(yaml_path), load_thruster_data(json_path)
    for field in ("positions", "directions", "T_matrix", "table_rpm_thrust"):
        assert np.array_equal(getattr(a, field), getattr(b, field))
    assert (a.characteristic.k_fwd, a.characteristic.k_rev, a.max_rpm_fwd, a.max_rpm_rev, a.tau, a.wn, a.zeta,
            a.default_order) == (b.characteristic.k_fwd, b.characteristic.k_rev, b.max_rpm_fwd, b.max_rpm_rev,
                                 b.tau, b.wn, b.zeta, b.default_order)
    yaml_path, json_path = twin(FMUS_ROOT / "navigation" / "bluerov2_sensors.yaml")
    assert load_preset(yaml_path) == load_preset(json_path)


def test_a_unit_reads_its_twin_where_the_build_left_one(tmp_path):
    data = tmp_path / "d.yaml"
    data.write_text("a: 1\n")
    assert own_file(data) == data
    json_twin(data)
    assert own_file(data) == tmp_path / "d.json" and load_plain(own_file(data)) == {"a": 1}


@pytest.mark.parametrize("name", sorted(CATALOG))
def test_a_staged_bundle_holds_json_data_only(tmp_path, name):
    """What goes into the FMU: no YAML file, a twin for each of the unit's data files."""
    entry = CATALOG[name]
    _, package = _stage(entry, bundle_name(entry), tmp_path)
    assert not list(package.rglob("*.yaml"))
    expected = sorted(p.relative_to(FMUS_ROOT).with_suffix(".json") for folder in entry.source_dirs
                      for p in folder.glob("*.yaml"))
    assert sorted(p.relative_to(package) for p in package.rglob("*.json")) == expected and expected


def test_a_file_json_cannot_hold_exactly_is_refused(tmp_path):
    data = tmp_path / "d.yaml"
    data.write_text("1: one\n")                # an integer key: JSON would make it the string "1"
    with pytest.raises(CosimError, match="does not convert to JSON exactly"):
        json_twin(data)


def test_the_master_keeps_the_line_of_a_yaml_key_the_twin_names_its_path(twin):
    yaml_path, json_path = twin(FMUS_ROOT / "vehicle" / "bluerov2_heavy.yaml")
    (_, tree), (_, plain) = read_yaml(yaml_path), read_yaml(json_path)
    line = yaml_path.read_text().splitlines().index("environment:") + 1
    assert where(yaml_path, tree, ("environment",)) == f"{yaml_path}:{line}: environment"
    assert where(json_path, plain, ("environment",)) == f"{json_path}: environment"
    bad = json_path.with_name("bad.json")
    bad.write_text('{"environment": {"rho": 1000.0, "g": 9.81}, "payload": {}, "parts": {"frame": "XYZ"}}')
    with pytest.raises(DataFileError, match="must be FRD or FLU"):
        load_parameters(bad)

"""A unit's `data: FILE` (the catalogue's data loader) and the trim: `cosim trim`, `initial: trim`."""
import math

import numpy as np
import pytest
from click.testing import CliRunner

from cosim.cli import main
from cosim.errors import CosimError
from cosim.scenario import load
from cosim.system import build_system
from cosim.trim import solve
from fmus.vehicle.parameters import DEFAULT_DATA

HINSDALE = DEFAULT_DATA.with_name("hinsdale_bluerov2.yaml")
ARM = """step: 0.01
stop: 10.0
mode: in-process
algorithm: {type: gauss-seidel}
units:
  vehicle:
    builtin: vehicle_no_arm
VEHICLE_KEYS    inputs: {F_c_*: 0.0, V_c_*: 0.0, payload_mass: 0.0, tau_*: 0.0}
  manipulator:
    builtin: manipulator
    parameters: {object_mass: 0.0}
    inputs: {V_c_*: 0.0, grip: 0.0}
connections:
  - vehicle.* -> manipulator.*
  - manipulator.F_* -> vehicle.F_m_*
  - manipulator.M_m_* -> vehicle.M_m_*
output: {record: [vehicle.*]}
"""


def _scenario(tmp_path, vehicle_keys="", top=""):
    path = tmp_path / "s.yaml"
    path.write_text(top + ARM.replace("VEHICLE_KEYS", vehicle_keys))
    return path


def _trim(path, overrides=()):
    scenario = load(path, overrides)
    system = build_system(scenario, mode="in-process")
    try:
        return solve(scenario, system.units, system.start_values, system.connections), system
    finally:
        for unit in system.units.values():
            unit.terminate()


def test_the_default_vehicle_with_the_stowed_arm_trims_level_in_pitch(tmp_path):
    trim, _ = _trim(_scenario(tmp_path))
    assert trim.stable and trim.arm == "manipulator"
    assert abs(math.degrees(trim.theta)) < 1e-3                  # test_trim's facts: no pitch moment level
    assert abs(math.degrees(trim.phi)) < 0.5                     # the links' y offsets: 0.019 N m of roll
    assert trim.force_ned[2] == pytest.approx(-1.0, abs=1e-4)    # 1 N light (the data's margin)
    assert trim.residual < 1e-10 and trim.heave_velocity < 0.0   # it rises


def test_a_data_file_gives_the_start_values_and_parameters_override_it(tmp_path):
    path = _scenario(tmp_path, f"    data: {HINSDALE}\n    parameters: {{rho: 998.0}}\n")
    _, system = _trim(path)
    values = {var.name: value for var, value in system.start_values["vehicle"]}
    assert values["D_l[1,1]"] == 4.03 and values["M_a[3,3]"] == 14.57 and values["g"] == 9.81
    assert values["rho"] == 998.0                                 # the scenario's own parameter wins


def test_data_file_errors(tmp_path):
    with pytest.raises(CosimError, match="no data file"):
        build_system(load(_scenario(tmp_path, "    data: missing.yaml\n")), mode="in-process")
    bad = tmp_path / "bad.yaml"
    bad.write_text(HINSDALE.read_text().replace("water_weight: 3.24 ", "water_weight: x "))
    with pytest.raises(CosimError) as err:
        build_system(load(_scenario(tmp_path, "    data: bad.yaml\n")), mode="in-process")
    assert str(bad) in err.value.where and "parts.point_masses.0.water_weight" in err.value.where


def test_a_scenario_that_starts_trimmed_stays_there(tmp_path):
    """With the trim's leftover force cancelled by a constant F_c at O' (no moment there), the start is an
    equilibrium: roll and pitch stay within 1e-4 deg over 10 s."""
    from mission import run_mission

    trim, _ = _trim(_scenario(tmp_path, f"    data: {HINSDALE}\n"))
    F_c = "".join(f", F_c_{d}: {float(-f)!r}" for d, f in zip("XYZ", trim.wrench[:3]))
    keys = f"    data: {HINSDALE}\n    initial: trim\n"
    path = _scenario(tmp_path, keys)
    path.write_text(path.read_text().replace("inputs: {F_c_*: 0.0,", "inputs: {F_c_K: 0.0, F_c_M: 0.0, F_c_N: 0.0"
                                             + F_c + ","))
    system = build_system(load(path), mode="in-process")
    values = {var.name: value for var, value in system.start_values["vehicle"]}
    assert values["phi_0"] == trim.phi and values["theta_0"] == trim.theta
    result = run_mission(system, tmp_path / "out.csv", progress=False)
    assert result.complete
    data = np.genfromtxt(tmp_path / "out.csv", delimiter=",", names=True)
    assert np.max(np.abs(np.degrees(data["vehiclephi"] - trim.phi))) < 1e-4
    assert np.max(np.abs(np.degrees(data["vehicletheta"] - trim.theta))) < 1e-4
    assert abs(math.degrees(trim.phi)) > 1.0                      # a real trim, not level


def test_initial_trim_conflicts_with_an_explicit_attitude(tmp_path):
    path = _scenario(tmp_path, "    parameters: {theta_0: 0.1}\n", top="initial: trim\n")
    with pytest.raises(CosimError, match="theta_0 is given"):
        build_system(load(path), mode="in-process")


def test_trim_command(tmp_path):
    result = CliRunner().invoke(main, ["trim", str(_scenario(tmp_path))])
    assert result.exit_code == 0, result.output
    assert "pitch" in result.output and "stable" in result.output
    novehicle = tmp_path / "n.yaml"
    novehicle.write_text("step: 0.01\nstop: 1.0\nunits: {thrusters: {builtin: thrusters}}\n")
    result = CliRunner().invoke(main, ["trim", str(novehicle)])
    assert result.exit_code == 2 and "no built-in vehicle" in result.output


def test_info_prints_the_lumped_vehicle():
    result = CliRunner().invoke(main, ["info", "vehicle_no_arm", "--data", str(HINSDALE)])
    assert result.exit_code == 0, result.output
    assert "lumped about O'" in result.output and "weightCA" in result.output and "15.152792 kg" in result.output

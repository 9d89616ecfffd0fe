"""Units the project did not build: swapped in, mapped by name, converted by unit, or refused clearly."""
import math

import numpy as np
import pytest

from cosim.errors import CosimError
from cosim.scenario import load
from cosim.system import build_system
from mission import run_mission
from conftest import ROOT, write_scenario


def test_a_third_party_thruster_bank_in_rad_per_s_replaces_ours(tmp_path, third_party_fmus):
    scenario = load(ROOT / "scenarios" / "sampling_2p25kg.yaml")
    scenario.spec.stop = 30.0
    scenario.spec.events = []
    scenario.spec.units["thrusters"].builtin = None
    scenario.spec.units["thrusters"].fmu = str(third_party_fmus["tp_thrusters"])
    scenario.spec.output.record = ["reference.*", "vehicle.*", "allocation.n_ref_1", "thrusters.n_1"]
    system = build_system(scenario, mode="in-process")
    rpm = [c for c in system.connections if c.dst == "thrusters" and c.dst_var.name == "n_ref_1"]
    assert len(rpm) == 1 and rpm[0].factor == pytest.approx(2 * math.pi / 60, rel=1e-15)
    result = run_mission(system, tmp_path / "swap.csv")
    assert result.complete, result.error
    assert result.metrics["max_heave_error_m"] < 0.015          # the adaptive loop copes with other drivers
    data = np.array(result.rows)
    n_ref = data[:, result.columns.index("allocation.n_ref_1")]
    n = data[:, result.columns.index("thrusters.n_1")]
    # at the end of the hold phase the reference is nearly constant: the bank's rad/s follow rpm * 2 pi / 60
    assert n[-1] == pytest.approx(n_ref[-1] * 2 * math.pi / 60, abs=0.05 * abs(n[-1]) + 0.5)


SENSOR = """\
step: 0.05
stop: 3.0
algorithm: {{type: gauss-seidel, order: [vehicle, sensor]}}
units:
  vehicle:
    builtin: vehicle
    inputs: {{tau_M: 0.4, tau_Z: 3.0}}
  sensor:
    fmu: {sensor}
connections:
  - {first}
  - vehicle.theta -> sensor.pitch_in
"""


def test_an_fmu_with_other_names_and_units_is_mapped_by_the_scenario(tmp_path, third_party_fmus):
    path = write_scenario(tmp_path, SENSOR.format(sensor=third_party_fmus["tp_sensor"],
                                                  first="vehicle.z -> sensor.depth_in"))
    result = run_mission(build_system(load(path), mode="in-process"), tmp_path / "s.csv")
    assert result.complete, result.error
    data = np.array(result.rows)
    column = result.columns.index
    np.testing.assert_allclose(data[1:, column("sensor.pitch")], np.degrees(data[1:, column("vehicle.theta")]),
                               rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(data[1:, column("sensor.depth")], data[1:, column("vehicle.z")])
    assert abs(data[-1, column("sensor.pitch")]) > 0.1


@pytest.mark.parametrize("first, message", [
    ("vehicle.z -> sensor.pitch_in", "vehicle.z is in 'm' but sensor.pitch_in is in 'deg': the units are not compatible"),
    ("vehicle.z -> sensor.depth", "sensor.depth is an output, not an input"),
    ("vehicle.tau_X -> sensor.depth_in", "vehicle.tau_X is an input, not an output"),
    ("vehicle.z -> sensor.depthin", "unit 'sensor' has no variable 'depthin'"),
    ("vehicle.theta -> sensor.depth_in", "vehicle.theta is in 'rad' but sensor.depth_in is in 'm'"),
])
def test_what_does_not_fit_is_named(tmp_path, third_party_fmus, first, message):
    path = write_scenario(tmp_path, SENSOR.format(sensor=third_party_fmus["tp_sensor"], first=first))
    with pytest.raises(CosimError) as info:
        build_system(load(path), mode="in-process")
    assert message in str(info.value)
    assert f"{path}:11: connections.0" in str(info.value)


COUNTER_LATCH = """
step: 0.1
stop: 0.5
algorithm: {{type: {scheme}, order: [counter, latch]}}
units:
  counter: {{fmu: {counter}}}
  latch: {{fmu: {latch}}}
connections:
  - counter.count -> latch.n
  - counter.even -> latch.flag
output: {{record: [latch.y]}}
"""


@pytest.mark.parametrize("scheme, lag", [("gauss-seidel", 0), ("jacobi", 1)])
def test_integer_and_boolean_connections_between_two_third_party_fmus(tmp_path, third_party_fmus, scheme, lag):
    """Each FMI type crosses with its own call: fmi2GetInteger/SetInteger, fmi2GetBoolean/SetBoolean
    (the latch refuses a value that arrives as a float)."""
    from cosim.runner import run_system
    path = write_scenario(tmp_path, COUNTER_LATCH.format(scheme=scheme, counter=third_party_fmus["tp_counter"],
                                                         latch=third_party_fmus["tp_latch"]))
    system = build_system(load(path))
    assert [(c.src_var.type, c.dst_var.type) for c in system.connections] == [("Integer", "Integer"),
                                                                            ("Boolean", "Boolean")]
    result = run_system(system, tmp_path / "typed.csv")
    assert result.complete, result.error
    # the latch steps from t_k with count = k + 1 - lag and flag = count is even: y = count + 1000 flag
    counts = [k + 1 - lag for k in range(5)]
    assert [row[1] for row in result.rows[1:]] == [float(n + 1000 * (n % 2 == 0)) for n in counts]


def test_a_record_pattern_a_swapped_unit_lacks_is_a_warning_and_for_ours_an_error(third_party_fmus):
    scenario = load(ROOT / "scenarios" / "sampling_2p25kg.yaml")
    scenario.spec.units["thrusters"].builtin = None
    scenario.spec.units["thrusters"].fmu = str(third_party_fmus["tp_thrusters"])
    scenario.spec.output.record = ["vehicle.*", "thrusters.sat_*", "thrusters.n_1"]   # ours has sat_i, theirs not
    system = build_system(scenario, mode="in-process")
    try:
        assert [var.name for unit, var in system.record if unit == "thrusters"] == ["n_1"]
        assert any("no Real variable of unit 'thrusters' (not one of the project's) matches 'thrusters.sat_*': "
                   "left out of the record" in w for w in system.warnings)
    finally:
        for unit in system.units.values():
            unit.terminate()
    scenario = load(ROOT / "scenarios" / "sampling_2p25kg.yaml")
    scenario.spec.output.record = ["vehicle.*", "thrusters.sats_*"]                    # a typo in ours
    with pytest.raises(CosimError, match="no Real variable matches 'thrusters.sats_\\*'"):
        build_system(scenario, mode="in-process")

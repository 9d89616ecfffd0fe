"""Observer / allocator + thrusters + vehicle through the master, as the shipped scenarios run them."""
import numpy as np
import pytest

from cosim.scenario import load
from cosim.system import build_system
from mission import run_mission
from conftest import ROOT
from fmus.common.thruster_bank import load_thruster_data

DOF = "XYZKMN"


def run(name, tmp_path, mode="in-process", fmu_dir=None, record=None):
    scenario = load(ROOT / "scenarios" / f"{name}.yaml")
    if record:
        scenario.spec.output.record = record
    kwargs = {"fmu_dir": fmu_dir} if fmu_dir else {}
    result = run_mission(build_system(scenario, mode=mode, **kwargs), tmp_path / f"{name}_{mode}.csv")
    assert result.complete, result.error
    return result.columns, np.array(result.rows)


def columns(header, data, names):
    return data[:, [header.index(n) for n in names]]


@pytest.mark.parametrize("name", ["thrust_observer", "thrust_allocator"])
def test_fmu_and_in_process_agree(tmp_path, fmu_dir, name):
    h1, a = run(name, tmp_path, "fmu", fmu_dir)
    h2, b = run(name, tmp_path, "in-process")
    assert h1 == h2
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)


def test_observer_follows_the_demand_three_times_better_than_the_allocator(tmp_path):
    record = ["allocation.tau_d_*", "thrusters.tau_*"]
    errors = {}
    for name in ("thrust_observer", "thrust_allocator"):
        header, data = run(name, tmp_path, record=record)
        demand = columns(header, data, [f"allocation.tau_d_{d}" for d in DOF])
        thrust = columns(header, data, [f"thrusters.tau_{d}" for d in DOF])
        errors[name] = np.sqrt(np.mean(np.sum((thrust - demand) ** 2, axis=1)))
        steady = np.abs(thrust[-1] - demand[-1])             # demand constant over the last 4 s
        assert np.all(steady <= 0.005 * np.abs(demand[-1]) + 1e-9), (name, steady, demand[-1])
    assert errors["thrust_observer"] <= errors["thrust_allocator"] / 3, errors


def test_demand_beyond_capacity_saturates_is_reported_and_stays_finite(tmp_path):
    scenario = load(ROOT / "scenarios" / "thrust_observer.yaml")
    for event in scenario.spec.events:
        if event.target == "allocation.tau_d_Z" and event.value is not None:
            event.value *= 100.0                      # -500 N and +250 N: far beyond 4 x 40-51 N
    result = run_mission(build_system(scenario, mode="in-process"), tmp_path / "sat.csv")
    assert result.complete, result.error
    data = np.array(result.rows)
    assert np.all(np.isfinite(data))
    vertical = result.metrics["thrusters.time_saturated_s"]
    assert all(vertical[str(i)] > 5.0 for i in (5, 6, 7, 8))      # the vertical thrusters saturate
    assert result.metrics["thrusters.time_any_saturated_s"] >= vertical["5"] - 1e-9
    # the reference is clipped at the datasheet limits; the underdamped second-order driver may
    # overshoot a clipped reference by at most its peak overshoot of the largest possible swing
    spec = load_thruster_data()
    zeta, n_fwd, n_rev = spec.zeta, spec.max_rpm_fwd, spec.max_rpm_rev
    overshoot = np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2)) * (n_fwd + n_rev)
    n_5 = data[:, result.columns.index("thrusters.n_5")]
    assert n_5.min() >= -n_rev - overshoot and n_5.max() <= n_fwd + overshoot
    assert n_5.min() < -n_rev + 1                                       # it did reach the limit


def test_the_observer_saturates_as_its_scenario_says_and_the_allocator_not_at_all(tmp_path):
    """thrust_observer.yaml's description: thrusters 3 and 4 at their reverse limit for the one step after
    the first demand step (t = 1 s), nothing else; thrust_allocator.yaml's: no saturation."""
    for name, expected in (("thrust_observer", {"3": 0.01, "4": 0.01}), ("thrust_allocator", {})):
        scenario = load(ROOT / "scenarios" / f"{name}.yaml")
        result = run_mission(build_system(scenario, mode="in-process"), tmp_path / f"{name}.csv")
        assert result.complete, result.error
        saturated = {i: t for i, t in result.metrics["thrusters.time_saturated_s"].items() if t > 0.0}
        assert saturated.keys() == expected.keys() and all(abs(saturated[i] - expected[i]) < 1e-9 for i in expected)
        assert ("thrusters 3 and 4 at their reverse limit" if expected else "no thruster saturates") \
            in scenario.spec.description

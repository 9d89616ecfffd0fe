"""The base load cell (load_cell.py) and its use as the measured force F_c of eq (24): its delay in whole
steps, its noise, the slave's output against the wrench it measures, and the controllers' low-pass of F_c."""
import numpy as np
import pytest

from conftest import ROOT
from cosim.runner import run_system
from cosim.scenario import ScenarioSpec, load
from cosim.system import build_system
from fmus.controller.slave import Controller, PidController
from fmus.manipulator.load_cell import LoadCell
from fmus.manipulator.slave import Manipulator

H = 0.01


def test_the_cell_shows_each_sample_its_latency_later_in_whole_steps_and_the_initial_wrench_before():
    cell = LoadCell(latency=0.043)                          # rounds up to 5 steps of 10 ms
    cell.reset(np.full(6, -1.0))
    shown = [cell.sample(H, np.full(6, float(k))).copy() for k in range(1, 21)]
    for k, y in enumerate(shown, start=1):
        np.testing.assert_array_equal(y, np.full(6, float(k - 5) if k > 5 else -1.0))


def test_without_latency_the_cell_shows_the_sample_of_the_same_point():
    cell = LoadCell()
    cell.reset(np.zeros(6))
    np.testing.assert_array_equal(cell.sample(H, np.arange(6.0)), np.arange(6.0))


def test_the_noise_has_the_given_sigma_per_axis_and_a_seed_repeats_it():
    def samples(seed):
        cell = LoadCell(sigma_force=0.5, sigma_moment=0.05, seed=seed)
        cell.reset(np.zeros(6))
        return np.array([cell.sample(H, np.ones(6)).copy() for _ in range(20000)])

    first = samples(3)
    np.testing.assert_allclose(first.mean(axis=0), 1.0, atol=4 * 0.5 / np.sqrt(20000))
    np.testing.assert_allclose(first.std(axis=0), [0.5] * 3 + [0.05] * 3, rtol=0.03)
    np.testing.assert_array_equal(first, samples(3))
    assert not np.array_equal(first, samples(4))


@pytest.mark.parametrize("name, value", [("load_cell_latency", -0.1), ("load_cell_sigma_force", float("nan"))])
def test_a_bad_setting_is_refused_by_name(name, value):
    kwargs = {"load_cell_latency": "latency", "load_cell_sigma_force": "sigma_force"}
    with pytest.raises(ValueError, match=name):
        LoadCell(**{kwargs[name]: value})


def _slave(cls, **parameters):
    slave = cls(instance_name="unit", resources=None)
    vr = {row["name"]: row["vr"] for row in slave.describe()}
    slave.setup_experiment(0.0, 10.0, None)
    slave.enter_initialization_mode()
    for name, value in parameters.items():
        slave.set_real([vr[name]], [value])
    return slave, vr


def test_the_manipulators_measured_wrench_is_its_wrench_delayed_by_the_cells_latency():
    slave, vr = _slave(Manipulator, load_cell_latency=0.03)
    slave.exit_initialization_mode()
    dof = "XYZKMN"
    true, measured = [], []
    q_ref = [vr[f"q_ref_{j}"] for j in range(1, 5)]
    for k in range(60):
        slave.set_real(q_ref, [3.14, 1.35 - 0.01 * k, 2.85, 0.0])   # the arm unfolds: the wrench changes
        assert slave.do_step(k * H, H)
        true.append(slave.get_real([vr[f"F_{d}"] for d in dof]))
        measured.append(slave.get_real([vr[f"F_meas_{d}"] for d in dof]))
    true, measured = np.array(true), np.array(measured)
    assert np.ptp(true[:, 2]) > 0.01                       # the wrench does move
    np.testing.assert_array_equal(measured[3:], true[:-3])


def _step_response(cls, bandwidth):
    slave, vr = _slave(cls, F_c_bandwidth=bandwidth)
    slave.exit_initialization_mode()
    F_c = [vr[f"F_c_{d}"] for d in "XYZKMN"]
    tau = [vr[f"tau_d_{d}"] for d in "XYZKMN"]
    first = slave.get_real(tau)
    out = []
    for k in range(40):
        slave.set_real(F_c, [0.0, 0.0, 10.0, 0.0, 2.0, 0.0])
        assert slave.do_step(k * H, H)
        out.append(slave.get_real(tau))
    return np.array(first), np.array(out)


@pytest.mark.parametrize("cls", [Controller, PidController])
def test_the_measured_force_is_low_passed_from_rest_at_the_given_bandwidth(cls):
    first, out = _step_response(cls, 15.0)
    np.testing.assert_array_equal(first, 0.0)              # at rest, the vehicle on its reference
    k = np.arange(1, 41)
    expected = 1.0 - np.exp(-15.0 * H * k)                  # the sampled first-order filter, from rest
    np.testing.assert_allclose(-out[:, 2], 10.0 * expected, rtol=1e-12)
    np.testing.assert_allclose(-out[:, 4], 2.0 * expected, rtol=1e-12)


@pytest.mark.parametrize("cls", [Controller, PidController])
def test_without_a_bandwidth_the_measured_force_enters_eq_24_as_it_comes(cls):
    _, out = _step_response(cls, 0.0)
    np.testing.assert_array_equal(-out[:, 2], 10.0)


def grasp_run(tmp_path, load_cell):
    """The realistic 2.25 kg arm mission to 82 s, its load cell feeding F_c or not (F_c = 0)."""
    scenario = load(ROOT / "scenarios" / "sampling_2p25kg_arm_load_cell.yaml")
    spec = scenario.spec.model_dump()
    spec["stop"] = 82.0
    if not load_cell:
        spec["connections"] = [c for c in spec["connections"] if "F_meas" not in str(c)]
        spec["units"]["controller"]["inputs"] = {"F_c_*": 0.0}
    spec["output"]["record"] = ["vehicle.z", "vehicle.theta", "reference.z_r", "reference.theta_r", "thrusters.sat_*"]
    scenario.spec = ScenarioSpec.model_validate(spec)
    result = run_system(build_system(scenario, mode="in-process"), tmp_path / f"grasp_{load_cell}.csv")
    assert result.complete, result.error
    rows = np.array(result.rows)
    column = {name: rows[:, i] for i, name in enumerate(result.columns)}
    window = (column["time"] >= 71.0) & (column["time"] <= 81.0)
    saturated = np.column_stack([v for n, v in column.items() if n.startswith("thrusters.sat_")]).max(axis=1)
    heave = column["vehicle.z"] - column["reference.z_r"]                 # the true errors, not the measured
    pitch = column["vehicle.theta"] - column["reference.theta_r"]
    return np.abs(heave[window]).max(), np.degrees(np.abs(pitch[window]).max()), saturated.sum()


@pytest.mark.slow
def test_the_load_cell_holds_a_2p25_kg_grasp_within_issue_18s_bounds_that_the_paper_controller_alone_misses(tmp_path):
    heave, pitch, saturated_steps = grasp_run(tmp_path, load_cell=True)
    assert heave < 0.04 and pitch < 3.0 and saturated_steps == 0      # measured 1.36 cm, 2.74 deg (seed 1)
    heave_alone, pitch_alone, _ = grasp_run(tmp_path, load_cell=False)
    assert pitch_alone > 4.0 and heave_alone > 1.5 * heave            # measured 4.36 cm, 4.47 deg

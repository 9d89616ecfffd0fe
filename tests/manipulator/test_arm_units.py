"""The arm's reference (schedule.py) and the two arm units through the master: the plan's poses and
limits, its errors, the grasp pose against the path, and the FMUs against the in-process units."""
import json

import numpy as np
import pytest

from conftest import ROOT
from cosim.scenario import load
from cosim.system import build_system
from fmus.manipulator.data import ArmData
from fmus.manipulator.kinematics import jaw_ned
from fmus.manipulator.schedule import GRASP_POSE, OBJECT, PEAK_RATE, STOW, ArmPlan
from fmus.manipulator.schedule_slave import TIMES
from fmus.reference.model import SamplingPath
from mission import run_mission

ARM = ArmData.from_yaml()
DEFAULT_TIMES = {name: value for name, value, _ in TIMES} | {"fold_time": 12.0}


def plan(**changes):
    return ArmPlan(ARM, STOW, OBJECT, GRASP_POSE, DEFAULT_TIMES | changes, 0.06)


def test_the_default_grasp_pose_is_the_paths_pause_at_the_grip():
    np.testing.assert_allclose(GRASP_POSE, SamplingPath().evaluate(DEFAULT_TIMES["t_grip"])[0], atol=1e-12)


def test_the_reach_pose_puts_the_jaw_on_the_object_and_the_pre_grasp_pose_above_it():
    p = plan()
    np.testing.assert_allclose(jaw_ned(ARM, p.q_reach, GRASP_POSE), OBJECT, atol=1e-7)
    np.testing.assert_allclose(jaw_ned(ARM, p.q_above, GRASP_POSE), np.array(OBJECT) - [0.0, 0.0, 0.06], atol=1e-7)
    assert np.all(p.q_reach >= ARM.q_min) and np.all(p.q_reach <= ARM.q_max)


def test_the_references_stay_within_the_servos_rate_limit_and_are_continuous():
    p = plan()
    t = np.arange(0.0, 140.0, 0.01)
    q = np.array([p.q_ref(s) for s in t])
    rate = np.abs(np.diff(q, axis=0)) / 0.01
    assert rate.max() <= ARM.rate_limit                 # 1.875 dq / T <= 0.5 rad/s for every move
    assert rate.max() > 0.5 * ARM.rate_limit            # and the moves are not trivially slow
    np.testing.assert_allclose(q[0], STOW)
    np.testing.assert_allclose(q[-1], STOW, atol=1e-12)  # stowed again at the end, with the object
    grip = np.array([p.grip(s) for s in t])
    assert grip[t < 71.0].max() == 0.0 and grip[t >= 71.0].min() == 1.0
    names = [move[0] for move in p.moves]
    assert names == ["unfold", "reach", "lift", "fold"]  # joint E already faces the object: no swing


def test_a_stow_facing_away_swings_joint_e_first():
    p = ArmPlan(ARM, (0.0, 1.35, 2.85, 0.0), OBJECT, GRASP_POSE, DEFAULT_TIMES | {"t_deploy": 38.0}, 0.06)
    names = [move[0] for move in p.moves]
    assert names[0] == "swing out" and names[-1] == "swing back"
    swing = p.moves[0]
    assert np.count_nonzero(swing[4] - swing[3]) == 1   # joint E alone


def test_a_move_faster_than_the_servos_is_refused_with_the_duration_it_needs():
    with pytest.raises(ValueError, match=r"'unfold' move .* above the servos' 0.5 rad/s; give it at least \d+\.\d+ s"):
        plan(unfold_time=2.0)


def test_an_object_out_of_reach_is_refused_naming_the_distance():
    with pytest.raises(ValueError, match="cannot reach"):
        ArmPlan(ARM, STOW, np.array(OBJECT) + [0.0, 0.0, 0.5], GRASP_POSE, DEFAULT_TIMES, 0.06)


def test_a_grip_outside_the_pause_between_reach_and_lift_is_refused():
    with pytest.raises(ValueError, match="grip at 65 s must come after the reach ends"):
        plan(t_grip=65.0)


def test_peak_rate_is_the_quintics_peak():
    tau = np.linspace(0.0, 1.0, 100001)
    assert abs((30.0 * tau ** 2 * (1.0 - tau) ** 2).max() - PEAK_RATE) < 1e-9


def short_arm_run(tmp_path, mode, fmu_dir=None, read_as_dcp=False):
    """14 s of the arm scenario with the arm's moves brought forward: it unfolds, reaches and closes its
    jaws at 10 s where the object is not (the vehicle is far from the pick-up point: a miss), then folds.
    `read_as_dcp`: the arm's outputs read only after its steps, as a DCP slave sends them (no refresh of
    its fed-through outputs at the step's end, cosim/algorithm.py)."""
    scenario = load(ROOT / "scenarios" / "sampling_1kg_arm.yaml")
    scenario.spec.stop = 14.0
    scenario.spec.units["arm_reference"].parameters = {
        "t_deploy": 0.5, "unfold_time": 6.5, "t_reach": 7.5, "reach_time": 2.0, "t_grip": 10.0,
        "t_lift": 10.5, "lift_time": 2.0, "t_stow": 12.6, "fold_time": 6.5}
    system = build_system(scenario, mode=mode, **({"fmu_dir": fmu_dir} if fmu_dir else {}))
    system.units["manipulator"].outputs_follow_inputs = not read_as_dcp
    result = run_mission(system, tmp_path / f"{mode}{'_as_dcp' if read_as_dcp else ''}.csv")
    assert result.complete, result.error
    return result


def test_the_arm_units_as_fmus_equal_the_in_process_units(tmp_path, fmu_dir):
    fmu = short_arm_run(tmp_path, "fmu", fmu_dir)
    inproc = short_arm_run(tmp_path, "in-process")
    assert fmu.columns == inproc.columns
    np.testing.assert_allclose(np.array(fmu.rows), np.array(inproc.rows), rtol=0, atol=1e-12)
    arm = inproc.metrics["manipulator"]["manipulator"]
    assert not arm["grasp_succeeded"] and arm["grasp_misses"] == 1 and arm["grasp_distance_m"] > 1.0
    q2 = np.array(inproc.rows)[:, inproc.columns.index("manipulator.q_2")]
    assert np.ptp(q2) > 0.5                                # the arm did move


ARM_OPEN_LOOP = """
step: 0.01
stop: 10.0
algorithm: {type: jacobi}
units:
  vehicle:
    builtin: vehicle_no_arm
    parameters: {z_0: 5.0}
    inputs: {tau_*: 0.0, F_c_*: 0.0, V_c_*: 0.0, payload_mass: 0.0}
  manipulator:
    builtin: manipulator
    inputs: {V_c_*: 0.0}
  arm_reference:
    builtin: arm_reference
    parameters: {t_deploy: 0.5, unfold_time: 6.5, t_reach: 7.5, reach_time: 2.0, t_grip: 9.6, t_lift: 10.5}
connections:
  - vehicle.* -> manipulator.*
  - arm_reference.* -> manipulator.*
  - manipulator.F_* -> vehicle.F_m_*
  - manipulator.M_m_* -> vehicle.M_m_*
output:
  record: [vehicle.*, manipulator.F_*, manipulator.q_*, manipulator.tau_*]
"""


def test_libcosim_runs_the_arm_and_the_vehicle_from_the_ssp_as_our_jacobi_master(tmp_path, fmu_dir):
    """The vehicle without arm, the arm and its reference exported to SSP and run by libcosim: the arm
    unfolds on the floating vehicle (no thrust) for 10 s; libcosim's trajectories equal ours to the bit."""
    pytest.importorskip("libcosimpy")
    from conftest import write_scenario
    from cosim import ssp
    from cosim.runner import run_system
    from cosim.ssp._libcosim_check import libcosim_step_convention, run_libcosim

    scenario = load(write_scenario(tmp_path, ARM_OPEN_LOOP))
    ssp.export(scenario, tmp_path / "arm.ssp", fmu_dir=fmu_dir)
    system = build_system(scenario, mode="fmu", fmu_dir=fmu_dir)
    libcosim_step_convention(system)
    result = run_system(system, tmp_path / "ours.csv")
    assert result.complete, result.error
    run = run_libcosim(tmp_path / "arm.ssp", result.columns[1:],
                       scenario_json=tmp_path / "arm.scenario.json")
    theirs = np.array([run.columns[c] for c in result.columns[1:]]).T
    mine = np.array(result.rows)[1:, 1:]
    assert mine.shape == theirs.shape == (1000, len(result.columns) - 1)
    np.testing.assert_array_equal(mine, theirs)
    pitch = np.array(result.rows)[:, result.columns.index("vehicle.theta")]
    assert np.ptp(pitch) > 1e-3                     # the arm's motion pitched the vehicle


def test_the_arm_served_over_dcp_gives_the_local_results(serve, tmp_path):
    """Hardware in the loop: the manipulator served as a DCP 1.0 slave (NRT, lockstep) in place of the
    local unit, in the 14 s run above; the CSV is the local one, read as a DCP slave is read, to the byte.
    Its outputs fed through from the vehicle's motion are named as lagging in the sidecar; the local
    run's (refreshed at each step's end) differ in those columns only."""
    from cosim.runner import run_system
    from cosim.scenario import UnitSpec

    served = serve("manipulator")
    local = short_arm_run(tmp_path, "in-process", read_as_dcp=True)
    refreshed = short_arm_run(tmp_path, "in-process")
    scenario = load(ROOT / "scenarios" / "sampling_1kg_arm.yaml")
    scenario.spec.stop = 14.0
    scenario.spec.units["arm_reference"].parameters = {
        "t_deploy": 0.5, "unfold_time": 6.5, "t_reach": 7.5, "reach_time": 2.0, "t_grip": 10.0,
        "t_lift": 10.5, "lift_time": 2.0, "t_stow": 12.6, "fold_time": 6.5}
    spec = scenario.spec.units["manipulator"]
    scenario.spec.units["manipulator"] = UnitSpec(dcp=str(served.dcpx), host="127.0.0.1", port=served.port,
                                                      mode="nrt", inputs=spec.inputs)
    system = build_system(scenario, mode="in-process")
    remote = run_system(system, tmp_path / "dcp.csv")
    assert remote.complete, remote.error
    assert local.output.read_bytes() == (tmp_path / "dcp.csv").read_bytes()
    assert system.units["manipulator"].counters()["lost"] == 0
    lagging = json.loads((tmp_path / "dcp.meta.json").read_text())["lagging_columns"]
    assert {"manipulator.ee_x", "manipulator.F_Z", "manipulator.tau_2"} <= set(lagging)
    rows, fresh = np.array(remote.rows), np.array(refreshed.rows)
    differ = {c for i, c in enumerate(remote.columns) if not np.array_equal(rows[:, i], fresh[:, i])}
    assert differ and differ <= set(lagging)

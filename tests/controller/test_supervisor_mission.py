"""The supervisor in the realistic 1 kg mission when the link slows down: the navigation latency steps
from 50 ms to 150 ms at t = 60 s (its tunable extra_latency, set by an event). Without the supervisor
the adaptive controller loses the vehicle within seconds; with it the run trips within a few seconds of the
step, falls back and holds the heave within issue 18's 5 cm, the pick-up at 71 s included (docs/controller.md,
section 10)."""
import numpy as np
import pytest

from cosim.runner import run_system
from cosim.scenario import ScenarioSpec, load
from cosim.system import build_system
from conftest import ROOT
from fmus.common.thruster_bank import load_thruster_data

pytestmark = pytest.mark.slow          # a minute or more with its fixtures (conftest.py)


def latency_step_run(tmp_path, supervisor):
    scenario = load(ROOT / "scenarios" / "sampling_1kg_realistic.yaml")
    spec = scenario.spec.model_dump()
    spec["stop"] = 80.0
    spec["units"]["controller"]["parameters"]["supervisor"] = supervisor
    spec["units"]["navigation"]["parameters"]["max_extra_latency"] = 0.1
    spec["events"].append({"at": 60.0, "set": "navigation.extra_latency", "value": 0.1})
    spec["output"]["record"] = ["controller.*", "vehicle.z", "vehicle.theta", "reference.z_r", "reference.theta_r",
                                "thrusters.f_*"]
    scenario.spec = ScenarioSpec.model_validate(spec)
    out = tmp_path / f"step_{supervisor}.csv"
    result = run_system(build_system(scenario, mode="in-process"), out)
    assert result.complete, result.error
    rows = np.array(result.rows)
    column = {name: rows[:, i] for i, name in enumerate(result.columns)}
    return column


def test_a_latency_step_to_150_ms_trips_the_supervisor_and_the_run_stays_bounded(tmp_path):
    bare = latency_step_run(tmp_path, False)
    after = bare["time"] > 60.0
    assert np.abs(bare["controller.e_z"][after]).max() > 0.5          # without it: lost
    supervised = latency_step_run(tmp_path, True)
    t, stage = supervised["time"], supervised["controller.supervisor_stage"]
    assert np.all(stage[t <= 60.0] == 0)                                # silent before the step
    tripped = t[np.argmax(stage > 0)]
    assert 60.0 < tripped < 63.0                                        # measured 62.19 s (demand)
    after = t > 60.0
    heave = supervised["vehicle.z"] - supervised["reference.z_r"]
    pitch = np.degrees(supervised["vehicle.theta"] - supervised["reference.theta_r"])
    assert np.abs(heave[after]).max() < 0.05          # measured 4.83 cm at the pick-up, in the fallback
    assert np.abs(pitch[after]).max() < 20.0          # no pitch-over: measured 17.7 deg, in the blend
    forward, reverse = load_thruster_data().thrust_limits
    thrust = np.column_stack([supervised[f"thrusters.f_{i}"] for i in range(1, 9)])
    load = np.where(thrust >= 0.0, thrust / forward, -thrust / reverse)
    assert load.max() < 0.9                           # measured 66 %, the step before the trip (issue 30)


def test_the_summary_names_each_stage_change_with_its_time_and_cause():
    from mission.metrics import compute, describe

    t = np.round(np.arange(0.0, 3.0, 0.01), 2)
    stage = np.where(t < 1.0, 0, np.where(t < 1.5, 1, 2)).astype(float)
    cause = np.where(t < 1.0, 0, np.where(t < 1.5, 2, 3)).astype(float)
    columns = ["time", "controller.supervisor_stage", "controller.supervisor_cause"]
    metrics = compute(columns, np.column_stack([t, stage, cause]).tolist())
    assert [e["stage"] for e in metrics["supervisor"]["changes"]] == ["frozen", "fallback"]
    line = [text for text in describe(metrics) if text.startswith("supervisor:")]
    assert line == ["supervisor: t = 1.00 s frozen (oscillation); t = 1.50 s fallback (error); 1.99 s not adapting"]
    quiet = compute(columns, np.column_stack([t, 0 * stage, 0 * cause]).tolist())
    assert not [text for text in describe(quiet) if text.startswith("supervisor:")]
    detectors = ["controller.supervisor_growth", "controller.supervisor_oscillation", "controller.supervisor_error"]
    off = compute(columns + detectors, np.column_stack([t, 0 * stage, 0 * cause] + [0 * t] * 3).tolist())
    assert not [text for text in describe(off) if text.startswith("supervisor:")]        # off: all detectors 0
    silent = compute(columns + detectors, np.column_stack([t, 0 * stage, 0 * cause, 0.45 * (t > 1), 0.0066 * (t > 1),
                                                           0.19 * (t > 2)]).tolist())
    assert [text for text in describe(silent) if text.startswith("supervisor:")] == [
        "supervisor: never left adapting (detector peaks: growth 0.45 1/s, band energy 0.0066, error 0.19 of its bound)"]

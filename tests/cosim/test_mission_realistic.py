"""A shortened realistic mission in-process: bluerov2 sensors 50 ms late, a beam current, the adaptive
controller in its realistic configuration (docs/robustness.md): tracking stays bounded and precise."""
import numpy as np

from cosim.scenario import load
from cosim.system import build_system
from mission import run_mission
from conftest import ROOT


def test_realistic_mission_tracks_with_latency_noise_and_current(tmp_path):
    scenario = load(ROOT / "scenarios" / "sampling_1kg_realistic.yaml")
    scenario.spec.stop = 40.0                  # commissioning, then 20 s of the approach with pitch -15 deg
    scenario.spec.events = []                  # the pick-up at 71 s lies beyond the shortened run
    result = run_mission(build_system(scenario, mode="in-process"), tmp_path / "realistic.csv")
    assert result.complete, result.error
    m = result.metrics
    assert m["max_heave_error_m"] <= 0.015
    assert m["max_pitch_error_deg"] <= 1.0
    assert m["thrusters.time_any_saturated_s"] == 0.0
    # the current is really there: the vehicle's sway would drift with it without the bias law
    data = np.array(result.rows)
    y = data[:, result.columns.index("vehicle.y")]
    assert np.abs(y[data[:, 0] > 20.0]).max() <= 0.015

"""The master: exchange schemes, integer time, events, recording, FMU versus in-process."""
import csv
import json

import numpy as np
import pytest

from cosim.runner import run_system
from cosim.scenario import load
from cosim.system import build_system
from conftest import ROOT, write_scenario


def run(path, output, mode=None, fmu_dir=None):
    system = build_system(load(path), mode=mode, **({"fmu_dir": fmu_dir} if fmu_dir else {}))
    return run_system(system, output)


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


CHAIN = """
step: 0.1
stop: 1.0
algorithm: {{type: {scheme}, order: [clock, gain]}}
units:
  clock: {{fmu: {clock}}}
  gain: {{fmu: {gain}, parameters: {{k: 3.0}}}}
connections:
  - clock.y -> gain.u
"""


@pytest.mark.parametrize("scheme, delay", [("jacobi", 1), ("gauss-seidel", 0)])
def test_exchange_scheme_delay(tmp_path, third_party_fmus, scheme, delay):
    """Jacobi hands over the source's output at t (one step late), Gauss-Seidel the one at t + h."""
    path = write_scenario(tmp_path, CHAIN.format(scheme=scheme, clock=third_party_fmus["tp_clock"],
                                                 gain=third_party_fmus["tp_gain"]))
    result = run(path, tmp_path / "out.csv")
    header, data = read_csv(result.output)
    t, clock, gain = data[:, 0], data[:, header.index("clock.y")], data[:, header.index("gain.y")]
    np.testing.assert_allclose(clock, t, rtol=0, atol=1e-14)
    expected = 3.0 * np.maximum(t - delay * 0.1, 0.0)
    np.testing.assert_allclose(gain[1:], expected[1:], rtol=0, atol=1e-14)


def test_integer_ticks_land_exactly_on_stop_and_events(tmp_path, third_party_fmus):
    text = CHAIN.format(scheme="gauss-seidel", clock=third_party_fmus["tp_clock"],
                        gain=third_party_fmus["tp_gain"]).replace("step: 0.1\nstop: 1.0", "step: 0.001\nstop: 0.3")
    text += "events:\n  - {at: 0.1, set: gain.k, value: 5.0}\n"
    result = run(write_scenario(tmp_path, text), tmp_path / "out.csv")
    header, data = read_csv(result.output)
    assert len(data) == 301 and data[-1, 0] == 0.3
    k = data[:, header.index("gain.y")] / np.where(data[:, 0] > 0, data[:, 0], 1)
    np.testing.assert_allclose(k[1:101], 3.0)       # steps ending at t <= 0.1 ran with k = 3
    np.testing.assert_allclose(k[101:], 5.0)        # the step from 0.1 on runs with the new value


def test_ramp_event_is_linear_staircase(tmp_path, third_party_fmus):
    text = f"""
step: 0.1
stop: 1.0
units:
  gain: {{fmu: {third_party_fmus["tp_gain"]}, parameters: {{k: 1.0}}}}
events:
  - {{at: 0.2, ramp: gain.u, to: 4.0, duration: 0.4}}
"""
    header, data = read_csv(run(write_scenario(tmp_path, text), tmp_path / "o.csv").output)
    y = data[:, header.index("gain.y")]
    # the input written at t_k acts over [t_k, t_k+1]; the output at t_k+1 shows it
    np.testing.assert_allclose(y, [0, 0, 0, 0, 1, 2, 3, 4, 4, 4, 4], atol=1e-12)


VEHICLE = """
step: 0.05
stop: 20.0
units:
  vehicle:
    builtin: vehicle
    inputs: {tau_X: 10.0, tau_Z: 2.0, tau_N: 0.3}
events:
  - {at: 7.0, set: vehicle.payload_mass, value: 2.25}
"""


def test_fmu_and_in_process_runs_agree(tmp_path, fmu_dir):
    path = write_scenario(tmp_path, VEHICLE)
    fmu = run(path, tmp_path / "fmu.csv", mode="fmu", fmu_dir=fmu_dir)
    inproc = run(path, tmp_path / "inproc.csv", mode="in-process")
    h1, a = read_csv(fmu.output)
    h2, b = read_csv(inproc.output)
    assert h1 == h2 and a.shape == b.shape == (401, 19)       # time, eta, nu, nu_dot
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)
    assert np.ptp(a[:, h1.index("vehicle.psi")]) > 0.1        # the run did something


def test_same_scenario_gives_bit_identical_csv_and_records_provenance(tmp_path, fmu_dir):
    path = write_scenario(tmp_path, VEHICLE)
    first = run(path, tmp_path / "a.csv", fmu_dir=fmu_dir)
    second = run(path, tmp_path / "b.csv", fmu_dir=fmu_dir)
    assert first.output.read_bytes() == second.output.read_bytes()
    meta = json.loads((tmp_path / "a.meta.json").read_text())
    assert meta["complete"] is True and len(meta["scenario_sha256"]) == 64
    assert meta["versions"]["fmpy"] and meta["versions"]["pythonfmu"]


def test_shipped_vehicle_scenario_is_valid():
    system = build_system(load(ROOT / "scenarios" / "vehicle_payload.yaml"), mode="in-process")
    assert [e.tick for e in system.events] == [71 * 10**9]


def test_many_instances_of_our_and_third_party_fmus_in_one_process(fmu_dir, third_party_fmus):
    """pythonfmu FMUs share one interpreter: instances must neither crash nor share state."""
    from cosim.build import fmu_path
    from cosim.catalog import CATALOG
    from cosim.units import FmuUnit

    vehicle_fmu = fmu_path(CATALOG["vehicle"], fmu_dir)
    alive = []
    for i in range(12):
        vehicle = FmuUnit(f"vehicle{i}", vehicle_fmu)
        gain = FmuUnit(f"gain{i}", third_party_fmus["tp_gain"])
        for unit in (vehicle, gain):
            unit.setup(0.0, 1.0)
            unit.enter_initialization()
            unit.exit_initialization()
        vehicle.set_values([vehicle.variables["tau_X"].vr], [float(i)])
        gain.set_values([gain.variables["u"].vr], [float(i)])
        for unit in (vehicle, gain):
            unit.do_step(0.0, 0.5)
        alive.append((vehicle, gain))
    for i, (vehicle, gain) in enumerate(alive):
        assert gain.get_real([gain.variables["y"].vr]) == [2.0 * i]
        u = vehicle.get_real([vehicle.variables["u"].vr])[0]
        if i > 0:
            # surge speed grows with the force: each instance integrated its own input
            assert u > alive[i - 1][0].get_real([vehicle.variables["u"].vr])[0] + 1e-3
    for pair in alive:
        for unit in pair:
            unit.terminate()


def test_in_process_units_share_one_description_and_instantiate_at_setup():
    """An in-process unit's variables are its slave class's, described once (the same as a fresh
    instance's describe()); the slave is created at setup, not when a system is only built to be
    checked; and one unit's variable table is its own (a scenario's `units:` replaces its entries)."""
    import dataclasses

    from cosim.units.base import Variable
    from cosim.units.in_process import InProcessUnit
    from fmus.thrusters.slave import Thrusters

    first, second = InProcessUnit("a", Thrusters), InProcessUnit("b", Thrusters)
    fresh = {row["name"]: Variable.from_description(row)
             for row in Thrusters(instance_name="c", resources=None).describe()}
    assert first.variables == fresh and first._instance is None
    first.variables["n_ref_1"] = dataclasses.replace(first.variables["n_ref_1"], physical_unit="rad/s")
    assert second.variables["n_ref_1"].physical_unit == "rpm"
    first.setup(0.0, 1.0)
    assert first._instance is not None and first._instance.instance_name == "a" and second._instance is None
    first.terminate()

"""A unit behind a socket (the hardware-in-the-loop path) gives the same run as the unit in-process."""
import threading

import numpy as np

from cosim.catalog import CATALOG
from cosim.runner import run_system
from cosim.remote import serve
from cosim.scenario import load
from cosim.system import build_system
from conftest import ROOT, write_scenario
from fmus.vehicle.slave import Vehicle


def served_vehicle():
    """A vehicle served on a free loopback port in a thread; returns the port."""
    ports = []
    ready = threading.Event()
    thread = threading.Thread(target=serve, daemon=True, args=(Vehicle(instance_name="hw", resources=None), 0),
                              kwargs={"ready": lambda port: (ports.append(port), ready.set())})
    thread.start()
    assert ready.wait(5.0)
    return ports[0], thread


def test_remote_vehicle_matches_in_process(tmp_path):
    assert "vehicle" in CATALOG
    text = (ROOT / "scenarios" / "vehicle_payload.yaml").read_text().replace("stop: 100.0", "stop: 5.0") \
        .replace("at: 71.0", "at: 2.0")
    path = write_scenario(tmp_path, text)
    local = run_system(build_system(load(path), mode="in-process"), tmp_path / "local.csv")
    port, thread = served_vehicle()
    remote_text = text.replace("builtin: vehicle", f"remote: 127.0.0.1:{port}")
    remote_path = write_scenario(tmp_path, remote_text, "remote.yaml")
    remote = run_system(build_system(load(remote_path), mode="in-process"), tmp_path / "remote.csv")
    thread.join(5.0)
    assert local.complete and remote.complete, (local.error, remote.error)
    np.testing.assert_array_equal(np.array(local.rows), np.array(remote.rows))


def test_unreachable_remote_unit_is_a_clear_error(tmp_path):
    import pytest
    from cosim.errors import CosimError
    path = write_scenario(tmp_path, "step: 0.1\nstop: 1.0\nunits:\n  hw:\n    remote: 127.0.0.1:9\n")
    with pytest.raises(CosimError, match=r":5: units.hw.remote: cannot reach the remote unit at '127.0.0.1:9'"):
        build_system(load(path))

"""A DCP slave serving one of our units in a thread on a free loopback port, stopped after the test."""
import threading

import pytest

from cosim.dcp import dcpx
from cosim.dcp.commands import unit_factory
from cosim.dcp.slave import DcpSlave


class Served:
    def __init__(self, slave, dcpx_path, thread, lines):
        self.slave, self.dcpx, self.thread, self.lines = slave, dcpx_path, thread, lines

    @property
    def port(self):
        return self.slave.port


@pytest.fixture
def serve(tmp_path):
    """serve(unit="thrusters", slave_class=DcpSlave, **options) -> Served."""
    started = []

    def start(unit="thrusters", slave_class=DcpSlave, **options):
        make = unit_factory(unit)
        desc = dcpx.describe_unit(make(), "127.0.0.1", 0, 0.01)
        lines = []
        slave = slave_class(make, desc, "127.0.0.1", 0, log=lines.append, **options)
        desc.port = slave.port
        path = dcpx.write(desc, tmp_path / f"{unit}.dcpx")
        thread = threading.Thread(target=slave.serve_forever, daemon=True)
        thread.start()
        started.append(Served(slave, path, thread, lines))
        return started[-1]

    yield start
    for served in started:
        served.slave.stop()
        served.thread.join(2.0)
        served.slave.close()

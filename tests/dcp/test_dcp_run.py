"""Runs through DCP: a served thruster bank in NRT gives the local results to the bit; a silent slave
ends in the scenario's policy; the SRT watchdog puts the bank in its safe state; clear errors."""
import signal
import time
from pathlib import Path

import pytest

from cosim.dcp.master import DcpUnit
from cosim.dcp import pdu as P
from cosim.dcp.pdu import PduType, State
from cosim.dcp.slave import DcpSlave
from cosim.errors import CosimError
from cosim.runner import run_system
from cosim.scenario import load
from cosim.system import build_system
from cosim.units import UnitError

ROOT = Path(__file__).resolve().parents[2]


def write_scenario(folder, text, name):
    path = Path(folder) / name
    path.write_text(text)
    return path


def dcp_variant(served, tmp_path, **keys):
    """scenarios/thrust_observer_dcp.yaml pointing at the served slave."""
    text = (ROOT / "scenarios" / "thrust_observer_dcp.yaml").read_text()
    text = text.replace("dcp: ../build/thrusters.dcpx", f"dcp: {served.dcpx}").replace("port: 5555",
                                                                                 f"port: {served.port}")
    for key, value in keys.items():
        if f"    {key}: " in text:
            text = "\n".join(f"    {key}: {value}" if line.startswith(f"    {key}: ") else line
                             for line in text.split("\n"))
        else:
            text = text.replace("    mode: nrt\n", f"    mode: nrt\n    {key}: {value}\n")
    return write_scenario(tmp_path, text, "dcp.yaml")


def test_served_thruster_bank_gives_the_local_results(serve, tmp_path):
    served = serve()
    local = run_system(build_system(load(ROOT / "scenarios" / "thrust_observer.yaml"), mode="in-process"),
                       tmp_path / "local.csv")
    system = build_system(load(dcp_variant(served, tmp_path)), mode="in-process")
    remote = run_system(system, tmp_path / "dcp.csv")
    assert local.complete and remote.complete, (local.error, remote.error)
    assert (tmp_path / "local.csv").read_bytes() == (tmp_path / "dcp.csv").read_bytes()
    counts = system.units["thrusters"].counters()
    assert counts["steps"] == 2000 and counts["lost"] == counts["silent"] == counts["nacks"] == 0
    assert counts["unsolicited"] == 0                         # every output answered an STC_send_outputs
    assert served.slave.state == State.ALIVE                  # stopped and deregistered at the end


class SendsOnSynchronized(DcpSlave):
    """Also sends its outputs, unasked, when STC_run takes it to SYNCHRONIZED (what our slave did before)."""

    def _notify(self, state):
        if state == State.SYNCHRONIZED:
            self._send_outputs(P.Scope.RUN_NON_REAL_TIME)
        super()._notify(state)


def test_an_output_pdu_nobody_asked_for_is_counted_and_not_used(serve, tmp_path):
    """NRT outputs answer STC_send_outputs (DCP 1.0, DCPLib's slave): one more is counted and dropped,
    so that a slave which sends it leaves the run as it is."""
    local = run_system(build_system(load(ROOT / "scenarios" / "thrust_observer.yaml"), mode="in-process"),
                       tmp_path / "local.csv")
    system = build_system(load(dcp_variant(serve(slave_class=SendsOnSynchronized), tmp_path)), mode="in-process")
    remote = run_system(system, tmp_path / "dcp.csv")
    assert local.complete and remote.complete, (local.error, remote.error)
    assert system.units["thrusters"].counters()["unsolicited"] == 1
    assert (tmp_path / "local.csv").read_bytes() == (tmp_path / "dcp.csv").read_bytes()


class GoesSilent(DcpSlave):
    """Answers nothing after its 20th STC_do_step."""
    steps = 0

    def handle(self, data, sender):
        if self.steps >= 20:
            return
        if data[:1] == bytes([PduType.STC_do_step]):
            self.steps += 1
        super().handle(data, sender)


def test_silent_slave_ends_in_the_error_policy(serve, tmp_path):
    served = serve(slave_class=GoesSilent)
    system = build_system(load(dcp_variant(served, tmp_path, deadline_steps=5, hold_steps=1)), mode="in-process")
    started = time.monotonic()
    result = run_system(system, tmp_path / "dcp.csv")
    assert not result.complete and isinstance(result.error, UnitError)
    assert result.error.unit == "thrusters" and result.error.time == pytest.approx(0.19)  # its 20th step never completes
    assert "is silent: no answer within 2 deadline(s) of 0.05 s (hold_steps 1)" in str(result.error)
    assert time.monotonic() - started < 20
    assert system.units["thrusters"].counters()["silent"] == 2


def test_unreachable_slave_and_bad_dcpx_are_clear_errors(serve, tmp_path):
    served = serve()
    port = served.port
    served.slave.stop()
    served.thread.join(2.0)
    served.slave.close()
    path = dcp_variant(served, tmp_path)
    with pytest.raises(CosimError, match=rf"dcp.yaml:\d+: units.thrusters.dcp: no DCP slave answers at "
                                         rf"127.0.0.1:{port}"):
        build_system(load(path), mode="in-process")
    Path(served.dcpx).write_text("<dcpSlaveDescription><OpMode>")
    with pytest.raises(CosimError, match=r"units.thrusters.dcp: .*thrusters.dcpx:1: the DCP slave description "
                                         r"is not well-formed XML"):
        build_system(load(path), mode="in-process")
    text = path.read_text().replace("    mode: nrt\n", "    mode: nrt\n    baud: 9600\n")
    with pytest.raises(CosimError, match=r"units.thrusters.baud: unknown key 'baud' \(the keys here are: .*dcp"):
        load(write_scenario(tmp_path, text, "extra.yaml"))
    text = path.read_text().replace("    dcp: ", "    builtin: thrusters\n    dcp: ")
    with pytest.raises(CosimError, match=r"units.thrusters: give exactly one of"):
        load(write_scenario(tmp_path, text, "two.yaml"))


def test_unknown_variable_of_a_dcp_unit_is_named(serve, tmp_path):
    served = serve()
    text = dcp_variant(served, tmp_path).read_text().replace("thrusters.tau_* -> vehicle.tau_*",
                                                            "thrusters.torque_X -> vehicle.tau_X")
    with pytest.raises(CosimError, match=r"unit 'thrusters' has no variable 'torque_X'"):
        build_system(load(write_scenario(tmp_path, text, "unknown.yaml")), mode="in-process")


def srt_unit(served, port=None, **options):
    unit = DcpUnit("thrusters", served.dcpx, 0.01, port=port or served.port, mode="srt", **options)
    unit.setup(0.0, None)
    unit.enter_initialization()
    unit.setter("Real")([unit.variables["n_ref_1"].vr], [1500.0])
    unit.exit_initialization()
    return unit


@pytest.mark.timing
def test_srt_holds_the_latest_outputs_and_the_watchdog_fires(serve):
    served = serve(watchdog=0.2)
    unit = srt_unit(served, hold_steps=1000)
    read = unit.real_reader([unit.variables["n_1"].vr])
    try:
        for k in range(30):
            unit.do_step(k * 0.01, 0.01)
            time.sleep(0.01)
        assert read()[0] > 0                                  # the bank spins up on its own clock
        counts = unit.counters()
        assert counts["outputs_received"] > 5 and counts["lost"] == counts["duplicated"] == 0
        deadline = time.monotonic() + 5.0                     # the master goes quiet
        while served.slave.counters.watchdog == 0 and time.monotonic() < deadline:
            time.sleep(0.02)
        assert served.slave.counters.watchdog == 1
        assert any("WATCHDOG" in line and "n_ref_1 = 0" in line for line in served.lines), served.lines
        with pytest.raises(UnitError, match="went to ERROR_RESOLVED"):
            unit.do_step(0.3, 0.01)
        spinning = served.slave.unit.real_reader([unit.variables["n_1"].vr])
        first = spinning()[0]
        time.sleep(0.1)
        assert spinning()[0] < first                          # commands zero: the drivers spin down
    finally:
        unit.terminate()


@pytest.mark.timing
def test_an_srt_run_goes_on_after_a_master_stall_instead_of_a_burst_that_looks_silent(serve_process):
    """A 0.5 s stall of the paced master (shorter than the slave's watchdog): the pacer re-synchronises
    (cosim/pacing.py), the master steps at its period again, the slave's outputs keep coming, and the run
    does not stop on 'no outputs for N steps' (a burst of 50 catch-up steps within a few ms would see no
    new output for more than hold_steps: the slave sends one per 10 ms)."""
    from cosim.pacing import Pacer, RealTime

    served = serve_process(watchdog=2.0)
    unit = srt_unit(served, hold_steps=1000)
    pacer = Pacer(RealTime(), 0.01, 120)
    try:
        k0 = 0
        while unit.counters()["outputs_received"] < 5 and k0 < 500:   # the slave's first periods (warm-up)
            unit.do_step(k0 * 0.01, 0.01)
            time.sleep(0.01)
            k0 += 1
        unit.hold_steps = 10                          # from here on, 10 steps without an output stop the run
        for k in range(120):
            pacer.begin()
            unit.do_step((k0 + k) * 0.01, 0.01)
            if k == 40:
                time.sleep(0.5)                               # the master stalls
            pacer.end(k * 0.01)
        counts = unit.counters()
        assert pacer.resyncs == 1 and pacer.lateness[42:].max() < 0.02
        assert counts["outputs_received"] > 60
    finally:
        unit.terminate()


@pytest.mark.timing
def test_srt_outputs_are_timed_by_their_arrival_and_a_master_stall_is_no_burst(serve_process):
    """In SRT the master times the slave's outputs by the kernel's arrival stamps: about one per 10 ms
    period, the sample a step uses about a step old. After the master sleeps 0.3 s between two steps,
    the next step reads some 30 outputs at once, but they arrived 10 ms apart: no burst of them (the slave's
own sender, on a loaded machine, may bunch two or three). Once the slave
    stops sending, a max_age_steps of 5 counts the step that used a stale sample."""
    served = serve_process(watchdog=2.0)
    unit = srt_unit(served, hold_steps=1000)
    unit.max_age_steps = 5.0
    try:
        for k in range(60):
            unit.do_step(k * 0.01, 0.01)
            time.sleep(0.01)
        counts = unit.counters()
        assert 0.008 < counts["arrival_interval_s"]["median"] < 0.012
        assert counts["sample_age_steps"]["median"] < 2.0
        bursts, received = counts["bursts"], counts["outputs_received"]
        time.sleep(0.3)                                       # the master stalls; the slave goes on sending
        unit.do_step(0.6, 0.01)
        counts = unit.counters()
        read = counts["outputs_received"] - received
        # timed by the read, all ~30 would be one bunch; by the kernel's stamps, at most the slave's own
        # hiccup on a loaded machine (its sender thread late by a period: two or three bunched) is seen
        assert read >= 20 and counts["bursts"] - bursts <= 1 and counts["max_burst"] < read / 4
        served.process.send_signal(signal.SIGSTOP)            # the slave stops sending (its port stays
        time.sleep(0.05)                                      # open): samples age
        unit.do_step(0.61, 0.01)
        aged = unit.counters()["aged"]                        # (the slave's first periods may count)
        time.sleep(0.1)
        unit.do_step(0.62, 0.01)
        assert unit.counters()["aged"] == aged + 1 and unit.counters()["sample_age_steps"]["max"] > 5
    finally:
        served.process.send_signal(signal.SIGCONT)
        unit.terminate()


def paced_steps(unit, steps, start=0):
    """`steps` SRT steps of 10 ms at the wall clock's pace, from step `start`."""
    from cosim.pacing import Pacer, RealTime

    pacer = Pacer(RealTime(), 0.01, steps)
    for k in range(steps):
        pacer.begin()
        unit.do_step((start + k) * 0.01, 0.01)
        pacer.end(k * 0.01)


@pytest.mark.timing
def test_an_srt_link_that_bursts_is_flagged_and_ends_the_run_under_timing_stop(serve):
    """The fault proxy lets the slave's outputs through only every 100 ms: they arrive ten at a time
    (DCPLib's SRT loop on a loaded machine did so); every step that finds one counts as a burst of about
    10 and, with `timing: stop`, the first such step after start-up ends the run, naming the unit, the
    time and the burst."""
    from cosim.dcp.proxy import UdpProxy

    served = serve(watchdog=2.0)
    with UdpProxy(("127.0.0.1", served.port), dcp=True, burst=0.1) as proxy:
        unit = srt_unit(served, port=proxy.address[1], hold_steps=1000)
        try:
            paced_steps(unit, 100)
            counts = unit.counters()
            assert 5 <= counts["bursts"] <= 12 and counts["max_burst"] >= 8     # ten per 100 ms (more at start-up)
            assert counts["arrival_interval_s"]["median"] < 0.0025 and counts["arrival_interval_s"]["max"] > 0.08
            unit.timing = "stop"
            with pytest.raises(UnitError, match=r"the real-time link to the DCP slave at .* slipped: \d+ outputs "
                                                r"arrived in a burst .*the run stopped \(timing: stop\)") as error:
                paced_steps(unit, 30, start=100)
            assert error.value.unit == "thrusters" and 1.0 <= error.value.time < 1.3
        finally:
            unit.terminate()


@pytest.mark.slow
def test_an_srt_link_that_lags_is_flagged_and_ends_the_run_under_timing_stop(serve):
    """The proxy delays every datagram by 80 ms: the slave's outputs are 8-9 steps old when a step uses
    them; with max_age_steps 5 every settled step counts as aged, and under `timing: stop` the first one
    ends the run with the age in the message."""
    from cosim.dcp.proxy import UdpProxy

    served = serve(watchdog=2.0)
    with UdpProxy(("127.0.0.1", served.port), dcp=True, delay=0.08) as proxy:
        unit = srt_unit(served, port=proxy.address[1], hold_steps=1000, max_age_steps=5.0)
        try:
            paced_steps(unit, 60)
            counts = unit.counters()
            assert counts["aged"] >= 40 and 7.5 < counts["sample_age_steps"]["median"] < 11
            assert counts["max_burst"] <= 3                   # steady, only late (a thread catching up may pair)
            unit.timing = "stop"
            with pytest.raises(UnitError, match=r"slipped: its newest outputs are \d+\.\d steps old "
                                                r"\(max_age_steps 5\)") as error:
                paced_steps(unit, 5, start=60)
            assert error.value.time == pytest.approx(0.6)
        finally:
            unit.terminate()

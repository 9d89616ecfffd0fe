"""The fault-injection proxy between two plain UDP sockets (loopback): what arrives matches what it says
it injected, in both directions, and its delay shifts arrival; between our DCP master and slave, the
data PDUs take it both ways."""
import socket
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from cosim.dcp.proxy import UdpProxy
from cosim.runner import run_system
from cosim.scenario import load
from cosim.system import build_system

ROOT = Path(__file__).resolve().parents[2]

SEQ = struct.Struct("<Id")          # sequence number, send time (perf_counter)


def udp_socket():
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
    sock.bind(("127.0.0.1", 0))
    sock.settimeout(0.2)
    return sock


class Reader(threading.Thread):
    """Receives on `sock` until stopped and silent; echoes each datagram with a number of its own if `echo`."""

    def __init__(self, sock, echo=False):
        super().__init__(daemon=True)
        self.sock, self.echo = sock, echo
        self.arrived = []                  # (sequence number, send time, arrival time)
        self.stop = threading.Event()

    def run(self):
        while True:
            try:
                data, sender = self.sock.recvfrom(64)
            except socket.timeout:
                if self.stop.is_set():
                    return
                continue
            seq, sent = SEQ.unpack(data)
            self.arrived.append((seq, sent, time.perf_counter()))
            if self.echo:
                self.sock.sendto(SEQ.pack(len(self.arrived) - 1, time.perf_counter()), sender)


def exchange(proxy, master, slave, count, spacing=0.0002):
    """Send `count` numbered datagrams from `master` through `proxy`; the slave echoes each it gets.
    Returns the master's and the slave's Readers once everything received has been sent on."""
    readers = Reader(master), Reader(slave, echo=True)
    for reader in readers:
        reader.start()
    with proxy:
        for seq in range(count):
            master.sendto(SEQ.pack(seq, time.perf_counter()), proxy.address)
            time.sleep(spacing)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            counts = proxy.counts
            if (counts["to_slave"]["received"] == count
                    and counts["to_slave"]["sent"] == len(readers[1].arrived)
                    and counts["to_master"]["received"] == len(readers[1].arrived)
                    and all(c["received"] == c["lost"] + c["sent"] - c["duplicated"] for c in counts.values())):
                break
            time.sleep(0.05)
    for reader in readers:
        reader.stop.set()
        reader.join()
    return readers


def out_of_order(seqs):
    """How many datagrams arrived (first copy) after one with a higher number."""
    highest, late, seen = -1, 0, set()
    for seq in seqs:
        if seq in seen:
            continue
        seen.add(seq)
        late += seq < highest
        highest = max(highest, seq)
    return late


def test_what_arrives_is_exactly_what_the_proxy_says_it_injected_in_both_directions():
    master, slave = udp_socket(), udp_socket()
    proxy = UdpProxy(slave.getsockname(), loss=0.05, duplicate=0.05, reorder=0.05, seed=7)
    count = 1500
    to_master, to_slave = exchange(proxy, master, slave, count)
    counts = proxy.counts
    for direction, reader, sent in (("to_slave", to_slave, count), ("to_master", to_master, len(to_slave.arrived))):
        c, seqs = counts[direction], [seq for seq, _, _ in reader.arrived]
        assert c["received"] == sent
        assert c["sent"] == len(seqs)                                  # nothing else lost on loopback
        assert c["lost"] == sent - len(set(seqs))
        assert c["duplicated"] == len(seqs) - len(set(seqs))
        assert c["reordered"] == out_of_order(seqs)
        # each fault was drawn about 5 % of the time (1500 draws: 3 sigma is about 1.7 %)
        for fault in ("lost", "duplicated", "reordered"):
            assert 0.025 * sent < c[fault] < 0.08 * sent, (direction, fault, c)
    master.close()
    slave.close()


def test_the_same_seed_injects_the_same_faults():
    results = []
    for _ in range(2):
        master, slave = udp_socket(), udp_socket()
        proxy = UdpProxy(slave.getsockname(), loss=0.1, duplicate=0.1, seed=3)
        _, to_slave = exchange(proxy, master, slave, 300)
        results.append(sorted(seq for seq, _, _ in to_slave.arrived))
        master.close()
        slave.close()
    assert results[0] == results[1] and len(set(results[0])) < 300


def test_the_delay_shifts_arrival_and_the_jitter_stays_within_its_bound():
    latencies = {}
    for delay in (0.0, 0.04):
        master, slave = udp_socket(), udp_socket()
        proxy = UdpProxy(slave.getsockname(), delay=delay, jitter=0.01, seed=1)
        _, to_slave = exchange(proxy, master, slave, 20, spacing=0.01)
        latencies[delay] = sorted(arrival - sent for _, sent, arrival in to_slave.arrived)
        assert len(latencies[delay]) == 20
        master.close()
        slave.close()
    assert min(latencies[0.04]) >= 0.04                     # never earlier than the fixed delay
    shift = latencies[0.04][10] - latencies[0.0][10]        # medians
    assert 0.03 < shift < 0.06


def test_a_burst_period_sends_what_is_due_in_groups_at_its_multiples():
    """burst 50 ms, a datagram every 10 ms: each leaves at the first multiple of 50 ms (of the proxy's
    clock, perf_counter) after it came, so they arrive in about six groups of about five, each just
    after a multiple, none earlier than sent."""
    master, slave = udp_socket(), udp_socket()
    proxy = UdpProxy(slave.getsockname(), burst=0.05, seed=1)
    _, to_slave = exchange(proxy, master, slave, 30, spacing=0.01)
    master.close()
    slave.close()
    arrivals = np.array(sorted(arrival for _, _, arrival in to_slave.arrived))
    assert len(arrivals) == 30
    late = np.mod(arrivals, 0.05)                            # after the multiple it left at
    assert np.median(late) < 0.005 and np.mean(late < 0.02) >= 0.9
    groups = np.unique(np.floor(arrivals / 0.05))
    assert 5 <= len(groups) <= 8                             # 0.3 s of sending
    assert min(arrival - sent for _, sent, arrival in to_slave.arrived) >= 0


@pytest.mark.parametrize("args, message", [
    (["--listen", "0", "--to", "127.0.0.1:9", "--loss", "2"], "'2' is not a probability in [0, 1]"),
    (["--listen", "0", "--to", "nowhere"], "'nowhere' is not a port number"),
    (["--listen", "0", "--to", "127.0.0.1:9", "--delay-ms", "-1"], "'-1' is not a time in [0, 60000] ms"),
    (["--listen", "0", "--to", "no.such.host.invalid:9"], "error: unknown host 'no.such.host.invalid'"),
])
def test_the_command_line_refuses_bad_options_clearly(args, message):
    done = subprocess.run([sys.executable, "-m", "cosim.dcp.proxy", *args], capture_output=True, text=True,
                          timeout=30)
    assert done.returncode == 2 and message in done.stderr and "Traceback" not in done.stderr


def test_the_api_refuses_a_bad_probability():
    with pytest.raises(ValueError, match="loss is a probability in"):
        UdpProxy(("127.0.0.1", 9), loss=-0.1)


def shortened(path, stop=3.0):
    """The scenario at `path` stopped at `stop` s, without its later events."""
    lines = path.read_text().replace("stop: 20.0", f"stop: {stop}").split("\n")
    return "\n".join(line for line in lines if not line.startswith("  - {at: ")
                     or float(line.split("at: ")[1].split(",")[0]) < stop)


def test_between_dcp_peers_every_pdu_takes_the_proxy_and_the_run_is_the_local_one(serve, tmp_path):
    served = serve()
    text = shortened(ROOT / "scenarios" / "thrust_observer_dcp.yaml")
    local = tmp_path / "local.yaml"
    local.write_text(shortened(ROOT / "scenarios" / "thrust_observer.yaml"))
    expected = run_system(build_system(load(local), mode="in-process"), tmp_path / "local.csv")
    with UdpProxy(("127.0.0.1", served.port), dcp=True) as proxy:
        scenario = tmp_path / "dcp.yaml"
        scenario.write_text(text.replace("dcp: ../build/thrusters.dcpx", f"dcp: {served.dcpx}")
                            .replace("port: 5555", f"port: {proxy.address[1]}"))
        system = build_system(load(scenario), mode="in-process")
        result = run_system(system, tmp_path / "dcp.csv")
    assert expected.complete and result.complete, result.error
    assert (tmp_path / "dcp.csv").read_bytes() == (tmp_path / "local.csv").read_bytes()
    master, counts = system.units["thrusters"].counters(), proxy.counts
    # one input and one output data_id: their network information now names the slave and the proxy
    assert counts["to_slave"]["rewritten"] == 2
    assert counts["to_slave"]["sent"] == master["pdus_sent"]
    assert counts["to_master"]["sent"] == master["pdus_received"] and master["outputs_received"] >= 300


def test_a_set_up_through_a_lossy_link_resends_what_was_lost_and_the_run_is_the_local_one(serve, tmp_path):
    """20 % of the datagrams lost each way from registration to the end of initialisation: every lost
    request or answer is sent again with its sequence id (DcpUnit's resend), and once the link is clean
    the NRT run is the local one, byte for byte."""
    from cosim.observers.observer import Observer

    class CleanLinkOnceInitialised(Observer):
        def __init__(self, proxy):
            self.proxy = proxy

        def simulation_initialized(self, execution, time):
            self.proxy.loss = 0.0

    served = serve()
    local = tmp_path / "local.yaml"
    local.write_text(shortened(ROOT / "scenarios" / "thrust_observer.yaml"))
    run_system(build_system(load(local), mode="in-process"), tmp_path / "local.csv")
    with UdpProxy(("127.0.0.1", served.port), dcp=True, seed=5) as proxy:
        scenario = tmp_path / "dcp.yaml"
        scenario.write_text(shortened(ROOT / "scenarios" / "thrust_observer_dcp.yaml")
                            .replace("dcp: ../build/thrusters.dcpx", f"dcp: {served.dcpx}")
                            .replace("port: 5555", f"port: {proxy.address[1]}"))
        system = build_system(load(scenario), mode="in-process")
        proxy.loss = 0.2
        result = run_system(system, tmp_path / "dcp.csv", analyses=(lambda _: CleanLinkOnceInitialised(proxy),))
    assert result.complete, result.error
    lost = proxy.counts["to_slave"]["lost"] + proxy.counts["to_master"]["lost"]
    assert lost > 0 and system.units["thrusters"].counters()["resent"] > 0
    assert (tmp_path / "dcp.csv").read_bytes() == (tmp_path / "local.csv").read_bytes()

"""Soak: a served DCP slave under hostile traffic for minutes, with a normal NRT session after every flood.

    python benchmarks/soak_dcp.py [--minutes 5] [--rate 5000] [--flood-s 20] [--senders 3]

A thruster bank is served in this process (cosim.dcp.slave.DcpSlave in a thread, on a free loopback
port). Rounds of: `--flood-s` seconds of hostile datagrams at `--rate` per second from `--senders`
sockets (the fuzz tests' generator, tests/dcp/test_fuzz.py: random bytes, every PDU type with random
bodies, plausible heads with random fields, truncations and extensions), then an NRT session of
scenarios/thrust_observer_dcp.yaml (20 s, 2000 steps) against the slave, whose CSV must be the local run's to the byte.
Printed per round: datagrams sent and received, the slave's counters, its log lines so far, the
process's resident memory; at the end whether the slave lived, every session matched, and the memory
and log stayed bounded (their growth over the second half of the soak). Issue 17; not part of CI.
"""
import argparse
import random
import socket
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "dcp"))

from cosim.dcp import dcpx  # noqa: E402
from cosim.dcp.commands import unit_factory  # noqa: E402
from cosim.dcp.pdu import State  # noqa: E402
from cosim.dcp.slave import DcpSlave  # noqa: E402
from cosim.runner import run_system  # noqa: E402
from cosim.scenario import load  # noqa: E402
from cosim.system import build_system  # noqa: E402
from test_fuzz import datagrams  # noqa: E402


def resident_mb():
    """This process's resident set size (MB), from /proc (Linux)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def scenario_text(name, dcpx_path=None, port=None):
    text = (ROOT / "scenarios" / name).read_text()
    if dcpx_path is not None:
        text = text.replace("dcp: ../thrusters.dcpx", f"dcp: {dcpx_path}").replace("port: 5555", f"port: {port}")
    return text


def session(folder, dcpx_path, port, k):
    """One NRT session; True if its CSV is the local run's to the byte."""
    local, remote = folder / "local.yaml", folder / f"dcp_{k}.yaml"
    local.write_text(scenario_text("thrust_observer.yaml"))
    remote.write_text(scenario_text("thrust_observer_dcp.yaml", dcpx_path, port))
    a = run_system(build_system(load(local), mode="in-process"), folder / "local.csv")
    b = run_system(build_system(load(remote), mode="in-process"), folder / f"dcp_{k}.csv")
    return a.complete and b.complete and (folder / "local.csv").read_bytes() == (folder / f"dcp_{k}.csv").read_bytes()


def flood(port, seconds, rate, senders, rng):
    """Hostile datagrams at `rate` per second for `seconds`; returns how many were sent."""
    socks = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(senders)]
    for sock in socks:
        sock.bind(("127.0.0.1", 0))
        sock.setblocking(False)
    sent, start = 0, time.monotonic()
    try:
        while time.monotonic() - start < seconds:
            for i, data in enumerate(datagrams(rng, 100)):
                try:
                    socks[i % senders].sendto(data, ("127.0.0.1", port))
                    sent += 1
                except OSError:
                    pass
            time.sleep(max(0.0, start + sent / rate - time.monotonic()))
    finally:
        for sock in socks:
            sock.close()
    return sent


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float, default=5.0)
    parser.add_argument("--rate", type=float, default=5000.0, help="hostile datagrams per second")
    parser.add_argument("--flood-s", type=float, default=20.0, help="seconds of flood per round")
    parser.add_argument("--senders", type=int, default=3)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    make = unit_factory("thrusters")
    desc = dcpx.describe_unit(make(), "127.0.0.1", 0, 0.01)
    lines = []
    slave = DcpSlave(make, desc, "127.0.0.1", 0, log=lines.append)
    desc.port = slave.port
    rng = random.Random(args.seed)
    history, matched, rounds = [], [], 0
    with tempfile.TemporaryDirectory(prefix="soak_dcp_") as tmp:
        folder = Path(tmp)
        path = dcpx.write(desc, folder / "thrusters.dcpx")
        thread = threading.Thread(target=slave.serve_forever, daemon=True)
        thread.start()
        end = time.monotonic() + 60.0 * args.minutes
        total, alive = 0, True
        try:
            while time.monotonic() < end and thread.is_alive():
                rounds += 1
                before = resident_mb()
                total += flood(slave.port, args.flood_s, args.rate, args.senders, rng)
                time.sleep(0.2)
                flooded = resident_mb()
                matched.append(session(folder, path, slave.port, rounds))
                c = slave.counters
                history.append((flooded, len(lines), flooded - before))
                print(f"round {rounds:3d}: sent {total:8d}, received {c.received:8d}, internal {c.internal}, "
                      f"state {State(slave.state).name}, log lines {len(lines):5d}, RSS after the flood {flooded:.1f} MB "
                      f"({flooded - before:+.2f} during it), "
                      f"session {'identical' if matched[-1] else 'DIFFERENT'}", flush=True)
            alive = thread.is_alive()
        finally:
            slave.stop()
            thread.join(2.0)
            slave.close()
    half = history[len(history) // 2:] or history
    print(f"soak: {rounds} rounds, {total} hostile datagrams; slave alive to the end: {alive}; "
          f"internal errors {slave.counters.internal}; sessions identical {sum(matched)}/{len(matched)}; "
          f"RSS over the second half {half[0][0]:.1f} -> {half[-1][0]:.1f} MB, of it during the floods "
          f"{sum(h[2] for h in half[1:]):+.2f} MB; log lines {half[0][1]} -> {half[-1][1]}")


if __name__ == "__main__":
    main()

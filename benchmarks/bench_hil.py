"""Benchmark: the 1 kg mission in real time at 100 Hz (reported, not asserted; docs/realtime.md).

Run on demand: `python benchmarks/bench_hil.py [--runs local,srt,loss] [--loss 0.01] [--seed 1]`.
Each run is the whole mission (140 s of wall time), its units in process unless said:

  local  every unit local: the pacing alone
  srt    the thruster bank served by another process (`python -m cosim serve thrusters --mode srt`)
         over DCP in soft real time: the master sends the inputs every step and uses the latest outputs
  loss   the same through the fault-injection proxy (cosim/dcp/proxy.py) losing `--loss` of the
         datagrams each way from the first step on (the figures of docs/realtime.md were measured
         so, before DcpUnit sent lost set-up requests again)

The serving process is warmed first by a 3 s run of the thrust_observer scenario with the bank over
DCP: a served bank's first doStep compiles its kernels (over 1 s), and in SRT the slave's clock does
not wait for that, so a cold slave sends no outputs for the mission's first 100 steps.

Per run: median, p99 and max lateness and compute per step, overruns, achieved real-time factor, the
DCP counters (late = a step without fresh outputs, held), what the proxy injected, and the mission's
tracking against its targets (issue 4: heave <= 1.5 cm and pitch <= 0.5 deg after 20 s, <= 4 cm
heave deviation after the pick-up, no saturation). Before the served runs, the round trip of
INF_state -> RSP_state_ack to the serving process (loopback, 2000 times).
"""
import argparse
import re
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from cosim.dcp import dcpx  # noqa: E402
from cosim.dcp import pdu as P  # noqa: E402
from cosim.dcp.proxy import UdpProxy  # noqa: E402
from cosim.observers.observer import Observer  # noqa: E402
from cosim.pacing import RealTime  # noqa: E402
from cosim.observers.real_time import describe  # noqa: E402
from cosim.runner import run_system  # noqa: E402
from cosim.scenario import load  # noqa: E402
from cosim.system import build_system  # noqa: E402
from mission.metrics import describe as describe_metrics  # noqa: E402
from mission.run import MissionMetrics  # noqa: E402

SCENARIO = ROOT / "scenarios" / "sampling_1kg.yaml"
WARM_UP = ROOT / "scenarios" / "thrust_observer_dcp.yaml"
HOLD_STEPS = 10             # SRT: steps without fresh outputs held before the run stops
TARGETS = {"max_heave_error_m": 0.015, "max_pitch_error_deg": 0.5}
PICKUP_TARGET_M = 0.04


class FaultsFromFirstStep(Observer):
    """Turns the proxy's loss on once the units are initialised."""

    def __init__(self, proxy, loss):
        self.proxy, self.loss = proxy, loss

    def simulation_initialized(self, execution, time):
        self.proxy.loss = self.loss


def serve_thrusters(folder):
    """The thruster bank served as a DCP slave (SRT) by another process: (process, DCPX path)."""
    path, log = folder / "thrusters.dcpx", folder / "slave.log"
    with open(log, "w") as errors:
        process = subprocess.Popen([sys.executable, "-m", "cosim", "serve", "thrusters", "--port", "0", "--mode",
                                    "srt", "--dcpx-out", str(path)], cwd=ROOT, stdout=subprocess.PIPE,
                                   stderr=errors, text=True)
    line = process.stdout.readline()
    if not line.startswith("serving"):
        process.kill()
        raise SystemExit(f"the slave did not start: {line}{log.read_text()}")
    return process, path


def round_trips(port, count=2000):
    """INF_state -> RSP_state_ack round trips to the slave at 127.0.0.1:port, s."""
    times = []
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.connect(("127.0.0.1", port))
        sock.settimeout(1.0)
        for seq in range(count):
            started = time.perf_counter()
            sock.send(P.encode(P.make(P.PduType.INF_state, seq=seq, receiver=1)))
            sock.recv(2048)
            times.append(time.perf_counter() - started)
    return np.array(times)


def warm_up(folder, dcpx_path, port, stop=3.0):
    """A short SRT run of the thrust_observer scenario against the served bank (its kernels compile)."""
    lines = WARM_UP.read_text().replace("stop: 20.0", f"stop: {stop}").replace("mode: nrt", "mode: srt").split("\n")
    text = "\n".join(line for line in lines if not line.startswith("  - {at: ")
                      or float(line.split("at: ")[1].split(",")[0]) < stop)
    text = text.replace("dcp: ../thrusters.dcpx", f"dcp: {dcpx_path}").replace("port: 5555", f"port: {port}")
    path = folder / "warm_up.yaml"
    path.write_text(text.replace("hold_steps: 2", "hold_steps: 1000"))
    result = run_system(build_system(load(path), mode="in-process"), folder / "warm_up.csv", real_time=True)
    if not result.complete:
        raise SystemExit(f"the warm-up run failed: {result.error}")


def scenario_file(folder, dcpx_path=None, port=None):
    """The 1 kg mission, its thruster bank at `dcpx_path` over DCP (SRT) if given."""
    text = SCENARIO.read_text()
    if dcpx_path is not None:
        text = re.sub(r"  thrusters:\n    builtin: thrusters\n",
                      f"  thrusters:\n    dcp: {dcpx_path}\n    host: 127.0.0.1\n    port: {port}\n"
                      f"    mode: srt\n    hold_steps: {HOLD_STEPS}\n", text)
    path = folder / "bench_hil.yaml"
    path.write_text(text)
    return path


def mission(folder, name, scenario, extra=()):
    system = build_system(load(scenario), mode="in-process")
    result = run_system(system, folder / f"{name}.csv", analyses=[MissionMetrics, *extra], real_time=RealTime())
    return system, result


def report(name, system, result, proxy=None):
    print(f"\n{name}: {'complete' if result.complete else f'STOPPED: {result.error}'}")
    for line in describe(result.summary):
        print(f"  {line}")
    unit = system.units["thrusters"]
    if hasattr(unit, "counters"):
        counts = unit.counters()
        print("  DCP counters: " + ", ".join(f"{k} {v}" for k, v in counts.items() if not isinstance(v, dict)))
    if proxy is not None:
        for direction, counts in proxy.counts.items():
            print(f"  proxy {direction}: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    for line in describe_metrics(result.metrics):
        print(f"  {line}")
    metrics = result.metrics
    if result.complete and metrics:
        met = [metrics[key] <= limit for key, limit in TARGETS.items()]
        met += [p["peak_heave_deviation_m"] <= PICKUP_TARGET_M for p in metrics.get("pickups", [])]
        met += [metrics.get("thrusters.time_any_saturated_s", 0.0) == 0.0]
        print(f"  tracking targets: {'all met' if all(met) else 'MISSED'}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", default="local,srt,loss", help="comma-separated: local, srt, loss")
    parser.add_argument("--loss", type=float, default=0.01, help="probability of losing a datagram (loss run)")
    parser.add_argument("--seed", type=int, default=1, help="seed of the proxy's draws")
    args = parser.parse_args()
    runs = args.runs.split(",")
    unknown = set(runs) - {"local", "srt", "loss"}
    if unknown or not 0 <= args.loss <= 1:
        parser.error(f"unknown run(s) {', '.join(sorted(unknown))}" if unknown else "--loss is in [0, 1]")
    with open("/proc/loadavg") as f:
        print(f"load average before: {f.read().split()[0]} (2 cores shared)")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        if "local" in runs:
            report("local (pacing only)", *mission(folder, "local", scenario_file(folder)))
        if "srt" not in runs and "loss" not in runs:
            return
        process, path = serve_thrusters(folder)
        try:
            port = dcpx.read(path).port
            warm_up(folder, path, port)
            trips = 1e3 * round_trips(port)
            print(f"\nround trip INF_state -> RSP_state_ack to the serving process: median "
                  f"{np.median(trips):.3f} ms, p99 {np.percentile(trips, 99):.3f} ms, max {trips.max():.3f} ms")
            if "srt" in runs:
                report("srt (thruster bank served, DCP SRT)",
                       *mission(folder, "srt", scenario_file(folder, path, port)))
            if "loss" in runs:
                with UdpProxy(("127.0.0.1", port), seed=args.seed, dcp=True) as proxy:
                    scenario = scenario_file(folder, path, proxy.address[1])
                    system, result = mission(folder, "loss", scenario,
                                             [lambda recorder: FaultsFromFirstStep(proxy, args.loss)])
                report(f"loss (the same through the proxy, {100 * args.loss:g} % loss each way)", system, result,
                       proxy)
        finally:
            process.terminate()
            process.wait(10)


if __name__ == "__main__":
    main()
